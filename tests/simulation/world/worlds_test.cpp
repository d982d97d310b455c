// The worlds of the thesis: slopes, rough terrain, sudden obstacles, planning terrain, ladder.
#include "felis/sim/worlds.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "felis/sim/random.h"

namespace felis::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::vector<Eigen::Vector3d> corners(const Box& b) {
  std::vector<Eigen::Vector3d> out;
  for (int c = 0; c < 8; ++c) {
    out.push_back(b.pose * Eigen::Vector3d((c & 1) ? 0.5 * b.size.x() : -0.5 * b.size.x(),
                                           (c & 2) ? 0.5 * b.size.y() : -0.5 * b.size.y(),
                                           (c & 4) ? 0.5 * b.size.z() : -0.5 * b.size.z()));
  }
  return out;
}

double max_slope(const HeightField& h) {
  double s = 0;
  for (int iy = 0; iy < h.ny; ++iy)
    for (int ix = 0; ix < h.nx; ++ix) s = std::max(s, std::acos(h.normal(h.x_min + h.resolution * (ix + 0.5),
                                                                          h.y_min + h.resolution * (iy + 0.5)).z()));
  return s;
}

TEST(Slope, AcceptsUpToTwentyDegreesEitherWay) {
  EXPECT_NEAR(slope_world(20 * kDeg).ground.height(1.0, 0.0), std::tan(20 * kDeg), 1e-15);
  EXPECT_NEAR(slope_world(-20 * kDeg).ground.height(1.0, 0.0), -std::tan(20 * kDeg), 1e-15);
  try {
    slope_world(21 * kDeg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "slope_world: angle: 21 deg out of range [-20, 20] deg");
  }
  EXPECT_EQ(flat_world().ground.kind, Ground::Kind::kPlane);
  EXPECT_EQ(flat_world().ground.slope, 0.0);
}

TEST(Rough, DeterministicFromTheSeedAndWithinTheAmplitude) {
  RoughTerrainParams p;
  p.seed = 7;
  p.amplitude = 0.04;
  const HeightField a = rough_height_field(p), b = rough_height_field(p);
  EXPECT_EQ(a.z, b.z);  // bit for bit
  p.seed = 8;
  const HeightField c = rough_height_field(p);
  EXPECT_NE(a.z, c.z);
  EXPECT_EQ(a.nx, 241);
  EXPECT_EQ(a.ny, 241);
  EXPECT_DOUBLE_EQ(a.x_min, 4.0 - 6.0);
  EXPECT_DOUBLE_EQ(a.x_max(), 4.0 + 6.0);
  double peak = 0, sum = 0;
  for (double z : a.z) {
    peak = std::max(peak, std::abs(z));
    sum += z;
  }
  EXPECT_LE(peak, 0.04 + 1e-12);
  EXPECT_GT(peak, 0.6 * 0.04);                  // really rough
  EXPECT_LT(std::abs(sum / a.z.size()), 0.01);  // about zero mean
  // The start disc is flat.
  for (double r = 0; r <= 0.5; r += 0.05) {
    EXPECT_DOUBLE_EQ(a.height(r, 0.0), 0.0);
    EXPECT_DOUBLE_EQ(a.height(0.0, -r), 0.0);
  }
  EXPECT_NE(a.height(3.0, 1.0), 0.0);
  // Smooth: walkable slopes for a 4 cm amplitude.
  EXPECT_LT(max_slope(a), 25 * kDeg);
  EXPECT_GT(max_slope(a), 3 * kDeg);
  EXPECT_NO_THROW(validate(rough_world(p)));
}

TEST(Rough, RejectsOutOfRangeParameters) {
  RoughTerrainParams p;
  p.amplitude = 0.7;
  try {
    rough_height_field(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "rough_world: amplitude: 0.7 out of range [0, 0.5]");
  }
  p = {};
  p.octaves = 0;
  EXPECT_THROW(rough_height_field(p), std::invalid_argument);
  p = {};
  p.amplitude = 0;
  for (double z : rough_height_field(p).z) EXPECT_EQ(z, 0.0);
}

TEST(SuddenObstacles, TheFiveCuboidsOfTheThesis) {
  const auto& cat = sudden_obstacle_catalogue();
  ASSERT_EQ(cat.size(), 5u);
  const double mm[5][3] = {{700, 230, 40}, {300, 200, 40}, {500, 140, 45}, {200, 100, 50}, {600, 200, 45}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR((cat[i].size - Eigen::Vector3d(mm[i][0], mm[i][1], mm[i][2]) / 1000.0).norm(), 0.0, 1e-15);
    EXPECT_EQ(find_cuboid(cat[i].name), &cat[i]);
  }
  EXPECT_EQ(find_cuboid("cuboid_1x1x1"), nullptr);
  EXPECT_THROW(sudden_obstacle(Ground{}, "box", 0, 0, 0), std::invalid_argument);
}

TEST(SuddenObstacles, RestOnFlatGroundAcrossThePath) {
  const World w = flat_world();
  const Box b = sudden_obstacle(w.ground, "cuboid_700x230x40", 1.5, 0.1, kPi / 2, 2.6);
  EXPECT_EQ(b.name, "cuboid_700x230x40");
  EXPECT_FALSE(b.is_present(2.5));
  EXPECT_TRUE(b.is_present(2.6));
  double zmin = 1e9, zmax = -1e9, ymin = 1e9, ymax = -1e9, xmin = 1e9, xmax = -1e9;
  for (const auto& c : corners(b)) {
    zmin = std::min(zmin, c.z());
    zmax = std::max(zmax, c.z());
    ymin = std::min(ymin, c.y());
    ymax = std::max(ymax, c.y());
    xmin = std::min(xmin, c.x());
    xmax = std::max(xmax, c.x());
  }
  EXPECT_NEAR(zmin, 0.0, 1e-12);
  EXPECT_NEAR(zmax, 0.04, 1e-12);
  // yaw 90 deg: the 700 mm length lies across the path (along y), 230 mm along x.
  EXPECT_NEAR(ymax - ymin, 0.70, 1e-12);
  EXPECT_NEAR(xmax - xmin, 0.23, 1e-12);
  EXPECT_NEAR(0.5 * (xmin + xmax), 1.5, 1e-12);
}

TEST(SuddenObstacles, LieFlatOnASlope) {
  const World w = slope_world(20 * kDeg);
  const Box b = sudden_obstacle(w.ground, "cuboid_500x140x45", 2.0, -0.3, kPi / 2);
  const Eigen::Vector3d n = w.ground.normal(0, 0);
  EXPECT_NEAR((b.pose.linear().col(2) - n).norm(), 0.0, 1e-12);
  int on_ground = 0;
  for (const auto& c : corners(b)) {
    const double above = (c.z() - w.ground.height(c.x(), c.y())) * std::cos(20 * kDeg);  // normal distance
    if (std::abs(above) < 1e-12) ++on_ground;
    else EXPECT_NEAR(above, 0.045, 1e-12);
  }
  EXPECT_EQ(on_ground, 4);
}

TEST(Planning, TwelveByTwelveUnitsWithTheThesisFeatures) {
  const World w = planning_world();
  validate(w);
  const HeightField& h = w.ground.field;
  EXPECT_DOUBLE_EQ(h.x_min, 0.0);
  EXPECT_DOUBLE_EQ(h.y_min, 0.0);
  EXPECT_NEAR(h.x_max(), 6.0, 1e-12);
  EXPECT_NEAR(h.y_max(), 6.0, 1e-12);
  EXPECT_EQ(planning_world().ground.field.z, h.z);  // deterministic
  const double u = 0.5;
  const auto at = [&](double gu, double gv) { return h.height(gu * u, gv * u); };
  EXPECT_NEAR(at(3, 3), 0.25, 0.03);     // gentle hill
  EXPECT_NEAR(at(8.5, 8), 0.60, 0.03);   // steep hill
  EXPECT_NEAR(at(10, 4.5), -0.20, 0.03); // basin
  EXPECT_NEAR(at(2, 6), 0.30, 0.03);     // ridge
  EXPECT_NEAR(at(6.5, 2.75), 0.15, 0.03);// mesa
  EXPECT_LT(std::abs(at(9.5, 6)), 0.06); // the pass east of the ridge
  // Start and target points of Th. 4.2.4.1 are inside the map on low ground.
  const double points[6][2] = {{0.5, 11}, {11, 1}, {0.2, 7}, {6.5, 11.5}, {11.2, 9}, {7, 1}};
  for (const auto& p : points) {
    EXPECT_LE(p[0] * u, h.x_max());
    EXPECT_LE(p[1] * u, h.y_max());
    EXPECT_LT(std::abs(at(p[0], p[1])), 0.1) << p[0] << "," << p[1];
  }
  // The gentle hill is walkable, the steep one is not.
  const auto slope_at = [&](double gu, double gv) { return std::acos(h.normal(gu * u, gv * u).z()); };
  double gentle = 0, steep = 0;
  for (double r = 0; r < 3; r += 0.05) {
    gentle = std::max(gentle, slope_at(3 + r, 3));
    steep = std::max(steep, slope_at(8.5 + r, 8));
  }
  EXPECT_LT(gentle, 14 * kDeg);
  EXPECT_GT(steep, 35 * kDeg);
}

TEST(Ladder, FourRungs180mmApartTopAt710mmNoHandrail) {
  const World w = ladder_world();
  validate(w);
  ASSERT_EQ(w.rungs.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(w.rungs[k].name, "rung_" + std::to_string(k + 1));
    EXPECT_NEAR(w.rungs[k].center.z(), 0.71 - 0.18 * (3 - k), 1e-12);
    EXPECT_DOUBLE_EQ(w.rungs[k].length, 0.455);
    EXPECT_DOUBLE_EQ(w.rungs[k].center.x(), 1.0);
    EXPECT_NEAR(w.rungs[k].axis.dot(Eigen::Vector3d::UnitY()), 1.0, 1e-15);
  }
  // Upper floor: top at 710 mm, behind the rungs.
  EXPECT_NEAR(support_height(w, 1.5, 0.0, 0.0), 0.71, 1e-12);
  EXPECT_NEAR(support_height(w, 0.5, 0.0, 0.0), 0.0, 1e-12);
  // No handrail: nothing rises above the top rung.
  const TriangleMesh m = to_mesh(w, 0.0, {0, 0}, 5);
  float top = -1;
  for (const auto& v : m.vertices) top = std::max(top, v.z());
  EXPECT_NEAR(top, 0.71 + 0.015, 1e-6);
  // Stiles hold the rung ends.
  int stiles = 0;
  for (const Box& b : w.boxes) {
    if (b.name.rfind("ladder_stile", 0) == 0) {
      ++stiles;
      EXPECT_NEAR(std::abs(b.pose.translation().y()) - 0.5 * b.size.y(), 0.455 / 2, 1e-12);
    }
  }
  EXPECT_EQ(stiles, 2);
  LadderParams p;
  p.top_height = 0.5;  // four rungs 0.18 apart do not fit under 0.5 m
  EXPECT_THROW(ladder_world(p), std::invalid_argument);
}

TEST(Random, DeterministicAndNormal) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.next(), b.next());
  EXPECT_NE(a.next(), c.next());
  Rng r(derive_seed(1, 2, 3));
  const int n = 200000;
  double sum = 0, sq = 0, tail = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sq += x * x;
    if (std::abs(x) > 2.0) ++tail;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.015);
  EXPECT_NEAR(tail / n, 0.0455, 0.003);  // P(|x| > 2)
  double u = 0;
  for (int i = 0; i < n; ++i) u += r.uniform();
  EXPECT_NEAR(u / n, 0.5, 0.003);
  EXPECT_NE(derive_seed(1, 2), derive_seed(1, 3));
}

}  // namespace
}  // namespace felis::sim
