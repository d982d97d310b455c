// Affordance and the attention loop (Eq. 3.25, 3.26; Th. 3.3.1-3.3.2): attention spheres from
// non-homogeneous normals fed back into DD-GNG, obstacle tracks, the neck law.
#include "felis/attention/affordance.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "run_frames.h"
#include "synthetic_scene.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace felis::attention {
namespace {

using synthetic::Noise;
using synthetic::Scene;

PerceptionParams params(bool attention) {
  PerceptionParams p;
  p.gng.max_nodes = 500;
  p.attention = attention;
  p.segmentation.viewpoint = Eigen::Vector3f(-0.5f, 0.0f, 1.0f);
  p.affordance.viewpoint = p.segmentation.viewpoint;
  p.segmentation.pathway = {0.0f, 2.0f, 0.35f};
  p.affordance.pathway = p.segmentation.pathway;
  return p;
}

Scene floor_with_box(const Eigen::Vector3f& at) {
  Scene s;
  s.floor(0.0f, 2.0f, -1.0f, 1.0f);
  s.box(at, Eigen::Vector3f(0.30f, 0.20f, 0.15f));
  return s;
}

TEST(AffordanceParams, InvalidValuesAreRejectedNamingTheField) {
  AffordanceParams p;
  p.alpha_threshold = 0;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("affordance.alpha_threshold"), std::string::npos) << e.what();
  }
  p = {};
  p.neck.theta_off = 1.0f;  // above neck.upper
  EXPECT_THROW(p.validate(), std::invalid_argument);
  PerceptionParams pp;
  pp.affordance.max_spheres = pp.gng.max_spheres + 1;
  EXPECT_THROW(PerceptionState{pp}, std::invalid_argument);
}

TEST(Affordance, FlatFloorNeedsNoAttention) {
  Scene s;
  s.floor(0.0f, 2.0f, -1.0f, 1.0f);
  const auto cloud = synthetic::sample_uniform(s, 50000, Noise{0.005f, 0.0f, 31});
  const auto p = params(true);
  PerceptionState st(p);
  synthetic::run_perception(p, st, cloud, 200);
  EXPECT_TRUE(st.affordance.attention.empty());
  EXPECT_TRUE(st.affordance.obstacles.empty());
  EXPECT_EQ(st.n_spheres, 0);
}

TEST(Affordance, BoxInThePathDrawsAttentionAndIsTrackedFromItsFirstSighting) {
  const Eigen::Vector3f center(1.0f, 0.0f, 0.075f);
  const auto cloud = synthetic::sample_uniform(floor_with_box(Eigen::Vector3f(1.0f, 0.0f, 0.0f)), 80000, Noise{0.005f, 0.0f, 32});
  const auto p = params(true);
  PerceptionState st(p);
  std::int64_t first_seen = -1;
  std::uint32_t id = 0;
  int frames_seen = 0, changes = 0;
  for (int f = 0; f < 300; ++f) {
    AffordanceInput in;
    in.stamp_ns = f * 22'222'222LL;
    in.dt = 1.0f / 45;
    in.neck_angle = st.affordance.neck_target;
    perception_step(p, st, cloud, in);
    if (f < 200 || st.affordance.obstacles.empty() || !st.affordance.obstacles.front().seen) continue;
    const auto& t = st.affordance.obstacles.front();
    ++frames_seen;
    if (first_seen < 0) {
      first_seen = t.first_seen_ns;
      id = t.id;
    }
    changes += t.first_seen_ns != first_seen || t.id != id;
  }
  ASSERT_GE(first_seen, 0) << "the box was not reported in the last 100 frames";
  EXPECT_GE(frames_seen, 95) << "the track was lost in the last 100 frames";
  EXPECT_EQ(changes, 0) << "the track's id or first sighting changed while the box stood still";
  EXPECT_LE(first_seen, 20 * 22'222'222LL) << "the box was first seen later than 20 frames";
  ASSERT_FALSE(st.affordance.attention.empty());
  const auto& a = st.affordance.attention.front();
  std::cout << "attention at " << a.sphere.center.transpose() << " r " << a.sphere.radius << " alpha " << a.alpha << " over "
            << a.non_h_nodes << " nodes; obstacle first seen at " << first_seen * 1e-9 << " s\n";
  EXPECT_LT((a.sphere.center - center).norm(), 0.1f);
  EXPECT_GT(a.sphere.radius, 0.15f);  // covers the box (half diagonal 0.20 m with its height)
  EXPECT_LT(a.sphere.radius, 0.5f);
  EXPECT_LT(a.alpha, p.affordance.alpha_threshold);
  EXPECT_NEAR(a.alpha * a.non_h_nodes, a.sphere.radius - p.affordance.attention_margin, 1e-3f);
  const auto& t = st.affordance.obstacles.front();
  EXPECT_LT((t.position - center).norm(), 0.03f);
  EXPECT_NEAR(t.height, 0.15f, 0.03f);
}

TEST(Affordance, ClosedLoopMakesTheBoxDenseAndPlainGngUDoesNot) {
  const Eigen::Vector3f center(1.0f, 0.0f, 0.075f);
  const auto cloud = synthetic::sample_uniform(floor_with_box(Eigen::Vector3f(1.0f, 0.0f, 0.0f)), 80000, Noise{0.005f, 0.0f, 33});
  double ratio[2] = {};
  for (const bool attention : {true, false}) {
    const auto p = params(attention);
    PerceptionState st(p);
    synthetic::run_perception(p, st, cloud, 300);
    ratio[attention] = synthetic::density_ratio(st.gng, cloud, center, 0.3f);
  }
  std::cout << "density inside / outside the box's 0.3 m sphere: closed loop " << ratio[1] << ", attention off " << ratio[0] << "\n";
  RecordProperty("density_ratio_closed_loop", std::to_string(ratio[1]));
  RecordProperty("density_ratio_attention_off", std::to_string(ratio[0]));
  EXPECT_GE(ratio[1], 5.0);
  EXPECT_GT(ratio[0], 0.6);
  EXPECT_LT(ratio[0], 1.6);
}

TEST(Affordance, ScatteredGroupsAreNotAttended) {
  // With alpha_threshold below any group's R_a / N, nothing is compact enough to attend.
  const auto cloud = synthetic::sample_uniform(floor_with_box(Eigen::Vector3f(1.0f, 0.0f, 0.0f)), 50000, Noise{0.005f, 0.0f, 34});
  auto p = params(true);
  p.affordance.alpha_threshold = 1e-4f;
  PerceptionState st(p);
  synthetic::run_perception(p, st, cloud, 150);
  EXPECT_TRUE(st.affordance.attention.empty());
}

TEST(Affordance, BoxOutsideThePathwayDrawsNoAttention) {
  const auto cloud = synthetic::sample_uniform(floor_with_box(Eigen::Vector3f(1.0f, 0.8f, 0.0f)), 50000, Noise{0.005f, 0.0f, 35});
  const auto p = params(true);
  PerceptionState st(p);
  synthetic::run_perception(p, st, cloud, 200);
  EXPECT_TRUE(st.affordance.attention.empty());
}

TEST(Perception, AFrameAllocatesNothing) {
  const auto cloud = synthetic::sample_uniform(floor_with_box(Eigen::Vector3f(1.0f, 0.0f, 0.0f)), 50000, Noise{0.005f, 0.05f, 37});
  const auto p = params(true);
  PerceptionState st(p);
  synthetic::run_perception(p, st, cloud, 100);
  ASSERT_FALSE(st.affordance.attention.empty());
  const long before = g_allocations.load();
  synthetic::run_perception(p, st, cloud, 50, 100 * 22'222'222LL);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(Perception, SuddenObstacleIsReportedWithinAFewFrames) {
  // The floor alone until the graph is settled, then a box appears in the pathway (Th. 3.3.6).
  Scene empty;
  empty.floor(0.0f, 2.0f, -1.0f, 1.0f);
  const auto before = synthetic::sample_uniform(empty, 80000, Noise{0.005f, 0.0f, 38});
  const auto after = synthetic::sample_uniform(floor_with_box(Eigen::Vector3f(1.0f, 0.0f, 0.0f)), 80000, Noise{0.005f, 0.0f, 39});
  const auto p = params(true);
  PerceptionState st(p);
  synthetic::run_perception(p, st, before, 200);
  ASSERT_TRUE(st.affordance.obstacles.empty());
  int frames = -1;
  for (int f = 0; f < 45 && frames < 0; ++f) {
    AffordanceInput in;
    in.stamp_ns = (200 + f) * 22'222'222LL;
    in.dt = 1.0f / 45;
    perception_step(p, st, after, in);
    for (const auto& t : st.affordance.obstacles) {
      if (t.seen && (t.position - Eigen::Vector3f(1.0f, 0.0f, 0.075f)).norm() < 0.1f) frames = f + 1;
    }
  }
  std::cout << "sudden box reported after " << frames << " frames (" << frames / 45.0 << " s at 45 fps)\n";
  RecordProperty("sudden_obstacle_frames", std::to_string(frames));
  ASSERT_GT(frames, 0) << "not reported within one second";
  EXPECT_LE(frames, 10);
}

TEST(NeckLaw, AtRestWhenTheAttentionIsInTheViewCentreAtTheDefaultAngle) {
  NeckParams n;
  // A point on the optical axis at theta = theta_off = 0: straight ahead, view_pitch below.
  const Eigen::Vector3f on_axis = n.pivot + Eigen::Vector3f(std::cos(n.view_pitch), 0, -std::sin(n.view_pitch));
  EXPECT_NEAR(neck_rate(n, 0.0f, &on_axis), 0.0f, 1e-5f);
  EXPECT_NEAR(neck_rate(n, 0.0f, nullptr), 0.0f, 1e-6f);
}

TEST(NeckLaw, LooksDownAtAttentionBelowTheViewCentreAndUpAtAttentionAbove) {
  NeckParams n;
  const Eigen::Vector3f below = n.pivot + Eigen::Vector3f(1.0f, 0, -1.0f);
  const Eigen::Vector3f above = n.pivot + Eigen::Vector3f(1.0f, 0, 0.3f);
  EXPECT_GT(neck_rate(n, 0.0f, &below), 0.0f);  // nose down: positive neck_pitch (about +y)
  EXPECT_LT(neck_rate(n, 0.0f, &above), 0.0f);
}

TEST(NeckLaw, ReturnsToTheDefaultAngleWithoutAttentionAndSlowsWithDeflection) {
  NeckParams n;
  EXPECT_LT(neck_rate(n, 0.3f, nullptr), 0.0f);
  EXPECT_GT(neck_rate(n, -0.3f, nullptr), 0.0f);
  // The 0.5^(theta^2) factor: the same pull is weaker at a larger deflection.
  NeckParams m = n;
  m.theta_off = 0.5f;
  EXPECT_NEAR(neck_rate(m, 0.4f, nullptr), n.rate * std::tanh(0.1f) * std::pow(0.5f, 0.16f), 1e-5f);
}

TEST(NeckLaw, TargetStaysWithinTheJointLimits) {
  const auto cloud = synthetic::sample_uniform(floor_with_box(Eigen::Vector3f(1.0f, 0.0f, 0.0f)), 30000, Noise{0.005f, 0.0f, 36});
  auto p = params(true);
  p.affordance.neck.rate = 100.0f;  // saturating
  PerceptionState st(p);
  for (int f = 0; f < 100; ++f) {
    AffordanceInput in;
    in.stamp_ns = f * 22'222'222LL;
    in.dt = 0.1f;
    in.neck_angle = st.affordance.neck_target;
    perception_step(p, st, cloud, in);
    ASSERT_GE(st.affordance.neck_target, p.affordance.neck.lower);
    ASSERT_LE(st.affordance.neck_target, p.affordance.neck.upper);
  }
}

}  // namespace
}  // namespace felis::attention
