// The perception cores (DD-GNG, segmentation, affordance, rungs; Alg. 7, 14-15) on the simulated
// quad ToF head of the robot standing in the scenes of Th. 3.3.6 (sudden cuboids in the path) and
// Th. 5.4.5 (the ladder): what the attention service computes, in-process, frame by frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "felis/attention/perception.h"
#include "felis/attention/rungs.h"
#include "felis/ipc/frames.h"
#include "felis/sim/runner.h"
#include "felis/sim/scripted_motion.h"
#include "felis/sim/worlds.h"
#include "felis/tools/scenario_walk.h"

#include <yaml-cpp/yaml.h>

using namespace felis;

namespace {

const robot::RobotDescription& cat() {
  static const robot::RobotDescription r = robot::load_default_robot_description();
  return r;
}

// The robot standing still in `scenario`, its neck held at `neck` rad, the perception cores fed
// every ToF frame in base_link as the attention service gets it from the ToF service. With a
// `walk_stimulus`, the locomotion core walks it straight ahead at that S_STIM instead, and its
// neck follows the attention's neck law (Th. 3.3.1) as the attention service commands it.
class SceneRun {
 public:
  SceneRun(const std::string& scenario_yaml, double neck, std::optional<double> walk_stimulus = std::nullopt)
      : run_(cat(), sim::parse_scenario(scenario_yaml, "sim_scene_test.yaml")),
        commands_(sim::posture_commands(cat(), "stand")),
        frame_(std::make_unique<ipc::PointCloudFrame>()) {
    neck_joint_ = cat().joint_index("neck_pitch");
    commands_[neck_joint_].position = neck;
    Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
    for (int s = 0; s < 4; ++s) viewpoint += run_.tof_in_base(s).translation() / 4.0;
    params_.segmentation.viewpoint = params_.affordance.viewpoint = viewpoint.cast<float>();
    // The shipped stack's settings of the service (orchestration/stacks/sim/attention.yaml).
    const YAML::Node config = YAML::LoadFile(FELIS_ATTENTION_CONFIG);
    params_.gng.lambda = config["gng"]["lambda"].as<int>();
    for (int a = 0; a < 3; ++a) {
      params_.gng.roi_min[a] = config["gng"]["roi_min"][a].as<float>();
      params_.gng.roi_max[a] = config["gng"]["roi_max"][a].as<float>();
    }
    params_.validate();
    state_ = std::make_unique<attention::PerceptionState>(params_);
    rungs_ = std::make_unique<attention::RungState>(params_.gng, rung_params_);
    if (walk_stimulus) {
      locomotion::LocomotionParams walk;
      walk.turn_antisymmetric = true;  // the stacks' locomotion.yaml
      walker_ = std::make_unique<tools::ScenarioDriver>(cat(), walk);
      stimulus_ = *walk_stimulus;
    }
  }

  // Advances to the next ToF frame and runs the cores on it; false at the end of the scenario.
  bool next_frame() {
    while (!run_.finished()) {
      if (walker_) {
        walker_->command(run_.measurements(), stimulus_, 0.0, commands_);
        commands_[neck_joint_].position = state_->affordance.neck_target;
      }
      run_.set_commands(commands_);
      run_.step();
      if (!run_.measurements().tof_due) continue;
      run_.render_tof(*frame_, false);
      const auto stamp = static_cast<std::int64_t>(std::llround(run_.time() * 1e9));
      const float neck = static_cast<float>(run_.measurements().joints[neck_joint_].position);
      attention::AffordanceInput in{stamp, neck, last_ < 0 ? 0.0f : static_cast<float>(run_.time() - last_)};
      last_ = run_.time();
      attention::perception_step(params_, *state_, {frame_->points, frame_->point_count()}, in);
      attention::rung_step(rung_params_, state_->gng, state_->affordance, *rungs_, &state_->segmentation);
      return true;
    }
    return false;
  }

  double time() const { return run_.time(); }
  bool fallen() const { return run_.fallen(); }
  // A world point in the base_link frame the cloud is in.
  Eigen::Vector3f in_base(const Eigen::Vector3d& world) const {
    const auto& b = run_.truth().base;
    return (b.orientation.conjugate() * (world - b.position)).cast<float>();
  }
  const sim::World& world() const { return run_.world(); }
  const attention::PerceptionState& perception() const { return *state_; }
  const attention::RungState& rungs() const { return *rungs_; }
  const attention::RungParams& rung_params() const { return rung_params_; }

 private:
  sim::Runner run_;
  std::vector<sim::JointCommand> commands_;
  std::unique_ptr<ipc::PointCloudFrame> frame_;
  std::size_t neck_joint_ = 0;
  attention::PerceptionParams params_;
  attention::RungParams rung_params_;
  std::unique_ptr<attention::PerceptionState> state_;
  std::unique_ptr<attention::RungState> rungs_;
  std::unique_ptr<tools::ScenarioDriver> walker_;
  double stimulus_ = 0;
  double last_ = -1;
};

std::string obstacle_scenario(const std::string& cuboid, double x, double appears) {
  return "seed: 3\nduration: " + std::to_string(appears + 2.5) + "\nworld: {kind: flat}\nevents:\n  - {at: " + std::to_string(appears) +
         ", kind: obstacle_appears, box: " + cuboid + ", pose: {x: " + std::to_string(x) + ", y: 0.0, yaw_deg: 90}}\n";
}

const attention::TrackedObstacle* nearest_track(const attention::AffordanceState& a, const Eigen::Vector3f& p) {
  const attention::TrackedObstacle* best = nullptr;
  for (const auto& o : a.obstacles)
    if (o.seen && (!best || (o.position - p).norm() < (best->position - p).norm())) best = &o;
  return best;
}

}  // namespace

// Th. 3.3.6: each of the five cuboids dropped 1.1 m or 1.5 m ahead of the standing robot is
// reported as an obstacle in its pathway within 10 ToF frames of its appearance, its centre
// within 3 cm; at 1.1 m the track is still within 3 cm ten frames after it appeared.
TEST(AttentionSimScene, EachSuddenCuboidInThePathIsReportedWithin10FramesWithin3cm) {
  for (const double distance : {1.1, 1.5})
  for (const auto& spec : sim::sudden_obstacle_catalogue()) {
    const std::string name(spec.name);
    SCOPED_TRACE(name + " at " + std::to_string(distance) + " m");
    const double appears = 3.0;  // 2 s after the graph has reached its node cap
    SceneRun scene(obstacle_scenario(name, distance, appears), 0.0);
    int frames_after = 0;
    std::optional<int> reported_at;
    while (scene.next_frame() && frames_after < 10) {
      if (scene.time() < appears) {
        EXPECT_EQ(nearest_track(scene.perception().affordance, Eigen::Vector3f(static_cast<float>(distance), 0, 0)), nullptr)
            << "obstacle reported before it appeared, t " << scene.time();
        continue;
      }
      ++frames_after;
      const auto& box = scene.world().boxes.back();
      const Eigen::Vector3f centre = scene.in_base(box.pose.translation());
      const auto* track = nearest_track(scene.perception().affordance, centre);
      if (track && (track->position - centre).norm() < 0.03f && !reported_at) reported_at = frames_after;
      if (frames_after < 10) continue;
      ASSERT_NE(track, nullptr) << "no obstacle track 10 frames after it appeared";
      const float error = (track->position - centre).norm();
      if (distance < 1.2) {
        EXPECT_LT(error, 0.03f);
      }
      // The cuboid lies across the path (yaw 90 deg): its length is along y of base_link.
      std::printf("%s at %.1f m: first within 3 cm in frame %d; frame 10: centre error %.3f m, size %.3f x %.3f x "
                  "%.3f m (true %.3f x %.3f x %.3f)\n",
                  name.c_str(), distance, reported_at.value_or(-1), error, track->size.x(), track->size.y(),
                  track->size.z(), box.size.y(), box.size.x(), box.size.z());
    }
    ASSERT_TRUE(reported_at) << "not reported within 3 cm in 10 frames";
  }
}

// Th. 5.4.3, 5.4.5: the robot standing 1.5 m before the ladder, its head turned up 0.3 rad to
// look at it, finds its four rungs within 2 cm of their axes; their age reaches "detected"
// (lambda_g2); nothing else is detected as a rung; each detected rung has a safe grasp zone
// between unsafe ends.
TEST(AttentionSimScene, LadderRungsAreFoundWithin2cmAndDetected) {
  const std::string ladder =
      "seed: 4\nduration: 6\nworld: {kind: ladder, distance: 1.5, rungs: 4, rung_spacing: 0.18, rung_length: 0.455, "
      "top_height: 0.71}\n";
  SceneRun scene(ladder, -0.3);
  int frames = 0;
  while (scene.next_frame()) ++frames;
  const auto& params = scene.rung_params();
  std::vector<bool> found(scene.world().rungs.size(), false);
  for (const attention::Rung& r : scene.rungs().rungs) {
    if (!r.detected) continue;
    bool matched = false;
    for (std::size_t k = 0; k < scene.world().rungs.size(); ++k) {
      const sim::Rung& truth = scene.world().rungs[k];
      const Eigen::Vector3f c = scene.in_base(truth.center);
      const Eigen::Vector3f axis = scene.in_base(truth.center + truth.axis) - c;
      // Distances of both ends from the true axis line.
      const auto off = [&](const Eigen::Vector3f& p) { return ((p - c) - (p - c).dot(axis) * axis).norm(); };
      if (off(r.start) < 0.02f && off(r.end) < 0.02f) {
        matched = found[k] = true;
        std::printf("%s: ends %.1f and %.1f mm off the axis, %.3f m long, age %.0f, %d inliers, %d outliers\n",
                    truth.name.c_str(), 1e3 * off(r.start), 1e3 * off(r.end), r.length(), r.age, r.inliers, r.outliers);
      }
    }
    EXPECT_TRUE(matched) << "detected rung " << r.id << " from (" << r.start.transpose() << ") to (" << r.end.transpose()
                         << ") is no rung of the ladder";
    EXPECT_TRUE(r.safe) << "rung " << r.id;
    // The safe zone lies on the axis, end_margin inside each end.
    EXPECT_NEAR((r.safe_start - r.start).norm(), params.end_margin, 1e-4f);
    EXPECT_NEAR((r.safe_end - r.end).norm(), params.end_margin, 1e-4f);
    EXPECT_NEAR((r.safe_end - r.safe_start).norm(), r.length() - 2 * params.end_margin, 1e-4f);
  }
  for (std::size_t k = 0; k < found.size(); ++k)
    EXPECT_TRUE(found[k]) << scene.world().rungs[k].name << " not detected in " << frames << " frames";
}

// The main job's rough ground (simulation/scenarios/default.yaml: 3 cm, 1.2 m wavelength) with
// nothing on it, seen standing from poses along its route: the ground's undulation is no obstacle.
TEST(AttentionSimScene, RoughGroundAloneIsReportedAsNoObstacle) {
  struct Pose { double x, y, yaw_deg; };
  int spurious = 0, frames = 0;
  for (const std::uint32_t seed : {42u, 101u})
  for (const Pose& at : {Pose{0, 0, 0}, Pose{1.0, -0.5, -30}, Pose{2.0, -1.5, 0}, Pose{3.5, -1.8, 10}, Pose{5.0, -1.5, 30}}) {
    const std::string yaml = "seed: " + std::to_string(seed) +
                             "\nduration: 5\nworld: {kind: rough, amplitude: 0.03, size: 16, center_x: 5, wavelength: 1.2, "
                             "flat_radius: 0.6}\nstart: {x: " + std::to_string(at.x) + ", y: " + std::to_string(at.y) +
                             ", yaw_deg: " + std::to_string(at.yaw_deg) + "}\n";
    SceneRun scene(yaml, 0.0);
    std::vector<std::uint32_t> ids;
    while (scene.next_frame()) {
      ++frames;
      for (const auto& o : scene.perception().affordance.obstacles) {
        if (!o.seen || std::find(ids.begin(), ids.end(), o.id) != ids.end()) continue;
        ids.push_back(o.id);
        std::printf("seed %u at (%.1f, %.1f, %.0f): t %.2f track %u at (%.2f, %.2f, %.2f) size %.2f x %.2f x %.2f height %.3f\n",
                    seed, at.x, at.y, at.yaw_deg, scene.time(), o.id, o.position.x(), o.position.y(), o.position.z(),
                    o.size.x(), o.size.y(), o.size.z(), o.height);
      }
    }
    spurious += static_cast<int>(ids.size());
  }
  std::printf("%d obstacle tracks on bare rough ground in %d frames\n", spurious, frames);
  EXPECT_EQ(spurious, 0);
}

// The same ground walked over at S_STIM 1 (the main job's cruise) for 20 s, the head bobbing with
// the gait and the neck following the attention: no obstacle once the graph has grown (2 s, as
// above; while it grows from nothing, 2 tracks in the three walks were measured).
TEST(AttentionSimScene, RoughGroundWalkedOverIsReportedAsNoObstacle) {
  int spurious = 0, growing = 0, frames = 0;
  for (const std::uint32_t seed : {42u, 101u, 102u}) {
    const std::string yaml = "seed: " + std::to_string(seed) +
                             "\nduration: 20\nworld: {kind: rough, amplitude: 0.03, size: 16, center_x: 5, wavelength: 1.2, "
                             "flat_radius: 0.6}\n";
    SceneRun scene(yaml, 0.0, 1.0);
    std::vector<std::uint32_t> ids;
    while (scene.next_frame() && !scene.fallen()) {
      ++frames;
      for (const auto& o : scene.perception().affordance.obstacles) {
        if (!o.seen || std::find(ids.begin(), ids.end(), o.id) != ids.end()) continue;
        ids.push_back(o.id);
        (scene.time() < 2.0 ? growing : spurious) += 1;
        std::printf("seed %u: t %.2f track %u at (%.2f, %.2f, %.2f) size %.2f x %.2f x %.2f height %.3f\n", seed,
                    scene.time(), o.id, o.position.x(), o.position.y(), o.position.z(), o.size.x(), o.size.y(),
                    o.size.z(), o.height);
      }
    }
    EXPECT_FALSE(scene.fallen()) << "seed " << seed;
  }
  std::printf("%d obstacle tracks on bare rough ground walked over in %d frames (%d more while the graph grew)\n",
              spurious, frames, growing);
  EXPECT_EQ(spurious, 0);
}
