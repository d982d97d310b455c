// The quad time-of-flight head (Th. App. A.2.1, Table A.3): four pmd CamBoard pico flexx, each
// 224 x 171 px over 62 x 45 deg, range 0.1-4 m, up to 45 fps, mounted in the head so that
// together they cover 165 x 62 deg looking forward-down. Rendered by ray casting a RayScene.
//
//   const QuadTofModel tof(params);             // immutable: intrinsics, extrinsics, noise
//   QuadTofWorkspace ws(tof);                   // preallocated scratch (one per caller)
//   scene.update(world, t);                     // RayScene: only what changed
//   TofInput in;  in.base_in_world = ...;  in.head_in_base = ...;  in.frame = seq;
//   std::uint32_t mask = tof.render(scene, in, ws, xyz);   // or render_frame() (tof_frame.h)
//
// Output: point_count() points of 3 floats (x, y, z in base_link, m), laid out as
// felis::ipc::PointCloudFrame::points (interfaces/ipc/include/felis/ipc/frames.h; see
// tof_frame.h for a helper that fills such a frame): sensor s fills rows [s * 171, (s + 1) * 171),
// each row 224 points, index (s * 171 + v) * 224 + u for pixel column u and row v of sensor s.
// No return (nothing within range, too close, too far, grazing, random dropout, sensor disabled)
// is NaN in all three coordinates.
//
// Frames. A sensor frame is the robot description's ToF optical frame: x along the optical
// axis, y to the image's left (the width direction, 62 deg), z up (the height direction, 45 deg);
// image column u runs from +y to -y, row v from +z to -z. The defaults mirror
// interfaces/robot/felis_cat.yaml: the sensors sit in a `tof_array` frame 0.11 m ahead of and
// 0.01 m below the head frame, pitched 20 deg down; each is rolled 90 deg about its optical axis
// (portrait: 45 deg across, 62 deg up-down) and yawed +60, +20, -20, -60 deg (sensor 0 leftmost,
// at y = +0.045, +0.015, -0.015, -0.045 m), so adjacent views overlap by 5 deg and the composite
// spans 4 x 45 - 3 x 5 = 165 deg across and 62 deg up-down (from 11 deg above to 51 deg below
// the head's horizon). The head frame is carried by the neck: head_in_base is an input per frame
// (default: the neck joint's origin, (0.3, 0, 0.08) m in base_link, neck at 0).
//
// Noise (pico flexx: depth noise ~1 % of distance): range += N(0, sigma), sigma =
// noise_sigma_base + noise_sigma_fraction * range, along the pixel's ray. Dropouts: each return is
// lost with probability dropout_probability, and always when the ray meets the surface at more
// than max_incidence from its normal (low amplitude at grazing angles). Every random number of a
// frame comes from the stream (seed, frame, sensor): a frame is a pure function of the scene,
// the input and the seed, whatever the thread count or the order of frames.
//
// C++17-clean: the Simbody plant may include it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "felis/sim/ray_scene.h"

namespace felis::sim {

struct TofIntrinsics {
  int width = 224;                                     // px, columns u
  int height = 171;                                    // px, rows v
  double fov_u = 62.0 * 3.14159265358979323846 / 180;  // rad across the columns
  double fov_v = 45.0 * 3.14159265358979323846 / 180;  // rad across the rows
};

// Default extrinsics (see the file comment): sensor s in the head frame. The robot description
// overrides them through QuadTofParams::sensor_in_head.
std::array<Eigen::Isometry3d, 4> default_tof_sensors_in_head();
// Default pose of the head frame in base_link with the neck at 0. The plant passes the neck's
// actual pose through TofInput::head_in_base.
Eigen::Isometry3d default_head_in_base();

struct QuadTofParams {
  TofIntrinsics intrinsics;                                                 // the same for all 4
  std::array<Eigen::Isometry3d, 4> sensor_in_head = default_tof_sensors_in_head();
  double range_min = 0.1;              // m (Table A.3)
  double range_max = 4.0;              // m (Table A.3)
  double noise_sigma_base = 0.001;     // m
  double noise_sigma_fraction = 0.01;  // of the range
  double dropout_probability = 0.01;   // per return, [0, 1]
  double max_incidence = 85.0 * 3.14159265358979323846 / 180;  // rad, (0, pi/2]
  std::uint64_t seed = 0;
  int threads = 1;  // >1: the 4 sensors are spread over this many threads (at most 4)
};

struct TofInput {
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d head_in_base = default_head_in_base();
  std::uint64_t frame = 0;          // frame number: selects the noise stream
  std::uint32_t sensor_mask = 0xF;  // bit s: sensor s delivers (sensor dropouts clear bits)
};

class QuadTofWorkspace;

class QuadTofModel {
 public:
  static constexpr int kSensors = 4;

  // Throws std::invalid_argument naming the parameter for out-of-range values.
  explicit QuadTofModel(const QuadTofParams& params);

  const QuadTofParams& params() const { return params_; }
  int points_per_sensor() const { return params_.intrinsics.width * params_.intrinsics.height; }
  int point_count() const { return kSensors * points_per_sensor(); }

  // Renders one frame into `xyz` (3 * point_count() floats). The scene must be up to date
  // (RayScene::update) for the frame's time. Returns the mask of sensors that delivered.
  std::uint32_t render(const RayScene& scene, const TofInput& input, QuadTofWorkspace& workspace,
                       float* xyz) const;

  // Unit direction of pixel (u, v) in the sensor frame (pinhole through the pixel centre).
  Eigen::Vector3f pixel_direction(int u, int v) const;
  // Pose of sensor s in the world for an input.
  Eigen::Isometry3d sensor_in_world(const TofInput& input, int s) const;

 private:
  friend class QuadTofWorkspace;
  void render_sensor(const RayScene& scene, const TofInput& input, int s, QuadTofWorkspace& ws, float* xyz) const;

  QuadTofParams params_;
  // Rays in trace order: tiles of 2 x 8 pixels, one Embree packet each (coherent packets trace
  // about twice as fast as 16 x 1 rows). ray_pixel_[k] is the pixel index (v * width + u) of ray k.
  std::vector<std::uint32_t> ray_pixel_;
  std::vector<float> dir_x_, dir_y_, dir_z_;  // unit ray directions in the sensor frame, trace order
};

// Scratch memory (and worker threads when params.threads > 1) for one caller of render().
// Allocates everything at construction; render() allocates nothing.
class QuadTofWorkspace {
 public:
  explicit QuadTofWorkspace(const QuadTofModel& model);
  ~QuadTofWorkspace();
  QuadTofWorkspace(const QuadTofWorkspace&) = delete;
  QuadTofWorkspace& operator=(const QuadTofWorkspace&) = delete;

 private:
  friend class QuadTofModel;
  struct Scratch {
    std::vector<float> wx, wy, wz, range, cos_incidence;
  };
  std::array<Scratch, 4> scratch_;
  struct Pool;
  std::unique_ptr<Pool> pool_;
};

}  // namespace felis::sim
