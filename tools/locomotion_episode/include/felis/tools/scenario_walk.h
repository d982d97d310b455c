// A scenario (simulation/scenarios/*.yaml) run in-process with the locomotion core fed through the
// runner's device models (encoders, the foot board, the IMU) as the locomotion service is fed:
// what `felis sim run --motion locomotion` runs and what the sweep optimizer can score. The gait
// tool reads the plant's ground-truth foot forces, as it does in `felis sim run`.
//
//   const sim::Scenario scenario = sim::load_scenario("simulation/scenarios/gait_sweep.yaml");
//   const ScenarioWalkResult r = run_scenario_walk(robot, scenario, params);   // r.gait, r.fell
#pragma once

#include <array>
#include <string>
#include <vector>

#include "felis/gait/gait_analysis.h"
#include "felis/locomotion/controller.h"
#include "felis/sim/runner.h"

namespace felis::tools {

// The locomotion core between the runner's device readings and the plant's servo goals.
class ScenarioDriver {
 public:
  // Throws std::invalid_argument (bad parameters, a leg of the core missing in the description).
  ScenarioDriver(const robot::RobotDescription& robot, const locomotion::LocomotionParams& params);
  // The nociceptor of a leg (lf, rf, lh, rh) goes to 1, from its injury event on.
  void injure(const std::string& leg);
  // One control period: readings in, position goals of every joint out. `turning_rate` (rad/s,
  // +: left) is tracked with the IMU's yaw rate, as the locomotion service tracks a walking
  // provision's; 0 holds the heading. `lateral` in [-1, 1] steps sideways (+: left).
  void command(const sim::PeriodMeasurements& m, double speed_stimulus, double direction,
               std::vector<sim::JointCommand>& commands, double turning_rate = 0, double lateral = 0);
  // Back to the initial state in the measured posture (a walk that resumes after standing).
  void reset(const sim::PeriodMeasurements& m);
  const locomotion::LocomotionState& state() const { return state_; }
  const locomotion::LocomotionInputs& inputs() const { return in_; }  // those of the last period

 private:
  locomotion::LocomotionModel model_;
  locomotion::LocomotionState state_;
  locomotion::LocomotionInputs in_;
  std::array<std::size_t, locomotion::kLegs> leg_{};
};

// The gait tool's sample of the plant's ground truth (foot normal forces, base x, y, yaw).
gait::GaitSample gait_sample(const sim::PlantState& truth);

struct ScenarioWalkResult {
  gait::GaitAnalysis gait;
  bool fell = false;       // the scenario's no_fall limits were crossed
  double fell_at = -1;     // s
  bool diverged = false;
  double time = 0;         // s simulated
  double sagittal = 0;     // m, along the start heading
  bool success = false;    // every success criterion of the scenario
};

// The whole scenario (ToF and LRFs off: the core does not read them), stopping at a fall.
// Throws std::invalid_argument as ScenarioDriver and sim::Runner do.
ScenarioWalkResult run_scenario_walk(const robot::RobotDescription& robot, const sim::Scenario& scenario,
                                     const locomotion::LocomotionParams& params);

}  // namespace felis::tools
