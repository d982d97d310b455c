// felis_behavior: path following as a walking provision (Th. 4.2.5, 5.2), a thin shell over
// step_path_follower. The pose estimate (/meso/localization/pose) and the planner's path
// (/macro/planner/path) in; /meso/behavior/walking_provision out at `rate`. Without a path, on
// arrival, off the path or with a stale pose the provision says STAND (S_STIM 0), which the
// locomotion service turns into the stand posture; when this node stops publishing, the provision
// expires after the topic's deadline (250 ms) and locomotion stands as well.
// In lock-step (/clock says so; stamped_stream.h) the provision answers each pose instead of the
// timer, stamped with it, once the planner's paths up to the pose's stamp minus
// lockstep.path_delay are in (the planner answers every pose with a path).
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "felis/behavior/config.h"
#include "felis/behavior/path_follower.h"
#include "felis/node/node.h"
#include "felis/node/stamped_stream.h"
#include "felis/v1/locomotion.pb.h"
#include "felis/v1/navigation.pb.h"

namespace felis::behavior {
namespace {

namespace topic = registry::topic;

double seconds_of(node::Time t) { return std::chrono::duration<double>(t).count(); }

double yaw_of(const v1::Quaternion& q) {
  const Eigen::Quaterniond r(q.w(), q.x(), q.y(), q.z());
  const Eigen::Matrix3d m = r.normalized().toRotationMatrix();
  return std::atan2(m(1, 0), m(0, 0));
}

}  // namespace

class BehaviorService : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    using node::Range;
    node::ParamSchema s(std::move(name));
    declare_path_follower_params(s);
    s.add_double("rate", 20.0, Range::closed(1, 200), "Hz", "Walking provisions per second");
    s.add_string("frame", "map", "Frame of the pose and the path (both must be in it)");
    s.add_double("lockstep.path_delay", 0.1, Range::closed(0.001, 10), "s",
                 "In lock-step: a pose at t is answered with the paths stamped at or before t minus this (at least "
                 "the pose period)");
    s.add_double("lockstep.timeout", 1.0, Range::closed(0.01, 60), "s",
                 "In lock-step: wall time a pose waits for the paths");
    return s;
  }

  explicit BehaviorService(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    try {
      follower_params_ = path_follower_params_from(p, p.source_file("cruise_speed"));
    } catch (const std::exception& e) {
      log().error("configure: {}", e.what());
      return node::CallbackResult::kFailure;
    }
    frame_ = p.get_string("frame");
    path_stream_ = node::StampedStream<v1::Path>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(p.get_double("lockstep.path_delay"))).count(), 256);
    lockstep_timeout_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(p.get_double("lockstep.timeout")));
    pending_.clear();
    provision_pub_ = create_publisher<v1::WalkingProvision>(topic::kWalkingProvision);
    pose_sub_ = create_subscription<v1::PoseWithCovariance>(topic::kPose, [this](const v1::PoseWithCovariance& m) {
      on_pose(m, !lockstep());
      if (!lockstep()) return;
      pending_.push(m, std::chrono::steady_clock::now());
      answer_pending();
    });
    path_sub_ = create_subscription<v1::Path>(topic::kPath, [this](const v1::Path& m) {
      if (!lockstep()) return on_path(m);
      if (!path_stream_.push(m.header().stamp_ns(), m))
        throw std::invalid_argument(fmt::format("path stamped {} ns, older than the newest taken", m.header().stamp_ns()));
      answer_pending();
    });
    goal_sub_ = create_subscription<v1::Goal>(topic::kGoal, [this](const v1::Goal& m) { on_goal(m); });
    const auto period = std::chrono::duration<double>(1.0 / p.get_double("rate"));
    timer_ = create_timer("provision", std::chrono::duration_cast<node::Duration>(period),
                          [this](const node::TimerTick&) { tick(); });
    health_timer_ = create_timer("health", std::chrono::seconds(1), [this](const node::TimerTick&) { update_health(); });
    log().info("configured: cruise {:.3f} m/s (S_STIM {:.2f}), lookahead {:.2f} m, frame {}",
               follower_params_.cruise_speed, stimulus_for_speed(follower_params_.references, follower_params_.cruise_speed),
               follower_params_.lookahead, frame_);
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_deactivate() override {
    publish(Provision{});  // stand now rather than at the deadline
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_cleanup() override {
    cancel_timer(timer_);
    cancel_timer(health_timer_);
    provision_pub_.reset();
    pose_sub_.reset();
    path_sub_.reset();
    goal_sub_.reset();
    return node::CallbackResult::kSuccess;
  }

 private:
  // Lock-step: each pose whose paths are in, in order, answered with a provision stamped with it.
  void answer_pending() {
    pending_.drain([this](const v1::PoseWithCovariance& m) { return path_stream_.complete(m.header().stamp_ns()); },
                   [this](const v1::PoseWithCovariance& m) {
                     const std::int64_t t = m.header().stamp_ns();
                     path_stream_.take_until(t, [this](const v1::Path& path) {
                       try {
                         on_path(path);
                       } catch (const std::exception& e) {
                         log().warn("path at {} ns: {}", path.header().stamp_ns(), e.what());
                       }
                     });
                     on_pose(m, true);
                     tick(t);
                   },
                   std::chrono::steady_clock::now(), lockstep_timeout_);
    if (const auto n = pending_.timeouts_to_report())
      log().warn("lock-step: a pose waited {:.0f} ms for the paths ({} so far); answered with what there was",
                 std::chrono::duration<double, std::milli>(lockstep_timeout_).count(), *n);
  }

  // Checks `m`; takes it as the pose only with `apply`.
  void on_pose(const v1::PoseWithCovariance& m, bool apply) {
    if (m.header().frame_id() != frame_) {
      throw std::invalid_argument("pose in frame '" + m.header().frame_id() + "', expected '" + frame_ + "'");
    }
    const auto& q = m.pose().orientation();
    const double x = m.pose().position().x(), y = m.pose().position().y(), yaw = yaw_of(q);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw)) throw std::invalid_argument("pose not finite");
    if (!apply) return;
    inputs_.pose = {x, y, yaw};
    inputs_.pose_time = static_cast<double>(m.header().stamp_ns()) * 1e-9;
  }

  void on_goal(const v1::Goal& m) {
    if (!std::isfinite(m.position_tolerance()) || m.position_tolerance() < 0) {
      throw std::invalid_argument("goal position_tolerance " + std::to_string(m.position_tolerance()));
    }
    const Eigen::Vector2d at(m.target().position().x(), m.target().position().y());
    if (!at.allFinite()) throw std::invalid_argument("goal position not finite");
    goal_tolerance_ = m.position_tolerance();
    goal_ = at;
    goal_seq_ = m.header().seq();
  }

  void on_path(const v1::Path& m) {
    // In lock-step the planner repeats its path with every pose: the same one again is no news.
    if (lockstep() && have_path_ && m.status() == last_path_.status() && m.goal_seq() == last_path_.goal_seq() &&
        m.cost() == last_path_.cost() && same_waypoints(m, last_path_))
      return;
    last_path_ = m;
    have_path_ = true;
    if (m.status() != v1::PLANNER_STATUS_EXACT_SOLUTION || m.poses_size() == 0) {
      clear_path(state_);
      log().info("planner: {} (no path): standing", v1::PlannerStatus_Name(m.status()));
      return;
    }
    if (m.header().frame_id() != frame_) {
      throw std::invalid_argument("path in frame '" + m.header().frame_id() + "', expected '" + frame_ + "'");
    }
    std::vector<Eigen::Vector2d> waypoints;
    waypoints.reserve(static_cast<std::size_t>(m.poses_size()));
    for (const auto& pose : m.poses()) {
      const Eigen::Vector2d w(pose.position().x(), pose.position().y());
      if (!w.allFinite()) throw std::invalid_argument("path waypoint not finite");
      waypoints.push_back(w);
    }
    // The path of the goal we have: ends at the goal itself, as in the in-process episode.
    const bool ours = goal_seq_ && *goal_seq_ == m.goal_seq();
    set_path(state_, waypoints, ours ? goal_tolerance_ : 0.0, ours ? std::optional<Eigen::Vector2d>(goal_) : std::nullopt);
    log().info("path {} ({}): {} waypoints, cost {:.2f}", state_.paths, m.replanned() ? "replanned" : "new",
               waypoints.size(), m.cost());
  }

  static bool same_waypoints(const v1::Path& a, const v1::Path& b) {
    if (a.poses_size() != b.poses_size()) return false;
    for (int i = 0; i < a.poses_size(); ++i) {
      const auto &p = a.poses(i).position(), &q = b.poses(i).position();
      if (p.x() != q.x() || p.y() != q.y() || p.z() != q.z()) return false;
    }
    return true;
  }

  // One provision: at the pose's stamp in lock-step (stamp_ns), else now.
  void tick(std::optional<std::int64_t> stamp_ns = std::nullopt) {
    if (state() != node::State::kActive) return;
    if (lockstep() && !stamp_ns) return;  // lock-step: provisions answer poses
    inputs_.time = stamp_ns ? static_cast<double>(*stamp_ns) * 1e-9 : seconds_of(now());
    last_ = step_path_follower(follower_params_, state_, inputs_);
    if (last_.status != last_status_) {
      log().info("{} -> {} ({:.2f} m to go, {:.2f} m off the path)", to_string(last_status_), to_string(last_.status),
                 last_.distance_to_go, last_.cross_track);
      last_status_ = last_.status;
    }
    publish(last_.provision, stamp_ns);
  }

  void publish(const Provision& p, std::optional<std::int64_t> stamp_ns = std::nullopt) {
    if (!provision_pub_) return;
    msg_.mutable_header()->set_frame_id("base_link");
    msg_.set_sagittal_speed(p.stand ? 0.0 : p.sagittal_speed);
    msg_.set_coronal_speed(p.stand ? 0.0 : p.coronal_speed);
    msg_.set_turning_rate(p.stand ? 0.0 : p.turning_rate);
    msg_.set_speed_stimulus(p.stand ? 0.0 : p.speed_stimulus);
    msg_.set_gait_hint(p.stand ? v1::GAIT_HINT_STAND : v1::GAIT_HINT_UNSPECIFIED);
    if (stamp_ns) {
      msg_.mutable_header()->set_stamp_ns(*stamp_ns);
      provision_pub_->publish(msg_, ipc::Stamp::kKeep);
    } else {
      provision_pub_->publish(msg_);
    }
  }

  void update_health() {
    v1::HealthLevel level = v1::HEALTH_LEVEL_OK;
    if (last_.status == FollowStatus::kPoseStale || last_.status == FollowStatus::kOffPath) level = v1::HEALTH_LEVEL_WARN;
    set_health(level, fmt::format("{}: {:.2f} m to go, {:.2f} m off the path, heading error {:.1f} deg, "
                                  "{:.3f} m/s, {:.3f} rad/s, S_STIM {:.2f}; {} paths",
                                  to_string(last_.status), last_.distance_to_go, last_.cross_track,
                                  last_.heading_error * 180.0 / std::numbers::pi, last_.provision.sagittal_speed,
                                  last_.provision.turning_rate, last_.provision.speed_stimulus, state_.paths));
  }

  PathFollowerParams follower_params_;
  PathFollowerState state_;
  PathFollowerInputs inputs_;
  PathFollowerOutputs last_;
  FollowStatus last_status_ = FollowStatus::kNoPath;
  std::string frame_ = "map";
  double goal_tolerance_ = 0;
  Eigen::Vector2d goal_ = Eigen::Vector2d::Zero();  // map frame, of goal_seq_
  std::optional<std::uint64_t> goal_seq_;
  v1::WalkingProvision msg_;
  node::TimerId timer_{}, health_timer_{};
  std::unique_ptr<Publisher<v1::WalkingProvision>> provision_pub_;
  std::unique_ptr<ipc::Subscriber<v1::PoseWithCovariance>> pose_sub_;
  std::unique_ptr<ipc::Subscriber<v1::Path>> path_sub_;
  std::unique_ptr<ipc::Subscriber<v1::Goal>> goal_sub_;
  node::StampedStream<v1::Path> path_stream_;
  node::PendingTriggers<v1::PoseWithCovariance> pending_;
  std::chrono::steady_clock::duration lockstep_timeout_{};
  v1::Path last_path_;  // the last path taken (lock-step: repeats of it are skipped)
  bool have_path_ = false;
};

}  // namespace felis::behavior

int main(int argc, char** argv) {
  return felis::node::run_node<felis::behavior::BehaviorService>(
      argc, argv, "behavior",
      "Path following (Th. 4.2.5, 5.2): /meso/localization/pose and /macro/planner/path in, "
      "/meso/behavior/walking_provision out (STAND without a path, on arrival, off the path, with a stale pose)");
}
