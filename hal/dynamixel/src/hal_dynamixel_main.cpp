// felis_hal_dynamixel: the Dynamixel bus service (SPEC §4). A thin shell over the joint core
// (joint_core.h) with two backends chosen by `backend`:
//   real  the bus master on a serial port, in a bus thread of its own: one sync write of the
//         goals and one sync read of the states per control period, reconnection after unplug;
//   sim   /sim/hw/joint_states in, /sim/hw/joint_commands out (the simulated-device contract).
// Both subscribe /actuators/joint_commands and publish /sensors/joint_states.
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "felis/hal/dynamixel/bus_master.h"
#include "felis/hal/dynamixel/joint_core.h"
#include "felis/node/node.h"
#include "felis/v1/actuation.pb.h"
#include "felis/v1/sensors.pb.h"

using namespace felis;
using namespace felis::hal::dynamixel;
using SteadyClock = std::chrono::steady_clock;

namespace {

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

}  // namespace

class DynamixelHal : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    node::ParamSchema s(std::move(name));
    s.add_string("backend", "real", "real: serial bus; sim: /sim/hw/joint_states and /sim/hw/joint_commands",
                 {"real", "sim"});
    s.add_string("device", "/dev/dynamixel", "Serial device of the bus (udev symlink of the U2D2/FTDI adapter)");
    s.add_int("baud", 3'000'000, node::Range::closed(9600, 4'000'000), "bit/s",
              "Bus baud rate (9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000); the 23 servos "
              "need >= 2 Mbit/s for a 5 ms period (README)");
    s.add_double_list("ids", std::vector<double>{}, node::Range::closed(0, 252), std::nullopt, "",
                      "Dynamixel ids on this bus; empty: every joint of the robot description");
    s.add_string("robot_description", "", "Robot description file; empty: the default (felis_cat.yaml)");
    s.add_double("control_period", 0.005, node::Range::closed(0.001, 0.1), "s", "Bus cycle period (real backend)");
    s.add_double("watchdog_timeout", 0.1, node::Range::closed(0.005, 10), "s",
                 "A joint without a fresh command for this long is handled per watchdog_action "
                 "(JointCommand.valid_for_ns overrides it per message)");
    s.add_string("watchdog_action", "hold", "What an expired joint does", {"hold", "torque_off"});
    s.add_string("on_deactivate", "hold", "State the servos are left in on deactivate/shutdown",
                 {"hold", "torque_off"});
    s.add_double("timeout_margin", 0.001, node::Range::closed(0.0001, 0.05), "s",
                 "Reply timeout beyond the computed transfer time of a transaction");
    s.add_double("reconnect_interval", 0.5, node::Range::closed(0.05, 10), "s", "Retry period after the bus is lost");
    s.add_int("absent_after", 20, node::Range::closed(1, 10000), "periods",
              "Silent periods before a servo leaves the sync read (then it is pinged)");
    s.add_int("slow_every", 4, node::Range::closed(1, 1000), "periods",
              "Periods between reads of voltage/temperature (one servo each, round-robin)");
    s.add_int("return_delay", 0, node::Range::closed(0, 254), "2 us",
              "Return Delay Time written to every servo on connect (torque off only)");
    s.add_int("realtime_priority", 0, node::Range::closed(0, 99), "",
              "SCHED_FIFO priority of the bus thread; 0: normal scheduling");
    s.add_double("stats_period", 5.0, node::Range::closed(0.1, 3600), "s", "Period of the bus statistics log line");
    return s;
  }
  explicit DynamixelHal(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}
  ~DynamixelHal() override { stop_bus(false); }

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    sim_ = p.get_string("backend") == "sim";
    try {
      const auto& path = p.get_string("robot_description");
      const auto robot = path.empty() ? robot::load_default_robot_description() : robot::load_robot_description(path);
      std::vector<int> ids;
      for (const double id : p.get_double_list("ids")) {
        if (id != std::floor(id)) throw std::invalid_argument(fmt::format("ids: {} is not an integer", id));
        ids.push_back(static_cast<int>(id));
      }
      core_ = JointCoreParams::from_description(robot, ids, seconds(p.get_double("watchdog_timeout")),
                                                *watchdog_action_from_string(p.get_string("watchdog_action")));
    } catch (const std::exception& e) {
      log().error("configure: {}", e.what());
      return node::CallbackResult::kFailure;
    }
    deactivate_action_ = *watchdog_action_from_string(p.get_string("on_deactivate"));
    state_ = make_state(core_);
    const std::size_t n = core_.joints.size();
    goals_.assign(n, ServoGoal{});
    readings_.assign(n, ServoReading{});
    present_.assign(n, std::numeric_limits<double>::quiet_NaN());
    snapshot_health_.assign(n, ServoHealth{});
    snapshot_readings_.assign(n, ServoReading{});
    previous_health_.assign(n, ServoHealth{});
    last_seen_.assign(n, Seen{});
    durations_.assign(4096, 0);

    states_pub_ = create_publisher<v1::JointState>(registry::topic::kJointStates);
    commands_sub_ = create_subscription<v1::JointCommand>(
        registry::topic::kJointCommands, [this](const v1::JointCommand& m) { on_command(m); });
    if (sim_) {
      sim_commands_pub_ = create_publisher<v1::JointCommand>(registry::topic::kSimJointCommands);
      sim_states_sub_ = create_subscription<v1::JointState>(
          registry::topic::kSimJointStates, [this](const v1::JointState& m) { on_sim_state(m); });
    } else {
      if (!SerialPort::is_supported_baud(static_cast<int>(p.get_int("baud")))) {
        log().error("configure: baud: {} is not a supported rate", p.get_int("baud"));
        return node::CallbackResult::kFailure;
      }
      BusParams bus;
      bus.device = p.get_string("device");
      bus.baud = static_cast<int>(p.get_int("baud"));
      bus.timeout_margin = std::chrono::duration_cast<std::chrono::microseconds>(seconds(p.get_double("timeout_margin")));
      bus.absent_after = static_cast<int>(p.get_int("absent_after"));
      bus.slow_every = static_cast<int>(p.get_int("slow_every"));
      bus.return_delay_raw = static_cast<std::uint8_t>(p.get_int("return_delay"));
      std::vector<BusServo> servos;
      for (const auto& j : core_.joints) servos.push_back({j.id, j.type});
      master_.emplace(bus, servos);
    }
    health_timer_ = create_timer("health", std::chrono::milliseconds(100), [this](const node::TimerTick&) { update_health(); });
    log().info("{} backend, {} joints{}", sim_ ? "sim" : "real", n,
               sim_ ? "" : fmt::format(", {} at {} bit/s", p.get_string("device"), p.get_int("baud")));
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_activate() override {
    {
      std::lock_guard lock(core_mutex_);
      reset_holds(state_);
      for (auto& s : state_.slots) s.commanded = false;  // commands from before activation do not count
    }
    active_ = true;
    if (!sim_) start_bus();
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_deactivate() override {
    leave(deactivate_action_);
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_shutdown(node::State from) override {
    if (from == node::State::kActive) leave(deactivate_action_);
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_cleanup() override {
    cancel_timer(health_timer_);
    master_.reset();
    sim_commands_pub_.reset();
    sim_states_sub_.reset();
    return node::CallbackResult::kSuccess;
  }

 private:
  struct Seen {
    std::int64_t no_response_ns = -1, bad_packet_ns = -1, status_error_ns = -1;
  };

  // Deactivate/shutdown: the servos end in a defined state (hold where they are, or limp).
  void leave(WatchdogAction action) {
    active_ = false;
    if (sim_) {
      v1::JointCommand out;
      {
        std::lock_guard lock(core_mutex_);
        for (std::size_t i = 0; i < state_.slots.size(); ++i) {
          auto& s = state_.slots[i];
          s.commanded = false;
          s.hold_valid = s.hold_valid || std::isfinite(present_[i]);
          if (std::isfinite(present_[i])) s.hold_position = present_[i];
          s.effective = action == WatchdogAction::kTorqueOff ? EffectiveCommand{v1::JOINT_CONTROL_MODE_TORQUE_OFF}
                        : s.hold_valid ? EffectiveCommand{v1::JOINT_CONTROL_MODE_POSITION, s.hold_position}
                                       : EffectiveCommand{};
        }
        to_command(core_, state_, out);
      }
      out.set_source(name());
      if (sim_commands_pub_ && out.joints_size() > 0) sim_commands_pub_->publish(out);
      return;
    }
    stop_bus(true, action);
  }

  void start_bus() {
    stop_bus(false);
    bus_thread_ = std::jthread([this](std::stop_token st) { bus_loop(st); });
  }

  void stop_bus(bool apply_action, WatchdogAction action = WatchdogAction::kHold) {
    leave_action_ = action;
    apply_leave_action_ = apply_action;
    if (bus_thread_.joinable()) {
      bus_thread_.request_stop();
      bus_thread_.join();
      log().info("{}", stats_line("bus stopped"));
    }
  }

  void on_command(const v1::JointCommand& m) {
    if (!active_) return;
    CommandReport report;
    {
      std::lock_guard lock(core_mutex_);
      report = accept_command(core_, state_, m, now().count());
      if (report.clamped > 0) {
        ++clamped_messages_;
        last_clamp_ = report.problem;
      }
    }
    if (report.rejected > 0 && report.accepted == 0)
      throw std::invalid_argument(report.problem);  // counted as rejected by the node
    if (report.rejected > 0) ++partially_rejected_;
    if (sim_) forward_sim_goals(m.header().stamp_ns(), m.source(), m.valid_for_ns(), &m);
  }

  // Lock-step contract: every incoming command is forwarded at once, with the incoming
  // message's stamp and source, as the effective goals of the joints it names (`only`; all
  // joints without it): the simulation applies each writer's goals at a period of its own
  // (simulation/service/README.md), so one writer's message must not carry another's goals.
  void forward_sim_goals(std::int64_t stamp_ns, const std::string& source, std::int64_t valid_for_ns,
                         const v1::JointCommand* only = nullptr) {
    {
      std::lock_guard lock(core_mutex_);
      evaluate(core_, state_, now().count(), present_);
      to_command(core_, state_, sim_out_);
    }
    if (only) {
      auto* joints = sim_out_.mutable_joints();
      const auto named = [only](const std::string& name) {
        for (const auto& j : only->joints())
          if (j.name() == name) return true;
        return false;
      };
      joints->erase(std::remove_if(joints->begin(), joints->end(), [&](const auto& j) { return !named(j.name()); }),
                    joints->end());
    }
    sim_out_.mutable_header()->set_stamp_ns(stamp_ns);
    sim_out_.set_source(source);
    sim_out_.set_valid_for_ns(valid_for_ns);
    sim_commands_pub_->publish(sim_out_, ipc::Stamp::kKeep);
  }

  void on_sim_state(const v1::JointState& m) {
    if (!active_) return;
    int expired = 0;
    {
      std::lock_guard lock(core_mutex_);
      annotate_sim_state(core_, state_, m, sim_state_out_, present_);
      expired = evaluate(core_, state_, now().count(), present_);
    }
    states_pub_->publish(sim_state_out_, ipc::Stamp::kKeep);
    ++cycles_;
    if (expired > 0) {
      // The watchdog's goals go to the plant too; they answer no writer, so they carry our name.
      forward_sim_goals(m.header().stamp_ns(), name() + "/watchdog", 0);
    }
  }

  void bus_loop(std::stop_token st) {
    const auto& p = params();
    if (const int prio = static_cast<int>(p.get_int("realtime_priority")); prio > 0) {
      sched_param sp{};
      sp.sched_priority = prio;
      if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) realtime_failed_ = true;
    }
    const auto period = seconds(p.get_double("control_period"));
    const auto reconnect = seconds(p.get_double("reconnect_interval"));
    auto next = SteadyClock::now();
    SteadyClock::time_point last_attempt{};
    bool connected = false;
    while (!st.stop_requested()) {
      next += period;
      const auto late = SteadyClock::now() - next;
      if (late >= period) {
        const auto skipped = late / period;
        missed_ += static_cast<std::uint64_t>(skipped);
        next += skipped * period;
      }
      std::this_thread::sleep_until(next);
      if (!master_->connected()) {
        if (SteadyClock::now() - last_attempt >= reconnect) {
          last_attempt = SteadyClock::now();
          std::string error;
          connected = master_->connect(error);
          {
            std::lock_guard lock(stats_mutex_);
            connected_ = connected;
            if (!connected) bus_error_ = error;
            else ++connects_;
          }
          if (connected) {
            std::copy(master_->readings().begin(), master_->readings().end(), readings_.begin());
            std::lock_guard lock(core_mutex_);
            reset_holds(state_);
          }
        }
        if (!master_->connected()) {
          publish_states(false);
          continue;
        }
      }
      {
        std::lock_guard lock(core_mutex_);
        present_positions(core_, readings_, present_);
        evaluate(core_, state_, now().count(), present_);
        to_bus_goals(core_, state_, goals_);
      }
      const auto report = master_->cycle(goals_, readings_);
      if (report.lost) {
        std::lock_guard lock(stats_mutex_);
        connected_ = false;
        bus_error_ = master_->last_error().empty() ? "device lost" : master_->last_error();
        ++losses_;
      }
      if (report.lost) master_->disconnect();
      publish_states(!report.lost);
      std::lock_guard lock(stats_mutex_);
      ++cycles_;
      durations_[duration_count_++ % durations_.size()] = report.duration.count();
      std::copy(master_->health().begin(), master_->health().end(), snapshot_health_.begin());
      std::copy(readings_.begin(), readings_.end(), snapshot_readings_.begin());
    }
    if (apply_leave_action_ && master_->connected()) {
      if (leave_action_ == WatchdogAction::kTorqueOff) {
        master_->set_torque_all(false);
      } else {
        // Hold: goal = where each servo is now, torque stays on.
        std::lock_guard lock(core_mutex_);
        for (std::size_t i = 0; i < goals_.size(); ++i)
          goals_[i] = readings_[i].valid ? ServoGoal{ServoGoal::Kind::kPosition, readings_[i].position} : ServoGoal{};
      }
      if (leave_action_ == WatchdogAction::kHold) master_->cycle(goals_, readings_);
    }
    master_->disconnect();
    std::lock_guard lock(stats_mutex_);
    connected_ = false;
  }

  void publish_states(bool connected) {
    {
      std::lock_guard lock(core_mutex_);
      to_joint_state(core_, state_, readings_, connected, state_out_);
    }
    states_pub_->publish(state_out_);
  }

  std::string stats_line(const char* what) {
    std::vector<std::int64_t> d;
    std::uint64_t cycles, missed;
    {
      std::lock_guard lock(stats_mutex_);
      const std::size_t n = std::min<std::size_t>(duration_count_, durations_.size());
      d.assign(durations_.begin(), durations_.begin() + static_cast<std::ptrdiff_t>(n));
      cycles = cycles_;
      missed = missed_;
    }
    std::sort(d.begin(), d.end());
    auto pct = [&](double q) { return d.empty() ? 0.0 : d[static_cast<std::size_t>(q * (d.size() - 1))] / 1000.0; };
    return fmt::format("{}: cycles={} missed={} connects={} losses={} cycle_p50_us={:.0f} cycle_p99_us={:.0f} "
                       "cycle_max_us={:.0f}",
                       what, cycles, missed, connects_.load(), losses_.load(), pct(0.5), pct(0.99),
                       d.empty() ? 0.0 : d.back() / 1000.0);
  }

  std::string device_name(std::size_t i) const {
    return fmt::format("dynamixel id {} ({})", core_.joints[i].id, core_.joints[i].name);
  }

  // Executor thread, 10 Hz: turns counters into the health summary; logs changes.
  void update_health() {
    const std::int64_t now_ns = SteadyClock::now().time_since_epoch().count();
    const std::int64_t hold_ns = 2'000'000'000;  // a fault stays reported this long after it happened
    std::vector<std::string> problems;
    v1::HealthLevel level = v1::HEALTH_LEVEL_OK;
    if (!sim_) {
      std::lock_guard lock(stats_mutex_);
      if (!connected_) {
        level = v1::HEALTH_LEVEL_ERROR;
        problems.push_back(fmt::format("dynamixel bus {}: {}; reconnecting every {} s", params().get_string("device"),
                                       bus_error_.empty() ? "not connected" : bus_error_,
                                       params().get_double("reconnect_interval")));
      }
      if (missed_ > previous_missed_) problems.push_back(fmt::format("bus: {} missed control periods", missed_ - previous_missed_));
      if (missed_ > previous_missed_) missed_seen_ns_ = now_ns;
      else if (missed_seen_ns_ >= 0 && now_ns - missed_seen_ns_ < hold_ns) problems.push_back("bus: missed control periods");
      previous_missed_ = missed_;
      for (std::size_t i = 0; i < snapshot_health_.size() && connected_; ++i) {
        const auto& h = snapshot_health_[i];
        const auto& prev = previous_health_[i];
        const auto& r = snapshot_readings_[i];
        auto& seen = last_seen_[i];
        if (h.no_response > prev.no_response) seen.no_response_ns = now_ns;
        if (h.bad_packets > prev.bad_packets) seen.bad_packet_ns = now_ns;
        if (h.status_errors > prev.status_errors) seen.status_error_ns = now_ns;
        auto recent = [&](std::int64_t t) { return t >= 0 && now_ns - t < hold_ns; };
        if (h.absent) {
          problems.push_back(fmt::format("{}: no status packet ({} missed), not answering: out of the sync read, pinged "
                                         "until it answers",
                                         device_name(i), h.no_response));
        } else if (recent(seen.no_response_ns)) {
          problems.push_back(fmt::format("{}: no status packet ({} missed)", device_name(i), h.no_response));
        }
        if (recent(seen.bad_packet_ns)) {
          std::string fault = h.last_fault.describe();
          if (const auto colon = fault.find(": "); colon != std::string::npos) fault = fault.substr(colon + 2);
          problems.push_back(fmt::format("{}: {} ({} bad packets)", device_name(i), fault, h.bad_packets));
        }
        if (recent(seen.status_error_ns))
          problems.push_back(fmt::format("{}: status error: {}", device_name(i), describe_status_error(h.last_status_error)));
        if (r.hardware_error) {
          char buf[128];
          problems.push_back(fmt::format("{}: hardware error: {}{}", device_name(i), hardware_error_names(r.hardware_error, buf),
                                         r.torque_enabled ? "" : " (torque off)"));
        }
        if (h.model_number != 0 && servo_type_from_model_number(h.model_number) != core_.joints[i].type)
          problems.push_back(fmt::format("{}: model number {} on the bus, the description says {}", device_name(i),
                                         h.model_number, servo_spec(core_.joints[i].type).name));
      }
      std::copy(snapshot_health_.begin(), snapshot_health_.end(), previous_health_.begin());
      if (realtime_failed_) problems.push_back("bus thread: SCHED_FIFO refused (needs CAP_SYS_NICE or rtprio limits)");
    }
    {
      std::lock_guard lock(core_mutex_);
      std::string expired;
      int n_expired = 0;
      for (std::size_t i = 0; i < state_.slots.size(); ++i) {
        if (!state_.slots[i].expired) continue;
        if (n_expired++ < 6) expired += (expired.empty() ? "" : ", ") + core_.joints[i].name;
      }
      if (n_expired > 0)
        problems.push_back(fmt::format("watchdog: no command for {}{} within {} s: {}", expired,
                                       n_expired > 6 ? fmt::format(" and {} more", n_expired - 6) : "",
                                       core_.watchdog_timeout_ns / 1e9,
                                       core_.watchdog_action == WatchdogAction::kHold ? "holding position" : "torque off"));
      if (clamped_messages_ > previous_clamped_) {
        clamp_seen_ns_ = now_ns;
        previous_clamped_ = clamped_messages_;
      }
      if (clamp_seen_ns_ >= 0 && now_ns - clamp_seen_ns_ < hold_ns) problems.push_back("command clamped: " + last_clamp_);
      if (partially_rejected_ > previous_rejected_) {
        reject_seen_ns_ = now_ns;
        previous_rejected_ = partially_rejected_;
      }
      if (reject_seen_ns_ >= 0 && now_ns - reject_seen_ns_ < hold_ns) problems.push_back("command rejected: " + state_.last_problem);
    }
    std::string message;
    for (const auto& pr : problems) message += (message.empty() ? "" : "; ") + pr;
    if (level == v1::HEALTH_LEVEL_OK && !problems.empty()) level = v1::HEALTH_LEVEL_WARN;
    set_health(level, message);
    // Log when the set of faults changes (counts aside), and every 5 s while faults persist.
    std::string key = message;
    key.erase(std::remove_if(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; }), key.end());
    const auto wall = SteadyClock::now();
    if (key != last_health_key_ || (!message.empty() && wall - last_health_log_ >= std::chrono::seconds(5))) {
      if (message.empty()) log().info("healthy again");
      else log().warn("health: {}", message);
      last_health_key_ = key;
      last_health_log_ = wall;
    }
    if (!sim_ && SteadyClock::now() - last_stats_log_ >= seconds(params().get_double("stats_period"))) {
      last_stats_log_ = SteadyClock::now();
      log().info("{}", stats_line("bus stats"));
    }
  }

  bool sim_ = false;
  std::atomic<bool> active_{false};
  node::TimerId health_timer_ = 0;
  JointCoreParams core_;
  WatchdogAction deactivate_action_ = WatchdogAction::kHold;

  std::mutex core_mutex_;  // state_ between the executor (commands) and the bus thread
  JointCoreState state_;
  std::vector<double> present_;
  std::uint64_t clamped_messages_ = 0, previous_clamped_ = 0;
  std::uint64_t partially_rejected_ = 0, previous_rejected_ = 0;
  std::string last_clamp_;
  std::int64_t clamp_seen_ns_ = -1, reject_seen_ns_ = -1, missed_seen_ns_ = -1;

  std::optional<BusMaster> master_;
  std::jthread bus_thread_;
  std::vector<ServoGoal> goals_;        // bus thread only
  std::vector<ServoReading> readings_;  // bus thread only
  WatchdogAction leave_action_ = WatchdogAction::kHold;
  bool apply_leave_action_ = false;
  std::atomic<bool> realtime_failed_{false};

  std::mutex stats_mutex_;  // snapshots from the bus thread to the health timer
  bool connected_ = false;
  std::string bus_error_;
  std::atomic<std::uint64_t> cycles_{0}, missed_{0}, connects_{0}, losses_{0};
  std::uint64_t previous_missed_ = 0;
  std::vector<std::int64_t> durations_;
  std::size_t duration_count_ = 0;
  std::vector<ServoHealth> snapshot_health_, previous_health_;
  std::vector<ServoReading> snapshot_readings_;
  std::vector<Seen> last_seen_;
  std::string last_health_key_;
  SteadyClock::time_point last_health_log_{};
  SteadyClock::time_point last_stats_log_ = SteadyClock::now();

  std::unique_ptr<Publisher<v1::JointState>> states_pub_;
  std::unique_ptr<Publisher<v1::JointCommand>> sim_commands_pub_;
  std::unique_ptr<ipc::Subscriber<v1::JointCommand>> commands_sub_;
  std::unique_ptr<ipc::Subscriber<v1::JointState>> sim_states_sub_;
  v1::JointState state_out_, sim_state_out_;
  v1::JointCommand sim_out_;
};

int main(int argc, char** argv) {
  return node::run_node<DynamixelHal>(
      argc, argv, "hal_dynamixel",
      "Dynamixel bus HAL: joint commands to the servos (Protocol 2.0 sync write), joint states from them "
      "(sync read) at the control period; backend real (serial) or sim (/sim/hw/*)");
}
