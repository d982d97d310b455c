// tools/locomotion_episode: scenario files run with the locomotion core through the sensor models.
#include <gtest/gtest.h>

#include <cstdint>
#include <numbers>
#include <optional>

#include "felis/locomotion/config.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/scenario.h"
#include "felis/tools/scenario_walk.h"

namespace {

const felis::robot::RobotDescription& robot() {
  static const auto r = felis::robot::load_default_robot_description();
  return r;
}

felis::sim::Scenario scenario(const char* name, double seconds) {
  felis::sim::Scenario s = felis::sim::load_scenario(std::string(FELIS_SCENARIOS) + "/" + name);
  s.duration = seconds;
  return s;
}

}  // namespace

TEST(ScenarioWalk, DefaultsWalkTheFlatScenarioThroughTheSensorModels) {
  const auto r = felis::tools::run_scenario_walk(robot(), scenario("flat_walk.yaml", 8.0), {});
  EXPECT_FALSE(r.fell) << "fell at " << r.fell_at;
  EXPECT_NEAR(r.time, 8.0, 0.01);
  EXPECT_GT(r.sagittal, 0.8);
  EXPECT_GE(r.gait.strides.size(), 6u);
}

TEST(ScenarioWalk, SameScenarioAndSeedGiveTheSameGait) {
  const auto s = scenario("gait_sweep.yaml", 4.0);
  const auto a = felis::tools::run_scenario_walk(robot(), s, {});
  const auto b = felis::tools::run_scenario_walk(robot(), s, {});
  EXPECT_EQ(a.sagittal, b.sagittal);
  ASSERT_EQ(a.gait.strides.size(), b.gait.strides.size());
  EXPECT_EQ(a.gait.duty_factor, b.gait.duty_factor);
}

TEST(ScenarioWalk, InjuryEventSetsTheLegsNociceptor) {
  felis::tools::ScenarioDriver driver(robot(), {});
  felis::sim::Runner run(robot(), scenario("leg_weak.yaml", 0.1));
  auto commands = run.commands();
  driver.command(run.measurements(), 1.0, 0.0, commands);
  EXPECT_EQ(driver.inputs().nociceptor[3], 0.0);
  driver.injure("rh");
  driver.command(run.measurements(), 1.0, 0.0, commands);
  EXPECT_EQ(driver.inputs().nociceptor[3], 1.0);
  EXPECT_EQ(driver.inputs().nociceptor[0], 0.0);
  EXPECT_EQ(commands.size(), robot().joints().size());
}

// The locomotion core with the stack's steering (config/steering.yaml) walks flat_walk.yaml at
// S_STIM 1 for `seconds` on `seed`, commanded `turning_rate` and `lateral`; `after_step` sees the
// plant before the first period and after every period. The heading change of the run, or
// nullopt when it fell.
namespace {

template <typename AfterStep>
std::optional<double> steered_walk(std::uint64_t seed, double seconds, double turning_rate, double lateral,
                                   AfterStep after_step) {
  static const auto params = felis::locomotion::load_locomotion_params(FELIS_STEERING);
  felis::sim::Scenario s = scenario("flat_walk.yaml", seconds);
  s.seed = seed;
  felis::sim::RunnerParams rp;
  rp.tof_rate = 0;
  rp.lrf = false;
  felis::sim::Runner run(robot(), s, rp);
  felis::tools::ScenarioDriver driver(robot(), params);
  auto commands = run.commands();
  after_step(run);
  while (!run.finished() && !run.fallen()) {
    driver.command(run.measurements(), 1.0, turning_rate / 0.5, commands, turning_rate, lateral);
    run.set_commands(commands);
    run.step();
    after_step(run);
  }
  if (run.fallen()) return std::nullopt;
  return run.outcome().heading_change;
}

}  // namespace

// The steering of a path follower (config/steering.yaml: the antisymmetric hip_z turn, README
// "Turning"): a commanded turning rate of +-0.1 rad/s at S_STIM 1 is tracked. `felis bench
// behaviour`, seed 201: 0.092-0.103 rad/s; here seed 2 over 20 s from the start, the first
// strides included: 89.5 deg of the 114.6 commanded for +0.1.
TEST(ScenarioWalk, SteeringTurnsTheWayTheTurningRateSays) {
  for (const double rate : {0.1, -0.1}) {
    const auto heading_change = steered_walk(2, 20.0, rate, 0.0, [](const felis::sim::Runner&) {});
    ASSERT_TRUE(heading_change) << "fell, turning rate " << rate;
    const double turned = *heading_change * 180.0 / std::numbers::pi;
    const double commanded = rate * 20.0 * 180.0 / std::numbers::pi;
    EXPECT_NEAR(turned, commanded, 0.3 * std::abs(commanded)) << "turning rate " << rate;
  }
}

// Coronal walking (locomotion README): lateral +-1 at S_STIM 1 walks sideways, along the body's
// y axis, the commanded way. `felis bench behaviour --laterals`, seeds 3 and 201 over 15 s from
// the start: 0.053-0.056 m/s (the body yaws away from the step by 0.5-0.6 rad meanwhile, README);
// here seed 4 (0.053-0.057 m/s by the bench).
TEST(ScenarioWalk, LateralWalksSidewaysTheWayItSays) {
  for (const double lateral : {1.0, -1.0}) {
    double sideways = 0;
    std::optional<Eigen::Vector2d> prev;
    const auto heading_change = steered_walk(4, 15.0, 0.0, lateral, [&](const felis::sim::Runner& run) {
      const Eigen::Matrix3d r = run.truth().base.orientation.toRotationMatrix();
      const Eigen::Vector2d p = run.truth().base.position.head<2>();
      if (prev) sideways += (p - *prev).dot(Eigen::Vector2d(r(0, 1), r(1, 1)).normalized());
      prev = p;
    });
    EXPECT_TRUE(heading_change) << "fell, lateral " << lateral;
    EXPECT_GT(sideways * lateral / 15.0, 0.045) << "lateral " << lateral << ": " << sideways << " m";
  }
}
