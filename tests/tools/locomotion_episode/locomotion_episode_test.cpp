// tools/locomotion_episode: the closed loop of controller core and Simbody plant, in-process.
#include <gtest/gtest.h>

#include <cmath>

#include "felis/tools/locomotion_episode.h"

namespace loco = felis::locomotion;
using felis::tools::EpisodeResult;
using felis::tools::EpisodeRunner;
using felis::tools::EpisodeSpec;

namespace {

EpisodeSpec short_walk(double seconds) {
  EpisodeSpec spec;
  spec.seconds = seconds;
  spec.stimulus = felis::tools::StimulusSchedule::constant(loco::kTunedWalkStimulus);
  return spec;
}

void expect_same(const EpisodeResult& a, const EpisodeResult& b) {
  EXPECT_EQ(a.ticks, b.ticks);
  EXPECT_EQ(a.sagittal, b.sagittal);
  EXPECT_EQ(a.frontal, b.frontal);
  EXPECT_EQ(a.heading_drift, b.heading_drift);
  EXPECT_EQ(a.mean_acceleration, b.mean_acceleration);
  EXPECT_EQ(a.fell, b.fell);
  ASSERT_EQ(a.recording.size(), b.recording.size());
  for (std::size_t k = 0; k < a.recording.size(); ++k) {
    ASSERT_EQ(a.recording[k].x, b.recording[k].x) << "tick " << k;
    ASSERT_EQ(a.recording[k].force, b.recording[k].force) << "tick " << k;
  }
}

}  // namespace

TEST(LocomotionEpisode, SameSpecGivesTheSameResultTwice) {
  const auto spec = short_walk(1.0);
  expect_same(felis::tools::run_episode(spec), felis::tools::run_episode(spec));
}

TEST(LocomotionEpisode, RunnerReusingItsSettledPlantEqualsAFreshEpisode) {
  EpisodeRunner runner;
  auto spec = short_walk(1.0);
  const EpisodeResult fresh = felis::tools::run_episode(spec);
  expect_same(runner.run(spec), fresh);
  // Another episode in between (other S_STIM, an injury) must leave nothing behind.
  auto other = short_walk(0.5);
  other.stimulus = felis::tools::StimulusSchedule::constant(3.0);
  other.injury = felis::tools::LegInjury{loco::kRf, 0.1};
  runner.run(other);
  expect_same(runner.run(spec), fresh);
}

TEST(LocomotionEpisode, DefaultParametersWalkForwardOnFlatGround) {
  const EpisodeResult r = felis::tools::run_episode(short_walk(3.0));
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.ticks, 600u);
  EXPECT_GT(r.sagittal, 0.2);  // ~0.18 m/s
  EXPECT_LT(std::abs(r.frontal), r.sagittal);
  EXPECT_GT(r.mean_acceleration, 0.0);
  EXPECT_GE(r.gait.strides.size(), 3u);
}

TEST(LocomotionEpisode, InjuryReachesThePlantAndTheNociceptorAtItsTime) {
  auto spec = short_walk(1.0);
  spec.injury = felis::tools::LegInjury{loco::kLh, 0.5, felis::sim::InjuryMode::kWeak, 0.3};
  int checked_before = 0, checked_after = 0;
  const auto observer = [&](const felis::tools::TickView& v) {
    const int hip = v.model.legs[loco::kLh].hip_y;
    const int other = v.model.legs[loco::kRf].hip_y;
    const auto& joints = v.plant.state().joints;
    if (v.t < 0.5 - 1e-9) {
      EXPECT_EQ(joints[static_cast<std::size_t>(hip)].limit_scale, 1.0) << "t " << v.t;
      EXPECT_EQ(v.inputs.nociceptor[loco::kLh], 0.0) << "t " << v.t;
      ++checked_before;
    } else {
      EXPECT_DOUBLE_EQ(joints[static_cast<std::size_t>(hip)].limit_scale, 0.3) << "t " << v.t;
      EXPECT_EQ(v.inputs.nociceptor[loco::kLh], 1.0) << "t " << v.t;
      ++checked_after;
    }
    EXPECT_EQ(joints[static_cast<std::size_t>(other)].limit_scale, 1.0);
    EXPECT_EQ(v.inputs.nociceptor[loco::kRf], 0.0);
  };
  const EpisodeResult r = felis::tools::run_episode(spec, observer);
  EXPECT_TRUE(r.injured);
  EXPECT_EQ(checked_before, 100);
  EXPECT_EQ(checked_after, 100);
  EXPECT_NE(r.sagittal_since_injury, r.sagittal);
}

TEST(LocomotionEpisode, StopOnFallEndsTheEpisodeAtTheFall) {
  auto spec = short_walk(2.0);
  spec.fall_height = 10.0;  // "fallen" from the first tick
  spec.stop_on_fall = true;
  const EpisodeResult r = felis::tools::run_episode(spec);
  EXPECT_TRUE(r.fell);
  EXPECT_EQ(r.fell_at, 0.0);
  EXPECT_EQ(r.ticks, 0u);
}

TEST(LocomotionEpisode, ThesisRampRisesOneSixthPerSecondFromZero) {
  const auto s = felis::tools::StimulusSchedule::thesis_ramp();
  EXPECT_DOUBLE_EQ(s.at(0), 0.0);
  EXPECT_NEAR(s.at(1200 * 0.005), 1.0, 1e-12);  // step 1200
  const felis::tools::StimulusSchedule falling{0.5, -1};
  EXPECT_DOUBLE_EQ(falling.at(2), 0.0);
}

TEST(LocomotionEpisode, BadSpecIsRefusedNamingTheField) {
  auto spec = short_walk(1.0);
  spec.injury = felis::tools::LegInjury{7, 0.5};
  try {
    felis::tools::run_episode(spec);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("injury.leg"), std::string::npos) << e.what();
  }
}
