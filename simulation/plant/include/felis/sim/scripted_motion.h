// Scripted joint-target motions for tests and benchmarks of the plant: holding a posture and an
// open-loop trot of sinusoidal targets. Not controllers (no feedback; the CPG of Th. 3.2 lives in
// services/micro/locomotion): they exist so that tests and the benchmark drive the plant with one
// and the same motion. Pure, C++17, joints found by name through the robot description.
#pragma once

#include <vector>

#include "felis/robot/robot_description.h"
#include "felis/sim/servo_model.h"

namespace felis::sim {

// Diagonal pairs (lf + rh, rf + lh) in anti-phase. Per leg with phase p = 2 pi t / period
// (+ pi for rf, lh): hip_y = stand + a cos p (the foot swings forward while sin p > 0),
// knee = stand + lift max(0, sin p) (the swing foot is lifted). Amplitudes ramp in linearly
// over [ramp_start, ramp_start + ramp_time]. The LRF tilt servos sweep, counter-rotating.
struct TrotParams {
  double period = 0.5;          // s
  double hip_amplitude = 0.25;  // rad
  double knee_lift = 0.4;       // rad
  double ramp_start = 0.5;      // s
  double ramp_time = 1.0;       // s
  double lrf_amplitude = 1.0;   // rad
  double lrf_frequency = 0.5;   // Hz
};

// Position-mode commands holding `posture` (a posture name of the description).
std::vector<JointCommand> posture_commands(const robot::RobotDescription& robot,
                                           const char* posture = "stand");

// Writes the trot's targets at time t (s) into `commands` (one per joint; other fields kept).
void trot_targets(const robot::RobotDescription& robot, const TrotParams& params, double t,
                  std::vector<JointCommand>& commands);

}  // namespace felis::sim
