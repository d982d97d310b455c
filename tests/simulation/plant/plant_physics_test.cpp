// Physical sanity of the plant: energy, torque limits, joint limits, the IMU's raw signals, timed
// obstacles and the hook switch.
#include <gtest/gtest.h>

#include "felis/robot/kinematics.h"
#include "plant_test_support.h"

namespace felis::sim {
namespace {

using testing::cat;

std::vector<JointCommand> all_off() {
  std::vector<JointCommand> c(cat().joints().size());
  for (JointCommand& j : c) j.mode = ServoMode::kOff;
  return c;
}

TEST(PlantPhysics, AnUnpoweredRobotNeverGainsEnergy) {
  Plant plant = Plant::create(cat(), flat_world());
  ASSERT_TRUE(plant.set_commands(all_off()).ok());
  double previous = plant.mechanical_energy();
  const double start = previous;
  double worst_gain = 0;
  for (int i = 0; i < 300; ++i) {  // 3 s: the collapse onto the bumpers and the rest after it
    ASSERT_EQ(plant.advance(0.01), StepStatus::kOk);
    const double e = plant.mechanical_energy();
    worst_gain = std::max(worst_gain, e - previous);
    previous = e;
  }
  EXPECT_LT(worst_gain, 1e-3);            // J, over any 10 ms (integration error only)
  EXPECT_LT(previous, start - 5.0);       // it fell: > 5 J of potential energy dissipated
  EXPECT_LT(plant.state().base.position.z(), 0.25);
}

TEST(PlantPhysics, LimpJointsStayNearTheirLimitStops) {
  Plant plant = Plant::create(cat(), flat_world());
  ASSERT_TRUE(plant.set_commands(all_off()).ok());
  double worst = 0;
  ASSERT_TRUE(testing::run(plant, 3.0, 0.01, nullptr, [&](const PlantState& s) {
    for (std::size_t j = 0; j < s.joints.size(); ++j) {
      const auto& lim = cat().joints()[j].limits;
      worst = std::max({worst, lim.lower - s.joints[j].position, s.joints[j].position - lim.upper});
    }
  }));
  EXPECT_LT(worst, 0.1);  // rad beyond a limit, under the robot's own weight
}

TEST(PlantPhysics, ServoTorqueNeverExceedsItsLimitAndReachesItWhenStalled) {
  Plant plant = Plant::create(cat(), flat_world());
  const TrotParams trot;
  ASSERT_TRUE(testing::run(plant, 4.0, 0.005,
                           [&](Plant& p, std::vector<JointCommand>& c) { trot_targets(cat(), trot, p.time(), c); },
                           nullptr));
  EXPECT_LE(plant.stats().max_effort_ratio, 1.0);
  // Now push the feet through the floor: straight legs against the ground stall the knees.
  std::vector<JointCommand> c = posture_commands(cat());
  for (const robot::Leg& leg : cat().legs()) {
    c[leg.knee].position = 0.0;
    c[leg.hip_y].position = 0.0;
  }
  ASSERT_TRUE(plant.set_commands(c).ok());
  double worst = 0;
  ASSERT_TRUE(testing::run(plant, 1.0, 0.005, nullptr, [&](const PlantState& s) {
    for (std::size_t j = 0; j < s.joints.size(); ++j) {
      worst = std::max(worst, std::abs(s.joints[j].effort) / cat().servo_of(static_cast<int>(j)).stall_torque);
    }
  }));
  EXPECT_LE(worst, 1.0);
  EXPECT_LE(plant.stats().max_effort_ratio, 1.0);
  EXPECT_DOUBLE_EQ(plant.stats().max_effort_ratio, 1.0);  // some servo saturated
}

TEST(PlantPhysics, ImuReadsGravityAtRestAndNothingInFreeFall) {
  Plant plant = Plant::create(cat(), slope_world(0.2));
  ASSERT_TRUE(testing::run(plant, 2.0, 0.01, nullptr, nullptr));
  const PlantState& s = plant.state();
  const Eigen::Vector3d expected = s.imu.orientation.inverse() * Eigen::Vector3d(0, 0, 9.81);
  EXPECT_LT((s.imu.specific_force - expected).norm(), 0.02);
  EXPECT_LT(s.imu.angular_velocity.norm(), 1e-3);
  EXPECT_GT(std::abs(s.imu.specific_force.x()), 1.0);  // tilted with the slope

  PlantParams high;
  high.base_clearance = 0.5;  // dropped from half a metre
  Plant falling = Plant::create(cat(), flat_world(), high);
  ASSERT_EQ(falling.advance(0.2), StepStatus::kOk);
  EXPECT_LT(falling.state().imu.specific_force.norm(), 0.05);
  EXPECT_NEAR(falling.state().base.linear_velocity.z(), -9.81 * 0.2, 0.01);
}

TEST(PlantPhysics, ABoxAppearingUnderAFootLiftsItFromItsAppearanceOn) {
  Plant probe = Plant::create(cat(), flat_world());
  ASSERT_TRUE(testing::run(probe, 1.0, 0.01, nullptr, nullptr));
  const int lf = 0;
  const Eigen::Vector3d foot = probe.state().feet[lf].position;
  World w = flat_world();
  Box b;
  b.name = "step";
  b.size = Eigen::Vector3d(0.08, 0.08, 0.012);
  b.pose.translation() = Eigen::Vector3d(foot.x(), foot.y(), 0.006);
  b.appears_at = 1.5;
  w.boxes.push_back(b);
  Plant plant = Plant::create(cat(), w);
  ASSERT_TRUE(testing::run(plant, 1.45, 0.01, nullptr, nullptr));
  const double before = plant.state().feet[lf].position.z();
  EXPECT_NEAR(before, foot.z(), 1e-6);  // identical to the run without the box so far
  ASSERT_TRUE(testing::run(plant, 1.0, 0.01, nullptr, nullptr));
  EXPECT_GT(plant.state().feet[lf].position.z(), before + 0.008);  // standing on the 12 mm box
  EXPECT_GT(plant.state().feet[lf].normal_force, 5.0);
}

TEST(PlantPhysics, HookSwitchFeelsARungInItsCavity) {
  const Plant probe = Plant::create(cat(), flat_world());
  const PlantState& s = probe.state();
  std::vector<double> q;
  for (const JointState& j : s.joints) q.push_back(j.position);
  std::vector<Eigen::Isometry3d> poses;
  robot::link_poses(cat(), q, poses);
  const robot::Leg& lf = cat().leg("lf");
  const robot::FootSensor& sensor = cat().foot_sensors()[lf.foot_sensor];
  const int tibia = cat().contacts()[lf.foot].link_index;
  const Eigen::Vector3d cavity = s.base.position + s.base.orientation * (poses[tibia] * sensor.touch_center);
  World w = flat_world();
  Rung r;
  r.name = "rung";
  r.center = cavity;
  r.axis = Eigen::Vector3d::UnitY();
  r.length = 0.05;
  r.radius = 0.005;
  w.rungs.push_back(r);
  const Plant plant = Plant::create(cat(), w);
  EXPECT_TRUE(plant.state().feet[0].touch);
  for (int l = 1; l < 4; ++l) EXPECT_FALSE(plant.state().feet[l].touch) << l;
}

TEST(PlantPhysics, FootSensorsMeasureTheirLegsShareOfTheWeight) {
  Plant plant = Plant::create(cat(), flat_world());
  ASSERT_TRUE(testing::run(plant, 2.0, 0.01, nullptr, nullptr));
  double sum = 0;
  for (const FootState& f : plant.state().feet) {
    EXPECT_TRUE(f.in_contact);
    EXPECT_GT(f.sensor_force, 10.0);
    EXPECT_LE(f.sensor_force, f.force.norm() + 1e-9);
    sum += f.normal_force;
  }
  EXPECT_NEAR(sum, cat().total_mass() * 9.81, 0.1);
}

}  // namespace
}  // namespace felis::sim
