#include "felis/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace felis::sim {

namespace {

// Position of (x, y) in the sample grid: cell (ix, iy), fractions (fx, fy) in [0, 1], and
// whether the point lies outside the field along an axis (the height is then clamped, constant
// along that axis).
struct GridPoint {
  int ix = 0, iy = 0;
  double fx = 0, fy = 0;
  bool outside_x = false, outside_y = false;
};

void locate_axis(double u, int n, int& i, double& f, bool& outside) {
  outside = false;
  if (u < 0) {
    u = 0;
    outside = true;
  } else if (u > n - 1) {
    u = n - 1;
    outside = true;
  }
  if (n < 2) {
    i = 0;
    f = 0;
    return;
  }
  i = std::min(static_cast<int>(std::floor(u)), n - 2);
  f = u - i;
}

GridPoint locate(const HeightField& h, double x, double y) {
  GridPoint g;
  locate_axis((x - h.x_min) / h.resolution, h.nx, g.ix, g.fx, g.outside_x);
  locate_axis((y - h.y_min) / h.resolution, h.ny, g.iy, g.fy, g.outside_y);
  return g;
}

// Sample (ix, iy) clamped into the field.
double sample(const HeightField& h, int ix, int iy) {
  ix = std::clamp(ix, 0, h.nx - 1);
  iy = std::clamp(iy, 0, h.ny - 1);
  return h.z[static_cast<std::size_t>(iy) * h.nx + ix];
}

bool usable(const HeightField& h) {
  return h.nx > 0 && h.ny > 0 && h.z.size() >= static_cast<std::size_t>(h.nx) * h.ny &&
         h.resolution > 0;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

[[noreturn]] void invalid(const std::string& what, const std::string& problem) {
  throw std::invalid_argument("world: " + what + ": " + problem);
}

// Appends triangle (a, b, c), wound so that its normal points along `outward`.
void add_triangle(TriangleMesh& m, int a, int b, int c, const Eigen::Vector3f& outward,
                  std::int32_t object) {
  const Eigen::Vector3f n = (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
  if (n.dot(outward) < 0) std::swap(b, c);
  m.triangles.emplace_back(a, b, c);
  m.triangle_object.push_back(object);
}

int add_vertex(TriangleMesh& m, const Eigen::Vector3d& p) {
  m.vertices.push_back(p.cast<float>());
  return static_cast<int>(m.vertices.size()) - 1;
}

// Grid lines along one axis for the window [w0, w1]: the window edges where they lie outside the
// field, and every sample line of the cells the window touches. `index` is the sample index of
// each line (clamped for lines outside the field).
void grid_lines(double w0, double w1, double origin, double res, int n, std::vector<double>& pos,
                std::vector<int>& index) {
  const double last = origin + res * (n - 1);
  if (w0 < origin) {
    pos.push_back(w0);
    index.push_back(0);
  }
  const int i0 = std::clamp(static_cast<int>(std::floor((w0 - origin) / res)), 0, n - 1);
  const int i1 = std::clamp(static_cast<int>(std::ceil((w1 - origin) / res)), 0, n - 1);
  for (int i = i0; i <= i1; ++i) {
    pos.push_back(origin + res * i);
    index.push_back(i);
  }
  if (w1 > last) {
    pos.push_back(w1);
    index.push_back(n - 1);
  }
}

}  // namespace

double HeightField::height(double x, double y) const {
  if (!usable(*this) || std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
  const GridPoint g = locate(*this, x, y);
  const double z00 = sample(*this, g.ix, g.iy), z10 = sample(*this, g.ix + 1, g.iy);
  const double z01 = sample(*this, g.ix, g.iy + 1), z11 = sample(*this, g.ix + 1, g.iy + 1);
  return (1 - g.fy) * ((1 - g.fx) * z00 + g.fx * z10) + g.fy * ((1 - g.fx) * z01 + g.fx * z11);
}

Eigen::Vector3d HeightField::normal(double x, double y) const {
  if (!usable(*this) || std::isnan(x) || std::isnan(y)) return Eigen::Vector3d::UnitZ();
  const GridPoint g = locate(*this, x, y);
  const double z00 = sample(*this, g.ix, g.iy), z10 = sample(*this, g.ix + 1, g.iy);
  const double z01 = sample(*this, g.ix, g.iy + 1), z11 = sample(*this, g.ix + 1, g.iy + 1);
  // Gradient of the bilinear patch; zero across a border beyond which heights are clamped.
  double dzdx = ((1 - g.fy) * (z10 - z00) + g.fy * (z11 - z01)) / resolution;
  double dzdy = ((1 - g.fx) * (z01 - z00) + g.fx * (z11 - z10)) / resolution;
  if (g.outside_x || nx < 2) dzdx = 0;
  if (g.outside_y || ny < 2) dzdy = 0;
  return Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized();
}

double Ground::height(double x, double y) const {
  if (kind == Kind::kHeightField) return field.height(x, y);
  return x * std::tan(slope);
}

Eigen::Vector3d Ground::normal(double x, double y) const {
  if (kind == Kind::kHeightField) return field.normal(x, y);
  return Eigen::Vector3d(-std::sin(slope), 0.0, std::cos(slope));
}

void append_ground_mesh(const Ground& ground, const Eigen::Vector2d& center, double extent,
                        TriangleMesh& mesh, std::int32_t object) {
  if (!(extent > 0) || !center.allFinite()) {
    throw std::invalid_argument("append_ground_mesh: extent must be > 0 and center finite, got extent " +
                                fmt(extent));
  }
  const Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  const double x0 = center.x() - extent, x1 = center.x() + extent;
  const double y0 = center.y() - extent, y1 = center.y() + extent;
  if (ground.kind == Ground::Kind::kPlane) {
    const int a = add_vertex(mesh, {x0, y0, ground.height(x0, y0)});
    const int b = add_vertex(mesh, {x1, y0, ground.height(x1, y0)});
    const int c = add_vertex(mesh, {x1, y1, ground.height(x1, y1)});
    const int d = add_vertex(mesh, {x0, y1, ground.height(x0, y1)});
    add_triangle(mesh, a, b, c, up, object);
    add_triangle(mesh, a, c, d, up, object);
    return;
  }
  const HeightField& h = ground.field;
  if (!usable(h)) throw std::invalid_argument("append_ground_mesh: height field is empty or inconsistent");
  std::vector<double> xs, ys;
  std::vector<int> ixs, iys;
  grid_lines(x0, x1, h.x_min, h.resolution, h.nx, xs, ixs);
  grid_lines(y0, y1, h.y_min, h.resolution, h.ny, ys, iys);
  const int cols = static_cast<int>(xs.size()), rows = static_cast<int>(ys.size());
  const int base = static_cast<int>(mesh.vertices.size());
  mesh.vertices.reserve(mesh.vertices.size() + static_cast<std::size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      mesh.vertices.emplace_back(static_cast<float>(xs[i]), static_cast<float>(ys[j]),
                                 static_cast<float>(sample(h, ixs[i], iys[j])));
    }
  }
  mesh.triangles.reserve(mesh.triangles.size() + 2 * static_cast<std::size_t>(cols - 1) * (rows - 1));
  for (int j = 0; j + 1 < rows; ++j) {
    for (int i = 0; i + 1 < cols; ++i) {
      const int v00 = base + j * cols + i, v10 = v00 + 1, v01 = v00 + cols, v11 = v01 + 1;
      // Counter-clockwise seen from above: normals up. The grid is monotone in x and y, so the
      // winding is known without a test.
      mesh.triangles.emplace_back(v00, v10, v11);
      mesh.triangles.emplace_back(v00, v11, v01);
      mesh.triangle_object.push_back(object);
      mesh.triangle_object.push_back(object);
    }
  }
}

void append_box_mesh(const Box& box, std::int32_t object, TriangleMesh& mesh) {
  const Eigen::Vector3d half = 0.5 * box.size;
  const int base = static_cast<int>(mesh.vertices.size());
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d local((c & 1) ? half.x() : -half.x(), (c & 2) ? half.y() : -half.y(),
                                (c & 4) ? half.z() : -half.z());
    add_vertex(mesh, box.pose * local);
  }
  const Eigen::Matrix3d r = box.pose.linear();
  // Each face: the axis it is normal to, its side, and its four corners in cyclic order.
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const int fixed = side << axis;
      const int q[4] = {fixed, fixed | (1 << a1), fixed | (1 << a1) | (1 << a2), fixed | (1 << a2)};
      const Eigen::Vector3f outward = (r.col(axis) * (side ? 1.0 : -1.0)).cast<float>();
      add_triangle(mesh, base + q[0], base + q[1], base + q[2], outward, object);
      add_triangle(mesh, base + q[0], base + q[2], base + q[3], outward, object);
    }
  }
}

void append_rung_mesh(const Rung& rung, std::int32_t object, TriangleMesh& mesh, int sides) {
  if (sides < 3) throw std::invalid_argument("append_rung_mesh: sides must be >= 3, got " + std::to_string(sides));
  const Eigen::Vector3d axis = rung.axis.normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  const Eigen::Vector3d end[2] = {rung.center - 0.5 * rung.length * axis,
                                  rung.center + 0.5 * rung.length * axis};
  // Circumscribed about the true cylinder, faces (not edges) centred on +-u, +-v: the prism's
  // flat faces touch the cylinder, so its extreme points (front, top) are the cylinder's.
  const double pi = 3.14159265358979323846;
  const double corner = rung.radius / std::cos(pi / sides);
  const int base = static_cast<int>(mesh.vertices.size());
  for (int e = 0; e < 2; ++e) {
    for (int k = 0; k < sides; ++k) {
      const double th = 2.0 * pi * (k - 0.5) / sides;
      add_vertex(mesh, end[e] + corner * (std::cos(th) * u + std::sin(th) * v));
    }
  }
  const int c0 = add_vertex(mesh, end[0]), c1 = add_vertex(mesh, end[1]);
  for (int k = 0; k < sides; ++k) {
    const int k1 = (k + 1) % sides;
    const double th = 2.0 * pi * k / sides;
    const Eigen::Vector3f out = (std::cos(th) * u + std::sin(th) * v).cast<float>();
    add_triangle(mesh, base + k, base + k1, base + sides + k1, out, object);
    add_triangle(mesh, base + k, base + sides + k1, base + sides + k, out, object);
    add_triangle(mesh, c0, base + k, base + k1, (-axis).cast<float>(), object);
    add_triangle(mesh, c1, base + sides + k, base + sides + k1, axis.cast<float>(), object);
  }
}

TriangleMesh to_mesh(const World& world, double t, const Eigen::Vector2d& center, double extent) {
  TriangleMesh mesh;
  append_ground_mesh(world.ground, center, extent, mesh, -1);
  for (std::size_t i = 0; i < world.boxes.size(); ++i) {
    if (world.boxes[i].is_present(t)) append_box_mesh(world.boxes[i], static_cast<std::int32_t>(i), mesh);
  }
  for (std::size_t k = 0; k < world.rungs.size(); ++k) {
    append_rung_mesh(world.rungs[k], -2 - static_cast<std::int32_t>(k), mesh);
  }
  return mesh;
}

double support_height(const World& world, double x, double y, double t) {
  double best = world.ground.height(x, y);
  for (const Box& b : world.boxes) {
    if (!b.is_present(t)) continue;
    // The vertical line (x, y, s) in the box frame: p + s d; slab test against +-size/2.
    const Eigen::Matrix3d rt = b.pose.linear().transpose();
    const Eigen::Vector3d p = rt * (Eigen::Vector3d(x, y, 0.0) - b.pose.translation());
    const Eigen::Vector3d d = rt.col(2);
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      const double half = 0.5 * b.size[a];
      if (std::abs(d[a]) < 1e-12) {
        miss = std::abs(p[a]) > half;
        continue;
      }
      double s0 = (-half - p[a]) / d[a], s1 = (half - p[a]) / d[a];
      if (s0 > s1) std::swap(s0, s1);
      lo = std::max(lo, s0);
      hi = std::min(hi, s1);
      miss = lo > hi;
    }
    if (!miss) best = std::max(best, hi);
  }
  return best;
}

void validate(const World& world) {
  const Ground& g = world.ground;
  if (!(g.mu_static >= 0) || !(g.mu_dynamic >= 0) || g.mu_dynamic > g.mu_static) {
    invalid("ground", "friction must satisfy 0 <= mu_dynamic <= mu_static, got mu_static " + fmt(g.mu_static) +
                          ", mu_dynamic " + fmt(g.mu_dynamic));
  }
  if (g.kind == Ground::Kind::kPlane) {
    if (!(std::abs(g.slope) < 0.5 * 3.14159265358979323846)) {
      invalid("ground.slope", "expected |slope| < pi/2 rad, got " + fmt(g.slope));
    }
  } else {
    const HeightField& h = g.field;
    if (h.nx < 2 || h.ny < 2) {
      invalid("ground.field", "expected at least 2 x 2 samples, got " + std::to_string(h.nx) + " x " +
                                  std::to_string(h.ny));
    }
    if (h.z.size() != static_cast<std::size_t>(h.nx) * h.ny) {
      invalid("ground.field.z", "expected nx * ny = " + std::to_string(static_cast<std::size_t>(h.nx) * h.ny) +
                                    " heights, got " + std::to_string(h.z.size()));
    }
    if (!(h.resolution > 0) || !std::isfinite(h.resolution)) {
      invalid("ground.field.resolution", "expected > 0, got " + fmt(h.resolution));
    }
    if (!std::isfinite(h.x_min) || !std::isfinite(h.y_min)) invalid("ground.field", "origin is not finite");
    for (std::size_t i = 0; i < h.z.size(); ++i) {
      if (!std::isfinite(h.z[i])) invalid("ground.field.z[" + std::to_string(i) + "]", "not finite");
    }
  }
  for (const Box& b : world.boxes) {
    const std::string what = "box '" + b.name + "'";
    if (!(b.size.array() > 0).all() || !b.size.allFinite()) {
      invalid(what, "size must be positive, got [" + fmt(b.size.x()) + ", " + fmt(b.size.y()) + ", " +
                        fmt(b.size.z()) + "]");
    }
    if (!b.pose.matrix().allFinite()) invalid(what, "pose is not finite");
    const double ortho = (b.pose.linear().transpose() * b.pose.linear() - Eigen::Matrix3d::Identity()).norm();
    if (ortho > 1e-6) invalid(what, "pose rotation is not orthonormal (error " + fmt(ortho) + ")");
    if (b.appears_at && !std::isfinite(*b.appears_at)) invalid(what, "appears_at is not finite");
  }
  for (const Rung& r : world.rungs) {
    const std::string what = "rung '" + r.name + "'";
    if (!(r.length > 0) || !(r.radius > 0)) {
      invalid(what, "length and radius must be > 0, got " + fmt(r.length) + ", " + fmt(r.radius));
    }
    if (!r.center.allFinite()) invalid(what, "center is not finite");
    if (std::abs(r.axis.norm() - 1.0) > 1e-6) invalid(what, "axis must be a unit vector, norm " + fmt(r.axis.norm()));
  }
}

}  // namespace felis::sim
