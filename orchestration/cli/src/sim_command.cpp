// felis sim run: one scenario in-process (no DDS) with a built-in motion, scored against its
// success criteria, with the gait tool's labels. The CLI may join a controller with the plant
// (SPEC §1); the full stack runs the same scenario through the sim service instead (felis launch).
// `--motion locomotion` is the locomotion core (services/micro/locomotion) fed as its service is:
// encoders, the foot board, the IMU's tilt, and the nociceptor of a leg from its injury event on.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "felis/behavior/config.h"
#include "felis/gait/gait_analysis.h"
#include "felis/locomotion/config.h"
#include "felis/locomotion/controller.h"
#include "felis/sim/messages.h"
#include "felis/sim/runner.h"
#include "felis/sim/scripted_motion.h"
#include "felis/tools/navigation_episode.h"
#include "felis/tools/scenario_walk.h"

namespace felis::cli {
namespace {

void add_field(v1::Annotation& a, const char* key, double value) {
  auto* kv = a.add_fields();
  kv->set_key(key);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", value);
  kv->set_value(buf);
}

// Gait labels per segment of equally labelled strides (the gait tool over ground-truth foot forces).
std::vector<v1::Annotation> gait_annotations(const gait::GaitAnalysis& a, const sim::WalkingProvision* provision) {
  std::vector<v1::Annotation> out;
  for (const auto& seg : a.segments) {
    v1::Annotation& an = out.emplace_back();
    an.mutable_header()->set_stamp_ns(sim::to_ns(seg.t0));
    an.set_end_ns(sim::to_ns(seg.t1));
    an.set_source("felis sim run: gait analysis");
    an.set_kind("gait");
    an.set_label(gait::to_string(seg.label));
    add_field(an, "strides", static_cast<double>(seg.strides));
    if (provision) {
      add_field(an, "speed_stimulus_from", provision->speed_stimulus_at(seg.t0));
      add_field(an, "speed_stimulus_to", provision->speed_stimulus_at(seg.t1));
    }
    add_field(an, "lateral_phase", seg.lateral_phase);
    add_field(an, "duty_factor", seg.duty_mean);
    add_field(an, "speed_m_s", seg.speed);
  }
  return out;
}

}  // namespace

int sim_run(const SimRunOptions& o) {
  using Clock = std::chrono::steady_clock;
  sim::Scenario scenario;
  try {
    scenario = sim::load_scenario(o.scenario);
  } catch (const sim::ScenarioError& e) {
    std::cerr << "felis sim run: " << e.what() << "\n";
    return kExitUsage;
  }
  if (o.seed) sim::reseed(scenario, *o.seed);
  if (o.duration_s) scenario.duration = *o.duration_s;
  const robot::RobotDescription robot = robot::load_default_robot_description();
  sim::RunnerParams params;
  params.tof_rate = o.tof ? 15.0 : 0.0;
  params.lrf = o.lrf;
  sim::Runner run(robot, scenario, params);
  std::vector<sim::JointCommand> commands = sim::posture_commands(robot);
  const sim::TrotParams trot;
  auto frame = o.tof ? std::make_unique<ipc::PointCloudFrame>() : nullptr;
  std::vector<v1::SystemEvent> events;
  std::optional<tools::ScenarioDriver> locomotion;
  sim::WalkingProvision provision = scenario.walking_provision.value_or(sim::WalkingProvision{});
  if (o.speed_stimulus) provision = sim::WalkingProvision{*o.speed_stimulus, 0.0, *o.speed_stimulus, provision.direction,
                                                                  provision.turning_rate};
  std::optional<tools::NavigationDriver> navigation;
  tools::ScenarioDriver* controller = nullptr;  // the locomotion core, whoever drives it
  try {
    auto locomotion_params = o.locomotion_params.empty() ? locomotion::LocomotionParams{}
                                                         : locomotion::load_locomotion_params(o.locomotion_params);
    // A path needs a turn that turns: config/steering.yaml's, unless a parameter file says otherwise.
    if (o.motion == "navigate" && o.locomotion_params.empty()) locomotion_params.turn_antisymmetric = true;
    if (o.motion == "locomotion") controller = &locomotion.emplace(robot, locomotion_params);
    if (o.motion == "navigate") {
      tools::NavigationParams nav;
      if (!o.behavior_params.empty()) nav.follower = behavior::load_path_follower_params(o.behavior_params);
      if (o.pose == "odometry") nav.pose = tools::NavigationPose::kLegOdometry;
      navigation.emplace(robot, scenario, locomotion_params, nav);
      controller = &navigation->locomotion();
      if (!o.json) {
        const auto& r = navigation->report();
        std::cerr << "  planned " << r.planned_length << " m in " << r.path.size() << " waypoints ("
                  << r.failed_plans << " failed):";
        for (const auto& w : r.path) std::cerr << " (" << w.x() << ", " << w.y() << ")";
        std::cerr << "\n";
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "felis sim run: " << e.what() << "\n";
    return kExitUsage;
  }
  gait::GaitRecording gait_samples;
  gait_samples.reserve(static_cast<std::size_t>(scenario.duration / scenario.control_period) + 1);
  const auto start = Clock::now();
  auto last_progress = start;
  while (!run.finished()) {
    if (o.motion == "trot") sim::trot_targets(robot, trot, run.time(), commands);
    if (navigation) navigation->command(run, commands);
    if (locomotion)
      locomotion->command(run.measurements(), provision.speed_stimulus_at(run.time()), provision.direction, commands,
                          provision.turning_rate);
    run.set_commands(commands);
    run.step();
    const auto& m = run.measurements();
    for (const auto& e : m.events) {
      sim::fill_event(e, events.emplace_back());
      if (controller && e.kind == "leg_injured") {
        for (const auto& [k, v] : e.fields)
          if (k == "leg") controller->injure(v);
      }
      if (!o.json) std::cerr << "  " << std::fixed << e.t << " s  " << (e.warning ? "warning: " : "") << e.text << "\n";
    }
    gait_samples.push_back(tools::gait_sample(run.truth()));
    if (m.tof_due) run.render_tof(*frame, true);
    if (o.progress && Clock::now() - last_progress > std::chrono::seconds(2)) {
      last_progress = Clock::now();
      const double wall = std::chrono::duration<double>(last_progress - start).count();
      std::fprintf(stderr, "  %.1f / %.1f s simulated (%.1fx real time)", run.time(), scenario.duration,
                   run.time() / wall);
      if (navigation) {
        const auto& b = run.truth().base.position;
        const auto& p = navigation->provision();
        std::fprintf(stderr, ", at (%.2f, %.2f), %s, %.3f m/s, %.3f rad/s", b.x(), b.y(),
                     std::string(behavior::to_string(navigation->report().status)).c_str(), p.sagittal_speed,
                     p.turning_rate);
      }
      std::fputc('\n', stderr);
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const gait::GaitAnalysis gait_analysis = gait::analyze_gait(gait_samples);
  v1::ScenarioResult result = sim::make_result(run, events, gait_annotations(gait_analysis, locomotion ? &provision : nullptr), wall);
  for (std::size_t i = 0; i < gait::kLegs; ++i) {
    auto* kv = result.add_metrics();
    kv->set_key(std::string("duty_factor_") + robot.legs()[i].name);
    kv->set_value(std::to_string(gait_analysis.duty_factor[i]));
  }
  if (navigation) {
    const auto& r = navigation->report();
    const auto metric = [&result](const char* key, const std::string& value) {
      auto* kv = result.add_metrics();
      kv->set_key(key);
      kv->set_value(value);
    };
    metric("plans", std::to_string(r.plans));
    metric("failed_plans", std::to_string(r.failed_plans));
    metric("obstacle_reports", std::to_string(r.obstacle_reports));
    metric("planned_length_m", std::to_string(r.planned_length));
    metric("follow_status", std::string(behavior::to_string(r.status)));
    metric("arrived_at_s", std::to_string(r.arrived_at));
    if (o.pose == "odometry") {
      metric("pose_error_m", std::to_string(r.pose_error));
      metric("max_pose_error_m", std::to_string(r.max_pose_error));
    }
  }
  auto* strides = result.add_metrics();
  strides->set_key("strides");
  strides->set_value(std::to_string(gait_analysis.strides.size()));
  if (o.json) {
    std::cout << sim::to_json(result) << "\n";
  } else {
    std::cout << "scenario " << result.scenario() << " (seed " << result.seed() << ", motion " << o.motion << "): "
              << (result.success() ? "SUCCESS" : "FAILURE") << "\n";
    for (const auto& c : result.criteria()) {
      std::cout << "  " << (c.passed() ? "pass" : "FAIL") << "  " << c.name() << ": " << c.value() << " " << c.unit()
                << " (threshold " << c.threshold() << "; " << c.text() << ")\n";
    }
    for (const auto& kv : result.metrics()) std::cout << "  " << kv.key() << " = " << kv.value() << "\n";
    for (const auto& a : result.annotations()) {
      std::cout << "  " << a.kind() << " " << a.label() << " from " << a.header().stamp_ns() * 1e-9 << " to "
                << a.end_ns() * 1e-9 << " s";
      for (const auto& kv : a.fields()) std::cout << ", " << kv.key() << " " << kv.value();
      std::cout << "\n";
    }
  }
  return result.success() ? kExitOk : kExitFailure;
}

}  // namespace felis::cli
