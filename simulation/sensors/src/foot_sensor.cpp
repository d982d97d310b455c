#include "felis/sim/foot_sensor.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace felis::sim {

namespace {

constexpr std::uint64_t kFootStream = 0x666f6f74;  // "foot"

void require(bool ok, const char* param, const char* expected, double value) {
  if (!ok) {
    std::ostringstream s;
    s << "FootSensorParams: " << param << ": expected " << expected << ", got " << value;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

void check(const FootSensorParams& p) {
  require(std::isfinite(p.force_noise_sigma) && p.force_noise_sigma >= 0, "force_noise_sigma", ">= 0 N",
          p.force_noise_sigma);
  require(std::isfinite(p.force_full_scale) && p.force_full_scale > 0, "force_full_scale", "> 0 N",
          p.force_full_scale);
  require(p.adc_bits >= 0 && p.adc_bits <= 24, "adc_bits", "[0, 24]", p.adc_bits);
  require(std::isfinite(p.touch_on) && p.touch_on >= 0, "touch_on", ">= 0 N", p.touch_on);
  require(std::isfinite(p.touch_off) && p.touch_off >= 0 && p.touch_off <= p.touch_on, "touch_off",
          "[0, touch_on] N", p.touch_off);
}

FootSensorState make_foot_sensor_state(const FootSensorParams& p, std::uint64_t foot) {
  check(p);
  FootSensorState s;
  s.rng = Rng(derive_seed(p.seed, kFootStream, foot));
  return s;
}

FootReading read_foot_sensor(const FootSensorParams& p, FootSensorState& s, const FootTruth& truth) {
  if (!std::isfinite(truth.normal_force) || !std::isfinite(truth.switch_force)) {
    throw std::invalid_argument("read_foot_sensor: normal_force or switch_force is not finite");
  }
  FootReading r;
  double f = truth.normal_force + p.force_noise_sigma * s.rng.normal();
  f = std::clamp(f, 0.0, p.force_full_scale);
  if (p.adc_bits > 0) {
    const double lsb = p.force_full_scale / static_cast<double>((1u << p.adc_bits) - 1u);
    f = std::round(f / lsb) * lsb;
  }
  r.normal_force = f;
  if (s.touch) {
    if (truth.switch_force < p.touch_off) s.touch = false;
  } else if (truth.switch_force >= p.touch_on) {
    s.touch = true;
  }
  r.touch = s.touch;
  return r;
}

}  // namespace felis::sim
