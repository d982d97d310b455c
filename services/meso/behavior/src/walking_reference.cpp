#include "felis/behavior/walking_reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace felis::behavior {

WalkingReferences default_walking_references() {
  // `felis bench behaviour` on flat ground with config/steering.yaml, grid seeds 201 and 202: the
  // straight walk's speed, and the turning rate reached at a command of 0.3 rad/s where it was
  // measured and turns the commanded way. Left out: S_STIM 0.5 and 0.7 (0.0575 and 0.044 m/s, the
  // crawl blend is not monotone in S_STIM below 0.8).
  return {
      {0.6, 0.062, 0.0},  {0.8, 0.067, 0.0},    {0.9, 0.092, 0.0},  {1.0, 0.115, 0.030},
      {1.25, 0.129, 0.0}, {1.5, 0.2216, 0.0},  {1.75, 0.262, 0.0}, {2.0, 0.2903, 0.039},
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

}  // namespace

double stimulus_for_speed(const WalkingReferences& refs, double sagittal_speed) {
  return interpolate(refs, sagittal_speed, kSpeed, kStim);
}

double speed_at_stimulus(const WalkingReferences& refs, double speed_stimulus) {
  return interpolate(refs, speed_stimulus, kStim, kSpeed);
}


}  // namespace felis::behavior
