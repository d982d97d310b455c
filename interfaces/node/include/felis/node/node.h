// A felis node: the thin shell every service is. It owns a DDS participant, one executor thread
// for all its callbacks, a clock (system time or /clock), validated parameters, a managed
// lifecycle and a heartbeat on /system/heartbeat.
//
//   class Talker : public felis::node::Node {
//    public:
//     static felis::node::ParamSchema parameters(std::string name);   // declared parameters
//     explicit Talker(felis::node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}
//    protected:
//     CallbackResult on_configure() override;   // params() is loaded; create publishers
//     CallbackResult on_activate() override;    // start timers
//   };
//   int main(int argc, char** argv) { return felis::node::run_node<Talker>(argc, argv, "talker", "..."); }
//
// Threads: lifecycle callbacks, subscription callbacks and timers all run on the executor
// thread, one at a time, so node state needs no locks. Subscription callbacks receive a copy
// of the message. Heartbeats go out from a thread of their own on wall-clock time, so that a
// stuck executor is reported (health ERROR, "executor stalled") instead of going silent.
//
// Lifecycle: parameters are loaded from NodeOptions::config during configure; a bad file makes
// configure fail with the ConfigError text. With autostart the node configures and activates
// itself (and run() returns kExitConfigError if configure fails); without, it waits for
// LifecycleRequest messages on /system/lifecycle/request addressed to its name. Every
// transition is published on /system/lifecycle/event. Timers fire only while the node is active.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "felis/ipc/channel.h"
#include "felis/node/clock.h"
#include "felis/node/executor.h"
#include "felis/node/lifecycle.h"
#include "felis/node/logging.h"
#include "felis/node/params.h"
#include "felis/registry/topic_registry.h"
#include "felis/v1/system.pb.h"

namespace felis::node {

// Exit codes of node processes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitConfigError = 78;  // EX_CONFIG

struct NodeOptions {
  std::string name;                                // unique in the stack
  std::optional<std::filesystem::path> config;     // parameter file; none: defaults only
  std::vector<std::string> param_overrides;        // "key=value", applied over the file (--param)
  bool use_sim_time = false;                       // time from /clock instead of the system
  bool autostart = true;                           // configure + activate without a supervisor
  Level log_level = Level::info;
  LogFormat log_format = LogFormat::kText;
  Duration heartbeat_period = std::chrono::seconds(1);
  ipc::TransportConfig transport = ipc::TransportConfig::from_environment();
};

// Message counters of one topic endpoint of a node, reported in its heartbeat.
struct TopicCounters {
  std::string topic;
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> rejected{0};  // refused by validation or by the callback
};

class Node {
 public:
  Node(NodeOptions&& options, ParamSchema schema);
  virtual ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Spins the executor on the calling thread until shutdown (SIGINT/SIGTERM, a shutdown
  // request, or request_shutdown()). Returns the process exit code.
  int run();
  // Thread-safe, async-signal-unsafe; use from other threads or callbacks.
  void request_shutdown();
  // Runs a transition on the executor thread and waits for it. Do not call from a callback.
  TransitionStatus trigger(Transition transition);

  const std::string& name() const { return options_.name; }
  State state() const { return lifecycle_.state(); }
  // Valid from on_configure() on.
  const Params& params() const;
  spdlog::logger& log() const { return *logger_; }
  Clock& clock() const { return *clock_; }
  Time now() const { return clock_->now(); }
  // True once /clock said the simulation runs in lock-step (sim time only): inputs are then
  // read by stamp (stamped_stream.h) so that a run is reproducible. Thread-safe.
  bool lockstep() const { return lockstep_.load(std::memory_order_acquire); }
  Executor& executor() { return executor_; }
  ipc::Participant& participant() { return *participant_; }

 protected:
  // Lifecycle hooks (lifecycle.h), run on the executor thread. Defaults return kSuccess.
  virtual CallbackResult on_configure() { return CallbackResult::kSuccess; }
  virtual CallbackResult on_activate() { return CallbackResult::kSuccess; }
  virtual CallbackResult on_deactivate() { return CallbackResult::kSuccess; }
  virtual CallbackResult on_cleanup() { return CallbackResult::kSuccess; }
  virtual CallbackResult on_shutdown(State) { return CallbackResult::kSuccess; }
  virtual CallbackResult on_error(State) { return CallbackResult::kSuccess; }

  // A publisher on a registry topic; stamps come from the node clock; counted in heartbeats.
  template <ipc::ProtobufMessage Msg>
  class Publisher {
   public:
    ipc::PublishResult publish(Msg& message, ipc::Stamp stamp = ipc::Stamp::kNow) {
      const auto r = pub_.publish(message, stamp);
      if (r == ipc::PublishResult::kOk) ++counters_->published;
      return r;
    }
    ipc::Publisher<Msg>& raw() { return pub_; }

   private:
    friend class Node;
    Publisher(ipc::Participant& p, const registry::TopicSpec& spec, std::function<std::int64_t()> stamp,
              std::shared_ptr<TopicCounters> counters)
        : pub_(p, spec, std::move(stamp)), counters_(std::move(counters)) {}
    ipc::Publisher<Msg> pub_;
    std::shared_ptr<TopicCounters> counters_;
  };

  template <ipc::ProtobufMessage Msg>
  std::unique_ptr<Publisher<Msg>> create_publisher(std::string_view topic) {
    const auto& spec = registry::require_topic(topic);
    return std::unique_ptr<Publisher<Msg>>(
        new Publisher<Msg>(*participant_, spec, [this] { return now().count(); }, counters_for(spec.name)));
  }

  // A subscription on a registry topic. The callback runs on the executor thread with its own
  // copy of the message; an exception it throws rejects the message (counted and logged).
  template <ipc::ProtobufMessage Msg>
  std::unique_ptr<ipc::Subscriber<Msg>> create_subscription(std::string_view topic,
                                                            std::function<void(const Msg&)> callback) {
    const auto& spec = registry::require_topic(topic);
    auto counters = counters_for(spec.name);
    auto cb = std::make_shared<std::function<void(const Msg&)>>(std::move(callback));
    ipc::SubscriberOptions sub_options;
    sub_options.on_reject = [counters] { ++counters->rejected; };
    auto sub = std::make_unique<ipc::Subscriber<Msg>>(
        *participant_, spec,
        [this, cb, counters](const Msg& m, const ipc::SampleMeta&) {
          ++counters->received;
          auto copy = std::make_shared<Msg>(m);
          executor_.post([this, cb, copy, counters] {
            try {
              (*cb)(*copy);
            } catch (const std::exception& e) {
              ++counters->rejected;
              logger_->warn("{}: rejected message: {}", counters->topic, e.what());
            }
          });
        },
        sub_options);
    return sub;
  }

  // A periodic timer on the node clock that fires only while the node is active.
  TimerId create_timer(std::string name, Duration period, std::function<void(const TimerTick&)> callback);
  void cancel_timer(TimerId id);

  // Health reported in heartbeats (e.g. a device timing out). Thread-safe.
  void set_health(v1::HealthLevel level, std::string message);

  // A loop not driven by a timer of this node (a device thread, a frame callback), reported in
  // heartbeats after the timers. The owner records into it from its own thread. Thread-safe.
  void add_loop_stats(std::shared_ptr<const LoopStats> stats);

 private:
  class Hooks;
  CallbackResult configure_from_options();
  std::shared_ptr<TopicCounters> counters_for(std::string_view topic);
  void publish_transition(const TransitionRecord& record, std::uint64_t request_seq);
  void notify_supervisor(State state);
  void heartbeat_loop(std::stop_token stop);
  void on_lifecycle_request(const v1::LifecycleRequest& request);
  void enable_timers(bool enabled);

  NodeOptions options_;
  ParamSchema schema_;
  std::optional<Params> params_;
  std::shared_ptr<spdlog::logger> logger_;
  std::shared_ptr<Clock> clock_;
  std::unique_ptr<ipc::Participant> participant_;
  Executor executor_;
  std::unique_ptr<Hooks> hooks_;
  LifecycleMachine lifecycle_;

  std::mutex counters_mutex_;
  std::vector<std::shared_ptr<TopicCounters>> counters_;
  std::vector<TimerId> timers_;                        // created by create_timer (executor thread only)

  std::unique_ptr<ipc::Publisher<v1::Heartbeat>> heartbeat_pub_;
  std::unique_ptr<ipc::Publisher<v1::LifecycleEvent>> lifecycle_pub_;
  std::unique_ptr<ipc::Subscriber<v1::LifecycleRequest>> lifecycle_sub_;
  std::unique_ptr<ipc::Subscriber<v1::Clock>> clock_sub_;
  std::atomic<std::uint64_t> current_request_seq_{0};
  std::atomic<bool> lockstep_{false};

  std::mutex loops_mutex_;
  std::vector<std::shared_ptr<const LoopStats>> extra_loops_;

  std::mutex health_mutex_;
  v1::HealthLevel health_level_ = v1::HEALTH_LEVEL_OK;
  std::string health_message_;
  std::atomic<std::int64_t> executor_ping_ns_{0};
  std::atomic<bool> shutdown_requested_{false};
  std::atomic<bool> configure_failed_{false};
  std::string config_error_;  // the ConfigError text of the last failed configure
  std::jthread heartbeat_thread_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

// Parses the standard node command line, constructs N and runs it:
//   --config FILE  --param key=value ...  --name NAME  --log-level SPEC  --log-format text|json  --use-sim-time
//   --no-autostart  --print-params  --help (which lists the declared parameters)
// N needs `static ParamSchema parameters(std::string name)` and a constructor from NodeOptions.
int run_node_main(int argc, char** argv, const std::string& default_name, const std::string& description,
                  const std::function<ParamSchema(std::string)>& parameters,
                  const std::function<std::unique_ptr<Node>(NodeOptions)>& make);

template <class N>
int run_node(int argc, char** argv, const std::string& default_name, const std::string& description) {
  return run_node_main(argc, argv, default_name, description, &N::parameters,
                       [](NodeOptions o) { return std::unique_ptr<Node>(new N(std::move(o))); });
}

}  // namespace felis::node
