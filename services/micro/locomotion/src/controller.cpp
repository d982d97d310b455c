#include "felis/locomotion/controller.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace felis::locomotion {
namespace {

void positive(double v, const char* field) {
  if (!std::isfinite(v) || v <= 0) {
    throw std::invalid_argument(std::string("locomotion: ") + field + ": " + std::to_string(v) +
                                " (expected > 0)");
  }
}

// F_leg^A, F_leg^B, F_leg^C of App. B.1 for leg i (hind: contralateral hind, ipsilateral fore,
// contralateral fore; fore: the mirrored roles).
std::array<std::size_t, 3> reflex_partners(std::size_t i) {
  return {contralateral(i), ipsilateral(i), diagonal(i)};
}

// Scheduled fields are byte offsets into LocomotionParams, so a copied state needs no fix-up.
double& field_at(LocomotionParams& p, std::ptrdiff_t offset) {
  return *reinterpret_cast<double*>(reinterpret_cast<char*>(&p) + offset);
}

// The scheduled values beside the base, by their config prefix.
constexpr std::pair<double ScheduledValue::*, const char*> kScheduleEnds[] = {
    {&ScheduledValue::slow, "slow"}, {&ScheduledValue::crawl, "crawl"}, {&ScheduledValue::fast, "fast"}};

void validate_schedule(const LocomotionParams& p) {
  const SpeedSchedule& sch = p.speed_schedule;
  if (!std::isfinite(sch.s_slow) || sch.s_slow < 0) {
    throw std::invalid_argument("locomotion: speed_schedule.s_slow: " + std::to_string(sch.s_slow) +
                                " (expected >= 0)");
  }
  if (!std::isfinite(sch.s_crawl) || sch.s_crawl < 0 || (sch.s_crawl > 0 && sch.s_crawl >= sch.s_slow)) {
    throw std::invalid_argument("locomotion: speed_schedule.s_crawl: " + std::to_string(sch.s_crawl) +
                                " (expected < s_slow " + std::to_string(sch.s_slow) + ", or 0: off)");
  }
  if (!std::isfinite(sch.s_base) || (sch.s_base != 0 && sch.s_base <= sch.s_slow)) {
    throw std::invalid_argument("locomotion: speed_schedule.s_base: " + std::to_string(sch.s_base) +
                                " (expected > s_slow " + std::to_string(sch.s_slow) + ", or 0: off)");
  }
  // s_base 0 turns the whole schedule off, the fast knot with it.
  if (!std::isfinite(sch.s_fast) || sch.s_fast < 0 || (sch.s_base > 0 && sch.s_fast > 0 && sch.s_fast <= sch.s_base)) {
    throw std::invalid_argument("locomotion: speed_schedule.s_fast: " + std::to_string(sch.s_fast) +
                                " (expected > s_base " + std::to_string(sch.s_base) + ", or 0: off)");
  }
  LocomotionParams probe = p;
  for (std::size_t k = 0; k < sch.values.size(); ++k) {
    const ScheduledValue& v = sch.values[k];
    if (scalar_field(probe, v.key) == nullptr) {
      throw std::invalid_argument("locomotion: speed_schedule: " + v.key + " names no scalar parameter");
    }
    for (const auto& [end, name] : kScheduleEnds) {
      if (!std::isfinite(v.*end)) {
        throw std::invalid_argument(std::string("locomotion: speed_schedule.") + name + "." + v.key + ": not finite");
      }
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (sch.values[j].key == v.key) {
        throw std::invalid_argument("locomotion: speed_schedule: " + v.key + " listed twice");
      }
    }
  }
  if (sch.values.empty()) return;
  const auto validate_end = [&p](LocomotionParams (*end)(const LocomotionParams&), const char* name) {
    try {
      validate(end(p));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("speed_schedule, ") + name + " end: " + e.what());
    }
  };
  validate_end(slow_end, "slow");
  if (sch.s_crawl > 0) validate_end(crawl_end, "crawl");
  if (sch.s_base > 0 && sch.s_fast > 0) validate_end(fast_end, "fast");
}

LocomotionParams scheduled_end(const LocomotionParams& params, double ScheduledValue::*end) {
  LocomotionParams p = params;
  p.speed_schedule.s_base = 0;
  p.speed_schedule.s_fast = 0;
  p.speed_schedule.values.clear();
  for (const ScheduledValue& v : params.speed_schedule.values) {
    if (double* x = scalar_field(p, v.key)) *x = v.*end;
  }
  return p;
}

}  // namespace

std::vector<ScheduledValue> default_slow_values() {
  return {
      {"pattern.spikes_per_unit", 19.663579608272467, 30.12440531424003, 10.473952784190876},
      {"reflex.hind.g_bfa_f", 1.8142239396291069, 3.1744082165638376, 1.23352235279798},
      {"reflex.hind.c_bfp_st", 0.8567003281981848, 0.020582560015156348, 0.5370961610333091},
      {"reflex.hind.g_bfp_f_st", 0.38540771394168094, 0.6079374355476347, 4.575719998313281},
      {"reflex.hind.g_va_f", 1.0467983042876208, 1.1004020262863037, 0.9388375081622439},
      {"reflex.hind.g_va_fplus", 1.7595668417445016, 0.7219249640053699, 1.3093652866024437},
      {"reflex.hind.g_ip_y", 0.19260193612442103, 0.6062458599318952, 0.580927707769443},
      {"reflex.hind.g_va_y", 1.4947164801701804, 0.38572295184280847, 0.3109890318519727},
      {"reflex.hind.c_va", 0.3439340251933561, 0.41562745718853, 0.21013615558652612},
      {"reflex.hind.g_bfp_y", 0.3095936058389093, 0.918697897003837, 0.33497105910315533},
      {"reflex.fore.g_sf_f", 1.6567478372108062, 2.432312206662318, 8.430934451588543},
      {"reflex.fore.g_sf_fa", 3.7074087132695754, 2.853738716287873, 2.1075574589468613},
      {"reflex.fore.c_ee", 0.3508275177363215, 0.27076791740980055, 0.4722130489097909},
      {"reflex.fore.g_ee_y", 0.4275269549370386, 0.2870108347610795, 0.48266790699633816},
      {"reflex.fore.g_ef_y", 0.24621816733946897, 0.08624575457049206, 0.4216119170317356},
      {"muscles.hind.ip.l_opt", 0.07531338834904913, 0.07899107805512354, 0.0742733392860969},
      {"muscles.hind.bfa.l_opt", 0.07531338834904913, 0.07899107805512354, 0.0742733392860969},
      {"muscles.hind.bfp.l_opt", 0.07531338834904913, 0.07899107805512354, 0.0742733392860969},
      {"muscles.hind.va.l_opt", 0.07531338834904913, 0.07899107805512354, 0.0742733392860969},
      {"muscles.hind.bfp.r_knee", 0.018469333557362955, 0.01866774349443922, 0.026343300621748028},
      {"muscles.fore.sf.l_opt", 0.04958215877895168, 0.05537775504796141, 0.033605382280409477},
      {"muscles.fore.se.l_opt", 0.04958215877895168, 0.05537775504796141, 0.033605382280409477},
      {"muscles.fore.ee.l_opt", 0.04958215877895168, 0.05537775504796141, 0.033605382280409477},
      {"muscles.fore.ef.l_opt", 0.04958215877895168, 0.05537775504796141, 0.033605382280409477},
      {"max_swing_time", 0.44652471981044656, 0.4575392415649875, 0.2701456972667729},
      {"load_share", 0.48927597823305197, 0.25328322364225836, 0.38850497344367235},
      {"load_filter_time", 0.04867667860747865, 0.009115655286428322, 0.011394421223599708},
      {"goal_stiffness", 16.702078530579467, 12.261253509002731, 4.255602445204421},
      {"goal_damping", 0.29586177004543757, 0.2860999877384872, 0.017937145972448706},
      {"turn_kp", 0.3, 0.3, 0.3},
      {"turn_ki", 0.6, 0.6, 0.6},
  };
}

LocomotionParams slow_end(const LocomotionParams& params) {
  return scheduled_end(params, &ScheduledValue::slow);
}

LocomotionParams crawl_end(const LocomotionParams& params) {
  return scheduled_end(params, &ScheduledValue::crawl);
}

LocomotionParams fast_end(const LocomotionParams& params) {
  return scheduled_end(params, &ScheduledValue::fast);
}

void validate(const LocomotionParams& p) {
  validate(p.rhythm);
  validate(p.pattern);
  validate(p.reflex);
  validate(p.limb);
  if (!std::isfinite(p.touchdown_force) || p.touchdown_force < 0) {
    throw std::invalid_argument("locomotion: touchdown_force: " +
                                std::to_string(p.touchdown_force) + " (expected >= 0)");
  }
  positive(p.min_swing_time, "min_swing_time");
  if (!std::isfinite(p.swing_release) || p.swing_release < 0 || p.swing_release >= 1) {
    throw std::invalid_argument("locomotion: swing_release: " + std::to_string(p.swing_release) +
                                " (expected in [0, 1))");
  }
  positive(p.max_swing_time, "max_swing_time");
  if (p.max_swing_time <= p.min_swing_time) {
    throw std::invalid_argument("locomotion: max_swing_time: " + std::to_string(p.max_swing_time) +
                                " (expected > min_swing_time " + std::to_string(p.min_swing_time) +
                                ")");
  }
  if (!std::isfinite(p.coronal_gain)) throw std::invalid_argument("locomotion: coronal_gain: not finite");
  if (!std::isfinite(p.turn_gain) || !std::isfinite(p.turn_gain_injured)) {
    throw std::invalid_argument("locomotion: turn_gain, turn_gain_injured: not finite");
  }
  for (const auto& [v, name] : {std::pair{p.turn_kp, "turn_kp"}, std::pair{p.turn_ki, "turn_ki"},
                                std::pair{p.turn_kp_injured, "turn_kp_injured"},
                                std::pair{p.turn_ki_injured, "turn_ki_injured"},
                                std::pair{p.turn_integral_limit, "turn_integral_limit"}}) {
    if (!std::isfinite(v) || v < 0) {
      throw std::invalid_argument(std::string("locomotion: ") + name + ": " + std::to_string(v) + " (expected >= 0)");
    }
  }
  positive(p.load_share, "load_share");
  if (!std::isfinite(p.load_filter_time) || p.load_filter_time < 0) {
    throw std::invalid_argument("locomotion: load_filter_time: " +
                                std::to_string(p.load_filter_time) + " (expected >= 0)");
  }
  if (!std::isfinite(p.reference_stiffness) || p.reference_stiffness < 0) {
    throw std::invalid_argument("locomotion: reference_stiffness: " +
                                std::to_string(p.reference_stiffness) + " (expected >= 0)");
  }
  if (!std::isfinite(p.goal_stiffness) || p.goal_stiffness < 0) {
    throw std::invalid_argument("locomotion: goal_stiffness: " + std::to_string(p.goal_stiffness) +
                                " (expected >= 0; 0 = the servo's stiffness)");
  }
  if (!std::isfinite(p.goal_damping) || p.goal_damping < 0) {
    throw std::invalid_argument("locomotion: goal_damping: " + std::to_string(p.goal_damping) +
                                " (expected >= 0)");
  }
  if (!std::isfinite(p.body_weight) || p.body_weight < 0) {
    throw std::invalid_argument("locomotion: body_weight: " + std::to_string(p.body_weight) +
                                " (expected >= 0; 0 = from the description)");
  }
  validate_schedule(p);
}

LocomotionModel make_locomotion_model(const robot::RobotDescription& robot,
                                      const LocomotionParams& params) {
  validate(params);
  LocomotionModel m;
  m.params = params;
  const auto& joints = robot.joints();
  m.joint_count = joints.size();
  for (std::size_t i = 0; i < kLegs; ++i) {
    const std::string leg = kLegNames[i];
    m.legs[i].hip_y = robot.joint_index(leg + "_hip_y");
    m.legs[i].hip_x = robot.joint_index(leg + "_hip_x");
    m.legs[i].hip_z = robot.joint_index(leg + "_hip_z");
    m.legs[i].knee = robot.joint_index(leg + "_knee");
  }
  m.q_ref = robot.posture(params.posture).positions;
  m.servo_stiffness.resize(m.joint_count);
  m.lower.resize(m.joint_count);
  m.upper.resize(m.joint_count);
  m.muscle_driven.assign(m.joint_count, false);
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    const robot::ServoModel& s = robot.servo_of(static_cast<int>(j));
    m.servo_stiffness[j] = s.stall_torque * (s.position_p_gain / 128.0) *
                           (s.resolution / (2.0 * std::numbers::pi)) / s.pwm_limit;
    m.lower[j] = joints[j].limits.lower;
    m.upper[j] = joints[j].limits.upper;
  }
  for (const auto& l : m.legs) {
    m.muscle_driven[static_cast<std::size_t>(l.hip_y)] = true;
    m.muscle_driven[static_cast<std::size_t>(l.knee)] = true;
  }
  double mass = 0;
  for (const auto& link : robot.links()) mass += link.inertial.mass;
  m.body_weight = params.body_weight > 0 ? params.body_weight : mass * 9.81;
  if (params.speed_schedule.s_base > 0) {
    const bool crawl = params.speed_schedule.s_crawl > 0;
    const bool fast = params.speed_schedule.s_fast > 0;
    LocomotionParams base = params;
    for (const ScheduledValue& v : params.speed_schedule.values) {
      double* x = scalar_field(base, v.key);
      const double at_crawl = crawl ? v.crawl : v.slow;
      const double at_fast = fast ? v.fast : *x;
      if (*x == v.slow && at_crawl == v.slow && at_fast == *x) continue;
      m.scheduled.push_back(
          {reinterpret_cast<char*>(x) - reinterpret_cast<char*>(&base), at_crawl, v.slow, *x, at_fast});
    }
  }
  return m;
}

InputCheck check_inputs(const LocomotionModel& m, const LocomotionInputs& in) {
  if (!std::isfinite(in.speed_stimulus)) return {InputStatus::kNotFinite, "speed_stimulus", -1};
  if (in.speed_stimulus < 0) return {InputStatus::kOutOfRange, "speed_stimulus", -1};
  if (!std::isfinite(in.direction)) return {InputStatus::kNotFinite, "direction", -1};
  if (std::abs(in.direction) > 1) return {InputStatus::kOutOfRange, "direction", -1};
  if (!std::isfinite(in.lateral)) return {InputStatus::kNotFinite, "lateral", -1};
  if (std::abs(in.lateral) > 1) return {InputStatus::kOutOfRange, "lateral", -1};
  if (!std::isfinite(in.turning_rate)) return {InputStatus::kNotFinite, "turning_rate", -1};
  if (std::isinf(in.yaw_rate)) return {InputStatus::kNotFinite, "yaw_rate", -1};
  if (in.joint_position.size() != m.joint_count) {
    return {InputStatus::kWrongSize, "joint_position", -1};
  }
  if (in.joint_velocity.size() != m.joint_count) {
    return {InputStatus::kWrongSize, "joint_velocity", -1};
  }
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (!std::isfinite(in.joint_position[j])) {
      return {InputStatus::kNotFinite, "joint_position", static_cast<int>(j)};
    }
    if (!std::isfinite(in.joint_velocity[j])) {
      return {InputStatus::kNotFinite, "joint_velocity", static_cast<int>(j)};
    }
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    const int ii = static_cast<int>(i);
    if (!std::isfinite(in.foot_force[i])) return {InputStatus::kNotFinite, "foot_force", ii};
    if (!std::isfinite(in.nociceptor[i])) return {InputStatus::kNotFinite, "nociceptor", ii};
    if (in.nociceptor[i] < 0 || in.nociceptor[i] > 1) {
      return {InputStatus::kOutOfRange, "nociceptor", ii};
    }
    for (std::size_t k = 0; k < 4; ++k) {
      if (!std::isfinite(in.l_ct[i][k])) return {InputStatus::kNotFinite, "l_ct", ii};
      if (!std::isfinite(in.c_rt[i][k])) return {InputStatus::kNotFinite, "c_rt", ii};
    }
  }
  if (!std::isfinite(in.roll) || !std::isfinite(in.pitch)) {
    return {InputStatus::kNotFinite, "roll/pitch", -1};
  }
  return {};
}

LocomotionState make_locomotion_state(const LocomotionModel& m) {
  LocomotionState s;
  s.params = m.params;
  s.outputs.joint_target.assign(m.joint_count, 0.0);
  s.outputs.joint_torque.assign(m.joint_count, 0.0);
  reset_locomotion(m, s, m.q_ref);
  return s;
}

LocomotionInputs make_locomotion_inputs(const LocomotionModel& m) {
  LocomotionInputs in;
  in.joint_position = m.q_ref;
  in.joint_velocity.assign(m.joint_count, 0.0);
  return in;
}

void reset_locomotion(const LocomotionModel& m, LocomotionState& s,
                      const std::vector<double>& q) {
  if (q.size() != m.joint_count) {
    throw std::invalid_argument("reset_locomotion: joint_position has " + std::to_string(q.size()) +
                                " entries (expected " + std::to_string(m.joint_count) + ")");
  }
  s.rhythm = initial_rhythm_state(m.params.rhythm);
  s.pattern = PatternState{};
  s.time = 0;
  s.ticks = 0;
  s.turn_integral = 0;
  s.direction = 0;
  s.last_onset.fill(0.0);
  s.cycle_period.fill(0.0);
  for (std::size_t i = 0; i < kLegs; ++i) {
    const bool fore = is_fore(i);
    LegSnapshot& leg = s.legs[i];
    leg = LegSnapshot{};
    leg.muscle_count = muscle_count(fore);
    const auto& lj = m.legs[i];
    const double dq_hip = q[lj.hip_y] - m.q_ref[lj.hip_y];
    const double dq_knee = q[lj.knee] - m.q_ref[lj.knee];
    for (std::size_t k = 0; k < leg.muscle_count; ++k) {
      const MuscleSpec& spec = muscle_spec(m.params.limb, fore, k);
      leg.muscles[k] = initial_muscle_state(spec.muscle, muscle_tendon_length(spec, dq_hip, dq_knee));
    }
  }
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    s.outputs.joint_target[j] = std::clamp(q[j], m.lower[j], m.upper[j]);
    s.outputs.joint_torque[j] = 0.0;
  }
}

const LocomotionOutputs& step_locomotion(const LocomotionModel& m, LocomotionState& s,
                                         const LocomotionInputs& in) {
  assert(check_inputs(m, in).ok());
  if (!m.scheduled.empty()) {
    const SpeedSchedule& sch = m.params.speed_schedule;
    const double speed = in.speed_stimulus;
    s.base_weight = std::clamp((speed - sch.s_slow) / (sch.s_base - sch.s_slow), 0.0, 1.0);
    s.slow_weight =
        sch.s_crawl > 0 ? std::clamp((speed - sch.s_crawl) / (sch.s_slow - sch.s_crawl), 0.0, 1.0) : 1.0;
    s.fast_weight =
        sch.s_fast > 0 ? std::clamp((speed - sch.s_base) / (sch.s_fast - sch.s_base), 0.0, 1.0) : 0.0;
    // Exactly the slow (base) values at s_slow (s_base), so that the slow walk (the tuned walk)
    // does not depend on the crawl (fast) knot.
    for (const auto& f : m.scheduled) {
      field_at(s.params, f.offset) = s.fast_weight > 0   ? f.base + s.fast_weight * (f.fast - f.base)
                                     : s.base_weight > 0 ? f.slow + s.base_weight * (f.base - f.slow)
                                     : s.slow_weight < 1 ? f.crawl + s.slow_weight * (f.slow - f.crawl)
                                                         : f.slow;
    }
  }
  const LocomotionParams& p = s.params;
  const double dt = p.rhythm.dt;
  const double load_unit = p.load_share * m.body_weight;  // F_j = force / load_unit (load_share scheduled)

  // Afferents of this tick: F_j over the leg's load unit, S_j from the swing state of last tick.
  RhythmInputs rg_in;
  rg_in.speed_stimulus = in.speed_stimulus;
  rg_in.nociceptor = in.nociceptor;
  for (std::size_t i = 0; i < kLegs; ++i) {
    const double load = std::max(in.foot_force[i], 0.0) / load_unit;
    s.legs[i].force += (load - s.legs[i].force) * dt / (p.load_filter_time + dt);
    rg_in.force[i] = s.legs[i].force;
    rg_in.swing[i] = s.legs[i].swing ? 1.0 : 0.0;
  }
  s.direction = in.direction;
  // A weak leg turns the robot steadily (Th. 3.2.3.2): the nociceptor retunes the heading hold.
  const double nociception = *std::max_element(in.nociceptor.begin(), in.nociceptor.end());
  const auto injured = [nociception](double healthy, double hurt) { return healthy + nociception * (hurt - healthy); };
  const double kp = injured(p.turn_kp, p.turn_kp_injured), ki = injured(p.turn_ki, p.turn_ki_injured);
  const double turn_gain = injured(p.turn_gain, p.turn_gain_injured);
  if (std::isfinite(in.yaw_rate) && (kp > 0 || ki > 0)) {
    const double e = in.turning_rate - in.yaw_rate;
    if (ki > 0) {
      const double limit = p.turn_integral_limit / ki;
      s.turn_integral = std::clamp(s.turn_integral + e * dt, -limit, limit);
    }
    s.direction = std::clamp(in.direction + kp * e + ki * s.turn_integral, -1.0, 1.0);
  }
  step_rhythm(p.rhythm, s.rhythm, rg_in);  // Eq. 3.15-3.19
  PatternInputs pf_in;
  pf_in.c_rt = in.c_rt;
  step_pattern(p.pattern, s.pattern, s.rhythm, pf_in);  // Eq. 3.27-3.28
  s.time += dt;
  ++s.ticks;

  for (std::size_t i = 0; i < kLegs; ++i) {
    LegSnapshot& leg = s.legs[i];
    // Swing from the RG burst onset (p_i starts the PF neurons, Th. 3.2.1) to touchdown.
    if (s.rhythm.burst_onset[i]) {
      if (s.last_onset[i] > 0) s.cycle_period[i] = s.time - s.last_onset[i];
      s.last_onset[i] = s.time;
      leg.swing = true;
      leg.swing_time = 0;
      leg.pf_peaked = false;
    } else if (leg.swing) {
      leg.swing_time += dt;
      const auto& theta = s.pattern.activation[i];
      const double theta_max = *std::max_element(theta.begin(), theta.end());
      if (theta_max > p.swing_release) leg.pf_peaked = true;
      const bool released =
          p.swing_release <= 0 || (leg.pf_peaked && theta_max < p.swing_release);
      const bool touchdown = in.foot_force[i] >= p.touchdown_force || in.foot_contact[i];
      if ((touchdown && released && leg.swing_time >= p.min_swing_time) ||
          leg.swing_time >= p.max_swing_time) {
        leg.swing = false;
        leg.swing_time = 0;
      }
    }
    leg.phase = s.cycle_period[i] > 0
                    ? std::fmod((s.time - s.last_onset[i]) / s.cycle_period[i], 1.0)
                    : 0.0;

    const bool fore = is_fore(i);
    const auto& lj = m.legs[i];
    const double dq_hip = in.joint_position[lj.hip_y] - m.q_ref[lj.hip_y];
    const double dq_knee = in.joint_position[lj.knee] - m.q_ref[lj.knee];
    ReflexInputs rin;
    rin.swing = leg.swing;
    const auto partners = reflex_partners(i);
    rin.f_leg = leg.force;
    rin.f_a = s.legs[partners[0]].force;
    rin.f_b = s.legs[partners[1]].force;
    rin.f_c = s.legs[partners[2]].force;
    rin.y = s.pattern.activation[i];
    rin.l_ct = in.l_ct[i];
    for (std::size_t k = 0; k < leg.muscle_count; ++k) {
      const MuscleSpec& spec = muscle_spec(p.limb, fore, k);
      rin.stretch[k] = leg.muscles[k].l_ce - spec.muscle.l_opt;
      rin.force[k] = leg.muscles[k].force / spec.muscle.f_max;
    }
    std::array<double, kMaxMuscles> stim{};
    if (fore) {
      const auto f = fore_stimulation(p.reflex, rin);  // Eq. B.9-B.14 / 3.33-3.38
      std::copy(f.begin(), f.end(), stim.begin());
    } else {
      const auto h = hind_stimulation(p.reflex, rin);  // Eq. B.1-B.4 / 3.29-3.32
      std::copy(h.begin(), h.end(), stim.begin());
    }
    double tau_hip = 0, tau_knee = 0;
    for (std::size_t k = 0; k < leg.muscle_count; ++k) {
      const MuscleSpec& spec = muscle_spec(p.limb, fore, k);
      step_muscle(spec.muscle, leg.muscles[k], stim[k],
                  muscle_tendon_length(spec, dq_hip, dq_knee), dt, p.limb.muscle_substeps);
      tau_hip += spec.r_hip * leg.muscles[k].force;
      tau_knee += spec.r_knee * leg.muscles[k].force;
    }
    leg.torque_hip = tau_hip;
    leg.torque_knee = tau_knee;

    // Th. 3.3.6.3: muscle torque to a position goal through the servo's loop stiffness.
    const auto target = [&](int j, double tau) {
      const auto ju = static_cast<std::size_t>(j);
      const double q = in.joint_position[ju];
      const double k_goal = p.goal_stiffness > 0 ? p.goal_stiffness : m.servo_stiffness[ju];
      double goal = m.q_ref[ju] + (tau - p.goal_damping * in.joint_velocity[ju]) / k_goal;
      if (p.servo_reference == ServoReference::kMeasured) {
        goal = q + (tau + p.reference_stiffness * (m.q_ref[ju] - q)) / m.servo_stiffness[ju];
      }
      s.outputs.joint_torque[ju] = tau;
      s.outputs.joint_target[ju] = std::clamp(goal, m.lower[ju], m.upper[ju]);
    };
    target(lj.hip_y, tau_hip);
    target(lj.knee, tau_knee);
    const auto hold = [&](int j, double offset) {
      const auto ju = static_cast<std::size_t>(j);
      s.outputs.joint_torque[ju] = 0;
      s.outputs.joint_target[ju] = std::clamp(m.q_ref[ju] + offset, m.lower[ju], m.upper[ju]);
    };
    // Coronal walking (README): the right legs' hip_x axes are the left legs' mirrored, so the
    // right legs take the opposite angle for the feet to step the same way.
    const bool right = !is_left(i);
    hold(lj.hip_x, p.coronal_gain * in.lateral * (leg.swing ? 1.0 : -1.0) * (right ? -1.0 : 1.0));
    // Turning (README): the hips turn one way in swing and back in stance, so the stance legs
    // rotate the body (fore and hind feet sit on opposite sides of their hip_z axes).
    const double side = p.turn_antisymmetric && right ? -1.0 : 1.0;
    hold(lj.hip_z, -turn_gain * s.direction * (fore ? 1.0 : -1.0) * (leg.swing ? 1.0 : -1.0) * side);
  }
  return s.outputs;
}

}  // namespace felis::locomotion
