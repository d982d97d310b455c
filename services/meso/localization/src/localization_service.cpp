// felis_localization: the meso-scope localization service (SPEC §7, issue #17), a thin shell over
// the leg-inertial odometry (leg_odometry.h) and the topology matcher (topology_matcher.h).
//
// Odometry: one step per /sensors/joint_states message (the control tick; in lock-step simulation
// that is every plant step), with the latest IMU sample (the specific force averaged over the
// samples since the last tick) and foot contacts, stamped with the joint state's stamp. Its poses
// go into a short ring buffer by stamp. Each TopologyGraph frame is matched from the prior
// map->odom x odom->base_link(nearest odometry sample to the frame's stamp); the corrected
// map->base_link then sets map->odom. Frames REP-105: map, odom, base_link.
//
// In lock-step (/clock says so; stamped_stream.h) the ticks, IMU samples, foot contacts and
// topology frames are taken in stamp order whatever order they arrived in: a tick at t waits for
// the IMU and feet stamped t and for the topology up to t - lockstep.topology_delay, the frames
// up to there are matched first, and the pose is published on a grid of lockstep.pose_period
// from the ticks (stamped with the tick), so that two runs publish the same poses.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "felis/localization/leg_odometry.h"
#include "felis/localization/map_alignment.h"
#include "felis/localization/topology_matcher.h"
#include "felis/node/node.h"
#include "felis/node/stamped_stream.h"
#include "felis/robot/robot_description.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/sensors.pb.h"

namespace felis::localization {
namespace {

namespace topic = registry::topic;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

constexpr const char* kMapFrame = "map";
constexpr const char* kOdomFrame = "odom";
constexpr const char* kBaseFrame = "base_link";
constexpr const char* kImuFrame = "imu_link";
constexpr int kMaxLabel = v1::SURFACE_LABEL_RUNG;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

double registry_rate(std::string_view name) { return registry::require_topic(name).nominal_rate_hz; }

void set_vec(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

Eigen::Vector3d vec(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

void set_pose(v1::Pose* out, const Eigen::Isometry3d& t) {
  set_vec(out->mutable_position(), t.translation());
  const Eigen::Quaterniond q(t.linear());
  out->mutable_orientation()->set_x(q.x());
  out->mutable_orientation()->set_y(q.y());
  out->mutable_orientation()->set_z(q.z());
  out->mutable_orientation()->set_w(q.w());
}

template <class Field>
void set_covariance(Field* out, const Matrix6d& c) {
  out->Clear();
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) out->Add(c(r, k));
}

std::string frame_error(const std::string& what, const std::string& frame, const std::string& expected) {
  if (frame.empty()) return what + " has no header.frame_id (expected '" + expected + "')";
  return what + " in frame '" + frame + "' is refused (expected '" + expected + "')";
}

// "topology matcher: match_radius: <rule>" / "leg_odometry.max_dt: <rule>" -> the parameter key
// and the rule.
std::optional<std::pair<std::string, std::string>> core_field(const std::string& what) {
  std::string group, rest;
  if (what.rfind("topology matcher: ", 0) == 0) {
    group = "matcher.", rest = what.substr(18);
  } else if (what.rfind("leg_odometry.", 0) == 0) {
    group = "odometry.", rest = what.substr(13);
  } else {
    return std::nullopt;
  }
  const auto colon = rest.find(':');
  if (colon == std::string::npos) return std::nullopt;
  return std::pair{group + rest.substr(0, colon), rest.substr(colon)};
}

}  // namespace

class LocalizationService : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    using node::Range;
    const MatcherParams m;
    const LegOdometryParams o;
    node::ParamSchema s(std::move(name));
    s.add_string("robot_description", "", "Robot description file; empty: the default (felis_cat.yaml)");
    s.add_double("odometry_rate", registry_rate(topic::kOdometry), Range::closed(0, 1000), "Hz",
                 "Publication rate of /meso/localization/odometry, decimated from the control ticks; 0: every tick");
    s.add_double("pose_rate", registry_rate(topic::kPose), Range::closed(0, 1000), "Hz",
                 "Poses between topology frames (map->odom x the latest odometry); 0: on topology frames only");
    s.add_double("map_period", 1.0, Range::closed(0.01, 3600), "s",
                 "Period of /meso/localization/map publication (when the map changed)");
    s.add_int("full_map_every", 10, Range::closed(1, 1000000), "publications",
              "Every N-th map publication is the full map (the first always is), the others incremental");
    s.add_int("max_map_nodes", 100000, Range::closed(16, 10000000), "nodes",
              "Map size cap: beyond it new nodes are dropped (existing ones still merge)");
    s.add_double("odometry_buffer", 2.0, Range::closed(0.05, 60), "s",
                 "Odometry poses kept by stamp for the priors of topology frames");
    s.add_double("max_prior_gap", 0.1, Range::closed(0.001, 10), "s",
                 "A topology frame farther than this from every odometry sample is matched from the nearest one "
                 "and counted as 'stale prior' in health");
    s.add_double("imu_timeout", 0.1, Range::closed(0.001, 10), "s",
                 "IMU sample older than this at a joint state (stamps): the tick is an IMU dropout");
    s.add_double("feet_timeout", 0.1, Range::closed(0.001, 10), "s",
                 "Foot contacts older than this at a joint state (stamps): the tick is a foot board dropout");
    s.add_double("lockstep.topology_delay", 0.1, Range::closed(0.001, 10), "s",
                 "In lock-step: a tick at t is matched against the topology frames stamped at or before t minus "
                 "this (at least the ToF period)");
    s.add_double("lockstep.pose_period", 0.05, Range::closed(0.001, 10), "s",
                 "In lock-step: a pose every this much of the ticks' stamps (instead of pose_rate and the frames)");
    s.add_double("lockstep.timeout", 1.0, Range::closed(0.01, 60), "s",
                 "In lock-step: wall time a joint state waits for its IMU, feet and topology");
    s.add_bool("use_joint_velocities", true,
               "Twist and slip test from the joint velocities (leg Jacobian); false: from the step over dt");

    s.add_int("matcher.stable_frames", m.stable_frames, Range::closed(1, MatcherState::kMaxStableFrames), "frames",
              "Consecutive frames a node's normal and plane must hold to be a confidence node");
    s.add_double("matcher.stable_angle", m.stable_angle, {0, M_PI, true, true}, "rad",
                 "Normal change allowed between frames for a stable node");
    s.add_double("matcher.stable_distance", m.stable_distance, Range::positive(), "m",
                 "Motion along its normal (map frame) allowed over stable_frames for a stable node");
    s.add_double("matcher.stable_fraction", m.stable_fraction, Range::closed(0, 1), "",
                 "Plus this fraction of the base's motion along the node's normal over stable_frames");
    s.add_double("matcher.gng_lag", m.gng_lag, Range::closed(0, 1000), "frames",
                 "DD-GNG tracking lag: a node trails a moving scene by this many frames");
    s.add_double("matcher.lag_scale", m.lag_scale, Range::positive(), "m",
                 "Cauchy scale of the lag along a node's normal, in its weight");
    s.add_double("matcher.robust_scale", m.robust_scale, Range::positive(), "m",
                 "Cauchy scale of the point-to-plane residuals");
    s.add_double("matcher.independent_matches", m.independent_matches, Range::positive(), "nodes",
                 "The match's information counts at most this many independent nodes");
    s.add_double("matcher.prior_floor_translation", m.prior_floor_translation, Range::positive(), "m",
                 "Added in quadrature to the prior's position sigma per frame");
    s.add_double("matcher.prior_floor_rotation", m.prior_floor_rotation, Range::positive(), "rad",
                 "Added in quadrature to the prior's yaw sigma per frame");
    s.add_double("matcher.prior_floor_tilt", m.prior_floor_tilt, Range::positive(), "rad",
                 "Added in quadrature to the prior's roll and pitch sigma per frame");
    s.add_double("matcher.gate_chi2", m.gate_chi2, Range::positive(), "",
                 "A correction farther than this Mahalanobis^2 from the prior is refused");
    s.add_double("matcher.merge_weight_cap", m.merge_weight_cap, Range::at_least(1), "observations",
                 "Observations a map node's mean weighs at most when merging");
    s.add_double("matcher.match_radius", m.match_radius, Range::closed(1e-3, 10), "m",
                 "Search radius for the nearest map node (Eq. 5.1)");
    s.add_double("matcher.normal_angle", m.normal_angle, {0, M_PI_2, true, true}, "rad",
                 "Largest angle between the normals of matched nodes (Eq. 5.2)");
    s.add_int("matcher.max_iterations", m.max_iterations, Range::closed(1, 1000), "",
              "Gauss-Newton iterations of the 6D match (Eq. 5.3-5.6)");
    s.add_double("matcher.converged_translation", m.converged_translation, Range::positive(), "m",
                 "Translation update below which the match has converged");
    s.add_double("matcher.converged_rotation", m.converged_rotation, Range::positive(), "rad",
                 "Rotation update below which the match has converged");
    s.add_double("matcher.degenerate_ratio", m.degenerate_ratio, {0, 1, true, true}, "",
                 "Information eigenvalue ratio below which a direction is unconstrained");
    s.add_int("matcher.min_matches", m.min_matches, Range::closed(3, 1000000), "nodes",
              "Fewer matched nodes: no correction, the prior holds");
    s.add_double("matcher.merge_distance", m.merge_distance, Range::positive(), "m",
                 "A confident node this close to a similar map node is merged into it (<= match_radius)");
    s.add_double("matcher.confidence_observations", m.confidence_observations, Range::positive(), "observations",
                 "Map node confidence 1 - exp(-observations / this)");
    s.add_double("matcher.residual_floor", m.residual_floor, Range::positive(), "m",
                 "Lower bound of the residual sigma in the covariance");
    s.add_double("matcher.max_range", m.max_range, Range::positive(), "m",
                 "Frame nodes farther than this from base_link are not used");
    s.add_double("matcher.label_normal_tolerance", m.label_normal_tolerance, {0, M_PI_2, true, false}, "rad",
                 "A safe-ground node leaning more than this from vertical, or a wall node more than this from "
                 "horizontal, is not matched (pi/2: no test)");
    s.add_bool("matcher.match_unknown", m.match_unknown, "Match nodes of unknown or no label (inconsistent normals)");
    s.add_bool("matcher.ground_constrains_horizontal", m.ground_constrains_horizontal,
               "Safe-ground nodes constrain x, y and yaw too (else z, roll and pitch only)");

    s.add_double("odometry.stance_force", o.stance_force, Range::closed(0, 1000), "N",
                 "Foot force at or above which a leg is in stance");
    s.add_bool("odometry.use_touch_switch", o.use_touch_switch, "A closed touch switch also means stance");
    s.add_bool("odometry.weight_by_force", o.weight_by_force, "Average the legs' steps by foot force, else equally");
    s.add_bool("odometry.rolling_contact", o.rolling_contact, "The foot sphere rolls on the ground");
    s.add_double("odometry.slip_velocity", o.slip_velocity, Range::closed(0, 10), "m/s",
                 "A stance leg's velocity this far from the inertial prediction is a slipping or swinging foot "
                 "(0: no rejection; without joint velocities ~0.15)");
    s.add_double("odometry.inertial_bridge_time", o.inertial_bridge_time, Range::closed(0, 10), "s",
                 "Longest the accelerometer alone carries the estimate when no stance leg agrees");
    s.add_double("odometry.heading_time_constant", o.heading_time_constant, Range::closed(0, 1e9), "s",
                 "Complementary filter: gyro over shorter times, AHRS yaw over longer (0: AHRS only, 1e9: gyro only)");
    s.add_double("odometry.still_angular_rate", o.still_angular_rate, Range::closed(0, 10), "rad/s",
                 "Standing still (the gyro reads its bias): gyro norm at most this, four legs in stance, leg joints slow");
    s.add_double("odometry.still_joint_velocity", o.still_joint_velocity, Range::closed(0, 10), "rad/s",
                 "Standing still: every leg joint at most this fast");
    s.add_double("odometry.gyro_calibration_time", o.gyro_calibration_time, Range::closed(0, 1e9), "s",
                 "Standing still this long calibrates the gyro's bias (1e9: never)");
    s.add_double("odometry.gyro_bias_time_constant", o.gyro_bias_time_constant, Range::closed(1e-3, 1e9), "s",
                 "Horizon of the running mean of the gyro while still");
    s.add_double("odometry.calibrated_heading_time_constant", o.calibrated_heading_time_constant, Range::closed(0, 1e9),
                 "s", "The heading filter's time constant once the gyro is calibrated (1e9: gyro only)");
    s.add_double("odometry.max_dt", o.max_dt, Range::closed(1e-4, 10), "s",
                 "A larger gap between ticks (or a non-increasing stamp) integrates nothing");
    s.add_double("odometry.longitudinal_variance_per_metre", o.longitudinal_variance_per_metre, Range::closed(0, 1e3),
                 "m^2/m", "Position variance per metre travelled, along base x");
    s.add_double("odometry.lateral_variance_per_metre", o.lateral_variance_per_metre, Range::closed(0, 1e3), "m^2/m",
                 "Position variance per metre travelled, along base y");
    s.add_double("odometry.vertical_variance_per_metre", o.vertical_variance_per_metre, Range::closed(0, 1e3), "m^2/m",
                 "Position variance per metre travelled, along base z");
    s.add_double("odometry.yaw_variance_per_radian", o.yaw_variance_per_radian, Range::closed(0, 1e3), "rad^2/rad",
                 "Yaw variance per radian turned");
    s.add_double("odometry.yaw_variance_per_second", o.yaw_variance_per_second, Range::closed(0, 1e3), "rad^2/s",
                 "Yaw variance per second (gyro bias, AHRS heading error)");
    s.add_double("odometry.tilt_variance", o.tilt_variance, Range::closed(0, 1e3), "rad^2",
                 "Roll and pitch variance (absolute, from the IMU)");
    s.add_double("odometry.unsupported_variance_rate", o.unsupported_variance_rate, Range::closed(0, 1e3), "m^2/s",
                 "Position variance growth per axis while no leg supports");
    s.add_double("odometry.linear_velocity_variance", o.linear_velocity_variance, Range::closed(0, 1e3), "(m/s)^2",
                 "Twist covariance, linear");
    s.add_double("odometry.angular_velocity_variance", o.angular_velocity_variance, Range::closed(0, 1e3),
                 "(rad/s)^2", "Twist covariance, angular");
    return s;
  }

  explicit LocalizationService(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    MatcherParams m;
    m.stable_frames = static_cast<int>(p.get_int("matcher.stable_frames"));
    m.stable_angle = p.get_double("matcher.stable_angle");
    m.stable_distance = p.get_double("matcher.stable_distance");
    m.stable_fraction = p.get_double("matcher.stable_fraction");
    m.gng_lag = p.get_double("matcher.gng_lag");
    m.lag_scale = p.get_double("matcher.lag_scale");
    m.robust_scale = p.get_double("matcher.robust_scale");
    m.independent_matches = p.get_double("matcher.independent_matches");
    m.prior_floor_translation = p.get_double("matcher.prior_floor_translation");
    m.prior_floor_rotation = p.get_double("matcher.prior_floor_rotation");
    m.prior_floor_tilt = p.get_double("matcher.prior_floor_tilt");
    m.gate_chi2 = p.get_double("matcher.gate_chi2");
    m.merge_weight_cap = p.get_double("matcher.merge_weight_cap");
    m.match_radius = p.get_double("matcher.match_radius");
    m.normal_angle = p.get_double("matcher.normal_angle");
    m.max_iterations = static_cast<int>(p.get_int("matcher.max_iterations"));
    m.converged_translation = p.get_double("matcher.converged_translation");
    m.converged_rotation = p.get_double("matcher.converged_rotation");
    m.degenerate_ratio = p.get_double("matcher.degenerate_ratio");
    m.min_matches = static_cast<int>(p.get_int("matcher.min_matches"));
    m.merge_distance = p.get_double("matcher.merge_distance");
    m.confidence_observations = p.get_double("matcher.confidence_observations");
    m.residual_floor = p.get_double("matcher.residual_floor");
    m.max_range = p.get_double("matcher.max_range");
    m.label_normal_tolerance = p.get_double("matcher.label_normal_tolerance");
    m.match_unknown = p.get_bool("matcher.match_unknown");
    m.ground_constrains_horizontal = p.get_bool("matcher.ground_constrains_horizontal");
    LegOdometryParams o;
    o.stance_force = p.get_double("odometry.stance_force");
    o.use_touch_switch = p.get_bool("odometry.use_touch_switch");
    o.weight_by_force = p.get_bool("odometry.weight_by_force");
    o.rolling_contact = p.get_bool("odometry.rolling_contact");
    // Parameter files cannot hold infinity: 0 stands for "no rejection".
    o.slip_velocity = p.get_double("odometry.slip_velocity");
    if (o.slip_velocity == 0) o.slip_velocity = std::numeric_limits<double>::infinity();
    o.inertial_bridge_time = p.get_double("odometry.inertial_bridge_time");
    o.heading_time_constant = p.get_double("odometry.heading_time_constant");
    o.still_angular_rate = p.get_double("odometry.still_angular_rate");
    o.still_joint_velocity = p.get_double("odometry.still_joint_velocity");
    o.gyro_calibration_time = p.get_double("odometry.gyro_calibration_time");
    o.gyro_bias_time_constant = p.get_double("odometry.gyro_bias_time_constant");
    o.calibrated_heading_time_constant = p.get_double("odometry.calibrated_heading_time_constant");
    o.max_dt = p.get_double("odometry.max_dt");
    o.longitudinal_variance_per_metre = p.get_double("odometry.longitudinal_variance_per_metre");
    o.lateral_variance_per_metre = p.get_double("odometry.lateral_variance_per_metre");
    o.vertical_variance_per_metre = p.get_double("odometry.vertical_variance_per_metre");
    o.yaw_variance_per_radian = p.get_double("odometry.yaw_variance_per_radian");
    o.yaw_variance_per_second = p.get_double("odometry.yaw_variance_per_second");
    o.tilt_variance = p.get_double("odometry.tilt_variance");
    o.unsupported_variance_rate = p.get_double("odometry.unsupported_variance_rate");
    o.linear_velocity_variance = p.get_double("odometry.linear_velocity_variance");
    o.angular_velocity_variance = p.get_double("odometry.angular_velocity_variance");
    try {
      m.validate();
      o.validate();
      const std::string& file = p.get_string("robot_description");
      robot_ = file.empty() ? robot::load_default_robot_description() : robot::load_robot_description(file);
      odometry_ = make_leg_odometry(*robot_, o);
      matcher_params_ = m;
      matcher_.emplace(m);
    } catch (const std::exception& e) {
      log().error("configure: {}", located(e.what()));
      return node::CallbackResult::kFailure;
    }
    odo_state_ = make_leg_odometry_state(*odometry_);
    const auto& joints = robot_->joints();
    joint_index_.clear();
    for (std::size_t j = 0; j < joints.size(); ++j) joint_index_[joints[j].name] = j;
    q_.assign(joints.size(), 0.0);
    qd_.assign(joints.size(), 0.0);
    seen_.assign(joints.size(), false);
    chain_joints_.clear();
    in_chain_.assign(joints.size(), false);
    for (const auto& leg : odometry_->legs)
      for (const int j : leg.joints) {
        chain_joints_.push_back(static_cast<std::size_t>(j));
        in_chain_[static_cast<std::size_t>(j)] = true;
      }
    for (std::size_t l = 0; l < kOdometryLegs; ++l)
      foot_names_[l] = robot_->contacts().at(static_cast<std::size_t>(robot_->legs()[l].foot)).name;

    const double odo_rate = p.get_double("odometry_rate");
    odometry_period_ns_ = odo_rate > 0 ? seconds(1.0 / odo_rate).count() : 0;
    buffer_ns_ = seconds(p.get_double("odometry_buffer")).count();
    max_prior_gap_ns_ = seconds(p.get_double("max_prior_gap")).count();
    imu_timeout_ns_ = seconds(p.get_double("imu_timeout")).count();
    feet_timeout_ns_ = seconds(p.get_double("feet_timeout")).count();
    use_joint_velocities_ = p.get_bool("use_joint_velocities");
    full_map_every_ = p.get_int("full_map_every");
    max_map_nodes_ = static_cast<std::size_t>(p.get_int("max_map_nodes"));
    reset_estimate();
    imu_stream_ = node::StampedStream<v1::Imu>(0, 256);
    feet_stream_ = node::StampedStream<v1::FootContacts>(0, 256);
    topology_stream_ = node::StampedStream<v1::TopologyGraph>(seconds(p.get_double("lockstep.topology_delay")).count(), 64);
    pose_period_ns_ = seconds(p.get_double("lockstep.pose_period")).count();
    lockstep_timeout_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(seconds(p.get_double("lockstep.timeout")));
    pending_.clear();

    odometry_pub_ = create_publisher<v1::Odometry>(topic::kOdometry);
    pose_pub_ = create_publisher<v1::PoseWithCovariance>(topic::kPose);
    map_pub_ = create_publisher<v1::TopologicalMap>(topic::kTopologicalMap);
    imu_sub_ = create_subscription<v1::Imu>(topic::kImu, [this](const v1::Imu& msg) {
      on_imu(msg, !lockstep());
      if (lockstep()) take(imu_stream_, msg);
    });
    feet_sub_ = create_subscription<v1::FootContacts>(topic::kFootContacts, [this](const v1::FootContacts& msg) {
      on_feet(msg, !lockstep());
      if (lockstep()) take(feet_stream_, msg);
    });
    joint_sub_ = create_subscription<v1::JointState>(topic::kJointStates, [this](const v1::JointState& msg) {
      if (!lockstep()) return on_joint_state(msg);
      pending_.push(msg, std::chrono::steady_clock::now());
      answer_pending();
    });
    topology_sub_ = create_subscription<v1::TopologyGraph>(topic::kTopology, [this](const v1::TopologyGraph& msg) {
      if (!lockstep()) return on_topology(msg);
      if (msg.header().frame_id() != kBaseFrame)
        throw std::invalid_argument(frame_error("topology frame " + std::to_string(msg.header().seq()), msg.header().frame_id(), kBaseFrame));
      take(topology_stream_, msg);
    });
    const double pose_rate = p.get_double("pose_rate");
    if (pose_rate > 0)
      pose_timer_ = create_timer("pose", std::chrono::duration_cast<node::Duration>(seconds(1.0 / pose_rate)),
                                 [this](const node::TimerTick&) { publish_pose_between_frames(); });
    map_timer_ = create_timer("map", std::chrono::duration_cast<node::Duration>(seconds(p.get_double("map_period"))),
                              [this](const node::TimerTick&) { publish_map(); });
    health_timer_ = create_timer("health", std::chrono::seconds(1), [this](const node::TimerTick&) { update_health(); });
    log().info("configured: {} joints ({} in the leg chains), odometry at {}, poses between frames at {} Hz, map every "
               "{} s (full every {}), at most {} map nodes",
               joints.size(), chain_joints_.size(), odo_rate > 0 ? fmt::format("{} Hz", odo_rate) : "every tick",
               pose_rate, p.get_double("map_period"), full_map_every_, max_map_nodes_);
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_cleanup() override {
    imu_sub_.reset();
    feet_sub_.reset();
    joint_sub_.reset();
    topology_sub_.reset();
    cancel_timer(pose_timer_);
    cancel_timer(map_timer_);
    cancel_timer(health_timer_);
    odometry_pub_.reset();
    pose_pub_.reset();
    map_pub_.reset();
    return node::CallbackResult::kSuccess;
  }

 private:
  using OdometrySample = OdometryPose;

  void restart() {
    odo_state_ = make_leg_odometry_state(*odometry_);
    matcher_.emplace(*matcher_params_);
    const auto seen = seen_;
    reset_estimate();
    seen_ = seen;
  }

  void reset_estimate() {
    buffer_.clear();
    alignment_ = MapAlignment{};
    last_frame_stamp_ns_ = 0;
    imu_stamp_ns_ = feet_stamp_ns_ = 0;
    have_imu_ = have_feet_ = false;
    imu_acceleration_ = Eigen::Vector3d(0, 0, kGravity);
    imu_acceleration_sum_.setZero();
    imu_acceleration_count_ = 0;
    t0_ns_.reset();
    last_odometry_pub_ns_.reset();
    std::fill(seen_.begin(), seen_.end(), false);
    revision_ = 0;
    map_publications_ = 0;
    pose_since_tick_ = false;
    last_pose_stamp_ns_ = std::numeric_limits<std::int64_t>::min();
  }

  // "<core>: <field>: ..." -> "<file>:<line>: <group>.<field>: ..." when the field is a parameter.
  std::string located(const std::string& what) const {
    const auto field = core_field(what);
    if (!field) return what;
    const auto keys = params().keys();
    if (std::find(keys.begin(), keys.end(), field->first) == keys.end()) return what;
    return params().source(field->first) + ": " + field->first + field->second;
  }

  // Lock-step: a message into its stream, then the ticks it may complete.
  template <class Msg>
  void take(node::StampedStream<Msg>& stream, const Msg& m) {
    if (!stream.push(m.header().stamp_ns(), m))
      throw std::invalid_argument(fmt::format("stamp {} ns is older than the newest taken ({} ns)", m.header().stamp_ns(),
                                              stream.latest()));
    answer_pending();
  }

  // Lock-step: each joint state whose IMU, feet and topology are in, in order; the inputs up to
  // its stamp are applied first, in stamp order.
  void answer_pending() {
    pending_.drain(
        [this](const v1::JointState& js) {
          const std::int64_t t = js.header().stamp_ns();
          return imu_stream_.complete(t) && feet_stream_.complete(t) && topology_stream_.complete(t);
        },
        [this](const v1::JointState& js) {
          const std::int64_t t = js.header().stamp_ns();
          topology_stream_.take_until(t, [this](const v1::TopologyGraph& g) {
            try {
              on_topology(g);
            } catch (const std::exception& e) {
              log().warn("topology frame {}: {}", g.header().seq(), e.what());
            }
          });
          imu_stream_.take_until(t, [this](const v1::Imu& m) { on_imu(m, true); });
          feet_stream_.take_until(t, [this](const v1::FootContacts& m) { on_feet(m, true); });
          on_joint_state(js);
          const std::int64_t cell = pose_period_ns_ > 0 ? t / pose_period_ns_ : t;
          if (!buffer_.empty() && buffer_.back().stamp_ns == t && cell != last_pose_cell_) {
            last_pose_cell_ = cell;
            publish_pose(t, map_pose(alignment_, buffer_.back()), map_covariance(alignment_, buffer_.back()));
          }
        },
        std::chrono::steady_clock::now(), lockstep_timeout_);
    if (const auto n = pending_.timeouts_to_report())
      log().warn("lock-step: a joint state waited {:.0f} ms for its IMU, feet or topology ({} so far); answered with "
                 "what there was", std::chrono::duration<double, std::milli>(lockstep_timeout_).count(), *n);
  }

  // Checks `m`; takes it into the estimate only with `apply` (lock-step checks on arrival and
  // applies in stamp order).
  void on_imu(const v1::Imu& m, bool apply) {
    if (m.header().frame_id() != kImuFrame) throw std::invalid_argument(frame_error("IMU sample", m.header().frame_id(), kImuFrame));
    const auto& q = m.orientation();
    const Eigen::Quaterniond orientation(q.w(), q.x(), q.y(), q.z());
    if (orientation.norm() < 1e-6)
      throw std::invalid_argument("IMU sample: orientation not provided (zero quaternion)");
    if (!apply) return;
    imu_orientation_ = orientation.normalized();
    imu_rate_ = vec(m.angular_velocity());
    // The tick integrates the specific force over its period: the mean of the samples since.
    imu_acceleration_sum_ += vec(m.linear_acceleration());
    ++imu_acceleration_count_;
    imu_stamp_ns_ = m.header().stamp_ns();
    have_imu_ = true;
  }

  void on_feet(const v1::FootContacts& m, bool apply) {
    std::array<double, kOdometryLegs> force = foot_force_;
    std::array<bool, kOdometryLegs> touch = foot_touch_;
    for (const auto& f : m.feet()) {
      const auto it = std::find(foot_names_.begin(), foot_names_.end(), f.name());
      if (it == foot_names_.end())
        throw std::invalid_argument("foot contacts: unknown foot '" + f.name() + "' (expected " + foot_names_[0] + ", " +
                                    foot_names_[1] + ", " + foot_names_[2] + ", " + foot_names_[3] + ")");
      if (f.normal_force() < 0)
        throw std::invalid_argument("foot contacts: " + f.name() + ": normal force " + std::to_string(f.normal_force()) +
                                    " N is negative");
      const auto l = static_cast<std::size_t>(it - foot_names_.begin());
      force[l] = f.normal_force();
      touch[l] = f.touch();
    }
    if (!apply) return;
    foot_force_ = force;
    foot_touch_ = touch;
    feet_stamp_ns_ = m.header().stamp_ns();
    have_feet_ = true;
  }

  void on_joint_state(const v1::JointState& m) {
    if (state() != node::State::kActive) return;
    // Check the whole message before taking any of it.
    bool legs = false;
    for (const auto& j : m.joints()) {
      const auto it = joint_index_.find(j.name());
      if (it == joint_index_.end())
        throw std::invalid_argument("joint state: unknown joint '" + j.name() + "' (not in the robot description " +
                                    robot_->source() + ")");
      legs = legs || in_chain_[it->second];
    }
    for (const auto& j : m.joints()) {
      const std::size_t k = joint_index_.at(j.name());
      q_[k] = j.position();
      qd_[k] = j.velocity();
      seen_[k] = true;
    }
    // A message without leg joints (another bus segment) is no odometry tick.
    if (!legs) return;
    if (!std::all_of(chain_joints_.begin(), chain_joints_.end(), [&](std::size_t k) { return seen_[k]; })) return;
    const std::int64_t stamp = m.header().stamp_ns();
    if (!buffer_.empty() && stamp <= buffer_.back().stamp_ns) {
      // A clock that went back by more than the buffer is a restarted simulation: start over.
      if (buffer_.back().stamp_ns - stamp <= buffer_ns_)
        throw std::invalid_argument(fmt::format("joint state stamp {} ns is not after the previous tick's {} ns",
                                                stamp, buffer_.back().stamp_ns));
      log().warn("joint state stamps went back by {:.3f} s (clock reset): odometry, map and pose start over",
                 static_cast<double>(buffer_.back().stamp_ns - stamp) * 1e-9);
      restart();
    }
    if (!t0_ns_) t0_ns_ = stamp;
    LegOdometryInputs in;
    in.stamp = static_cast<double>(stamp - *t0_ns_) * 1e-9;
    in.joint_positions = q_;
    if (use_joint_velocities_) in.joint_velocities = qd_;
    in.foot_force = foot_force_;
    in.foot_touch = foot_touch_;
    in.feet_valid = have_feet_ && stamp - feet_stamp_ns_ <= feet_timeout_ns_;
    in.imu_orientation = imu_orientation_;
    in.imu_angular_velocity = imu_rate_;
    if (imu_acceleration_count_ > 0) {
      imu_acceleration_ = imu_acceleration_sum_ / static_cast<double>(imu_acceleration_count_);
      imu_acceleration_sum_.setZero();
      imu_acceleration_count_ = 0;
    }
    in.imu_linear_acceleration = imu_acceleration_;
    in.imu_acceleration_valid = true;
    in.imu_valid = have_imu_ && stamp - imu_stamp_ns_ <= imu_timeout_ns_;
    imu_dropouts_ += have_imu_ && !in.imu_valid;
    feet_dropouts_ += have_feet_ && !in.feet_valid;
    const OdometryEstimate& e = step_leg_odometry(*odometry_, odo_state_, in);
    if (!odo_state_.initialized) return;  // odom is defined by the first tick with an IMU sample
    ++ticks_;
    last_estimate_ = e;
    OdometrySample sample;
    sample.stamp_ns = stamp;
    sample.pose.linear() = e.orientation.toRotationMatrix();
    sample.pose.translation() = e.position;
    sample.covariance = e.pose_covariance;
    buffer_.push_back(sample);
    while (buffer_.size() > 2 && buffer_.back().stamp_ns - buffer_.front().stamp_ns > buffer_ns_) buffer_.pop_front();
    if (!last_odometry_pub_ns_ || odometry_period_ns_ == 0 ||
        stamp - *last_odometry_pub_ns_ >= odometry_period_ns_ - odometry_period_ns_ / 10) {
      publish_odometry(sample, e);
      last_odometry_pub_ns_ = stamp;
    }
  }

  void publish_odometry(const OdometrySample& s, const OdometryEstimate& e) {
    odometry_msg_.mutable_header()->set_stamp_ns(s.stamp_ns);
    odometry_msg_.mutable_header()->set_frame_id(kOdomFrame);
    odometry_msg_.set_child_frame_id(kBaseFrame);
    set_pose(odometry_msg_.mutable_pose(), s.pose);
    set_covariance(odometry_msg_.mutable_pose_covariance(), s.covariance);
    set_vec(odometry_msg_.mutable_twist()->mutable_linear(), e.linear_velocity);
    set_vec(odometry_msg_.mutable_twist()->mutable_angular(), e.angular_velocity);
    set_covariance(odometry_msg_.mutable_twist_covariance(), e.twist_covariance);
    odometry_pub_->publish(odometry_msg_, ipc::Stamp::kKeep);
  }

  // The odometry sample nearest to `stamp`; identity (map = odom) before the first one.
  OdometrySample nearest_sample(std::int64_t stamp) const {
    if (buffer_.empty()) return OdometrySample{stamp, Eigen::Isometry3d::Identity(), Matrix6d::Zero()};
    const auto it = std::lower_bound(buffer_.begin(), buffer_.end(), stamp,
                                     [](const OdometrySample& s, std::int64_t t) { return s.stamp_ns < t; });
    if (it == buffer_.end()) return buffer_.back();
    if (it == buffer_.begin()) return *it;
    return stamp - std::prev(it)->stamp_ns <= it->stamp_ns - stamp ? *std::prev(it) : *it;
  }

  void on_topology(const v1::TopologyGraph& m) {
    if (state() != node::State::kActive) return;
    const std::string what = "topology frame " + std::to_string(m.header().seq());
    if (m.header().frame_id() != kBaseFrame)
      throw std::invalid_argument(frame_error(what, m.header().frame_id(), kBaseFrame));
    const std::int64_t stamp = m.header().stamp_ns();
    if (alignment_.have_frame && stamp <= last_frame_stamp_ns_)
      throw std::invalid_argument(fmt::format("{}: stamp {} ns is not after the previous frame's {} ns", what, stamp,
                                              last_frame_stamp_ns_));
    frame_nodes_.clear();
    frame_nodes_.reserve(static_cast<std::size_t>(m.nodes_size()));
    for (const auto& n : m.nodes()) {
      if (n.label() < 0 || n.label() > kMaxLabel)
        throw std::invalid_argument(fmt::format("{}: node {}: unknown label {}", what, n.id(), static_cast<int>(n.label())));
      const Eigen::Vector3d normal = vec(n.normal());
      if (normal.norm() < 1e-6) continue;  // undefined normal (an isolated node): no plane to match
      FrameNode f;
      f.gng_id = n.id();
      f.position = vec(n.position());
      f.normal = normal.normalized();
      f.label = static_cast<Label>(n.label());
      frame_nodes_.push_back(f);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const OdometrySample s = nearest_sample(stamp);
    if (!buffer_.empty() && std::abs(s.stamp_ns - stamp) > max_prior_gap_ns_) {
      if (stale_priors_++ % 100 == 0)
        log().warn("{}: nearest odometry sample {:.3f} s away (max_prior_gap {:.3f} s): matched from it ({} so far)",
                   what, static_cast<double>(s.stamp_ns - stamp) * 1e-9, static_cast<double>(max_prior_gap_ns_) * 1e-9,
                   stale_priors_);
    }
    const std::size_t before = matcher_->map.size();
    const MatchResult r = align_frame(*matcher_params_, *matcher_, alignment_, frame_nodes_, s);
    const std::size_t dropped = cap_map(before);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    last_frame_stamp_ns_ = stamp;
    ++frames_;
    corrected_ += r.corrected;
    dropped_nodes_ += dropped;
    last_result_ = r;
    frame_ms_[frame_ms_next_++ % frame_ms_.size()] = ms;
    if (frames_ == 1 || (r.corrected && corrected_ == 1))
      log().info("{}: {} nodes, {} confident, {} matched{}; map {} nodes", what, frame_nodes_.size(), r.confident,
                 r.matched, r.corrected ? " (first correction)" : "", matcher_->map.size());
    // Carried forward to the latest odometry tick, so that the pose's stamps never go backwards
    // (frames arrive after the ticks of their stamp).
    if (lockstep()) return;  // poses on the ticks' grid (answer_pending)
    const OdometrySample& latest = buffer_.empty() ? s : buffer_.back();
    if (latest.stamp_ns > s.stamp_ns)
      publish_pose(latest.stamp_ns, map_pose(alignment_, latest), map_covariance(alignment_, latest));
    else
      publish_pose(std::max(stamp, s.stamp_ns), r.pose, r.covariance);
  }

  // Keeps the map within max_map_nodes: the nodes this frame inserted beyond it are taken out
  // again (they are the highest ids; the core has no removal). Returns how many.
  std::size_t cap_map(std::size_t before) {
    auto& s = *matcher_;
    const std::size_t keep = std::max(before, max_map_nodes_);
    if (s.map.size() <= keep) return 0;
    const std::size_t dropped = s.map.size() - keep;
    s.map.resize(keep);
    const auto beyond = [keep](std::uint32_t id) { return id >= keep; };
    for (auto& [cell, ids] : s.cells) std::erase_if(ids, beyond);
    std::erase_if(s.changed, beyond);
    if (dropped_nodes_ == 0) log().warn("map full ({} nodes, max_map_nodes): new nodes are dropped", keep);
    return dropped;
  }

  void publish_pose(std::int64_t stamp, const Eigen::Isometry3d& pose, const Matrix6d& covariance) {
    pose_msg_.mutable_header()->set_stamp_ns(stamp);
    pose_msg_.mutable_header()->set_frame_id(kMapFrame);
    pose_msg_.set_child_frame_id(kBaseFrame);
    set_pose(pose_msg_.mutable_pose(), pose);
    set_covariance(pose_msg_.mutable_covariance(), covariance);
    pose_pub_->publish(pose_msg_, ipc::Stamp::kKeep);
    pose_since_tick_ = true;
    last_pose_stamp_ns_ = stamp;
  }

  // Between topology frames: map->odom x the latest odometry, its covariance grown by the odometry's.
  void publish_pose_between_frames() {
    if (lockstep()) return;
    const bool had_frame_pose = pose_since_tick_;
    pose_since_tick_ = false;
    if (had_frame_pose || buffer_.empty()) return;
    const OdometrySample& s = buffer_.back();
    if (s.stamp_ns <= last_pose_stamp_ns_) return;
    publish_pose(s.stamp_ns, map_pose(alignment_, s), map_covariance(alignment_, s));
    pose_since_tick_ = false;
  }

  void publish_map() {
    auto& s = *matcher_;
    const bool full = map_publications_ % full_map_every_ == 0;
    std::vector<std::uint32_t> changes = s.take_changes();
    if (s.map.empty() || (!full && changes.empty())) return;
    if (full && map_publications_ > 0 && changes.empty()) return;  // nothing new: a late joiner has the last one
    map_msg_.Clear();
    map_msg_.mutable_header()->set_stamp_ns(alignment_.have_frame ? last_frame_stamp_ns_ : now().count());
    map_msg_.mutable_header()->set_frame_id(kMapFrame);
    const auto add = [this](const MapNode& n) {
      auto* out = map_msg_.add_nodes();
      out->set_id(n.id);
      set_vec(out->mutable_position(), n.position);
      set_vec(out->mutable_normal(), n.normal);
      out->set_label(static_cast<v1::SurfaceLabel>(n.label));
      out->set_confidence(n.confidence);
    };
    if (full) {
      for (const auto& n : s.map) add(n);
    } else {
      for (const auto id : changes) add(s.map.at(id));
    }
    map_msg_.set_incremental(!full);
    map_msg_.set_revision(++revision_);
    const auto result = map_pub_->publish(map_msg_, ipc::Stamp::kKeep);
    if (result != ipc::PublishResult::kOk)
      log().warn("map revision {} ({} nodes, {}) not published: {}", revision_, map_msg_.nodes_size(),
                 full ? "full" : "incremental", static_cast<int>(result));
    ++map_publications_;
  }

  void update_health() {
    v1::HealthLevel level = v1::HEALTH_LEVEL_OK;
    std::string text;
    if (ticks_ == 0) {
      level = v1::HEALTH_LEVEL_WARN;
      text = have_imu_ ? "odometry: waiting for joint states" : "odometry: waiting for IMU and joint states";
    } else {
      text = fmt::format("odometry: {} ticks, {:.2f} m travelled, {} supporting legs", ticks_, last_estimate_.distance,
                         last_estimate_.supporting_legs);
      if (imu_dropouts_ + feet_dropouts_ > 0)
        text += fmt::format(" (dropouts: IMU {}, feet {})", imu_dropouts_, feet_dropouts_);
    }
    if (frames_ == 0) {
      text += "; topology: no frame yet";
    } else {
      std::vector<double> ms(frame_ms_.begin(), frame_ms_.begin() + static_cast<std::ptrdiff_t>(
                                                                       std::min<std::uint64_t>(frames_, frame_ms_.size())));
      std::nth_element(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(ms.size() / 2), ms.end());
      const char* axes[] = {"x", "y", "z", "roll", "pitch", "yaw"};
      std::string constrained;
      for (int k = 0; k < 6; ++k)
        if (last_result_.constrained[static_cast<std::size_t>(k)]) constrained += std::string(constrained.empty() ? "" : " ") + axes[k];
      text += fmt::format("; topology: {} frames ({} corrected), last: {} confident, {} matched, rms residual {:.1f} mm, "
                          "constrained [{}], {:.2f} ms per frame p50",
                          frames_, corrected_, last_result_.confident, last_result_.matched,
                          last_result_.rms_residual * 1e3, constrained, ms[ms.size() / 2]);
      if (!last_result_.corrected) level = std::max(level, v1::HEALTH_LEVEL_WARN);
      if (stale_priors_ > 0) text += fmt::format(", stale prior {}", stale_priors_);
    }
    text += fmt::format("; map: {} nodes, revision {}", matcher_->map.size(), revision_);
    if (dropped_nodes_ > 0) {
      text += fmt::format(" (full: {} nodes dropped)", dropped_nodes_);
      level = std::max(level, v1::HEALTH_LEVEL_WARN);
    }
    set_health(level, text);
  }

  std::optional<robot::RobotDescription> robot_;
  std::optional<LegOdometry> odometry_;
  LegOdometryState odo_state_;
  std::optional<MatcherParams> matcher_params_;
  std::optional<MatcherState> matcher_;

  std::unordered_map<std::string, std::size_t> joint_index_;
  std::vector<std::size_t> chain_joints_;
  std::array<std::string, kOdometryLegs> foot_names_;
  std::vector<double> q_, qd_;
  std::vector<bool> seen_, in_chain_;
  Eigen::Quaterniond imu_orientation_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d imu_rate_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d imu_acceleration_ = Eigen::Vector3d(0, 0, kGravity);  // m/s^2, imu_link, last tick's mean
  Eigen::Vector3d imu_acceleration_sum_ = Eigen::Vector3d::Zero();
  int imu_acceleration_count_ = 0;
  std::array<double, kOdometryLegs> foot_force_{};
  std::array<bool, kOdometryLegs> foot_touch_{};
  std::int64_t imu_stamp_ns_ = 0, feet_stamp_ns_ = 0;
  bool have_imu_ = false, have_feet_ = false;
  std::optional<std::int64_t> t0_ns_;
  bool use_joint_velocities_ = true;

  std::deque<OdometrySample> buffer_;
  std::int64_t buffer_ns_ = 0, max_prior_gap_ns_ = 0, imu_timeout_ns_ = 0, feet_timeout_ns_ = 0;
  std::int64_t odometry_period_ns_ = 0;
  std::optional<std::int64_t> last_odometry_pub_ns_;
  OdometryEstimate last_estimate_;

  MapAlignment alignment_;
  std::int64_t last_frame_stamp_ns_ = 0;
  std::vector<FrameNode> frame_nodes_;
  MatchResult last_result_;
  bool pose_since_tick_ = false;
  std::int64_t last_pose_stamp_ns_ = std::numeric_limits<std::int64_t>::min();

  std::int64_t full_map_every_ = 10;
  std::size_t max_map_nodes_ = 100000;
  std::uint64_t revision_ = 0, map_publications_ = 0;

  std::uint64_t ticks_ = 0, frames_ = 0, corrected_ = 0, stale_priors_ = 0, dropped_nodes_ = 0;
  std::uint64_t imu_dropouts_ = 0, feet_dropouts_ = 0;
  std::array<double, 256> frame_ms_{};
  std::uint64_t frame_ms_next_ = 0;

  v1::Odometry odometry_msg_;
  v1::PoseWithCovariance pose_msg_;
  v1::TopologicalMap map_msg_;
  std::unique_ptr<Publisher<v1::Odometry>> odometry_pub_;
  std::unique_ptr<Publisher<v1::PoseWithCovariance>> pose_pub_;
  std::unique_ptr<Publisher<v1::TopologicalMap>> map_pub_;
  std::unique_ptr<ipc::Subscriber<v1::Imu>> imu_sub_;
  std::unique_ptr<ipc::Subscriber<v1::FootContacts>> feet_sub_;
  std::unique_ptr<ipc::Subscriber<v1::JointState>> joint_sub_;
  std::unique_ptr<ipc::Subscriber<v1::TopologyGraph>> topology_sub_;
  node::TimerId pose_timer_{}, map_timer_{}, health_timer_{};

  node::StampedStream<v1::Imu> imu_stream_;
  node::StampedStream<v1::FootContacts> feet_stream_;
  node::StampedStream<v1::TopologyGraph> topology_stream_;
  node::PendingTriggers<v1::JointState> pending_;
  std::int64_t pose_period_ns_ = 0;
  std::int64_t last_pose_cell_ = std::numeric_limits<std::int64_t>::min();
  std::chrono::steady_clock::duration lockstep_timeout_{};
};

}  // namespace felis::localization

int main(int argc, char** argv) {
  return felis::node::run_node<felis::localization::LocalizationService>(
      argc, argv, "localization",
      "Meso-scope localization (Th. 5.1): leg-inertial odometry (odom -> base_link) from /sensors/joint_states, "
      "/sensors/imu and /sensors/foot_contacts, corrected by matching /micro/attention/topology against the "
      "topological map (map -> base_link); publishes /meso/localization/{odometry,pose,map}");
}
