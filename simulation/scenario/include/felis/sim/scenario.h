// Scenario files: what a simulation run is (world, robot start, goal, timed events, success
// criteria, seed, duration, control period), parsed into plain structs and validated at the
// boundary. The library of scenarios is simulation/scenarios/*.yaml; default.yaml is the main
// job. C++17-clean (the Simbody plant includes it).
//
//   Scenario s = load_scenario("simulation/scenarios/default.yaml");   // throws ScenarioError
//   World w = build_world(s);             // obstacle_appears events become timed boxes
//   ... run ...
//   ScenarioOutcome o = evaluate(s, w, base_trajectory);
//
// File format (YAML; units SI, angles in degrees where the key ends in _deg):
//
//   name: default                   # optional, default: the file's stem
//   description: "..."              # optional
//   seed: 42                        # required, unsigned integer: every random stream of the run
//   duration: 120                   # required, s of simulation time, (0, 3600]
//   control_period: 0.005           # s, [0.0005, 0.05], default 0.005
//   world:                          # required
//     kind: rough                   # required: flat | slope | rough | planning | ladder
//     mu_static: 0.9                # ground friction, [0, 2]; mu_dynamic [0, mu_static]
//     # slope:    angle_deg (required, [-20, 20]; > 0 rises along +x)
//     # rough:    seed (default: the scenario's), amplitude, size, resolution, wavelength,
//     #           octaves, persistence, center_x, center_y, flat_radius, flat_blend
//     # planning: unit, resolution, roughness, seed            (see felis/sim/worlds.h)
//     # ladder:   distance, rungs, rung_spacing, rung_length, rung_radius, top_height, wall_gap
//     boxes:                        # optional: boxes present from the start or from appears_at
//       - {box: cuboid_700x230x40, pose: {x: 2.0, y: 0.0, yaw_deg: 90}}
//       - {box: {name: wall, size: [0.2, 2.0, 0.5]}, pose: {x: 3, y: 1}, appears_at: 10}
//   start: {x: 0, y: 0, yaw_deg: 0}            # optional; z: base height (default: the plant's standing height)
//   goal: {x: 6, y: 0, tolerance: 0.3}         # optional; z: height of the surface to stand on there
//   events:                                    # optional, any order (kept sorted by time)
//     - {at: 6.0, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1.4, y: 0, yaw_deg: 90}}
//     - {at: 20, kind: obstacle_appears, box: {name: crate, size: [0.3, 0.3, 0.2]}, pose: {x: 3, y: 0}}
//     - {at: 8, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1.0, y: 0}, relative_to: robot}
//     - {at: 30, kind: leg_injured, leg: lf, mode: weak, factor: 0.4}   # mode limp takes no factor
//     - {at: 40, kind: sensor_dropout, sensor: tof, duration: 2.0}
//   success:                                   # optional; every criterion given must hold
//     reach_goal: true                         # needs goal
//     max_time_to_goal: 100                    # s
//     no_fall: {min_base_height: 0.12, max_tilt_deg: 45}    # or true: these values; tilt unchecked if absent
//     min_distance: 3.0                        # m, net horizontal displacement from the start
//     max_heading_drift_deg: 15                # |yaw - start yaw| at every sample
//
// A box `pose` is {x, y, z?, yaw_deg?}: without z the box rests on the ground at (x, y), aligned
// with the ground normal there (felis/sim/worlds.h place_on_ground); with z it is level with its
// centre at z. `box` is a catalogue name (Th. 3.3.6: cuboid_700x230x40, cuboid_300x200x40,
// cuboid_500x140x45, cuboid_200x100x50, cuboid_600x200x45) or an inline {name, size: [length,
// width, height]}. An obstacle_appears event with `relative_to: robot` (default: world) places its
// box in the robot's heading frame at the event's time: x ahead of the torso origin, y to its
// left, yaw from its heading (Th. 3.3.6's obstacle appears in front of the walking robot); such a
// pose takes no z. Before the event it stands, absent, at that placement from the start pose.
// Box names are unique in a world (a catalogue box is named after the cuboid
// unless the entry gives `name`). Legs: lf, rf, lh, rh. Sensors: imu, tof, tof_0..tof_3, lrf, lrf_left,
// lrf_right, foot, lf_foot, rf_foot, lh_foot, rh_foot, encoders.
//
// Errors: ScenarioError, what() = "<file>:<line>: <key>: <problem>", key the dotted path
// (world.amplitude, events[2].leg). Problems: "unknown key", "duplicate key", "missing required
// key", "expected a number, got ..." (and other types), "<value> out of range [lo, hi]",
// "unknown event kind ...", "unknown world kind ...", "unknown cuboid ...", "not a key of world
// kind ..." / "not a key of event kind ...", and cross-field checks (needs a goal, box name
// already used, exceeds mu_static). Validation stops at the first problem.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Geometry>

#include "felis/sim/world.h"
#include "felis/sim/worlds.h"

namespace felis::sim {

struct ScenarioError : std::runtime_error {
  ScenarioError(std::string file, int line, std::string key, std::string problem);
  std::string file;
  int line = 0;         // 1-based
  std::string key;      // dotted path
  std::string problem;
};

enum class WorldKind { kFlat, kSlope, kRough, kPlanning, kLadder };
const char* to_string(WorldKind kind);

// A box of the world, from world.boxes or an obstacle_appears event.
struct BoxPlacement {
  std::string name;                 // unique in the world
  std::string cuboid;               // catalogue name (Th. 3.3.6); empty for an inline box
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // m, length (box x), width, height
  double x = 0, y = 0;              // m, world
  std::optional<double> z;          // m, centre height (level box); none: resting on the ground
  double yaw = 0;                   // rad about the ground normal (or world z)
  std::optional<double> appears_at; // s; none: present from the start
  bool relative_to_robot = false;   // events: x, y, yaw in the robot's heading frame at appears_at
  int line = 0;                     // where it was defined
};

struct WorldSpec {
  WorldKind kind = WorldKind::kFlat;
  double slope = 0;               // rad (kSlope)
  RoughTerrainParams rough;       // kRough
  PlanningTerrainParams planning; // kPlanning
  LadderParams ladder;            // kLadder
  bool rough_seed_given = false;  // world.seed set; otherwise the rough ground takes the scenario's
  double mu_static = 0.9;
  double mu_dynamic = 0.7;
  std::vector<BoxPlacement> boxes;  // world.boxes (obstacle_appears events are in events)
};

struct StartPose {
  double x = 0, y = 0;       // m, world
  std::optional<double> z;   // m, base height; none: the plant places the robot standing
  double yaw = 0;            // rad
};

struct Goal {
  double x = 0, y = 0;       // m, world
  std::optional<double> z;   // m, height of the surface to stand on at the goal (e.g. 0.71)
  double tolerance = 0.3;    // m, horizontal
};

enum class InjuryKind { kLimp, kWeak };
const char* to_string(InjuryKind mode);

// Th. 3.3.6: a cuboid appears at the event's time.
struct ObstacleAppears {
  BoxPlacement box;  // appears_at = the event's time
};
// Th. 3.2.3.2: a leg's actuators go limp (torque off) or weak (torque limit scaled by factor).
struct LegInjured {
  std::string leg;   // lf, rf, lh, rh
  InjuryKind mode = InjuryKind::kLimp;
  double factor = 0; // fraction of the torque limit left: (0, 1) for weak, 0 for limp
};
// A sensor delivers nothing for `duration` from the event's time.
struct SensorDropout {
  std::string sensor;
  double duration = 0;  // s
};

struct Event {
  double at = 0;  // s of simulation time
  std::variant<ObstacleAppears, LegInjured, SensorDropout> what;
  int line = 0;
};
// "obstacle_appears", "leg_injured", "sensor_dropout".
const char* kind_name(const Event& event);

struct NoFall {
  double min_base_height = 0.12;     // m, base above the surface under it (support_height)
  std::optional<double> max_tilt;    // rad, body z axis from the vertical; none: not checked
};

struct SuccessCriteria {
  bool reach_goal = false;                  // within goal.tolerance at some time
  std::optional<double> max_time_to_goal;   // s
  std::optional<NoFall> no_fall;
  std::optional<double> min_distance;       // m, net horizontal displacement at the end
  std::optional<double> max_heading_drift;  // rad
};

// The walking provision a locomotion controller is given over the run (`felis sim run --motion
// locomotion`; in a full stack the behaviour coordination sends it): S_STIM starts at
// `speed_stimulus` and grows by `ramp` per second up to `max` (Th. 3.2.3.1 sweeps
// S_STIM = time step / 1200, i.e. 1/6 per second at its ~5 ms steps).
struct WalkingProvision {
  double speed_stimulus = 2.0;  // S_STIM at t = 0, >= 0 (2: the locomotion core's tuned walk)
  double ramp = 0;              // 1/s
  double max = 10;              // upper bound of the ramp
  double direction = 0;         // turning command in [-1, 1]
  double turning_rate = 0;      // rad/s (+: left), tracked with the IMU's yaw rate; 0 holds the heading
  double speed_stimulus_at(double t) const;
};

struct Scenario {
  std::string file;         // as given to the loader
  std::string name;
  std::string description;
  std::uint64_t seed = 0;
  double duration = 0;          // s
  double control_period = 0.005;// s
  WorldSpec world;
  StartPose start;
  std::optional<Goal> goal;
  std::vector<Event> events;    // sorted by time, file order among equal times
  SuccessCriteria success;
  std::optional<WalkingProvision> walking_provision;
};

// Throws ScenarioError (also "<file>:0: (file): cannot open" and YAML syntax errors).
Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const std::string& yaml, const std::string& file_name);
// The scenario run on another seed, as if its file said `seed: <seed>`: every random stream, and
// the rough ground unless the world gives its own seed.
void reseed(Scenario& scenario, std::uint64_t seed);

// The World of a scenario: the ground of world.kind with friction, world.boxes, and one timed
// box per obstacle_appears event. Deterministic.
World build_world(const Scenario& scenario);

// The world box of placement `b` in `world` (its ground), with b.x, b.y, b.yaw taken in the
// heading frame of a robot at (base_x, base_y, base_yaw) when b.relative_to_robot, in the world
// otherwise. What build_world does for every box and the runner at a relative event's time.
Box place_box(const World& world, const BoxPlacement& b, double base_x, double base_y, double base_yaw);

// Legs and sensors the format accepts.
const std::vector<std::string>& scenario_legs();
const std::vector<std::string>& scenario_sensors();

// --- Scoring ----------------------------------------------------------------------------------

// One sample of the base's ground-truth trajectory.
struct BaseSample {
  double t = 0;                                                    // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();              // m, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); // base_link in world
};

struct ScenarioOutcome {
  bool success = false;
  bool reached_goal = false;
  std::optional<double> time_to_goal;   // s, first sample within tolerance
  double final_goal_distance = -1;      // m, horizontal, at the end (-1 without a goal)
  bool fell = false;
  std::optional<double> fall_time;      // s
  double distance = 0;                  // m, net horizontal displacement at the end
  double path_length = 0;               // m, horizontal length of the trajectory
  double max_heading_drift = 0;         // rad
  double heading_change = 0;     // rad, net heading change over the run, unwrapped (+: left)
  double min_base_height = 0;           // m above the support, over the run
  double max_tilt = 0;                  // rad
  std::vector<std::string> failures;    // one line per unmet criterion, e.g. "min_distance: 1.2 m < 3 m"
};

// Scores a trajectory (samples in time order) against the scenario's success criteria.
ScenarioOutcome evaluate(const Scenario& scenario, const World& world, const std::vector<BaseSample>& trajectory);

}  // namespace felis::sim
