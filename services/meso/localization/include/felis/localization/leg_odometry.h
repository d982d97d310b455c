// Leg-inertial odometry (issue #17, item 1): the `odom -> base_link` prior of the topology matcher,
// at the control rate (5 ms), from the joint encoders, the foot board and the IMU.
//
//   const LegOdometry odo = make_leg_odometry(robot, params);   // throws std::invalid_argument
//   LegOdometryState st = make_leg_odometry_state(odo);
//   each tick:  const OdometryEstimate& e = step_leg_odometry(odo, st, inputs);
//
// Pure core: no IPC, no clock, no allocation per tick (the state preallocates its buffers).
// LegOdometry holds the immutable, validated params and what is derived once from the robot
// description (foot spheres, their links and radii, the leg chains, the IMU mount); the step takes
// it where other cores take their params.
//
// Frames (REP-103/105). base_link is the description's base link (torso: x forward, y left, z up).
// odom is world-fixed, continuous and drifting: its origin is on the ground under base_link at the
// first tick with IMU readings (x = y = 0, z = base height above the lowest foot sphere's bottom),
// its x axis the base's heading then, its z axis up (gravity-aligned).
//
// Method, per tick:
//  - Orientation from the IMU, turned by the mount's rotation into base_link. Roll and pitch are
//    taken absolute from the IMU's orientation (gravity-referenced, bounded error). Yaw is the
//    gyro's yaw rate ((w_y sin roll + w_z cos roll) / cos pitch, base axes) integrated, pulled
//    towards the IMU orientation's yaw (relative to its first value) with time constant
//    `heading_time_constant` (a complementary filter). Why: the AHRS heading alone can jump (a
//    magnetometer indoors), which REP-105 forbids; the gyro alone drifts with its bias without
//    bound. The filter is continuous, follows the gyro over short times and the AHRS over long
//    ones; 0 makes it the AHRS's yaw, infinity the gyro's integral.
//  - Gyro bias: while the robot stands still (all four legs in stance, every leg joint slower than
//    `still_joint_velocity`, the gyro below `still_angular_rate`) the body cannot turn, so the gyro
//    reads its bias (the legs' joints only: the neck and the LRF tilts move without turning the
//    base; no joint velocities given: never still): the bias is the running mean of the gyro over the still ticks (forgetting
//    over `gyro_bias_time_constant`, the bias's random walk), it is subtracted from every reading,
//    and the yaw is held while still. Once the robot has stood still for `gyro_calibration_time`
//    the heading follows the corrected gyro and is pulled towards the AHRS only over
//    `calibrated_heading_time_constant`. Why: the sim's AHRS yaw errs by 1.5 deg RMS with a 10 s
//    correlation (Table A.2's "< 2 deg"), which took the main job's pose 0.2-0.4 m off after
//    8-10 m; a gyro calibrated for 1 s at rest drifts by well under a degree a minute.
//  - Foot positions by forward kinematics (felis/robot/kinematics.h) of the joint angles: each
//    leg's foot contact sphere centre in base_link.
//  - Stance: a leg whose foot force is at least `stance_force` (or, with `use_touch_switch`, whose
//    touch switch is closed). A leg contributes to the tick when it was in stance at the previous
//    tick and at this one.
//  - Translation: a stance foot is fixed in the world, so with R the odom orientation and p the
//    foot in base_link, b_k + R_k p_k = b_{k-1} + R_{k-1} p_{k-1}, i.e. the base moved by
//    R_{k-1} p_{k-1} - R_k p_k. With `rolling_contact`, the foot sphere rolls rather than pivots
//    about its centre: its centre moves by r (dphi x z) where dphi is the tibia's rotation in odom
//    over the tick (rolling without slip on a horizontal surface), which is added (on the plant's
//    walk, pivoting about the centre reads the distance 10 % short). The legs'
//    displacements are averaged, weighted by their foot force (`weight_by_force`) or equally.
//  - Slip: a foot under load is not always still. At S_STIM 1 the fore feet drag through their
//    swing at 3-30 N (the force alone cannot tell it from stance) and on rough ground stance feet
//    slide; counted as fixed, they read the distance ~20 % short. So each stance leg's velocity of
//    the IMU's point, v_l = R (-(J qdot + w x p) + w x p_imu) + the rolling centre's velocity, is
//    compared with an inertial prediction, the last velocity plus the accelerometer's specific
//    force turned into odom with gravity removed times dt (v_l from the step over dt when no joint
//    velocities are given; with no previous velocity, the legs' median with 3 or more legs). A
//    leg more than `slip_velocity` off is left out. When no stance leg agrees (or none is in
//    stance) the prediction carries velocity and position for up to `inertial_bridge_time`, then
//    the closest leg is believed again (a stale prediction would otherwise reject every foot).
//    Without accelerometer readings the prediction is the last velocity and, none agreeing, the
//    closest leg is believed at once (on the plant's slow walk on rough ground: 2-7 % short
//    instead of within 2 %).
//  - No leg supports and no prediction is left (a lifted robot, a foot board dropout, the first
//    tick): the position is held and its covariance grows by `unsupported_variance_rate` per
//    second (also while the accelerometer alone carries it).
//  - Twist in base_link: linear velocity of the base origin from the supporting legs' velocities
//    above (or the prediction while it carries the estimate); angular velocity the gyro's.
//  - Covariance over (x, y, z, rot x, rot y, rot z) in odom, the rotation a small angle about the
//    odom axes applied on the left (the convention of MatcherParams' prior): propagated with the
//    heading error's effect on the step (F = [I, -[db]x; 0, I]), plus per step the variances per
//    metre travelled along the base's x, y, z axes (rotated by the yaw), `yaw_variance_per_radian`
//    per radian turned and `yaw_variance_per_second` per second (gyro bias). Roll and pitch are
//    absolute: their variance is `tilt_variance`, uncorrelated.
//  - An IMU dropout (imu_valid false) holds the last orientation and rates; yaw variance grows.
//
// The defaults were chosen on the plant, seeds 1-3 (S_STIM 1 and 2, flat and rough ground, straight
// and turning), and judged on seeds 401-405 and 101 (tests/services/meso/leg_odometry_plant_test.cpp
// and services/meso/README.md have the figures).
//
// Units SI: m, rad, s, N.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "felis/robot/robot_description.h"

namespace felis::localization {

inline constexpr std::size_t kOdometryLegs = 4;  // the description's legs(): lf, rf, lh, rh
inline constexpr double kGravity = 9.81;          // m/s^2, removed from the specific force

struct LegOdometryParams {
  // N, foot force at or above which a leg is in stance: about a sixth of the 59 N body weight;
  // lighter-loaded feet slip, and above 15 N the trot's support phases start to go unseen.
  double stance_force = 10.0;
  bool use_touch_switch = false;   // a closed touch switch also means stance (hooked on a rung)
  bool weight_by_force = true;     // average the legs' steps by foot force, else equally
  bool rolling_contact = true;     // the foot sphere rolls on the ground (see above)
  // m/s, a stance leg's velocity this far from the inertial prediction is a slipping or swinging
  // foot (see above); infinity: no rejection. Joint velocity quantisation is ~0.01 m/s at the foot.
  double slip_velocity = 0.05;
  double inertial_bridge_time = 0.1;  // s, the longest the accelerometer alone carries the estimate
  double heading_time_constant = 1.0;  // s, gyro over shorter times, AHRS yaw over longer ones
  // Standing still and the gyro's bias (see above).
  double still_angular_rate = 0.05;    // rad/s, gyro norm (the turn-on bias is ~0.005 rad/s per axis)
  double still_joint_velocity = 0.05;  // rad/s, every leg joint (encoder noise ~0.01 rad/s)
  double gyro_calibration_time = 1.0;  // s of standing still after which the bias is trusted
  double gyro_bias_time_constant = 60.0;  // s, the running mean's horizon
  double calibrated_heading_time_constant = 300.0;  // s, the AHRS pull once calibrated
  double max_dt = 0.1;             // s, a larger gap (or a non-increasing stamp) integrates nothing
  // Covariance growth.
  double longitudinal_variance_per_metre = 4e-4;  // m^2 per m travelled, along base x
  double lateral_variance_per_metre = 4e-4;       // m^2 per m, along base y
  double vertical_variance_per_metre = 1e-4;      // m^2 per m, along base z
  double yaw_variance_per_radian = 1e-3;          // rad^2 per rad turned
  double yaw_variance_per_second = 1e-6;          // rad^2 per s (gyro bias, AHRS heading error)
  double tilt_variance = 1e-4;                    // rad^2, roll and pitch (absolute, from the IMU)
  double unsupported_variance_rate = 0.01;        // m^2 per s per axis, while no leg supports
  double linear_velocity_variance = 0.0025;       // (m/s)^2, twist covariance
  double angular_velocity_variance = 1e-4;        // (rad/s)^2, twist covariance

  // Throws std::invalid_argument "leg_odometry.<field>: <rule> (got <value>)".
  void validate() const;
};

// One control tick of readings. Joint arrays in robot().joints() order, feet in robot().legs().
struct LegOdometryInputs {
  double stamp = 0;                           // s
  std::span<const double> joint_positions;    // rad, one per joint
  std::span<const double> joint_velocities;   // rad/s, one per joint, or empty
  std::array<double, kOdometryLegs> foot_force{};  // N, as the foot board reports it
  std::array<bool, kOdometryLegs> foot_touch{};
  bool feet_valid = true;                     // false: a foot board dropout (no stance)
  Eigen::Quaterniond imu_orientation = Eigen::Quaterniond::Identity();  // imu_link in a gravity-aligned frame
  Eigen::Vector3d imu_angular_velocity = Eigen::Vector3d::Zero();       // rad/s, imu_link axes
  // m/s^2, specific force (+g up at rest), imu_link axes, best the mean of the tick's samples.
  Eigen::Vector3d imu_linear_acceleration = Eigen::Vector3d::Zero();
  bool imu_acceleration_valid = false;        // false: none given (no inertial prediction, see above)
  bool imu_valid = true;                      // false: an IMU dropout
};

using OdometryCovariance = Eigen::Matrix<double, 6, 6>;

struct OdometryEstimate {
  double stamp = 0;                                                 // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m, base_link origin in odom
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // base_link in odom
  OdometryCovariance pose_covariance = OdometryCovariance::Zero();  // see the header comment
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();        // m/s, base_link axes
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // rad/s, base_link axes
  OdometryCovariance twist_covariance = OdometryCovariance::Zero();
  std::array<bool, kOdometryLegs> stance{};  // legs in stance at this tick
  int supporting_legs = 0;   // legs that moved the estimate this tick (stance twice, not slipping)
  int rejected_legs = 0;     // stance legs left out as slipping
  bool inertial = false;     // the accelerometer alone carried this tick's step (no leg agreed)
  double distance = 0;       // m, path length of the estimate since the first tick
  double turned = 0;         // rad, integral of |yaw rate| since the first tick
  bool still = false;        // standing still this tick (the gyro reads its bias)
  double still_time = 0;     // s, stood still since the first tick (the gyro's calibration)
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  // rad/s, base axes, subtracted from the gyro
};

// The robot-derived part, built once.
struct LegOdometry {
  LegOdometryParams params;
  const robot::RobotDescription* robot = nullptr;  // must outlive this
  struct LegChain {
    int contact = -1;       // foot contact sphere index
    int link = -1;          // the link carrying it
    double radius = 0;      // m
    std::vector<int> joints;  // joints from the base to the foot link
  };
  std::array<LegChain, kOdometryLegs> legs;
  Eigen::Matrix3d imu_in_base = Eigen::Matrix3d::Identity();  // imu_link axes in base_link
  Eigen::Vector3d imu_offset = Eigen::Vector3d::Zero();        // m, imu_link origin in base_link
};

// Validates params; throws std::invalid_argument for bad params or a description without four
// legs with feet.
LegOdometry make_leg_odometry(const robot::RobotDescription& robot, const LegOdometryParams& params);

struct LegOdometryState {
  bool initialized = false;
  double stamp = 0;                                               // s, last tick
  Eigen::Vector3d position = Eigen::Vector3d::Zero();             // m, odom
  double roll = 0, pitch = 0, yaw = 0;                            // rad, base_link in odom (ZYX)
  double ahrs_yaw0 = 0;                                           // rad, the IMU's yaw at the first tick
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // rad/s, base axes, last good
  std::array<bool, kOdometryLegs> stance{};                       // last tick
  std::array<Eigen::Vector3d, kOdometryLegs> foot{};              // m, base_link, last tick
  std::array<Eigen::Matrix3d, kOdometryLegs> foot_link{};         // foot links' rotation in odom, last tick
  OdometryCovariance covariance = OdometryCovariance::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s, odom, of the IMU's point, last tick
  bool velocity_valid = false;                         // a leg or the prediction gave it
  double inertial_time = 0;                            // s, carried by the accelerometer alone so far
  double distance = 0, turned = 0;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  // rad/s, base axes
  double still_time = 0;                                // s
  // Scratch, sized at construction.
  std::vector<double> q;
  std::vector<Eigen::Isometry3d> poses;
  OdometryEstimate estimate;
};

LegOdometryState make_leg_odometry_state(const LegOdometry& odometry);

// One tick. Throws std::invalid_argument if the joint arrays do not have one entry per joint.
const OdometryEstimate& step_leg_odometry(const LegOdometry& odometry, LegOdometryState& state,
                                          const LegOdometryInputs& inputs);

}  // namespace felis::localization
