#include "felis/sim/scripted_motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace felis::sim {

std::vector<JointCommand> posture_commands(const robot::RobotDescription& robot,
                                           const char* posture) {
  const robot::Posture& p = robot.posture(posture);
  std::vector<JointCommand> c(robot.joints().size());
  for (std::size_t j = 0; j < c.size(); ++j) {
    c[j].mode = ServoMode::kPosition;
    c[j].position = p.positions[j];
  }
  return c;
}

void trot_targets(const robot::RobotDescription& robot, const TrotParams& params, double t,
                  std::vector<JointCommand>& commands) {
  if (commands.size() != robot.joints().size()) {
    throw std::invalid_argument("trot_targets: one command per joint expected");
  }
  const std::vector<double>& stand = robot.posture("stand").positions;
  const double ramp = std::clamp((t - params.ramp_start) / params.ramp_time, 0.0, 1.0);
  for (const robot::Leg& leg : robot.legs()) {
    const bool first_pair = (leg.left && leg.fore) || (!leg.left && !leg.fore);  // lf + rh
    const double phase = 2 * M_PI * t / params.period + (first_pair ? 0.0 : M_PI);
    commands[leg.hip_y].position = stand[leg.hip_y] + ramp * params.hip_amplitude * std::cos(phase);
    commands[leg.knee].position =
        stand[leg.knee] + ramp * params.knee_lift * std::max(0.0, std::sin(phase));
  }
  const double sweep = params.lrf_amplitude * std::sin(2 * M_PI * params.lrf_frequency * t);
  for (const robot::LrfSensor& lrf : robot.lrf_sensors()) {
    commands[robot.joint_index(lrf.tilt_joint)].position = sweep;
  }
}

}  // namespace felis::sim
