// The worlds of the thesis, built from parameters (felis_sim_world). Every factory is
// deterministic: the same parameters (and seed) give the same World, bit for bit.
//
//   RoughTerrainParams p;
//   p.seed = 7;
//   World w = rough_world(p);
//   w.boxes.push_back(sudden_obstacle(w.ground, "cuboid_300x200x40", 1.5, 0.0, M_PI / 2, 4.0));
//
// Misuse (out-of-range parameters, unknown catalogue names) throws std::invalid_argument with
// the parameter, the expected range and the value. C++17-clean (the Simbody plant includes it).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "felis/sim/world.h"

namespace felis::sim {

// Steepest slope of the scenario library (Th. 3.3.6.2): 20 deg.
inline constexpr double kMaxSlope = 20.0 * 3.14159265358979323846 / 180.0;

// --- Sudden obstacles (Th. 3.3.6) -------------------------------------------------------------

// One of the cuboids of Th. 3.3.6.1-2, named by its size in mm ("cuboid_700x230x40").
struct CuboidSpec {
  std::string_view name;
  Eigen::Vector3d size;  // m: length along the box x axis, width along y, height along z
};
// The five cuboids, in the thesis's order: 700x230x40, 300x200x40, 500x140x45, 200x100x50,
// 600x200x45 mm.
const std::vector<CuboidSpec>& sudden_obstacle_catalogue();
// nullptr when `name` is not in the catalogue.
const CuboidSpec* find_cuboid(std::string_view name);

// A box of `size` resting on the ground at (x, y): its bottom face touches the ground at (x, y),
// its z axis is the ground normal there, and it is turned by `yaw` (rad) about that normal from
// the world x axis projected onto the ground. yaw = pi/2 lays a cuboid's length across a path
// that runs along world x.
Box place_on_ground(const Ground& ground, std::string name, const Eigen::Vector3d& size, double x,
                    double y, double yaw, std::optional<double> appears_at = std::nullopt);
// The catalogue cuboid `cuboid` placed on the ground (named after it); throws on unknown names.
Box sudden_obstacle(const Ground& ground, std::string_view cuboid, double x, double y, double yaw,
                    std::optional<double> appears_at = std::nullopt);

// --- Grounds ----------------------------------------------------------------------------------

World flat_world();
// A plane rising along +x by `angle` (rad; negative: falling, i.e. downhill when walking
// forward). Throws when |angle| > kMaxSlope.
World slope_world(double angle);

// Rough terrain: a height field of summed octaves of smooth (quintic) value noise, shifted to
// zero mean and scaled so that the highest |z| is `amplitude`, then flattened to z = 0 inside a
// disc around the origin where the robot starts.
struct RoughTerrainParams {
  std::uint64_t seed = 1;
  double amplitude = 0.03;    // m, max |height|; [0, 0.5]
  double size = 12.0;         // m, side of the square field; [1, 200]
  double resolution = 0.05;   // m between samples; [0.01, 0.5]
  double center_x = 4.0;      // m, field centre (ahead of the start: the robot walks along +x)
  double center_y = 0.0;      // m
  double wavelength = 1.2;    // m, feature size of the coarsest octave; [2 * resolution, size]
  int octaves = 4;            // each halves the wavelength; [1, 8]
  double persistence = 0.5;   // amplitude ratio of consecutive octaves; (0, 1]
  double flat_radius = 0.5;   // m, flat start disc around the origin (0: none)
  double flat_blend = 0.5;    // m, width of the smooth transition around the disc
};
HeightField rough_height_field(const RoughTerrainParams& params);
World rough_world(const RoughTerrainParams& params);

// The 3D uneven terrain for path planning in the style of Th. Fig. 4.11: 12 x 12 units, the
// thesis's grid coordinates kept (unit (u, v) is at (u * unit, v * unit) m, the field spans
// [0, 12 unit]^2), so its start/target pairs read as in Th. 4.2.4.1 ({0.5, 11} -> {11, 1}, ...).
// Fixed features (in units): a gentle hill at (3, 3) (0.25 m, walkable, ~11 deg), a steep hill
// at (8.5, 8) (0.6 m, ~40 deg, not walkable), a ridge along v = 6 from u = 0 to 7.5 (0.3 m,
// steep) with a pass beyond it, a 0.15 m mesa over u 5..8, v 1.5..4 with a ramp on its west side,
// a 0.2 m deep basin at (10, 4.5), plus small roughness from `seed`.
struct PlanningTerrainParams {
  double unit = 0.5;          // m per grid unit; [0.1, 2]
  double resolution = 0.05;   // m between samples; [0.01, 0.25]
  double roughness = 0.01;    // m, amplitude of the seeded small-scale roughness; [0, 0.05]
  std::uint64_t seed = 411;
};
HeightField planning_height_field(const PlanningTerrainParams& params);
World planning_world(const PlanningTerrainParams& params = {});

// A vertical ladder without handrail to an upper floor (Th. 5.4.5): `rungs` rungs `rung_spacing`
// apart, the top one at `top_height` (the height of the upper floor), rung axes along world y at
// x = `distance`, centred on y = 0, between two stiles. The upper floor is a solid box (a
// platform) whose top is at `top_height` and whose front face is `wall_gap` behind the rung axes.
struct LadderParams {
  double distance = 1.0;        // m, x of the rung axes from the start; [0.3, 10]
  int rungs = 4;                // [1, 10]
  double rung_spacing = 0.18;   // m, vertical distance between rungs; (0, 0.5]
  double rung_length = 0.455;   // m, between the stiles; (0, 2]
  double rung_radius = 0.015;   // m; (0, 0.05]
  double top_height = 0.71;     // m, top rung and upper floor height
  double wall_gap = 0.12;       // m, rung axis to the platform's front face; (rung_radius, 1]
  double floor_depth = 2.0;     // m, platform extent along x; > 0
  double floor_width = 2.0;     // m, platform extent along y; > rung_length
  double stile_width = 0.03;    // m, square section of the two stiles; (0, 0.1]
};
World ladder_world(const LadderParams& params = {});

// Rooms joined by corridors (Th. 5.1.3, the localization benchmark): a ring of 2 x 2 square rooms
// on flat ground, room k centred at (0, 0), (pitch, 0), (pitch, pitch), (0, pitch) with pitch =
// room_size + corridor_length, each joined to the next by a straight corridor through doorways as
// wide as the corridor, so the centres form a closed loop of 4 * pitch (28 m by default) starting
// at the origin heading +x. Walls are boxes `wall_height` high; every room has two obstacle boxes
// placed off the loop (near its outer corners, different sizes per room so rooms differ).
struct RoomsParams {
  double room_size = 3.0;         // m, inner side of a square room; [1.5, 20]
  double corridor_length = 4.0;   // m, wall to wall between neighbouring rooms; [0.5, 50]
  double corridor_width = 1.2;    // m, inner width of corridors and doorways; [0.5, room_size - 0.4]
  double wall_height = 0.9;       // m; [0.2, 5]
  double wall_thickness = 0.1;    // m; [0.01, 1]
  bool obstacles = true;          // the two boxes per room
};
World rooms_world(const RoomsParams& params = {});

}  // namespace felis::sim
