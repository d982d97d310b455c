// Progress along a plan: a robot that has stayed within `distance` of where it is for `window`
// while it had a path to follow is stuck against something attention does not report (a
// barrier's end caught by the body while turning, an obstacle under the head). The planner then
// places a contact obstacle ahead of the body and plans round it; a bumper's reading, made from
// the pose. Not from the thesis.
//
//   const ProgressParams params;              // validate(params) at the boundary
//   ProgressState state;
//   if (step_progress(params, state, t, xy)) ...   // stuck: report, replan; the window restarts
//   reset_progress(state);                    // no path, arrived: nothing to judge
#pragma once

#include <deque>
#include <utility>

#include <Eigen/Core>

namespace felis::planner {

struct ProgressParams {
  double window = 8.0;     // s of samples judged; longer than the path follower's start delay (2 s)
  double distance = 0.15;  // m: every sample of the window this close to the latest is no progress
};

// Throws std::invalid_argument naming the field: not finite or not positive.
void validate(const ProgressParams& params);

struct ProgressState {
  std::deque<std::pair<double, Eigen::Vector2d>> samples;  // (s, map x-y), oldest first
};

// One pose at time t (s, non-decreasing). True when the samples span the window and all lie
// within `distance` of p; the window then restarts from p.
bool step_progress(const ProgressParams& params, ProgressState& state, double t, const Eigen::Vector2d& p);
void reset_progress(ProgressState& state);

}  // namespace felis::planner
