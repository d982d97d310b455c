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

// The plant (no ToF, no LRF) driven by the navigation cores on the stack's steering config.
struct Episode {
  Episode(const felis::sim::Scenario& s, const NavigationParams& p)
      : run(robot(), s, [] {
          felis::sim::RunnerParams rp;
          rp.tof_rate = 0;
          rp.lrf = false;
          return rp;
        }()),
        nav(robot(), s, felis::locomotion::load_locomotion_params(FELIS_STEERING), p),
        commands(felis::sim::posture_commands(robot())) {}
  void run_to_end() {
    while (!run.finished()) {
      nav.command(run, commands);
      run.set_commands(commands);
      run.step();
    }
  }
  felis::sim::Runner run;
  NavigationDriver nav;
  std::vector<felis::sim::JointCommand> commands;
};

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

// The default scenario's cuboid appears 1.4 m ahead of the robot at 6 s: reported to the planner
// 0.5 s later where it appeared, the new path keeps off it, and the robot has walked forward on the
// provision meanwhile.
TEST(NavigationEpisode, ReportsTheSuddenObstacleAndReplansAroundIt) {
  auto s = scenario("default.yaml");
  s.duration = 7.0;
  Episode e(s, {});
  ASSERT_EQ(e.nav.report().plans, 1);
  e.run_to_end();
  const auto& run = e.run;
  const auto& r = e.nav.report();
  EXPECT_EQ(r.obstacle_reports, 1);
  EXPECT_EQ(r.plans, 2);
  EXPECT_EQ(r.status, felis::behavior::FollowStatus::kFollowing);
  const auto& box = run.world().boxes.back();
  ASSERT_EQ(box.name, "cuboid_300x200x40");
  const Eigen::Vector2d at = box.pose.translation().head<2>();
  EXPECT_GT(at.norm(), 1.4 + 0.3);  // ahead of where the robot had walked to by 6 s
  const Eigen::Vector2d half = (box.pose.linear().cwiseAbs() * (box.size / 2)).head<2>();
  EXPECT_GT(clearance(r.path, at, half), 0.1);
  EXPECT_GT(run.truth().base.position.x(), 0.3);
  EXPECT_FALSE(run.fallen());
}

// With the leg odometry as the pose (--pose odometry) the follower steers on the estimate: it walks
// the first path 10 s at S_STIM 1 with the estimate never equal to the truth yet within 5 % of the
// distance walked (the odometry's own figures are in services/meso/README.md).
TEST(NavigationEpisode, SteersOnTheLegOdometryEstimate) {
  auto s = scenario("default.yaml");
  s.duration = 10.0;
  NavigationParams p;
  p.pose = felis::tools::NavigationPose::kLegOdometry;
  p.obstacle_report_delay = -1;
  Episode e(s, p);
  e.run_to_end();
  const auto& run = e.run;
  const auto& r = e.nav.report();
  const double walked = run.truth().base.position.head<2>().norm();
  EXPECT_GT(walked, 0.6);
  EXPECT_GT(r.max_pose_error, 0.0);
  EXPECT_LE(r.pose_error, r.max_pose_error);
  EXPECT_LT(r.pose_error, 0.05 * walked) << "walked " << walked << " m";
  EXPECT_EQ(r.status, felis::behavior::FollowStatus::kFollowing);
  EXPECT_FALSE(run.fallen());
}

}  // namespace
