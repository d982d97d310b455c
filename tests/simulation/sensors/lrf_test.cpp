// The dual LRF: scan geometry, a wall at the right range, tilt and de-skew, REP-117 encoding,
// noise per Table A.4, determinism.
#include "felis/sim/lrf.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "felis/sim/worlds.h"

namespace felis::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

LrfParams exact() {
  LrfParams p;
  p.sigma_near = 0;
  p.sigma_far_fraction = 0;
  return p;
}

// A wall whose face is the plane x = face_x, 6 m wide, 3 m tall.
World walled(double face_x) {
  World w = flat_world();
  Box b;
  b.name = "wall";
  b.size = {0.3, 6.0, 3.0};
  b.pose = Eigen::Isometry3d(Eigen::Translation3d(face_x + 0.15, 0.0, 1.5));
  w.boxes.push_back(b);
  return w;
}

LrfInput base_at(double height) {
  LrfInput in;
  in.base_in_world = Eigen::Isometry3d(Eigen::Translation3d(0, 0, height));
  return in;
}

struct Scan {
  std::vector<float> r = std::vector<float>(683);
};

TEST(Lrf, ScanGeometryOfTheUrg04lx) {
  const LrfModel m(LrfParams{}, default_lrf_mounts()[0]);
  EXPECT_EQ(m.steps(), 683);
  EXPECT_NEAR(m.angle(0), -341 * 0.3515625 * kDeg, 1e-12);
  EXPECT_NEAR(m.angle(341), 0.0, 1e-12);
  EXPECT_NEAR(m.angle(682), 341 * 0.3515625 * kDeg, 1e-12);
  EXPECT_NEAR(m.angle(682) - m.angle(0), 240 * kDeg, 0.4 * kDeg);
  EXPECT_NEAR(m.time_increment(), 0.1 / 1024, 1e-15);
  // felis_cat.yaml: joints at (0.2, +-0.155, 0.08), axes +-x, LRF 0.02 m above the joint.
  const auto mounts = default_lrf_mounts();
  EXPECT_EQ(mounts[0].name, "lrf_left");
  EXPECT_EQ(mounts[1].name, "lrf_right");
  const LrfModel left(LrfParams{}, mounts[0]), right(LrfParams{}, mounts[1]);
  EXPECT_NEAR((left.lrf_in_base(0).translation() - Eigen::Vector3d(0.2, 0.155, 0.10)).norm(), 0, 1e-15);
  EXPECT_NEAR((right.lrf_in_base(0).translation() - Eigen::Vector3d(0.2, -0.155, 0.10)).norm(), 0, 1e-15);
  // Equal tilt commands counter-rotate: the two frames are mirror images.
  const Eigen::Isometry3d l = left.lrf_in_base(0.5), r = right.lrf_in_base(0.5);
  EXPECT_NEAR(l.translation().y(), -r.translation().y(), 1e-15);
  EXPECT_NEAR(l.translation().z(), r.translation().z(), 1e-15);
  EXPECT_NEAR(l.linear()(2, 1), -r.linear()(2, 1), 1e-15);  // scan-plane y axis tips the other way
  EXPECT_NEAR(l.translation().y(), 0.155 - 0.02 * std::sin(0.5), 1e-15);
}

TEST(Lrf, SeesAWallAtTheRightRange) {
  const World w = walled(2.0);
  RayScene scene;
  scene.update(w, 0.0);
  const LrfMount mount = default_lrf_mounts()[0];
  const Eigen::Vector3d o = LrfModel(LrfParams{}, mount).lrf_in_base(0).translation();
  const double x0 = o.x(), y0 = o.y();
  const LrfInput in = base_at(0.2);
  for (const bool noisy : {false, true}) {
    const LrfModel m(noisy ? LrfParams{} : exact(), mount);
    LrfWorkspace ws(m);
    Scan s;
    m.scan(scene, in, ws, s.r.data());
    int on_wall = 0;
    double sum = 0;
    for (int i = 0; i < m.steps(); ++i) {
      const double a = m.angle(i);
      if (std::cos(a) <= 0) {
        EXPECT_EQ(s.r[i], std::numeric_limits<float>::infinity()) << i;  // nothing behind: no return
        continue;
      }
      const double expected = (2.0 - x0) / std::cos(a);
      const double y_hit = y0 + expected * std::sin(a);
      if (std::abs(y_hit) > 2.9 || std::cos(a) < 0.2) continue;  // near the wall's edges or grazing
      ++on_wall;
      const double sigma = expected < 1.0 ? 0.010 : 0.01 * expected;
      if (noisy) {
        EXPECT_NEAR(s.r[i], expected, 4 * sigma + 0.001) << i;
        sum += s.r[i] - expected;
      } else {
        EXPECT_NEAR(s.r[i], expected, 0.0006) << i;  // whole millimetres
      }
    }
    EXPECT_GT(on_wall, 300);
    if (noisy) {
      EXPECT_LT(std::abs(sum / on_wall), 0.004);  // unbiased
    }
  }
}

// Where ray i of a scan meets the flat ground z = 0 (inf: never), from lrf_in_base.
double ground_range(const LrfModel& m, const LrfInput& in, int i, double* dz_out = nullptr) {
  const double tilt = in.tilt + in.tilt_velocity * m.time_increment() * i;
  const Eigen::Isometry3d t = in.base_in_world * m.lrf_in_base(tilt);
  const Eigen::Vector3d d = t.linear() * Eigen::Vector3d(std::cos(m.angle(i)), std::sin(m.angle(i)), 0.0);
  if (dz_out != nullptr) *dz_out = d.z();
  return d.z() < 0 ? -t.translation().z() / d.z() : std::numeric_limits<double>::infinity();
}

TEST(Lrf, TiltedScanHitsTheGroundWhereGeometrySays) {
  const World w = flat_world();
  RayScene scene;
  scene.update(w, 0.0);
  for (int side = 0; side < 2; ++side) {
    const LrfModel m(exact(), default_lrf_mounts()[side]);
    LrfWorkspace ws(m);
    LrfInput in = base_at(0.2);
    in.tilt = 30 * kDeg;  // rolled about +-x: one half of the scan goes down
    Scan s;
    m.scan(scene, in, ws, s.r.data());
    int checked = 0;
    for (int i = 0; i < m.steps(); ++i) {
      double dz = 0;
      const double expected = ground_range(m, in, i, &dz);
      if (expected > 5.6) {
        EXPECT_EQ(s.r[i], std::numeric_limits<float>::infinity()) << i;
        continue;
      }
      if (-dz < std::cos(85 * kDeg)) {  // grazing: the surface returns too little light
        EXPECT_TRUE(std::isnan(s.r[i])) << i;
        continue;
      }
      EXPECT_NEAR(s.r[i], expected, 0.0006 + 2e-6 * expected) << i;
      ++checked;
    }
    EXPECT_GT(checked, 200);
    // With equal commands the left LRF looks down on its right (-y) side, the right one on its
    // left: the counter-rotating sweep.
    const double a90 = ground_range(m, in, 341 - 256), b90 = ground_range(m, in, 341 + 256);
    if (side == 0) {
      EXPECT_TRUE(std::isfinite(a90));
      EXPECT_FALSE(std::isfinite(b90));
    } else {
      EXPECT_FALSE(std::isfinite(a90));
      EXPECT_TRUE(std::isfinite(b90));
    }
  }
}

TEST(Lrf, DeskewsByTheTiltVelocity) {
  const World w = flat_world();
  RayScene scene;
  scene.update(w, 0.0);
  const LrfModel m(exact(), default_lrf_mounts()[0]);
  LrfWorkspace ws(m);
  LrfInput in = base_at(0.2);
  in.tilt = 20 * kDeg;
  in.tilt_velocity = 2.0;  // rad/s: +0.133 rad over the 683 rays
  Scan s;
  m.scan(scene, in, ws, s.r.data());
  LrfInput still = in;
  still.tilt_velocity = 0;
  int checked = 0, differs = 0;
  for (int i = 0; i < m.steps(); i += 7) {
    double dz = 0;
    const double expected = ground_range(m, in, i, &dz);
    if (dz > -0.1 || expected > 5.6) continue;
    EXPECT_NEAR(s.r[i], expected, 0.0006 + 2e-6 * expected) << i;
    differs += std::abs(expected - ground_range(m, still, i)) > 0.01;
    ++checked;
  }
  EXPECT_GT(checked, 20);
  EXPECT_GT(differs, 10);
}

TEST(Lrf, Rep117EncodingAndDropouts) {
  World w = flat_world();
  Box plate;  // 1 cm in front of the left LRF: closer than 20 mm
  plate.name = "plate";
  plate.size = {0.002, 0.05, 0.05};
  const LrfMount mount = default_lrf_mounts()[0];
  plate.pose = Eigen::Isometry3d(Eigen::Translation3d(LrfModel(LrfParams{}, mount).lrf_in_base(0).translation() +
                                                      Eigen::Vector3d(0.011, 0, 0.2)));
  w.boxes.push_back(plate);
  RayScene scene;
  scene.update(w, 0.0);
  LrfParams p = exact();
  const LrfModel m(p, mount);
  LrfWorkspace ws(m);
  Scan s;
  m.scan(scene, base_at(0.2), ws, s.r.data());
  EXPECT_EQ(s.r[341], -std::numeric_limits<float>::infinity());
  EXPECT_EQ(s.r[0], std::numeric_limits<float>::infinity());
  // Dropouts: NaN at the configured rate on a wall.
  const World wall = walled(1.5);
  scene.update(wall, 0.0);
  p.dropout_probability = 0.2;
  const LrfModel d(p, mount);
  int nan = 0, hits = 0;
  for (std::uint64_t k = 0; k < 200; ++k) {
    LrfInput in = base_at(0.2);
    in.scan = k;
    d.scan(scene, in, ws, s.r.data());
    for (int i = 200; i < 480; ++i) {  // rays on the wall
      ++hits;
      nan += std::isnan(s.r[i]);
    }
  }
  const double rate = static_cast<double>(nan) / hits;
  EXPECT_NEAR(rate, 0.2, 4 * std::sqrt(0.2 * 0.8 / hits));
}

TEST(Lrf, NoiseFollowsTableA4) {
  RayScene scene;
  const LrfMount mount = default_lrf_mounts()[0];
  const LrfModel m(LrfParams{}, mount);
  LrfWorkspace ws(m);
  Scan s;
  for (const double face : {0.70, 3.20}) {  // ranges 0.5 m (near band) and 3.0 m (far band)
    scene.update(walled(face), 0.0);
    const double expected = face - 0.20;
    double sum = 0, sq = 0;
    int n = 0;
    for (std::uint64_t k = 0; k < 3000; ++k) {
      LrfInput in = base_at(0.2);
      in.scan = k;
      m.scan(scene, in, ws, s.r.data());
      const double e = s.r[341] - expected;
      sum += e;
      sq += e * e;
      ++n;
    }
    const double sigma = expected < 1.0 ? 0.010 : 0.01 * expected;
    EXPECT_NEAR(std::sqrt(sq / n - (sum / n) * (sum / n)), sigma, 0.08 * sigma) << face;
    EXPECT_NEAR(sum / n, 0.0, 4 * sigma / std::sqrt(n) + 0.0005);
  }
}

TEST(Lrf, DeterministicWithASeed) {
  const World w = walled(2.0);
  RayScene scene;
  scene.update(w, 0.0);
  LrfParams p;
  p.seed = 99;
  const LrfModel a(p, default_lrf_mounts()[0]), b(p, default_lrf_mounts()[1]);
  LrfWorkspace ws(a);
  Scan s1, s2, s3;
  LrfInput in = base_at(0.2);
  in.scan = 5;
  a.scan(scene, in, ws, s1.r.data());
  a.scan(scene, in, ws, s2.r.data());
  EXPECT_EQ(0, std::memcmp(s1.r.data(), s2.r.data(), s1.r.size() * sizeof(float)));
  in.scan = 6;
  a.scan(scene, in, ws, s3.r.data());
  EXPECT_NE(0, std::memcmp(s1.r.data(), s3.r.data(), s1.r.size() * sizeof(float)));
  LrfMount bad;
  bad.tilt_axis = {1, 1, 0};
  EXPECT_THROW(LrfModel(LrfParams{}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace felis::sim
