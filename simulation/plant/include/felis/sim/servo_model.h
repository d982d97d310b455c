// The Dynamixel MX servo as the plant sees it: a DC motor behind a gear train, driven by the
// servo's own position controller (position mode) or current controller (current mode), or with
// its torque off. Pure functions, no state. C++17.
//
// Motor: output torque tau = tau_stall (u - w / w0) for PWM duty u in [-1, 1] (the linear
// torque-speed line of the e-manual figures at 12 V: stall torque tau_stall, no-load speed w0),
// clipped to the current limit |tau| <= s tau_stall, where s is the health scale (1 healthy,
// 0 < s < 1 weakened, Th. 3.2.3.2). The back-EMF term -tau_stall w / w0 is the servo's natural
// damping; it vanishes with the torque off (H-bridge open).
//   position mode  u = clamp(KPP e - KPD w, -s, s), e = goal - q; KPP = P / 128 per pulse of
//                  error and KPD = D / 16 per pulse per ms (the control-table conversions of the
//                  MX 2.0 firmware), outputs in PWM units of which pwm_limit (885) is 100 %.
//   current mode   the duty that gives the goal torque, as far as the supply voltage allows:
//                  u = clamp(goal / tau_stall + w / w0, -1, 1), goal clipped to s tau_stall.
//   torque off     no motor torque (limp).
// Gear friction acts in every mode: -b w - tau_c tanh(w / w_c).
#pragma once

#include <cstdint>

#include "felis/robot/robot_description.h"

namespace felis::sim {

enum class ServoMode : std::uint8_t {
  kPosition,  // the servo's position loop tracks `position`
  kCurrent,   // the servo's current loop produces `torque`
  kOff,       // torque disabled: the joint is limp (gear friction only)
};

// One joint's command, as a controller or the HAL writes it to the servo.
struct JointCommand {
  ServoMode mode = ServoMode::kPosition;
  double position = 0;  // rad, goal position (kPosition), clamped to the joint limits
  double torque = 0;    // N m, goal output torque (kCurrent)
  int p_gain = -1;      // position P gain in control-table units; -1: the servo model's default
  int d_gain = -1;      // position D gain in control-table units; -1: the servo model's default
};

// The servo model in the units the simulation needs, derived once from robot::ServoModel.
struct ServoParams {
  double stall_torque = 0;      // N m
  double no_load_speed = 0;     // rad/s
  double rotor_inertia = 0;     // kg m^2, reflected to the output
  double viscous_friction = 0;  // N m s/rad
  double coulomb_friction = 0;  // N m
  double coulomb_velocity = 0.1;  // rad/s, w_c of the smoothed Coulomb friction
  double duty_per_p_rad = 0;    // duty per rad of error per unit of P gain
  double duty_per_d_rad_s = 0;  // duty per rad/s per unit of D gain
  int default_p_gain = 0;
  int default_d_gain = 0;
};

ServoParams make_servo_params(const robot::ServoModel& model, double coulomb_velocity = 0.1);

struct ServoTorque {
  double motor = 0;     // N m, the motor's output torque (what "present current" reports)
  double friction = 0;  // N m, gear friction
  double total() const { return motor + friction; }
};

// The torque on the joint at angle q (rad) and rate w (rad/s) under `command`, with health scale
// `scale` in [0, 1] (0 = torque off regardless of the command). `command.position` is taken as
// given: clamp it to the joint limits before.
ServoTorque servo_torque(const ServoParams& servo, const JointCommand& command, double q,
                         double w, double scale);

}  // namespace felis::sim
