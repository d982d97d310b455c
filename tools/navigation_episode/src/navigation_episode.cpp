#include "felis/tools/navigation_episode.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "felis/cognitive_map/cognitive_map.h"
#include "felis/planner/neural_planner.h"
#include "felis/planner/planning_graph.h"
#include "felis/sim/scripted_motion.h"

namespace felis::tools {

namespace cm = felis::cognitive_map;

void fill_leg_odometry_inputs(const sim::PeriodMeasurements& m, std::vector<double>& q, std::vector<double>& qd,
                              localization::LegOdometryInputs& in) {
  q.resize(m.joints.size());
  qd.resize(m.joints.size());
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    q[j] = m.joints[j].position;
    qd[j] = m.joints[j].velocity;
  }
  in.joint_positions = q;
  in.joint_velocities = qd;
  in.stamp = m.t;
  in.feet_valid = m.foot_valid;
  for (std::size_t l = 0; l < localization::kOdometryLegs && l < m.feet.size(); ++l) {
    in.foot_force[l] = m.feet[l].normal_force;
    in.foot_touch[l] = m.feet[l].touch;
  }
  in.imu_valid = !m.imu.empty();
  in.imu_acceleration_valid = in.imu_valid;
  if (in.imu_valid) {
    in.imu_angular_velocity.setZero();
    in.imu_linear_acceleration.setZero();
    for (const auto& s : m.imu) {
      in.imu_angular_velocity += s.sample.angular_velocity;
      in.imu_linear_acceleration += s.sample.linear_acceleration;
    }
    in.imu_angular_velocity /= static_cast<double>(m.imu.size());
    in.imu_linear_acceleration /= static_cast<double>(m.imu.size());
    in.imu_orientation = m.imu.back().sample.orientation;
  }
}

struct NavigationDriver::Impl {
  NavigationParams params;
  ScenarioDriver locomotion;
  std::optional<localization::LegOdometry> odometry;
  std::optional<localization::LegOdometryState> odometry_state;
  localization::LegOdometryInputs odometry_in;
  std::vector<double> q, qd;
  Eigen::Isometry2d start_pose = Eigen::Isometry2d::Identity();  // map -> odom
  double scenario_yaw = 0;
  behavior::Pose2 odometry_pose;
  std::vector<sim::JointCommand> stand;
  cm::CognitiveMap map;
  planner::PlanningGraph graph;
  planner::NeuralPlanner planner;
  Eigen::Vector2d goal;
  double goal_tolerance = 0;
  behavior::PathFollowerState follower;
  behavior::PathFollowerOutputs last;
  double next_provision = 0, last_replan = -1e9;
  bool walking = false;
  NavigationReport report;
  std::vector<sim::Box> sudden;  // boxes that appear during the run, not yet reported

  Impl(const robot::RobotDescription& robot, const sim::Scenario& scenario, const locomotion::LocomotionParams& lp,
       const NavigationParams& p)
      : params(p), locomotion(robot, lp), stand(sim::posture_commands(robot)) {
    if (!scenario.goal) throw std::invalid_argument("navigation: scenario '" + scenario.name + "' has no goal");
    behavior::validate(p.follower);
    if (!(p.provision_period > 0) || !(p.max_turning_rate > 0) || !(p.map_spacing > 0) || !(p.map_margin >= 0)) {
      throw std::invalid_argument("navigation: provision_period, max_turning_rate, map_spacing must be > 0");
    }
    goal = {scenario.goal->x, scenario.goal->y};
    goal_tolerance = scenario.goal->tolerance;
    const Eigen::Vector2d start(scenario.start.x, scenario.start.y);
    if (p.pose == NavigationPose::kLegOdometry) {
      odometry.emplace(localization::make_leg_odometry(robot, p.odometry));
      odometry_state.emplace(localization::make_leg_odometry_state(*odometry));
      start_pose = Eigen::Translation2d(start) * Eigen::Rotation2Dd(scenario.start.yaw);
      scenario_yaw = scenario.start.yaw;
      odometry_pose = behavior::Pose2{start.x(), start.y(), scenario.start.yaw};
    }
    WorldMapWindow window;
    window.spacing = p.map_spacing;
    window.x_min = std::min(start.x(), goal.x()) - p.map_margin;
    window.x_max = std::max(start.x(), goal.x()) + p.map_margin;
    window.y_min = std::min(start.y(), goal.y()) - p.map_margin;
    window.y_max = std::max(start.y(), goal.y()) + p.map_margin;
    const sim::World world = sim::build_world(scenario);
    for (const auto& b : world.boxes)
      if (b.appears_at && p.obstacle_report_delay >= 0) sudden.push_back(b);
    for (const auto& n : sample_world_map(world, window)) {
      cm::MapNode mn;
      mn.id = n.id;
      mn.position = n.position;
      mn.label = n.wall ? cm::Label::kWall : cm::Label::kSafeGround;
      map.upsert(mn);
    }
    graph = planner::build_planning_graph(map);
    planner.setup({&map, &graph});
    plan(start);
    if (report.plans > 0) report.planned_length = follower.arc.empty() ? 0.0 : follower.arc.back();
  }

  void plan(const Eigen::Vector2d& from) {
    planner::PlanRequest request;
    request.start = from;
    request.goal = goal;
    const planner::PlanResult r = planner.solve(request);
    if (!r.ok()) {
      ++report.failed_plans;
      behavior::clear_path(follower);
      return;
    }
    ++report.plans;
    std::vector<Eigen::Vector2d> path;
    path.reserve(r.waypoints.size() + 2);
    path.push_back(from);
    for (const auto& w : r.waypoints) path.emplace_back(w.head<2>());
    behavior::set_path(follower, path, goal_tolerance, goal);  // the path ends at the goal itself
    report.path = follower.path;
  }

  // The obstacle's axis-aligned footprint into the map, the costs around it, a new plan. The box
  // is read from the run's world: one placed relative to the robot is where it appeared.
  bool report_obstacles(double t, const sim::World& world, const Eigen::Vector2d& robot) {
    bool reported = false;
    for (auto it = sudden.begin(); it != sudden.end();) {
      if (t < *it->appears_at + params.obstacle_report_delay) {
        ++it;
        continue;
      }
      cm::ObstacleReport o;
      o.id = static_cast<std::uint32_t>(report.obstacle_reports + 1);
      const sim::Box& b = *std::find_if(world.boxes.begin(), world.boxes.end(), [&](const sim::Box& w) { return w.name == it->name; });
      o.center = b.pose.translation().head<2>();
      o.half_size = (b.pose.linear().cwiseAbs() * (b.size / 2)).head<2>();
      map.report_obstacle(o);
      planner::update_costs(graph, map, o.center, cm::obstacle_reach(map.embodiment(), o));
      ++report.obstacle_reports;
      reported = true;
      it = sudden.erase(it);
    }
    if (reported) plan(robot);
    return reported;
  }

  // Every control period, as the localization service steps it on each joint state.
  void step_odometry(const sim::PeriodMeasurements& m) {
    fill_leg_odometry_inputs(m, q, qd, odometry_in);
    const localization::OdometryEstimate& e = localization::step_leg_odometry(*odometry, *odometry_state, odometry_in);
    const Eigen::Matrix3d r = e.orientation.toRotationMatrix();
    const Eigen::Vector2d p = start_pose * Eigen::Vector2d(e.position.head<2>());
    odometry_pose = behavior::Pose2{p.x(), p.y(), scenario_yaw + std::atan2(r(1, 0), r(0, 0))};
  }

  void command(const sim::Runner& run, std::vector<sim::JointCommand>& commands) {
    const double t = run.time();
    if (odometry) step_odometry(run.measurements());
    if (t + 1e-9 >= next_provision) {
      next_provision = t + params.provision_period;
      const sim::PlantState& truth = run.truth();
      const Eigen::Matrix3d r = truth.base.orientation.toRotationMatrix();
      behavior::PathFollowerInputs in;
      in.time = t;
      in.pose = {truth.base.position.x(), truth.base.position.y(), std::atan2(r(1, 0), r(0, 0))};
      if (odometry) {
        report.pose_error = std::hypot(odometry_pose.x - in.pose.x, odometry_pose.y - in.pose.y);
        report.max_pose_error = std::max(report.max_pose_error, report.pose_error);
        in.pose = odometry_pose;
      }
      in.pose_time = t;
      report_obstacles(t, run.world(), {in.pose.x, in.pose.y});
      last = behavior::step_path_follower(params.follower, follower, in);
      if (last.status == behavior::FollowStatus::kOffPath && t - last_replan >= params.replan_interval) {
        last_replan = t;
        plan({in.pose.x, in.pose.y});
        last = behavior::step_path_follower(params.follower, follower, in);
      }
      if (last.status == behavior::FollowStatus::kArrived && report.arrived_at < 0) report.arrived_at = t;
      report.status = last.status;
    }
    const behavior::Provision& p = last.provision;
    if (p.stand || p.speed_stimulus <= 0) {
      walking = false;
      commands = stand;
      return;
    }
    if (!walking) locomotion.reset(run.measurements());
    walking = true;
    const double direction = std::clamp(p.turning_rate / params.max_turning_rate, -1.0, 1.0);
    locomotion.command(run.measurements(), p.speed_stimulus, direction, commands, p.turning_rate);
  }
};

NavigationDriver::NavigationDriver(const robot::RobotDescription& robot, const sim::Scenario& scenario,
                                   const locomotion::LocomotionParams& locomotion, const NavigationParams& params)
    : impl_(std::make_unique<Impl>(robot, scenario, locomotion, params)) {}
NavigationDriver::~NavigationDriver() = default;
NavigationDriver::NavigationDriver(NavigationDriver&&) noexcept = default;
NavigationDriver& NavigationDriver::operator=(NavigationDriver&&) noexcept = default;

void NavigationDriver::command(const sim::Runner& run, std::vector<sim::JointCommand>& commands) {
  impl_->command(run, commands);
}
ScenarioDriver& NavigationDriver::locomotion() { return impl_->locomotion; }
const behavior::Provision& NavigationDriver::provision() const { return impl_->last.provision; }
const NavigationReport& NavigationDriver::report() const { return impl_->report; }

}  // namespace felis::tools
