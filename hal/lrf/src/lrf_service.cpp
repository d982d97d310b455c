// felis_hal_lrf: the dual laser range finder service (SPEC §4, Th. App. A.2.2). A thin shell:
// the SCIP codec, scan conversion, sweep planner and sweep assembly are the libraries in
// hal/lrf; this file wires them to the serial ports (backend real) or to the simulation's
// /sim/hw/lrf/* topics (backend sim), to the node clock and to the topics.
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "felis/hal/lrf/scan_conversion.h"
#include "felis/hal/lrf/sweep.h"
#include "felis/hal/lrf/urg_driver.h"
#include "felis/node/node.h"
#include "felis/robot/robot_description.h"
#include "felis/v1/actuation.pb.h"
#include "felis/v1/sensors.pb.h"

namespace felis::hal::lrf {

namespace {

using SteadyClock = std::chrono::steady_clock;
namespace topic = registry::topic;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// What is wrong with one LRF, for the node's health: a lasting condition (disconnected) and the
// latest transient fault (bad checksum, lost scans), held for `health_hold` after it happened.
struct DeviceHealth {
  v1::HealthLevel lasting = v1::HEALTH_LEVEL_OK;
  std::string lasting_message;
  // Latest transient fault of each kind (bad scan, missed scans, rejected input) and until when it counts.
  std::array<std::string, 3> transient_message;
  std::array<SteadyClock::time_point, 3> transient_until{};
  SteadyClock::time_point last_scan = SteadyClock::now();
  std::uint64_t scans = 0;
  std::uint64_t faults = 0;
};

}  // namespace

class LrfService : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    using node::Range;
    node::ParamSchema s(std::move(name));
    s.add_string("backend", "real", "real: two URGs on serial ports; sim: the simulation's /sim/hw/lrf/* scans",
                 {"real", "sim"});
    s.add_string("left.port", "/dev/ttyACM0", "Serial device of the left URG-04LX (backend real)");
    s.add_string("right.port", "/dev/ttyACM1", "Serial device of the right URG-04LX (backend real)");
    s.add_int("baud", 115200, Range::closed(9600, 921600), "bit/s", "Serial bit rate (ignored by USB CDC ports)");
    s.add_int("steps.first", 44, Range::closed(0, 1023), "", "First SCIP step requested (URG-04LX AMIN: 44)");
    s.add_int("steps.last", 725, Range::closed(0, 1023), "", "Last SCIP step requested (URG-04LX AMAX: 725)");
    s.add_int("steps.cluster", 1, Range::closed(1, 99), "", "Adjacent steps merged into one ray (minimum range)");
    s.add_double("scan_timeout", 0.5, Range::closed(0.15, 10), "s",
                 "No scan for this long: health ERROR and reconnect (sim: health WARN)");
    s.add_double("reconnect_period", 0.5, Range::closed(0.05, 10), "s", "Time between reconnection attempts");
    s.add_double("health_hold", 3.0, Range::closed(0, 60), "s",
                 "A transient fault (bad checksum, lost scans) keeps health at WARN this long");
    s.add_bool("sweep.enabled", true, "Command the tilt servos (triangle wave) on /actuators/joint_commands");
    s.add_double("sweep.lower", -2.0, Range::closed(-3.2, 3.2), "rad", "Tilt joint angle at one reversal");
    s.add_double("sweep.upper", 2.0, Range::closed(-3.2, 3.2), "rad", "Tilt joint angle at the other reversal");
    s.add_double("sweep.velocity", 2.094, Range::closed(0.01, 6.0), "rad/s",
                 "Tilt speed; one sweep takes (upper - lower) / velocity");
    s.add_bool("sweep.include_scans", false, "Copy the raw scans into each /sensors/lrf/sweep message");
    s.add_double("command_rate", 50.0, Range::closed(20, 200), "Hz", "Rate of the tilt servo targets");
    s.add_double("tilt_max_age", 0.1, Range::closed(0, 1), "s",
                 "backend real: the newest joint state may be this much older than a scan to give its tilt");
    s.add_string("robot_description", "", "Robot description file; empty: the default (felis_cat.yaml)");
    return s;
  }

  explicit LrfService(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}
  ~LrfService() override { stop_drivers(); }

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    // Errors name where the offending value came from: "lrf.yaml:4: sweep.upper: ...".
    auto at = [&p](const std::string& key) { return p.source(key) + ": " + key + ": "; };
    try {
      const std::string& file = p.get_string("robot_description");
      robot_ = std::make_unique<robot::RobotDescription>(file.empty() ? robot::load_default_robot_description()
                                                                      : robot::load_robot_description(file));
    } catch (const std::exception& e) {
      log().error("configure: {}robot description: {}", at("robot_description"), e.what());
      return node::CallbackResult::kFailure;
    }
    try {
      sweep_params_ = SweepParams::validated(p.get_double("sweep.lower"), p.get_double("sweep.upper"),
                                             p.get_double("sweep.velocity"), robot_.get());
      assembler_.emplace(sweep_params_, *robot_, p.get_bool("sweep.include_scans"));
    } catch (const std::exception& e) {
      log().error("configure: {}{}", at("sweep.upper"), e.what());
      return node::CallbackResult::kFailure;
    }
    if (p.get_int("steps.last") < p.get_int("steps.first")) {
      log().error("configure: {}{} below steps.first {}", at("steps.last"), p.get_int("steps.last"),
                  p.get_int("steps.first"));
      return node::CallbackResult::kFailure;
    }
    sim_ = p.get_string("backend") == "sim";
    scan_timeout_ = seconds(p.get_double("scan_timeout"));
    health_hold_ = seconds(p.get_double("health_hold"));
    tilt_max_age_ns_ = seconds(p.get_double("tilt_max_age")).count();
    scan_pub_[kLeft] = create_publisher<v1::LaserScan>(topic::kLrfLeftScan);
    scan_pub_[kRight] = create_publisher<v1::LaserScan>(topic::kLrfRightScan);
    sweep_pub_ = create_publisher<v1::LaserSweep>(topic::kLrfSweep);
    if (p.get_bool("sweep.enabled")) {
      command_pub_ = create_publisher<v1::JointCommand>(topic::kJointCommands);
      const auto period = std::chrono::duration_cast<node::Duration>(seconds(1.0 / p.get_double("command_rate")));
      timers_.push_back(
          create_timer("tilt_commands", period, [this, period](const node::TimerTick& t) {
            // In lock-step the simulation applies the targets by stamp: a late tick sends the
            // deadlines it skipped too, so that every run sends the same targets.
            if (lockstep())
              for (std::uint64_t k = t.missed; k > 0; --k)
                publish_tilt_commands(t.scheduled - static_cast<std::int64_t>(k) * period);
            publish_tilt_commands(t.scheduled);
          }));
    }
    timers_.push_back(
        create_timer("health", std::chrono::milliseconds(100), [this](const node::TimerTick&) { update_health(); }));
    if (sim_) {
      // REP-117 ranges are +-inf / NaN by design: these scans are validated here, not by the IPC layer.
      ipc::SubscriberOptions opts;
      opts.reject_non_finite = false;
      for (int side : {kLeft, kRight}) {
        const auto name = side == kLeft ? topic::kSimLrfLeftScan : topic::kSimLrfRightScan;
        sim_sub_[side] = std::make_unique<ipc::Subscriber<v1::LaserScan>>(
            participant(), registry::require_topic(name),
            [this, side](const v1::LaserScan& m, const ipc::SampleMeta&) {
              auto copy = std::make_shared<v1::LaserScan>(m);
              executor().post([this, side, copy] { on_sim_scan(side, *copy); });
            },
            opts);
      }
    } else {
      joint_sub_ = create_subscription<v1::JointState>(topic::kJointStates,
                                                       [this](const v1::JointState& m) { on_joint_state(m); });
    }
    log().info("configured: backend {}, sweep [{:.3f}, {:.3f}] rad at {:.3f} rad/s ({:.2f} s per sweep)",
               p.get_string("backend"), sweep_params_.lower, sweep_params_.upper, sweep_params_.velocity,
               sweep_params_.half_period());
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_activate() override {
    epoch_ns_ = now().count();
    sweep_state_.reset();
    for (auto& h : health_) h = DeviceHealth{};
    if (!sim_) {
      const auto& p = params();
      for (int side : {kLeft, kRight}) {
        UrgDriverConfig c;
        c.name = std::string("lrf ") + side_name(side);
        c.port = p.get_string(side == kLeft ? "left.port" : "right.port");
        c.baud = static_cast<int>(p.get_int("baud"));
        c.start_step = static_cast<int>(p.get_int("steps.first"));
        c.end_step = static_cast<int>(p.get_int("steps.last"));
        c.cluster = static_cast<int>(p.get_int("steps.cluster"));
        c.scan_timeout = std::chrono::duration_cast<std::chrono::milliseconds>(scan_timeout_);
        c.reconnect_period =
            std::chrono::duration_cast<std::chrono::milliseconds>(seconds(p.get_double("reconnect_period")));
        health_[side].lasting = v1::HEALTH_LEVEL_ERROR;
        health_[side].lasting_message = c.name + " (" + c.port.string() + "): connecting";
        drivers_[side] = std::make_unique<UrgDriver>(
            c,
            [this, side](const UrgScan& s) {
              auto copy = std::make_shared<UrgScan>(s);
              executor().post([this, side, copy] { on_device_scan(side, *copy); });
            },
            [this, side](const UrgEvent& e) { executor().post([this, side, e] { on_device_event(side, e); }); });
        drivers_[side]->start();
      }
    }
    update_health();
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_deactivate() override {
    stop_drivers();
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_cleanup() override {
    for (const auto id : timers_) cancel_timer(id);
    timers_.clear();
    for (auto& s : sim_sub_) s.reset();
    joint_sub_.reset();
    for (auto& p : scan_pub_) p.reset();
    sweep_pub_.reset();
    command_pub_.reset();
    command_.Clear();
    for (auto& g : geometry_) g.reset();
    for (auto& t : tilt_) t.clear();
    assembler_.reset();
    robot_.reset();
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_shutdown(node::State) override {
    stop_drivers();
    return node::CallbackResult::kSuccess;
  }

 private:
  void stop_drivers() {
    for (auto& d : drivers_) d.reset();
  }

  void on_joint_state(const v1::JointState& m) {
    for (const auto& j : m.joints())
      for (int side : {kLeft, kRight})
        if (j.name() == assembler_->mounts[side].tilt_joint) tilt_[side].add(m.header().stamp_ns(), j.position());
  }

  void on_device_event(int side, const UrgEvent& e) {
    auto& h = health_[side];
    using K = UrgEvent::Kind;
    switch (e.kind) {
      case K::kConnected:
        h.lasting = v1::HEALTH_LEVEL_OK;
        h.lasting_message.clear();
        h.last_scan = SteadyClock::now();
        log().info("{}", e.message);
        break;
      case K::kConnectFailed:
      case K::kDisconnected:
      case K::kTimeout:
        h.lasting = v1::HEALTH_LEVEL_ERROR;
        h.lasting_message = e.message;
        ++h.faults;
        log().error("{}", e.message);
        break;
      case K::kBadScan:
      case K::kMissedScans: {
        const int slot = e.kind == K::kBadScan ? 0 : 1;
        h.transient_message[slot] = e.message;
        h.transient_until[slot] = SteadyClock::now() + health_hold_;
        ++h.faults;
        log().warn("{}", e.message);
        break;
      }
    }
    update_health();
  }

  void on_device_scan(int side, const UrgScan& s) {
    if (!geometry_[side] || s.scan.request.start_step != request_[side].start_step ||
        s.scan.request.end_step != request_[side].end_step || s.scan.request.cluster != request_[side].cluster) {
      try {
        geometry_[side] = scan_geometry(s.sensor, s.scan.request);
        request_[side] = s.scan.request;
      } catch (const std::exception& e) {
        log().warn("lrf {}: {}", side_name(side), e.what());
        return;
      }
    }
    const ScanGeometry& g = *geometry_[side];
    if (s.session != session_[side]) {
      session_[side] = s.session;
      scan_clock_[side].reset();
    }
    const auto age = SteadyClock::now() - s.received;
    const std::int64_t received = now().count() - std::chrono::duration_cast<std::chrono::nanoseconds>(age).count();
    const std::int64_t stamp = scan_clock_[side].step0_host_ns(s.scan.timestamp, received, g.last_ray_delay) +
                               seconds(g.first_ray_delay).count();
    const auto tilt = tilt_[side].at(stamp, tilt_max_age_ns_);
    if (!tilt)
      no_tilt_[side] = true;
    else
      no_tilt_[side] = false;
    to_laser_scan(s.sensor, g, s.scan.values, assembler_->mounts[side].frame_id, stamp, tilt ? tilt->position : 0.0,
                  tilt ? tilt->velocity : 0.0, scan_msg_[side]);
    note_scan(side);
    scan_pub_[side]->publish(scan_msg_[side], ipc::Stamp::kKeep);
    if (tilt) assemble(side, scan_msg_[side]);
  }

  void on_sim_scan(int side, v1::LaserScan& scan) {
    const char* problem = nullptr;
    if (scan.ranges_size() == 0)
      problem = "no ranges";
    else if (!(scan.angle_increment() > 0) || !std::isfinite(scan.angle_min()) || !std::isfinite(scan.angle_max()))
      problem = "angles not finite or angle_increment <= 0";
    else if (!std::isfinite(scan.tilt()) || !std::isfinite(scan.tilt_velocity()) ||
             !std::isfinite(scan.time_increment()) || !std::isfinite(scan.range_min()) ||
             !std::isfinite(scan.range_max()))
      problem = "tilt, time_increment or range limits not finite";
    if (problem != nullptr) {
      auto& h = health_[side];
      h.transient_message[2] = std::string("lrf ") + side_name(side) + ": rejected simulated scan: " + problem;
      h.transient_until[2] = SteadyClock::now() + health_hold_;
      log().warn("{}", h.transient_message[2]);
      update_health();
      return;
    }
    scan.mutable_header()->set_frame_id(assembler_->mounts[side].frame_id);
    note_scan(side);
    scan_pub_[side]->publish(scan, ipc::Stamp::kKeep);
    assemble(side, scan);
  }

  void note_scan(int side) {
    auto& h = health_[side];
    h.last_scan = SteadyClock::now();
    ++h.scans;
    if (sim_ && h.lasting != v1::HEALTH_LEVEL_OK) {
      h.lasting = v1::HEALTH_LEVEL_OK;
      h.lasting_message.clear();
      update_health();
    }
  }

  void assemble(int side, const v1::LaserScan& scan) {
    if (add_scan(*assembler_, sweep_state_, side, scan, epoch_ns_, sweep_msg_)) {
      sweep_pub_->publish(sweep_msg_, ipc::Stamp::kKeep);
      sweep_msg_.Clear();
    }
  }

  // `t`: the timer's grid time, not the clock's when it ran, so that under sim time the targets
  // and their stamps are the same from run to run (the simulation's lock-step applies them by stamp).
  void publish_tilt_commands(node::Time t) {
    const SweepTarget target = sweep_target(sweep_params_, (t.count() - epoch_ns_) * 1e-9);
    if (command_.joints_size() == 0) {
      command_.set_source("lrf");
      for (int side : {kLeft, kRight}) {
        auto* j = command_.add_joints();
        j->set_name(assembler_->mounts[side].tilt_joint);
        j->set_mode(v1::JOINT_CONTROL_MODE_POSITION);
      }
    }
    for (auto& j : *command_.mutable_joints()) {
      // Equal joint angles: the mirrored axes of the description make the motion counter-rotating.
      j.set_position(target.position);
      j.set_velocity(1.5 * sweep_params_.velocity);  // profile limit, headroom to track the wave
    }
    command_.mutable_header()->set_stamp_ns(t.count());
    command_pub_->publish(command_, ipc::Stamp::kKeep);
  }

  void update_health() {
    const auto now_steady = SteadyClock::now();
    v1::HealthLevel level = v1::HEALTH_LEVEL_OK;
    std::string message;
    auto add = [&](v1::HealthLevel l, const std::string& m) {
      if (l > level) level = l;
      if (!m.empty()) message += (message.empty() ? "" : "; ") + m;
    };
    for (int side : {kLeft, kRight}) {
      auto& h = health_[side];
      if (h.lasting != v1::HEALTH_LEVEL_OK) add(h.lasting, h.lasting_message);
      for (std::size_t k = 0; k < h.transient_message.size(); ++k)
        if (now_steady < h.transient_until[k]) add(v1::HEALTH_LEVEL_WARN, h.transient_message[k]);
      if (sim_ && now_steady - h.last_scan > scan_timeout_) {
        const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now_steady - h.last_scan).count();
        add(v1::HEALTH_LEVEL_WARN,
            std::string("lrf ") + side_name(side) + ": no simulated scan for " + std::to_string(ms) + " ms");
      }
      if (!sim_ && no_tilt_[side] && h.lasting == v1::HEALTH_LEVEL_OK)
        add(v1::HEALTH_LEVEL_WARN, std::string("lrf ") + side_name(side) + ": no recent " +
                                       std::string(topic::kJointStates) + " for " +
                                       assembler_->mounts[side].tilt_joint + "; sweeps paused");
    }
    if (level != health_level_ || message != health_message_) {
      health_level_ = level;
      health_message_ = message;
      set_health(level, message);
    }
  }

  bool sim_ = false;
  std::unique_ptr<robot::RobotDescription> robot_;
  SweepParams sweep_params_;
  std::optional<SweepAssembler> assembler_;
  SweepState sweep_state_;
  std::int64_t epoch_ns_ = 0;
  std::chrono::nanoseconds scan_timeout_{0};
  std::chrono::nanoseconds health_hold_{0};
  std::int64_t tilt_max_age_ns_ = 0;

  std::array<std::unique_ptr<Publisher<v1::LaserScan>>, 2> scan_pub_;
  std::unique_ptr<Publisher<v1::LaserSweep>> sweep_pub_;
  std::unique_ptr<Publisher<v1::JointCommand>> command_pub_;
  std::unique_ptr<ipc::Subscriber<v1::JointState>> joint_sub_;
  std::array<std::unique_ptr<ipc::Subscriber<v1::LaserScan>>, 2> sim_sub_;

  std::array<TiltHistory, 2> tilt_{TiltHistory(512), TiltHistory(512)};
  std::array<bool, 2> no_tilt_{false, false};
  std::array<std::optional<ScanGeometry>, 2> geometry_;
  std::array<ScanClock, 2> scan_clock_;
  std::array<std::uint64_t, 2> session_{0, 0};
  std::array<scip::RangeRequest, 2> request_;
  std::array<v1::LaserScan, 2> scan_msg_;
  v1::LaserSweep sweep_msg_;
  v1::JointCommand command_;
  std::array<DeviceHealth, 2> health_;
  v1::HealthLevel health_level_ = v1::HEALTH_LEVEL_OK;
  std::string health_message_;
  std::vector<node::TimerId> timers_;
  std::array<std::unique_ptr<UrgDriver>, 2> drivers_;  // last: stopped first on destruction
};

}  // namespace felis::hal::lrf

int main(int argc, char** argv) {
  return felis::node::run_node<felis::hal::lrf::LrfService>(
      argc, argv, "hal_lrf",
      "Dual laser range finder (2 x Hokuyo URG-04LX-UG01 on tilt servos): 2D scans, tilt sweep commands and "
      "assembled 3D sweeps; backend real (SCIP 2.0 on serial ports) or sim (/sim/hw/lrf/*)");
}
