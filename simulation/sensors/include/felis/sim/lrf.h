// The dual laser range finder (Th. App. A.2.2, Table A.4): two Hokuyo URG-04LX-UG01, each on a
// Dynamixel MX-28 tilt servo, the two sweeping in opposite directions. One scan: 683 steps of
// 360/1024 deg over 240 deg (SCIP steps 43..725 around the front step 384, +-119.88 deg), 100 ms
// per revolution, 20-5600 mm. Rendered by ray casting a RayScene. (The device's PP reply gives
// AMIN 44 / AMAX 725, 682 steps: a SCIP backend serving MD/GD 44-725 uses rays 1..682.)
//
//   LrfModel left(LrfParams{}, default_lrf_mounts()[0]);
//   LrfWorkspace ws(left);
//   LrfInput in;  in.base_in_world = ...;  in.tilt = q_tilt;  in.tilt_velocity = qd_tilt;  in.scan = k;
//   left.scan(scene, in, ws, ranges);          // ranges: 683 floats, m
//
// Frames. The LRF frame (lrf_left_link / lrf_right_link) is the scanner's: rays in its x-y plane,
// angle about +z counter-clockwise from +x (REP-117, felis.v1.LaserScan). It is the mount frame
// carried by its tilt servo (LrfMount); the rays of one scan are de-skewed by the tilt velocity
// (ray i is cast from the LRF frame at tilt + tilt_velocity * i * time_increment), matching
// LaserScan.tilt / tilt_velocity. The base is taken as still during a scan.
//
// Ranges (REP-117, as LaserScan.ranges): +inf no return within range_max, -inf a return closer
// than range_min, NaN a dropped measurement (random dropout, or grazing beyond max_incidence).
//
// Noise per Table A.4 ("60-1000 mm: +-30 mm; 1000-4095 mm: +-3"; the datasheet of the
// URG-04LX-UG01 gives the second band as +-3 % of the measurement), the bounds taken as 3 sigma:
// sigma = sigma_near (10 mm) below near_far_boundary (1 m), sigma_far_fraction * range (1 %)
// beyond it (also beyond 4095 mm, where the datasheet is silent); ranges are reported in whole
// millimetres as the device does. Random numbers come from the stream (seed, mount id, scan).
//
// C++17-clean: the Simbody plant may include it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "felis/sim/ray_scene.h"

namespace felis::sim {

struct LrfParams {
  int steps = 683;                                             // rays per scan
  int first_step = 43;                                         // SCIP step of ray 0
  int front_step = 384;                                        // SCIP step along +x
  double angular_resolution = 2.0 * 3.14159265358979323846 / 1024;  // rad per step
  double scan_period = 0.1;                                    // s per revolution (Table A.4)
  double range_min = 0.02;                                     // m (Table A.4)
  double range_max = 5.6;                                      // m (Table A.4)
  double sigma_near = 0.010;                                   // m, below near_far_boundary
  double sigma_far_fraction = 0.01;                            // of the range, beyond it
  double near_far_boundary = 1.0;                              // m
  double quantization = 0.001;                                 // m (0: none)
  double dropout_probability = 0.0;                            // per ray, [0, 1]
  double max_incidence = 85.0 * 3.14159265358979323846 / 180;  // rad, (0, pi/2]
  std::uint64_t seed = 0;
};

// Where one LRF sits: the tilt joint's frame in base_link (at tilt 0), the servo axis in that
// frame, and the LRF frame in the tilting link. The LRF frame in base_link at tilt q is
// joint_in_base * Rot(tilt_axis, q) * sensor_in_link (as the robot description chains them).
struct LrfMount {
  std::string name = "lrf_left";
  Eigen::Isometry3d joint_in_base = Eigen::Isometry3d::Identity();
  Eigen::Vector3d tilt_axis = Eigen::Vector3d::UnitX();  // unit, joint frame
  Eigen::Isometry3d sensor_in_link = Eigen::Isometry3d::Identity();
  std::uint64_t id = 0;  // selects the noise stream
};

// The default pair, mirroring interfaces/robot/felis_cat.yaml: tilt joints at (0.2, +-0.155,
// 0.08) m on the torso with mirrored axes +x (left) and -x (right), so equal tilt commands sweep
// them counter-rotating (Th. A.2.2); each LRF 0.02 m above its joint, scan plane level at tilt 0.
// The plant passes the robot description's poses instead.
std::array<LrfMount, 2> default_lrf_mounts();

struct LrfInput {
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  double tilt = 0;           // rad, tilt servo angle at the first ray
  double tilt_velocity = 0;  // rad/s during the scan
  std::uint64_t scan = 0;    // scan number: selects the noise stream
};

class LrfWorkspace;

class LrfModel {
 public:
  // Throws std::invalid_argument naming the parameter for out-of-range values.
  LrfModel(const LrfParams& params, const LrfMount& mount);

  const LrfParams& params() const { return params_; }
  const LrfMount& mount() const { return mount_; }
  int steps() const { return params_.steps; }
  double angle(int i) const;          // rad, of ray i about the LRF frame's z axis
  double time_increment() const;      // s between consecutive rays
  // The LRF frame in base_link at tilt angle `tilt`.
  Eigen::Isometry3d lrf_in_base(double tilt) const;

  // Casts one scan into `ranges` (steps() floats). The scene must be up to date.
  void scan(const RayScene& scene, const LrfInput& input, LrfWorkspace& workspace, float* ranges) const;

 private:
  LrfParams params_;
  LrfMount mount_;
};

// Preallocated scratch of one LrfModel caller.
class LrfWorkspace {
 public:
  explicit LrfWorkspace(const LrfModel& model);

 private:
  friend class LrfModel;
  std::vector<float> ox, oy, oz, dx, dy, dz, range, cos_incidence;
};

}  // namespace felis::sim
