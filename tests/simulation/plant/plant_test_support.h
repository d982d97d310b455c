// Shared by the plant tests: the cat's description and a few run helpers.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "felis/robot/robot_description.h"
#include "felis/sim/plant.h"
#include "felis/sim/scripted_motion.h"
#include "felis/sim/worlds.h"

namespace felis::sim::testing {

inline const robot::RobotDescription& cat() {
  static const robot::RobotDescription d = robot::load_default_robot_description();
  return d;
}

// Roll and pitch of the torso (rad) from its orientation.
inline double tilt(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d up = q * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up.z(), -1.0, 1.0));
}

// Runs `seconds` in control periods of `period`, calling `control(plant, commands)` before each
// and `observe(state)` after each. Returns false if the plant diverged.
inline bool run(Plant& plant, double seconds, double period,
                const std::function<void(Plant&, std::vector<JointCommand>&)>& control,
                const std::function<void(const PlantState&)>& observe) {
  std::vector<JointCommand> cmd = plant.commands();
  const int n = static_cast<int>(std::lround(seconds / period));
  for (int i = 0; i < n; ++i) {
    if (control) {
      control(plant, cmd);
      if (!plant.set_commands(cmd).ok()) return false;
    }
    if (plant.advance(period) != StepStatus::kOk) return false;
    if (observe) observe(plant.state());
  }
  return true;
}

}  // namespace felis::sim::testing
