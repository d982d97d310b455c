// felis_locomotion_episode: one closed-loop episode of the locomotion core (Th. 3.2, 3.3.4,
// App. B) on the Simbody plant, in-process, lock-step at the 5 ms control period
// (tools/locomotion_episode). JSON lines on stdout: one progress line per simulated second, then
// the gait analysis of the whole episode.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "felis/gait/gait_analysis.h"
#include "felis/locomotion/config.h"
#include "felis/tools/locomotion_episode.h"

namespace loco = felis::locomotion;

namespace {

// With an injury: the gait before it and from 1 s after it (the transient) to the end, and
// whether it changed (felis::gait::gait_changed).
std::string injury_json(const felis::tools::EpisodeSpec& spec, const felis::tools::EpisodeResult& r) {
  if (!spec.injury) return "";
  const double t = spec.injury->time;
  const auto before = felis::gait::summarize(r.gait, 0.0, t);
  const auto after = felis::gait::summarize(r.gait, t + 1.0, r.time);
  return std::string(",\"injury\":{\"leg\":\"") + loco::kLegNames[spec.injury->leg] +
         "\",\"before\":" + felis::gait::to_json(before) + ",\"after\":" +
         felis::gait::to_json(after) + ",\"changed\":" +
         (felis::gait::gait_changed(before, after) ? "true" : "false") + "}";
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10, speed = loco::kTunedWalkStimulus, ramp = 0, settle = 0.5;
  std::string config, servo_reference, mode = "position", world = "flat";
  double amplitude = 0.02, report = 1.0, field_length = 10.0;
  std::uint64_t seed = 1;
  bool quiet = false;
  int trace_leg = -1;
  std::string injure, injury_mode = "weak";
  double injure_at = 1.0, injury_factor = 0.3;
  CLI::App app{"felis_locomotion_episode: the locomotion core driving the Simbody plant (JSON lines)"};
  app.add_option("--seconds", seconds, "Simulated seconds")->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  app.add_option("--speed", speed, "S_STIM (constant, or the start of --ramp)")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_option("--ramp", ramp, "S_STIM increase per second (Th. 3.2.3.1: 1/6 per s)")->capture_default_str();
  app.add_option("--settle", settle, "Seconds holding the stand posture before the controller starts")->capture_default_str();
  app.add_option("--config", config, "Locomotion parameter file (YAML)");
  app.add_option("--servo-reference", servo_reference, "Override: measured | posture");
  app.add_option("--mode", mode, "Servo mode for the muscle-driven joints: position | torque")->capture_default_str();
  app.add_option("--world", world, "flat | rough")->capture_default_str();
  app.add_option("--amplitude", amplitude, "Rough terrain: max |height| (m)")->capture_default_str();
  app.add_option("--seed", seed, "Rough terrain seed")->capture_default_str();
  app.add_option("--field-length", field_length, "Rough terrain: field length ahead of the start (m)")
      ->capture_default_str()->check(CLI::Range(1.0, 198.0));
  app.add_flag("--quiet", quiet, "Only the summary line");
  app.add_option("--trace", trace_leg, "Print every tick of this leg (0 lf, 1 rf, 2 lh, 3 rh)");
  app.add_option("--report", report, "Seconds between progress lines")->capture_default_str()->check(CLI::Range(0.005, 3600.0));
  app.add_option("--injure", injure, "Injure this leg (lf, rf, lh, rh): plant servos hurt, nociceptor N = 1 (Th. 3.2.3.2)")
      ->check(CLI::IsMember({"lf", "rf", "lh", "rh"}));
  app.add_option("--injure-at", injure_at, "Injury time (s after the controller start)")->capture_default_str();
  app.add_option("--injury-mode", injury_mode, "weak (torque limit x factor) | limp (torque off)")
      ->capture_default_str()
      ->check(CLI::IsMember({"weak", "limp"}));
  app.add_option("--injury-factor", injury_factor, "Torque limit factor of a weak leg")->capture_default_str()->check(CLI::Range(0.01, 0.99));
  CLI11_PARSE(app, argc, argv);

  try {
    felis::tools::EpisodeSpec spec;
    spec.params = config.empty() ? loco::LocomotionParams{} : loco::load_locomotion_params(config);
    if (servo_reference == "posture") spec.params.servo_reference = loco::ServoReference::kPosture;
    if (servo_reference == "measured") spec.params.servo_reference = loco::ServoReference::kMeasured;
    if (!felis::tools::parse_world_kind(world, &spec.world.kind)) {
      throw std::invalid_argument("--world: " + world + " (expected flat | rough)");
    }
    spec.world.amplitude = amplitude;
    spec.world.length = field_length;
    spec.world.seed = seed;
    spec.seconds = seconds;
    spec.settle = settle;
    spec.stimulus = {speed, ramp};
    spec.torque_mode = mode == "torque";
    if (!injure.empty()) {
      felis::tools::LegInjury injury;
      for (std::size_t i = 0; i < loco::kLegs; ++i) {
        if (injure == loco::kLegNames[i]) injury.leg = i;
      }
      injury.time = injure_at;
      injury.mode = injury_mode == "limp" ? felis::sim::InjuryMode::kLimp : felis::sim::InjuryMode::kWeak;
      injury.factor = injury_factor;
      spec.injury = injury;
    }

    double next_report = report;
    const auto observer = [&](const felis::tools::TickView& v) {
      const auto& state = v.state;
      const auto& model = v.model;
      const auto& js = v.plant.state().joints;
      const double dt = model.params.rhythm.dt;
      if (trace_leg >= 0 && trace_leg < 4) {
        const auto i = static_cast<std::size_t>(trace_leg);
        const auto& leg = state.legs[i];
        std::printf("{\"trace\":%.3f,\"swing\":%d,\"Y\":[%.2f,%.2f,%.2f,%.2f],\"S\":[", v.t, leg.swing,
                    state.pattern.activation[i][0], state.pattern.activation[i][1],
                    state.pattern.activation[i][2], state.pattern.activation[i][3]);
        for (std::size_t m = 0; m < leg.muscle_count; ++m) {
          std::printf("%s%.2f", m ? "," : "", leg.muscles[m].activation);
        }
        std::printf("],\"q\":[%.3f,%.3f],\"goal\":[%.3f,%.3f],\"tau\":[%.2f,%.2f],\"F\":%.2f,"
                    "\"foot_z\":%.3f}\n",
                    js[static_cast<std::size_t>(model.legs[i].hip_y)].position,
                    js[static_cast<std::size_t>(model.legs[i].knee)].position,
                    v.outputs.joint_target[static_cast<std::size_t>(model.legs[i].hip_y)],
                    v.outputs.joint_target[static_cast<std::size_t>(model.legs[i].knee)],
                    leg.torque_hip, leg.torque_knee, leg.force,
                    v.plant.state().feet[v.plant_leg(i)].position.z());
      }
      if (!quiet && v.t + dt >= next_report) {
        const auto q = [&](std::size_t i, bool hip) {
          return js[static_cast<std::size_t>(hip ? model.legs[i].hip_y : model.legs[i].knee)].position;
        };
        const auto& b = v.plant.state().base.position;
        std::printf(
            "{\"t\":%.2f,\"S_STIM\":%.3f,\"x\":%.3f,\"y\":%.3f,\"z\":%.3f,\"roll\":%.3f,"
            "\"pitch\":%.3f,\"swing\":[%d,%d,%d,%d],\"y_rg\":[%.2f,%.2f,%.2f,%.2f],"
            "\"tau_hip\":[%.2f,%.2f,%.2f,%.2f],\"tau_knee\":[%.2f,%.2f,%.2f,%.2f],"
            "\"q_hip\":[%.2f,%.2f,%.2f,%.2f],\"q_knee\":[%.2f,%.2f,%.2f,%.2f],"
            "\"F\":[%.2f,%.2f,%.2f,%.2f]}\n",
            v.t + dt, v.inputs.speed_stimulus, b.x() - v.start.x(), b.y() - v.start.y(), b.z(),
            v.inputs.roll, v.inputs.pitch, state.legs[0].swing, state.legs[1].swing,
            state.legs[2].swing, state.legs[3].swing, state.rhythm.y[0], state.rhythm.y[1],
            state.rhythm.y[2], state.rhythm.y[3], state.legs[0].torque_hip,
            state.legs[1].torque_hip, state.legs[2].torque_hip, state.legs[3].torque_hip,
            state.legs[0].torque_knee, state.legs[1].torque_knee, state.legs[2].torque_knee,
            state.legs[3].torque_knee, q(0, true), q(1, true), q(2, true), q(3, true),
            q(0, false), q(1, false), q(2, false), q(3, false), state.legs[0].force,
            state.legs[1].force, state.legs[2].force, state.legs[3].force);
        next_report += report;
      }
    };
    const auto r = felis::tools::run_episode(spec, observer);
    if (r.diverged) std::printf("{\"event\":\"diverged\",\"t\":%.3f}\n", r.time);
    const Eigen::Vector3d d = r.end - r.start;
    std::printf(
        "{\"summary\":{\"fell\":%s,\"fell_at\":%.3f,\"dx\":%.3f,\"dy\":%.3f,\"z\":%.3f,"
        "\"speed\":%.4f,\"sagittal\":%.3f,\"frontal\":%.3f,\"heading_drift\":%.4f,"
        "\"mean_acceleration\":%.3f,\"sagittal_since_injury\":%.3f,\"frontal_since_injury\":%.3f,"
        "\"gait\":%s%s}}\n",
        r.fell ? "true" : "false", r.fell_at, d.x(), d.y(), r.end.z(),
        r.time > 0 ? d.x() / r.time : 0.0, r.sagittal, r.frontal, r.heading_drift,
        r.mean_acceleration, r.sagittal_since_injury, r.frontal_since_injury,
        felis::gait::to_json(r.gait).c_str(), injury_json(spec, r).c_str());
  } catch (const std::exception& e) {
    std::cerr << "felis_locomotion_episode: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
