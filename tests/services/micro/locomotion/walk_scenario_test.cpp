// Closed loop: the locomotion core with its default parameters driving the Simbody plant
// in-process through the episode tool (tools/locomotion_episode; tests/ may join them, SPEC §1),
// short versions of the acceptance of issue #5: walks on flat ground and on ±2 cm rough terrain
// without falling, forward faster than 0.1 m/s, with a lateral-sequence footfall order, and
// holds its heading.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "felis/gait/gait_analysis.h"
#include "felis/tools/locomotion_episode.h"

namespace {

using felis::tools::EpisodeResult;
using felis::tools::EpisodeSpec;

EpisodeResult walk(felis::tools::WorldKind world, double seconds, double speed_stimulus) {
  EpisodeSpec spec;
  spec.world.kind = world;
  spec.world.amplitude = 0.02;
  spec.world.seed = 2;
  spec.seconds = seconds;
  spec.stimulus = felis::tools::StimulusSchedule::constant(speed_stimulus);
  return felis::tools::run_episode(spec);
}

void expect_walk(const EpisodeResult& e) {
  EXPECT_FALSE(e.fell) << "fell at " << e.fell_at << " s";
  EXPECT_GT(e.sagittal / e.time, 0.1);
  EXPECT_GE(e.gait.strides.size(), 15u);
  // Lateral sequence (lh, lf, rh, rf): Hildebrand's lateral phase between pace and trot.
  std::vector<double> phases;
  for (const auto& s : e.gait.strides) phases.push_back(s.lateral_phase);
  const double lateral_phase = felis::gait::circular_mean(phases);
  EXPECT_GT(lateral_phase, 0.1);
  EXPECT_LT(lateral_phase, 0.4);
  for (double d : e.gait.duty_factor) {
    EXPECT_GT(d, 0.3);
    EXPECT_LT(d, 0.95);
  }
  // The turning-rate feedback holds the heading.
  EXPECT_LT(std::abs(e.heading_drift), 15 * M_PI / 180);
}

}  // namespace

TEST(WalkScenario, WalksFifteenSecondsOnFlatGroundFasterThanTenCentimetresPerSecond) {
  expect_walk(walk(felis::tools::WorldKind::kFlat, 15.0, 1.0));
}

TEST(WalkScenario, WalksFifteenSecondsOnTwoCentimetreRoughTerrainWithoutFalling) {
  expect_walk(walk(felis::tools::WorldKind::kRough, 15.0, 1.0));
}
