// One closed-loop episode of the locomotion core (services/micro/locomotion) on the Simbody plant
// (simulation/plant), in-process, lock-step at the control period (5 ms): read the plant, step
// the controller, command the servos, advance the plant. No IPC, no clocks, no threads; the same
// spec gives the same result, bit for bit (the plant and the controller are deterministic).
//
//   EpisodeSpec spec;
//   spec.seconds = 5;
//   spec.stimulus = StimulusSchedule::constant(2.0);          // S_STIM
//   spec.injury = LegInjury{locomotion::kLh, 1.0};             // weak lh from t = 1 s, N_lh = 1
//   EpisodeResult r = run_episode(spec);                       // r.sagittal, r.fell, r.gait ...
//
//   EpisodeRunner runner;          // for many episodes: keeps one plant (and its settled state)
//   EpisodeResult same = runner.run(spec);                     // == run_episode(spec)
//
// Time t runs from the controller start (after `settle` seconds holding the stand posture).
// A fall is base height < fall_height or tilt > fall_tilt (felis_locomotion_episode's criterion).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>

#include <Eigen/Core>

#include "felis/gait/gait_analysis.h"
#include "felis/locomotion/controller.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/plant.h"
#include "felis/sim/world.h"

namespace felis::tools {

enum class WorldKind : std::uint8_t { kFlat, kRough };
const char* to_string(WorldKind kind);
bool parse_world_kind(const std::string& name, WorldKind* out);  // "flat" | "rough"

struct WorldSpec {
  WorldKind kind = WorldKind::kFlat;
  double amplitude = 0.02;  // m, rough: max |height| (sim::RoughTerrainParams)
  std::uint64_t seed = 1;   // rough: terrain seed
  double length = 10.0;     // m, rough: the field reaches this far ahead of the start (x); it
                            // starts 2 m behind and is as wide as it is long
};
sim::World make_world(const WorldSpec& spec);

// The description's leg index of each leg of the core (lf, rf, lh, rh). Throws
// std::invalid_argument naming a missing leg.
std::array<std::size_t, locomotion::kLegs> leg_indices(const robot::RobotDescription& robot);

// S_STIM(t) = max(0, start + ramp t).
struct StimulusSchedule {
  double start = locomotion::kTunedWalkStimulus;
  double ramp = 0.0;  // 1/s
  static StimulusSchedule constant(double s) { return {s, 0.0}; }
  // Th. 3.2.3.1: S_STIM = time step / 1200 at the 5 ms tick, i.e. from 0 at 1/6 per second.
  static StimulusSchedule thesis_ramp() { return {0.0, 1.0 / (1200.0 * 0.005)}; }
  double at(double t) const;
};

// Th. 3.2.2.2, 3.2.3.2: from `time` on, the leg's servos are hurt in the plant (mode, factor:
// sim::Plant::injure) and the controller's nociceptor N_leg is 1 (Eq. 3.17).
struct LegInjury {
  std::size_t leg = locomotion::kLh;  // locomotion leg order lf, rf, lh, rh
  double time = 1.0;                  // s after the controller start
  sim::InjuryMode mode = sim::InjuryMode::kWeak;
  double factor = 0.3;                // kWeak: torque limit scale in (0, 1)
};

struct EpisodeSpec {
  WorldSpec world;
  double seconds = 5.0;  // controller time
  double settle = 0.5;   // s holding the stand posture before the controller starts
  StimulusSchedule stimulus;
  std::optional<LegInjury> injury;
  locomotion::LocomotionParams params;
  bool torque_mode = false;    // muscle-driven joints in current mode with the muscle torques
  bool stop_on_fall = false;   // end the episode at the first fallen tick
  bool record_gait = true;     // keep the gait recording and analyze it
  double fall_height = 0.15;   // m
  double fall_tilt = 1.0;      // rad
};

struct EpisodeResult {
  // m, base displacement (start of the controller to the end, or to the fall when stop_on_fall)
  // along and across the heading at the start (REP-103: frontal positive to the left).
  double sagittal = 0, frontal = 0;
  // m, the same from the injury time on (0 without an injury or when the episode ended before it).
  double sagittal_since_injury = 0, frontal_since_injury = 0;
  double heading_drift = 0;      // rad, unwrapped yaw change over the episode
  double mean_acceleration = 0;  // m/s^2, mean over ticks of |torso acceleration| (Eq. 3.21 α(t))
  bool fell = false;
  double fell_at = -1;           // s, first fallen tick (-1: never)
  bool diverged = false;         // the plant diverged (the episode ended there)
  bool injured = false;          // the injury was applied
  std::uint64_t ticks = 0;       // controller ticks run
  double time = 0;               // s of controller time run
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();  // m, world
  double start_yaw = 0;          // rad
  gait::GaitRecording recording;  // per tick (record_gait)
  gait::GaitAnalysis gait;        // analyze_gait(recording) (record_gait)
};

// What a per-tick observer sees, after the tick's plant advance (t: the tick's start time).
struct TickView {
  double t = 0;
  const sim::Plant& plant;
  const locomotion::LocomotionModel& model;
  const locomotion::LocomotionState& state;
  const locomotion::LocomotionInputs& inputs;
  const locomotion::LocomotionOutputs& outputs;
  const Eigen::Vector3d& start;  // m, world base position at the controller start
  std::size_t plant_leg(std::size_t locomotion_leg) const;  // index into plant.state().feet
};
using TickObserver = std::function<void(const TickView&)>;

// Throws std::invalid_argument for bad params (validate) or spec values, naming the field.
EpisodeResult run_episode(const robot::RobotDescription& robot, const EpisodeSpec& spec,
                          const TickObserver& observer = {});
EpisodeResult run_episode(const EpisodeSpec& spec, const TickObserver& observer = {});

// Runs many episodes on one plant per world, restoring its settled state (a snapshot) instead of
// building and settling it again: the same results as run_episode, cheaper. Not thread-safe: one
// runner per thread.
class EpisodeRunner {
 public:
  EpisodeRunner();  // the default robot description
  explicit EpisodeRunner(robot::RobotDescription robot);
  EpisodeRunner(EpisodeRunner&&) noexcept;
  EpisodeRunner& operator=(EpisodeRunner&&) noexcept;
  ~EpisodeRunner();
  EpisodeResult run(const EpisodeSpec& spec, const TickObserver& observer = {});
  const robot::RobotDescription& robot() const { return robot_; }

 private:
  struct Settled;
  robot::RobotDescription robot_;
  // (world kind, amplitude, terrain seed, field length, settle ticks, tick) -> the plant settled
  std::map<std::tuple<int, double, std::uint64_t, double, long, double>, std::unique_ptr<Settled>> settled_;
};

}  // namespace felis::tools
