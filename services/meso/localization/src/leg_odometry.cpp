#include "felis/localization/leg_odometry.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "felis/robot/kinematics.h"

namespace felis::localization {
namespace {

template <class T>
void require(bool ok, const char* field, const char* rule, T value) {
  if (ok) return;
  std::ostringstream s;
  s << "leg_odometry." << field << ": " << rule << " (got " << value << ")";
  throw std::invalid_argument(s.str());
}

void non_negative(double v, const char* field) { require(std::isfinite(v) && v >= 0, field, "must be finite and >= 0", v); }

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

Eigen::Matrix3d rpy_matrix(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// Component-wise median of the first n of `steps` (n <= 4: the mean of the middle two when even).
Eigen::Vector3d median(const std::array<Eigen::Vector3d, kOdometryLegs>& steps, std::size_t n) {
  Eigen::Vector3d m;
  for (int c = 0; c < 3; ++c) {
    std::array<double, kOdometryLegs> v{};
    for (std::size_t i = 0; i < n; ++i) v[i] = steps[i][c];
    std::sort(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n));
    m[c] = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  return m;
}

// Leg l's step of the base over the tick (odom) if its foot stayed put, and the velocity of the
// IMU's point that the leg implies (odom; from the leg Jacobian when joint velocities are given,
// else the step over dt).
struct LegMotion {
  Eigen::Vector3d step, velocity;
};

LegMotion leg_motion(const LegOdometry& odometry, const LegOdometryState& state, const LegOdometryInputs& in,
                     std::size_t l, const Eigen::Vector3d& foot, const Eigen::Matrix3d& r_prev,
                     const Eigen::Matrix3d& r, const Eigen::Vector3d& omega, double dt) {
  const robot::RobotDescription& robot = *odometry.robot;
  const LegOdometry::LegChain& chain = odometry.legs[l];
  const double radius = odometry.params.rolling_contact ? chain.radius : 0.0;
  LegMotion m;
  m.step = r_prev * state.foot[l] - r * foot;
  if (radius > 0) {
    // Rolling without slip on level ground: the sphere centre moves by r (dphi x z).
    const Eigen::AngleAxisd turn(r * state.poses[chain.link].linear() * state.foot_link[l].transpose());
    m.step += radius * (turn.angle() * turn.axis()).cross(Eigen::Vector3d::UnitZ());
  }
  const Eigen::Vector3d lever = r * omega.cross(odometry.imu_offset);
  if (in.joint_velocities.empty()) {
    m.velocity = m.step / dt + lever;
    return m;
  }
  Eigen::Vector3d foot_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d tibia_rate = omega;  // base axes
  for (const int j : chain.joints) {
    const robot::Joint& joint = robot.joints()[j];
    const Eigen::Isometry3d& frame = state.poses[joint.child_link];
    const Eigen::Vector3d axis = frame.linear() * joint.axis;
    foot_velocity += axis.cross(foot - frame.translation()) * in.joint_velocities[j];
    tibia_rate += axis * in.joint_velocities[j];
  }
  // v = -(J qdot + w x p) of the foot, plus the rolling sphere centre's own velocity.
  m.velocity =
      radius * (r * tibia_rate).cross(Eigen::Vector3d::UnitZ()) - r * (foot_velocity + omega.cross(foot)) + lever;
  return m;
}

}  // namespace

void LegOdometryParams::validate() const {
  non_negative(stance_force, "stance_force");
  require(!std::isnan(slip_velocity) && slip_velocity > 0, "slip_velocity", "must be > 0 (infinity: no rejection)",
          slip_velocity);
  non_negative(inertial_bridge_time, "inertial_bridge_time");
  require(!std::isnan(heading_time_constant) && heading_time_constant >= 0, "heading_time_constant",
          "must be >= 0 (infinity: gyro only)", heading_time_constant);
  require(std::isfinite(max_dt) && max_dt > 0, "max_dt", "must be finite and > 0", max_dt);
  non_negative(still_angular_rate, "still_angular_rate");
  non_negative(still_joint_velocity, "still_joint_velocity");
  require(!std::isnan(gyro_calibration_time) && gyro_calibration_time >= 0, "gyro_calibration_time",
          "must be >= 0 (infinity: never trust the bias)", gyro_calibration_time);
  require(std::isfinite(gyro_bias_time_constant) && gyro_bias_time_constant > 0, "gyro_bias_time_constant",
          "must be finite and > 0", gyro_bias_time_constant);
  require(!std::isnan(calibrated_heading_time_constant) && calibrated_heading_time_constant >= 0,
          "calibrated_heading_time_constant", "must be >= 0 (infinity: gyro only)", calibrated_heading_time_constant);
  non_negative(longitudinal_variance_per_metre, "longitudinal_variance_per_metre");
  non_negative(lateral_variance_per_metre, "lateral_variance_per_metre");
  non_negative(vertical_variance_per_metre, "vertical_variance_per_metre");
  non_negative(yaw_variance_per_radian, "yaw_variance_per_radian");
  non_negative(yaw_variance_per_second, "yaw_variance_per_second");
  non_negative(tilt_variance, "tilt_variance");
  non_negative(unsupported_variance_rate, "unsupported_variance_rate");
  non_negative(linear_velocity_variance, "linear_velocity_variance");
  non_negative(angular_velocity_variance, "angular_velocity_variance");
}

LegOdometry make_leg_odometry(const robot::RobotDescription& robot, const LegOdometryParams& params) {
  params.validate();
  LegOdometry o;
  o.params = params;
  o.robot = &robot;
  if (robot.legs().size() != kOdometryLegs) {
    throw std::invalid_argument("leg_odometry: the robot description has " + std::to_string(robot.legs().size()) +
                                " legs, expected " + std::to_string(kOdometryLegs));
  }
  for (std::size_t l = 0; l < kOdometryLegs; ++l) {
    const robot::Leg& leg = robot.legs()[l];
    if (leg.foot < 0) throw std::invalid_argument("leg_odometry: leg " + leg.name + " has no foot contact");
    LegOdometry::LegChain& c = o.legs[l];
    const robot::ContactSphere& sphere = robot.contacts().at(leg.foot);
    c.contact = leg.foot;
    c.link = sphere.link_index;
    c.radius = sphere.radius;
    for (int k = c.link; robot.links().at(k).parent_joint >= 0;) {
      const int j = robot.links()[k].parent_joint;
      c.joints.push_back(j);
      k = robot.joints()[j].parent_link;
    }
    std::reverse(c.joints.begin(), c.joints.end());
  }
  const auto [imu_link, imu_parent] = robot.resolve_frame(robot.imu().parent);
  if (imu_link != 0) {
    throw std::invalid_argument("leg_odometry: the IMU is mounted on " + robot.links().at(imu_link).name +
                                ", expected the base link " + robot.base_link());
  }
  const Eigen::Isometry3d imu = imu_parent * robot.imu().pose;
  o.imu_in_base = imu.linear();
  o.imu_offset = imu.translation();
  return o;
}

LegOdometryState make_leg_odometry_state(const LegOdometry& odometry) {
  LegOdometryState s;
  s.q.assign(odometry.robot->joints().size(), 0.0);
  s.poses.assign(odometry.robot->links().size(), Eigen::Isometry3d::Identity());
  for (auto& f : s.foot) f.setZero();
  for (auto& r : s.foot_link) r.setIdentity();
  return s;
}

const OdometryEstimate& step_leg_odometry(const LegOdometry& odometry, LegOdometryState& state,
                                          const LegOdometryInputs& in) {
  const LegOdometryParams& p = odometry.params;
  const robot::RobotDescription& robot = *odometry.robot;
  const std::size_t n_joints = robot.joints().size();
  if (in.joint_positions.size() != n_joints ||
      (!in.joint_velocities.empty() && in.joint_velocities.size() != n_joints)) {
    throw std::invalid_argument("leg_odometry: expected " + std::to_string(n_joints) + " joint positions (got " +
                                std::to_string(in.joint_positions.size()) + ") and as many or no velocities (got " +
                                std::to_string(in.joint_velocities.size()) + ")");
  }
  std::copy(in.joint_positions.begin(), in.joint_positions.end(), state.q.begin());
  robot::link_poses(robot, state.q, state.poses);

  // Orientation of base_link from the IMU (gravity-aligned frame, the IMU's own heading).
  double roll = state.roll, pitch = state.pitch, ahrs_yaw = 0;
  Eigen::Vector3d omega = state.angular_velocity;
  if (in.imu_valid) {
    const Eigen::Matrix3d r = in.imu_orientation.normalized().toRotationMatrix() * odometry.imu_in_base.transpose();
    roll = std::atan2(r(2, 1), r(2, 2));
    pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
    ahrs_yaw = std::atan2(r(1, 0), r(0, 0));
    omega = odometry.imu_in_base * in.imu_angular_velocity;
  }
  const Eigen::Vector3d gyro = omega;
  omega -= state.gyro_bias;

  OdometryEstimate& e = state.estimate;
  e.stamp = in.stamp;
  e.supporting_legs = 0;
  e.rejected_legs = 0;
  e.inertial = false;
  for (std::size_t l = 0; l < kOdometryLegs; ++l) {
    e.stance[l] = in.feet_valid && (in.foot_force[l] >= p.stance_force || (p.use_touch_switch && in.foot_touch[l]));
  }
  std::array<Eigen::Vector3d, kOdometryLegs> foot;
  for (std::size_t l = 0; l < kOdometryLegs; ++l) {
    const auto& c = odometry.legs[l];
    foot[l] = state.poses[c.link] * robot.contacts()[c.contact].center;
  }
  // Stillness needs the legs' joint velocities (the servos report them); without, no
  // calibration. Other joints (the neck, the LRF tilts) move without turning the base.
  const auto leg_still = [&](std::size_t l) {
    return e.stance[l] && std::all_of(odometry.legs[l].joints.begin(), odometry.legs[l].joints.end(), [&](int j) {
             return std::abs(in.joint_velocities[j]) <= p.still_joint_velocity;
           });
  };
  e.still = in.imu_valid && !in.joint_velocities.empty() && gyro.norm() <= p.still_angular_rate &&
            leg_still(0) && leg_still(1) && leg_still(2) && leg_still(3);

  if (!state.initialized && !in.imu_valid) {
    // odom is defined by the first tick with an orientation: nothing to report until then.
    return e;
  }
  if (!state.initialized) {
    state.initialized = true;
    state.roll = roll;
    state.pitch = pitch;
    state.yaw = 0;
    state.ahrs_yaw0 = ahrs_yaw;
    const Eigen::Matrix3d r = rpy_matrix(roll, pitch, 0);
    double lowest = 0;
    for (std::size_t l = 0; l < kOdometryLegs; ++l) {
      lowest = std::min(lowest, (r * foot[l]).z() - odometry.legs[l].radius);
    }
    state.position = Eigen::Vector3d(0, 0, -lowest);
    state.covariance.setZero();
    state.covariance(3, 3) = state.covariance(4, 4) = p.tilt_variance;
    state.distance = state.turned = 0;
    state.gyro_bias.setZero();
    state.still_time = 0;
    state.velocity.setZero();
    state.velocity_valid = false;
    state.inertial_time = 0;
    e.linear_velocity.setZero();
  } else {
    const double dt = in.stamp - state.stamp;
    const bool integrate = dt > 0 && dt <= p.max_dt;
    const Eigen::Matrix3d r_prev = rpy_matrix(state.roll, state.pitch, state.yaw);
    double yaw = state.yaw;
    if (e.still && integrate) {
      // At rest the gyro reads its bias; the yaw cannot change.
      state.still_time += dt;
      state.gyro_bias += (gyro - state.gyro_bias) * (dt / std::min(state.still_time, p.gyro_bias_time_constant));
      omega = gyro - state.gyro_bias;
    } else if (in.imu_valid) {
      const double ahrs = wrap(ahrs_yaw - state.ahrs_yaw0);
      const double tau = state.still_time >= p.gyro_calibration_time ? p.calibrated_heading_time_constant
                                                                     : p.heading_time_constant;
      const bool gyro_only = std::isinf(tau);
      if (integrate) {
        const double rate = (omega.y() * std::sin(roll) + omega.z() * std::cos(roll)) / std::max(std::cos(pitch), 1e-3);
        const double predicted = yaw + rate * dt;
        const double gain = gyro_only ? 0.0 : dt / (tau + dt);
        yaw = predicted + gain * wrap(ahrs - predicted);
      } else if (!gyro_only) {
        yaw = ahrs;  // the gyro's integral over the gap is unknown: the AHRS says where we are
      }
    }
    const double dyaw = wrap(yaw - state.yaw);
    const Eigen::Matrix3d r = rpy_matrix(roll, pitch, yaw);

    // The legs in stance at the previous tick and at this one: their steps and velocities.
    std::array<LegMotion, kOdometryLegs> motion;
    std::array<double, kOdometryLegs> weights{};
    std::size_t n = 0;
    for (std::size_t l = 0; l < kOdometryLegs; ++l) {
      if (!(integrate && e.stance[l] && state.stance[l])) continue;
      motion[n] = leg_motion(odometry, state, in, l, foot[l], r_prev, r, omega, dt);
      weights[n] = p.weight_by_force ? std::max(in.foot_force[l], 0.0) : 1.0;
      ++n;
    }

    // The reference a stance foot's velocity must agree with: the last velocity advanced by the
    // accelerometer (gravity removed), or, with none, the legs' median (3 or more legs). A loaded
    // foot that is still swinging (the slow walk's fore feet drag through their swing at 10-30 N)
    // or slides implies a velocity off the reference by its own speed over the ground.
    const bool predicted = state.velocity_valid && integrate;
    const bool inertial = in.imu_valid && in.imu_acceleration_valid;
    Eigen::Vector3d reference = state.velocity;
    if (predicted && inertial) {
      const Eigen::Vector3d acceleration =
          r * (odometry.imu_in_base * in.imu_linear_acceleration) - Eigen::Vector3d(0, 0, kGravity);
      reference += acceleration * dt;
    }
    std::array<bool, kOdometryLegs> used{};
    bool supported = false;
    if (std::isfinite(p.slip_velocity) && (predicted || n >= 3)) {
      if (!predicted) {
        std::array<Eigen::Vector3d, kOdometryLegs> velocities;
        velocities.fill(Eigen::Vector3d::Zero());
        for (std::size_t i = 0; i < n; ++i) velocities[i] = motion[i].velocity;
        reference = median(velocities, n);
      }
      std::size_t closest = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double off = (motion[i].velocity - reference).norm();
        used[i] = off <= p.slip_velocity;
        supported = supported || used[i];
        if (off < (motion[closest].velocity - reference).norm()) closest = i;
      }
      // No leg agrees: the accelerometer carries the estimate for a while (every stance foot
      // sliding at once on rough ground, a flight phase), then the closest leg is believed.
      e.inertial = !supported && predicted && inertial && state.inertial_time + dt <= p.inertial_bridge_time;
      if (!supported && !e.inertial && n > 0) {
        used[closest] = true;
        supported = true;
      }
    } else {
      std::fill(used.begin(), used.begin() + static_cast<std::ptrdiff_t>(n), true);
      supported = n > 0;
    }

    double weight_sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (used[i]) weight_sum += weights[i];
      else ++e.rejected_legs;
    }
    const bool equal = weight_sum <= 0;
    Eigen::Vector3d db = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!used[i]) continue;
      const double w = equal ? 1.0 : weights[i];
      db += w * motion[i].step;
      velocity += w * motion[i].velocity;
      total += w;
      ++e.supporting_legs;
    }
    const Eigen::Vector3d lever = r * omega.cross(odometry.imu_offset);
    if (supported) {
      db /= total;
      velocity /= total;
      state.inertial_time = 0;
    } else if (e.inertial) {
      velocity = reference;
      db = (velocity - lever) * dt;
      state.inertial_time += dt;
    } else {
      state.inertial_time = 0;
    }
    state.velocity = velocity;
    state.velocity_valid = supported || e.inertial;
    // Twist in base_link: of the base origin, not the IMU's point.
    e.linear_velocity = supported || e.inertial ? Eigen::Vector3d(r.transpose() * (velocity - lever))
                                                : Eigen::Vector3d::Zero();

    // Covariance: the heading error turns the step, then the growth of this step.
    OdometryCovariance f = OdometryCovariance::Identity();
    f.block<3, 3>(0, 3) = -skew(db);
    OdometryCovariance& cov = state.covariance;
    cov = f * cov * f.transpose();
    const double d = db.norm();
    const Eigen::Matrix3d heading = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d per_metre(p.longitudinal_variance_per_metre, p.lateral_variance_per_metre,
                                    p.vertical_variance_per_metre);
    cov.block<3, 3>(0, 0) += d * heading * per_metre.asDiagonal() * heading.transpose();
    if (integrate) {
      cov(5, 5) += p.yaw_variance_per_radian * std::abs(dyaw) + p.yaw_variance_per_second * dt;
      if (!supported) cov.block<3, 3>(0, 0).diagonal().array() += p.unsupported_variance_rate * dt;
    }
    for (int k : {3, 4}) {
      cov.row(k).setZero();
      cov.col(k).setZero();
      cov(k, k) = p.tilt_variance;
    }

    state.position += db;
    state.distance += d;
    state.turned += std::abs(dyaw);
    state.roll = roll;
    state.pitch = pitch;
    state.yaw = yaw;
  }
  const Eigen::Matrix3d r_now = rpy_matrix(state.roll, state.pitch, state.yaw);
  state.foot = foot;
  for (std::size_t l = 0; l < kOdometryLegs; ++l) state.foot_link[l] = r_now * state.poses[odometry.legs[l].link].linear();
  state.stance = e.stance;
  state.stamp = in.stamp;
  state.angular_velocity = omega;

  e.position = state.position;
  e.orientation = Eigen::Quaterniond(r_now);
  e.pose_covariance = state.covariance;
  e.angular_velocity = omega;
  e.twist_covariance.setZero();
  e.twist_covariance.diagonal() << Eigen::Vector3d::Constant(p.linear_velocity_variance),
      Eigen::Vector3d::Constant(p.angular_velocity_variance);
  e.distance = state.distance;
  e.turned = state.turned;
  e.still_time = state.still_time;
  e.gyro_bias = state.gyro_bias;
  return e;
}

}  // namespace felis::localization
