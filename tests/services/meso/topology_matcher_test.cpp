// Localization from the topology (Th. 5.1) on synthetic scenes: a known rigid motion of a
// box-and-walls scene is recovered; a flat floor is reported degenerate in x, y and yaw.
#include "felis/localization/topology_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using namespace felis::localization;

struct Surfel {
  Eigen::Vector3d p, n;
};

// Nodes on the floor, two walls and a box, on a jittered lattice of `spacing` (a GNG-like
// sampling: every call with another seed samples other points of the same surfaces).
std::vector<Surfel> scene(unsigned seed, bool floor_only, double spacing = 0.12) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * spacing, 0.3 * spacing);
  std::vector<Surfel> out;
  const auto plane = [&](Eigen::Vector3d origin, Eigen::Vector3d u, Eigen::Vector3d v, double lu, double lv,
                         Eigen::Vector3d n) {
    for (double a = 0.5 * spacing; a < lu; a += spacing)
      for (double b = 0.5 * spacing; b < lv; b += spacing)
        out.push_back({origin + (a + jitter(rng)) * u + (b + jitter(rng)) * v, n});
  };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  plane({-1.0, -2.0, 0.0}, X, Y, 4.0, 4.0, Z);
  if (floor_only) return out;
  plane({3.0, -2.0, 0.0}, Y, Z, 4.0, 1.0, -X);   // wall ahead
  plane({-1.0, 2.0, 0.0}, X, Z, 4.0, 1.0, -Y);   // wall to the left
  plane({1.2, -0.8, 0.0}, Y, Z, 0.6, 0.4, -X);   // box front face
  plane({1.2, -0.2, 0.0}, X, Z, 0.5, 0.4, Y);    // box left face
  plane({1.2, -0.8, 0.4}, X, Y, 0.5, 0.6, Z);    // box top
  return out;
}

std::vector<FrameNode> observe(const std::vector<Surfel>& world, const Eigen::Isometry3d& pose, std::uint32_t id0) {
  std::vector<FrameNode> frame;
  const Eigen::Isometry3d inv = pose.inverse();
  for (std::size_t i = 0; i < world.size(); ++i)
    frame.push_back({static_cast<std::uint32_t>(id0 + i), inv * world[i].p, inv.linear() * world[i].n, 2});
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
  EXPECT_NEAR(r.covariance(0, 0), 0.04, 1e-9);
  EXPECT_NEAR(r.covariance(5, 5), 0.04, 1e-9);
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

TEST(TopologyMatcher, RefusesBadParametersByName) {
  MatcherParams p;
  p.merge_distance = 1.0;
  try {
    MatcherState s(p);
    FAIL() << "accepted merge_distance above match_radius";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("merge_distance"), std::string::npos) << e.what();
  }
}

}  // namespace
