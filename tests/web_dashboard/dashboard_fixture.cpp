// dashboard_fixture: writes a realistic MCAP log of a few simulated seconds for the dashboard
// tests, and a JSON sidecar of what the dashboard must find in it.
//
// The body, joints, feet and IMU come from the Simbody plant driven by the scripted open-loop trot
// (felis_sim_scripted_motion): /sim/ground_truth, /sensors/joint_states, /actuators/joint_commands,
// /sensors/foot_contacts, /sensors/imu. The rest is synthetic, shaped like what the services
// publish: /micro/locomotion/state (sinusoidal oscillators locked to the trot's phase, not the
// CPG), /micro/attention/topology (a small grid graph whose size changes per frame),
// /sim/annotations (gait labels), /system/heartbeat, /system/events (a restart),
// /meso/localization/pose (the true pose moved and turned by a known, growing error),
// /meso/behavior/walking_provision, /macro/planner/goal, /macro/planner/path (a plan, a replan,
// one without a path (NO_SOLUTION), another replan) and /sim/scenario_result.
//
// Outputs: <out>.mcap; <out>.json (sidecar: counts, footfalls per leg by the rule of the
// dashboard's src/analysis.js, implemented here independently, the pose error of each estimate,
// the provision's extremes, the plans); <out>.expected.jsonl (every message as protobuf JSON with
// the topic and channel sequence, for the decoding test).
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "felis/record/mcap.h"
#include "felis/registry/topic_registry.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/plant.h"
#include "felis/sim/scripted_motion.h"
#include "felis/sim/worlds.h"
#include "felis/v1/actuation.pb.h"
#include "felis/v1/locomotion.pb.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/simulation.pb.h"
#include "felis/v1/system.pb.h"

using namespace felis;
namespace topic = registry::topic;

namespace {

constexpr std::int64_t kT0 = 1'765'000'000'000'000'000;  // ns, log start (an epoch time)
constexpr double kPeriod = 0.005;                          // s, control period (200 Hz)
constexpr std::int64_t kMinGapNs = 20'000'000;             // src/analysis.js GAIT_MIN_GAP_NS
constexpr std::int64_t kMinStanceNs = 20'000'000;          // src/analysis.js GAIT_MIN_STANCE_NS

std::int64_t stamp_of(double t) { return kT0 + std::llround(t * 1e9); }

void set_vec(v1::Vector3* v, const Eigen::Vector3d& e) {
  v->set_x(e.x());
  v->set_y(e.y());
  v->set_z(e.z());
}
void set_quat(v1::Quaternion* q, const Eigen::Quaterniond& e) {
  q->set_x(e.x());
  q->set_y(e.y());
  q->set_z(e.z());
  q->set_w(e.w());
}
void kv(google::protobuf::RepeatedPtrField<v1::KeyValue>* fields, const std::string& k, const std::string& v) {
  auto* f = fields->Add();
  f->set_key(k);
  f->set_value(v);
}

class Log {
 public:
  // with_json: also <base>.expected.jsonl, every message as protobuf JSON (not for the main-job log).
  explicit Log(const std::string& base, bool with_json = true) : writer_(base + ".mcap") {
    if (with_json) expected_.open(base + ".expected.jsonl");
  }

  // Log time and publish time = the stamp (a log on one clock).
  template <class Msg>
  void write(std::string_view name, Msg& msg, std::int64_t stamp_ns) {
    write(name, msg, stamp_ns, stamp_ns);
  }

  // Header stamp and log time apart: simulated stamps in a log recorded on the wall clock.
  template <class Msg>
  void write(std::string_view name, Msg& msg, std::int64_t stamp_ns, std::int64_t log_ns) {
    auto it = channels_.find(std::string(name));
    if (it == channels_.end()) {
      const auto& spec = registry::require_topic(name);
      const auto schema = writer_.add_schema(std::string(spec.type), "protobuf", record::file_descriptor_set(Msg::descriptor()));
      const auto id = writer_.add_channel(schema, std::string(name), "protobuf", {{"qos", std::string(registry::to_string(spec.qos))}});
      it = channels_.emplace(std::string(name), Channel{id, 0}).first;
    }
    msg.mutable_header()->set_stamp_ns(stamp_ns);
    msg.mutable_header()->set_seq(it->second.sequence);
    std::vector<std::uint8_t> bytes(msg.ByteSizeLong());
    msg.SerializeToArray(bytes.data(), static_cast<int>(bytes.size()));
    const auto t = static_cast<std::uint64_t>(log_ns);
    writer_.write(it->second.id, it->second.sequence, t, t, bytes);
    ++counts_[std::string(name)];
    ++it->second.sequence;
    if (!expected_.is_open()) return;
    google::protobuf::util::JsonPrintOptions o;
    o.always_print_primitive_fields = true;
    o.preserve_proto_field_names = true;
    std::string json;
    if (!google::protobuf::util::MessageToJsonString(msg, &json, o).ok()) throw std::runtime_error("json of " + std::string(name));
    expected_ << "{\"topic\":\"" << name << "\",\"sequence\":" << it->second.sequence - 1 << ",\"message\":" << json << "}\n";
  }

  void close() { writer_.close(); }
  const std::map<std::string, int>& counts() const { return counts_; }

 private:
  struct Channel {
    std::uint16_t id;
    std::uint32_t sequence;
  };
  record::McapWriter writer_;
  std::ofstream expected_;
  std::map<std::string, Channel> channels_;
  std::map<std::string, int> counts_;
};

struct Stance {
  std::int64_t start, end;
  bool footfall;  // a touch-down that was seen: the stance did not start at the first sample
};

// The dashboard's footfall rule (web_dashboard/README.md "Gait diagram"), written again here.
std::vector<Stance> stances(const std::vector<std::pair<std::int64_t, bool>>& samples) {
  std::vector<Stance> runs;
  bool open = false;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto [ns, contact] = samples[i];
    if (contact && !open) {
      runs.push_back({ns, ns, i > 0});
      open = true;
    } else if (!contact && open) {
      runs.back().end = ns;
      open = false;
    }
  }
  if (open) runs.back().end = samples.back().first;
  std::vector<Stance> merged;
  for (const auto& r : runs) {
    if (!merged.empty() && r.start - merged.back().end < kMinGapNs) merged.back().end = r.end;
    else merged.push_back(r);
  }
  std::vector<Stance> kept;
  for (const auto& s : merged) {
    if (s.end - s.start >= kMinStanceNs) kept.push_back(s);
  }
  return kept;
}

// A synthetic GNG frame: a patch of ground ahead of the robot (base_link), a box-shaped
// obstacle on it, a size that changes with the frame so that the cursor's frame is visible.
v1::TopologyGraph topology_frame(int frame, int base_cols = 5, int col_steps = 4, int rows = 4) {
  v1::TopologyGraph g;
  const int cols = base_cols + frame % col_steps;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      auto* n = g.add_nodes();
      n->set_id(static_cast<std::uint32_t>(1000 * frame + r * cols + c));
      const double x = 0.3 + 0.32 * r / rows, y = -0.2 + 0.4 * c / (cols - 1);
      const bool obstacle = r == rows - 1 && c == cols / 2;
      set_vec(n->mutable_position(), {x, y, obstacle ? -0.22 : -0.30 + 0.002 * std::sin(frame + c)});
      set_vec(n->mutable_normal(), {0, 0, 1});
      n->set_strength(obstacle ? 2.5 : 0.1 * c);
      n->set_label(obstacle ? v1::SURFACE_LABEL_OBSTACLE : v1::SURFACE_LABEL_SAFE_GROUND);
      n->set_error(1e-4 * (r + c));
      n->set_utility(1e-3 * r);
    }
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const auto i = static_cast<std::uint32_t>(r * cols + c);
      if (c + 1 < cols) {
        auto* e = g.add_edges();
        e->set_a(i);
        e->set_b(i + 1);
        e->set_age(static_cast<std::uint32_t>(frame % 7));
      }
      if (r + 1 < rows) {
        auto* e = g.add_edges();
        e->set_a(i);
        e->set_b(i + static_cast<std::uint32_t>(cols));
      }
    }
  }
  auto* a = g.add_attention();
  set_vec(a->mutable_center(), {0.54, 0.0, -0.22});
  a->set_radius(0.08);
  a->set_density(0.02);
  if (frame % 2 == 1) {
    auto* b = g.add_attention();
    set_vec(b->mutable_center(), {0.35, 0.1, -0.3});
    b->set_radius(0.05);
    b->set_density(0.01);
  }
  g.set_iterations(static_cast<std::uint32_t>(400 + 10 * frame));
  g.set_compute_ns(1'500'000 + 1000 * frame);
  return g;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return out + "\"";
}

template <class T>
void json_array(std::ostream& j, const std::vector<T>& v) {
  j << "[";
  for (std::size_t i = 0; i < v.size(); ++i) j << (i ? ", " : "") << v[i];
  j << "]";
}

// A localized pose of base_link in map made from the true one: moved by `offset` (m, in map) and
// turned by `yaw_offset` (rad) about map's z, so that its x-y and yaw errors are exactly those.
v1::PoseWithCovariance estimate_of(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation, const Eigen::Vector2d& offset,
                                   double yaw_offset) {
  v1::PoseWithCovariance e;
  e.mutable_header()->set_frame_id("map");
  e.set_child_frame_id("base_link");
  set_vec(e.mutable_pose()->mutable_position(), position + Eigen::Vector3d(offset.x(), offset.y(), 0.0));
  set_quat(e.mutable_pose()->mutable_orientation(), Eigen::Quaterniond(Eigen::AngleAxisd(yaw_offset, Eigen::Vector3d::UnitZ())) * orientation);
  for (int c = 0; c < 36; ++c) e.add_covariance(c % 7 == 0 ? 1e-3 : 0.0);
  return e;
}

// What the pose-error panel must show: per estimate its time on the dashboard's time line and
// the error it was made with against the ground-truth sample nearest to it in stamp.
struct PoseErrorLog {
  std::vector<double> t, xy, yaw_deg;

  void add(double t_s, const Eigen::Vector2d& offset, double yaw_offset) {
    t.push_back(t_s);
    xy.push_back(offset.norm());
    yaw_deg.push_back(yaw_offset * 180.0 / std::numbers::pi);
  }

  void json(std::ostream& j) const {
    double sum = 0, max = 0, yaw_sum = 0, yaw_max = 0;
    for (std::size_t i = 0; i < xy.size(); ++i) {
      sum += xy[i];
      max = std::max(max, xy[i]);
      yaw_sum += std::abs(yaw_deg[i]);
      yaw_max = std::max(yaw_max, std::abs(yaw_deg[i]));
    }
    const double n = static_cast<double>(std::max<std::size_t>(1, xy.size()));
    j << "  \"pose\": {\"estimates\": " << xy.size() << ", \"xy_mean\": " << sum / n << ", \"xy_max\": " << max
      << ", \"xy_last\": " << (xy.empty() ? 0.0 : xy.back()) << ", \"yaw_abs_mean\": " << yaw_sum / n << ", \"yaw_abs_max\": " << yaw_max
      << ",\n    \"t\": ";
    json_array(j, t);
    j << ",\n    \"xy\": ";
    json_array(j, xy);
    j << ",\n    \"yaw_deg\": ";
    json_array(j, yaw_deg);
    j << "},\n";
  }
};

// What the provision panel must count.
struct ProvisionLog {
  int walking = 0;  // provisions with S_STIM > 0
  double sagittal_max = -1e300, turning_abs_max = 0;
  std::map<int, int> hints;  // GaitHint -> provisions

  void add(const v1::WalkingProvision& p) {
    walking += p.speed_stimulus() > 0 ? 1 : 0;
    sagittal_max = std::max(sagittal_max, p.sagittal_speed());
    turning_abs_max = std::max(turning_abs_max, std::abs(p.turning_rate()));
    ++hints[p.gait_hint()];
  }

  void json(std::ostream& j) const {
    j << "  \"provision\": {\"walking\": " << walking << ", \"sagittal_max\": " << sagittal_max << ", \"turning_abs_max\": " << turning_abs_max
      << ", \"hints\": \"";
    bool first = true;
    for (const auto& [hint, n] : hints) {
      j << (first ? "" : " ") << v1::GaitHint_Name(static_cast<v1::GaitHint>(hint)) << ":" << n;
      first = false;
    }
    j << "\"},\n";
  }
};

// The plans in the log: time on the dashboard's time line, poses, status.
struct PathLog {
  std::vector<std::tuple<double, int, std::string>> paths;

  void add(double t_s, const v1::Path& p) { paths.emplace_back(t_s, p.poses_size(), v1::PlannerStatus_Name(p.status())); }

  void json(std::ostream& j) const {
    j << "  \"paths\": [";
    for (std::size_t i = 0; i < paths.size(); ++i) {
      const auto& [t, poses, status] = paths[i];
      j << (i ? ",\n    " : "\n    ") << "{\"t\": " << t << ", \"poses\": " << poses << ", \"status\": " << json_string(status) << "}";
    }
    j << "\n  ],\n";
  }
};

// A log of the main job's shape (runs/main-*: stack sim_full, 150 s simulated at a real-time
// factor of 0.45, ~890 MB): its topics at its rates and message sizes, simulated header stamps
// under log times on the recorder's wall clock, /clock in lock step. The body moves kinematically
// (a trot on a slow curve), no plant: what matters is the shape. Writes <base>.mcap and the
// sidecar <base>.json (counts, footfalls by the rule, topology per frame, services).
int write_main_job(const std::string& base, double seconds) {
  constexpr double kRtf = 0.45;
  constexpr std::int64_t kStartupNs = 2'000'000'000;  // wall time of the launch before the simulation starts
  constexpr int kHz = 200;
  const auto robot = robot::load_default_robot_description();
  Log log(base, false);
  // Wall (log) time of simulated time t plus a delivery latency.
  auto wall = [&](double t, double latency_ms) { return kT0 + kStartupNs + std::llround(t / kRtf * 1e9 + latency_ms * 1e6); };
  auto sim = [](double t) { return std::llround(t * 1e9); };

  const std::vector<std::string> services = {"hal_dynamixel", "hal_imu", "hal_foot", "hal_lrf", "hal_tof", "locomotion", "attention", "localization", "planner", "sim"};
  std::map<std::string, int> beats, restarts;
  auto heartbeat = [&](const std::string& node, std::int64_t stamp, std::int64_t log_ns) {
    v1::Heartbeat hb;
    hb.set_node(node);
    hb.set_pid(4000 + static_cast<int>(node.size()));
    hb.set_host("fixture");
    hb.set_state(v1::LIFECYCLE_STATE_ACTIVE);
    hb.set_health(v1::HEALTH_LEVEL_OK);
    hb.set_cpu_percent(10.0 + static_cast<double>(node.size()));
    for (int l = 0; l < 2; ++l) {
      auto* loop = hb.add_loops();
      loop->set_name(l ? "publish" : "control");
      loop->set_period_ns(5'000'000);
      loop->set_exec_mean_ns(100'000 + 10'000 * static_cast<std::int64_t>(node.size()) + 1000 * (stamp / 1'000'000'000));
      loop->set_exec_max_ns(2'000'000);
      loop->set_jitter_p99_ns(50'000);
    }
    log.write(topic::kHeartbeat, hb, stamp, log_ns);
    ++beats[node];
  };
  auto event = [&](const std::string& kind, const std::string& source, std::int64_t stamp, std::int64_t log_ns) {
    v1::SystemEvent e;
    e.set_kind(kind);
    e.set_source(source);
    e.set_severity(v1::LOG_LEVEL_INFO);
    e.set_text(kind + " " + source);
    log.write(topic::kEvents, e, stamp, log_ns);
    if (kind == "restart_scheduled") ++restarts[source];
  };
  // The launch before the first /clock: heartbeats and events without a simulated stamp.
  for (std::size_t i = 0; i < services.size(); ++i) {
    const auto at = kT0 + static_cast<std::int64_t>(i) * 150'000'000;
    event("started", services[i], 0, at);
    heartbeat(services[i], 0, at + 1'000'000);
    event("active", services[i], 0, at + 2'000'000);
  }

  v1::Goal goal;
  goal.mutable_header()->set_frame_id("map");
  set_vec(goal.mutable_target()->mutable_position(), {5.0, 1.0, 0.0});
  set_quat(goal.mutable_target()->mutable_orientation(), Eigen::Quaterniond::Identity());
  goal.set_position_tolerance(0.35);
  log.write(topic::kGoal, goal, 0, wall(0, 0.05));

  const std::vector<std::string> leg_names = {"lf", "rf", "lh", "rh"};
  std::map<std::string, std::vector<std::pair<std::int64_t, bool>>> contacts;
  std::vector<std::int64_t> topo_stamps;
  std::vector<int> topo_nodes, topo_edges, topo_spheres;
  double x = 0, y = 0, heading = 0, distance = 0;
  const int ticks = static_cast<int>(std::lround(seconds * kHz));
  int frame = 0, paths = 0;
  PoseErrorLog pose_errors;
  ProvisionLog provisions;
  PathLog path_log;
  for (int k = 0; k <= ticks; ++k) {
    const double t = static_cast<double>(k) / kHz;
    const std::int64_t stamp = sim(t);
    v1::Clock clock;
    clock.set_period_ns(5'000'000);
    clock.set_lockstep(true);
    clock.set_step(static_cast<std::uint64_t>(k));
    clock.set_real_time_factor(kRtf);
    log.write(topic::kClock, clock, stamp, wall(t, 0));

    // Trot: diagonal pairs, period 0.5 s, duty 0.6, after a second of standing; 0.1 m/s on a curve.
    const bool walking = t >= 1.0;
    if (walking && k > 0) {
      const double v = 0.1 / kHz;
      heading += 0.002 / kHz * 60;
      const double nx = x + v * std::cos(heading), ny = y + v * std::sin(heading);
      distance += std::hypot(nx - x, ny - y);
      x = nx;
      y = ny;
    }
    v1::GroundTruth gt;
    gt.mutable_header()->set_frame_id("map");
    auto* odom = gt.mutable_base();
    odom->mutable_header()->set_stamp_ns(stamp);
    odom->set_child_frame_id("base_link");
    set_vec(odom->mutable_pose()->mutable_position(), {x, y, 0.42});
    set_quat(odom->mutable_pose()->mutable_orientation(), Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ())));
    v1::FootContacts fc;
    for (std::size_t l = 0; l < leg_names.size(); ++l) {
      const bool diagonal_b = leg_names[l] == "rf" || leg_names[l] == "lh";
      const double phase = std::fmod((t - 1.0) / 0.5 + (diagonal_b ? 0.5 : 0.0) + 10.0, 1.0);
      const bool contact = !walking || phase < 0.6;
      auto* f = gt.add_feet();
      f->set_name(leg_names[l] + "_foot");
      f->set_contact(contact);
      set_vec(f->mutable_position(), {x + (l < 2 ? 0.2 : -0.2), y + (l % 2 ? -0.1 : 0.1), 0.0});
      auto* c = fc.add_feet();
      c->set_name(leg_names[l] + "_foot");
      c->set_touch(contact);
      c->set_normal_force(contact ? 30.0 : 0.0);
      contacts[leg_names[l]].emplace_back(stamp, contact);
      gt.add_leg_weakness(0.0);
    }
    if (t >= 6.0) {  // the default scenario's cuboid appears at 6 s
      auto* o = gt.add_obstacles();
      o->set_name("cuboid_300x200x40");
      o->set_present(true);
      set_vec(o->mutable_pose()->mutable_position(), {1.4, 0.0, 0.02});
      set_quat(o->mutable_pose()->mutable_orientation(), Eigen::Quaterniond::Identity());
      set_vec(o->mutable_size(), {0.3, 0.2, 0.04});
    }
    log.write(topic::kGroundTruth, gt, stamp, wall(t, 0.1));
    if (k % 13 == 6) {  // 15.4 Hz localized pose drifting from 0.1 to 0.5 m, like the main job's
      const Eigen::Vector2d offset(0.1 + 0.4 * t / seconds, 0.03 * std::sin(t / 10));
      const double yaw_offset = (2.0 + 2.0 * std::sin(t / 20)) * std::numbers::pi / 180;
      auto e = estimate_of({x, y, 0.42}, Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ())), offset, yaw_offset);
      log.write(topic::kPose, e, stamp, wall(t, 1.05));
      pose_errors.add(t, offset, yaw_offset);
    }
    if (k % 10 == 0) {  // 20 Hz walking provision
      v1::WalkingProvision wp;
      wp.mutable_header()->set_frame_id("base_link");
      wp.set_sagittal_speed(walking ? 0.1 : 0.0);
      wp.set_turning_rate(walking ? 0.12 : 0.0);
      wp.set_speed_stimulus(walking ? 1.0 : 0.0);
      wp.set_gait_hint(walking ? v1::GAIT_HINT_UNSPECIFIED : v1::GAIT_HINT_STAND);
      log.write(topic::kWalkingProvision, wp, stamp, wall(t, 0.4));
      provisions.add(wp);
    }
    log.write(topic::kFootContacts, fc, stamp, wall(t, 0.2));
    for (int half = 0; half < 2; ++half) {  // 400 Hz IMU
      v1::Imu imu;
      imu.mutable_header()->set_frame_id("imu_link");
      const double ti = t + half * 0.5 / kHz;
      if (k == ticks && half) break;  // the log ends at `seconds`
      set_quat(imu.mutable_orientation(), Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                                                             Eigen::AngleAxisd(0.03 * std::sin(2 * std::numbers::pi * 2 * ti), Eigen::Vector3d::UnitX())));
      set_vec(imu.mutable_linear_acceleration(), {0, 0, 9.81});
      log.write(topic::kImu, imu, sim(ti), wall(t, 0.3 + half * 0.01));
    }
    v1::JointState js;
    v1::JointCommand jc;
    jc.set_source("locomotion");
    for (std::size_t j = 0; j < robot.joints().size(); ++j) {
      const double q = 0.3 * std::sin(2 * std::numbers::pi * 2 * t + static_cast<double>(j));
      auto* joint = js.add_joints();
      joint->set_name(robot.joints()[j].name);
      joint->set_position(q);
      joint->set_velocity(0.1);
      joint->set_effort(1.0);
      joint->set_temperature(40.0);
      joint->set_voltage(12.0);
      joint->set_torque_enabled(true);
      if (robot.joints()[j].group != robot::JointGroup::kLeg) continue;
      auto* c = jc.add_joints();
      c->set_name(robot.joints()[j].name);
      c->set_mode(v1::JOINT_CONTROL_MODE_POSITION);
      c->set_position(q + 0.01);
    }
    log.write(topic::kJointStates, js, stamp, wall(t, 0.5));
    log.write(topic::kJointCommands, jc, stamp, wall(t, 0.6));
    if (k % 3 == 0) log.write(topic::kJointCommands, jc, stamp, wall(t, 0.65));  // the reflex path: ~265 Hz in all

    v1::LocomotionState ls;
    ls.set_tick(static_cast<std::uint64_t>(k));
    ls.set_speed_stimulus(walking ? 1.0 : 0.0);
    for (const auto& leg : robot.legs()) {
      const double p = 2 * std::numbers::pi * t / 0.5 + (leg.name == "rf" || leg.name == "lh" ? std::numbers::pi : 0.0);
      auto* l = ls.add_legs();
      l->set_name(leg.name);
      l->set_rg_state(std::sin(p));
      l->set_rg_output(std::max(0.0, std::sin(p)));
      l->set_firing(std::sin(p) > 0.9);
      for (int n = 0; n < 4; ++n) l->add_pf_activation(std::max(0.0, std::sin(p - n * std::numbers::pi / 2)));
      const std::vector<std::string> muscles =
          leg.fore ? std::vector<std::string>{"SF", "SE", "EE", "EF", "WE", "WF"} : std::vector<std::string>{"IP", "BFA", "BFP", "VA"};
      for (std::size_t m = 0; m < muscles.size(); ++m) {
        auto* mu = l->add_muscles();
        mu->set_name(muscles[m]);
        mu->set_stimulation(0.5 + 0.5 * std::sin(p + static_cast<double>(m)));
        mu->set_activation(0.5 + 0.45 * std::sin(p + static_cast<double>(m) - 0.3));
        mu->set_length(0.05);
        mu->set_force(10.0);
      }
    }
    log.write(topic::kLocomotionState, ls, stamp, wall(t, 0.7));

    if (k % 4 == 0) {  // 50 Hz odometry
      v1::Odometry o;
      o.set_child_frame_id("base_link");
      set_vec(o.mutable_pose()->mutable_position(), {x, y, 0.42});
      for (int c = 0; c < 36; ++c) o.add_pose_covariance(c % 7 == 0 ? 1e-3 : 0.0);
      log.write(topic::kOdometry, o, stamp, wall(t, 0.8));
    }
    if (k % 20 == 10) {  // 10 Hz laser scans, left and right
      for (const auto name : {topic::kLrfLeftScan, topic::kLrfRightScan}) {
        v1::LaserScan scan;
        scan.set_angle_min(-2.09);
        scan.set_angle_max(2.09);
        for (int r = 0; r < 683; ++r) scan.add_ranges(static_cast<float>(1.0 + 0.5 * std::sin(r * 0.01 + t)));
        log.write(name, scan, stamp, wall(t, 0.9));
      }
    }
    if (k % 13 == 0) {  // 15.4 Hz attention: topology (~130 kB), surfaces (~170 kB), affordances
      auto g = topology_frame(frame++, 25, 10, 40);
      topo_stamps.push_back(stamp);
      topo_nodes.push_back(g.nodes_size());
      topo_edges.push_back(g.edges_size());
      topo_spheres.push_back(g.attention_size());
      log.write(topic::kTopology, g, stamp, wall(t, 1.0));
      v1::Surfaces s;
      auto* region = s.add_surfaces();
      region->set_id(1);
      region->set_label(v1::SURFACE_LABEL_SAFE_GROUND);
      for (int i = 0; i < 84'000; ++i) s.add_facet_node_ids(static_cast<std::uint32_t>(128 + (i * 7) % 16'000));
      log.write(topic::kSurfaces, s, stamp, wall(t, 1.1));
      v1::Affordances a;
      log.write(topic::kAffordances, a, stamp, wall(t, 1.2));
    }
    if (k % 52 == 26) {  // 3.8 Hz ToF preview cloud (~115 kB)
      v1::PointCloud cloud;
      cloud.set_width(9600);
      cloud.set_height(1);
      for (int i = 0; i < 3 * 9600; ++i) cloud.add_xyz(static_cast<float>(0.001 * (i % 997)));
      log.write(topic::kTofCloudPreview, cloud, stamp, wall(t, 1.3));
    }
    if (k % 89 == 44) {  // 2.25 Hz heartbeats of ten services; attention is down for 3 s after its restart at 60 s
      for (std::size_t i = 0; i < services.size(); ++i) {
        if (services[i] == "attention" && t > 60.0 && t < 63.0) continue;
        heartbeat(services[i], stamp, wall(t, 2.0 + 0.1 * static_cast<double>(i)));
      }
    }
    if (k == 60 * kHz) {
      event("exited", "attention", 0, wall(t, 3.0));
      event("restart_scheduled", "attention", 0, wall(t, 3.1));
    }
    if (k == 30 * kHz) event("note", "wall_clock_node", wall(t, 3.0), wall(t, 3.2));  // a node on the wall clock: an epoch stamp
    if (k % (kHz * 12) == 25 && paths < 12) {
      v1::Path p;
      p.mutable_header()->set_frame_id("map");
      const bool solved = paths != 3 && paths != 8;  // two replans that found no path
      for (int i = 0; solved && i <= 8; ++i) {
        auto* pose = p.add_poses();
        set_vec(pose->mutable_position(), {x + (5.0 - x) * i / 8, y + (1.0 - y) * i / 8, 0.0});
      }
      p.set_planner("neural");
      p.set_replanned(paths > 0);
      p.set_status(solved ? v1::PLANNER_STATUS_EXACT_SOLUTION : v1::PLANNER_STATUS_NO_SOLUTION);
      log.write(topic::kPath, p, stamp, wall(t, 3.3));
      path_log.add(t, p);
      ++paths;
    }
  }
  v1::ScenarioResult result;
  result.set_scenario("main_job_shape");
  result.set_seed(42);
  auto* c = result.add_criteria();
  c->set_name("reach_goal");
  c->set_passed(false);
  c->set_value(std::hypot(5.0 - x, 1.0 - y));
  c->set_threshold(0.35);
  c->set_unit("m");
  result.set_success(false);
  result.set_sim_duration_ns(sim(seconds));
  result.set_wall_duration_ns(std::llround(seconds / kRtf * 1e9));
  std::ostringstream d;
  d << std::setprecision(17) << distance;
  kv(result.mutable_metrics(), "distance_m", d.str());
  kv(result.mutable_metrics(), "falls", "0");
  log.write(topic::kScenarioResult, result, sim(seconds), wall(seconds, 5.0));
  for (std::size_t i = 0; i < services.size(); ++i) event("stopped", services[i], 0, wall(seconds, 10.0 + static_cast<double>(i)));
  log.close();

  std::ofstream j(base + ".json");
  j << std::setprecision(17) << "{\n  \"seconds\": " << seconds << ",\n  \"sim_time\": true,\n  \"recorded_s\": "
    << (wall(seconds, 10.0 + static_cast<double>(services.size() - 1)) - kT0) / 1e9 << ",\n  \"topics\": {";
  bool first = true;
  for (const auto& [name, n] : log.counts()) {
    j << (first ? "" : ",") << "\n    " << json_string(name) << ": " << n;
    first = false;
  }
  j << "\n  },\n  \"gait_source\": \"/sim/ground_truth\",\n  \"legs\": {";
  int footfalls = 0, bars = 0;
  first = true;
  for (const auto& leg : leg_names) {
    const auto st = stances(contacts[leg]);
    int ff = 0;
    for (const auto& s : st) ff += s.footfall ? 1 : 0;
    footfalls += ff;
    bars += static_cast<int>(st.size());
    j << (first ? "" : ",") << "\n    " << json_string(leg) << ": {\"stances\": " << st.size() << ", \"footfalls\": " << ff << "}";
    first = false;
  }
  j << "\n  },\n  \"footfalls\": " << footfalls << ",\n  \"stances\": " << bars << ",\n  \"gait_labels\": 0,\n";
  j << "  \"topology\": {\"stamps_ns\": [";
  for (std::size_t i = 0; i < topo_stamps.size(); ++i) j << (i ? ", " : "") << topo_stamps[i];
  j << "], \"nodes\": [";
  for (std::size_t i = 0; i < topo_nodes.size(); ++i) j << (i ? ", " : "") << topo_nodes[i];
  j << "], \"edges\": [";
  for (std::size_t i = 0; i < topo_edges.size(); ++i) j << (i ? ", " : "") << topo_edges[i];
  j << "], \"spheres\": [";
  for (std::size_t i = 0; i < topo_spheres.size(); ++i) j << (i ? ", " : "") << topo_spheres[i];
  j << "]},\n  \"services\": {";
  first = true;
  for (const auto& name : services) {
    j << (first ? "" : ",") << "\n    " << json_string(name) << ": {\"beats\": " << beats[name] << ", \"restarts\": " << restarts[name] << "}";
    first = false;
  }
  j << "\n  },\n  \"joints\": " << robot.joints().size() << ",\n";
  pose_errors.json(j);
  provisions.json(j);
  path_log.json(j);
  j << "  \"scenario\": {\"success\": false, \"criteria\": 1, \"falls\": 0, \"distance_m\": " << distance << "}\n}\n";
  std::cout << "dashboard_fixture: wrote " << base << ".mcap (main-job shape, " << seconds << " s simulated; footfalls " << footfalls << ")\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << "usage: dashboard_fixture <out base path> [seconds]\n"
                 "       dashboard_fixture --main-job <out base path> [seconds (150)]\n"
                 "Writes <base>.mcap (a trotting run of the plant plus synthetic service topics),\n"
                 "<base>.json (what the dashboard must show) and <base>.expected.jsonl (every\n"
                 "message as protobuf JSON, for the decoding test). --main-job: a log of the\n"
                 "main job's topics, rates, sizes and length, on simulated stamps (<base>.mcap, .json).\n";
    return argc < 2 ? 2 : 0;
  }
  if (std::string(argv[1]) == "--main-job") {
    if (argc < 3) return 2;
    try {
      if (const auto dir = std::filesystem::path(argv[2]).parent_path(); !dir.empty()) std::filesystem::create_directories(dir);
      return write_main_job(argv[2], argc > 3 ? std::stod(argv[3]) : 150.0);
    } catch (const std::exception& e) {
      std::cerr << "dashboard_fixture: " << e.what() << "\n";
      return 1;
    }
  }
  const std::string base = argv[1];
  const double seconds = argc > 2 ? std::stod(argv[2]) : 4.0;
  try {
    if (const auto dir = std::filesystem::path(base).parent_path(); !dir.empty()) std::filesystem::create_directories(dir);
    const auto robot = robot::load_default_robot_description();
    auto plant = sim::Plant::create(robot, sim::flat_world(), sim::PlantParams{});
    std::vector<sim::JointCommand> cmd = plant.commands();
    const sim::TrotParams trot;
    Log log(base);

    std::map<std::string, std::vector<std::pair<std::int64_t, bool>>> contacts;  // leg -> (ns since start, contact)
    std::vector<Eigen::Vector3d> path;
    int falls = 0;
    bool fallen = false;
    std::vector<std::int64_t> topo_stamps;
    std::vector<int> topo_nodes, topo_edges, topo_spheres;

    v1::Goal goal;
    goal.mutable_header()->set_frame_id("map");
    set_vec(goal.mutable_target()->mutable_position(), {1.35, 0.0, 0.0});
    set_quat(goal.mutable_target()->mutable_orientation(), Eigen::Quaterniond::Identity());
    goal.set_position_tolerance(0.15);
    goal.set_yaw_tolerance(3.2);
    // A plan of n poses bulging sideways by `bulge` m; n = 0: the planner found no path.
    PathLog path_log;
    auto plan = [&](double t, int n, double bulge) {
      v1::Path p;
      p.mutable_header()->set_frame_id("map");
      for (int i = 0; i < n; ++i) {
        const double s = static_cast<double>(i) / (n - 1);
        auto* pose = p.add_poses();
        set_vec(pose->mutable_position(), {s * 1.35, bulge * std::sin(std::numbers::pi * s), 0.0});
        set_quat(pose->mutable_orientation(), Eigen::Quaterniond::Identity());
      }
      p.set_cost(n ? 3.0 + std::abs(bulge) * 3 : 0.0);
      p.set_planner("neural");
      p.set_neurons_on_path(static_cast<std::uint32_t>(n));
      p.set_planning_time_ns(t > 0 ? 4'000'000 : 2'500'000);
      p.set_replanned(t > 0);
      p.set_status(n ? v1::PLANNER_STATUS_EXACT_SOLUTION : v1::PLANNER_STATUS_NO_SOLUTION);
      log.write(topic::kPath, p, stamp_of(t));
      path_log.add(t, p);
    };
    log.write(topic::kGoal, goal, stamp_of(0));
    plan(0, 5, 0.0);
    PoseErrorLog pose_errors;
    ProvisionLog provisions;

    auto event = [&](double t, const std::string& kind, const std::string& source, const std::string& text) {
      v1::SystemEvent e;
      e.set_kind(kind);
      e.set_source(source);
      e.set_severity(kind == "exited" ? v1::LOG_LEVEL_WARN : v1::LOG_LEVEL_INFO);
      e.set_text(text);
      kv(e.mutable_fields(), "stack", "dashboard_fixture");
      log.write(topic::kEvents, e, stamp_of(t));
    };
    const std::vector<std::string> services = {"attention", "dynamixel", "locomotion"};
    for (const auto& s : services) event(0, "started", s, "pid 4242");
    const double restart_at = seconds * 0.55;
    std::map<std::string, int> restarts = {{"attention", 1}};
    std::map<std::string, int> beats;

    auto annotate = [&](double t0, double t1, const std::string& kind, const std::string& label) {
      v1::Annotation a;
      a.set_source("gait_tool");
      a.set_kind(kind);
      a.set_label(label);
      a.set_end_ns(stamp_of(t1));
      kv(a.mutable_fields(), "duty_factor", label == "trot" ? "0.5" : "1");
      log.write(topic::kAnnotations, a, stamp_of(t0));
    };

    const int periods = static_cast<int>(std::lround(seconds / kPeriod));
    const double ramp_end = trot.ramp_start + trot.ramp_time;
    int topo_frame = 0;
    for (int k = 0; k <= periods; ++k) {
      const double t = k * kPeriod;
      const std::int64_t ns = stamp_of(t);
      const sim::PlantState& s = plant.state();

      v1::GroundTruth gt;
      gt.mutable_header()->set_frame_id("map");
      auto* odom = gt.mutable_base();
      odom->mutable_header()->set_stamp_ns(ns);
      odom->mutable_header()->set_frame_id("map");
      odom->set_child_frame_id("base_link");
      set_vec(odom->mutable_pose()->mutable_position(), s.base.position);
      set_quat(odom->mutable_pose()->mutable_orientation(), s.base.orientation);
      set_vec(odom->mutable_twist()->mutable_linear(), s.base.orientation.conjugate() * s.base.linear_velocity);
      set_vec(odom->mutable_twist()->mutable_angular(), s.base.orientation.conjugate() * s.base.angular_velocity);
      v1::FootContacts fc;
      fc.mutable_header()->set_frame_id("base_link");
      for (std::size_t l = 0; l < robot.legs().size(); ++l) {
        const auto& leg = robot.legs()[l];
        const auto& foot = s.feet[l];
        const std::string name = robot.contacts()[static_cast<std::size_t>(leg.foot)].name;
        auto* f = gt.add_feet();
        f->set_name(name);
        set_vec(f->mutable_position(), foot.position);
        f->set_contact(foot.in_contact);
        set_vec(f->mutable_force(), foot.force);
        f->set_penetration(foot.penetration);
        auto* c = fc.add_feet();
        c->set_name(name);
        c->set_normal_force(foot.sensor_force);
        c->set_touch(foot.touch);
        contacts[leg.name].emplace_back(ns - kT0, foot.in_contact);
        gt.add_leg_weakness(0.0);
      }
      const double tilt = std::acos(std::clamp((s.base.orientation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
      const bool now_fallen = tilt > 1.0 || s.base.position.z() < 0.05;
      if (now_fallen && !fallen) ++falls;
      fallen = now_fallen;
      gt.set_fallen(fallen);
      log.write(topic::kGroundTruth, gt, ns);
      log.write(topic::kFootContacts, fc, ns);
      path.push_back(s.base.position);

      // 10 Hz localized pose of this period's true pose, stamped 2 ms before or after it: the
      // ground-truth sample nearest in stamp (5 ms apart) is this one, the one at or before it
      // is the previous one for half of them.
      if (k % 20 == 7) {
        const Eigen::Vector2d offset(0.02 + 0.03 * t, -0.01 * t);
        const double yaw_offset = (1.5 + 0.5 * t) * std::numbers::pi / 180;
        auto e = estimate_of(s.base.position, s.base.orientation, offset, yaw_offset);
        const std::int64_t skew = (k / 20) % 2 ? 2'000'000 : -2'000'000;
        log.write(topic::kPose, e, ns + skew, ns);
        pose_errors.add(t, offset, yaw_offset);
      }
      if (k % 10 == 3) {  // 20 Hz walking provision: stand, then trot on the ramp of S_STIM
        const double stim = std::clamp((t - trot.ramp_start) / trot.ramp_time, 0.0, 1.0);
        const bool walking = t >= trot.ramp_start;
        v1::WalkingProvision wp;
        wp.mutable_header()->set_frame_id("base_link");
        wp.set_sagittal_speed(walking ? 0.12 * stim : 0.0);
        wp.set_coronal_speed(walking ? 0.01 : 0.0);
        wp.set_turning_rate(walking ? 0.15 * std::sin(t) : 0.0);
        wp.set_speed_stimulus(stim);
        wp.set_gait_hint(walking ? v1::GAIT_HINT_TROT : v1::GAIT_HINT_STAND);
        log.write(topic::kWalkingProvision, wp, ns);
        provisions.add(wp);
      }

      v1::JointState js;
      for (std::size_t j = 0; j < robot.joints().size(); ++j) {
        auto* joint = js.add_joints();
        joint->set_name(robot.joints()[j].name);
        joint->set_position(s.joints[j].position);
        joint->set_velocity(s.joints[j].velocity);
        joint->set_effort(s.joints[j].effort);
        joint->set_temperature(35.0 + 0.5 * t);
        joint->set_voltage(12.0);
        joint->set_torque_enabled(true);
      }
      log.write(topic::kJointStates, js, ns);

      // Synthetic CPG state, phase-locked to the scripted trot (the CPG of Th. 3.2 is not run).
      v1::LocomotionState ls;
      ls.set_speed_stimulus(std::clamp((t - trot.ramp_start) / trot.ramp_time, 0.0, 1.0));
      ls.set_tick(static_cast<std::uint64_t>(k));
      for (const auto& leg : robot.legs()) {
        const bool diagonal_b = leg.name == "rf" || leg.name == "lh";
        const double p = 2 * std::numbers::pi * t / trot.period + (diagonal_b ? std::numbers::pi : 0.0);
        auto* l = ls.add_legs();
        l->set_name(leg.name);
        l->set_rg_state(std::sin(p));
        l->set_rg_adaptation(0.5 * std::sin(p - 0.5));
        l->set_rg_output(std::max(0.0, std::sin(p)));
        l->set_sensory_feedback(0.2 * std::cos(p));
        l->set_refractory(0.1);
        l->set_firing(std::sin(p) > 0.9);
        for (int n = 0; n < 4; ++n) l->add_pf_activation(std::max(0.0, std::sin(p - n * std::numbers::pi / 2)));
        l->set_phase(std::sin(p) > 0 ? v1::LEG_PHASE_SWING : v1::LEG_PHASE_STANCE);
        l->set_ground_force(s.feet[static_cast<std::size_t>(&leg - robot.legs().data())].normal_force);
        const std::vector<std::string> muscles =
            leg.fore ? std::vector<std::string>{"SF", "SE", "EE", "EF", "WE", "WF"} : std::vector<std::string>{"IP", "BFA", "BFP", "VA"};
        for (std::size_t m = 0; m < muscles.size(); ++m) {
          auto* mu = l->add_muscles();
          mu->set_name(muscles[m]);
          mu->set_stimulation(0.5 + 0.5 * std::sin(p + static_cast<double>(m)));
          mu->set_activation(0.5 + 0.45 * std::sin(p + static_cast<double>(m) - 0.3));
          mu->set_length(0.05 + 0.005 * std::cos(p + static_cast<double>(m)));
          mu->set_force(20.0 * mu->activation());
        }
      }
      log.write(topic::kLocomotionState, ls, ns);

      if (k % 20 == 0) {  // 10 Hz topology
        auto g = topology_frame(topo_frame++);
        topo_stamps.push_back(ns - kT0);
        topo_nodes.push_back(g.nodes_size());
        topo_edges.push_back(g.edges_size());
        topo_spheres.push_back(g.attention_size());
        log.write(topic::kTopology, g, ns);
      }

      if (k % 200 == 0) {  // 1 Hz heartbeats; attention is down for a second after its restart
        for (const auto& name : services) {
          if (name == "attention" && t > restart_at && t < restart_at + 1.0) continue;
          v1::Heartbeat hb;
          hb.set_node(name);
          hb.set_pid(4242);
          hb.set_host("fixture");
          hb.set_state(v1::LIFECYCLE_STATE_ACTIVE);
          hb.set_uptime_ns(std::llround(t * 1e9));
          hb.set_period_ns(1'000'000'000);
          const bool warn = name == "dynamixel" && k == 400;
          hb.set_health(warn ? v1::HEALTH_LEVEL_WARN : v1::HEALTH_LEVEL_OK);
          if (warn) hb.set_health_message("id 7: CRC mismatch");
          hb.set_cpu_percent(5.0 + k / 100.0);
          hb.set_rss_bytes(20'000'000);
          auto* loop = hb.add_loops();
          loop->set_name("control");
          loop->set_period_ns(5'000'000);
          loop->set_mean_period_ns(5'000'100);
          loop->set_jitter_p99_ns(40'000 + 1000 * k / 200);
          loop->set_jitter_max_ns(90'000);
          loop->set_exec_mean_ns(200'000 + 10'000 * (k / 200) + (name == "attention" ? 1'000'000 : 0));
          loop->set_exec_max_ns(900'000);
          loop->set_iterations(static_cast<std::uint64_t>(k));
          auto* ts = hb.add_topics();
          ts->set_topic(std::string(topic::kJointStates));
          ts->set_received(static_cast<std::uint64_t>(k));
          ts->set_rate_hz(200.0);
          ts->set_latency_mean_ns(150'000);
          log.write(topic::kHeartbeat, hb, ns);
          ++beats[name];
        }
      }
      if (k == static_cast<int>(std::lround(restart_at / kPeriod))) {
        event(t, "exited", "attention", "signal 11 (SIGSEGV)");
        event(t, "restart_scheduled", "attention", "restart 1 in 0.5 s");
      }
      if (k == periods / 2) plan(t, 7, 0.12);
      if (k == periods * 7 / 10) plan(t, 0, 0.0);  // no solution: the robot has no path
      if (k == periods * 17 / 20) plan(t, 6, -0.1);

      if (k == periods) break;
      sim::trot_targets(robot, trot, t, cmd);
      plant.set_commands(cmd);
      v1::JointCommand jc;
      jc.set_source("scripted_trot");
      jc.set_valid_for_ns(100'000'000);
      for (std::size_t j = 0; j < robot.joints().size(); ++j) {
        if (robot.joints()[j].group != robot::JointGroup::kLeg) continue;
        auto* c = jc.add_joints();
        c->set_name(robot.joints()[j].name);
        c->set_mode(v1::JOINT_CONTROL_MODE_POSITION);
        c->set_position(cmd[j].position);
      }
      log.write(topic::kJointCommands, jc, ns);
      for (int half = 0; half < 2; ++half) {  // 400 Hz IMU: two samples per control period
        const auto& imu_s = plant.state().imu;
        v1::Imu imu;
        imu.mutable_header()->set_frame_id("imu_link");
        set_quat(imu.mutable_orientation(), imu_s.orientation);
        set_vec(imu.mutable_angular_velocity(), imu_s.angular_velocity);
        set_vec(imu.mutable_linear_acceleration(), imu_s.specific_force);
        log.write(topic::kImu, imu, stamp_of(t + half * kPeriod / 2));
        if (plant.advance(kPeriod / 2) != sim::StepStatus::kOk) throw std::runtime_error("plant diverged at " + std::to_string(t) + " s");
      }
    }
    annotate(0, trot.ramp_start, "gait", "stand");
    annotate(trot.ramp_start, ramp_end, "phase", "ramp");  // not a gait label
    annotate(ramp_end, seconds, "gait", "trot");

    double distance = 0;
    for (std::size_t i = 1; i < path.size(); ++i) distance += (path[i] - path[i - 1]).head<2>().norm();
    const Eigen::Vector2d end = path.back().head<2>();
    const double to_goal = (end - Eigen::Vector2d(1.35, 0.0)).norm();
    v1::ScenarioResult result;
    result.set_scenario("dashboard_fixture");
    result.set_seed(7);
    auto criterion = [&](const std::string& name, bool passed, double value, double threshold, const std::string& unit) {
      auto* c = result.add_criteria();
      c->set_name(name);
      c->set_passed(passed);
      c->set_value(value);
      c->set_threshold(threshold);
      c->set_unit(unit);
    };
    criterion("no_fall", falls == 0, falls, 0, "1");
    criterion("distance", distance >= 0.3, distance, 0.3, "m");
    criterion("reached_goal", to_goal <= 0.15, to_goal, 0.15, "m");
    result.set_success(falls == 0 && distance >= 0.3 && to_goal <= 0.15);
    result.set_sim_duration_ns(std::llround(seconds * 1e9));
    result.set_wall_duration_ns(std::llround(seconds * 1e9));
    std::ostringstream d;
    d << std::setprecision(17) << distance;
    kv(result.mutable_metrics(), "distance_m", d.str());
    kv(result.mutable_metrics(), "falls", std::to_string(falls));
    log.write(topic::kScenarioResult, result, stamp_of(seconds));
    log.close();

    // A log with IMU, heartbeats and a localized pose only (a robot without the simulation): the
    // map draws the estimate, the other panels must say that they have no data.
    {
      Log sparse(base + "_sparse");
      for (int i = 0; i < 10; ++i) {
        auto e = estimate_of({0.05 * i, 0.0, 0.3}, Eigen::Quaterniond::Identity(), {0.0, 0.0}, 0.0);
        sparse.write(topic::kPose, e, stamp_of(i * 0.1));
      }
      for (int i = 0; i < 400; ++i) {
        v1::Imu imu;
        imu.mutable_header()->set_frame_id("imu_link");
        set_quat(imu.mutable_orientation(), Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * std::sin(i * 0.05), Eigen::Vector3d::UnitX())));
        sparse.write(topic::kImu, imu, stamp_of(i * kPeriod / 2));
      }
      v1::Heartbeat hb;
      hb.set_node("imu");
      hb.set_state(v1::LIFECYCLE_STATE_ACTIVE);
      hb.set_health(v1::HEALTH_LEVEL_OK);
      sparse.write(topic::kHeartbeat, hb, stamp_of(0.5));
      sparse.close();
    }

    std::ofstream j(base + ".json");
    j << std::setprecision(17) << "{\n  \"seconds\": " << seconds << ",\n  \"topics\": {";
    bool first = true;
    for (const auto& [name, n] : log.counts()) {
      j << (first ? "" : ",") << "\n    " << json_string(name) << ": " << n;
      first = false;
    }
    j << "\n  },\n  \"gait_source\": \"/sim/ground_truth\",\n  \"legs\": {";
    int footfalls = 0, bars = 0;
    first = true;
    for (const auto& leg : robot.legs()) {
      const auto st = stances(contacts[leg.name]);
      int ff = 0;
      for (const auto& s : st) ff += s.footfall ? 1 : 0;
      footfalls += ff;
      bars += static_cast<int>(st.size());
      j << (first ? "" : ",") << "\n    " << json_string(leg.name) << ": {\"stances\": " << st.size() << ", \"footfalls\": " << ff << "}";
      first = false;
    }
    j << "\n  },\n  \"footfalls\": " << footfalls << ",\n  \"stances\": " << bars << ",\n  \"gait_labels\": 2,\n";
    j << "  \"topology\": {\"stamps_ns\": [";
    for (std::size_t i = 0; i < topo_stamps.size(); ++i) j << (i ? ", " : "") << topo_stamps[i];
    j << "], \"nodes\": [";
    for (std::size_t i = 0; i < topo_nodes.size(); ++i) j << (i ? ", " : "") << topo_nodes[i];
    j << "], \"edges\": [";
    for (std::size_t i = 0; i < topo_edges.size(); ++i) j << (i ? ", " : "") << topo_edges[i];
    j << "], \"spheres\": [";
    for (std::size_t i = 0; i < topo_spheres.size(); ++i) j << (i ? ", " : "") << topo_spheres[i];
    j << "]},\n  \"services\": {";
    first = true;
    for (const auto& name : services) {
      j << (first ? "" : ",") << "\n    " << json_string(name) << ": {\"beats\": " << beats[name] << ", \"restarts\": " << restarts[name] << "}";
      first = false;
    }
    j << "\n  },\n  \"joints\": " << robot.joints().size() << ",\n  \"leg_joints_commanded\": 16,\n";
    j << "  \"sparse\": " << json_string(base + "_sparse") << ",\n  \"sparse_panels\": [\"map\", \"imu\", \"health\"],\n";
    pose_errors.json(j);
    provisions.json(j);
    path_log.json(j);
    j << "  \"scenario\": {\"success\": " << (result.success() ? "true" : "false") << ", \"criteria\": " << result.criteria_size()
      << ", \"falls\": " << falls << ", \"distance_m\": " << distance << "}\n}\n";
    std::cout << "dashboard_fixture: wrote " << base << ".mcap (" << seconds << " s; footfalls " << footfalls << ", falls " << falls
              << ", distance " << std::setprecision(3) << distance << " m)\n";
  } catch (const std::exception& e) {
    std::cerr << "dashboard_fixture: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
