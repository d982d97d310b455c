// Localization from the topology (Th. 5.1) on synthetic scenes: a known rigid motion of a
// box-and-walls scene is recovered; a flat floor is reported degenerate in x, y and yaw; nodes
// that move with the robot along their normal (the DD-GNG lag) are not confident; the fusion
// with the prior and its chi-square gate.
#include "felis/localization/topology_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace felis::localization;

struct Surfel {
  Eigen::Vector3d p, n;
  Label label = kLabelSafeGround;
};

// Nodes on the floor, two walls and a box, on a jittered lattice of `spacing` (a GNG-like
// sampling: every call with another seed samples other points of the same surfaces).
std::vector<Surfel> scene(unsigned seed, bool floor_only, double spacing = 0.12) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * spacing, 0.3 * spacing);
  std::vector<Surfel> out;
  const auto plane = [&](Eigen::Vector3d origin, Eigen::Vector3d u, Eigen::Vector3d v, double lu, double lv,
                         Eigen::Vector3d n, Label label) {
    for (double a = 0.5 * spacing; a < lu; a += spacing)
      for (double b = 0.5 * spacing; b < lv; b += spacing)
        out.push_back({origin + (a + jitter(rng)) * u + (b + jitter(rng)) * v, n, label});
  };
  constexpr Label kObstacle = 4;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  plane({-1.0, -2.0, 0.0}, X, Y, 4.0, 4.0, Z, kLabelSafeGround);
  if (floor_only) return out;
  plane({3.0, -2.0, 0.0}, Y, Z, 4.0, 1.0, -X, kLabelWall);   // wall ahead
  plane({-1.0, 2.0, 0.0}, X, Z, 4.0, 1.0, -Y, kLabelWall);   // wall to the left
  plane({1.2, -0.8, 0.0}, Y, Z, 0.6, 0.4, -X, kObstacle);    // box front face
  plane({1.2, -0.2, 0.0}, X, Z, 0.5, 0.4, Y, kObstacle);     // box left face
  plane({1.2, -0.8, 0.4}, X, Y, 0.5, 0.6, Z, kObstacle);     // box top
  return out;
}

std::vector<FrameNode> observe(const std::vector<Surfel>& world, const Eigen::Isometry3d& pose, std::uint32_t id0) {
  std::vector<FrameNode> frame;
  const Eigen::Isometry3d inv = pose.inverse();
  for (std::size_t i = 0; i < world.size(); ++i)
    frame.push_back({static_cast<std::uint32_t>(id0 + i), inv * world[i].p, inv.linear() * world[i].n, world[i].label});
  return frame;
}

Eigen::Isometry3d motion(double x, double y, double z, double roll_deg, double pitch_deg, double yaw_deg) {
  const double d = M_PI / 180;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

MatchResult run(MatcherState& state, const MatcherParams& params, const std::vector<FrameNode>& frame,
                const Eigen::Isometry3d& prior) {
  MatchResult r;
  for (int i = 0; i < params.stable_frames; ++i)
    r = match_topology(params, state, frame, prior, Covariance::Identity() * 0.01);
  return r;
}

TEST(TopologyMatcher, RecoversAKnownRigidMotionOfABoxAndWallsScene) {
  const MatcherParams params;
  MatcherState state(params);
  const auto identity = Eigen::Isometry3d::Identity();
  run(state, params, observe(scene(1, false), identity, 0), identity);
  ASSERT_GT(state.map.size(), 100u);
  const Eigen::Isometry3d truth = motion(0.06, -0.04, 0.01, 0.6, -0.8, 2.5);
  // The odometry prior says the robot did not move; other GNG nodes sample the same surfaces.
  const auto r = run(state, params, observe(scene(2, false), truth, 10000), identity);
  ASSERT_TRUE(r.corrected);
  const Eigen::Isometry3d error = truth.inverse() * r.pose;
  EXPECT_LT(error.translation().norm(), 0.005) << error.translation().transpose();
  EXPECT_LT(Eigen::AngleAxisd(error.linear()).angle(), 0.5 * M_PI / 180);
  for (bool c : r.constrained) EXPECT_TRUE(c);
  EXPECT_GT(r.matched, 50);
}

TEST(TopologyMatcher, AFlatFloorIsDegenerateInXYAndYawAndKeepsThePriorThere) {
  const MatcherParams params;
  MatcherState state(params);
  const auto identity = Eigen::Isometry3d::Identity();
  run(state, params, observe(scene(3, true), identity, 0), identity);
  const Eigen::Isometry3d truth = motion(0.05, 0.03, 0.02, 1.0, 0.5, 3.0);
  const Eigen::Isometry3d prior = motion(0.01, -0.02, 0.0, 0, 0, 0);
  Covariance prior_cov = Covariance::Identity() * 0.04;
  MatchResult r;
  for (int i = 0; i < params.stable_frames; ++i)
    r = match_topology(params, state, observe(scene(4, true), truth, 10000), prior, prior_cov);
  ASSERT_TRUE(r.corrected);
  EXPECT_FALSE(r.constrained[0]);
  EXPECT_FALSE(r.constrained[1]);
  EXPECT_TRUE(r.constrained[2]);
  EXPECT_TRUE(r.constrained[3]);
  EXPECT_TRUE(r.constrained[4]);
  EXPECT_FALSE(r.constrained[5]);
  // The floor fixes height, roll and pitch; x, y stay at the prior with its variance (but for
  // the sub-millimetre shift of turning about the map origin).
  EXPECT_NEAR(r.pose.translation().z(), 0.02, 0.002);
  EXPECT_NEAR(r.pose.translation().x(), 0.01, 1e-4);
  EXPECT_NEAR(r.pose.translation().y(), -0.02, 1e-4);
  // The prior's variance plus the per-frame floor (the odometry is never trusted more than that).
  EXPECT_NEAR(r.covariance(0, 0), 0.04 + std::pow(params.prior_floor_translation, 2), 1e-6);
  EXPECT_NEAR(r.covariance(5, 5), 0.04 + std::pow(params.prior_floor_rotation, 2), 1e-6);
  EXPECT_LT(r.covariance(2, 2), 1e-3);
}

TEST(TopologyMatcher, NodesBecomeConfidentOnlyAfterStableFrames) {
  MatcherParams params;
  params.stable_frames = 3;
  MatcherState state(params);
  const auto identity = Eigen::Isometry3d::Identity();
  const auto frame = observe(scene(5, false), identity, 0);
  EXPECT_EQ(match_topology(params, state, frame, identity, Covariance::Identity()).confident, 0);
  EXPECT_EQ(match_topology(params, state, frame, identity, Covariance::Identity()).confident, 0);
  const auto third = match_topology(params, state, frame, identity, Covariance::Identity());
  EXPECT_EQ(third.confident, static_cast<int>(frame.size()));
  // Nodes closer than merge_distance to one inserted before them in the frame merge into it.
  EXPECT_EQ(third.inserted + third.merged, static_cast<int>(frame.size()));
  EXPECT_GT(third.inserted, static_cast<int>(0.9 * frame.size()));
  // Seen again: merged into the same map nodes, nothing new.
  const auto fourth = match_topology(params, state, frame, identity, Covariance::Identity());
  EXPECT_EQ(fourth.inserted, 0);
  EXPECT_EQ(fourth.merged, static_cast<int>(frame.size()));
  EXPECT_EQ(state.take_changes().size(), state.map.size());
  EXPECT_TRUE(state.take_changes().empty());
}

TEST(TopologyMatcher, ANodeMovingWithTheRobotAlongItsNormalIsNotConfidentOneSlidingInItsPlaneIs) {
  MatcherParams params;  // stable_frames 3, stable_distance 1 cm + 20 % of the base's motion
  MatcherState state(params);
  // The base drives 4 cm per frame along x. Node 1 sits on a wall ahead (normal -x) and keeps its
  // distance in base_link: it lags, moving with the robot along its normal. Node 2 is on a side
  // wall (normal -y) and keeps its base_link position too: it slides within its own plane. Node 3
  // is fixed in the world on the wall ahead.
  int confident_last = 0;
  for (int k = 0; k < 6; ++k) {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation().x() = 0.04 * k;
    const std::vector<FrameNode> frame = {
        {1, {2.0, 0.0, 0.2}, -Eigen::Vector3d::UnitX(), kLabelWall},
        {2, {0.5, 1.0, 0.2}, -Eigen::Vector3d::UnitY(), kLabelWall},
        {3, {2.5 - 0.04 * k, 0.3, 0.2}, -Eigen::Vector3d::UnitX(), kLabelWall},
    };
    const MatchResult r = match_topology(params, state, frame, base, Covariance::Identity() * 1e-4);
    confident_last = r.confident;
  }
  // Only the sliding node and the fixed node are confident.
  EXPECT_EQ(confident_last, 2);
  params.stable_fraction = 1.0;  // any motion up to the base's own is allowed: the lagging node passes
  params.stable_distance = 0.05;
  MatcherState lenient(params);
  for (int k = 0; k < 6; ++k) {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation().x() = 0.04 * k;
    const std::vector<FrameNode> frame = {{1, {2.0, 0.0, 0.2}, -Eigen::Vector3d::UnitX(), kLabelWall}};
    confident_last = match_topology(params, lenient, frame, base, Covariance::Identity() * 1e-4).confident;
  }
  EXPECT_EQ(confident_last, 1);
}

TEST(TopologyMatcher, FusesWithThePriorAndGatesACorrectionThePriorRulesOut) {
  const auto identity = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d truth = motion(0.03, -0.02, 0.0, 0, 0, 1.0);
  const auto seed_and_match = [&](const MatcherParams& params, const Covariance& prior_cov, MatcherState& state) {
    run(state, params, observe(scene(1, false), identity, 0), identity);
    MatchResult r;
    for (int i = 0; i < params.stable_frames; ++i)
      r = match_topology(params, state, observe(scene(2, false), truth, 10000), identity, prior_cov);
    return r;
  };
  // A loose prior: the match wins.
  {
    const MatcherParams params;
    MatcherState state(params);
    const auto r = seed_and_match(params, Covariance::Identity() * 0.01, state);
    ASSERT_TRUE(r.corrected);
    EXPECT_LT((truth.inverse() * r.pose).translation().norm(), 0.005);
  }
  // A match that counts as a tenth of a node against a 1 mm / 0.06 deg prior: the pose stays
  // between, near the prior.
  {
    MatcherParams params;
    params.independent_matches = 0.1;
    params.prior_floor_translation = 1e-3;
    params.prior_floor_rotation = 1e-3;
    params.gate_chi2 = 1e12;
    MatcherState state(params);
    const auto r = seed_and_match(params, Covariance::Identity() * 1e-6, state);
    ASSERT_TRUE(r.corrected);
    EXPECT_LT(r.pose.translation().norm(), 0.5 * truth.translation().norm());
    EXPECT_GT(r.pose.translation().norm(), 1e-6) << "the match still pulls";
  }
  // The same tight prior against a match trusted node by node: the gate refuses the 3.6 cm
  // correction, keeps the prior and leaves the map alone.
  {
    MatcherParams params;
    params.independent_matches = 1e6;
    params.prior_floor_translation = 1e-3;
    params.prior_floor_rotation = 1e-3;
    MatcherState state(params);
    run(state, params, observe(scene(1, false), identity, 0), identity);
    const auto map_size = state.map.size();
    MatchResult r;
    for (int i = 0; i < params.stable_frames; ++i)
      r = match_topology(params, state, observe(scene(2, false), truth, 10000), identity, Covariance::Identity() * 1e-6);
    EXPECT_TRUE(r.gated);
    EXPECT_FALSE(r.corrected);
    EXPECT_GT(r.chi2, params.gate_chi2);
    EXPECT_LT((r.pose.translation()).norm(), 1e-12);
    EXPECT_EQ(state.map.size(), map_size);
  }
}

TEST(TopologyMatcher, CauchyWeightsKeepOutliersFromDraggingThePose) {
  const MatcherParams params;
  MatcherState state(params);
  const auto identity = Eigen::Isometry3d::Identity();
  run(state, params, observe(scene(1, false), identity, 0), identity);
  // One in ten of the nodes on the wall ahead sits 10 cm in front of it (a lagging patch).
  auto world = scene(2, false);
  int wall = 0, moved = 0;
  for (auto& s : world)
    if (s.n.x() < -0.9 && s.p.x() > 2.9 && wall++ % 10 == 0) {
      s.p.x() -= 0.10;
      ++moved;
    }
  ASSERT_GT(moved, 10);
  const auto r = run(state, params, observe(world, identity, 10000), identity);
  ASSERT_TRUE(r.corrected);
  EXPECT_LT(std::abs(r.pose.translation().x()), 0.004) << "outliers pulled the pose";
}

// Rough ground as safe ground: bumps of 3 cm over 1.2 m with their true normals.
std::vector<Surfel> bumps(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.03, 0.03);
  std::vector<Surfel> out;
  const double k = 2 * M_PI / 1.2, a = 0.03;
  for (double x = -1.0; x < 3.0; x += 0.1)
    for (double y = -2.0; y < 2.0; y += 0.1) {
      const double px = x + jitter(rng), py = y + jitter(rng);
      const double z = a * std::sin(k * px) * std::cos(k * py);
      const Eigen::Vector3d n =
          Eigen::Vector3d(-a * k * std::cos(k * px) * std::cos(k * py), a * k * std::sin(k * px) * std::sin(k * py), 1)
              .normalized();
      out.push_back({{px, py, z}, n, kLabelSafeGround});
    }
  return out;
}

TEST(TopologyMatcher, SafeGroundFixesHeightRollAndPitchButNotXYAndYawUnlessAskedTo) {
  const auto identity = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d truth = motion(0.04, -0.03, 0.0, 0, 0, 2.0);
  for (const bool horizontal : {false, true}) {
    MatcherParams params;
    params.ground_constrains_horizontal = horizontal;
    MatcherState state(params);
    run(state, params, observe(bumps(1), identity, 0), identity);
    const auto r = run(state, params, observe(bumps(2), truth, 10000), identity);
    ASSERT_TRUE(r.corrected);
    EXPECT_TRUE(r.constrained[2]);
    EXPECT_EQ(r.constrained[0], horizontal);
    EXPECT_EQ(r.constrained[1], horizontal);
    EXPECT_EQ(r.constrained[5], horizontal);
    if (horizontal) {
      EXPECT_NEAR(r.pose.translation().x(), 0.04, 0.01);
      EXPECT_NEAR(r.pose.translation().y(), -0.03, 0.01);
    } else {
      EXPECT_NEAR(r.pose.translation().x(), 0.0, 1e-3) << "the bumps moved the pose along the ground";
      EXPECT_NEAR(r.pose.translation().y(), 0.0, 1e-3);
    }
  }
}

TEST(TopologyMatcher, NodesWhoseNormalContradictsTheirLabelOrThatHaveNoneAreNotUsed) {
  const auto identity = Eigen::Isometry3d::Identity();
  auto world = scene(1, false);
  const std::size_t consistent = world.size();
  // Sparse-chain nodes: safe ground leaning 40 deg, a wall node 30 deg from horizontal, unknown.
  const Eigen::Vector3d leaning(std::sin(0.7), 0, std::cos(0.7)), tilted_wall(-std::cos(0.52), 0, std::sin(0.52));
  for (int i = 0; i < 20; ++i) {
    world.push_back({{0.5 + 0.05 * i, 0.3, 0.0}, leaning, kLabelSafeGround});
    world.push_back({{2.9, -0.5 + 0.05 * i, 0.3}, tilted_wall, kLabelWall});
    world.push_back({{1.0 + 0.05 * i, -0.4, 0.1}, -Eigen::Vector3d::UnitX(), kLabelUnknown});
  }
  MatcherParams params;
  MatcherState state(params);
  EXPECT_EQ(run(state, params, observe(world, identity, 0), identity).confident, static_cast<int>(consistent));
  params.label_normal_tolerance = M_PI_2;
  params.match_unknown = true;
  MatcherState all(params);
  EXPECT_EQ(run(all, params, observe(world, identity, 0), identity).confident, static_cast<int>(world.size()));
}

TEST(TopologyMatcher, RefusesBadParametersByName) {
  MatcherParams p;
  p.merge_distance = 1.0;
  try {
    MatcherState s(p);
    FAIL() << "accepted merge_distance above match_radius";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("merge_distance"), std::string::npos) << e.what();
  }
  for (const auto& [field, set] : std::vector<std::pair<std::string, void (*)(MatcherParams&)>>{
           {"stable_fraction", [](MatcherParams& m) { m.stable_fraction = 2; }},
           {"gate_chi2", [](MatcherParams& m) { m.gate_chi2 = 0; }},
           {"independent_matches", [](MatcherParams& m) { m.independent_matches = -1; }},
           {"stable_frames", [](MatcherParams& m) { m.stable_frames = 17; }}}) {
    MatcherParams bad;
    set(bad);
    try {
      MatcherState s(bad);
      FAIL() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

}  // namespace
