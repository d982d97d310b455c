#include "felis/sim/runner.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "felis/sim/random.h"
#include "felis/sim/ray_scene.h"
#include "felis/sim/tof_frame.h"

namespace felis::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;
// MX series (2.0 firmware) present velocity unit: 0.229 rev/min.
constexpr double kVelocityUnit = 0.229 * kTwoPi / 60.0;

// Distinct random streams per sensor model from the scenario's one seed.
constexpr std::uint64_t kRunnerStream = 0x72756e6e6572ull;  // "runner"
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t sensor) { return derive_seed(seed, kRunnerStream, sensor); }

// Does a dropout of scenario sensor `dropout` silence `sensor`? Group names cover their members:
// tof covers tof_0..tof_3, lrf covers lrf_left/lrf_right, foot (the board) covers every <leg>_foot.
bool covers(const std::string& dropout, const std::string& sensor) {
  if (dropout == sensor) return true;
  if (sensor.size() > dropout.size() && sensor.compare(0, dropout.size(), dropout) == 0 && sensor[dropout.size()] == '_')
    return true;
  return dropout == "foot" && sensor.size() > 5 && sensor.compare(sensor.size() - 5, 5, "_foot") == 0;
}

QuadTofParams tof_params(const robot::RobotDescription& robot, QuadTofParams p, int* head_link) {
  const auto& tofs = robot.tof_sensors();
  if (tofs.size() != 4) {
    throw std::invalid_argument("robot description " + robot.source() + ": the quad ToF model needs 4 tof sensors, found " +
                                std::to_string(tofs.size()));
  }
  p.intrinsics.width = tofs[0].width;
  p.intrinsics.height = tofs[0].height;
  p.intrinsics.fov_u = tofs[0].fov_width;
  p.intrinsics.fov_v = tofs[0].fov_height;
  p.range_min = tofs[0].range_min;
  p.range_max = tofs[0].range_max;
  for (int s = 0; s < 4; ++s) {
    auto [link, pose] = robot.resolve_frame(tofs[s].parent);
    pose = pose * tofs[s].pose;
    if (s == 0) *head_link = link;
    if (link != *head_link) {
      throw std::invalid_argument("robot description: tof sensor " + tofs[s].name + " is not on the link of " + tofs[0].name);
    }
    p.sensor_in_head[s] = pose;
  }
  return p;
}

struct LrfSetup {
  LrfMount mount;
  int tilt_joint = -1;
};

LrfSetup lrf_setup(const robot::RobotDescription& robot, const robot::LrfSensor& sensor, std::uint64_t id) {
  LrfSetup out;
  out.tilt_joint = robot.joint_index(sensor.tilt_joint);
  const robot::Joint& j = robot.joints()[out.tilt_joint];
  if (j.parent_link != 0) {
    throw std::invalid_argument("robot description: LRF tilt joint " + j.name + " must hang from " + robot.base_link());
  }
  auto [link, pose] = robot.resolve_frame(sensor.parent);
  pose = pose * sensor.pose;
  if (link != j.child_link) {
    throw std::invalid_argument("robot description: LRF " + sensor.name + " is not on the link its tilt joint moves");
  }
  out.mount.name = sensor.name;
  out.mount.joint_in_base = j.origin;
  out.mount.tilt_axis = j.axis;
  out.mount.sensor_in_link = pose;
  out.mount.id = id;
  return out;
}

}  // namespace

struct Runner::Impl {
  Impl(const robot::RobotDescription& r, const Scenario& s, const RunnerParams& p)
      : robot(r), scenario(s), params(p), world(build_world(s)), plant(make_plant(r, world, s, p)),
        tof(tof_params(r, with_seed(p.tof, stream_seed(s.seed, 1)), &head_link)), tof_ws(tof) {
    period_s = s.control_period;
    const double per_period = params.imu_rate * period_s;
    imu_per_period = static_cast<int>(std::lround(per_period));
    if (imu_per_period < 1 || std::abs(per_period - imu_per_period) > 1e-9) {
      throw std::invalid_argument("imu_rate " + std::to_string(params.imu_rate) + " Hz is not a multiple of 1 / control_period (" +
                                  std::to_string(period_s) + " s)");
    }
    if (params.tof_rate < 0 || !std::isfinite(params.tof_rate)) throw std::invalid_argument("tof_rate must be >= 0");
    tof_every = params.tof_rate > 0 ? std::max<std::uint64_t>(1, std::llround(1.0 / (params.tof_rate * period_s))) : 0;
    imu_params = params.imu;
    imu_params.seed = stream_seed(s.seed, 2);
    check(imu_params);
    foot_params = params.foot;
    foot_params.seed = stream_seed(s.seed, 3);
    check(foot_params);
    if (params.lrf) {
      const auto& lrfs = r.lrf_sensors();
      if (lrfs.size() != 2) throw std::invalid_argument("robot description: the dual LRF model needs 2 lrf sensors");
      LrfParams lp = params.lrf_params;
      lp.seed = stream_seed(s.seed, 4);
      lp.steps = lrfs[0].steps;
      lp.range_min = lrfs[0].range_min;
      lp.range_max = lrfs[0].range_max;
      lp.scan_period = lrfs[0].scan_period;
      for (int i = 0; i < 2; ++i) {
        LrfSetup setup = lrf_setup(r, lrfs[i], i);
        lrf_joint[i] = setup.tilt_joint;
        lrf_model[i] = std::make_unique<LrfModel>(lp, setup.mount);
        lrf_ws[i] = std::make_unique<LrfWorkspace>(*lrf_model[i]);
      }
      lrf_every = std::max<std::uint64_t>(1, std::llround(lp.scan_period / period_s));
    }
    reset();
  }

  static QuadTofParams with_seed(QuadTofParams p, std::uint64_t seed) {
    p.seed = seed;
    return p;
  }

  static Plant make_plant(const robot::RobotDescription& r, const World& w, const Scenario& s, const RunnerParams& p) {
    PlantParams pp = p.plant;
    pp.base_xy = Eigen::Vector2d(s.start.x, s.start.y);
    pp.base_yaw = s.start.yaw;
    return Plant::create(r, w, pp);
  }

  void reset() {
    plant.reset(scenario.seed);
    imu_state = make_imu_noise_state(imu_params);
    foot_state.clear();
    foot_names.clear();
    for (std::size_t i = 0; i < robot.legs().size(); ++i) {
      foot_state.push_back(make_foot_sensor_state(foot_params, i));
      foot_names.push_back(robot.legs()[i].name + "_foot");
    }
    next_event = 0;
    period = 0;
    diverged = false;
    fallen = false;
    trajectory.clear();
    trajectory.reserve(static_cast<std::size_t>(scenario.duration / period_s) + 2);
    m = PeriodMeasurements{};
    m.joints.resize(robot.joints().size());
    m.feet.resize(robot.legs().size());
    m.imu.reserve(imu_per_period);
    for (auto& r : pending_lrf) r.reset();
    const PlantState& st = plant.state();
    imu_measure(st);  // the power-on sample
    measure(st);
  }

  bool dropped(const std::string& sensor, double t) const {
    for (const Event& e : scenario.events) {
      const auto* d = std::get_if<SensorDropout>(&e.what);
      if (!d) continue;
      if (covers(d->sensor, sensor) && t >= e.at && t < e.at + d->duration) return true;
    }
    return false;
  }

  void imu_measure(const PlantState& st) {
    ImuSample truth;
    truth.angular_velocity = st.imu.angular_velocity;
    truth.linear_acceleration = st.imu.specific_force;
    truth.orientation = st.imu.orientation;
    const ImuSample sample = apply_imu_noise(imu_params, imu_state, 1.0 / params.imu_rate, truth);
    if (!dropped("imu", st.time)) m.imu.push_back({st.time, sample});
  }

  void measure(const PlantState& st) {
    m.t = st.time;
    m.period = period;
    m.encoders_valid = !dropped("encoders", st.time);
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
      const JointState& js = st.joints[j];
      const robot::ServoModel& servo = robot.servo_of(static_cast<int>(j));
      EncoderReading& e = m.joints[j];
      if (params.quantize_encoders) {
        const double pulse = kTwoPi / servo.resolution;
        e.position = std::round(js.position / pulse) * pulse;
        e.velocity = std::round(js.velocity / kVelocityUnit) * kVelocityUnit;
      } else {
        e.position = js.position;
        e.velocity = js.velocity;
      }
      e.effort = js.effort;
      e.current = servo.stall_torque > 0 ? js.effort * servo.stall_current / servo.stall_torque : 0;
      e.torque_enabled = js.limit_scale > 0 && plant.commands()[j].mode != ServoMode::kOff;
    }
    m.foot_valid = !dropped("foot", st.time);
    for (std::size_t l = 0; l < m.feet.size(); ++l) {
      const FootState& f = st.feet[l];
      // The hook-cavity switch closes when something is in the cavity or the paw is pressed
      // (foot_sensor.h); the plant reports the cavity overlap, the FSR the pad's force.
      FootTruth truth{f.sensor_force, std::max(f.sensor_force, f.touch ? foot_params.touch_on : 0.0)};
      m.feet[l] = read_foot_sensor(foot_params, foot_state[l], truth);
      if (dropped(foot_names[l], st.time)) m.feet[l] = FootReading{};
    }
    m.tof_due = tof_every > 0 && period % tof_every == 0 && period > 0;
    for (int i = 0; i < 2; ++i) m.lrf[i].reset();
    if (lrf_every > 0) {
      // A scan is cast at its start and reported once its 100 ms have passed.
      if (period % lrf_every == 0) {
        for (int i = 0; i < 2; ++i) {
          if (pending_lrf[i] && period > 0) m.lrf[i] = std::move(pending_lrf[i]);
          pending_lrf[i].reset();
        }
        scene.update(world, st.time);
        for (int i = 0; i < 2; ++i) {
          const char* name = i == 0 ? "lrf_left" : "lrf_right";
          if (dropped(name, st.time)) continue;
          LrfReading r;
          r.t = st.time;
          r.tilt = st.joints[lrf_joint[i]].position;
          r.tilt_velocity = st.joints[lrf_joint[i]].velocity;
          r.ranges.resize(lrf_model[i]->steps());
          LrfInput in;
          in.base_in_world = base_in_world(st);
          in.tilt = r.tilt;
          in.tilt_velocity = r.tilt_velocity;
          in.scan = period / lrf_every;
          lrf_model[i]->scan(scene, in, *lrf_ws[i], r.ranges.data());
          pending_lrf[i] = std::move(r);
        }
      }
    }
    trajectory.push_back({st.time, st.base.position, st.base.orientation});
    fallen = fallen || has_fallen(st);
  }

  bool has_fallen(const PlantState& st) const {
    const NoFall limits = scenario.success.no_fall.value_or(NoFall{});
    const double support = support_height(world, st.base.position.x(), st.base.position.y(), st.time);
    const Eigen::Matrix3d r = st.base.orientation.toRotationMatrix();
    const double tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0));
    return st.base.position.z() - support < limits.min_base_height || (limits.max_tilt && tilt > *limits.max_tilt);
  }

  static Eigen::Isometry3d base_in_world(const PlantState& st) {
    Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
    b.linear() = st.base.orientation.toRotationMatrix();
    b.translation() = st.base.position;
    return b;
  }

  void fire_events(double until) {
    while (next_event < scenario.events.size() && scenario.events[next_event].at <= until) {
      const Event& e = scenario.events[next_event++];
      FiredEvent f;
      f.t = e.at;
      f.kind = kind_name(e);
      if (const auto* o = std::get_if<ObstacleAppears>(&e.what)) {
        const Box& b = appear(o->box);
        const Eigen::Vector3d p = b.pose.translation();
        f.text = "obstacle " + b.name + " appears at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")";
        f.fields = {{"box", b.name}, {"x", std::to_string(p.x())}, {"y", std::to_string(p.y())}};
        const std::string inside = contacts_inside(b);
        if (!inside.empty()) {
          f.text += ", overlapping the robot's " + inside;
          f.fields.emplace_back("overlaps", inside);
          f.warning = true;
        }
      } else if (const auto* l = std::get_if<LegInjured>(&e.what)) {
        plant.injure(l->leg, l->mode == InjuryKind::kLimp ? InjuryMode::kLimp : InjuryMode::kWeak, l->factor);
        f.text = "leg " + l->leg + " " + to_string(l->mode);
        f.fields = {{"leg", l->leg}, {"mode", to_string(l->mode)}, {"factor", std::to_string(l->factor)}};
      } else if (const auto* d = std::get_if<SensorDropout>(&e.what)) {
        f.text = "sensor " + d->sensor + " drops out for " + std::to_string(d->duration) + " s";
        f.fields = {{"sensor", d->sensor}, {"duration", std::to_string(d->duration)}};
      }
      m.events.push_back(std::move(f));
    }
  }

  // The box of an obstacle event, placed now when it is relative to the robot.
  const Box& appear(const BoxPlacement& placement) {
    std::size_t i = 0;
    while (world.boxes[i].name != placement.name) ++i;  // build_world made one box per event
    if (placement.relative_to_robot) {
      const PlantState& st = plant.state();
      const Eigen::Matrix3d r = st.base.orientation.toRotationMatrix();
      const Box b = place_box(world, placement, st.base.position.x(), st.base.position.y(), std::atan2(r(1, 0), r(0, 0)));
      world.boxes[i].pose = b.pose;
      plant.move_box(i, b.pose);
    }
    return world.boxes[i];
  }

  // The robot's contact spheres that the box overlaps now, comma-separated.
  std::string contacts_inside(const Box& b) const {
    constexpr double kMargin = 0.005;  // m
    const PlantState& st = plant.state();
    const Eigen::Isometry3d to_box = b.pose.inverse();
    const Eigen::Vector3d half = b.size / 2;
    std::string names;
    for (const auto& c : robot.contacts()) {
      const Eigen::Vector3d local = to_box * (st.links[c.link_index] * c.center);
      const Eigen::Vector3d nearest = local.cwiseMax(-half).cwiseMin(half);
      if ((local - nearest).norm() < c.radius + kMargin) names += (names.empty() ? "" : ", ") + c.name;
    }
    return names;
  }

  void step() {
    if (diverged || finished()) return;
    m.events.clear();
    m.imu.clear();
    fire_events(plant.time() + 1e-12);
    const double dt = period_s / imu_per_period;
    for (int k = 0; k < imu_per_period; ++k) {
      if (plant.advance(dt) == StepStatus::kDiverged) {
        diverged = true;
        return;
      }
      imu_measure(plant.state());
    }
    ++period;
    measure(plant.state());
  }

  bool finished() const { return diverged || plant.time() >= scenario.duration - 1e-9; }

  std::uint32_t render_tof(ipc::PointCloudFrame& frame, bool sensor_frames) {
    const PlantState& st = plant.state();
    std::uint32_t mask = 0;
    static const char* const kTofNames[4] = {"tof_0", "tof_1", "tof_2", "tof_3"};
    for (int s = 0; s < 4; ++s) {
      if (!dropped(kTofNames[s], st.time)) mask |= 1u << s;
    }
    scene.update(world, st.time);
    TofInput in;
    in.base_in_world = st.links[head_link];  // points come out in the head link's frame
    in.head_in_base = Eigen::Isometry3d::Identity();
    in.frame = period;
    in.sensor_mask = mask;
    mask = render_frame(tof, scene, in, tof_ws, frame);
    const int per_sensor = tof.points_per_sensor();
    for (int s = 0; s < 4; ++s) {
      const Eigen::Isometry3f to = sensor_frames ? tof.params().sensor_in_head[s].inverse().cast<float>()
                                                 : (base_in_world(st).inverse() * st.links[head_link]).cast<float>();
      ipc::PointXyz* p = frame.points + s * per_sensor;
      for (int i = 0; i < per_sensor; ++i) {
        if (std::isnan(p[i].x)) continue;
        const Eigen::Vector3f q = to * Eigen::Vector3f(p[i].x, p[i].y, p[i].z);
        p[i] = {q.x(), q.y(), q.z()};
      }
    }
    std::memset(frame.header.frame_id, 0, sizeof(frame.header.frame_id));
    const char* id = sensor_frames ? "tof_optical" : "base_link";
    std::memcpy(frame.header.frame_id, id, std::strlen(id));
    return mask;
  }

  const robot::RobotDescription& robot;
  Scenario scenario;
  RunnerParams params;
  World world;
  Plant plant;
  int head_link = -1;
  QuadTofModel tof;
  QuadTofWorkspace tof_ws;
  RayScene scene;
  std::unique_ptr<LrfModel> lrf_model[2];
  std::unique_ptr<LrfWorkspace> lrf_ws[2];
  int lrf_joint[2] = {-1, -1};
  std::optional<LrfReading> pending_lrf[2];
  ImuNoiseParams imu_params;
  ImuNoiseState imu_state;
  FootSensorParams foot_params;
  std::vector<FootSensorState> foot_state;
  std::vector<std::string> foot_names;  // scenario sensor names, "<leg>_foot"
  double period_s = 0.005;
  int imu_per_period = 2;
  std::uint64_t tof_every = 0, lrf_every = 0;
  std::size_t next_event = 0;
  std::uint64_t period = 0;
  bool diverged = false;
  bool fallen = false;
  PeriodMeasurements m;
  std::vector<BaseSample> trajectory;
};

Runner::Runner(const robot::RobotDescription& robot, const Scenario& scenario, const RunnerParams& params)
    : impl_(std::make_unique<Impl>(robot, scenario, params)) {}
Runner::~Runner() = default;
Runner::Runner(Runner&&) noexcept = default;
Runner& Runner::operator=(Runner&&) noexcept = default;

const Scenario& Runner::scenario() const { return impl_->scenario; }
const RunnerParams& Runner::params() const { return impl_->params; }
const robot::RobotDescription& Runner::robot() const { return impl_->robot; }
const World& Runner::world() const { return impl_->world; }
const Plant& Runner::plant() const { return impl_->plant; }
double Runner::control_period() const { return impl_->period_s; }
double Runner::time() const { return impl_->plant.time(); }
std::uint64_t Runner::period() const { return impl_->period; }
bool Runner::finished() const { return impl_->finished(); }
bool Runner::diverged() const { return impl_->diverged; }
bool Runner::fallen() const { return impl_->fallen; }
const PeriodMeasurements& Runner::measurements() const { return impl_->m; }
const PlantState& Runner::truth() const { return impl_->plant.state(); }
CommandResult Runner::set_commands(const std::vector<JointCommand>& commands) { return impl_->plant.set_commands(commands); }
const std::vector<JointCommand>& Runner::commands() const { return impl_->plant.commands(); }
void Runner::step() { impl_->step(); }
std::uint32_t Runner::render_tof(ipc::PointCloudFrame& frame, bool sensor_frames) {
  return impl_->render_tof(frame, sensor_frames);
}
Eigen::Isometry3d Runner::tof_in_base(int s) const {
  const PlantState& st = impl_->plant.state();
  return Impl::base_in_world(st).inverse() * st.links[impl_->head_link] * impl_->tof.params().sensor_in_head[s];
}
ScenarioOutcome Runner::outcome() const { return evaluate(impl_->scenario, impl_->world, impl_->trajectory); }
const std::vector<BaseSample>& Runner::trajectory() const { return impl_->trajectory; }

}  // namespace felis::sim
