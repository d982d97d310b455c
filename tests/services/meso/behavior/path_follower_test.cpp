#include "felis/behavior/path_follower.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace {

using namespace felis::behavior;
using V = Eigen::Vector2d;

PathFollowerInputs at(double x, double y, double yaw, double t = 0) {
  PathFollowerInputs in;
  in.time = t;
  in.pose = {x, y, yaw};
  in.pose_time = t;
  return in;
}

// The defaults without the standing start, for the tests of following itself.
PathFollowerParams no_start_delay() {
  PathFollowerParams p;
  p.start_delay = 0;
  return p;
}

TEST(WalkingReferences, StimulusForSpeedInvertsSpeedAtStimulus) {
  const auto refs = default_walking_references();
  for (double s = refs.front().speed_stimulus; s <= refs.back().speed_stimulus; s += 0.1) {
    EXPECT_NEAR(stimulus_for_speed(refs, speed_at_stimulus(refs, s)), s, 1e-9) << s;
  }
  EXPECT_EQ(stimulus_for_speed(refs, 0.0), 0.0);
  EXPECT_EQ(stimulus_for_speed(refs, -1.0), 0.0);
  EXPECT_EQ(stimulus_for_speed(refs, 10.0), refs.back().speed_stimulus);  // held at the fastest
  EXPECT_NEAR(stimulus_for_speed(refs, refs.front().sagittal_speed / 2), refs.front().speed_stimulus / 2, 1e-12);
}

TEST(WalkingReferences, RejectsEmptyUnsortedAndNotIncreasing) {
  EXPECT_THROW(validate(WalkingReferences{}), std::invalid_argument);
  EXPECT_THROW(validate(WalkingReferences{{1.0, 0.1, 0.1}, {0.5, 0.2, 0.1}}), std::invalid_argument);
  EXPECT_THROW(validate(WalkingReferences{{0.5, 0.2, 0.1}, {1.0, 0.1, 0.1}}), std::invalid_argument);
  EXPECT_THROW(validate(WalkingReferences{{0.5, NAN, 0.1}}), std::invalid_argument);
  EXPECT_NO_THROW(validate(default_walking_references()));
}

TEST(PathFollower, RejectsBadParamsByName) {
  PathFollowerParams p;
  p.lookahead = 0;
  try {
    validate(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lookahead"), std::string::npos) << e.what();
  }
  p = {};
  p.min_speed = 2 * p.cruise_speed;
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_NO_THROW(validate(PathFollowerParams{}));
  p = {};
  p.start_delay = -1;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

TEST(PathFollower, StandsForTheStartDelayFromItsFirstStepThenWalks) {
  const PathFollowerParams p;  // start_delay 2 s
  PathFollowerState s;
  set_path(s, {V(0, 0), V(5, 0)});
  for (double t = 10.0; t < 12.0 - 1e-9; t += 0.05) {
    const auto out = step_path_follower(p, s, at(0, 0, 0, t));
    EXPECT_EQ(out.status, FollowStatus::kStarting) << t;
    EXPECT_TRUE(out.provision.stand);
  }
  const auto out = step_path_follower(p, s, at(0, 0, 0, 12.0));
  EXPECT_EQ(out.status, FollowStatus::kFollowing);
  EXPECT_FALSE(out.provision.stand);
  // A new path does not restart the delay.
  set_path(s, {V(0, 0), V(0, 5)});
  EXPECT_EQ(step_path_follower(p, s, at(0, 0, 0, 12.05)).status, FollowStatus::kFollowing);
}

TEST(PathFollower, StandsWithoutAPath) {
  PathFollowerState s;
  const auto out = step_path_follower(no_start_delay(), s, at(0, 0, 0));
  EXPECT_EQ(out.status, FollowStatus::kNoPath);
  EXPECT_TRUE(out.provision.stand);
  EXPECT_EQ(out.provision.speed_stimulus, 0.0);
}

TEST(PathFollower, WalksStraightAtCruiseSpeedOnAStraightPath) {
  const PathFollowerParams p = no_start_delay();
  PathFollowerState s;
  set_path(s, {V(0, 0), V(5, 0)});
  const auto out = step_path_follower(p, s, at(0.5, 0, 0));
  EXPECT_EQ(out.status, FollowStatus::kFollowing);
  EXPECT_FALSE(out.provision.stand);
  EXPECT_DOUBLE_EQ(out.provision.sagittal_speed, p.cruise_speed);
  EXPECT_NEAR(out.provision.turning_rate, 0, 1e-12);
  EXPECT_NEAR(out.provision.speed_stimulus, stimulus_for_speed(p.references, p.cruise_speed), 1e-12);
  EXPECT_NEAR(out.distance_to_go, 4.5, 1e-12);
}

TEST(PathFollower, TurnsTowardsThePathAndSlowsWhenHeadingIsFarOff) {
  PathFollowerParams p = no_start_delay();
  p.cruise_speed = 0.2;
  p.min_speed = 0.1;
  p.max_turning_rate = 0.3;
  PathFollowerState s;
  set_path(s, {V(0, 0), V(5, 0)});
  // Facing +y, the path runs along +x: turn right (negative), at the turning limit, slowly.
  const auto right = step_path_follower(p, s, at(0.5, 0.2, std::numbers::pi / 2));
  EXPECT_EQ(right.status, FollowStatus::kFollowing);
  EXPECT_LT(right.heading_error, -1.0);
  EXPECT_DOUBLE_EQ(right.provision.turning_rate, -p.max_turning_rate);
  EXPECT_DOUBLE_EQ(right.provision.sagittal_speed, p.min_speed);
  EXPECT_NEAR(right.cross_track, 0.2, 1e-12);
  // Slightly to the right of the path, facing along it: steer left, a little.
  const auto left = step_path_follower(p, s, at(0.5, -0.05, 0));
  EXPECT_GT(left.provision.turning_rate, 0);
  EXPECT_LT(left.provision.turning_rate, p.max_turning_rate);
  EXPECT_DOUBLE_EQ(left.provision.sagittal_speed, p.cruise_speed);
}

// Arrival within min(goal tolerance, arrival_tolerance 0.25 m); standing, it stays arrived while the
// pose estimate keeps it within the goal's tolerance, and walks the path's end again beyond it.
TEST(PathFollower, StandsOnArrivalAndResumesWhenTheEstimateLeavesTheGoalTolerance) {
  PathFollowerState s;
  set_path(s, {V(0, 0), V(2, 0)}, 0.3);
  EXPECT_EQ(step_path_follower(no_start_delay(), s, at(1.9, 0.05, 0)).status, FollowStatus::kArrived);
  const auto later = step_path_follower(no_start_delay(), s, at(1.72, 0, 0, 1.0));  // 0.28 m off: within 0.3 m
  EXPECT_EQ(later.status, FollowStatus::kArrived);
  EXPECT_TRUE(later.provision.stand);
  const auto corrected = step_path_follower(no_start_delay(), s, at(1.6, 0, 0, 2.0));  // 0.4 m off: walk again
  EXPECT_EQ(corrected.status, FollowStatus::kFollowing);
  EXPECT_FALSE(corrected.provision.stand);
  EXPECT_EQ(step_path_follower(no_start_delay(), s, at(1.8, 0, 0, 3.0)).status, FollowStatus::kArrived);
  set_path(s, {V(1.5, 0), V(3, 0)});  // a new goal: follows again
  EXPECT_EQ(step_path_follower(no_start_delay(), s, at(1.5, 0, 0, 4.0)).status, FollowStatus::kFollowing);
  PathFollowerState no_goal_tolerance;  // then it resumes beyond twice arrival_tolerance
  set_path(no_goal_tolerance, {V(0, 0), V(2, 0)});
  EXPECT_EQ(step_path_follower(no_start_delay(), no_goal_tolerance, at(1.8, 0, 0)).status, FollowStatus::kArrived);
  EXPECT_EQ(step_path_follower(no_start_delay(), no_goal_tolerance, at(1.55, 0, 0, 1.0)).status, FollowStatus::kArrived);
  EXPECT_EQ(step_path_follower(no_start_delay(), no_goal_tolerance, at(1.45, 0, 0, 2.0)).status, FollowStatus::kFollowing);
}

// A planner's path that ends 0.25 m short of the goal (its vertex blocked by an obstacle report,
// seeds 317 and 318 of the main job) is walked on to the goal: the robot at the path's end is not
// yet arrived; without the goal it is.
TEST(PathFollower, APathEndingShortOfTheGoalIsExtendedToTheGoalItself) {
  PathFollowerParams p = no_start_delay();
  p.arrival_tolerance = 0.15;
  PathFollowerState s;
  set_path(s, {V(0, 0), V(2.75, 0)}, 0.35, V(3.0, 0));
  ASSERT_EQ(s.path.size(), 3u);
  EXPECT_NEAR(s.arc.back(), 3.0, 1e-12);
  const auto short_of_it = step_path_follower(p, s, at(2.75, 0, 0));
  EXPECT_EQ(short_of_it.status, FollowStatus::kFollowing);
  EXPECT_NEAR(short_of_it.distance_to_go, 0.25, 1e-9);
  EXPECT_EQ(step_path_follower(p, s, at(2.9, 0, 0, 1.0)).status, FollowStatus::kArrived);
  PathFollowerState without;
  set_path(without, {V(0, 0), V(2.75, 0)}, 0.35);
  EXPECT_EQ(step_path_follower(p, without, at(2.75, 0, 0)).status, FollowStatus::kArrived);
  PathFollowerState at_goal;  // a path that ends at the goal is left as it is
  set_path(at_goal, {V(0, 0), V(3.0, 0)}, 0.35, V(3.0, 0));
  EXPECT_EQ(at_goal.path.size(), 2u);
}

TEST(PathFollower, StandsWhenOffThePathOrThePoseIsStale) {
  const PathFollowerParams p = no_start_delay();
  PathFollowerState s;
  set_path(s, {V(0, 0), V(5, 0)});
  const auto off = step_path_follower(p, s, at(2, p.max_cross_track + 0.1, 0));
  EXPECT_EQ(off.status, FollowStatus::kOffPath);
  EXPECT_TRUE(off.provision.stand);
  PathFollowerInputs stale = at(1, 0, 0, 10.0);
  stale.pose_time = 10.0 - p.pose_timeout - 0.01;
  EXPECT_EQ(step_path_follower(p, s, stale).status, FollowStatus::kPoseStale);
  PathFollowerInputs none = at(1, 0, 0, 10.0);
  none.pose_time = -1;
  EXPECT_EQ(step_path_follower(p, s, none).status, FollowStatus::kPoseStale);
  clear_path(s);
  EXPECT_EQ(step_path_follower(p, s, at(1, 0, 0)).status, FollowStatus::kNoPath);
}

TEST(PathFollower, ProgressNeverGoesBackOnAPathThatReturnsNearItself) {
  // A hairpin: out along y = 0, back along y = 0.3. Near the outbound leg's start, but with
  // progress on the return leg, the follower keeps following the return leg.
  PathFollowerParams p = no_start_delay();
  p.lookahead = 0.6;
  PathFollowerState s;
  set_path(s, {V(0, 0), V(3, 0), V(3, 0.3), V(0, 0.3)});
  step_path_follower(p, s, at(3, 0.25, std::numbers::pi));
  EXPECT_GE(s.segment, 1u);
  const auto out = step_path_follower(p, s, at(1.0, 0.2, std::numbers::pi));
  EXPECT_EQ(out.status, FollowStatus::kFollowing);
  EXPECT_NEAR(out.distance_to_go, 1.0, 1e-9);  // on the return leg, 1 m from its end
  EXPECT_NEAR(out.heading_error, std::atan2(0.1, -0.6) - std::numbers::pi, 1e-9);
}

// A unicycle that turns at 0.12 rad/s at most reaches the end of a path with two 90 deg corners,
// never more than 0.5 m off it.
TEST(PathFollower, BringsASlowTurningUnicycleToTheEndOfAnLShapedPath) {
  PathFollowerParams p = no_start_delay();
  p.cruise_speed = 0.095;
  p.min_speed = 0.045;  // slows down in the corners
  p.lookahead = 0.6;
  p.heading_gain = 0.5;
  p.max_turning_rate = 0.3;
  PathFollowerState s;
  set_path(s, {V(0, 0), V(3, 0), V(3, -2), V(6, -2)}, 0.3);
  double x = 0, y = 0, yaw = 0, t = 0, worst_cross = 0;
  const double dt = 0.05, turn_limit = 0.12;
  FollowStatus status = FollowStatus::kNoPath;
  while (t < 300) {
    const auto out = step_path_follower(p, s, at(x, y, yaw, t));
    status = out.status;
    if (status != FollowStatus::kFollowing) break;
    worst_cross = std::max(worst_cross, out.cross_track);
    const double w = std::clamp(out.provision.turning_rate, -turn_limit, turn_limit);
    x += out.provision.sagittal_speed * std::cos(yaw) * dt;
    y += out.provision.sagittal_speed * std::sin(yaw) * dt;
    yaw += w * dt;
    t += dt;
  }
  EXPECT_EQ(status, FollowStatus::kArrived) << to_string(status) << " at t " << t;
  EXPECT_LT(worst_cross, 0.5);
  EXPECT_LT(t, 1.6 * 8.0 / p.cruise_speed);  // 8 m of path
}

}  // namespace
