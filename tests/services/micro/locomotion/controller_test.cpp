#include "felis/locomotion/controller.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>

#include <gtest/gtest.h>

#include "felis/locomotion/config.h"

// Counts heap allocations of this test program (the no-allocation contract of step_locomotion).
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// GCC 12 flags free() in a replaced operator delete once it inlines a matching new (a false
// positive: both replacements use malloc/free).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace felis::locomotion {
namespace {

const robot::RobotDescription& robot_description() {
  static const robot::RobotDescription robot = robot::load_default_robot_description();
  return robot;
}

// The base laws without the speed schedule (these tests stand at S_STIM 0, its slow end).
LocomotionParams unscheduled() {
  LocomotionParams p;
  p.speed_schedule.s_base = 0;
  return p;
}

TEST(LocomotionController, ResolvesLegJointsByName) {
  const auto& robot = robot_description();
  const LocomotionModel m = make_locomotion_model(robot, LocomotionParams{});
  EXPECT_EQ(m.legs[kLf].hip_y, robot.joint_index("lf_hip_y"));
  EXPECT_EQ(m.legs[kRh].knee, robot.joint_index("rh_knee"));
  EXPECT_TRUE(m.muscle_driven[static_cast<std::size_t>(robot.joint_index("lh_knee"))]);
  EXPECT_FALSE(m.muscle_driven[static_cast<std::size_t>(robot.joint_index("lh_hip_x"))]);
  EXPECT_GT(m.body_weight, 50.0);  // ~6 kg
  // MX-106 at P 850: K = 8.4 * 850/128 * 4096/(2 pi) / 885 N m/rad.
  const double k = 8.4 * 850.0 / 128.0 * 4096.0 / (2 * M_PI) / 885.0;
  EXPECT_NEAR(m.servo_stiffness[static_cast<std::size_t>(robot.joint_index("rf_knee"))], k, 1e-9);
}

// Quiet standing input: all feet loaded with a quarter of the weight, at the reference posture.
LocomotionInputs standing_inputs(const LocomotionModel& m, double speed) {
  LocomotionInputs in = make_locomotion_inputs(m);
  in.speed_stimulus = speed;
  in.foot_force.fill(m.body_weight / 4);
  in.foot_contact.fill(true);
  return in;
}

// The right legs' hip_z axes mirror the left legs': the old turn gives both sides the same angle
// (a mirror-symmetric posture), turn_antisymmetric the opposite one (README, "Turning").
TEST(LocomotionController, AntisymmetricTurnGivesTheRightLegsTheOppositeHipZAngle) {
  const auto& robot = robot_description();
  for (const bool antisymmetric : {false, true}) {
    LocomotionParams p;
    p.turn_antisymmetric = antisymmetric;
    p.turn_kp = p.turn_ki = 0;
    const LocomotionModel m = make_locomotion_model(robot, p);
    LocomotionState s = make_locomotion_state(m);
    LocomotionInputs in = standing_inputs(m, 1.0);
    in.direction = 0.5;
    const LocomotionOutputs& out = step_locomotion(m, s, in);
    for (const auto& [left, right] : {std::pair{kLf, kRf}, std::pair{kLh, kRh}}) {
      const auto lz = static_cast<std::size_t>(m.legs[left].hip_z), rz = static_cast<std::size_t>(m.legs[right].hip_z);
      const double l = out.joint_target[lz] - m.q_ref[lz], r = out.joint_target[rz] - m.q_ref[rz];
      EXPECT_NEAR(std::abs(l), p.turn_gain * 0.5, 1e-9);
      // Swing and stance turn the hip opposite ways (the same on both sides).
      const double phase = s.legs[left].swing == s.legs[right].swing ? 1.0 : -1.0;
      EXPECT_NEAR(r, (antisymmetric ? -l : l) * phase, 1e-12) << "antisymmetric " << antisymmetric;
    }
  }
}

TEST(LocomotionController, StepsProduceFiniteTargetsWithinLimits) {
  const LocomotionModel m = make_locomotion_model(robot_description(), LocomotionParams{});
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, kTunedWalkStimulus);
  ASSERT_TRUE(check_inputs(m, in).ok());
  int swings = 0;
  for (int k = 0; k < 1000; ++k) {
    // Unload the swinging feet so that the swing phase runs its course.
    for (std::size_t i = 0; i < kLegs; ++i) {
      in.foot_force[i] = s.legs[i].swing && s.legs[i].swing_time < 0.15 ? 0.0 : m.body_weight / 4;
      in.foot_contact[i] = in.foot_force[i] > 0;
    }
    const LocomotionOutputs& out = step_locomotion(m, s, in);
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      ASSERT_TRUE(std::isfinite(out.joint_target[j])) << "joint " << j << " tick " << k;
      ASSERT_GE(out.joint_target[j], m.lower[j]);
      ASSERT_LE(out.joint_target[j], m.upper[j]);
    }
    for (std::size_t i = 0; i < kLegs; ++i) swings += s.rhythm.burst_onset[i] ? 1 : 0;
  }
  EXPECT_GT(swings, 4 * 5);  // 5 s at a 0.5 s period: ~10 swings per leg
  EXPECT_EQ(s.ticks, 1000u);
}

TEST(LocomotionController, SwingFlexesTheHindHip) {
  // During a hind swing the PF activation Y_IP drives IP (Eq. 3.30): hip_y torque goes negative
  // (protraction) at some point of the swing.
  const LocomotionModel m = make_locomotion_model(robot_description(), LocomotionParams{});
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, kTunedWalkStimulus);
  double min_torque = 0;
  double max_ip = 0;
  for (int k = 0; k < 600; ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      in.foot_force[i] = s.legs[i].swing ? 0.0 : 15.0;
      in.foot_contact[i] = !s.legs[i].swing;
    }
    step_locomotion(m, s, in);
    if (s.legs[kLh].swing) {
      min_torque = std::min(min_torque, s.legs[kLh].torque_hip);
      max_ip = std::max(max_ip, s.legs[kLh].muscles[kIp].activation);
    }
  }
  EXPECT_GT(max_ip, 0.3);
  EXPECT_LT(min_torque, -0.5);
}

TEST(LocomotionController, TouchdownBeforeThePfBurstDoesNotEndTheSwing) {
  // Feet always loaded: the swing still lasts until the PF activations have peaked and fallen
  // below swing_release; with swing_release 0 it ends at min_swing_time.
  const auto swing_length = [](double release) {
    LocomotionParams p;
    p.swing_release = release;
    const LocomotionModel m = make_locomotion_model(robot_description(), p);
    LocomotionState s = make_locomotion_state(m);
    LocomotionInputs in = standing_inputs(m, kTunedWalkStimulus);
    int ticks = 0;
    bool started = false;
    for (int k = 0; k < 600; ++k) {
      step_locomotion(m, s, in);
      if (s.legs[kLh].swing) {
        started = true;
        ++ticks;
      } else if (started) {
        break;
      }
    }
    return ticks * m.params.rhythm.dt;
  };
  const double gated = swing_length(0.5);
  const double ungated = swing_length(0.0);
  EXPECT_NEAR(ungated, LocomotionParams{}.min_swing_time, 0.006);
  EXPECT_GT(gated, ungated + 0.05);
  EXPECT_LT(gated, LocomotionParams{}.max_swing_time);
}

TEST(LocomotionController, PostureGoalIsMuscleTorqueOverGoalStiffness) {
  LocomotionParams p;
  p.servo_reference = ServoReference::kPosture;
  p.goal_stiffness = 5.0;
  const LocomotionModel m = make_locomotion_model(robot_description(), p);
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, kTunedWalkStimulus);
  in.joint_position[static_cast<std::size_t>(m.legs[kLf].knee)] += 0.2;  // ignored by posture mode
  for (int k = 0; k < 50; ++k) step_locomotion(m, s, in);
  for (const auto j : {m.legs[kLf].hip_y, m.legs[kLf].knee, m.legs[kRh].hip_y, m.legs[kRh].knee}) {
    const auto ju = static_cast<std::size_t>(j);
    const double expected =
        std::clamp(m.q_ref[ju] + s.outputs.joint_torque[ju] / 5.0, m.lower[ju], m.upper[ju]);
    EXPECT_NEAR(s.outputs.joint_target[ju], expected, 1e-12);
  }
}

TEST(LocomotionController, GroundForceIsNormalizedByTheLegsShareOfWeight) {
  LocomotionParams p = unscheduled();
  p.load_share = 0.25;
  p.load_filter_time = 0;
  const LocomotionModel m = make_locomotion_model(robot_description(), p);
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, 0.0);
  step_locomotion(m, s, in);
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_NEAR(s.legs[i].force, 1.0, 1e-12);
  p.load_share = 1.0;
  const LocomotionModel whole = make_locomotion_model(robot_description(), p);
  LocomotionState s1 = make_locomotion_state(whole);
  step_locomotion(whole, s1, in);
  EXPECT_NEAR(s1.legs[kLf].force, 0.25, 1e-12);
}

TEST(LocomotionController, LoadAfferentIsLowPassFiltered) {
  LocomotionParams p = unscheduled();
  p.load_share = 0.25;
  p.load_filter_time = 0.02;
  const LocomotionModel m = make_locomotion_model(robot_description(), p);
  LocomotionState s = make_locomotion_state(m);
  const LocomotionInputs in = standing_inputs(m, 0.0);  // every leg at its static share: F = 1
  step_locomotion(m, s, in);
  const double a = 0.005 / (0.02 + 0.005);
  EXPECT_NEAR(s.legs[kLh].force, a, 1e-12);  // first order from 0
  step_locomotion(m, s, in);
  EXPECT_NEAR(s.legs[kLh].force, a + (1 - a) * a, 1e-12);
  for (int k = 0; k < 200; ++k) step_locomotion(m, s, in);
  EXPECT_NEAR(s.legs[kLh].force, 1.0, 1e-9);
  p.load_filter_time = -0.01;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

TEST(LocomotionController, GoalDampingOpposesJointVelocityInPostureMode) {
  LocomotionParams p = unscheduled();
  p.goal_damping = 0.5;
  const LocomotionModel m = make_locomotion_model(robot_description(), p);
  LocomotionState s0 = make_locomotion_state(m), s1 = s0;
  LocomotionInputs in = standing_inputs(m, 0.0);
  const auto knee = static_cast<std::size_t>(m.legs[kRh].knee);
  const double still = step_locomotion(m, s0, in).joint_target[knee];
  in.joint_velocity[knee] = 2.0;  // rad/s
  const double moving = step_locomotion(m, s1, in).joint_target[knee];
  EXPECT_NEAR(moving - still, -0.5 * 2.0 / p.goal_stiffness, 1e-9);  // -(D q̇) / K_goal
}

// The parameters the schedule gives one standing tick at this S_STIM.
LocomotionParams params_at(const LocomotionModel& m, LocomotionState& s, double speed) {
  step_locomotion(m, s, standing_inputs(m, speed));
  return s.params;
}

// A model of some parameters and a state, to read what the schedule gives tick by tick.
struct ScheduleProbe {
  explicit ScheduleProbe(const LocomotionParams& p)
      : m(make_locomotion_model(robot_description(), p)), s(make_locomotion_state(m)) {}
  LocomotionParams at(double speed) { return params_at(m, s, speed); }
  LocomotionModel m;
  LocomotionState s;
};

TEST(LocomotionController, SpeedScheduleMovesParametersLinearlyFromSlowToBase) {
  LocomotionParams p;
  p.speed_schedule = {.s_crawl = 0.0, .s_slow = 0.5, .s_base = 1.0, .s_fast = 0.0,
                      .values = {{"goal_damping", 0.3}, {"reflex.hind.g_va_f", 1.0}, {"load_share", 0.5}}};
  p.goal_damping = 0.1;
  p.reflex.hind.g_va_f = 4.0;
  p.load_share = 0.25;
  p.load_filter_time = 0;
  ScheduleProbe probe(p);
  ASSERT_EQ(probe.m.scheduled.size(), 3u);
  const LocomotionParams slow = probe.at(0.2);
  EXPECT_DOUBLE_EQ(probe.s.base_weight, 0.0);
  EXPECT_DOUBLE_EQ(slow.goal_damping, 0.3);
  EXPECT_DOUBLE_EQ(slow.reflex.hind.g_va_f, 1.0);
  EXPECT_NEAR(probe.s.legs[kLh].force, 0.5, 1e-12);  // F_j over the slow load share 0.5
  const LocomotionParams mid = probe.at(0.75);
  EXPECT_DOUBLE_EQ(probe.s.base_weight, 0.5);
  EXPECT_DOUBLE_EQ(mid.goal_damping, 0.2);
  EXPECT_DOUBLE_EQ(mid.reflex.hind.g_va_f, 2.5);
  const LocomotionParams base = probe.at(1.5);
  EXPECT_DOUBLE_EQ(probe.s.base_weight, 1.0);
  EXPECT_DOUBLE_EQ(base.goal_damping, 0.1);
  EXPECT_DOUBLE_EQ(base.reflex.hind.g_va_f, 4.0);
  EXPECT_NEAR(probe.s.legs[kLh].force, 1.0, 1e-12);
  EXPECT_EQ(base.goal_stiffness, p.goal_stiffness);  // unscheduled keys stay
}

TEST(LocomotionController, SpeedScheduleCrawlKnotBlendsIntoTheSlowValuesBelowSSlow) {
  LocomotionParams p;
  p.speed_schedule = {.s_crawl = 0.5, .s_slow = 1.0, .s_base = 2.0, .s_fast = 0.0,
                      .values = {{"goal_damping", 0.3, 0.5}, {"turn_kp", 0.2, 0.2}}};
  p.goal_damping = 0.1;
  p.turn_kp = 0.6;
  ScheduleProbe probe(p);
  ASSERT_EQ(probe.m.scheduled.size(), 2u);
  EXPECT_DOUBLE_EQ(probe.at(0.25).goal_damping, 0.5);
  EXPECT_DOUBLE_EQ(probe.s.slow_weight, 0.0);
  EXPECT_DOUBLE_EQ(probe.s.params.turn_kp, 0.2);
  EXPECT_DOUBLE_EQ(probe.at(0.75).goal_damping, 0.4);
  EXPECT_DOUBLE_EQ(probe.s.slow_weight, 0.5);
  EXPECT_DOUBLE_EQ(probe.s.base_weight, 0.0);
  EXPECT_DOUBLE_EQ(probe.at(1.0).goal_damping, 0.3);
  EXPECT_DOUBLE_EQ(probe.at(1.5).goal_damping, 0.2);
  EXPECT_DOUBLE_EQ(probe.s.base_weight, 0.5);
  EXPECT_DOUBLE_EQ(probe.s.params.turn_kp, 0.4);
  EXPECT_DOUBLE_EQ(probe.at(3.0).goal_damping, 0.1);
  EXPECT_EQ(crawl_end(p).goal_damping, 0.5);
  EXPECT_EQ(slow_end(p).goal_damping, 0.3);

  p.speed_schedule.s_crawl = 0;  // no crawl knot: the slow values hold below s_slow
  EXPECT_DOUBLE_EQ(ScheduleProbe(p).at(0.25).goal_damping, 0.3);
}

TEST(LocomotionController, SpeedScheduleFastKnotBlendsFromTheBaseAboveSBase) {
  LocomotionParams p;
  p.speed_schedule = {.s_crawl = 0.5, .s_slow = 1.0, .s_base = 2.0, .s_fast = 4.0,
                      .values = {{"goal_damping", 0.3, 0.5, 0.7}, {"turn_kp", 0.2, 0.2, 0.6}}};
  p.goal_damping = 0.1;
  p.turn_kp = 0.6;
  ScheduleProbe probe(p);
  ASSERT_EQ(probe.m.scheduled.size(), 2u);
  EXPECT_DOUBLE_EQ(probe.at(2.0).goal_damping, 0.1);  // exactly the base at s_base
  EXPECT_DOUBLE_EQ(probe.s.fast_weight, 0.0);
  EXPECT_DOUBLE_EQ(probe.at(3.0).goal_damping, 0.4);
  EXPECT_DOUBLE_EQ(probe.s.fast_weight, 0.5);
  EXPECT_DOUBLE_EQ(probe.s.params.turn_kp, 0.6);
  EXPECT_DOUBLE_EQ(probe.at(5.0).goal_damping, 0.7);
  EXPECT_DOUBLE_EQ(probe.s.fast_weight, 1.0);
  EXPECT_DOUBLE_EQ(probe.at(1.5).goal_damping, 0.2);  // below s_base the fast knot plays no part
  EXPECT_DOUBLE_EQ(probe.at(0.25).goal_damping, 0.5);
  EXPECT_EQ(fast_end(p).goal_damping, 0.7);

  p.speed_schedule.s_fast = 0;  // no fast knot: the base holds above s_base
  ScheduleProbe off(p);
  EXPECT_DOUBLE_EQ(off.at(5.0).goal_damping, 0.1);
  EXPECT_DOUBLE_EQ(off.s.fast_weight, 0.0);
}

TEST(LocomotionController, DefaultFastKnotChangesOnlyWhatRunsAboveTheTunedWalk) {
  const LocomotionParams p;
  EXPECT_EQ(p.speed_schedule.s_fast, 2.5);
  const LocomotionParams fast = fast_end(p);
  EXPECT_NE(fast.goal_stiffness, p.goal_stiffness);
  EXPECT_NE(fast.pattern.spikes_per_unit, p.pattern.spikes_per_unit);
  ScheduleProbe probe(p);
  EXPECT_EQ(probe.at(kTunedWalkStimulus).goal_stiffness, p.goal_stiffness);
  EXPECT_DOUBLE_EQ(probe.at(4.0).goal_stiffness, fast.goal_stiffness);
  EXPECT_DOUBLE_EQ(probe.s.params.pattern.spikes_per_unit, fast.pattern.spikes_per_unit);
}

TEST(LocomotionController, SpeedScheduleOffKeepsTheBaseAtEverySpeed) {
  LocomotionParams p;
  p.speed_schedule.s_base = 0;
  const LocomotionModel m = make_locomotion_model(robot_description(), p);
  EXPECT_TRUE(m.scheduled.empty());
  LocomotionState s = make_locomotion_state(m);
  step_locomotion(m, s, standing_inputs(m, 0.1));
  EXPECT_EQ(s.params.goal_damping, p.goal_damping);
  LocomotionParams applied = s.params;
  EXPECT_EQ(*scalar_field(applied, "muscles.hind.bfp.r_knee"), *scalar_field(p, "muscles.hind.bfp.r_knee"));
}

TEST(LocomotionController, SpeedScheduleRejectsBadEntriesByName) {
  const auto message = [](const LocomotionParams& p) {
    try {
      validate(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  LocomotionParams p;
  p.speed_schedule.values.push_back({"reflex.hind.no_such_gain", 1.0});
  EXPECT_NE(message(p).find("reflex.hind.no_such_gain names no scalar"), std::string::npos) << message(p);
  p = LocomotionParams{};
  p.speed_schedule.values.push_back({"goal_damping", 0.1});
  EXPECT_NE(message(p).find("goal_damping listed twice"), std::string::npos) << message(p);
  p = LocomotionParams{};
  p.speed_schedule.s_base = 0.4;
  EXPECT_NE(message(p).find("speed_schedule.s_base"), std::string::npos) << message(p);
  p = LocomotionParams{};
  p.speed_schedule.values = {{"goal_stiffness", -2.0}};
  EXPECT_NE(message(p).find("slow end: locomotion: goal_stiffness"), std::string::npos) << message(p);
  p = LocomotionParams{};
  p.speed_schedule.values = {{"goal_stiffness", 2.0, -2.0}};
  EXPECT_NE(message(p).find("crawl end: locomotion: goal_stiffness"), std::string::npos) << message(p);
  p.speed_schedule.s_crawl = 0;  // the crawl values are not used
  EXPECT_EQ(message(p), "accepted");
  p = LocomotionParams{};
  p.speed_schedule.s_crawl = p.speed_schedule.s_slow;
  EXPECT_NE(message(p).find("speed_schedule.s_crawl"), std::string::npos) << message(p);
  p = LocomotionParams{};
  p.speed_schedule.values[0].crawl = std::nan("");
  EXPECT_NE(message(p).find("speed_schedule.crawl." + p.speed_schedule.values[0].key + ": not finite"),
            std::string::npos) << message(p);
  p = LocomotionParams{};
  p.speed_schedule.s_fast = p.speed_schedule.s_base;
  EXPECT_NE(message(p).find("speed_schedule.s_fast"), std::string::npos) << message(p);
  p.speed_schedule.s_fast = -1.0;
  EXPECT_NE(message(p).find("speed_schedule.s_fast"), std::string::npos) << message(p);
  p.speed_schedule.s_base = 0;  // the schedule off: its knots are not used
  p.speed_schedule.s_fast = 1.0;
  EXPECT_EQ(message(p), "accepted");
  p = LocomotionParams{};
  p.speed_schedule.values[0].fast = std::nan("");
  EXPECT_NE(message(p).find("speed_schedule.fast." + p.speed_schedule.values[0].key + ": not finite"),
            std::string::npos) << message(p);
  p = LocomotionParams{};
  p.speed_schedule.values = {{"goal_stiffness", 2.0, 2.0, -2.0}};
  p.speed_schedule.s_fast = 0;
  EXPECT_EQ(message(p), "accepted");  // no fast knot: the fast values are not used
  p.speed_schedule.s_fast = 3.0;
  EXPECT_NE(message(p).find("fast end: locomotion: goal_stiffness"), std::string::npos) << message(p);
}

TEST(LocomotionController, StepDoesNotAllocate) {
  const LocomotionModel m = make_locomotion_model(robot_description(), LocomotionParams{});
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, 1.5);
  step_locomotion(m, s, in);
  const long before = g_allocations.load();
  for (int k = 0; k < 500; ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      in.foot_force[i] = s.legs[i].swing ? 0.0 : 15.0;
      in.foot_contact[i] = !s.legs[i].swing;
    }
    step_locomotion(m, s, in);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(LocomotionController, DirectionTurnsHipZOneWayInStanceAndBackInSwing) {
  const auto& robot = robot_description();
  const LocomotionModel m = make_locomotion_model(robot, LocomotionParams{});
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, 0.5);
  in.direction = 0.5;
  const auto& out = step_locomotion(m, s, in);
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto hip_z = static_cast<std::size_t>(m.legs[i].hip_z);
    const double sign = (is_fore(i) ? 1.0 : -1.0) * (s.legs[i].swing ? 1.0 : -1.0);
    EXPECT_NEAR(out.joint_target[hip_z], m.q_ref[hip_z] - sign * 0.5 * m.params.turn_gain, 1e-12) << kLegNames[i];
  }
}

// Coronal walking (README): hip_x steps the foot the `lateral` way in swing and back in stance,
// the right legs' angle mirrored because their hip_x axes are.
TEST(LocomotionController, LateralStepsHipXThatWayInSwingAndBackInStanceMirroredOnTheRight) {
  const LocomotionModel m = make_locomotion_model(robot_description(), LocomotionParams{});
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, 1.0);
  in.lateral = -0.5;
  std::array<bool, kLegs> seen_swing{}, seen_stance{};
  for (int k = 0; k < 400; ++k) {
    for (std::size_t i = 0; i < kLegs; ++i) {
      in.foot_force[i] = s.legs[i].swing ? 0.0 : 15.0;
      in.foot_contact[i] = !s.legs[i].swing;
    }
    const auto& out = step_locomotion(m, s, in);
    for (std::size_t i = 0; i < kLegs; ++i) {
      const auto hip_x = static_cast<std::size_t>(m.legs[i].hip_x);
      const double sign = (s.legs[i].swing ? 1.0 : -1.0) * (is_left(i) ? 1.0 : -1.0);
      ASSERT_NEAR(out.joint_target[hip_x], m.q_ref[hip_x] - sign * 0.5 * m.params.coronal_gain, 1e-12)
          << kLegNames[i] << " tick " << k;
      (s.legs[i].swing ? seen_swing : seen_stance)[i] = true;
    }
  }
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_TRUE(seen_swing[i] && seen_stance[i]) << kLegNames[i];
  in.lateral = 0;
  const auto& straight = step_locomotion(m, s, in);
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto hip_x = static_cast<std::size_t>(m.legs[i].hip_x);
    EXPECT_DOUBLE_EQ(straight.joint_target[hip_x], m.q_ref[hip_x]) << kLegNames[i];
  }
}

TEST(LocomotionController, TurningRateFeedbackSteersAgainstAMeasuredYawRate) {
  const LocomotionModel m = make_locomotion_model(robot_description(), unscheduled());
  LocomotionState s = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, 0.5);
  // No gyro: the command alone.
  step_locomotion(m, s, in);
  EXPECT_DOUBLE_EQ(s.direction, 0.0);
  // Turning left at 0.2 rad/s while told to go straight: steer right, harder as the error lasts.
  in.yaw_rate = 0.2;
  step_locomotion(m, s, in);
  const double first = s.direction;
  EXPECT_NEAR(first, -m.params.turn_kp * 0.2 - m.params.turn_ki * 0.2 * m.params.rhythm.dt, 1e-12);
  for (int k = 0; k < 100; ++k) step_locomotion(m, s, in);
  EXPECT_LT(s.direction, first);
  // The integral is bounded (anti wind-up) and the output stays within [-1, 1].
  for (int k = 0; k < 5000; ++k) step_locomotion(m, s, in);
  EXPECT_NEAR(s.turn_integral * m.params.turn_ki, -m.params.turn_integral_limit, 1e-9);
  EXPECT_DOUBLE_EQ(s.direction, std::max(-1.0, -m.params.turn_kp * 0.2 - m.params.turn_integral_limit));
  // Off when both gains are 0.
  LocomotionParams off = unscheduled();
  off.turn_kp = off.turn_ki = 0;
  const LocomotionModel m_off = make_locomotion_model(robot_description(), off);
  LocomotionState s_off = make_locomotion_state(m_off);
  step_locomotion(m_off, s_off, in);
  EXPECT_DOUBLE_EQ(s_off.direction, 0.0);
}

TEST(LocomotionController, StateCopyReplaysBitIdentically) {
  const LocomotionModel m = make_locomotion_model(robot_description(), LocomotionParams{});
  LocomotionState a = make_locomotion_state(m);
  LocomotionInputs in = standing_inputs(m, 1.2);
  for (int k = 0; k < 300; ++k) step_locomotion(m, a, in);
  LocomotionState b = a;
  for (int k = 0; k < 300; ++k) {
    step_locomotion(m, a, in);
    step_locomotion(m, b, in);
  }
  EXPECT_EQ(a.outputs.joint_target, b.outputs.joint_target);
  EXPECT_EQ(a.rhythm.x, b.rhythm.x);
}

TEST(LocomotionController, CheckInputsNamesTheBadField) {
  const LocomotionModel m = make_locomotion_model(robot_description(), LocomotionParams{});
  LocomotionInputs in = standing_inputs(m, 1.0);
  in.joint_position[3] = std::nan("");
  InputCheck c = check_inputs(m, in);
  EXPECT_EQ(c.status, InputStatus::kNotFinite);
  EXPECT_STREQ(c.field, "joint_position");
  EXPECT_EQ(c.index, 3);
  in = standing_inputs(m, -0.1);
  EXPECT_EQ(check_inputs(m, in).status, InputStatus::kOutOfRange);
  in = standing_inputs(m, 1.0);
  in.nociceptor[2] = 2;
  c = check_inputs(m, in);
  EXPECT_EQ(c.status, InputStatus::kOutOfRange);
  EXPECT_EQ(c.index, 2);
  in = standing_inputs(m, 1.0);
  in.lateral = 1.5;
  c = check_inputs(m, in);
  EXPECT_EQ(c.status, InputStatus::kOutOfRange);
  EXPECT_STREQ(c.field, "lateral");
  in.lateral = std::nan("");
  EXPECT_EQ(check_inputs(m, in).status, InputStatus::kNotFinite);
  in.lateral = 0;
  in.joint_position.pop_back();
  EXPECT_EQ(check_inputs(m, in).status, InputStatus::kWrongSize);
}

TEST(LocomotionConfig, DefaultsRoundTripAndOverride) {
  const LocomotionParams p = locomotion_params_from_string(
      "rhythm:\n  tau: 1.1\nreflex:\n  hind:\n    g_va_y: 0.5\nservo_reference: posture\n",
      "loco.yaml");
  EXPECT_DOUBLE_EQ(p.rhythm.tau, 1.1);
  EXPECT_DOUBLE_EQ(p.reflex.hind.g_va_y, 0.5);
  EXPECT_EQ(p.servo_reference, ServoReference::kPosture);
  EXPECT_EQ(p.rhythm.w_rg, default_rhythm_params().w_rg);
  EXPECT_DOUBLE_EQ(p.limb.hind[kVa].muscle.f_max, default_limb_params().hind[kVa].muscle.f_max);
}

TEST(LocomotionConfig, ShippedFileEqualsTheDefaults) {
  const LocomotionParams file = load_locomotion_params(FELIS_LOCOMOTION_CONFIG);
  const LocomotionParams def;
  EXPECT_EQ(node::to_yaml(node::load_params(locomotion_param_schema(), FELIS_LOCOMOTION_CONFIG)),
            node::to_yaml(node::defaults(locomotion_param_schema())));
  EXPECT_EQ(file.rhythm.w_rg, def.rhythm.w_rg);
  EXPECT_DOUBLE_EQ(file.reflex.fore.g_se_f, def.reflex.fore.g_se_f);
}

TEST(LocomotionConfig, SpeedScheduleReadsSlowValuesAndRejectsUnscheduledKeys) {
  const LocomotionParams p = locomotion_params_from_string(
      "speed_schedule:\n  s_crawl: 0.25\n  s_slow: 0.75\n  s_fast: 3.5\n  slow:\n    goal_damping: 0.125\n"
      "  crawl:\n    goal_damping: 0.0625\n  fast:\n    goal_damping: 0.25\n", "s.yaml");
  EXPECT_EQ(p.speed_schedule.s_crawl, 0.25);
  EXPECT_EQ(p.speed_schedule.s_slow, 0.75);
  EXPECT_EQ(p.speed_schedule.s_fast, 3.5);
  bool found = false;
  for (const auto& v : p.speed_schedule.values) {
    if (v.key == "goal_damping") {
      found = true;
      EXPECT_EQ(v.slow, 0.125);
      EXPECT_EQ(v.crawl, 0.0625);
      EXPECT_EQ(v.fast, 0.25);
    }
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(slow_end(p).goal_damping, 0.125);
  EXPECT_EQ(crawl_end(p).goal_damping, 0.0625);
  EXPECT_THROW(locomotion_params_from_string("speed_schedule:\n  slow:\n    rhythm:\n      tau: 2.0\n", "s.yaml"),
               node::ConfigError);
  try {
    locomotion_params_from_string("speed_schedule:\n  s_slow: 2.5\n", "s.yaml");
    ADD_FAILURE() << "accepted s_slow above s_base";
  } catch (const node::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("speed_schedule.s_base"), std::string::npos) << e.what();
  }
}

TEST(LocomotionConfig, RVectorFillsTable32) {
  std::string yaml = "rhythm:\n  r: [1";
  for (int n = 2; n <= 23; ++n) yaml += ", " + std::to_string(0.1 * n);
  yaml += "]\n";
  const LocomotionParams p = locomotion_params_from_string(yaml, "r.yaml");
  EXPECT_DOUBLE_EQ(p.rhythm.w_rg[0][1], 0.2);  // r_1 = 1: A = neuron 1 (0-based), w(1, A) = r_2
  EXPECT_DOUBLE_EQ(p.rhythm.w_fr[3][0], 1.1);  // r_11
}

TEST(LocomotionConfig, ErrorsNameFileAndLine) {
  try {
    locomotion_params_from_string("rhythm:\n  tau: 1.2\n  gamma_ref: 1.5\n", "bad.yaml");
    FAIL();
  } catch (const node::ConfigError& e) {
    EXPECT_EQ(e.line, 3);
    EXPECT_NE(std::string(e.what()).find("bad.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gamma_ref"), std::string::npos) << e.what();
  }
  try {
    locomotion_params_from_string("rhythm:\n  r: [1, 2, 3]\n", "short.yaml");
    FAIL();
  } catch (const node::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("short.yaml:2"), std::string::npos) << e.what();
  }
  try {
    locomotion_params_from_string("min_swing_time: 0.5\nmax_swing_time: 0.3\n", "x.yaml");
    FAIL();
  } catch (const node::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("max_swing_time"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace felis::locomotion
