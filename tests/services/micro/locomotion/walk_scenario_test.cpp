// Closed loop: the locomotion core with its default parameters driving the Simbody plant
// in-process through the episode tool (tools/locomotion_episode; tests/ may join them, SPEC §1),
// short versions of the acceptance of issue #5: walks on flat ground and on ±2 cm rough terrain
// without falling, forward faster than 0.1 m/s, with a lateral-sequence footfall order, and
// holds its heading; walks slowly (S_STIM 0.5) on rough terrain; keeps walking straight after a
// leg injury with a changed gait; shows the thesis's gait sequence over one S_STIM ramp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "felis/gait/gait_analysis.h"
#include "felis/locomotion/config.h"
#include "felis/optimize/locomotion_problems.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/scenario.h"
#include "felis/tools/locomotion_episode.h"
#include "felis/tools/scenario_walk.h"

namespace {

using felis::tools::EpisodeResult;
using felis::tools::EpisodeSpec;

EpisodeSpec walk_spec(felis::tools::WorldKind world, double seconds, double speed_stimulus,
                      std::uint64_t terrain_seed = 2) {
  EpisodeSpec spec;
  spec.world.kind = world;
  spec.world.amplitude = 0.02;
  spec.world.seed = terrain_seed;
  spec.seconds = seconds;
  spec.stimulus = felis::tools::StimulusSchedule::constant(speed_stimulus);
  return spec;
}

EpisodeResult walk(felis::tools::WorldKind world, double seconds, double speed_stimulus) {
  return felis::tools::run_episode(walk_spec(world, seconds, speed_stimulus));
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
  expect_walk(walk(felis::tools::WorldKind::kFlat, 15.0, felis::locomotion::kTunedWalkStimulus));
}

TEST(WalkScenario, WalksFifteenSecondsOnTwoCentimetreRoughTerrainWithoutFalling) {
  expect_walk(walk(felis::tools::WorldKind::kRough, 15.0, felis::locomotion::kTunedWalkStimulus));
}

// Slow walking on ±2 cm rough ground on a 30 m field: no fall, the distance, >= 30 strides.
EpisodeResult expect_slow_walk(double speed_stimulus, double seconds, std::uint64_t seed, double min_distance) {
  EpisodeSpec spec = walk_spec(felis::tools::WorldKind::kRough, seconds, speed_stimulus, seed);
  spec.world.length = 30.0;
  const EpisodeResult e = felis::tools::run_episode(spec);
  EXPECT_FALSE(e.fell) << "fell at " << e.fell_at << " s";
  EXPECT_GT(e.sagittal, min_distance) << "heading drift " << e.heading_drift << " rad";
  EXPECT_GE(e.gait.strides.size(), 30u);
  return e;
}

class SlowWalk : public ::testing::TestWithParam<std::uint64_t> {};

// S_STIM 1 is the slow knot of the defaults' speed schedule (README reading 16); terrain seeds
// 2 and 6 were not among those it was tuned on.
TEST_P(SlowWalk, WalksSixtySecondsAtTheSlowKnotOnTwoCentimetreRoughTerrain) {
  expect_slow_walk(1.0, 60.0, GetParam(), 4.0);
}

INSTANTIATE_TEST_SUITE_P(TerrainSeeds, SlowWalk, ::testing::Values(2u, 6u));

class Crawl : public ::testing::TestWithParam<std::uint64_t> {};

// Th. 3.2.3.1's rough-terrain test: S_STIM 0.5, the crawl knot (reading 18), a 2 s stride.
// Terrain seeds 2 and 6 were not tuned on. The note gives the 900 s / 10-seed runs.
TEST_P(Crawl, WalksNinetySecondsAtHalfSpeedStimulusOnTwoCentimetreRoughTerrain) {
  const EpisodeResult e = expect_slow_walk(0.5, 90.0, GetParam(), 2.5);
  EXPECT_LT(std::abs(e.heading_drift), 1.0);  // the path bends, but the robot gets on
}

INSTANTIATE_TEST_SUITE_P(TerrainSeeds, Crawl, ::testing::Values(2u, 6u));

// Through the schedule's two blends (S_STIM 0.5 -> 1 -> 2) and out of them, on rough ground.
TEST(SpeedSchedule, WalksThroughTheBlendsFromCrawlToBaseWithoutFalling) {
  EpisodeSpec spec = walk_spec(felis::tools::WorldKind::kRough, 24.0, 0.3, 3);
  spec.stimulus = {0.3, 0.1};  // 0.3 -> 2.7
  const EpisodeResult e = felis::tools::run_episode(spec);
  EXPECT_FALSE(e.fell) << "fell at " << e.fell_at << " s";
  EXPECT_GT(e.sagittal, 2.0);
}

class LegInjury : public ::testing::TestWithParam<std::size_t> {};

// Th. 3.2.3.2: one leg weakened (servo torque limit x 0.4) with its nociceptor at 7 s.
TEST_P(LegInjury, KeepsWalkingStraightWithAChangedGait) {
  constexpr double kSeconds = 20.0, kInjury = 7.0;
  const EpisodeSpec healthy = walk_spec(felis::tools::WorldKind::kFlat, kSeconds, felis::locomotion::kTunedWalkStimulus);
  EpisodeSpec injured = healthy;
  injured.injury = felis::tools::LegInjury{GetParam(), kInjury, felis::sim::InjuryMode::kWeak, 0.4};
  felis::tools::EpisodeRunner runner;
  const EpisodeResult h = runner.run(healthy);
  const EpisodeResult e = runner.run(injured);
  ASSERT_FALSE(h.fell);
  EXPECT_FALSE(e.fell) << "fell at " << e.fell_at << " s";
  EXPECT_GE(e.sagittal, 0.5 * h.sagittal);
  EXPECT_LT(std::abs(e.heading_drift), 15 * M_PI / 180);
  const auto before = felis::gait::summarize(e.gait, 0.0, kInjury);
  const auto after = felis::gait::summarize(e.gait, kInjury + 1.0, kSeconds);
  EXPECT_TRUE(felis::gait::gait_changed(before, after))
      << felis::gait::to_json(before) << " -> " << felis::gait::to_json(after);
}

INSTANTIATE_TEST_SUITE_P(EachLeg, LegInjury, ::testing::Values(0u, 1u, 2u, 3u),
                         [](const auto& leg) { return std::string(felis::locomotion::kLegNames[leg.param]); });

// Th. 3.2.3.1, Fig. 3.15: the defaults over the gait_sweep scenario (S_STIM = time step / 1200,
// 0 to 5 over 6000 steps), run as `felis sim run --motion locomotion` runs it, through the sensor models:
// walk, amble, pace and trot in that order (issue #5; the symmetrical walk optional), each in a
// segment of at least 2 strides. Seeds 21 (the scenario's, tuned on) and 31 (not tuned on).
TEST(GaitSweep, DefaultsShowWalkAmblePaceTrotInTheThesisOrderThroughTheSensorModels) {
  const auto robot = felis::robot::load_default_robot_description();
  for (std::uint64_t seed : {21u, 31u}) {
    felis::sim::Scenario scenario = felis::sim::load_scenario(FELIS_GAIT_SWEEP_SCENARIO);
    scenario.seed = seed;
    const auto r = felis::tools::run_scenario_walk(robot, scenario, {});
    EXPECT_FALSE(r.fell) << "seed " << seed << " fell at " << r.fell_at << " s";
    EXPECT_EQ(felis::optimize::required_gait_order_score(r.gait, 2), 4u) << "seed " << seed << ": " << felis::gait::to_json(r.gait);
    EXPECT_GE(felis::optimize::gait_order_score(r.gait, 2), 4u) << "seed " << seed << ": " << felis::gait::to_json(r.gait);
  }
}
