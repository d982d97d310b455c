#include "felis/tools/locomotion_episode.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "felis/sim/worlds.h"

namespace felis::tools {
namespace loco = felis::locomotion;

const char* to_string(WorldKind kind) { return kind == WorldKind::kRough ? "rough" : "flat"; }

bool parse_world_kind(const std::string& name, WorldKind* out) {
  if (name == "flat") {
    *out = WorldKind::kFlat;
  } else if (name == "rough") {
    *out = WorldKind::kRough;
  } else {
    return false;
  }
  return true;
}

sim::World make_world(const WorldSpec& spec) {
  if (spec.kind == WorldKind::kFlat) return sim::flat_world();
  sim::RoughTerrainParams p;
  p.seed = spec.seed;
  p.amplitude = spec.amplitude;
  p.size = spec.length + 2.0;
  p.center_x = 0.5 * p.size - 2.0;
  return sim::rough_world(p);
}

double StimulusSchedule::at(double t) const { return std::max(0.0, start + ramp * t); }

std::size_t TickView::plant_leg(std::size_t locomotion_leg) const {
  const auto& legs = plant.robot().legs();
  for (std::size_t k = 0; k < legs.size(); ++k) {
    if (legs[k].name == loco::kLegNames[locomotion_leg]) return k;
  }
  throw std::out_of_range(std::string("robot has no leg ") + loco::kLegNames[locomotion_leg]);
}

namespace {

void check(const EpisodeSpec& spec) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("EpisodeSpec: " + what); };
  if (!(spec.seconds > 0) || !std::isfinite(spec.seconds)) fail("seconds must be > 0");
  if (!(spec.settle >= 0) || !std::isfinite(spec.settle)) fail("settle must be >= 0");
  if (spec.world.kind == WorldKind::kRough && !(spec.world.length >= 1 && spec.world.length <= 198)) {
    fail("world.length must be in [1, 198] m");
  }
  if (!std::isfinite(spec.stimulus.start) || !std::isfinite(spec.stimulus.ramp)) {
    fail("stimulus must be finite");
  }
  if (spec.injury) {
    if (spec.injury->leg >= loco::kLegs) fail("injury.leg must be 0..3 (lf, rf, lh, rh)");
    if (!std::isfinite(spec.injury->time)) fail("injury.time must be finite");
    if (spec.injury->mode == sim::InjuryMode::kWeak &&
        !(spec.injury->factor > 0 && spec.injury->factor < 1)) {
      fail("injury.factor must be in (0, 1) for a weak leg");
    }
  }
}

long settle_ticks(const EpisodeSpec& spec) {
  return std::lround(spec.settle / spec.params.rhythm.dt);
}

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

// The episode proper, from a plant standing settled at the controller start.
EpisodeResult run_settled(sim::Plant& plant, const EpisodeSpec& spec, const TickObserver& observer) {
  const robot::RobotDescription& robot = plant.robot();
  const loco::LocomotionModel model = loco::make_locomotion_model(robot, spec.params);
  loco::LocomotionState state = loco::make_locomotion_state(model);
  loco::LocomotionInputs in = loco::make_locomotion_inputs(model);
  const std::array<std::size_t, loco::kLegs> plant_leg = leg_indices(robot);
  auto commands = plant.commands();
  const double dt = model.params.rhythm.dt;

  EpisodeResult r;
  const auto& s0 = plant.state();
  r.start = s0.base.position;
  r.start_yaw = yaw_of(s0.base.orientation);
  const double c = std::cos(r.start_yaw), sn = std::sin(r.start_yaw);
  const auto in_heading_frame = [&](const Eigen::Vector3d& d, double* sagittal, double* frontal) {
    *sagittal = c * d.x() + sn * d.y();
    *frontal = -sn * d.x() + c * d.y();
  };
  Eigen::Vector3d v_prev = s0.base.linear_velocity;
  Eigen::Vector3d injury_position = r.start;
  double yaw_prev = r.start_yaw, yaw_total = 0, accel_sum = 0;
  const long ticks = std::lround(spec.seconds / dt);
  if (spec.record_gait) r.recording.reserve(static_cast<std::size_t>(ticks));

  for (long k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (spec.injury && !r.injured && t >= spec.injury->time - 1e-9) {
      plant.injure(static_cast<int>(plant_leg[spec.injury->leg]), spec.injury->mode,
                   spec.injury->mode == sim::InjuryMode::kWeak ? spec.injury->factor : 0.0);
      in.nociceptor[spec.injury->leg] = 1.0;
      r.injured = true;
      injury_position = plant.state().base.position;
    }
    const auto& s = plant.state();
    in.speed_stimulus = spec.stimulus.at(t);
    for (std::size_t j = 0; j < model.joint_count; ++j) {
      in.joint_position[j] = s.joints[j].position;
      in.joint_velocity[j] = s.joints[j].velocity;
    }
    gait::GaitSample g;
    g.t = t;
    for (std::size_t i = 0; i < loco::kLegs; ++i) {
      const auto& foot = s.feet[plant_leg[i]];
      in.foot_force[i] = foot.sensor_force;
      in.foot_contact[i] = foot.in_contact;
      g.force[i] = foot.normal_force;
    }
    const Eigen::Matrix3d rot = s.base.orientation.toRotationMatrix();
    in.roll = std::atan2(rot(2, 1), rot(2, 2));
    in.pitch = std::asin(std::clamp(-rot(2, 0), -1.0, 1.0));
    in.yaw_rate = s.base.angular_velocity.z();  // what the gyro gives about the vertical
    g.x = s.base.position.x();
    g.y = s.base.position.y();
    g.yaw = std::atan2(rot(1, 0), rot(0, 0));
    if (spec.record_gait) r.recording.push_back(g);
    const double tilt = std::acos(std::clamp(rot(2, 2), -1.0, 1.0));
    if (!r.fell && (s.base.position.z() < spec.fall_height || tilt > spec.fall_tilt)) {
      r.fell = true;
      r.fell_at = t;
      if (spec.stop_on_fall) break;
    }
    const auto& out = loco::step_locomotion(model, state, in);
    for (std::size_t j = 0; j < model.joint_count; ++j) {
      if (spec.torque_mode && model.muscle_driven[j]) {
        commands[j].mode = sim::ServoMode::kCurrent;
        commands[j].torque = out.joint_torque[j];
      } else {
        commands[j].mode = sim::ServoMode::kPosition;
        commands[j].position = out.joint_target[j];
      }
    }
    plant.set_commands(commands);
    if (plant.advance(dt) != sim::StepStatus::kOk) {
      r.diverged = true;
      break;
    }
    ++r.ticks;
    const auto& s1 = plant.state();
    accel_sum += (s1.base.linear_velocity - v_prev).norm() / dt;
    v_prev = s1.base.linear_velocity;
    const double yaw = yaw_of(s1.base.orientation);
    yaw_total += std::remainder(yaw - yaw_prev, 2 * std::numbers::pi);
    yaw_prev = yaw;
    if (observer) observer(TickView{t, plant, model, state, in, out, r.start});
  }
  r.time = static_cast<double>(r.ticks) * dt;
  r.end = plant.state().base.position;
  in_heading_frame(r.end - r.start, &r.sagittal, &r.frontal);
  if (r.injured) {
    in_heading_frame(r.end - injury_position, &r.sagittal_since_injury, &r.frontal_since_injury);
  }
  r.heading_drift = yaw_total;
  r.mean_acceleration = r.ticks > 0 ? accel_sum / static_cast<double>(r.ticks) : 0.0;
  if (spec.record_gait) r.gait = gait::analyze_gait(r.recording);
  return r;
}

void settle(sim::Plant& plant, const EpisodeSpec& spec) {
  const long n = settle_ticks(spec);
  for (long k = 0; k < n; ++k) {
    if (plant.advance(spec.params.rhythm.dt) != sim::StepStatus::kOk) {
      throw std::runtime_error("plant diverged while settling in the stand posture");
    }
  }
}

}  // namespace

std::array<std::size_t, loco::kLegs> leg_indices(const robot::RobotDescription& robot) {
  std::array<std::size_t, loco::kLegs> index{};
  for (std::size_t i = 0; i < loco::kLegs; ++i) {
    bool found = false;
    for (std::size_t k = 0; k < robot.legs().size(); ++k) {
      if (robot.legs()[k].name == loco::kLegNames[i]) {
        index[i] = k;
        found = true;
      }
    }
    if (!found) throw std::invalid_argument(std::string("robot has no leg ") + loco::kLegNames[i]);
  }
  return index;
}

EpisodeResult run_episode(const robot::RobotDescription& robot, const EpisodeSpec& spec,
                          const TickObserver& observer) {
  check(spec);
  loco::validate(spec.params);
  auto plant = sim::Plant::create(robot, make_world(spec.world), {});
  settle(plant, spec);
  return run_settled(plant, spec, observer);
}

EpisodeResult run_episode(const EpisodeSpec& spec, const TickObserver& observer) {
  return run_episode(robot::load_default_robot_description(), spec, observer);
}

struct EpisodeRunner::Settled {
  sim::Plant plant;
  sim::PlantSnapshot snapshot;
};

EpisodeRunner::EpisodeRunner() : EpisodeRunner(robot::load_default_robot_description()) {}
EpisodeRunner::EpisodeRunner(robot::RobotDescription robot) : robot_(std::move(robot)) {}
EpisodeRunner::EpisodeRunner(EpisodeRunner&&) noexcept = default;
EpisodeRunner& EpisodeRunner::operator=(EpisodeRunner&&) noexcept = default;
EpisodeRunner::~EpisodeRunner() = default;

EpisodeResult EpisodeRunner::run(const EpisodeSpec& spec, const TickObserver& observer) {
  check(spec);
  loco::validate(spec.params);
  const auto key = std::make_tuple(static_cast<int>(spec.world.kind),
                                   spec.world.kind == WorldKind::kRough ? spec.world.amplitude : 0.0,
                                   spec.world.kind == WorldKind::kRough ? spec.world.seed : 0,
                                   spec.world.kind == WorldKind::kRough ? spec.world.length : 0.0,
                                   settle_ticks(spec), spec.params.rhythm.dt);
  auto it = settled_.find(key);
  if (it == settled_.end()) {
    auto plant = sim::Plant::create(robot_, make_world(spec.world), {});
    settle(plant, spec);
    auto snap = plant.snapshot();
    it = settled_.emplace(key, std::make_unique<Settled>(Settled{std::move(plant), std::move(snap)})).first;
  } else {
    it->second->plant.restore(it->second->snapshot);
  }
  return run_settled(it->second->plant, spec, observer);
}

}  // namespace felis::tools
