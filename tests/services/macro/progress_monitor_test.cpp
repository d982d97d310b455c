// The planner's progress monitor (progress_monitor.h): stuck means staying put for the window.
#include "felis/planner/progress_monitor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using felis::planner::ProgressParams;
using felis::planner::ProgressState;
using felis::planner::reset_progress;
using felis::planner::step_progress;

namespace {

// Samples at 20 Hz from t0 for `seconds`, at x(t); the first time step_progress said stuck, or -1.
template <typename X>
double first_stuck(const ProgressParams& p, ProgressState& s, double t0, double seconds, X x) {
  for (int k = 0; k <= static_cast<int>(seconds * 20); ++k) {
    const double t = t0 + k * 0.05;
    if (step_progress(p, s, t, {x(t), 0.0})) return t;
  }
  return -1;
}

}  // namespace

TEST(ProgressMonitor, StandingStillForTheWindowIsStuckAndTheWindowRestarts) {
  const ProgressParams p;  // 8 s, 0.15 m
  ProgressState s;
  EXPECT_NEAR(first_stuck(p, s, 100.0, 20.0, [](double t) { return 0.01 * std::sin(t); }), 108.0, 1e-9);
  // The window restarts at the report: the next one a window later.
  EXPECT_NEAR(first_stuck(p, s, 108.05, 20.0, [](double) { return 0.0; }), 116.0, 1e-9);
}

TEST(ProgressMonitor, WalkingOrPacingFartherThanTheDistanceIsProgress) {
  const ProgressParams p;
  ProgressState walk;
  EXPECT_LT(first_stuck(p, walk, 0.0, 30.0, [](double t) { return 0.1 * t; }), 0);
  // Pacing +-0.2 m back and forth is not stuck; rocking +-0.05 m is.
  ProgressState pace;
  EXPECT_LT(first_stuck(p, pace, 0.0, 30.0, [](double t) { return 0.2 * std::sin(t); }), 0);
  ProgressState rock;
  EXPECT_GT(first_stuck(p, rock, 0.0, 30.0, [](double t) { return 0.05 * std::sin(t); }), 0);
}

TEST(ProgressMonitor, ResetForgetsTheSamplesAndBadParamsAreNamed) {
  const ProgressParams p;
  ProgressState s;
  EXPECT_LT(first_stuck(p, s, 0.0, 7.0, [](double) { return 0.0; }), 0);
  reset_progress(s);
  EXPECT_NEAR(first_stuck(p, s, 7.05, 10.0, [](double) { return 0.0; }), 15.05, 1e-9);
  for (const auto& [field, bad] : {std::pair{"window", ProgressParams{0.0, 0.15}},
                                   std::pair{"distance", ProgressParams{8.0, -1.0}},
                                   std::pair{"window", ProgressParams{NAN, 0.15}}}) {
    try {
      validate(bad);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}
