#include "felis/behavior/path_follower.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace felis::behavior {

namespace {

double wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// Closest point of segment [a, b] to p: parameter in [0, 1] and squared distance.
std::pair<double, double> project(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return {u, (a + u * d - p).squaredNorm()};
}

Eigen::Vector2d point_at(const PathFollowerState& s, double arc) {
  if (arc >= s.arc.back()) return s.path.back();
  const auto it = std::upper_bound(s.arc.begin(), s.arc.end(), arc);
  const std::size_t i = static_cast<std::size_t>(it - s.arc.begin());  // arc[i-1] <= arc < arc[i]
  const double len = s.arc[i] - s.arc[i - 1];
  const double u = len > 0 ? (arc - s.arc[i - 1]) / len : 0.0;
  return s.path[i - 1] + u * (s.path[i] - s.path[i - 1]);
}

}  // namespace

void validate(const PathFollowerParams& p) {
  const auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) {
      throw std::invalid_argument(std::string("path follower: ") + name + ": " + std::to_string(v) + " (expected > 0)");
    }
  };
  positive(p.cruise_speed, "cruise_speed");
  positive(p.min_speed, "min_speed");
  positive(p.lookahead, "lookahead");
  positive(p.heading_gain, "heading_gain");
  positive(p.max_turning_rate, "max_turning_rate");
  positive(p.slow_down_angle, "slow_down_angle");
  positive(p.max_cross_track, "max_cross_track");
  positive(p.pose_timeout, "pose_timeout");
  positive(p.arrival_tolerance, "arrival_tolerance");
  if (!(std::isfinite(p.start_delay) && p.start_delay >= 0)) {
    throw std::invalid_argument("path follower: start_delay: " + std::to_string(p.start_delay) + " (expected >= 0)");
  }
  if (p.min_speed > p.cruise_speed) {
    throw std::invalid_argument("path follower: min_speed " + std::to_string(p.min_speed) + " above cruise_speed " +
                                std::to_string(p.cruise_speed));
  }
  validate(p.references);
}

std::string_view to_string(FollowStatus s) {
  switch (s) {
    case FollowStatus::kStarting: return "starting";
    case FollowStatus::kNoPath: return "no_path";
    case FollowStatus::kFollowing: return "following";
    case FollowStatus::kArrived: return "arrived";
    case FollowStatus::kOffPath: return "off_path";
    case FollowStatus::kPoseStale: return "pose_stale";
  }
  return "unknown";
}

void set_path(PathFollowerState& s, const std::vector<Eigen::Vector2d>& waypoints, double goal_tolerance,
              const std::optional<Eigen::Vector2d>& goal) {
  s.path = waypoints;
  if (goal && !waypoints.empty() && (waypoints.back() - *goal).norm() > 1e-6) s.path.push_back(*goal);
  s.arc.assign(s.path.size(), 0.0);
  for (std::size_t i = 1; i < s.path.size(); ++i) s.arc[i] = s.arc[i - 1] + (s.path[i] - s.path[i - 1]).norm();
  s.goal_tolerance = std::max(goal_tolerance, 0.0);
  s.segment = 0;
  s.arrived = false;
  ++s.paths;
}

void clear_path(PathFollowerState& s) { set_path(s, {}); }

PathFollowerOutputs step_path_follower(const PathFollowerParams& p, PathFollowerState& s,
                                       const PathFollowerInputs& in) {
  PathFollowerOutputs out;
  if (!s.start_time) s.start_time = in.time;
  if (in.time - *s.start_time < p.start_delay) {
    out.status = FollowStatus::kStarting;
    return out;
  }
  if (s.path.empty()) return out;
  if (in.pose_time < 0 || in.time - in.pose_time > p.pose_timeout) {
    out.status = FollowStatus::kPoseStale;
    return out;
  }
  const Eigen::Vector2d robot(in.pose.x, in.pose.y);
  const double tolerance = s.goal_tolerance > 0 ? std::min(s.goal_tolerance, p.arrival_tolerance) : p.arrival_tolerance;
  // Arrived, the robot stands until the pose estimate puts it outside the goal's tolerance (a
  // correction of the localization after arrival): then it walks the path's end again.
  const double resume = s.goal_tolerance > 0 ? std::max(s.goal_tolerance, tolerance) : 2 * tolerance;
  const double to_end = (robot - s.path.back()).norm();
  if (s.arrived && to_end > resume) s.arrived = false;
  if (s.arrived || to_end <= tolerance) {
    s.arrived = true;
    out.status = FollowStatus::kArrived;
    return out;
  }
  // Projection onto the path from the current segment on (progress never goes back, so a path
  // that passes near itself is followed in order).
  double best_d2 = (robot - s.path.front()).squaredNorm(), best_arc = 0;
  std::size_t best_segment = s.segment;
  for (std::size_t i = s.segment; i + 1 < s.path.size(); ++i) {
    const auto [u, d2] = project(s.path[i], s.path[i + 1], robot);
    if (i == s.segment || d2 < best_d2) {
      best_d2 = d2;
      best_arc = s.arc[i] + u * (s.arc[i + 1] - s.arc[i]);
      best_segment = i;
    }
  }
  s.segment = best_segment;
  out.cross_track = std::sqrt(best_d2);
  out.distance_to_go = s.arc.back() - best_arc + (s.path.size() == 1 ? out.cross_track : 0.0);
  if (out.cross_track > p.max_cross_track) {
    out.status = FollowStatus::kOffPath;
    return out;
  }
  const Eigen::Vector2d target = point_at(s, best_arc + p.lookahead);
  const Eigen::Vector2d to_target = target - robot;
  out.heading_error = to_target.squaredNorm() > 0 ? wrap(std::atan2(to_target.y(), to_target.x()) - in.pose.yaw) : 0.0;

  double speed = p.cruise_speed;
  const double excess = std::abs(out.heading_error) - p.slow_down_angle;
  if (excess > 0) speed -= (p.cruise_speed - p.min_speed) * std::min(excess / p.slow_down_angle, 1.0);
  // Slow down for the last lookahead, so the robot does not overshoot the goal.
  const double remaining = (s.path.back() - robot).norm();
  if (remaining < p.lookahead) speed = std::max(p.min_speed, speed * remaining / p.lookahead);

  out.status = FollowStatus::kFollowing;
  out.provision.stand = false;
  out.provision.sagittal_speed = speed;
  out.provision.speed_stimulus = stimulus_for_speed(p.references, speed);
  out.provision.turning_rate = std::clamp(p.heading_gain * out.heading_error, -p.max_turning_rate, p.max_turning_rate);
  return out;
}

}  // namespace felis::behavior
