#include "felis/sim/servo_model.h"

#include <algorithm>
#include <cmath>

namespace felis::sim {

ServoParams make_servo_params(const robot::ServoModel& m, double coulomb_velocity) {
  ServoParams p;
  p.stall_torque = m.stall_torque;
  p.no_load_speed = m.no_load_speed;
  p.rotor_inertia = m.rotor_inertia;
  p.viscous_friction = m.viscous_friction;
  p.coulomb_friction = m.coulomb_friction;
  p.coulomb_velocity = coulomb_velocity;
  const double pulses_per_rad = m.resolution / (2 * M_PI);
  // KPP = P / 128 PWM units per pulse of error; KPD = D / 16 PWM units per pulse per ms.
  p.duty_per_p_rad = pulses_per_rad / 128.0 / m.pwm_limit;
  p.duty_per_d_rad_s = pulses_per_rad * 1e-3 / 16.0 / m.pwm_limit;
  p.default_p_gain = m.position_p_gain;
  p.default_d_gain = m.position_d_gain;
  return p;
}

ServoTorque servo_torque(const ServoParams& s, const JointCommand& c, double q, double w,
                         double scale) {
  ServoTorque t;
  t.friction = -s.viscous_friction * w - s.coulomb_friction * std::tanh(w / s.coulomb_velocity);
  if (c.mode == ServoMode::kOff || scale <= 0) return t;
  const double back_emf = w / s.no_load_speed;  // duty the motor's own EMF cancels
  double duty = 0;
  if (c.mode == ServoMode::kPosition) {
    const int p = c.p_gain >= 0 ? c.p_gain : s.default_p_gain;
    const int d = c.d_gain >= 0 ? c.d_gain : s.default_d_gain;
    duty = p * s.duty_per_p_rad * (c.position - q) - d * s.duty_per_d_rad_s * w;
    duty = std::clamp(duty, -scale, scale);
  } else {  // kCurrent
    const double goal = std::clamp(c.torque, -scale * s.stall_torque, scale * s.stall_torque);
    duty = std::clamp(goal / s.stall_torque + back_emf, -1.0, 1.0);
  }
  const double limit = scale * s.stall_torque;
  t.motor = std::clamp(s.stall_torque * (duty - back_emf), -limit, limit);
  return t;
}

}  // namespace felis::sim
