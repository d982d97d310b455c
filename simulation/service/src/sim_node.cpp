// felis_sim: the simulation service. Runs a scenario on the Simbody plant and stands in for the
// robot's devices on the /sim/hw/* topics (the HAL sim backends' side of the contract), with
// /clock, ground truth, scenario events and the outcome. See simulation/service/README.md.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "felis/ipc/frame_channel.h"
#include "felis/node/node.h"
#include "felis/node/stamped_stream.h"
#include "felis/sim/messages.h"
#include "felis/sim/runner.h"
#include "felis/v1/navigation.pb.h"

#ifndef FELIS_SCENARIO_DIR
#define FELIS_SCENARIO_DIR "simulation/scenarios"
#endif

using namespace felis;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// One lock-step source: `name` or `name@delay` (s). A period at t runs once the source has sent
// goals stamped at or after t - delay, with its newest goals stamped at or before t - delay:
// locomotion answers each joint state (delay 0), attention each ToF frame, the LRF tilt its own
// clock, so their goals are applied a fixed simulated time after what they answer.
struct LockstepSource {
  std::string name;
  std::int64_t delay_ns = 0;
};

LockstepSource parse_source(const std::string& item) {
  LockstepSource s;
  const auto at = item.find('@');
  s.name = item.substr(0, at);
  if (at == std::string::npos) return s;
  const std::string delay = item.substr(at + 1);
  std::size_t used = 0;
  double d = -1;
  try {
    d = std::stod(delay, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.name.empty() || used != delay.size() || !(d >= 0 && d <= 10))
    throw std::invalid_argument("lockstep.sources: '" + item + "' (expected NAME or NAME@DELAY, DELAY in [0, 10] s)");
  s.delay_ns = static_cast<std::int64_t>(std::llround(d * 1e9));
  return s;
}

class SimulationNode : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    node::ParamSchema s(std::move(name));
    s.add_string("scenario", std::string(FELIS_SCENARIO_DIR) + "/default.yaml", "Scenario file (simulation/scenarios/*.yaml)");
    s.add_int("seed", -1, node::Range::closed(-1, 4294967295.0), "",
              "Seed of the plant and sensor noise and the seeded world instead of the scenario's (-1: the scenario's)");
    s.add_string("robot_description", "", "Robot description file; empty: the default felis_cat.yaml");
    s.add_string("mode", "lockstep",
                 "headless: as fast as possible; lockstep: each period waits for the goals of the lock-step "
                 "sources (or the timeout); realtime: paced to the wall clock",
                 {"headless", "lockstep", "realtime"});
    s.add_string("lockstep.sources", "locomotion",
                 "Comma-separated JointCommand sources whose goals for a period must arrive before it is simulated: "
                 "NAME (goals answering the period's joint states) or NAME@DELAY (goals stamped DELAY s before the period)");
    s.add_double("lockstep.timeout", 0.2, node::Range::closed(0.001, 10), "s",
                 "Wall time a period waits for its goals before it runs with the last ones (counted as a timeout)");
    s.add_double("lockstep.startup_timeout", 10, node::Range::closed(0, 600), "s",
                 "Wall time to wait for the lock-step sources' goals before the first period");
    s.add_double("real_time_factor", 1.0, node::Range::closed(0.01, 100), "", "realtime mode: simulated s per wall s");
    s.add_double("tof_rate", 15, node::Range::closed(0, 45), "Hz", "Quad ToF frames on /sim/hw/tof/frames (0: off)");
    s.add_bool("lrf", true, "Simulate the two LRFs (/sim/hw/lrf/*/scan)");
    s.add_int("ground_truth_every", 1, node::Range::closed(1, 1000), "periods", "Publish /sim/ground_truth every N periods");
    s.add_bool("exit_on_end", true, "Shut the node down when the scenario's duration is over");
    s.add_bool("publish_goal", true,
               "Publish the scenario's goal on /macro/planner/goal (frame map: the world frame, which is the "
               "localization's map frame when the robot starts at the origin facing +x)");
    s.add_string("result_file", "", "Also write the outcome as JSON to this file (empty: no file)");
    s.add_double("progress_every", 10.0, node::Range::closed(0, 3600), "s",
                 "Log a progress line (time, base position, real-time factor) every this much simulated time (0: never)");
    s.add_double("start_delay", 0.0, node::Range::closed(0, 60), "s",
                 "Wall time between activation and the first period (lets subscribers discover the node)");
    return s;
  }

  explicit SimulationNode(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}
  ~SimulationNode() override { stop_loop(); }

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    try {
      const std::string path = p.get_string("robot_description");
      robot_ = path.empty() ? robot::load_default_robot_description() : robot::load_robot_description(path);
      sim::Scenario scenario = sim::load_scenario(p.get_string("scenario"));
      if (p.get_int("seed") >= 0) sim::reseed(scenario, static_cast<std::uint64_t>(p.get_int("seed")));
      sim::RunnerParams rp;
      rp.tof_rate = p.get_double("tof_rate");
      rp.lrf = p.get_bool("lrf");
      run_ = std::make_unique<sim::Runner>(robot_, scenario, rp);
    } catch (const std::exception& e) {
      log().error("cannot set up the simulation: {}", e.what());
      return node::CallbackResult::kFailure;
    }
    mode_ = p.get_string("mode");
    neck_joint_ = -1;  // the joint that moves the ToF head's link
    if (!robot_.tof_sensors().empty()) {
      const int head = robot_.resolve_frame(robot_.tof_sensors()[0].parent).first;
      neck_joint_ = robot_.links()[static_cast<std::size_t>(head)].parent_joint;
    }
    sources_.clear();
    goals_.clear();
    applied_.clear();
    try {
      for (const auto& item : split_list(p.get_string("lockstep.sources"))) {
        sources_.push_back(parse_source(item));
        goals_.emplace(sources_.back().name, node::StampedStream<v1::JointCommand>(sources_.back().delay_ns, 4096));
      }
    } catch (const std::exception& e) {
      log().error("{}: {}", p.source_file("lockstep.sources"), e.what());
      return node::CallbackResult::kFailure;
    }
    commands_ = run_->commands();
    using namespace registry::topic;
    clock_pub_ = create_publisher<v1::Clock>(kClock);
    joints_pub_ = create_publisher<v1::JointState>(kSimJointStates);
    imu_pub_ = create_publisher<v1::Imu>(kSimImu);
    feet_pub_ = create_publisher<v1::FootContacts>(kSimFootContacts);
    lrf_pub_[0] = create_publisher<v1::LaserScan>(kSimLrfLeftScan);
    lrf_pub_[1] = create_publisher<v1::LaserScan>(kSimLrfRightScan);
    truth_pub_ = create_publisher<v1::GroundTruth>(kGroundTruth);
    events_pub_ = create_publisher<v1::SystemEvent>(kEvents);
    result_pub_ = create_publisher<v1::ScenarioResult>(kScenarioResult);
    if (p.get_bool("publish_goal") && run_->scenario().goal) goal_pub_ = create_publisher<v1::Goal>(kGoal);
    tof_pub_ = std::make_unique<ipc::FramePublisher<ipc::PointCloudFrame>>(participant(), registry::require_topic(kSimTofFrames));
    // Goals go straight from the middleware thread to the simulation loop (no executor hop:
    // in lock-step every microsecond of the round trip is simulation time lost).
    command_sub_ = std::make_unique<ipc::Subscriber<v1::JointCommand>>(
        participant(), registry::require_topic(kSimJointCommands),
        [this](const v1::JointCommand& m, const ipc::SampleMeta&) { on_command(m); });
    annotation_sub_ = create_subscription<v1::Annotation>(kAnnotations, [this](const v1::Annotation& a) {
      std::lock_guard lock(annotations_mutex_);
      annotations_.push_back(a);
    });
    log().info("scenario {} ({} s, seed {}), mode {}, lock-step sources [{}]", run_->scenario().name,
               run_->scenario().duration, run_->scenario().seed, mode_, p.get_string("lockstep.sources"));
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_activate() override {
    // The scenario's goal is the operator's for the planner (state QoS: late joiners get it).
    if (goal_pub_) {
      const auto& g = *run_->scenario().goal;
      v1::Goal goal;
      goal.mutable_header()->set_frame_id("map");
      goal.mutable_target()->mutable_position()->set_x(g.x);
      goal.mutable_target()->mutable_position()->set_y(g.y);
      goal.mutable_target()->mutable_position()->set_z(g.z.value_or(0.0));
      goal.mutable_target()->mutable_orientation()->set_w(1.0);
      goal.set_position_tolerance(g.tolerance);
      goal_pub_->publish(goal);
    }
    loop_ = std::jthread([this](std::stop_token stop) { simulate(stop); });
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_deactivate() override {
    stop_loop();
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_shutdown(node::State) override {
    stop_loop();
    return node::CallbackResult::kSuccess;
  }

 private:
  void stop_loop() {
    if (loop_.joinable()) {
      loop_.request_stop();
      commands_cv_.notify_all();
      loop_.join();
    }
  }

  void on_command(const v1::JointCommand& m) {
    std::lock_guard lock(commands_mutex_);
    if (mode_ == "lockstep") {
      // A lock-step source's goals wait for the period they belong to (apply_lockstep_goals).
      const auto it = goals_.find(m.source());
      if (it != goals_.end()) {
        if (!it->second.push(m.header().stamp_ns(), m)) {
          ++rejected_commands_;
          log().warn("goals from '{}' stamped {} ns arrived after newer ones: dropped", m.source(), m.header().stamp_ns());
        }
        commands_cv_.notify_all();
        return;
      }
    }
    try {
      sim::apply_joint_command(robot_, m, commands_);
    } catch (const std::exception& e) {
      ++rejected_commands_;
      if (rejected_commands_ <= 5 || rejected_commands_ % 1000 == 0) {
        log().warn("{} (from '{}'; {} rejected so far)", e.what(), m.source(), rejected_commands_);
      }
      return;
    }
  }

  // True once every lock-step source has sent its goals for the period at `stamp_ns`.
  bool answered(std::int64_t stamp_ns) const {
    for (const auto& s : sources_) {
      const auto& g = goals_.at(s.name);
      if (!g.complete(stamp_ns)) return false;
    }
    return true;
  }

  // Each source's newest goals for the period at `stamp_ns`, in the configured order.
  void apply_lockstep_goals(std::int64_t stamp_ns) {
    for (const auto& s : sources_) {
      auto& g = goals_.at(s.name);
      const v1::JointCommand* m = g.at(stamp_ns);
      auto& applied = applied_.try_emplace(s.name, node::StampedStream<v1::JointCommand>::kNone).first->second;
      if (!m || g.stamp_at_front() == applied) continue;
      applied = g.stamp_at_front();
      try {
        sim::apply_joint_command(robot_, *m, commands_);
      } catch (const std::exception& e) {
        ++rejected_commands_;
        if (rejected_commands_ <= 5 || rejected_commands_ % 1000 == 0)
          log().warn("{} (from '{}'; {} rejected so far)", e.what(), m->source(), rejected_commands_);
      }
    }
  }

  void publish_measurements() {
    const sim::PeriodMeasurements& m = run_->measurements();
    for (const auto& e : m.events) {
      sim::fill_event(e, event_msg_);
      events_pub_->publish(event_msg_, ipc::Stamp::kKeep);
      events_.push_back(event_msg_);
      log().info("event at {:.3f} s: {}", e.t, e.text);
    }
    for (const auto& r : m.imu) {
      sim::fill_imu(*run_, r, imu_msg_);
      imu_pub_->publish(imu_msg_, ipc::Stamp::kKeep);
    }
    if (m.foot_valid) {
      sim::fill_foot_contacts(*run_, feet_msg_);
      feet_pub_->publish(feet_msg_, ipc::Stamp::kKeep);
    }
    for (int side = 0; side < 2; ++side) {
      if (!m.lrf[side]) continue;
      sim::fill_lrf_scan(*run_, side, *m.lrf[side], scan_msg_);
      lrf_pub_[side]->publish(scan_msg_, ipc::Stamp::kKeep);
    }
    if (m.tof_due) {
      if (auto loan = tof_pub_->loan()) {
        const std::uint32_t mask = run_->render_tof(**loan, true);
        (*loan)->header.stamp_ns = sim::to_ns(m.t);
        // The neck's encoder reading of this period, as the period's joint states report it.
        (*loan)->neck_angle = neck_joint_ >= 0 ? static_cast<float>(m.joints[static_cast<std::size_t>(neck_joint_)].position)
                                               : std::numeric_limits<float>::quiet_NaN();
        (*loan)->header.seq = tof_seq_++;
        (*loan)->header.checksum = 0;
        if (mask != 0) tof_pub_->publish(std::move(*loan));
      }
    }
    if (m.period % ground_truth_every_ == 0) {
      sim::fill_ground_truth(*run_, truth_msg_);
      truth_pub_->publish(truth_msg_, ipc::Stamp::kKeep);
    }
    // Joint states last before /clock: they are what the lock-step chain answers.
    if (m.encoders_valid) {
      sim::fill_joint_states(*run_, joints_msg_);
      joints_pub_->publish(joints_msg_, ipc::Stamp::kKeep);
    }
  }

  void publish_clock(double rtf) {
    clock_msg_.mutable_header()->set_stamp_ns(sim::to_ns(run_->time()));
    clock_msg_.set_period_ns(sim::to_ns(run_->control_period()));
    clock_msg_.set_lockstep(mode_ == "lockstep");
    clock_msg_.set_step(run_->period());
    clock_msg_.set_real_time_factor(rtf);
    clock_pub_->publish(clock_msg_, ipc::Stamp::kKeep);
  }

  void simulate(std::stop_token stop) {
    const auto& p = params();
    ground_truth_every_ = static_cast<std::uint64_t>(p.get_int("ground_truth_every"));
    const auto timeout = std::chrono::duration<double>(p.get_double("lockstep.timeout"));
    const double rtf_target = p.get_double("real_time_factor");
    const bool lockstep = mode_ == "lockstep" && !sources_.empty();
    if (lockstep) publish_clock(0);  // says lock-step before the first measurements (Node::lockstep())
    std::this_thread::sleep_for(std::chrono::duration<double>(p.get_double("start_delay")));
    const auto wall_start = Clock::now();
    auto window_start = wall_start;
    double window_sim_start = run_->time();
    double rtf = 0;
    std::uint64_t timeouts = 0;
    bool first = true;
    const double progress_every = p.get_double("progress_every");
    double next_progress = progress_every;
    while (!stop.stop_requested() && !run_->finished()) {
      publish_measurements();
      publish_clock(rtf);
      const std::int64_t stamp = sim::to_ns(run_->time());
      {
        std::unique_lock lock(commands_mutex_);
        if (lockstep) {
          const auto wait = first ? std::chrono::duration<double>(p.get_double("lockstep.startup_timeout")) : timeout;
          if (!commands_cv_.wait_for(lock, stop, wait, [&] { return answered(stamp); })) {
            if (stop.stop_requested()) break;
            ++timeouts;
            if (timeouts <= 5 || timeouts % 1000 == 0) {
              log().warn("period at {:.3f} s: no goals from every lock-step source within {:.0f} ms ({} timeouts)",
                         run_->time(), timeout.count() * 1e3, timeouts);
            }
            set_health(v1::HEALTH_LEVEL_WARN, std::to_string(timeouts) + " lock-step timeouts");
          }
        }
        first = false;
        if (lockstep) apply_lockstep_goals(stamp);
        const sim::CommandResult r = run_->set_commands(commands_);
        if (!r.ok()) log().warn("plant refused the goals (joint {})", r.rejected_joint);
      }
      run_->step();
      if (mode_ == "realtime") {
        const auto due = wall_start + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(run_->time() / rtf_target));
        std::this_thread::sleep_until(due);
      }
      if (progress_every > 0 && run_->time() >= next_progress - 1e-9) {
        next_progress += progress_every;
        const auto& base = run_->truth().base.position;
        log().info("t = {:.1f} / {:.0f} s, base at ({:.2f}, {:.2f}) m, {:.1f}x real time, {} lock-step timeouts{}",
                   run_->time(), run_->scenario().duration, base.x(), base.y(), rtf, timeouts,
                   run_->fallen() ? ", fallen" : "");
      }
      const auto now = Clock::now();
      if (now - window_start >= std::chrono::seconds(1)) {
        rtf = (run_->time() - window_sim_start) / std::chrono::duration<double>(now - window_start).count();
        window_start = now;
        window_sim_start = run_->time();
      }
    }
    if (stop.stop_requested() && !run_->finished()) return;
    publish_measurements();
    publish_clock(rtf);
    finish(std::chrono::duration<double>(Clock::now() - wall_start).count(), timeouts);
  }

  void finish(double wall_seconds, std::uint64_t timeouts) {
    std::vector<v1::Annotation> annotations;
    {
      std::lock_guard lock(annotations_mutex_);
      annotations = annotations_;
    }
    std::sort(annotations.begin(), annotations.end(),
              [](const auto& a, const auto& b) { return a.header().stamp_ns() < b.header().stamp_ns(); });
    v1::ScenarioResult result = sim::make_result(*run_, events_, annotations, wall_seconds);
    auto* kv = result.add_metrics();
    kv->set_key("lockstep_timeouts");
    kv->set_value(std::to_string(timeouts));
    result_pub_->publish(result, ipc::Stamp::kKeep);
    result_pub_->raw().wait_for_acknowledgments(std::chrono::milliseconds(500));
    const std::string file = params().get_string("result_file");
    if (!file.empty()) {
      std::ofstream out(file);
      out << sim::to_json(result) << "\n";
      if (!out) log().error("cannot write the result to {}", file);
    }
    log().info("scenario {} {}: {:.2f} s simulated in {:.2f} s ({:.1f}x real time), {} lock-step timeouts",
               result.scenario(), result.success() ? "succeeded" : "failed", run_->time(), wall_seconds,
               wall_seconds > 0 ? run_->time() / wall_seconds : 0.0, timeouts);
    if (params().get_bool("exit_on_end")) request_shutdown();
  }

  robot::RobotDescription robot_;
  std::unique_ptr<sim::Runner> run_;
  std::string mode_;
  std::uint64_t ground_truth_every_ = 1;

  std::mutex commands_mutex_;
  std::condition_variable_any commands_cv_;
  std::vector<sim::JointCommand> commands_;
  std::vector<LockstepSource> sources_;
  std::map<std::string, node::StampedStream<v1::JointCommand>> goals_;  // lock-step sources' goals by stamp
  std::map<std::string, std::int64_t> applied_;                          // stamp of each source's goals applied last
  std::uint64_t rejected_commands_ = 0;

  std::mutex annotations_mutex_;
  std::vector<v1::Annotation> annotations_;
  std::vector<v1::SystemEvent> events_;

  std::unique_ptr<Publisher<v1::Clock>> clock_pub_;
  std::unique_ptr<Publisher<v1::JointState>> joints_pub_;
  std::unique_ptr<Publisher<v1::Imu>> imu_pub_;
  std::unique_ptr<Publisher<v1::FootContacts>> feet_pub_;
  std::unique_ptr<Publisher<v1::LaserScan>> lrf_pub_[2];
  std::unique_ptr<Publisher<v1::GroundTruth>> truth_pub_;
  std::unique_ptr<Publisher<v1::SystemEvent>> events_pub_;
  std::unique_ptr<Publisher<v1::ScenarioResult>> result_pub_;
  std::unique_ptr<Publisher<v1::Goal>> goal_pub_;
  std::unique_ptr<ipc::FramePublisher<ipc::PointCloudFrame>> tof_pub_;
  std::uint64_t tof_seq_ = 0;
  int neck_joint_ = -1;  // robot joint index of the neck (-1: none)
  std::unique_ptr<ipc::Subscriber<v1::JointCommand>> command_sub_;
  std::unique_ptr<ipc::Subscriber<v1::Annotation>> annotation_sub_;

  v1::Clock clock_msg_;
  v1::JointState joints_msg_;
  v1::Imu imu_msg_;
  v1::FootContacts feet_msg_;
  v1::LaserScan scan_msg_;
  v1::GroundTruth truth_msg_;
  v1::SystemEvent event_msg_;

  std::jthread loop_;
};

}  // namespace

int main(int argc, char** argv) {
  return node::run_node<SimulationNode>(
      argc, argv, "sim",
      "The simulation service: runs a scenario on the Simbody plant, publishes /clock, the simulated devices "
      "(/sim/hw/*), ground truth, scenario events and the outcome");
}
