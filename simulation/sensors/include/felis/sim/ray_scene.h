// The ray-casting scene of the sensor models: Embree 3 geometry generated from a World (through
// the same mesh pieces as to_mesh(), felis/sim/world.h). Embree's headers stay inside
// ray_scene.cpp. C++17-clean (the Simbody plant may include it).
//
//   RayScene scene;
//   scene.update(world, t);            // builds the first time; later only what changed
//   auto hit = scene.cast(origin, direction, 0.0, 10.0);
//
// Layout: the ground is one geometry (a plane: a quad of half-width `plane_extent` around the
// origin; a height field: the whole field plus its clamped borders extruded `field_margin`
// beyond it), each box is one geometry (enabled while present), the rungs are one geometry. The
// scene is two-level (Embree's dynamic scene): when a box appears, moves or disappears, only that
// box's BVH is rebuilt or toggled and the top level recommitted; the ground is never rebuilt
// unless the ground itself changes. The robot's own body is not in the scene.
//
// Thread safety: update() must not run concurrently with anything else on the same scene; the
// cast functions are const and may run concurrently from several threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "felis/sim/world.h"

namespace felis::sim {

class RayScene {
 public:
  struct Options {
    double plane_extent = 500.0;  // m, half-width of the ground quad of a plane ground
    double field_margin = 100.0;  // m, extrusion of a height field's clamped borders
    int rung_sides = 12;          // faces of each rung prism
  };

  struct Hit {
    double distance = 0;       // m along the (unit) direction
    double cos_incidence = 1;  // |cos| of the angle between the ray and the surface normal
    std::int32_t object = -1;  // as TriangleMesh::triangle_object: box index, -1 ground, -2-k rung k
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // world
  };

  struct Stats {
    std::uint64_t updates = 0;          // update() calls
    std::uint64_t commits = 0;          // top-level recommits (the scene changed)
    std::uint64_t geometry_builds = 0;  // geometries (re)uploaded: ground, boxes, rungs
    std::size_t triangles = 0;          // in the scene now (present and absent boxes)
  };

  RayScene();
  explicit RayScene(Options options);
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Brings the scene to `world` at simulation time `t`: which boxes are present, their poses and
  // sizes, the ground and the rungs. Compares with the state of the previous call (cost
  // proportional to the number of height samples when nothing changed) and rebuilds only the
  // geometries that differ. Returns true when the scene changed. Throws std::invalid_argument
  // for an invalid world (validate()).
  bool update(const World& world, double t);

  // One ray; `direction` need not be unit. nullopt: no surface within [tnear, tfar] (m).
  std::optional<Hit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double tnear,
                          double tfar) const;

  // n rays from one origin, directions (dx[i], dy[i], dz[i]) unit vectors in the world frame,
  // traced in packets of 16 (coherent). Writes distance[i] (m; +inf for no hit within
  // [tnear, tfar]) and, when the pointers are non-null, cos_incidence[i] (|cos|, 0 for no hit)
  // and object[i] (TriangleMesh tagging; INT32_MIN for no hit).
  void cast_fan(const Eigen::Vector3f& origin, const float* dx, const float* dy, const float* dz,
                std::size_t n, float tnear, float tfar, float* distance, float* cos_incidence = nullptr,
                std::int32_t* object = nullptr) const;

  // As cast_fan, each ray with its own origin (ox[i], oy[i], oz[i]).
  void cast_rays(const float* ox, const float* oy, const float* oz, const float* dx, const float* dy,
                 const float* dz, std::size_t n, float tnear, float tfar, float* distance,
                 float* cos_incidence = nullptr, std::int32_t* object = nullptr) const;

  const Options& options() const;
  Stats stats() const;

 private:
  void cast_packets(const Eigen::Vector3f* origin, const float* ox, const float* oy, const float* oz,
                    const float* dx, const float* dy, const float* dz, std::size_t n, float tnear, float tfar,
                    float* distance, float* cos_incidence, std::int32_t* object) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::sim
