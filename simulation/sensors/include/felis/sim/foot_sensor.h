// The foot sub-controller's sensors (Th. App. A.1.3, A.2): per foot a force-sensitive resistor
// between the paw's halves (normal force) and a micro-switch in the hook cavity (touch: paw
// pressed or hooked over a rung), read by an ATmega8 (10-bit ADC). Applied to the plant's
// noise-free contact forces. A pure step: params + state (switch position, random stream) +
// inputs -> outputs.
//
//   FootSensorState st = make_foot_sensor_state(params, foot_index);
//   FootReading r = read_foot_sensor(params, st, {normal_force, switch_force});
//
// Model: force = clamp(true + N(0, force_noise_sigma^2), 0, force_full_scale), quantised to
// force_full_scale / (2^adc_bits - 1). The switch closes when its force reaches touch_on and opens
// when it falls below touch_off (mechanical hysteresis); its force is the hook contact's (or the
// pad's, if the plant models the switch under the pad). C++17-clean.
#pragma once

#include <cstdint>

#include "felis/sim/random.h"

namespace felis::sim {

struct FootSensorParams {
  double force_noise_sigma = 0.2;  // N
  double force_full_scale = 100.0; // N, the FSR's saturation
  int adc_bits = 10;               // ATmega8 ADC; 0: no quantisation
  double touch_on = 1.5;           // N, switch closes at or above
  double touch_off = 0.8;          // N, switch opens below (<= touch_on)
  std::uint64_t seed = 0;
};

struct FootTruth {
  double normal_force = 0;  // N, on the force sensor (>= 0)
  double switch_force = 0;  // N, on the touch switch (>= 0)
};

struct FootReading {
  double normal_force = 0;  // N, as reported
  bool touch = false;
};

struct FootSensorState {
  bool touch = false;
  Rng rng;
};

// Throws std::invalid_argument naming the parameter.
void check(const FootSensorParams& params);
// foot: index of the foot in the robot description (selects its noise stream).
FootSensorState make_foot_sensor_state(const FootSensorParams& params, std::uint64_t foot);
FootReading read_foot_sensor(const FootSensorParams& params, FootSensorState& state, const FootTruth& truth);

}  // namespace felis::sim
