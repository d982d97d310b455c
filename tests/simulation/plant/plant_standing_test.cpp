// Standing with the servos' own position loops holding the "stand" posture (the joint PD
// posture controller of issue #3), on flat ground and on the steepest slope of the scenarios.
#include <gtest/gtest.h>

#include "plant_test_support.h"

namespace felis::sim {
namespace {

using testing::cat;

struct StandResult {
  double drift = 0;           // m, base displacement after settling
  double foot_slide = 0;      // m, largest foot displacement after settling
  double max_penetration = 0;
  double max_tilt = 0;
  double min_height = 1e9;
  bool finite = true;
  bool ran = false;
  double load_error = 0;      // |sum of normal forces - weight| / weight at the end
};

StandResult stand(const World& world, double seconds, double settle = 1.0) {
  Plant plant = Plant::create(cat(), world);
  StandResult r;
  testing::run(plant, settle, 0.01, nullptr, nullptr);
  const PlantState start = plant.state();
  r.ran = testing::run(plant, seconds, 0.01, nullptr, [&](const PlantState& s) {
    r.drift = std::max(r.drift, (s.base.position - start.base.position).norm());
    for (std::size_t l = 0; l < s.feet.size(); ++l) {
      r.foot_slide = std::max(r.foot_slide, (s.feet[l].position - start.feet[l].position).norm());
      r.max_penetration = std::max(r.max_penetration, s.feet[l].penetration);
    }
    r.max_tilt = std::max(r.max_tilt, testing::tilt(s.base.orientation));
    r.min_height = std::min(r.min_height, s.base.position.z());
    r.finite = r.finite && s.base.position.allFinite() && s.base.linear_velocity.allFinite();
  });
  double load = 0;
  for (const ContactState& c : plant.state().contacts) load += c.force.z();
  const double weight = cat().total_mass() * plant.params().gravity;
  r.load_error = std::abs(load - weight) / weight;
  return r;
}

TEST(PlantStanding, HoldsStillForAMinuteOnFlatGround) {
  const StandResult r = stand(flat_world(), 60.0);
  ASSERT_TRUE(r.ran);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.drift, 0.01);
  EXPECT_LT(r.foot_slide, 0.005);
  EXPECT_LT(r.max_penetration, 0.005);
  EXPECT_GT(r.min_height, 0.35);
  EXPECT_LT(r.max_tilt, 0.05);
  EXPECT_LT(r.load_error, 1e-3);  // at rest the feet carry the weight, no more, no less
}

TEST(PlantStanding, HoldsOnATwentyDegreeSlopeWithoutSliding) {
  const StandResult r = stand(slope_world(20 * M_PI / 180), 20.0);
  ASSERT_TRUE(r.ran);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.drift, 0.02);
  EXPECT_LT(r.foot_slide, 0.02);
  EXPECT_LT(r.max_penetration, 0.005);
}

TEST(PlantStanding, SlidesDownASlopeSteeperThanItsFriction) {
  // tan(20 deg) = 0.36 > mu: friction cannot hold; the test that the holding above is friction.
  World w = slope_world(20 * M_PI / 180);
  w.ground.mu_static = 0.25;
  w.ground.mu_dynamic = 0.2;
  const StandResult r = stand(w, 2.0);
  EXPECT_GT(r.drift, 0.1);
}

}  // namespace
}  // namespace felis::sim
