// Leg injury (Th. 3.2.3.2): at its event time a leg's servos go limp (torque off) or weak (a
// scaled torque limit); the robot sags toward the leg.
#include <gtest/gtest.h>

#include "plant_test_support.h"

namespace felis::sim {
namespace {

using testing::cat;

// Height of the torso's left-fore bottom corner (over the lf leg).
double lf_corner_height(const PlantState& s) {
  const Eigen::Vector3d corner(0.30, 0.125, -0.15);
  return (s.base.position + s.base.orientation * corner).z();
}

struct InjuryRun {
  double corner_drop = 0;         // m, from the event to `watch` seconds after it
  double roll = 0;                // rad, torso roll then (positive: left side down)
  double pitch = 0;               // rad, torso pitch then (positive: nose down)
  double lf_effort_before = 0;    // N m, |lf knee effort| just before the event
  double max_lf_effort_after = 0; // N m, any lf servo, from the first step after the event
  double rf_lh_load_gain = 0;     // N m, growth of the rf and lh knees' |effort| (the diagonal)
};

InjuryRun injure_at(double event, InjuryMode mode, double factor, double watch) {
  Plant plant = Plant::create(cat(), flat_world());
  const robot::Leg& lf = cat().leg("lf");
  const int rf_knee = cat().leg("rf").knee, lh_knee = cat().leg("lh").knee;
  InjuryRun r;
  testing::run(plant, event, 0.005, nullptr, nullptr);
  const PlantState before = plant.state();
  r.lf_effort_before = std::abs(before.joints[lf.knee].effort);
  if (mode != InjuryMode::kHealthy) plant.injure("lf", mode, factor);
  testing::run(plant, watch, 0.005, nullptr, [&](const PlantState& s) {
    for (int j : {lf.hip_y, lf.hip_x, lf.hip_z, lf.knee, lf.claw}) {
      r.max_lf_effort_after = std::max(r.max_lf_effort_after, std::abs(s.joints[j].effort));
    }
  });
  const PlantState& s = plant.state();
  r.corner_drop = lf_corner_height(before) - lf_corner_height(s);
  const Eigen::Matrix3d rot = s.base.orientation.toRotationMatrix();
  r.roll = std::atan2(-rot(2, 1), rot(2, 2));  // torso y axis tipping down: left side low
  r.pitch = std::asin(std::clamp(-rot(2, 0), -1.0, 1.0));
  r.rf_lh_load_gain = std::abs(s.joints[rf_knee].effort) + std::abs(s.joints[lh_knee].effort) -
                      std::abs(before.joints[rf_knee].effort) - std::abs(before.joints[lh_knee].effort);
  return r;
}

TEST(PlantInjury, ALimpLegStopsPushingAtItsEventTimeAndTheBodySagsTowardIt) {
  const InjuryRun r = injure_at(2.0, InjuryMode::kLimp, 0, 0.6);
  EXPECT_GT(r.lf_effort_before, 0.3);     // it was carrying its share
  EXPECT_EQ(r.max_lf_effort_after, 0.0);  // torque off: from the next step on the motors give nothing
  EXPECT_GT(r.rf_lh_load_gain, 1.0);      // the diagonal pair takes over the load
  EXPECT_GT(r.corner_drop, 0.02);         // the body sags over the limp leg ...
  EXPECT_GT(r.roll, 0.03);                // ... rolling to the left ...
  EXPECT_GT(r.pitch, 0.01);               // ... and pitching forward, toward lf
}

TEST(PlantInjury, AWeakLegSagsLessThanALimpOneAndAHealthyLegNotAtAll) {
  const InjuryRun healthy = injure_at(1.0, InjuryMode::kHealthy, 0, 0.6);
  const InjuryRun weak = injure_at(1.0, InjuryMode::kWeak, 0.05, 0.6);
  const InjuryRun limp = injure_at(1.0, InjuryMode::kLimp, 0, 0.6);
  EXPECT_LT(std::abs(healthy.corner_drop), 0.001);
  EXPECT_GT(weak.corner_drop, healthy.corner_drop + 0.003);
  EXPECT_GT(limp.corner_drop, weak.corner_drop + 0.003);
  EXPECT_LE(weak.max_lf_effort_after, 0.05 * 8.4 + 1e-12);  // the scaled stall torque
  EXPECT_GT(weak.max_lf_effort_after, 0.0);                 // weak, not off
}

TEST(PlantInjury, InjuryArgumentsAreChecked) {
  Plant plant = Plant::create(cat(), flat_world());
  EXPECT_THROW(plant.injure("lx", InjuryMode::kLimp), std::out_of_range);
  EXPECT_THROW(plant.injure("lf", InjuryMode::kWeak, 1.5), std::invalid_argument);
  EXPECT_THROW(plant.injure(4, InjuryMode::kLimp), std::out_of_range);
  plant.injure("rh", InjuryMode::kWeak, 0.5);
  EXPECT_DOUBLE_EQ(plant.state().joints[cat().leg("rh").knee].limit_scale, 0.5);
  plant.injure("rh", InjuryMode::kHealthy);
  EXPECT_DOUBLE_EQ(plant.state().joints[cat().leg("rh").knee].limit_scale, 1.0);
}

}  // namespace
}  // namespace felis::sim
