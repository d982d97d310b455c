// One world definition, from which both scene descriptions are generated: the Simbody contact
// geometry (simulation/plant) and the Embree ray-casting scene (simulation/sensors). Frames:
// `world` is REP-105 `map`-like: x forward, y left, z up, origin on the ground under the robot's
// start position (the planning terrain keeps the thesis grid coordinates instead, see worlds.h).
// Units SI.
//
// Implemented by felis_sim_world (simulation/world). Factories for the worlds of the thesis are in
// felis/sim/worlds.h; the scenario files (felis/sim/scenario.h) build worlds through them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace felis::sim {

// A regular grid of terrain heights, z = height(x, y), bilinear between samples.
struct HeightField {
  double x_min = 0, y_min = 0;  // m, world coordinates of sample (0, 0)
  double resolution = 0.05;     // m between samples
  int nx = 0, ny = 0;           // samples along x and y
  std::vector<double> z;        // m, row-major: z[iy * nx + ix]

  double height(double x, double y) const;          // clamped at the borders
  Eigen::Vector3d normal(double x, double y) const;  // unit, upward
  double x_max() const { return x_min + resolution * (nx - 1); }
  double y_max() const { return y_min + resolution * (ny - 1); }
};

struct Ground {
  enum class Kind { kPlane, kHeightField };
  Kind kind = Kind::kPlane;
  // kPlane: inclined about the world y axis by `slope` so that the ground rises along +x
  // (uphill when walking forward); 0 is flat. rad, |slope| <= 20 deg in the scenario library.
  double slope = 0;
  HeightField field;           // kHeightField only
  double mu_static = 0.9;      // Coulomb friction of the ground against the feet
  double mu_dynamic = 0.7;

  double height(double x, double y) const;
  Eigen::Vector3d normal(double x, double y) const;  // unit, upward
};

// A cuboid obstacle (Th. 3.3.6), optionally appearing at a given time (a "sudden obstacle").
struct Box {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world pose of the box centre
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          // full extents along its axes, m
  std::optional<double> appears_at;                        // s of simulation time; none: always there
  bool is_present(double t) const { return !appears_at || t >= *appears_at; }
};

// A ladder rung (Th. 5.4.5): a horizontal cylinder the claws can hook.
struct Rung {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();   // unit
  double length = 0.455;                             // m
  double radius = 0.015;                             // m
};

struct World {
  std::string name;
  Ground ground;
  std::vector<Box> boxes;  // obstacles, walls, floors of upper storeys
  std::vector<Rung> rungs;

  double ground_height(double x, double y) const { return ground.height(x, y); }
};

// A triangle soup of everything present at time t (ground patch around `center` of half-width
// `extent`, boxes, rungs as prisms), for ray casting and visualisation.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<std::int32_t> triangle_object;  // index into World::boxes / -1 ground / -2-k rung k
};
TriangleMesh to_mesh(const World& world, double t, const Eigen::Vector2d& center, double extent);

// --- Extensions -------------------------------------------------------------------------------

// The pieces to_mesh() is made of, for scenes that keep each element as its own geometry (the
// Embree scene of the sensor models). Each appends to `mesh` and tags its triangles `object`.
//  - ground: the window [center +- extent] rounded outwards to whole height-field cells. Inside
//    the field every cell is split along its (ix, iy)-(ix+1, iy+1) diagonal through the four
//    samples; outside it the clamped border heights are extruded exactly (planar strips), so the
//    mesh agrees with Ground::height() at every sample and differs from the bilinear surface
//    inside a cell by at most |z00 + z11 - z10 - z01| / 4. A plane is one quad.
//  - box: 12 triangles, outward winding.
//  - rung: a prism of `sides` faces circumscribed about the cylinder (faces centred on the
//    directions +-u, +-v orthogonal to the axis), with both caps.
void append_ground_mesh(const Ground& ground, const Eigen::Vector2d& center, double extent,
                        TriangleMesh& mesh, std::int32_t object = -1);
void append_box_mesh(const Box& box, std::int32_t object, TriangleMesh& mesh);
void append_rung_mesh(const Rung& rung, std::int32_t object, TriangleMesh& mesh, int sides = 12);

// Height of the highest surface under (x, y) at time t that a robot could stand on: the ground
// or the top of a box present at t whose volume the vertical line through (x, y) crosses
// (rungs are not counted). Used for "no fall" criteria (base height above its support).
double support_height(const World& world, double x, double y, double t);

// Checks sizes and values (height-field dimensions, finite heights, positive resolution, slope
// below 90 deg, friction, box extents, rung radius/length/axis); throws std::invalid_argument
// naming the element and the field with expected and actual values.
void validate(const World& world);

}  // namespace felis::sim
