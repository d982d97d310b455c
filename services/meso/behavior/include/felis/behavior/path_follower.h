// Path following (Th. 4.2.5: motion planning -> locomotion generator): the pose estimate and the
// planner's path in, a walking provision (Th. 5.2) out. Pure pursuit on the path's polyline: the
// robot steers towards the point `lookahead` ahead along the path, slows down while its heading
// is far off, stands when it arrives, when the path is lost (planner without a solution, the
// robot too far off the path) or when the pose is stale. It stands for `start_delay` after its
// first step before walking: the pose estimate learns the gyro's bias while the robot is still
// (localization's leg odometry).
//
//   const PathFollowerParams params;            // validate(params) at the boundary
//   PathFollowerState state;
//   set_path(state, waypoints, goal_tolerance, goal);  // on every (re)plan
//   PathFollowerInputs in{.time = t, .pose = {x, y, yaw}, .pose_time = t_pose};
//   const PathFollowerOutputs out = step_path_follower(params, state, in);
//   // out.provision.sagittal_speed, .turning_rate, .speed_stimulus; out.status
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "felis/behavior/walking_reference.h"

namespace felis::behavior {

struct PathFollowerParams {
  // m/s on a straight path: S_STIM 1 by the references, the speed schedule's slow knot that holds
  // on rough ground; below S_STIM 0.8 the walk's speed is not monotone in S_STIM (references).
  double cruise_speed = 0.115;
  double min_speed = 0.115;      // m/s, the slowest walk while steering (default: no slow-down)
  double lookahead = 0.6;        // m along the path ahead of the robot's projection
  double heading_gain = 0.5;     // rad/s per rad of heading error to the lookahead point
  double max_turning_rate = 0.2; // rad/s, tracked within 8 % at S_STIM 1 and 2 (README)
  // Above this heading error the speed falls linearly to min_speed at 2 x slow_down_angle.
  double slow_down_angle = 0.35; // rad
  double max_cross_track = 1.0;  // m off the path: the path is lost, stand
  double pose_timeout = 0.5;     // s: no pose for longer, stand
  double arrival_tolerance = 0.25;  // m to the last waypoint (the goal's tolerance when smaller)
  // s standing from the first step: the leg odometry calibrates its gyro meanwhile (1.77 s still
  // of 2 s on the plant; it needs gyro_calibration_time, 1 s).
  double start_delay = 2.0;
  WalkingReferences references = default_walking_references();
};

// Throws std::invalid_argument naming the offending field.
void validate(const PathFollowerParams& params);

enum class FollowStatus : std::uint8_t {
  kNoPath,     // nothing to follow (no path yet, or the planner found none): stand
  kFollowing,
  kArrived,    // within arrival tolerance of the path's end: stand
  kOffPath,    // farther than max_cross_track from the path: stand until a new path
  kPoseStale,  // no pose within pose_timeout: stand
  kStarting,   // within start_delay of the first step: stand
};
std::string_view to_string(FollowStatus status);

struct Provision {
  double sagittal_speed = 0;  // m/s, base_link +x
  double coronal_speed = 0;   // m/s, base_link +y (this follower does not step sideways)
  double turning_rate = 0;    // rad/s, +z
  double speed_stimulus = 0;  // S_STIM of the sagittal speed (references); 0: stand
  bool stand = true;
};

struct Pose2 {
  double x = 0, y = 0, yaw = 0;  // m, m, rad in the map frame
};

struct PathFollowerInputs {
  double time = 0;       // s
  Pose2 pose;
  double pose_time = -1; // s, stamp of `pose`; < 0: no pose yet
};

struct PathFollowerOutputs {
  Provision provision;
  FollowStatus status = FollowStatus::kNoPath;
  double cross_track = 0;     // m, distance from the path
  double heading_error = 0;   // rad, to the lookahead point (+: it lies to the left)
  double distance_to_go = 0;  // m along the path from the robot's projection to its end
};

struct PathFollowerState {
  std::vector<Eigen::Vector2d> path;  // waypoints, map frame
  std::vector<double> arc;            // arc length at each waypoint
  double goal_tolerance = 0;          // m; 0: arrival_tolerance alone
  std::size_t segment = 0;            // progress: the robot's projection lies on this segment or later
  bool arrived = false;
  std::uint64_t paths = 0;            // set_path calls
  std::optional<double> start_time;   // s, the first step's time
};

// A new path (start first); an empty one (no solution) stands the robot. Progress restarts.
// With `goal`, a path that ends elsewhere (a planner's path ends at the graph vertex nearest the
// goal, or short of it when an obstacle report blocks that vertex) is extended to end at the goal
// itself, so that arrival is judged against the goal.
void set_path(PathFollowerState& state, const std::vector<Eigen::Vector2d>& waypoints, double goal_tolerance = 0,
              const std::optional<Eigen::Vector2d>& goal = std::nullopt);
void clear_path(PathFollowerState& state);

PathFollowerOutputs step_path_follower(const PathFollowerParams& params, PathFollowerState& state,
                                       const PathFollowerInputs& inputs);

}  // namespace felis::behavior
