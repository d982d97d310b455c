// Contact geometry and the compliant force law (pure functions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "felis/sim/contact_model.h"
#include "felis/sim/worlds.h"

namespace felis::sim {
namespace {

// Flat ground with one 300 x 200 x 40 mm cuboid centred at `center`.
World flat_world_with_cuboid(const Eigen::Vector3d& center, std::optional<double> appears_at = std::nullopt) {
  World w = flat_world();
  Box b;
  b.name = "cuboid";
  b.pose.translation() = center;
  b.size = Eigen::Vector3d(0.3, 0.2, 0.04);
  b.appears_at = appears_at;
  w.boxes.push_back(b);
  return w;
}

TEST(ContactGeometry, SphereOnFlatGroundPenetratesByItsOverlap) {
  const ContactScene scene(flat_world());
  std::vector<ContactHit> hits;
  scene.query(Eigen::Vector3d(0.3, 0.1, 0.018), 0.02, 0.0, hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].depth, 0.002, 1e-15);
  EXPECT_TRUE(hits[0].normal.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(hits[0].point.isApprox(Eigen::Vector3d(0.3, 0.1, -0.002)));
  scene.query(Eigen::Vector3d(0.3, 0.1, 0.021), 0.02, 0.0, hits);
  EXPECT_TRUE(hits.empty());
}

TEST(ContactGeometry, SlopeRisesAlongXWithItsNormal) {
  const double slope = 20 * M_PI / 180;
  const ContactScene scene(slope_world(slope));
  std::vector<ContactHit> hits;
  const double x = 1.0, z = x * std::tan(slope);  // on the surface
  scene.query(Eigen::Vector3d(x, 0, z), 0.02, 0.0, hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].depth, 0.02, 1e-12);
  EXPECT_NEAR(hits[0].normal.x(), -std::sin(slope), 1e-12);
  EXPECT_NEAR(hits[0].normal.z(), std::cos(slope), 1e-12);
}

// Two implementations of the same surface must agree: ours (height and gradient in one pass, on
// the plant's hot path) and the world library's Ground::height / normal.
TEST(ContactGeometry, HeightFieldAgreesWithTheWorldLibrary) {
  RoughTerrainParams p;
  p.seed = 11;
  p.size = 3;
  p.amplitude = 0.05;
  const World w = rough_world(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(w.ground.field.x_min - 0.3, w.ground.field.x_max() + 0.3);
  std::uniform_real_distribution<double> uy(w.ground.field.y_min - 0.3, w.ground.field.y_max() + 0.3);
  for (int i = 0; i < 2000; ++i) {
    const double x = ux(rng), y = uy(rng);
    Eigen::Vector2d g;
    const double h = height_field_height(w.ground.field, x, y, &g);
    EXPECT_NEAR(h, w.ground.height(x, y), 1e-12);
    const Eigen::Vector3d n = Eigen::Vector3d(-g.x(), -g.y(), 1).normalized();
    EXPECT_LT((n - w.ground.normal(x, y)).norm(), 1e-9) << x << " " << y;
  }
}

TEST(ContactGeometry, SphereOnHeightFieldUsesTheLocalSurface) {
  World w = flat_world();
  w.ground.kind = Ground::Kind::kHeightField;
  HeightField& f = w.ground.field;
  f.x_min = -1;
  f.y_min = -1;
  f.resolution = 0.1;
  f.nx = f.ny = 21;
  f.z.resize(f.nx * f.ny);
  const double slope = 0.2;  // z = 0.2 x: a tilted plane sampled exactly
  for (int iy = 0; iy < f.ny; ++iy) {
    for (int ix = 0; ix < f.nx; ++ix) f.z[iy * f.nx + ix] = slope * (f.x_min + ix * f.resolution);
  }
  const ContactScene scene(w);
  std::vector<ContactHit> hits;
  const Eigen::Vector3d n = Eigen::Vector3d(-slope, 0, 1).normalized();
  const Eigen::Vector3d c = Eigen::Vector3d(0.33, 0.2, slope * 0.33) + 0.015 * n;
  scene.query(c, 0.02, 0.0, hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].depth, 0.005, 1e-12);
  EXPECT_LT((hits[0].normal - n).norm(), 1e-12);
}

TEST(ContactGeometry, BoxesCountFromTheirAppearanceOnRisingOutOfTheGroundOverAQuarterSecond) {
  const ContactScene scene(flat_world_with_cuboid(Eigen::Vector3d(1, 0, 0.02), 2.0));
  std::vector<ContactHit> hits;
  const Eigen::Vector3d on_top(1.05, 0.02, 0.055);  // 5 mm into the top face
  scene.query(on_top, 0.02, 1.9, hits);
  EXPECT_TRUE(hits.empty());
  scene.query(on_top, 0.02, 2.25, hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].geometry.kind, GeometryId::Kind::kBox);
  EXPECT_EQ(hits[0].geometry.index, 0);
  EXPECT_NEAR(hits[0].depth, 0.005, 1e-12);
  EXPECT_TRUE(hits[0].normal.isApprox(Eigen::Vector3d::UnitZ()));
  // A foot standing where it appears: the top face comes up under it, never a side face, and
  // the penetration grows with the rise (a sudden 4 cm one threw the robot, #22 item 7).
  const Eigen::Vector3d foot(1.1, 0.05, 0.02);  // touching the ground
  double before = 0;
  for (double t = 2.0; t <= 2.3; t += 0.025) {
    scene.query(foot, 0.02, t, hits);
    double depth = 0;
    for (const auto& h : hits)
      if (h.geometry.kind == GeometryId::Kind::kBox) {
        EXPECT_TRUE(h.normal.isApprox(Eigen::Vector3d::UnitZ())) << "t = " << t;
        depth = h.depth;
      }
    const double rise = std::clamp((t - 2.0) / 0.25, 0.0, 1.0) * 0.04;
    EXPECT_NEAR(depth, rise, 1e-9) << "t = " << t;
    EXPECT_GE(depth, before - 1e-12);
    before = depth;
  }
}

TEST(ContactGeometry, AMovedBoxTouchesAtItsNewPoseOnly) {
  ContactScene scene(flat_world_with_cuboid(Eigen::Vector3d(0, 0, 0.02)));
  Eigen::Isometry3d moved = Eigen::Translation3d(2, 1, 0.02) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  scene.move_box(0, moved);
  std::vector<ContactHit> hits;
  scene.query(Eigen::Vector3d(0, 0, 0.055), 0.02, 1.0, hits);
  EXPECT_TRUE(hits.empty());
  // Turned a quarter: its 0.3 m length now lies along y, so (2, 1.12) is on it and (2.12, 1) not.
  scene.query(Eigen::Vector3d(2, 1.12, 0.055), 0.02, 1.0, hits);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].geometry.kind, GeometryId::Kind::kBox);
  EXPECT_NEAR(hits[0].depth, 0.005, 1e-12);
  scene.query(Eigen::Vector3d(2.12, 1, 0.055), 0.02, 1.0, hits);
  EXPECT_TRUE(hits.empty());
}

TEST(ContactGeometry, SphereAgainstABoxEdgeAndFromInside) {
  const Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d half(0.1, 0.1, 0.1);
  ContactHit hit;
  // Near the edge x = y = 0.1: closest point is on the edge, normal diagonal.
  const Eigen::Vector3d c(0.1 + 0.01, 0.1 + 0.01, 0);
  ASSERT_TRUE(sphere_on_box(pose, pose.linear(), half, c, 0.02, hit));
  EXPECT_NEAR(hit.depth, 0.02 - std::sqrt(2) * 0.01, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d(1, 1, 0).normalized()));
  // Centre inside, 1 cm under the top face: pushed out through the top.
  ASSERT_TRUE(sphere_on_box(pose, pose.linear(), half, Eigen::Vector3d(0, 0, 0.09), 0.02, hit));
  EXPECT_NEAR(hit.depth, 0.03, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(ContactGeometry, SphereOnARungAndBeyondItsEnd) {
  Rung r;
  r.center = Eigen::Vector3d(0, 0, 0.5);
  r.axis = Eigen::Vector3d::UnitY();
  r.length = 0.455;
  r.radius = 0.015;
  ContactHit hit;
  ASSERT_TRUE(sphere_on_rung(r, Eigen::Vector3d(0, 0.1, 0.5 + 0.015 + 0.018), 0.02, hit));
  EXPECT_NEAR(hit.depth, 0.002, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(sphere_on_rung(r, Eigen::Vector3d(0, 0.3, 0.5 + 0.03), 0.02, hit));  // past the end
  ASSERT_TRUE(sphere_on_rung(r, Eigen::Vector3d(0, 0.2275 + 0.015, 0.5), 0.02, hit));  // end face
  EXPECT_NEAR(hit.depth, 0.005, 1e-12);
  EXPECT_TRUE(hit.normal.isApprox(Eigen::Vector3d::UnitY()));
}

ContactHit ground_hit(double depth) {
  ContactHit h;
  h.depth = depth;
  h.normal = Eigen::Vector3d::UnitZ();
  h.point = Eigen::Vector3d(0, 0, -depth);
  return h;
}

TEST(ContactForceLaw, NormalForceIsHuntCrossleyAndNeverPulls) {
  ContactLaw law;
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  const ContactForce still = contact_force(law, 0.9, 0.7, ground_hit(1e-3), Eigen::Vector3d::Zero(), z, true, nullptr);
  EXPECT_NEAR(still.normal, law.stiffness * std::pow(1e-3, 1.5), 1e-9);
  const ContactForce pressing = contact_force(law, 0.9, 0.7, ground_hit(1e-3), Eigen::Vector3d(0, 0, -0.1), z, true, nullptr);
  EXPECT_NEAR(pressing.normal, still.normal * (1 + 1.5 * law.dissipation * 0.1), 1e-9);
  const ContactForce leaving = contact_force(law, 0.9, 0.7, ground_hit(1e-3), Eigen::Vector3d(0, 0, 10.0), z, true, nullptr);
  EXPECT_EQ(leaving.normal, 0.0);
  EXPECT_EQ(leaving.force.norm(), 0.0);
}

TEST(ContactForceLaw, StictionSpringHoldsAndIntegratesTheSlip) {
  ContactLaw law;
  const ContactHit hit = ground_hit(1e-3);
  const double fn = law.stiffness * std::pow(1e-3, 1.5);  // ~12.6 N
  Eigen::Vector3d rate;
  // A small deflection: the spring force opposes it, below the cap.
  const Eigen::Vector3d z(1e-4, 0, 0);
  const ContactForce f = contact_force(law, 0.9, 0.7, hit, Eigen::Vector3d::Zero(), z, true, &rate);
  EXPECT_NEAR(f.force.x(), -law.tangential_stiffness * 1e-4, 1e-12);
  EXPECT_FALSE(f.sliding);
  // Sticking: dz/dt is the tangential velocity.
  contact_force(law, 0.9, 0.7, hit, Eigen::Vector3d(0, 1e-3, 0), z, true, &rate);
  EXPECT_NEAR(rate.y(), 1e-3, 1e-15);
  EXPECT_NEAR(rate.x(), 0.0, 1e-15);
  // Past the cap: force at mu fn, deflection does not grow further along the slip.
  const Eigen::Vector3d big(0.01, 0, 0);
  const ContactForce s = contact_force(law, 0.9, 0.7, hit, Eigen::Vector3d(0.5, 0, 0), big, true, &rate);
  EXPECT_TRUE(s.sliding);
  EXPECT_NEAR(s.force.head<2>().norm(), 0.7 * fn, 1e-6 * fn);  // sliding: dynamic coefficient
  EXPECT_LT(rate.x(), 0.0);  // over the cap: gives way
}

TEST(ContactForceLaw, FrictionNeverExceedsMuTimesTheNormalForce) {
  ContactLaw law;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 1000; ++i) {
    const ContactHit hit = ground_hit(0.004 * (u(rng) + 1.01) / 2);
    const Eigen::Vector3d v(u(rng), u(rng), 0.1 * u(rng));
    const Eigen::Vector3d z = 0.002 * Eigen::Vector3d(u(rng), u(rng), 0);
    const ContactForce f = contact_force(law, 0.9, 0.7, hit, v, z, true, nullptr);
    EXPECT_LE(f.force.head<2>().norm(), 0.9 * f.normal * (1 + 1e-12));
    EXPECT_GE(f.normal, 0.0);
  }
}

}  // namespace
}  // namespace felis::sim
