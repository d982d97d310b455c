// A scripted open-loop trot (sinusoidal joint targets, not a CPG): a sanity check of contact and
// friction, which together must turn leg swings into forward motion.
#include <gtest/gtest.h>

#include "plant_test_support.h"

namespace felis::sim {
namespace {

using testing::cat;

TEST(PlantGait, OpenLoopTrotMovesTheBaseForward) {
  Plant plant = Plant::create(cat(), flat_world());
  const TrotParams trot;
  double max_tilt = 0, min_height = 1e9;
  int touchdowns = 0;
  std::vector<bool> was_in_contact(4, true);
  const bool ran = testing::run(
      plant, 6.0, 0.005,
      [&](Plant& p, std::vector<JointCommand>& c) { trot_targets(cat(), trot, p.time(), c); },
      [&](const PlantState& s) {
        max_tilt = std::max(max_tilt, testing::tilt(s.base.orientation));
        min_height = std::min(min_height, s.base.position.z());
        for (std::size_t l = 0; l < 4; ++l) {
          if (s.feet[l].in_contact && !was_in_contact[l]) ++touchdowns;
          was_in_contact[l] = s.feet[l].in_contact;
        }
      });
  ASSERT_TRUE(ran);
  const PlantState& s = plant.state();
  EXPECT_GT(s.base.position.x(), 0.5);                // forward, at > 0.1 m/s
  EXPECT_LT(std::abs(s.base.position.y()), 0.25 * s.base.position.x());  // roughly straight
  EXPECT_LT(max_tilt, 0.3);                           // upright
  EXPECT_GT(min_height, 0.3);
  EXPECT_GT(touchdowns, 30);                          // the feet really step (2 Hz, 4 feet)
}

TEST(PlantGait, StandingStillWithoutTheTrotGoesNowhere) {
  Plant plant = Plant::create(cat(), flat_world());
  ASSERT_TRUE(testing::run(plant, 6.0, 0.005, nullptr, nullptr));
  EXPECT_LT(std::abs(plant.state().base.position.x()), 0.02);
}

}  // namespace
}  // namespace felis::sim
