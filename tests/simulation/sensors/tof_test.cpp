// The quad ToF head: geometry of the composite view, a box where geometry says it is, range
// limits, dropout rate, noise, determinism, sensor masks, the PointCloudFrame layout.
#include "felis/sim/tof.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "felis/sim/scenario.h"
#include "felis/sim/tof_frame.h"
#include "felis/sim/worlds.h"

namespace felis::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr int kW = 224, kH = 171, kN = kW * kH;

struct Cloud {
  std::vector<float> xyz = std::vector<float>(3 * 4 * kN);
  Eigen::Vector3d point(std::size_t i) const { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }
  bool valid(std::size_t i) const { return !std::isnan(xyz[3 * i]); }
};

QuadTofParams exact() {
  QuadTofParams p;
  p.noise_sigma_base = 0;
  p.noise_sigma_fraction = 0;
  p.dropout_probability = 0;
  return p;
}

// Base 0.25 m above flat ground, level, at the origin.
TofInput standing() {
  TofInput in;
  in.base_in_world = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.25));
  return in;
}

// A 0.4 (x) x 1.2 (y) x 0.3 (z) m box on the ground, front face at x = 1.0 m.
Box crate() {
  Box b;
  b.name = "crate";
  b.size = {0.4, 1.2, 0.3};
  b.pose = Eigen::Isometry3d(Eigen::Translation3d(1.2, 0.0, 0.15));
  return b;
}

Cloud render(const World& w, const QuadTofParams& p, const TofInput& in) {
  RayScene scene;
  scene.update(w, 0.0);
  QuadTofModel model(p);
  QuadTofWorkspace ws(model);
  Cloud c;
  model.render(scene, in, ws, c.xyz.data());
  return c;
}

TEST(QuadTof, PixelsSpan62By45Degrees) {
  QuadTofModel m(exact());
  const auto angle = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return std::acos(a.dot(b)); };
  // Centres of the outermost pixels: the field minus one pixel.
  EXPECT_NEAR(angle(m.pixel_direction(0, 85), m.pixel_direction(223, 85)), 62 * kDeg * 223 / 224, 0.2 * kDeg);
  EXPECT_NEAR(angle(m.pixel_direction(111, 0), m.pixel_direction(111, 170)), 45 * kDeg * 170 / 171, 0.2 * kDeg);
  EXPECT_GT(m.pixel_direction(0, 85).y(), 0.0f);   // column 0 on the left (+y)
  EXPECT_GT(m.pixel_direction(111, 0).z(), 0.0f);  // row 0 at the top (+z)
  EXPECT_NEAR(m.pixel_direction(111, 85).x(), 1.0f, 1e-4f);
}

TEST(QuadTof, DefaultHeadIs165By62DegreesAsTheRobotDescription) {
  const auto mounts = default_tof_sensors_in_head();
  const double yaws[4] = {60, 20, -20, -60}, ys[4] = {0.045, 0.015, -0.015, -0.045};
  const Eigen::Isometry3d array = Eigen::Translation3d(0.11, 0, -0.01) * Eigen::AngleAxisd(0.349066, Eigen::Vector3d::UnitY());
  for (int s = 0; s < 4; ++s) {
    // felis_cat.yaml rpy [1.5708, 0, yaw]: R = Rz(yaw) Ry(0) Rx(1.5708).
    const Eigen::Isometry3d expected = array * Eigen::Translation3d(0, ys[s], 0) *
                                       Eigen::AngleAxisd(yaws[s] * kDeg, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(1.5708, Eigen::Vector3d::UnitX());
    EXPECT_NEAR((mounts[s].matrix() - expected.matrix()).norm(), 0.0, 1e-4);
  }
  EXPECT_NEAR((default_head_in_base().translation() - Eigen::Vector3d(0.3, 0, 0.08)).norm(), 0.0, 1e-15);
  // Unpitched, the same arrangement covers 165 deg across and 62 deg up-down at its centre lines.
  QuadTofParams p = exact();
  for (int s = 0; s < 4; ++s) {
    p.sensor_in_head[s].linear() = (Eigen::AngleAxisd(yaws[s] * kDeg, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  }
  QuadTofModel m(p);
  double az_min = 1e9, az_max = -1e9, el_min = 1e9, el_max = -1e9;
  for (int s = 0; s < 4; ++s) {
    const Eigen::Matrix3d r = p.sensor_in_head[s].linear();
    for (int v = 0; v < kH; ++v) {  // the row direction runs across (azimuth) when portrait
      const Eigen::Vector3d d = r * m.pixel_direction(111, v).cast<double>();
      az_min = std::min(az_min, std::atan2(d.y(), d.x()));
      az_max = std::max(az_max, std::atan2(d.y(), d.x()));
    }
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d d = r * m.pixel_direction(u, 85).cast<double>();
      el_min = std::min(el_min, std::asin(d.z()));
      el_max = std::max(el_max, std::asin(d.z()));
    }
  }
  const double px_across = 45 * kDeg / kH, px_up = 62 * kDeg / kW;
  EXPECT_NEAR(az_max - az_min, 165 * kDeg - px_across, 0.3 * kDeg);
  EXPECT_NEAR(el_max - el_min, 62 * kDeg - px_up, 0.3 * kDeg);
}

TEST(QuadTof, ABoxAppearsWhereGeometrySaysWithin1cm) {
  World w = flat_world();
  w.boxes.push_back(crate());
  const TofInput in = standing();
  for (const bool noisy : {false, true}) {
    QuadTofParams p = noisy ? QuadTofParams{} : exact();
    const Cloud c = render(w, p, in);
    // Points on the front face: world x near 1.0 and z between 2 cm and 28 cm (away from the
    // edges, where a noisy point may belong to the ground or the top).
    int face = 0;
    double sum = 0, sq = 0, worst = 0;
    for (std::size_t i = 0; i < 4u * kN; ++i) {
      if (!c.valid(i)) continue;
      const Eigen::Vector3d q = in.base_in_world * c.point(i);
      if (std::abs(q.y()) > 0.55 || q.z() < 0.02 || q.z() > 0.28 || std::abs(q.x() - 1.0) > 0.15) continue;
      ++face;
      const double e = q.x() - 1.0;
      sum += e;
      sq += e * e;
      worst = std::max(worst, std::abs(e));
    }
    ASSERT_GT(face, 2000) << "noisy " << noisy;
    const double mean = sum / face, rms = std::sqrt(sq / face);
    if (!noisy) {
      EXPECT_LT(worst, 1e-3);  // every point on the face, to float precision
    } else {
      EXPECT_LT(std::abs(mean), 0.01);  // the face within 1 cm
      // sigma = 1 mm + 1 % of ~0.8-1.1 m ranges
      EXPECT_GT(rms, 0.005);
      EXPECT_LT(rms, 0.014);
    }
  }
}

TEST(QuadTof, ACatalogueCuboidOnAnySlopeLiesWithin1cmOfItsTop) {
  const World base = slope_world(-15 * kDeg);
  World w = base;
  w.boxes.push_back(sudden_obstacle(w.ground, "cuboid_600x200x45", 0.9, 0.0, kPi / 2));
  const Box& b = w.boxes.back();
  TofInput in;
  in.base_in_world = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.25) *
                                       Eigen::AngleAxisd(15 * kDeg, Eigen::Vector3d::UnitY()));
  const Cloud c = render(w, exact(), in);
  int top = 0;
  for (std::size_t i = 0; i < 4u * kN; ++i) {
    if (!c.valid(i)) continue;
    const Eigen::Vector3d local = b.pose.inverse() * (in.base_in_world * c.point(i));
    if (std::abs(local.x()) > 0.28 || std::abs(local.y()) > 0.08 || local.z() < 0.0) continue;
    ++top;
    EXPECT_NEAR(local.z(), 0.0225, 1e-3);  // the top face
  }
  EXPECT_GT(top, 200);
}

TEST(QuadTof, NoPointsBeyond4mOrCloserThan10cm) {
  World w = flat_world();
  Box near;  // right in front of sensor 1 (4 cm from its lens): too close for a return
  near.name = "near";
  near.size = {0.01, 0.06, 0.045};  // covers sensor 1's 62 x 45 deg at 4 cm
  const TofInput in = standing();
  const QuadTofModel probe(QuadTofParams{});
  const Eigen::Isometry3d s1 = probe.sensor_in_world(in, 1);
  near.pose = Eigen::Isometry3d(Eigen::Translation3d(s1 * Eigen::Vector3d(0.045, 0, 0)));
  near.pose.linear() = s1.linear();
  w.boxes.push_back(near);
  QuadTofParams p;  // default noise and dropouts
  const Cloud c = render(w, p, in);
  std::size_t valid = 0, far_lost = 0;
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector3d origin = (in.head_in_base * p.sensor_in_head[s]).translation();
    std::size_t valid_s = 0;
    for (std::size_t i = s * kN; i < (s + 1) * std::size_t{kN}; ++i) {
      if (!c.valid(i)) continue;
      ++valid_s;
      const double r = (c.point(i) - origin).norm();
      EXPECT_GE(r, 0.1);
      EXPECT_LE(r, 4.0);
    }
    if (s == 1) {
      EXPECT_LT(valid_s, std::size_t{kN / 10});  // the near plate hides sensor 1
    } else {
      far_lost += kN - valid_s;  // rays to the ground beyond 4 m and above the horizon
    }
    valid += valid_s;
  }
  EXPECT_GT(valid, std::size_t{50000});
  EXPECT_GT(far_lost, std::size_t{1000});
}

TEST(QuadTof, DropoutRateMatchesTheConfiguredOne) {
  World w = flat_world();
  w.boxes.push_back(crate());
  const TofInput in = standing();
  const Cloud reference = render(w, exact(), in);
  for (const double rate : {0.02, 0.1, 0.3}) {
    QuadTofParams p = exact();
    p.dropout_probability = rate;
    p.seed = 77;
    const Cloud c = render(w, p, in);
    std::size_t candidates = 0, dropped = 0;
    for (std::size_t i = 0; i < 4u * kN; ++i) {
      if (!reference.valid(i)) {
        EXPECT_FALSE(c.valid(i));
        continue;
      }
      ++candidates;
      if (!c.valid(i)) ++dropped;
    }
    const double observed = static_cast<double>(dropped) / candidates;
    const double sigma = std::sqrt(rate * (1 - rate) / candidates);
    EXPECT_NEAR(observed, rate, 4 * sigma) << "candidates " << candidates;
  }
}

TEST(QuadTof, DeterministicWithASeedWhateverTheThreads) {
  RoughTerrainParams rp;
  rp.seed = 5;
  World w = rough_world(rp);
  w.boxes.push_back(sudden_obstacle(w.ground, "cuboid_300x200x40", 1.2, 0.1, kPi / 2));
  RayScene scene;
  scene.update(w, 0.0);
  QuadTofParams p;
  p.seed = 1234;
  TofInput in = standing();
  in.frame = 17;
  QuadTofModel one(p);
  p.threads = 4;
  QuadTofModel four(p);
  QuadTofWorkspace ws1(one), ws4(four);
  Cloud a, b, c, d;
  one.render(scene, in, ws1, a.xyz.data());
  one.render(scene, in, ws1, b.xyz.data());
  four.render(scene, in, ws4, c.xyz.data());
  EXPECT_EQ(0, std::memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.xyz.data(), c.xyz.data(), a.xyz.size() * sizeof(float)));
  in.frame = 18;
  one.render(scene, in, ws1, d.xyz.data());
  EXPECT_NE(0, std::memcmp(a.xyz.data(), d.xyz.data(), a.xyz.size() * sizeof(float)));
  p.threads = 1;
  p.seed = 1235;
  QuadTofModel other(p);
  in.frame = 17;
  other.render(scene, in, ws1, d.xyz.data());
  EXPECT_NE(0, std::memcmp(a.xyz.data(), d.xyz.data(), a.xyz.size() * sizeof(float)));
}

TEST(QuadTof, SensorMaskBlanksOnlyTheMaskedSensor) {
  World w = flat_world();
  w.boxes.push_back(crate());
  RayScene scene;
  scene.update(w, 0.0);
  QuadTofModel m(QuadTofParams{});
  QuadTofWorkspace ws(m);
  TofInput in = standing();
  Cloud all, masked;
  EXPECT_EQ(m.render(scene, in, ws, all.xyz.data()), 0xFu);
  in.sensor_mask = 0xFu & ~(1u << 2);
  EXPECT_EQ(m.render(scene, in, ws, masked.xyz.data()), 0xBu);
  for (std::size_t i = 0; i < 4u * kN; ++i) {
    if (i / kN == 2) {
      EXPECT_FALSE(masked.valid(i));
    } else if (all.valid(i)) {
      EXPECT_EQ(all.point(i), masked.point(i));
    }
  }
}

TEST(QuadTof, FillsAPointCloudFrame) {
  World w = flat_world();
  RayScene scene;
  scene.update(w, 0.0);
  QuadTofModel m(QuadTofParams{});
  QuadTofWorkspace ws(m);
  auto frame = std::make_unique<ipc::PointCloudFrame>();
  TofInput in = standing();
  in.sensor_mask = 0x7;
  EXPECT_EQ(render_frame(m, scene, in, ws, *frame), 0x7u);
  EXPECT_EQ(frame->width, 224u);
  EXPECT_EQ(frame->height, 684u);
  EXPECT_EQ(frame->sensor_mask, 0x7u);
  EXPECT_STREQ(frame->header.frame_id, "base_link");
  EXPECT_EQ(frame->point_count(), std::size_t{ipc::PointCloudFrame::kMaxPoints});
  // Ground points (z = -0.25 in base_link) in sensors 0-2, none in sensor 3.
  int ground = 0;
  for (std::size_t i = 0; i < frame->point_count(); ++i) {
    const auto& q = frame->points[i];
    if (std::isnan(q.x)) continue;
    EXPECT_LT(i, 3u * kN);
    if (std::abs(q.z + 0.25f) < 0.05f) ++ground;
  }
  EXPECT_GT(ground, 50000);
}

TEST(QuadTof, RejectsBadParameters) {
  QuadTofParams p;
  p.dropout_probability = 1.5;
  try {
    QuadTofModel m(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "QuadTofParams: dropout_probability: expected [0, 1], got 1.5");
  }
  p = {};
  p.threads = 5;
  EXPECT_THROW(QuadTofModel{p}, std::invalid_argument);
}

}  // namespace
}  // namespace felis::sim

namespace felis::sim {
namespace {

// End to end with the main job's scenario: the sudden cuboid is absent from the cloud before its
// event time and on its surface (within 1 cm) from then on, over rough ground.
TEST(QuadTof, TheDefaultScenariosSuddenObstacleAppearsOnTime) {
  const Scenario s = load_scenario(std::filesystem::path(FELIS_SCENARIO_DIR) / "default.yaml");
  const World w = build_world(s);
  const Box* box = nullptr;
  for (const Box& b : w.boxes) {
    if (b.name == "cuboid_300x200x40") box = &b;
  }
  ASSERT_NE(box, nullptr);
  ASSERT_TRUE(box->appears_at);
  RayScene scene;
  const QuadTofModel m(exact());
  QuadTofWorkspace ws(m);
  TofInput in;
  in.base_in_world = Eigen::Isometry3d(Eigen::Translation3d(0.3, 0.0, w.ground.height(0.3, 0.0) + 0.41));
  Cloud c;
  const auto on_box = [&](double& worst) {
    int n = 0;
    worst = 0;
    for (std::size_t i = 0; i < 4u * kN; ++i) {
      if (!c.valid(i)) continue;
      const Eigen::Vector3d local = box->pose.inverse() * (in.base_in_world * c.point(i));
      // Inside the box's footprint, in its upper half: on the box, not on the ground under it.
      if (std::abs(local.x()) > 0.14 || std::abs(local.y()) > 0.09 || local.z() < 0.005) continue;
      ++n;
      worst = std::max(worst, std::abs(local.z() - 0.02));
    }
    return n;
  };
  double worst = 0;
  scene.update(w, *box->appears_at - 0.01);
  m.render(scene, in, ws, c.xyz.data());
  EXPECT_EQ(on_box(worst), 0);
  EXPECT_TRUE(scene.update(w, *box->appears_at));
  m.render(scene, in, ws, c.xyz.data());
  EXPECT_GT(on_box(worst), 100);
  EXPECT_LT(worst, 0.01);  // on the top face
}

}  // namespace
}  // namespace felis::sim
