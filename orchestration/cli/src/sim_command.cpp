// felis sim run: one scenario in-process (no DDS) with a built-in motion, scored against its
// success criteria, with the gait tool's labels. The CLI may join a controller with the plant
// (SPEC §1); the full stack runs the same scenario through the sim service instead (felis launch).
// `--motion locomotion` is the locomotion core (services/micro/locomotion) fed as its service is:
// encoders, the foot board, the IMU's tilt, and the nociceptor of a leg from its injury event on.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "felis/gait/gait_analysis.h"
#include "felis/locomotion/config.h"
#include "felis/locomotion/controller.h"
#include "felis/sim/messages.h"
#include "felis/sim/runner.h"
#include "felis/sim/scripted_motion.h"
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
  if (o.seed) scenario.seed = *o.seed;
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
  if (o.speed_stimulus) provision = sim::WalkingProvision{*o.speed_stimulus, 0.0, *o.speed_stimulus, provision.direction};
  if (o.motion == "locomotion") {
    try {
      locomotion.emplace(robot, o.locomotion_params.empty() ? locomotion::LocomotionParams{}
                                                            : locomotion::load_locomotion_params(o.locomotion_params));
    } catch (const std::exception& e) {
      std::cerr << "felis sim run: " << e.what() << "\n";
      return kExitUsage;
    }
  }
  gait::GaitRecording gait_samples;
  gait_samples.reserve(static_cast<std::size_t>(scenario.duration / scenario.control_period) + 1);
  const auto start = Clock::now();
  auto last_progress = start;
  while (!run.finished()) {
    if (o.motion == "trot") sim::trot_targets(robot, trot, run.time(), commands);
    if (locomotion)
      locomotion->command(run.measurements(), provision.speed_stimulus_at(run.time()), provision.direction, commands);
    run.set_commands(commands);
    run.step();
    const auto& m = run.measurements();
    for (const auto& e : m.events) {
      sim::fill_event(e, events.emplace_back());
      if (locomotion && e.kind == "leg_injured") {
        for (const auto& [k, v] : e.fields)
          if (k == "leg") locomotion->injure(v);
      }
      if (!o.json) std::cerr << "  " << std::fixed << e.t << " s  " << e.text << "\n";
    }
    gait_samples.push_back(tools::gait_sample(run.truth()));
    if (m.tof_due) run.render_tof(*frame, true);
    if (o.progress && Clock::now() - last_progress > std::chrono::seconds(2)) {
      last_progress = Clock::now();
      const double wall = std::chrono::duration<double>(last_progress - start).count();
      std::fprintf(stderr, "  %.1f / %.1f s simulated (%.1fx real time)\n", run.time(), scenario.duration,
                   run.time() / wall);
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
