#include "felis/sim/worlds.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "felis/sim/random.h"

namespace felis::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Throws "<what>: <param>: <value> out of range [lo, hi]" unless lo <= v <= hi.
void check_range(const char* what, const char* param, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    throw std::invalid_argument(std::string(what) + ": " + param + ": " + fmt(v) + " out of range [" + fmt(lo) +
                                ", " + fmt(hi) + "]");
  }
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double quintic(double t) { return t * t * t * (t * (6.0 * t - 15.0) + 10.0); }

// One octave of value noise: lattice values in [-1, 1] hashed from (seed, octave, i, j), blended
// with the C2 quintic fade. Each octave's lattice is rotated and offset by seeded amounts so
// that octaves do not share axes or a lattice point at the origin.
struct Octave {
  std::uint64_t seed;
  std::uint64_t octave;
  double inv_wavelength;
  double c, s;    // rotation
  double ox, oy;  // offset, lattice units

  Octave(std::uint64_t root, int o, double wavelength) : seed(root), octave(static_cast<std::uint64_t>(o)) {
    inv_wavelength = 1.0 / wavelength;
    const std::uint64_t h = derive_seed(root, 0x6f6374ull, octave);
    const double angle = 2.0 * kPi * static_cast<double>(h >> 11) * 0x1.0p-53;
    c = std::cos(angle);
    s = std::sin(angle);
    const std::uint64_t h2 = mix64(h);
    ox = static_cast<double>(h2 >> 40) * 0x1.0p-24 * 97.0;
    oy = static_cast<double>(h2 & 0xffffff) * 0x1.0p-24 * 97.0;
  }

  double lattice(std::int64_t i, std::int64_t j) const {
    const std::uint64_t h = derive_seed(seed, octave, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j));
    return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
  }

  double operator()(double x, double y) const {
    const double u = (c * x - s * y) * inv_wavelength + ox;
    const double v = (s * x + c * y) * inv_wavelength + oy;
    const double fu = std::floor(u), fv = std::floor(v);
    const auto i = static_cast<std::int64_t>(fu);
    const auto j = static_cast<std::int64_t>(fv);
    const double wu = quintic(u - fu), wv = quintic(v - fv);
    const double a = lattice(i, j), b = lattice(i + 1, j);
    const double cc = lattice(i, j + 1), d = lattice(i + 1, j + 1);
    return (1 - wv) * ((1 - wu) * a + wu * b) + wv * ((1 - wu) * cc + wu * d);
  }
};

// Summed octaves over the grid of `field` (already sized), zero mean, max |z| = amplitude.
void fill_fbm(HeightField& field, std::uint64_t seed, double amplitude, double wavelength, int octaves,
              double persistence) {
  std::vector<Octave> layers;
  std::vector<double> weights;
  double w = 1.0;
  for (int o = 0; o < octaves; ++o) {
    layers.emplace_back(seed, o, wavelength / std::pow(2.0, o));
    weights.push_back(w);
    w *= persistence;
  }
  double sum = 0;
  for (int iy = 0; iy < field.ny; ++iy) {
    for (int ix = 0; ix < field.nx; ++ix) {
      const double x = field.x_min + field.resolution * ix, y = field.y_min + field.resolution * iy;
      double z = 0;
      for (std::size_t o = 0; o < layers.size(); ++o) z += weights[o] * layers[o](x, y);
      field.z[static_cast<std::size_t>(iy) * field.nx + ix] = z;
      sum += z;
    }
  }
  const double mean = sum / static_cast<double>(field.z.size());
  double peak = 0;
  for (double& z : field.z) {
    z -= mean;
    peak = std::max(peak, std::abs(z));
  }
  const double scale = peak > 0 ? amplitude / peak : 0.0;
  for (double& z : field.z) z *= scale;
}

HeightField grid(double x_min, double y_min, double size_x, double size_y, double resolution) {
  HeightField f;
  f.x_min = x_min;
  f.y_min = y_min;
  f.resolution = resolution;
  f.nx = static_cast<int>(std::lround(size_x / resolution)) + 1;
  f.ny = static_cast<int>(std::lround(size_y / resolution)) + 1;
  f.z.assign(static_cast<std::size_t>(f.nx) * f.ny, 0.0);
  return f;
}

World height_field_world(std::string name, HeightField field) {
  World w;
  w.name = std::move(name);
  w.ground.kind = Ground::Kind::kHeightField;
  w.ground.field = std::move(field);
  return w;
}

}  // namespace

const std::vector<CuboidSpec>& sudden_obstacle_catalogue() {
  // Th. 3.3.6.1-2: length x width x height, mm.
  static const std::vector<CuboidSpec> catalogue = {
      {"cuboid_700x230x40", {0.700, 0.230, 0.040}},
      {"cuboid_300x200x40", {0.300, 0.200, 0.040}},
      {"cuboid_500x140x45", {0.500, 0.140, 0.045}},
      {"cuboid_200x100x50", {0.200, 0.100, 0.050}},
      {"cuboid_600x200x45", {0.600, 0.200, 0.045}},
  };
  return catalogue;
}

const CuboidSpec* find_cuboid(std::string_view name) {
  for (const CuboidSpec& c : sudden_obstacle_catalogue()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

Box place_on_ground(const Ground& ground, std::string name, const Eigen::Vector3d& size, double x, double y,
                    double yaw, std::optional<double> appears_at) {
  if (!(size.array() > 0).all()) throw std::invalid_argument("place_on_ground: " + name + ": size must be positive");
  const Eigen::Vector3d n = ground.normal(x, y);
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX() - n.x() * n;  // world x projected onto the ground
  ex.normalize();
  const Eigen::Vector3d ey = n.cross(ex);
  Eigen::Matrix3d frame;
  frame << ex, ey, n;
  Box b;
  b.name = std::move(name);
  b.size = size;
  b.pose.linear() = frame * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.pose.translation() = Eigen::Vector3d(x, y, ground.height(x, y)) + 0.5 * size.z() * n;
  b.appears_at = appears_at;
  return b;
}

Box sudden_obstacle(const Ground& ground, std::string_view cuboid, double x, double y, double yaw,
                    std::optional<double> appears_at) {
  const CuboidSpec* spec = find_cuboid(cuboid);
  if (spec == nullptr) {
    std::string names;
    for (const CuboidSpec& c : sudden_obstacle_catalogue()) names += (names.empty() ? "" : ", ") + std::string(c.name);
    throw std::invalid_argument("sudden_obstacle: unknown cuboid '" + std::string(cuboid) + "' (expected one of " +
                                names + ")");
  }
  return place_on_ground(ground, std::string(spec->name), spec->size, x, y, yaw, appears_at);
}

World flat_world() {
  World w;
  w.name = "flat";
  return w;
}

World slope_world(double angle) {
  if (!(std::abs(angle) <= kMaxSlope + 1e-12)) {
    throw std::invalid_argument("slope_world: angle: " + fmt(angle * 180.0 / kPi) +
                                " deg out of range [-20, 20] deg");
  }
  World w;
  w.name = "slope";
  w.ground.slope = angle;
  return w;
}

HeightField rough_height_field(const RoughTerrainParams& p) {
  constexpr const char* what = "rough_world";
  check_range(what, "amplitude", p.amplitude, 0.0, 0.5);
  check_range(what, "size", p.size, 1.0, 200.0);
  check_range(what, "resolution", p.resolution, 0.01, 0.5);
  check_range(what, "wavelength", p.wavelength, 2.0 * p.resolution, p.size);
  check_range(what, "octaves", p.octaves, 1, 8);
  check_range(what, "persistence", p.persistence, 1e-9, 1.0);
  check_range(what, "flat_radius", p.flat_radius, 0.0, 0.5 * p.size);
  check_range(what, "flat_blend", p.flat_blend, 1e-9, p.size);
  if (!std::isfinite(p.center_x) || !std::isfinite(p.center_y)) {
    throw std::invalid_argument("rough_world: center: not finite");
  }
  HeightField f = grid(p.center_x - 0.5 * p.size, p.center_y - 0.5 * p.size, p.size, p.size, p.resolution);
  fill_fbm(f, p.seed, p.amplitude, p.wavelength, p.octaves, p.persistence);
  if (p.flat_radius > 0) {
    for (int iy = 0; iy < f.ny; ++iy) {
      for (int ix = 0; ix < f.nx; ++ix) {
        const double r = std::hypot(f.x_min + f.resolution * ix, f.y_min + f.resolution * iy);
        f.z[static_cast<std::size_t>(iy) * f.nx + ix] *= smoothstep((r - p.flat_radius) / p.flat_blend);
      }
    }
  }
  return f;
}

World rough_world(const RoughTerrainParams& p) { return height_field_world("rough", rough_height_field(p)); }

HeightField planning_height_field(const PlanningTerrainParams& p) {
  constexpr const char* what = "planning_world";
  check_range(what, "unit", p.unit, 0.1, 2.0);
  check_range(what, "resolution", p.resolution, 0.01, 0.25);
  check_range(what, "roughness", p.roughness, 0.0, 0.05);
  const double side = 12.0 * p.unit;
  HeightField f = grid(0.0, 0.0, side, side, p.resolution);
  if (p.roughness > 0) fill_fbm(f, p.seed, p.roughness, 0.6, 3, 0.5);
  const double m = p.unit;
  const auto bump = [m](double u, double v, double cu, double cv, double height, double sigma_units) {
    const double du = (u - cu) * m, dv = (v - cv) * m, s = sigma_units * m;
    return height * std::exp(-(du * du + dv * dv) / (2.0 * s * s));
  };
  // Smooth indicator of [a, b] with edges `e` wide (units).
  const auto band = [](double t, double a, double b, double e) {
    return smoothstep((t - a) / e + 0.5) * smoothstep((b - t) / e + 0.5);
  };
  for (int iy = 0; iy < f.ny; ++iy) {
    for (int ix = 0; ix < f.nx; ++ix) {
      const double u = (f.resolution * ix) / m, v = (f.resolution * iy) / m;  // grid units
      double z = 0;
      z += bump(u, v, 3.0, 3.0, 0.25, 1.5);    // gentle hill, ~11 deg
      z += bump(u, v, 8.5, 8.0, 0.60, 0.8);    // steep hill, ~40 deg
      z += bump(u, v, 10.0, 4.5, -0.20, 0.9);  // basin
      // Ridge along v = 6 from the west edge to u = 7.5, fading over one unit at its east end.
      const double dv = (v - 6.0) * m, sr = 0.35 * m;
      z += 0.30 * std::exp(-dv * dv / (2.0 * sr * sr)) * smoothstep(7.5 - u);
      // Mesa over u 5..8, v 1.5..4 (0.15 m) with a ramp up from u = 3.5 on its west side.
      const double ramp = std::clamp((u - 3.5) / 1.5, 0.0, 1.0);
      z += 0.15 * ramp * smoothstep((8.0 - u) / 0.1 + 0.5) * band(v, 1.5, 4.0, 0.1);
      f.z[static_cast<std::size_t>(iy) * f.nx + ix] += z;
    }
  }
  return f;
}

World planning_world(const PlanningTerrainParams& p) {
  return height_field_world("planning", planning_height_field(p));
}

World ladder_world(const LadderParams& p) {
  constexpr const char* what = "ladder_world";
  check_range(what, "distance", p.distance, 0.3, 10.0);
  check_range(what, "rungs", p.rungs, 1, 10);
  check_range(what, "rung_spacing", p.rung_spacing, 1e-3, 0.5);
  check_range(what, "rung_length", p.rung_length, 1e-3, 2.0);
  check_range(what, "rung_radius", p.rung_radius, 1e-4, 0.05);
  check_range(what, "top_height", p.top_height, (p.rungs - 1) * p.rung_spacing + 2.0 * p.rung_radius, 5.0);
  check_range(what, "wall_gap", p.wall_gap, p.rung_radius + 0.5 * p.stile_width, 1.0);
  check_range(what, "floor_depth", p.floor_depth, 0.1, 20.0);
  check_range(what, "floor_width", p.floor_width, p.rung_length, 20.0);
  check_range(what, "stile_width", p.stile_width, 1e-3, 0.1);
  World w;
  w.name = "ladder";
  // Rungs from the bottom: rung_1 is the lowest, rung_<n> the top one at top_height.
  for (int k = p.rungs - 1; k >= 0; --k) {
    Rung r;
    r.name = "rung_" + std::to_string(p.rungs - k);
    r.center = Eigen::Vector3d(p.distance, 0.0, p.top_height - k * p.rung_spacing);
    r.axis = Eigen::Vector3d::UnitY();
    r.length = p.rung_length;
    r.radius = p.rung_radius;
    w.rungs.push_back(r);
  }
  for (int side = 0; side < 2; ++side) {
    Box stile;
    stile.name = side == 0 ? "ladder_stile_left" : "ladder_stile_right";
    stile.size = Eigen::Vector3d(p.stile_width, p.stile_width, p.top_height + p.rung_radius);
    const double y = (side == 0 ? 1.0 : -1.0) * 0.5 * (p.rung_length + p.stile_width);
    stile.pose.translation() = Eigen::Vector3d(p.distance, y, 0.5 * stile.size.z());
    w.boxes.push_back(stile);
  }
  Box floor;
  floor.name = "upper_floor";
  floor.size = Eigen::Vector3d(p.floor_depth, p.floor_width, p.top_height);
  floor.pose.translation() =
      Eigen::Vector3d(p.distance + p.wall_gap + 0.5 * p.floor_depth, 0.0, 0.5 * p.top_height);
  w.boxes.push_back(floor);
  return w;
}

World rooms_world(const RoomsParams& p) {
  constexpr const char* what = "rooms_world";
  check_range(what, "room_size", p.room_size, 1.5, 20.0);
  check_range(what, "corridor_length", p.corridor_length, 0.5, 50.0);
  check_range(what, "corridor_width", p.corridor_width, 0.5, p.room_size - 0.4);
  check_range(what, "wall_height", p.wall_height, 0.2, 5.0);
  check_range(what, "wall_thickness", p.wall_thickness, 0.01, 1.0);
  World w;
  w.name = "rooms";
  const double h = 0.5 * p.room_size, t = p.wall_thickness, pitch = p.room_size + p.corridor_length;
  const double half_door = 0.5 * p.corridor_width;
  // A wall along x (axis 0) or y (axis 1) over [a, b] of that axis, its inner face at `offset`
  // of the other axis, the wall lying on the side `outward` (+1 or -1) of that face.
  const auto wall = [&](const std::string& name, int axis, double a, double b, double offset, double outward) {
    if (b - a < 1e-6) return;
    Box box;
    box.name = name;
    const double across = offset + outward * 0.5 * t;
    box.size = axis == 0 ? Eigen::Vector3d(b - a, t, p.wall_height) : Eigen::Vector3d(t, b - a, p.wall_height);
    box.pose.translation() = axis == 0 ? Eigen::Vector3d(0.5 * (a + b), across, 0.5 * p.wall_height)
                                       : Eigen::Vector3d(across, 0.5 * (a + b), 0.5 * p.wall_height);
    w.boxes.push_back(box);
  };
  const std::array<Eigen::Vector2d, 4> centre = {Eigen::Vector2d(0, 0), Eigen::Vector2d(pitch, 0),
                                                 Eigen::Vector2d(pitch, pitch), Eigen::Vector2d(0, pitch)};
  // Doorways of each room: side 0 = +x, 1 = +y, 2 = -x, 3 = -y. Room k opens towards k+1 and k-1.
  const std::array<std::array<bool, 4>, 4> door = {{{true, true, false, false},
                                                    {false, true, true, false},
                                                    {false, false, true, true},
                                                    {true, false, false, true}}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d c = centre[static_cast<std::size_t>(k)];
    const std::string room = "room" + std::to_string(k) + "_wall";
    for (int side = 0; side < 4; ++side) {
      const int axis = side % 2 == 0 ? 1 : 0;  // +-x sides run along y
      const double sign = side < 2 ? 1.0 : -1.0;
      const double face = (axis == 1 ? c.x() : c.y()) + sign * h;
      const double along = axis == 1 ? c.y() : c.x();
      // Corners are closed by extending the walls along y by the thickness.
      const double ext = axis == 1 ? t : 0.0;
      const std::string name = room + std::to_string(side);
      if (door[static_cast<std::size_t>(k)][static_cast<std::size_t>(side)]) {
        wall(name + "a", axis, along - h - ext, along - half_door, face, sign);
        wall(name + "b", axis, along + half_door, along + h + ext, face, sign);
      } else {
        wall(name, axis, along - h - ext, along + h + ext, face, sign);
      }
    }
  }
  // Corridor k joins room k and room k+1.
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = centre[static_cast<std::size_t>(k)], b = centre[static_cast<std::size_t>((k + 1) % 4)];
    const int axis = std::abs(b.x() - a.x()) > 1e-9 ? 0 : 1;
    const double lo = std::min(a[axis], b[axis]) + h, hi = std::max(a[axis], b[axis]) - h;
    const double mid = a[1 - axis];
    const std::string name = "corridor" + std::to_string(k) + "_wall";
    wall(name + "0", axis, lo, hi, mid + half_door, 1.0);
    wall(name + "1", axis, lo, hi, mid - half_door, -1.0);
  }
  if (p.obstacles) {
    // Sizes and spots (relative to the room centre, pushed towards the outer corners of the
    // ring so the loop through the centre stays clear) vary by room.
    const std::array<Eigen::Vector3d, 4> size_a = {Eigen::Vector3d(0.5, 0.4, 0.3), Eigen::Vector3d(0.3, 0.3, 0.6),
                                                   Eigen::Vector3d(0.7, 0.25, 0.2), Eigen::Vector3d(0.4, 0.4, 0.45)};
    const std::array<Eigen::Vector3d, 4> size_b = {Eigen::Vector3d(0.25, 0.6, 0.5), Eigen::Vector3d(0.6, 0.4, 0.25),
                                                   Eigen::Vector3d(0.35, 0.35, 0.7), Eigen::Vector3d(0.5, 0.2, 0.35)};
    const std::array<double, 4> yaw = {0.3, -0.5, 0.9, 0.1};
    for (int k = 0; k < 4; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      const Eigen::Vector2d c = centre[ku];
      // Outward of the ring: away from the ring's centre (pitch/2, pitch/2).
      const Eigen::Vector2d out(c.x() < 0.5 * pitch ? -1.0 : 1.0, c.y() < 0.5 * pitch ? -1.0 : 1.0);
      const double d = 0.62 * h;
      w.boxes.push_back(place_on_ground(w.ground, "room" + std::to_string(k) + "_box_a", size_a[ku],
                                        c.x() + out.x() * d, c.y() + out.y() * d, yaw[ku]));
      // The second one near the corner between the room's two walls without doorways, off the
      // centre line on the side of the closed wall.
      w.boxes.push_back(place_on_ground(w.ground, "room" + std::to_string(k) + "_box_b", size_b[ku],
                                        c.x() + out.x() * d, c.y() - out.y() * 0.1 * h, -yaw[ku]));
    }
  }
  return w;
}

}  // namespace felis::sim
