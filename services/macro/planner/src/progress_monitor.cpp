#include "felis/planner/progress_monitor.h"

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace felis::planner {

void validate(const ProgressParams& params) {
  for (const auto& [v, name] : {std::pair{params.window, "window"}, std::pair{params.distance, "distance"}})
    if (!std::isfinite(v) || v <= 0)
      throw std::invalid_argument(std::string("progress: ") + name + ": " + std::to_string(v) + " (expected > 0)");
}

bool step_progress(const ProgressParams& params, ProgressState& state, double t, const Eigen::Vector2d& p) {
  assert(state.samples.empty() || t >= state.samples.back().first);
  auto& s = state.samples;
  s.emplace_back(t, p);
  // Keep the newest sample at or before t - window: it tells whether the window is spanned.
  while (s.size() > 2 && s[1].first <= t - params.window) s.pop_front();
  if (t - s.front().first < params.window) return false;
  for (const auto& [ts, q] : s)
    if ((q - p).norm() > params.distance) return false;
  s.clear();
  s.emplace_back(t, p);
  return true;
}

void reset_progress(ProgressState& state) { state.samples.clear(); }

}  // namespace felis::planner
