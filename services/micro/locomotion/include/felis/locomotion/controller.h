// LocomotionController core: the CPG with sensorimotor coordination (Th. 3.2, 3.3.4) composed of
// the rhythm generator (rhythm_generator.h), the pattern formation neurons (pattern_formation.h)
// and the musculoskeletal reflex model (reflex.h, muscle.h, limb.h), one 5 ms tick at a time.
// What the locomotion service and the optimizers call.
//
//   const auto robot = robot::load_default_robot_description();
//   const LocomotionModel model = make_locomotion_model(robot, LocomotionParams{});  // validates
//   LocomotionState state = make_locomotion_state(model);      // preallocated, copyable
//   LocomotionInputs in = make_locomotion_inputs(model);       // sized once, filled per tick
//   in.speed_stimulus = 0.5; in.joint_position[...] = ...; in.foot_force[leg] = ...;
//   const LocomotionOutputs& out = step_locomotion(model, state, in);   // no allocation
//   out.joint_target[robot.joint_index("lf_knee")] ...
//
// Per tick: ground forces over body weight -> swing/stance state per leg -> RG (Eq. 3.15-3.19)
// -> PF (Eq. 3.27-3.28) -> stimulation laws of the leg's phase (App. B, Eq. 3.29-3.38) -> Hill
// muscles -> hip_y and knee torques -> position targets (Th. 3.3.6.3). hip_x and hip_z hold the
// reference posture (hip_z turned by `direction`, hip_x stepped sideways by `lateral`, README).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "felis/locomotion/leg.h"
#include "felis/locomotion/limb.h"
#include "felis/locomotion/pattern_formation.h"
#include "felis/locomotion/reflex.h"
#include "felis/locomotion/rhythm_generator.h"
#include "felis/robot/robot_description.h"

namespace felis::locomotion {

// How muscle torques become position-servo goals (Th. 3.3.6.3 gives no formula, README).
enum class ServoReference : std::uint8_t {
  kMeasured,  // q_goal = q + (τ + k_ref (q_ref - q)) / K: the servo's P loop applies about τ
              // plus the reference spring k_ref (reference_stiffness, 0 by default)
  kPosture,   // q_goal = q_ref + τ / K_goal: the servo holds the posture displaced by the
              // muscle torque over a virtual stiffness K_goal (goal_stiffness; 0: K)
};

// S_STIM of the tuned walk, a 0.5 s stride (README reading 18: τ_f puts the thesis's sweep 0-5 over
// the robot's cadence range, so 2 is the walk of Th. Fig. 3.15 and 1 the slow walk).
inline constexpr double kTunedWalkStimulus = 2.0;

// One scalar parameter (by its config key) with the values it takes walking slowly, crawling and
// walking fast.
struct ScheduledValue {
  std::string key;
  double slow = 0;
  double crawl = 0;
  double fast = 0;
};

// Speed scheduling of the musculoskeletal layer on the descending drive S_STIM (README readings
// 16, 18, 19): at S_STIM <= s_crawl each listed parameter takes its `crawl` value, at s_slow its
// `slow` value, at s_base its base value (the LocomotionParams field), at S_STIM >= s_fast its
// `fast` value, piecewise linearly in S_STIM between. s_base 0: off; s_crawl 0: no crawl knot
// (the slow values hold below s_slow); s_fast 0: no fast knot (the base values hold above
// s_base).
struct SpeedSchedule {
  double s_crawl = 0.5;
  double s_slow = 1.0;
  double s_base = 2.0;
  double s_fast = 2.5;
  std::vector<ScheduledValue> values;
};
// The defaults' slow end: optimized/stability_ssga_seed13.yaml (10 of 10 rough seeds at S_STIM
// 1) with its heading hold; its keys are the schedulable set: the scalars the stability
// optimizer tunes and the turning-rate feedback gains. The crawl values (S_STIM 0.5, a 2 s stride,
// README reading 18): `felis optimize stability --stability-crawl-end`, seeds 61 and 62
// (optimized/crawl_ssga_seed62.yaml). The fast values (S_STIM >= 2.5, README reading 19): `felis
// optimize sweep --sweep-fast-end --sweep-require-four`, seeds 67 and 68
// (optimized/sweep_fast_ssga_seed68.yaml; turn_kp, turn_ki not tuned, the base's).
std::vector<ScheduledValue> default_slow_values();

struct LocomotionParams {
  RhythmParams rhythm = default_rhythm_params();
  PatternParams pattern;
  ReflexParams reflex;
  LimbParams limb = default_limb_params();
  ServoReference servo_reference = ServoReference::kPosture;
  std::string posture = "stand";   // reference posture q_ref of the robot description
  double touchdown_force = 2.0;    // N: swing ends at ground contact above this force
  double min_swing_time = 0.08;    // s: contact earlier than this does not end the swing
  // Touchdown ends a swing only after the leg's PF burst: every PF activation θ_i,k has risen
  // above swing_release and fallen back below it (the swing is the CPG-driven flexion, App.
  // B.1.2); 0 disables the condition (swing ends at the first touchdown after min_swing_time).
  double swing_release = 0.5;
  double max_swing_time = 0.26545;  // s: swing ends without contact after this
  double turn_gain = 0.2;          // rad of hip_z per unit of `direction` (fore +, hind -)
  // The right legs' hip_z axes are the left legs' mirrored (robot description), so one hip_z
  // angle on both sides is a mirror-symmetric posture, which cannot yaw the body: the turn of the
  // tuned sets (false) only steers through asymmetric contacts. true: the right legs take the
  // opposite angle, and the stance legs rotate the body about the vertical (README, "Turning").
  bool turn_antisymmetric = false;
  // Coronal walking (not from the thesis, README "Coronal walking"): rad of hip_x per unit of
  // `lateral`; the feet step that way in swing and push back in stance, left and right legs
  // mirrored, so that the stance legs carry the body sideways.
  double coronal_gain = 0.08;
  double body_weight = 0;          // N; 0: total mass of the description times 9.81
  // F_j = foot force / (load_share x body weight): 1/4 would make F_j ~ 1 for a leg carrying its
  // static share, the scale on which App. B's products F^A F^B switch the stance muscles.
  double load_share = 0.384401;
  // s: first-order low-pass of the load afferents F_j (Golgi tendon organ and conduction lag;
  // README reading 15, a constant the thesis does not give). 0: unfiltered.
  double load_filter_time = 0.0091133;
  // N m/rad: spring about the reference posture added to the muscle torque (Th. 3.3.6.3,
  // README): q_goal = q + (τ + k_ref (q_ref - q)) / K in `measured` mode.
  double reference_stiffness = 0;
  // N m/rad: in `posture` mode q_goal = q_ref + τ / K_goal; 0 = the servo's own K (README).
  double goal_stiffness = 15.2926;
  // N m s/rad: viscous term of the virtual joint in `posture` mode,
  // q_goal = q_ref + (τ - goal_damping q̇) / K_goal (README). 0: none.
  double goal_damping = 0.00355483;
  // Turning-rate feedback (README): the commanded turning rate is tracked with the gyro's yaw
  // rate, direction = direction_in + turn_kp e + turn_ki ∫e, e = turning_rate - yaw_rate, so an
  // asymmetric gait (a weak leg, Th. 3.2.3.2) does not turn the robot off its heading. 0, 0: off.
  double turn_kp = 0.3;   // per rad/s
  double turn_ki = 0.6;   // per rad
  double turn_integral_limit = 1.0;  // |turn_ki ∫e| at most this (anti wind-up)
  // The heading hold with a nociceptor at 1 (max_j N_j; linear between): a weak leg turns the
  // robot steadily, which the healthy gains leave as a heading error (README, "Making it walk").
  // Defaults: config/optimized/injury_ssga_seed64.yaml.
  double turn_gain_injured = 0.053368317925248626;
  double turn_kp_injured = 0.21803011227342195;
  double turn_ki_injured = 0.5650484281268529;
  SpeedSchedule speed_schedule{.values = default_slow_values()};
};

// The scalar field of `params` named by a config key (rhythm.tau, reflex.hind.g_va_f,
// muscles.hind.bfp.r_knee, goal_damping, ...); nullptr if the key names no scalar.
double* scalar_field(LocomotionParams& params, std::string_view key);
// The parameters at S_STIM = s_slow (at s_crawl, at s_fast): the base with every scheduled value
// put in, the schedule off.
LocomotionParams slow_end(const LocomotionParams& params);
LocomotionParams crawl_end(const LocomotionParams& params);
LocomotionParams fast_end(const LocomotionParams& params);

// Throws std::invalid_argument naming the offending field.
void validate(const LocomotionParams& params);

// Immutable model: the parameters and what they resolve to in the robot description.
struct LocomotionModel {
  LocomotionParams params;
  std::size_t joint_count = 0;
  struct LegJoints {
    int hip_y = -1, hip_x = -1, hip_z = -1, knee = -1;
  };
  std::array<LegJoints, kLegs> legs;
  std::vector<double> q_ref;            // rad, reference posture, per joint
  std::vector<double> servo_stiffness;  // N m/rad, position-loop stiffness K per joint
  std::vector<double> lower, upper;     // rad, joint limits
  std::vector<bool> muscle_driven;      // per joint: hip_y and knee of every leg
  double body_weight = 0;               // N
  // The speed schedule resolved to fields: byte offset of the scalar in LocomotionParams, its
  // value at s_crawl, s_slow, s_base and s_fast. Only parameters whose values differ.
  struct ScheduledField {
    std::ptrdiff_t offset = 0;
    double crawl = 0, slow = 0, base = 0, fast = 0;
  };
  std::vector<ScheduledField> scheduled;
};

// Resolves joints by name (<leg>_hip_y, ...; legs lf, rf, lh, rh) and the servo stiffness
// K = τ_stall (P/128) (resolution / 2π) / pwm_limit of each joint's servo model (Dynamixel MX
// position loop). Throws std::invalid_argument (bad params) or std::out_of_range (missing joint
// or posture).
LocomotionModel make_locomotion_model(const robot::RobotDescription& robot,
                                      const LocomotionParams& params);

struct LocomotionInputs {
  double speed_stimulus = 0;            // S_STIM (Eq. 3.15-3.17), >= 0
  double direction = 0;                 // turning command in [-1, 1] (+: left)
  double lateral = 0;                   // coronal command in [-1, 1] (+: left, base_link +y)
  std::vector<double> joint_position;   // rad, per joint of the description
  std::vector<double> joint_velocity;   // rad/s, per joint (informative; the muscles use q)
  PerLeg foot_force{};                  // N, normal ground force per leg (lf, rf, lh, rh)
  std::array<bool, kLegs> foot_contact{};  // touch / contact per leg
  double roll = 0, pitch = 0;           // rad, IMU tilt of the torso (for the CT/RT networks)
  double turning_rate = 0;              // rad/s, commanded (+: left); tracked when yaw_rate is finite
  double yaw_rate = std::numeric_limits<double>::quiet_NaN();  // rad/s, gyro about the body z; NaN: none
  PerLeg nociceptor{};                  // N_i in [0, 1] (Eq. 3.17)
  std::array<std::array<double, 4>, kLegs> l_ct{};  // m, CT offsets (Eq. 3.29-3.36), 0 for now
  std::array<PerPf, kLegs> c_rt{{{1, 1, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}}};  // Eq. 3.27
};

enum class InputStatus : std::uint8_t { kOk, kWrongSize, kNotFinite, kOutOfRange };
struct InputCheck {
  InputStatus status = InputStatus::kOk;
  const char* field = "";  // "joint_position", "foot_force", "speed_stimulus", ...
  int index = -1;          // element, if any
  bool ok() const { return status == InputStatus::kOk; }
};
// Boundary check for the service: sizes, finiteness, S_STIM >= 0, N_i and direction ranges.
InputCheck check_inputs(const LocomotionModel& model, const LocomotionInputs& inputs);

struct LegSnapshot {
  bool swing = false;        // phase state: swing from RG burst onset to touchdown
  double phase = 0;          // time since the last burst onset / last cycle period, [0, 1)
  double swing_time = 0;     // s in the current swing (0 in stance)
  bool pf_peaked = false;    // a PF activation of this swing has exceeded swing_release
  double force = 0;          // F_leg: ground force over the load unit, low-passed (load_filter_time)
  std::array<MuscleState, kMaxMuscles> muscles{};  // fore: SF SE EE EF WE WF, hind: IP BFA BFP VA
  std::size_t muscle_count = 0;
  double torque_hip = 0, torque_knee = 0;  // N m, muscle torques on hip_y and knee
};

struct LocomotionOutputs {
  std::vector<double> joint_target;  // rad, position goal per joint (limits applied)
  std::vector<double> joint_torque;  // N m, muscle torque per joint (0 where no muscle acts)
};

struct LocomotionState {
  RhythmState rhythm;
  PatternState pattern;
  std::array<LegSnapshot, kLegs> legs;
  PerLeg last_onset{};    // s, time of the last RG burst onset per leg
  PerLeg cycle_period{};  // s, between the last two onsets
  double time = 0;        // s
  std::uint64_t ticks = 0;
  double turn_integral = 0;  // rad, ∫(turning_rate - yaw_rate) dt
  double direction = 0;      // the direction applied this tick (command plus turning feedback)
  // The parameters of this tick: the model's with the speed schedule applied; `base_weight`
  // 0 at s_slow and below, 1 at s_base and above; `slow_weight` 0 at s_crawl and below, 1 at
  // s_slow and above (1 without a crawl knot); `fast_weight` 0 at s_base and below, 1 at s_fast
  // and above (0 without a fast knot).
  LocomotionParams params;
  double base_weight = 1;
  double slow_weight = 1;
  double fast_weight = 0;
  LocomotionOutputs outputs;
};

LocomotionState make_locomotion_state(const LocomotionModel& model);
LocomotionInputs make_locomotion_inputs(const LocomotionModel& model);  // q at q_ref
// Back to the initial state (muscles at rest in the posture q).
void reset_locomotion(const LocomotionModel& model, LocomotionState& state,
                      const std::vector<double>& joint_position);

// One control tick (params.rhythm.dt). Inputs must pass check_inputs (asserted in debug builds).
const LocomotionOutputs& step_locomotion(const LocomotionModel& model, LocomotionState& state,
                                         const LocomotionInputs& inputs);

}  // namespace felis::locomotion
