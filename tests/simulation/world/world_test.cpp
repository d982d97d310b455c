// felis_sim_world: height field interpolation, ground height/normal, meshes, support height.
#include "felis/sim/world.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace felis::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A field sampling z = f(x, y) on [x0, x0 + (nx-1) r] x [y0, ...].
template <class F>
HeightField sampled(double x0, double y0, double r, int nx, int ny, F f) {
  HeightField h;
  h.x_min = x0;
  h.y_min = y0;
  h.resolution = r;
  h.nx = nx;
  h.ny = ny;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) h.z.push_back(f(x0 + r * ix, y0 + r * iy));
  return h;
}

// Signed volume enclosed by a closed, outward-wound triangle mesh (divergence theorem).
double enclosed_volume(const TriangleMesh& m, std::int32_t object) {
  double v = 0;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    if (m.triangle_object[i] != object) continue;
    const auto& t = m.triangles[i];
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

// Height of the mesh surface above (x, y): the highest triangle of `object` containing it.
std::optional<double> mesh_height(const TriangleMesh& m, double x, double y, std::int32_t object) {
  std::optional<double> best;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    if (m.triangle_object[i] != object) continue;
    const auto& t = m.triangles[i];
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-15) continue;
    const double l1 = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
    const double l2 = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
    if (l1 < -1e-9 || l2 < -1e-9 || l1 + l2 > 1 + 1e-9) continue;
    const double z = a.z() + l1 * (b.z() - a.z()) + l2 * (c.z() - a.z());
    if (!best || z > *best) best = z;
  }
  return best;
}

TEST(HeightField, BilinearReproducesBilinearFunctionsExactly) {
  // z = 0.1 + 0.2 x - 0.3 y + 0.05 x y is bilinear: interpolation is exact everywhere inside.
  const auto f = [](double x, double y) { return 0.1 + 0.2 * x - 0.3 * y + 0.05 * x * y; };
  const HeightField h = sampled(-1.0, 2.0, 0.25, 9, 7, f);
  EXPECT_DOUBLE_EQ(h.x_max(), 1.0);
  EXPECT_DOUBLE_EQ(h.y_max(), 3.5);
  for (double x = -1.0; x <= 1.0; x += 0.0371) {
    for (double y = 2.0; y <= 3.5; y += 0.0413) EXPECT_NEAR(h.height(x, y), f(x, y), 1e-12) << x << "," << y;
  }
  // Normal of the bilinear patch: (-dz/dx, -dz/dy, 1) normalised.
  const double x = 0.13, y = 2.77;
  const Eigen::Vector3d n = h.normal(x, y);
  const Eigen::Vector3d expected = Eigen::Vector3d(-(0.2 + 0.05 * y), -(-0.3 + 0.05 * x), 1.0).normalized();
  EXPECT_NEAR((n - expected).norm(), 0.0, 1e-12);
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_GT(n.z(), 0.0);
}

TEST(HeightField, ClampsAtTheBorders) {
  const HeightField h = sampled(0.0, 0.0, 0.5, 3, 3, [](double x, double y) { return x + 10 * y; });
  EXPECT_DOUBLE_EQ(h.height(-5.0, 0.5), h.height(0.0, 0.5));
  EXPECT_DOUBLE_EQ(h.height(7.0, 0.5), h.height(1.0, 0.5));
  EXPECT_DOUBLE_EQ(h.height(0.5, -3.0), 0.5);
  EXPECT_DOUBLE_EQ(h.height(9.0, 9.0), 1.0 + 10.0);
  // Beyond the x border the height is constant along x: the normal has no x component there.
  const Eigen::Vector3d n = h.normal(3.0, 0.5);
  EXPECT_DOUBLE_EQ(n.x(), 0.0);
  EXPECT_NEAR(n.y(), -10.0 / std::sqrt(101.0), 1e-12);
  EXPECT_TRUE(std::isnan(h.height(std::numeric_limits<double>::quiet_NaN(), 0.0)));
}

TEST(Ground, PlaneRisesAlongXBySlope) {
  Ground g;
  EXPECT_DOUBLE_EQ(g.height(3.0, -2.0), 0.0);
  g.slope = 20.0 * kPi / 180.0;
  EXPECT_NEAR(g.height(1.0, 5.0), std::tan(g.slope), 1e-15);
  EXPECT_NEAR(g.height(-2.0, 0.0), -2.0 * std::tan(g.slope), 1e-15);
  const Eigen::Vector3d n = g.normal(0.3, 0.4);
  EXPECT_NEAR(n.norm(), 1.0, 1e-15);
  // The normal is perpendicular to the uphill direction (1, 0, tan).
  EXPECT_NEAR(n.dot(Eigen::Vector3d(1.0, 0.0, std::tan(g.slope))), 0.0, 1e-15);
  EXPECT_LT(n.x(), 0.0);
}

TEST(Ground, HeightFieldKindUsesTheField) {
  Ground g;
  g.kind = Ground::Kind::kHeightField;
  g.field = sampled(0.0, 0.0, 1.0, 2, 2, [](double x, double) { return 0.5 * x; });
  g.slope = 0.3;  // ignored for height fields
  EXPECT_DOUBLE_EQ(g.height(0.5, 0.5), 0.25);
  World w;
  w.ground = g;
  EXPECT_DOUBLE_EQ(w.ground_height(0.5, 0.5), 0.25);
}

TEST(ToMesh, PlaneIsOneQuadThatMatchesTheSlope) {
  World w;
  w.ground.slope = 0.2;
  const TriangleMesh m = to_mesh(w, 0.0, {1.0, -2.0}, 3.0);
  ASSERT_EQ(m.triangles.size(), 2u);
  for (const auto& v : m.vertices) EXPECT_NEAR(v.z(), v.x() * std::tan(0.2), 1e-5);
  for (const auto o : m.triangle_object) EXPECT_EQ(o, -1);
  const auto z = mesh_height(m, 3.5, 0.2, -1);
  ASSERT_TRUE(z);
  EXPECT_NEAR(*z, 3.5 * std::tan(0.2), 1e-5);
  // Normals up.
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    EXPECT_GT(n.z(), 0.0f);
  }
}

TEST(ToMesh, HeightFieldMeshAgreesWithHeightInsideAndOutsideTheField) {
  World w;
  w.ground.kind = Ground::Kind::kHeightField;
  w.ground.field = sampled(0.0, 0.0, 0.1, 11, 8, [](double x, double y) {
    return 0.05 * std::sin(3 * x) + 0.03 * std::cos(4 * y);
  });
  const HeightField& h = w.ground.field;
  // A window that overhangs the field on every side.
  const TriangleMesh m = to_mesh(w, 0.0, {0.4, 0.3}, 1.5);
  for (const auto& v : m.vertices) EXPECT_NEAR(v.z(), h.height(v.x(), v.y()), 1e-6);
  // Bound of the triangle-vs-bilinear difference over this field.
  double bound = 0;
  for (int iy = 0; iy + 1 < h.ny; ++iy)
    for (int ix = 0; ix + 1 < h.nx; ++ix) {
      const auto z = [&](int i, int j) { return h.z[(iy + j) * h.nx + ix + i]; };
      bound = std::max(bound, std::abs(z(0, 0) + z(1, 1) - z(1, 0) - z(0, 1)) / 4.0);
    }
  int checked = 0;
  for (double x = -1.05; x <= 1.85; x += 0.0637) {
    for (double y = -1.15; y <= 1.75; y += 0.0711) {
      const auto z = mesh_height(m, x, y, -1);
      ASSERT_TRUE(z) << "no ground under " << x << "," << y;
      EXPECT_NEAR(*z, h.height(x, y), bound + 1e-6) << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  // Upward normals everywhere.
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    EXPECT_GT(n.z(), 0.0f);
  }
}

TEST(ToMesh, BoxesAreClosedOutwardAndOnlyWhenPresent) {
  World w;
  Box b;
  b.name = "crate";
  b.size = {0.3, 0.2, 0.04};
  b.pose = Eigen::Translation3d(1.0, 0.5, 0.02) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
  b.appears_at = 2.0;
  w.boxes.push_back(b);
  const TriangleMesh before = to_mesh(w, 1.999, {0, 0}, 5);
  EXPECT_EQ(before.triangles.size(), 2u);
  const TriangleMesh after = to_mesh(w, 2.0, {0, 0}, 5);
  ASSERT_EQ(after.triangles.size(), 14u);
  EXPECT_NEAR(enclosed_volume(after, 0), 0.3 * 0.2 * 0.04, 1e-8);
  for (std::size_t i = 0; i < after.triangles.size(); ++i) {
    if (after.triangle_object[i] != 0) continue;
    const auto& t = after.triangles[i];
    const Eigen::Vector3d a = after.vertices[t[0]].cast<double>(), bb = after.vertices[t[1]].cast<double>(),
                          c = after.vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (bb - a).cross(c - a);
    EXPECT_GT(n.dot((a + bb + c) / 3.0 - b.pose.translation()), 0.0);
  }
  // Every corner of the box is a vertex.
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d local((c & 1) ? 0.15 : -0.15, (c & 2) ? 0.1 : -0.1, (c & 4) ? 0.02 : -0.02);
    const Eigen::Vector3d p = b.pose * local;
    double best = 1e9;
    for (const auto& v : after.vertices) best = std::min(best, (v.cast<double>() - p).norm());
    EXPECT_LT(best, 1e-6);
  }
}

TEST(ToMesh, RungsArePrismsTaggedMinusTwoMinusK) {
  World w;
  Rung r;
  r.center = {1.0, 0.0, 0.5};
  r.axis = Eigen::Vector3d::UnitY();
  r.length = 0.455;
  r.radius = 0.015;
  w.rungs = {r, r};
  w.rungs[1].center.z() = 0.68;
  const TriangleMesh m = to_mesh(w, 0.0, {0, 0}, 2);
  const int sides = 12;
  const double prism = sides * std::tan(kPi / sides) * r.radius * r.radius * r.length;  // circumscribed
  EXPECT_NEAR(enclosed_volume(m, -2), prism, 1e-9);
  EXPECT_NEAR(enclosed_volume(m, -3), prism, 1e-9);
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    if (m.triangle_object[i] != -3) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = m.vertices[m.triangles[i][k]].cast<double>();
      EXPECT_LE(std::abs(v.y()), 0.5 * r.length + 1e-6);
      EXPECT_LE(std::hypot(v.x() - 1.0, v.z() - 0.68), r.radius / std::cos(kPi / sides) + 1e-6);
    }
  }
}

TEST(SupportHeight, GroundOrTopOfAPresentBox) {
  World w;
  w.ground.slope = 0.1;
  Box b;
  b.size = {1.0, 1.0, 0.5};
  b.pose = Eigen::Translation3d(2.0, 0.0, 0.25) * Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ());
  b.appears_at = 5.0;
  w.boxes.push_back(b);
  EXPECT_NEAR(support_height(w, 2.0, 0.0, 0.0), 2.0 * std::tan(0.1), 1e-12);
  EXPECT_NEAR(support_height(w, 2.0, 0.0, 5.0), 0.5, 1e-12);
  // The rotated footprint: (2 + 0.7, 0) lies inside the diamond of half-diagonal 0.707.
  EXPECT_NEAR(support_height(w, 2.7, 0.0, 6.0), 0.5, 1e-12);
  EXPECT_NEAR(support_height(w, 2.72, 0.0, 6.0), 2.72 * std::tan(0.1), 1e-12);
  // A tilted box: the top along the vertical line is where it leaves the box.
  Box t;
  t.size = {2.0, 2.0, 0.2};
  t.pose = Eigen::Translation3d(-3.0, 0.0, 1.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
  w.boxes = {t};
  w.ground.slope = 0;
  EXPECT_NEAR(support_height(w, -3.0, 0.0, 0.0), 1.0 + 0.1 / std::cos(0.3), 1e-12);
}

TEST(Validate, RejectsInconsistentWorlds) {
  World w;
  EXPECT_NO_THROW(validate(w));
  w.ground.kind = Ground::Kind::kHeightField;
  w.ground.field.nx = 3;
  w.ground.field.ny = 3;
  w.ground.field.z.assign(8, 0.0);
  try {
    validate(w);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "world: ground.field.z: expected nx * ny = 9 heights, got 8");
  }
  w.ground.field.z.assign(9, 0.0);
  EXPECT_NO_THROW(validate(w));
  Box b;
  b.name = "flat";
  b.size = {0.1, 0.0, 0.1};
  w.boxes.push_back(b);
  try {
    validate(w);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "world: box 'flat': size must be positive, got [0.1, 0, 0.1]");
  }
  w.boxes.clear();
  w.ground.mu_dynamic = 1.2;
  EXPECT_THROW(validate(w), std::invalid_argument);
}

}  // namespace
}  // namespace felis::sim
