// A scenario with a goal run in-process with the cores of the full stack that steer the robot: the
// macro planner (cognitive map of the scenario's terrain at t = 0, the neural planner of Th. 4.2),
// the meso path follower (services/meso/behavior) and the micro locomotion core, as `felis sim
// run --motion navigate` runs it. The pose is the plant's ground truth, or the leg-inertial
// odometry core's estimate fed the runner's device readings (services/meso/localization, the
// odometry half of the localization service that stands between them in the stack; the map frame
// is the odometry frame at the start pose). A sudden obstacle is reported to the planner
// `obstacle_report_delay` after it appears, with its true footprint: the stand-in for the
// attention service's report (2-7 frames at 15 Hz in the stack).
//
//   NavigationDriver nav(robot, scenario, locomotion_params, {});   // plans start -> goal
//   while (!run.finished()) { nav.command(run, commands); run.set_commands(commands); run.step(); }
//   nav.report()   // plans, planned length, follower status
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "felis/behavior/path_follower.h"
#include "felis/localization/leg_odometry.h"
#include "felis/locomotion/controller.h"
#include "felis/sim/runner.h"
#include "felis/tools/scenario_walk.h"
#include "felis/tools/world_map.h"

namespace felis::tools {

enum class NavigationPose { kGroundTruth, kLegOdometry };

struct NavigationParams {
  behavior::PathFollowerParams follower;
  NavigationPose pose = NavigationPose::kGroundTruth;
  localization::LegOdometryParams odometry;  // with NavigationPose::kLegOdometry
  double provision_period = 0.05;  // s, the walking provision's rate in the stack (20 Hz)
  double max_turning_rate = 0.5;   // rad/s at locomotion direction 1 (the locomotion service's)
  double map_margin = 3.0;         // m around start and goal sampled into the map
  double map_spacing = 0.25;       // m
  double replan_interval = 2.0;    // s, at most one replan (off the path) per interval
  double obstacle_report_delay = 0.5;  // s after a sudden obstacle appears; < 0: never reported
};

struct NavigationReport {
  int plans = 0;                        // solved requests, the first included
  int failed_plans = 0;
  int obstacle_reports = 0;
  double planned_length = 0;            // m, the first plan's polyline
  std::vector<Eigen::Vector2d> path;    // the last plan's waypoints
  behavior::FollowStatus status = behavior::FollowStatus::kNoPath;
  double arrived_at = -1;               // s, first arrival
  double pose_error = 0;                // m, x-y, the follower's pose against the ground truth, last
  double max_pose_error = 0;            // m, over the run
};

// The leg odometry's inputs from one control period's device readings (encoders, foot board,
// IMU: the period's gyro and accelerometer samples averaged, the latest orientation), as the
// localization service assembles them from its topics. `q` and `qd` hold the joint values the
// inputs point to.
void fill_leg_odometry_inputs(const sim::PeriodMeasurements& m, std::vector<double>& q, std::vector<double>& qd,
                              localization::LegOdometryInputs& in);

class NavigationDriver {
 public:
  // Builds the map and plans; throws std::invalid_argument without a goal or with bad params.
  NavigationDriver(const robot::RobotDescription& robot, const sim::Scenario& scenario,
                   const locomotion::LocomotionParams& locomotion, const NavigationParams& params);
  ~NavigationDriver();
  NavigationDriver(NavigationDriver&&) noexcept;
  NavigationDriver& operator=(NavigationDriver&&) noexcept;

  // One control period: the provision (every provision_period) and the locomotion goals.
  void command(const sim::Runner& run, std::vector<sim::JointCommand>& commands);
  ScenarioDriver& locomotion();
  const behavior::Provision& provision() const;
  const NavigationReport& report() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::tools
