#include "felis/tools/scenario_walk.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "felis/sim/scripted_motion.h"
#include "felis/tools/locomotion_episode.h"

namespace felis::tools {

namespace loco = felis::locomotion;

ScenarioDriver::ScenarioDriver(const robot::RobotDescription& robot, const loco::LocomotionParams& params)
    : model_(loco::make_locomotion_model(robot, params)),
      state_(loco::make_locomotion_state(model_)),
      in_(loco::make_locomotion_inputs(model_)),
      leg_(leg_indices(robot)) {}

void ScenarioDriver::injure(const std::string& leg) {
  for (std::size_t i = 0; i < loco::kLegs; ++i)
    if (leg == loco::kLegNames[i]) in_.nociceptor[i] = 1.0;
}

void ScenarioDriver::reset(const sim::PeriodMeasurements& m) {
  for (std::size_t j = 0; j < model_.joint_count; ++j) in_.joint_position[j] = m.joints[j].position;
  loco::reset_locomotion(model_, state_, in_.joint_position);
}

void ScenarioDriver::command(const sim::PeriodMeasurements& m, double speed_stimulus, double direction,
                             std::vector<sim::JointCommand>& commands, double turning_rate, double lateral) {
  in_.speed_stimulus = speed_stimulus;
  in_.direction = direction;
  in_.lateral = lateral;
  in_.turning_rate = turning_rate;
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    in_.joint_position[j] = m.joints[j].position;
    in_.joint_velocity[j] = m.joints[j].velocity;
  }
  for (std::size_t i = 0; i < loco::kLegs; ++i) {
    in_.foot_force[i] = m.feet[leg_[i]].normal_force;
    in_.foot_contact[i] = m.feet[leg_[i]].touch;
  }
  if (!m.imu.empty()) {
    const Eigen::Matrix3d r = m.imu.back().sample.orientation.toRotationMatrix();
    in_.roll = std::atan2(r(2, 1), r(2, 2));
    in_.pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
    in_.yaw_rate = (r * m.imu.back().sample.angular_velocity).z();  // about the vertical
  }
  const auto& out = loco::step_locomotion(model_, state_, in_);
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    commands[j].mode = sim::ServoMode::kPosition;
    commands[j].position = out.joint_target[j];
  }
}

gait::GaitSample gait_sample(const sim::PlantState& truth) {
  gait::GaitSample g;
  g.t = truth.time;
  for (std::size_t i = 0; i < gait::kLegs && i < truth.feet.size(); ++i) g.force[i] = truth.feet[i].normal_force;
  g.x = truth.base.position.x();
  g.y = truth.base.position.y();
  const Eigen::Matrix3d r = truth.base.orientation.toRotationMatrix();
  g.yaw = std::atan2(r(1, 0), r(0, 0));
  return g;
}

ScenarioWalkResult run_scenario_walk(const robot::RobotDescription& robot, const sim::Scenario& scenario,
                                     const loco::LocomotionParams& params) {
  sim::RunnerParams rp;
  rp.tof_rate = 0;
  rp.lrf = false;
  sim::Runner run(robot, scenario, rp);
  ScenarioDriver driver(robot, params);
  const sim::WalkingProvision provision = scenario.walking_provision.value_or(sim::WalkingProvision{});
  std::vector<sim::JointCommand> commands = sim::posture_commands(robot);
  gait::GaitRecording samples;
  samples.reserve(static_cast<std::size_t>(scenario.duration / scenario.control_period) + 1);
  const gait::GaitSample start = gait_sample(run.truth());
  while (!run.finished() && !run.fallen()) {
    driver.command(run.measurements(), provision.speed_stimulus_at(run.time()), provision.direction, commands);
    run.set_commands(commands);
    run.step();
    for (const auto& e : run.measurements().events) {
      if (e.kind != "leg_injured") continue;
      for (const auto& [k, v] : e.fields)
        if (k == "leg") driver.injure(v);
    }
    samples.push_back(gait_sample(run.truth()));
  }
  ScenarioWalkResult r;
  const sim::ScenarioOutcome outcome = run.outcome();
  r.gait = gait::analyze_gait(samples);
  r.fell = outcome.fell;
  r.fell_at = outcome.fall_time.value_or(-1.0);
  r.diverged = run.diverged();
  r.time = run.time();
  r.success = outcome.success;
  const gait::GaitSample end = samples.empty() ? start : samples.back();
  r.sagittal = std::cos(start.yaw) * (end.x - start.x) + std::sin(start.yaw) * (end.y - start.y);
  return r;
}

}  // namespace felis::tools
