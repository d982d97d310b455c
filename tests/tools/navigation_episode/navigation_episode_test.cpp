#include "felis/tools/navigation_episode.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "felis/locomotion/config.h"
#include "felis/sim/scripted_motion.h"

namespace {

using felis::tools::NavigationDriver;
using felis::tools::NavigationParams;

const felis::robot::RobotDescription& robot() {
  static const auto r = felis::robot::load_default_robot_description();
  return r;
}

felis::sim::Scenario scenario(const std::string& name) {
  return felis::sim::load_scenario(std::string(FELIS_SCENARIOS) + "/" + name);
}

// The smallest distance from the polyline to an axis-aligned box (centre c, half extents h).
double clearance(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& c, const Eigen::Vector2d& h) {
  double best = 1e9;
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    for (int k = 0; k <= 200; ++k) {
      const Eigen::Vector2d p = path[i] + (path[i + 1] - path[i]) * (k / 200.0);
      const Eigen::Vector2d d = ((p - c).cwiseAbs() - h).cwiseMax(0.0);
      best = std::min(best, d.norm());
    }
  return best;
}

TEST(NavigationEpisode, PlansFromTheStartRoundTheWallToTheGoal) {
  const auto s = scenario("barrier_detour.yaml");
  const NavigationDriver nav(robot(), s, {}, {});
  const auto& r = nav.report();
  ASSERT_EQ(r.plans, 1);
  ASSERT_GE(r.path.size(), 3u);  // not the straight line
  EXPECT_NEAR((r.path.front() - Eigen::Vector2d(s.start.x, s.start.y)).norm(), 0, 1e-9);
  EXPECT_NEAR((r.path.back() - Eigen::Vector2d(s.goal->x, s.goal->y)).norm(), 0, 1e-9);
  // The wall: 0.25 x 2.0 m at (2.25, 0.5); the robot's half-width is about 0.1 m.
  EXPECT_GT(clearance(r.path, {2.25, 0.5}, {0.125, 1.0}), 0.1);
  EXPECT_GT(r.planned_length, 4.5);
  EXPECT_LT(r.planned_length, 6.0);
}

TEST(NavigationEpisode, RefusesAScenarioWithoutAGoal) {
  try {
    const NavigationDriver nav(robot(), scenario("flat_walk.yaml"), {}, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no goal"), std::string::npos) << e.what();
  }
}

// The default scenario's cuboid appears 1.4 m ahead at 6 s: reported to the planner 0.5 s later,
// the new path keeps off it, and the robot has walked forward on the provision meanwhile.
TEST(NavigationEpisode, ReportsTheSuddenObstacleAndReplansAroundIt) {
  auto s = scenario("default.yaml");
  s.duration = 7.0;
  felis::sim::RunnerParams rp;
  rp.tof_rate = 0;
  rp.lrf = false;
  felis::sim::Runner run(robot(), s, rp);
  NavigationDriver nav(robot(), s, felis::locomotion::load_locomotion_params(FELIS_STEERING), {});
  auto commands = felis::sim::posture_commands(robot());
  ASSERT_EQ(nav.report().plans, 1);
  while (!run.finished()) {
    nav.command(run, commands);
    run.set_commands(commands);
    run.step();
  }
  const auto& r = nav.report();
  EXPECT_EQ(r.obstacle_reports, 1);
  EXPECT_EQ(r.plans, 2);
  EXPECT_EQ(r.status, felis::behavior::FollowStatus::kFollowing);
  // cuboid_300x200x40 at (1.4, 0) turned by 90 deg: 0.2 m along x, 0.3 m along y.
  EXPECT_GT(clearance(r.path, {1.4, 0.0}, {0.1, 0.15}), 0.1);
  EXPECT_GT(run.truth().base.position.x(), 0.3);
  EXPECT_FALSE(run.fallen());
}

}  // namespace
