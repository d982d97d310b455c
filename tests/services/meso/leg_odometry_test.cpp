// The leg-inertial odometry core on synthetic kinematics: joint angles solved (inverse kinematics
// by damped least squares on the description's forward kinematics) so that the stance feet stay
// fixed in the world while the base moves by a known amount; no stance legs; a slipping foot; a
// loaded foot still swinging with one other leg in stance; every stance foot sliding at once (the
// accelerometer's bridge); the heading filter; bad params.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "felis/localization/leg_odometry.h"
#include "felis/robot/kinematics.h"

using namespace felis;
using namespace felis::localization;

namespace {

const robot::RobotDescription& robot_description() {
  static const robot::RobotDescription r = robot::load_default_robot_description();
  return r;
}

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

// World position of leg l's foot sphere centre.
Eigen::Vector3d foot_world(const Pose& base, const std::vector<double>& q, std::size_t l) {
  const auto& robot = robot_description();
  return base.position + base.rotation * robot::contact_position(robot, q, robot.legs()[l].foot);
}

// Moves leg l's hip_y, hip_x and knee so that its foot sphere centre is at `target` (world).
void solve_leg(const Pose& base, std::vector<double>& q, std::size_t l, const Eigen::Vector3d& target) {
  const robot::Leg& leg = robot_description().legs()[l];
  const std::array<int, 3> joints = {leg.hip_y, leg.hip_x, leg.knee};
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector3d err = target - foot_world(base, q, l);
    if (err.norm() < 1e-10) return;
    Eigen::Matrix3d jac;
    for (int c = 0; c < 3; ++c) {
      std::vector<double> dq = q;
      dq[joints[c]] += 1e-7;
      jac.col(c) = (foot_world(base, dq, l) - foot_world(base, q, l)) / 1e-7;
    }
    const Eigen::Matrix3d normal = jac.transpose() * jac + 1e-9 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d step = normal.ldlt().solve(jac.transpose() * err);
    for (int c = 0; c < 3; ++c) q[joints[c]] += step[c];
  }
  ASSERT_LT((target - foot_world(base, q, l)).norm(), 1e-8) << "leg " << l;
}

// Rotation of leg l's foot link in the (level, unrotated) base.
Eigen::Matrix3d tibia_rotation(const std::vector<double>& q, std::size_t l) {
  const auto& robot = robot_description();
  std::vector<Eigen::Isometry3d> poses;
  robot::link_poses(robot, q, poses);
  return poses[robot.contacts()[robot.legs()[l].foot].link_index].linear();
}

struct Tick {
  std::vector<double> q, qd;
  LegOdometryInputs in;
};

// Fills `in` for level IMU readings (identity orientation, no rotation, no acceleration) and four
// loaded feet.
void level_inputs(Tick& tick, double t, double force = 20.0) {
  tick.in.stamp = t;
  tick.in.joint_positions = tick.q;
  tick.in.joint_velocities = tick.qd;
  tick.in.foot_force.fill(force);
  tick.in.foot_touch.fill(false);
  tick.in.imu_orientation = Eigen::Quaterniond::Identity();
  tick.in.imu_angular_velocity.setZero();
  tick.in.imu_linear_acceleration = Eigen::Vector3d(0, 0, kGravity);
  tick.in.imu_acceleration_valid = true;
  tick.in.imu_valid = true;
  tick.in.feet_valid = true;
}

std::vector<double> stand() { return robot_description().posture("stand").positions; }

constexpr double kDt = 0.005;

// The base moves along x by `distance` over `ticks` with the feet fixed (or, `rolling`, rolling
// without slip: the sphere centre advances by r times the tibia's pitch change). Returns the
// estimate at the end.
OdometryEstimate walk_base(const LegOdometryParams& params, double distance, int ticks, bool rolling) {
  const auto& robot = robot_description();
  const LegOdometry odo = make_leg_odometry(robot, params);
  LegOdometryState st = make_leg_odometry_state(odo);
  Pose base;
  Tick tick;
  tick.q = stand();
  tick.qd.assign(tick.q.size(), 0.0);
  std::array<Eigen::Vector3d, kOdometryLegs> feet;
  for (std::size_t l = 0; l < kOdometryLegs; ++l) feet[l] = foot_world(base, tick.q, l);
  level_inputs(tick, 0);
  OdometryEstimate e = step_leg_odometry(odo, st, tick.in);
  EXPECT_NEAR(e.position.norm(), e.position.z(), 1e-12);
  for (int k = 1; k <= ticks; ++k) {
    const std::vector<double> q_prev = tick.q;
    base.position.x() = distance * k / ticks;
    for (std::size_t l = 0; l < kOdometryLegs; ++l) {
      const robot::Leg& leg = robot.legs()[l];
      Eigen::Vector3d target = feet[l];
      // Rolling: iterate the centre's advance with the tibia pitch it results in.
      for (int it = 0; it < (rolling ? 4 : 1); ++it) {
        solve_leg(base, tick.q, l, target);
        if (!rolling) break;
        const Eigen::AngleAxisd turn(tibia_rotation(tick.q, l) * tibia_rotation(q_prev, l).transpose());
        target = feet[l] + robot.contacts()[leg.foot].radius * (turn.angle() * turn.axis()).cross(Eigen::Vector3d::UnitZ());
      }
      feet[l] = target;
    }
    for (std::size_t j = 0; j < tick.q.size(); ++j) tick.qd[j] = (tick.q[j] - q_prev[j]) / kDt;
    level_inputs(tick, k * kDt);
    e = step_leg_odometry(odo, st, tick.in);
  }
  return e;
}

LegOdometryParams fixed_feet() {
  LegOdometryParams p;
  p.rolling_contact = false;
  return p;
}

// The base moves along x at `speed` (m/s), level, with every foot fixed and loaded for the first
// 20 ticks; from tick 21 on, leg l's foot sphere centre moves along x at feet[l].velocity (m/s,
// world) under feet[l].force (N). Joint velocities are the joint angles' differences over the tick.
struct FootPhase {
  double velocity = 0;
  double force = 20;
};
struct SlideRun {
  std::vector<OdometryEstimate> estimates;  // ticks 0..ticks
  std::vector<double> base_x;               // m, the true base x at each tick
};
SlideRun slide(const LegOdometryParams& params, double speed, const std::array<FootPhase, kOdometryLegs>& feet_after,
               int ticks, bool accelerometer = true) {
  const LegOdometry odo = make_leg_odometry(robot_description(), params);
  LegOdometryState st = make_leg_odometry_state(odo);
  Pose base;
  Tick tick;
  tick.q = stand();
  tick.qd.assign(tick.q.size(), 0.0);
  std::array<Eigen::Vector3d, kOdometryLegs> feet;
  for (std::size_t l = 0; l < kOdometryLegs; ++l) feet[l] = foot_world(base, tick.q, l);
  SlideRun out;
  level_inputs(tick, 0);
  out.estimates.push_back(step_leg_odometry(odo, st, tick.in));
  out.base_x.push_back(0);
  for (int k = 1; k <= ticks; ++k) {
    const std::vector<double> q_prev = tick.q;
    base.position.x() = speed * k * kDt;
    for (std::size_t l = 0; l < kOdometryLegs; ++l) {
      if (k > 20) feet[l].x() += feet_after[l].velocity * kDt;
      solve_leg(base, tick.q, l, feet[l]);
    }
    for (std::size_t j = 0; j < tick.q.size(); ++j) tick.qd[j] = (tick.q[j] - q_prev[j]) / kDt;
    level_inputs(tick, k * kDt);
    tick.in.imu_acceleration_valid = accelerometer;
    if (k > 20)
      for (std::size_t l = 0; l < kOdometryLegs; ++l) tick.in.foot_force[l] = feet_after[l].force;
    out.estimates.push_back(step_leg_odometry(odo, st, tick.in));
    out.base_x.push_back(base.position.x());
  }
  return out;
}

}  // namespace

TEST(LegOdometry, StartsOnTheGroundUnderTheBase) {
  const LegOdometry odo = make_leg_odometry(robot_description(), {});
  LegOdometryState st = make_leg_odometry_state(odo);
  Tick tick;
  tick.q = stand();
  level_inputs(tick, 1.0);
  const OdometryEstimate& e = step_leg_odometry(odo, st, tick.in);
  EXPECT_EQ(e.position.head<2>().norm(), 0.0);
  // Stand: torso centre about 0.41 m above the ground (felis_cat.yaml).
  EXPECT_NEAR(e.position.z(), 0.41, 0.03);
  EXPECT_NEAR(e.orientation.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-12);
  EXPECT_EQ(e.supporting_legs, 0);
}

TEST(LegOdometry, WaitsForTheImuBeforeDefiningOdom) {
  const LegOdometry odo = make_leg_odometry(robot_description(), {});
  LegOdometryState st = make_leg_odometry_state(odo);
  Tick tick;
  tick.q = stand();
  level_inputs(tick, 0.0);
  tick.in.imu_valid = false;
  step_leg_odometry(odo, st, tick.in);
  EXPECT_FALSE(st.initialized);
  level_inputs(tick, kDt);
  tick.in.imu_orientation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  step_leg_odometry(odo, st, tick.in);
  EXPECT_TRUE(st.initialized);
  EXPECT_NEAR(st.ahrs_yaw0, 0.3, 1e-12);
  EXPECT_EQ(st.yaw, 0.0);
}

TEST(LegOdometry, RecoversABaseMoveAlongXWithTheFeetFixedWithinOnePercent) {
  const double distance = 0.08;
  const OdometryEstimate e = walk_base(fixed_feet(), distance, 200, false);
  EXPECT_NEAR(e.position.x(), distance, 0.01 * distance);
  EXPECT_NEAR(e.position.y(), 0.0, 1e-6);
  EXPECT_NEAR(e.distance, distance, 0.01 * distance);
  EXPECT_EQ(e.supporting_legs, 4);
  // 0.08 m in 1 s: the twist from the leg Jacobian.
  EXPECT_NEAR(e.linear_velocity.x(), distance / (200 * kDt), 0.01 * distance / (200 * kDt));
  EXPECT_NEAR(e.linear_velocity.y(), 0.0, 1e-3);
  // Covariance grew with the distance, along x as along y (isotropic defaults).
  const LegOdometryParams d;
  EXPECT_NEAR(e.pose_covariance(0, 0), d.longitudinal_variance_per_metre * distance, 1e-3 * d.longitudinal_variance_per_metre);
  EXPECT_GT(e.pose_covariance(1, 1), 0.0);
}

TEST(LegOdometry, RollingFeetAreRecoveredWithTheRollingContactModel) {
  const double distance = 0.08;
  LegOdometryParams rolling;
  rolling.rolling_contact = true;
  const OdometryEstimate e = walk_base(rolling, distance, 200, true);
  EXPECT_NEAR(e.position.x(), distance, 0.01 * distance);
  // Without the model the same feet read as a different distance (the centres moved with the roll).
  const OdometryEstimate pivot = walk_base(fixed_feet(), distance, 200, true);
  EXPECT_GT(std::abs(pivot.position.x() - distance), 0.02 * distance);
}

TEST(LegOdometry, WithoutStanceLegsThePoseIsHeldAndItsCovarianceGrows) {
  const auto& robot = robot_description();
  const LegOdometry odo = make_leg_odometry(robot, {});
  LegOdometryState st = make_leg_odometry_state(odo);
  Tick tick;
  tick.q = stand();
  level_inputs(tick, 0.0, 0.0);
  const Eigen::Vector3d start = step_leg_odometry(odo, st, tick.in).position;
  double trace = 0;
  for (int k = 1; k <= 100; ++k) {
    // The legs move (swinging in the air): nothing of it reaches the pose.
    tick.q[robot.legs()[0].hip_y] += 0.01;
    tick.q[robot.legs()[3].knee] -= 0.01;
    level_inputs(tick, k * kDt, k % 2 ? 1.0 : 0.0);
    const OdometryEstimate& e = step_leg_odometry(odo, st, tick.in);
    EXPECT_EQ(e.supporting_legs, 0);
    EXPECT_EQ((e.position - start).norm(), 0.0);
    const double tr = e.pose_covariance.block<3, 3>(0, 0).trace();
    EXPECT_GT(tr, trace);
    trace = tr;
  }
  EXPECT_NEAR(trace, 3 * LegOdometryParams{}.unsupported_variance_rate * 100 * kDt, 1e-9);
}

TEST(LegOdometry, ASlippingFootIsLeftOut) {
  const auto& robot = robot_description();
  const LegOdometry odo = make_leg_odometry(robot, fixed_feet());
  LegOdometryState st = make_leg_odometry_state(odo);
  Pose base;
  Tick tick;
  tick.q = stand();
  std::array<Eigen::Vector3d, kOdometryLegs> feet;
  for (std::size_t l = 0; l < kOdometryLegs; ++l) feet[l] = foot_world(base, tick.q, l);
  level_inputs(tick, 0);
  step_leg_odometry(odo, st, tick.in);
  OdometryEstimate e;
  for (int k = 1; k <= 10; ++k) {
    base.position.x() = 0.001 * k;
    feet[2].x() -= 0.005;  // lh slides backwards 5 mm per tick (1 m/s)
    for (std::size_t l = 0; l < kOdometryLegs; ++l) solve_leg(base, tick.q, l, feet[l]);
    level_inputs(tick, k * kDt);
    e = step_leg_odometry(odo, st, tick.in);
    EXPECT_EQ(e.rejected_legs, 1);
    EXPECT_EQ(e.supporting_legs, 3);
  }
  EXPECT_NEAR(e.position.x(), 0.01, 1e-5);
}

TEST(LegOdometry, ALoadedFootStillSwingingIsLeftOutWithOneOtherLegInStance) {
  // The slow walk's case: lf and rh in the air, rf in stance, lh dragged forward through its
  // swing at 0.4 m/s under 20 N. Two legs: no median to outvote it, the inertial prediction does.
  const double speed = 0.1;
  const std::array<FootPhase, kOdometryLegs> after = {FootPhase{0, 0}, FootPhase{0, 20}, FootPhase{0.4, 20},
                                                      FootPhase{0, 0}};
  const SlideRun run = slide(fixed_feet(), speed, after, 60);
  for (int k = 22; k <= 60; ++k) {
    const OdometryEstimate& e = run.estimates[k];
    EXPECT_EQ(e.supporting_legs, 1) << "tick " << k;
    EXPECT_EQ(e.rejected_legs, 1) << "tick " << k;
    EXPECT_FALSE(e.inertial) << "tick " << k;
  }
  EXPECT_NEAR(run.estimates.back().position.x(), run.base_x.back(), 1e-5);
  EXPECT_NEAR(run.estimates.back().linear_velocity.x(), speed, 1e-3);
  // Believed, the dragged foot would have pulled the estimate back by half its 16 mm drag.
  LegOdometryParams believe = fixed_feet();
  believe.slip_velocity = INFINITY;
  const SlideRun believed = slide(believe, speed, after, 60);
  EXPECT_LT(believed.estimates.back().position.x(), run.base_x.back() - 0.006);
}

TEST(LegOdometry, WhenEveryStanceFootSlidesTheAccelerometerCarriesTheEstimateForTheBridgeTime) {
  const double speed = 0.1;
  const std::array<FootPhase, kOdometryLegs> after = {FootPhase{0.4, 20}, FootPhase{0.4, 20}, FootPhase{0.4, 20},
                                                      FootPhase{0.4, 20}};
  const LegOdometryParams p = fixed_feet();
  const int bridge_ticks = static_cast<int>(std::lround(p.inertial_bridge_time / kDt));
  const SlideRun run = slide(p, speed, after, 21 + bridge_ticks + 20);
  int inertial = 0;
  for (int k = 21; k <= 20 + bridge_ticks - 1; ++k) {
    const OdometryEstimate& e = run.estimates[k];
    EXPECT_TRUE(e.inertial) << "tick " << k;
    EXPECT_EQ(e.supporting_legs, 0) << "tick " << k;
    EXPECT_NEAR(e.position.x(), run.base_x[k], 1e-5) << "tick " << k;
    EXPECT_NEAR(e.linear_velocity.x(), speed, 1e-3) << "tick " << k;
  }
  for (const OdometryEstimate& e : run.estimates) inertial += e.inertial;
  EXPECT_NEAR(inertial, bridge_ticks, 1);
  // Then the closest leg is believed again: the feet say the base goes back at 0.3 m/s.
  const OdometryEstimate& last = run.estimates.back();
  EXPECT_FALSE(last.inertial);
  EXPECT_GE(last.supporting_legs, 1);
  EXPECT_NEAR(last.linear_velocity.x(), speed - 0.4, 1e-3);
  // Without accelerometer readings there is no bridge: the closest leg at once.
  const SlideRun blind = slide(p, speed, after, 40, false);
  for (const OdometryEstimate& e : blind.estimates) EXPECT_FALSE(e.inertial);
  EXPECT_GE(blind.estimates[25].supporting_legs, 1);
}

TEST(LegOdometry, HeadingFollowsTheGyroAndIsPulledContinuouslyTowardsTheImuYaw) {
  const LegOdometry odo = make_leg_odometry(robot_description(), {});
  LegOdometryState st = make_leg_odometry_state(odo);
  Tick tick;
  tick.q = stand();
  const double offset = 1.0;  // the IMU's heading reference is its own (magnetic north)
  level_inputs(tick, 0.0);
  tick.in.imu_orientation = Eigen::AngleAxisd(offset, Eigen::Vector3d::UnitZ());
  step_leg_odometry(odo, st, tick.in);
  // Turning at 0.5 rad/s for 1 s, the AHRS agreeing.
  for (int k = 1; k <= 200; ++k) {
    level_inputs(tick, k * kDt);
    tick.in.imu_angular_velocity = Eigen::Vector3d(0, 0, 0.5);
    tick.in.imu_orientation = Eigen::AngleAxisd(offset + 0.5 * k * kDt, Eigen::Vector3d::UnitZ());
    step_leg_odometry(odo, st, tick.in);
  }
  EXPECT_NEAR(st.yaw, 0.5, 1e-3);
  EXPECT_NEAR(st.estimate.turned, 0.5, 1e-3);
  // The AHRS heading jumps by 0.2 rad: the odometry's yaw moves by a fraction of it per tick.
  double yaw = st.yaw;
  for (int k = 201; k <= 1400; ++k) {
    level_inputs(tick, k * kDt);
    tick.in.imu_orientation = Eigen::AngleAxisd(offset + 0.7, Eigen::Vector3d::UnitZ());
    step_leg_odometry(odo, st, tick.in);
    EXPECT_LT(std::abs(st.yaw - yaw), 0.2 * kDt / LegOdometryParams{}.heading_time_constant + 1e-9);
    yaw = st.yaw;
  }
  EXPECT_NEAR(st.yaw, 0.7, 0.2 * std::exp(-6.0 / LegOdometryParams{}.heading_time_constant) + 1e-3);
}

TEST(LegOdometry, StandingStillCalibratesTheGyroBiasAndHoldsTheYawAgainstTheAhrs) {
  const LegOdometry odo = make_leg_odometry(robot_description(), {});
  LegOdometryState st = make_leg_odometry_state(odo);
  Tick tick;
  tick.q = stand();
  tick.qd.assign(tick.q.size(), 0.0);
  const Eigen::Vector3d bias(0.004, -0.006, 0.008);  // rad/s, imu axes = base axes here
  const double ahrs_error = 0.05;                    // rad, the AHRS's heading wanders off
  level_inputs(tick, 0.0);
  tick.in.imu_angular_velocity = bias;
  step_leg_odometry(odo, st, tick.in);
  // 1.5 s standing: the yaw holds while the AHRS drifts; the bias is learnt.
  int k = 1;
  for (; k <= 300; ++k) {
    level_inputs(tick, k * kDt);
    tick.in.imu_angular_velocity = bias;
    tick.in.imu_orientation = Eigen::AngleAxisd(ahrs_error * k / 300.0, Eigen::Vector3d::UnitZ());
    const OdometryEstimate& e = step_leg_odometry(odo, st, tick.in);
    EXPECT_TRUE(e.still);
    EXPECT_EQ(st.yaw, 0.0);
  }
  EXPECT_NEAR(st.estimate.still_time, 1.5, 1e-9);
  EXPECT_LT((st.estimate.gyro_bias - bias).norm(), 1e-12);
  EXPECT_LT(st.estimate.angular_velocity.norm(), 1e-12);
  // Turning at 0.3 rad/s for 2 s with one foot lifted: the corrected gyro carries the heading,
  // the AHRS (0.05 rad off) pulls over the calibrated 300 s only.
  for (int i = 1; i <= 400; ++i, ++k) {
    level_inputs(tick, k * kDt);
    tick.in.foot_force[0] = 0;
    tick.in.imu_angular_velocity = bias + Eigen::Vector3d(0, 0, 0.3);
    tick.in.imu_orientation = Eigen::AngleAxisd(ahrs_error + 0.3 * i * kDt, Eigen::Vector3d::UnitZ());
    EXPECT_FALSE(step_leg_odometry(odo, st, tick.in).still);
  }
  EXPECT_NEAR(st.yaw, 0.6, ahrs_error * 2.0 / 300 + 1e-6);
  EXPECT_GT(st.yaw, 0.6);
  // Without the calibration (gyro_calibration_time never reached) the AHRS wins within seconds.
  LegOdometryParams uncalibrated;
  uncalibrated.gyro_calibration_time = INFINITY;
  const LegOdometry odo2 = make_leg_odometry(robot_description(), uncalibrated);
  LegOdometryState st2 = make_leg_odometry_state(odo2);
  for (k = 0; k <= 700; ++k) {
    level_inputs(tick, k * kDt);
    const double turn = k > 300 ? 0.3 * (k - 300) * kDt : 0.0;
    tick.in.foot_force[0] = k > 300 ? 0 : 20;
    tick.in.imu_angular_velocity = bias + Eigen::Vector3d(0, 0, k > 300 ? 0.3 : 0.0);
    tick.in.imu_orientation = Eigen::AngleAxisd(ahrs_error * std::min(k, 300) / 300.0 + turn, Eigen::Vector3d::UnitZ());
    step_leg_odometry(odo2, st2, tick.in);
  }
  EXPECT_NEAR(st2.yaw, 0.6 + ahrs_error, 0.01);
}

TEST(LegOdometry, AMovingJointOrAFastGyroOrALiftedFootIsNotStandingStill) {
  const LegOdometry odo = make_leg_odometry(robot_description(), {});
  const auto still_after = [&](auto&& change) {
    LegOdometryState st = make_leg_odometry_state(odo);
    Tick tick;
    tick.q = stand();
    tick.qd.assign(tick.q.size(), 0.0);
    level_inputs(tick, 0.0);
    step_leg_odometry(odo, st, tick.in);
    level_inputs(tick, kDt);
    change(tick);
    tick.in.joint_velocities = tick.qd;
    return step_leg_odometry(odo, st, tick.in).still;
  };
  EXPECT_TRUE(still_after([](Tick&) {}));
  // The neck and the LRF tilts move without turning the base.
  const auto& joints = robot_description().joints();
  int moved = 0;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name.rfind("neck", 0) != 0 && joints[j].name.find("tilt") == std::string::npos) continue;
    EXPECT_TRUE(still_after([j](Tick& t) { t.qd[j] = 2.0; })) << joints[j].name;
    ++moved;
  }
  EXPECT_GE(moved, 3);  // neck pitch and yaw, the two LRF tilts
  EXPECT_FALSE(still_after([](Tick& t) { t.qd[3] = 0.06; }));
  EXPECT_FALSE(still_after([](Tick& t) { t.in.imu_angular_velocity = Eigen::Vector3d(0, 0, 0.06); }));
  EXPECT_FALSE(still_after([](Tick& t) { t.in.foot_force[2] = 5; }));
  EXPECT_FALSE(still_after([](Tick& t) { t.qd.clear(); }));
  EXPECT_FALSE(still_after([](Tick& t) { t.in.imu_valid = false; }));
}

TEST(LegOdometry, RollAndPitchComeAbsoluteFromTheImuThroughItsMount) {
  const LegOdometry odo = make_leg_odometry(robot_description(), {});
  LegOdometryState st = make_leg_odometry_state(odo);
  Tick tick;
  tick.q = stand();
  level_inputs(tick, 0.0);
  step_leg_odometry(odo, st, tick.in);
  level_inputs(tick, kDt);
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX()));
  tick.in.imu_orientation = tilt;
  const OdometryEstimate& e = step_leg_odometry(odo, st, tick.in);
  EXPECT_NEAR(e.orientation.angularDistance(tilt), 0.0, 1e-9);
  EXPECT_NEAR(e.pose_covariance(3, 3), LegOdometryParams{}.tilt_variance, 1e-15);
}

TEST(LegOdometry, BadParamsAreRefusedNamingTheField) {
  const auto refused = [](auto change, const std::string& field) {
    LegOdometryParams p;
    change(p);
    try {
      p.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("leg_odometry." + field + ":"), std::string::npos) << e.what();
    }
    EXPECT_THROW(make_leg_odometry(robot_description(), p), std::invalid_argument);
  };
  refused([](LegOdometryParams& p) { p.stance_force = -1; }, "stance_force");
  refused([](LegOdometryParams& p) { p.stance_force = NAN; }, "stance_force");
  refused([](LegOdometryParams& p) { p.slip_velocity = 0; }, "slip_velocity");
  refused([](LegOdometryParams& p) { p.inertial_bridge_time = -0.1; }, "inertial_bridge_time");
  refused([](LegOdometryParams& p) { p.heading_time_constant = -0.1; }, "heading_time_constant");
  refused([](LegOdometryParams& p) { p.max_dt = INFINITY; }, "max_dt");
  refused([](LegOdometryParams& p) { p.still_angular_rate = -0.01; }, "still_angular_rate");
  refused([](LegOdometryParams& p) { p.still_joint_velocity = NAN; }, "still_joint_velocity");
  refused([](LegOdometryParams& p) { p.gyro_calibration_time = -1; }, "gyro_calibration_time");
  refused([](LegOdometryParams& p) { p.gyro_bias_time_constant = 0; }, "gyro_bias_time_constant");
  refused([](LegOdometryParams& p) { p.calibrated_heading_time_constant = NAN; }, "calibrated_heading_time_constant");
  refused([](LegOdometryParams& p) { p.lateral_variance_per_metre = -1e-3; }, "lateral_variance_per_metre");
  refused([](LegOdometryParams& p) { p.tilt_variance = NAN; }, "tilt_variance");
  refused([](LegOdometryParams& p) { p.unsupported_variance_rate = -1; }, "unsupported_variance_rate");
  LegOdometryParams limits;
  limits.heading_time_constant = INFINITY;  // gyro only
  limits.slip_velocity = INFINITY;          // no slip rejection
  limits.gyro_calibration_time = INFINITY;  // never trust the bias
  limits.calibrated_heading_time_constant = INFINITY;
  EXPECT_NO_THROW(limits.validate());
}

TEST(LegOdometry, JointArraysOfTheWrongSizeAreRefused) {
  const LegOdometry odo = make_leg_odometry(robot_description(), {});
  LegOdometryState st = make_leg_odometry_state(odo);
  Tick tick;
  tick.q = stand();
  tick.q.pop_back();
  level_inputs(tick, 0.0);
  EXPECT_THROW(step_leg_odometry(odo, st, tick.in), std::invalid_argument);
}
