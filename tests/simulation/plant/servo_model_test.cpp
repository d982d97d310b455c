// The servo model against the MX e-manual figures it is built from.
#include <gtest/gtest.h>

#include <cmath>

#include "felis/robot/robot_description.h"
#include "felis/sim/servo_model.h"

namespace felis::sim {
namespace {

robot::ServoModel mx106() {
  const robot::RobotDescription robot = robot::load_default_robot_description();
  for (const auto& s : robot.servo_models()) {
    if (s.name == "MX-106") return s;
  }
  return {};
}

JointCommand position(double goal) {
  JointCommand c;
  c.mode = ServoMode::kPosition;
  c.position = goal;
  return c;
}

JointCommand current(double torque) {
  JointCommand c;
  c.mode = ServoMode::kCurrent;
  c.torque = torque;
  return c;
}

TEST(ServoModel, PositionModeHoldsWithoutTorqueAtTheGoal) {
  const ServoParams s = make_servo_params(mx106());
  EXPECT_DOUBLE_EQ(servo_torque(s, position(0.3), 0.3, 0.0, 1.0).motor, 0.0);
}

TEST(ServoModel, PositionGainIsTheControlTableConversion) {
  const ServoParams s = make_servo_params(mx106());
  // KPP = 850 / 128 PWM units per pulse, 4096 pulses per turn, 885 PWM units = full duty.
  const double e = 0.05;
  const double duty = 850.0 / 128 * (e * 4096 / (2 * M_PI)) / 885;
  EXPECT_NEAR(servo_torque(s, position(e), 0.0, 0.0, 1.0).motor, 8.4 * duty, 1e-9);
}

TEST(ServoModel, StallTorqueIsTheLimitForLargeErrors) {
  const ServoParams s = make_servo_params(mx106());
  EXPECT_DOUBLE_EQ(servo_torque(s, position(1.0), 0.0, 0.0, 1.0).motor, 8.4);
  EXPECT_DOUBLE_EQ(servo_torque(s, position(-1.0), 0.0, 0.0, 1.0).motor, -8.4);
}

TEST(ServoModel, TorqueFallsAlongTheTorqueSpeedLine) {
  const ServoParams s = make_servo_params(mx106());
  const double w0 = 45 * 2 * M_PI / 60;
  EXPECT_NEAR(servo_torque(s, position(10.0), 0.0, w0 / 2, 1.0).motor, 4.2, 1e-3);
  EXPECT_NEAR(servo_torque(s, position(10.0), 0.0, w0, 1.0).motor, 0.0, 1e-3);  // no-load speed
}

TEST(ServoModel, CurrentModeGivesTheGoalTorqueWithinTheVoltageLimit) {
  const ServoParams s = make_servo_params(mx106());
  EXPECT_NEAR(servo_torque(s, current(3.0), 0.0, 0.0, 1.0).motor, 3.0, 1e-12);
  EXPECT_NEAR(servo_torque(s, current(3.0), 0.0, 2.0, 1.0).motor, 3.0, 1e-12);
  // Near the no-load speed the supply cannot drive 3 N m any more.
  const double w = 4.0;
  EXPECT_NEAR(servo_torque(s, current(3.0), 0.0, w, 1.0).motor, 8.4 * (1 - w / s.no_load_speed), 1e-9);
  EXPECT_DOUBLE_EQ(servo_torque(s, current(50.0), 0.0, 0.0, 1.0).motor, 8.4);
}

TEST(ServoModel, WeakenedServoIsLimitedToItsScaledTorque) {
  const ServoParams s = make_servo_params(mx106());
  EXPECT_DOUBLE_EQ(servo_torque(s, position(1.0), 0.0, 0.0, 0.25).motor, 0.25 * 8.4);
  EXPECT_DOUBLE_EQ(servo_torque(s, current(8.0), 0.0, 0.0, 0.25).motor, 0.25 * 8.4);
}

TEST(ServoModel, TorqueOffLeavesOnlyGearFriction) {
  const ServoParams s = make_servo_params(mx106());
  JointCommand off;
  off.mode = ServoMode::kOff;
  const ServoTorque t = servo_torque(s, off, 0.0, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(t.motor, 0.0);
  EXPECT_LT(t.friction, 0.0);  // opposes the motion
  EXPECT_DOUBLE_EQ(servo_torque(s, position(1.0), 0.0, 1.0, 0.0).motor, 0.0);  // limp leg
}

TEST(ServoModel, MotorTorqueNeverExceedsTheLimitAnywhere) {
  const ServoParams s = make_servo_params(mx106());
  for (double scale : {1.0, 0.5}) {
    for (double e = -3; e <= 3; e += 0.25) {
      for (double w = -10; w <= 10; w += 0.5) {
        for (const JointCommand& c : {position(e), current(10 * e)}) {
          EXPECT_LE(std::abs(servo_torque(s, c, 0.0, w, scale).motor), scale * 8.4 + 1e-12);
        }
      }
    }
  }
}

TEST(ServoModel, BackEmfDampsMotionInPositionMode) {
  const ServoParams s = make_servo_params(mx106());
  // At the goal, moving: the motor brakes with tau_stall / w0 per rad/s.
  EXPECT_NEAR(servo_torque(s, position(0.0), 0.0, 0.1, 1.0).motor, -8.4 / s.no_load_speed * 0.1,
              1e-9);
}

}  // namespace
}  // namespace felis::sim
