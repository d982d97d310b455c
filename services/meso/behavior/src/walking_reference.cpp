#include "felis/behavior/walking_reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace felis::behavior {

WalkingReferences default_walking_references() {
  return {
      {0.5, 0.045, 0.02},
      {1.0, 0.095, 0.035},
      {1.5, 0.15, 0.09},
      {2.0, 0.26, 0.12},
  };
}

void validate(const WalkingReferences& refs) {
  if (refs.empty()) throw std::invalid_argument("walking references: none");
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const auto& r = refs[i];
    const std::string row = "walking references[" + std::to_string(i) + "]";
    if (!std::isfinite(r.speed_stimulus) || !std::isfinite(r.sagittal_speed) || !std::isfinite(r.max_turning_rate)) {
      throw std::invalid_argument(row + ": not finite");
    }
    if (r.speed_stimulus <= 0 || r.sagittal_speed <= 0 || r.max_turning_rate < 0) {
      throw std::invalid_argument(row + ": speed_stimulus and sagittal_speed must be > 0, max_turning_rate >= 0");
    }
    if (i > 0 && (r.speed_stimulus <= refs[i - 1].speed_stimulus || r.sagittal_speed <= refs[i - 1].sagittal_speed)) {
      throw std::invalid_argument(row + ": speed_stimulus and sagittal_speed must increase");
    }
  }
}

namespace {

template <class X, class Y>
double interpolate(const WalkingReferences& refs, double x, X get_x, Y get_y) {
  if (x <= get_x(refs.front())) return get_y(refs.front()) * std::max(x, 0.0) / get_x(refs.front());
  if (x >= get_x(refs.back())) return get_y(refs.back());
  const auto hi = std::find_if(refs.begin(), refs.end(), [&](const WalkingReference& r) { return get_x(r) >= x; });
  const auto lo = hi - 1;
  const double w = (x - get_x(*lo)) / (get_x(*hi) - get_x(*lo));
  return get_y(*lo) + w * (get_y(*hi) - get_y(*lo));
}

const auto kStim = [](const WalkingReference& r) { return r.speed_stimulus; };
const auto kSpeed = [](const WalkingReference& r) { return r.sagittal_speed; };
const auto kTurn = [](const WalkingReference& r) { return r.max_turning_rate; };

}  // namespace

double stimulus_for_speed(const WalkingReferences& refs, double sagittal_speed) {
  return interpolate(refs, sagittal_speed, kSpeed, kStim);
}

double speed_at_stimulus(const WalkingReferences& refs, double speed_stimulus) {
  return interpolate(refs, speed_stimulus, kStim, kSpeed);
}

double turning_limit_at_stimulus(const WalkingReferences& refs, double speed_stimulus) {
  return interpolate(refs, speed_stimulus, kStim, kTurn);
}

}  // namespace felis::behavior
