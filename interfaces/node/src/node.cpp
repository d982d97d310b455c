#include "felis/node/node.h"

#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <sstream>

#include <CLI/CLI.hpp>

namespace felis::node {

namespace {

v1::LifecycleState to_proto(State s) {
  switch (s) {
    case State::kUnconfigured: return v1::LIFECYCLE_STATE_UNCONFIGURED;
    case State::kInactive: return v1::LIFECYCLE_STATE_INACTIVE;
    case State::kActive: return v1::LIFECYCLE_STATE_ACTIVE;
    case State::kFinalized: return v1::LIFECYCLE_STATE_FINALIZED;
    case State::kConfiguring: return v1::LIFECYCLE_STATE_CONFIGURING;
    case State::kCleaningUp: return v1::LIFECYCLE_STATE_CLEANING_UP;
    case State::kActivating: return v1::LIFECYCLE_STATE_ACTIVATING;
    case State::kDeactivating: return v1::LIFECYCLE_STATE_DEACTIVATING;
    case State::kShuttingDown: return v1::LIFECYCLE_STATE_SHUTTING_DOWN;
    case State::kErrorProcessing: return v1::LIFECYCLE_STATE_ERROR_PROCESSING;
  }
  return v1::LIFECYCLE_STATE_UNSPECIFIED;
}

v1::LifecycleTransition to_proto(Transition t) {
  switch (t) {
    case Transition::kConfigure: return v1::LIFECYCLE_TRANSITION_CONFIGURE;
    case Transition::kCleanup: return v1::LIFECYCLE_TRANSITION_CLEANUP;
    case Transition::kActivate: return v1::LIFECYCLE_TRANSITION_ACTIVATE;
    case Transition::kDeactivate: return v1::LIFECYCLE_TRANSITION_DEACTIVATE;
    case Transition::kShutdown: return v1::LIFECYCLE_TRANSITION_SHUTDOWN;
  }
  return v1::LIFECYCLE_TRANSITION_UNSPECIFIED;
}

std::optional<Transition> from_proto(v1::LifecycleTransition t) {
  switch (t) {
    case v1::LIFECYCLE_TRANSITION_CONFIGURE: return Transition::kConfigure;
    case v1::LIFECYCLE_TRANSITION_CLEANUP: return Transition::kCleanup;
    case v1::LIFECYCLE_TRANSITION_ACTIVATE: return Transition::kActivate;
    case v1::LIFECYCLE_TRANSITION_DEACTIVATE: return Transition::kDeactivate;
    case v1::LIFECYCLE_TRANSITION_SHUTDOWN: return Transition::kShutdown;
    default: return std::nullopt;
  }
}

v1::TransitionResult to_proto(TransitionStatus s) {
  switch (s) {
    case TransitionStatus::kOk: return v1::TRANSITION_RESULT_SUCCESS;
    case TransitionStatus::kFailedStayed: return v1::TRANSITION_RESULT_FAILURE;
    case TransitionStatus::kErrorRecovered:
    case TransitionStatus::kErrorFinalized: return v1::TRANSITION_RESULT_ERROR;
    case TransitionStatus::kInvalidTransition: return v1::TRANSITION_RESULT_REJECTED;
  }
  return v1::TRANSITION_RESULT_UNSPECIFIED;
}

std::string host_name() {
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

// CPU time of this process (utime + stime) in ns, and its resident set size in bytes.
std::pair<std::int64_t, std::uint64_t> process_usage() {
  std::ifstream stat("/proc/self/stat");
  std::string content((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  std::int64_t cpu_ns = 0;
  std::uint64_t rss = 0;
  const auto close = content.rfind(')');
  if (close != std::string::npos) {
    std::istringstream rest(content.substr(close + 2));
    std::string field;
    // Fields after the command: state(3) ... utime(14) stime(15) ... rss(24).
    for (int i = 3; i <= 24 && rest >> field; ++i) {
      if (i == 14 || i == 15) cpu_ns += std::stoll(field) * (1'000'000'000LL / sysconf(_SC_CLK_TCK));
      if (i == 24) rss = std::stoull(field) * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
    }
  }
  return {cpu_ns, rss};
}

std::atomic<int> g_signal_pipe_write{-1};

void on_signal(int) {
  const int fd = g_signal_pipe_write.load();
  if (fd >= 0) {
    const char c = 1;
    (void)!write(fd, &c, 1);
  }
}

}  // namespace

class Node::Hooks final : public LifecycleCallbacks {
 public:
  explicit Hooks(Node& n) : n_(n) {}
  CallbackResult on_configure() override {
    if (const auto r = n_.configure_from_options(); r != CallbackResult::kSuccess) return r;
    return n_.on_configure();
  }
  CallbackResult on_activate() override {
    const auto r = n_.on_activate();
    if (r == CallbackResult::kSuccess) n_.enable_timers(true);
    return r;
  }
  CallbackResult on_deactivate() override {
    n_.enable_timers(false);
    const auto r = n_.on_deactivate();
    if (r != CallbackResult::kSuccess) n_.enable_timers(true);
    return r;
  }
  CallbackResult on_cleanup() override {
    const auto r = n_.on_cleanup();
    if (r == CallbackResult::kSuccess) n_.params_.reset();
    return r;
  }
  CallbackResult on_shutdown(State from) override { return n_.on_shutdown(from); }
  CallbackResult on_error(State from) override { return n_.on_error(from); }

 private:
  Node& n_;
};

Node::Node(NodeOptions&& options, ParamSchema schema)
    : options_(std::move(options)),
      schema_(std::move(schema)),
      logger_(make_logger(options_.name, options_.log_level, options_.log_format)),
      clock_(make_clock(options_.use_sim_time)),
      participant_(std::make_unique<ipc::Participant>(options_.name, options_.transport)),
      executor_(clock_),
      hooks_(std::make_unique<Hooks>(*this)),
      lifecycle_(*hooks_) {
  executor_.set_error_handler([this](std::string_view source, std::exception_ptr error) {
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      logger_->error("{}: {}", source, e.what());
    } catch (...) {
      logger_->error("{}: unknown exception", source);
    }
  });
  auto stamp = [this] { return now().count(); };
  heartbeat_pub_ = std::make_unique<ipc::Publisher<v1::Heartbeat>>(
      *participant_, registry::require_topic(registry::topic::kHeartbeat), stamp);
  lifecycle_pub_ = std::make_unique<ipc::Publisher<v1::LifecycleEvent>>(
      *participant_, registry::require_topic(registry::topic::kLifecycleEvent), stamp);
  lifecycle_sub_ = std::make_unique<ipc::Subscriber<v1::LifecycleRequest>>(
      *participant_, registry::require_topic(registry::topic::kLifecycleRequest),
      [this](const v1::LifecycleRequest& r, const ipc::SampleMeta&) {
        if (r.node() != name()) return;
        executor_.post([this, r] { on_lifecycle_request(r); });
      });
  if (auto sim = std::dynamic_pointer_cast<SimClock>(clock_)) {
    clock_sub_ = std::make_unique<ipc::Subscriber<v1::Clock>>(
        *participant_, registry::require_topic(registry::topic::kClock),
        [this, sim](const v1::Clock& c, const ipc::SampleMeta&) {
          lockstep_.store(c.lockstep(), std::memory_order_release);
          sim->set(Time(c.header().stamp_ns()));
        });
  }
  lifecycle_.set_observer([this](const TransitionRecord& r) {
    publish_transition(r, current_request_seq_.load());
    if (r.status == TransitionStatus::kOk) {
      logger_->info("{} -> {}", to_string(r.from), to_string(r.to));
    } else {
      logger_->warn("{} {}: {}", to_string(r.transition), to_string(r.status), r.message);
    }
  });
  heartbeat_thread_ = std::jthread([this](std::stop_token st) { heartbeat_loop(st); });
}

Node::~Node() {
  heartbeat_thread_.request_stop();
  if (heartbeat_thread_.joinable()) heartbeat_thread_.join();
  executor_.stop();
  clock_sub_.reset();
  lifecycle_sub_.reset();
}

const Params& Node::params() const {
  if (!params_) throw std::logic_error(name() + ": params() used before configure");
  return *params_;
}

CallbackResult Node::configure_from_options() {
  config_error_.clear();
  try {
    params_ = with_overrides(schema_, options_.config ? load_params(schema_, *options_.config) : defaults(schema_),
                             options_.param_overrides);
  } catch (const ConfigError& e) {
    logger_->error("configuration refused: {}", e.what());
    config_error_ = e.what();
    return CallbackResult::kFailure;
  }
  logger_->debug("parameters:\n{}", to_yaml(*params_));
  return CallbackResult::kSuccess;
}

std::shared_ptr<TopicCounters> Node::counters_for(std::string_view topic) {
  std::lock_guard lock(counters_mutex_);
  for (auto& c : counters_)
    if (c->topic == topic) return c;
  auto c = std::make_shared<TopicCounters>();
  c->topic = std::string(topic);
  counters_.push_back(c);
  return c;
}

TimerId Node::create_timer(std::string timer_name, Duration period, std::function<void(const TimerTick&)> callback) {
  const TimerId id = executor_.add_timer(PeriodicTimer{std::move(timer_name), period, std::move(callback)});
  // Timers run only while active: paused ones neither tick nor count as missed.
  if (lifecycle_.state() != State::kActive && lifecycle_.state() != State::kActivating)
    executor_.set_timer_enabled(id, false);
  timers_.push_back(id);
  return id;
}

void Node::cancel_timer(TimerId id) {
  executor_.cancel_timer(id);
  std::erase(timers_, id);
}

void Node::enable_timers(bool enabled) {
  for (const auto id : timers_) executor_.set_timer_enabled(id, enabled);
}

void Node::add_loop_stats(std::shared_ptr<const LoopStats> stats) {
  std::lock_guard lock(loops_mutex_);
  extra_loops_.push_back(std::move(stats));
}

void Node::set_health(v1::HealthLevel level, std::string message) {
  std::lock_guard lock(health_mutex_);
  health_level_ = level;
  health_message_ = std::move(message);
}

void Node::publish_transition(const TransitionRecord& r, std::uint64_t request_seq) {
  v1::LifecycleEvent e;
  e.set_node(name());
  e.set_from_state(to_proto(r.from));
  e.set_to_state(to_proto(r.to));
  e.set_transition(to_proto(r.transition));
  e.set_result(to_proto(r.status));
  const bool config_refused =
      r.transition == Transition::kConfigure && r.status != TransitionStatus::kOk && !config_error_.empty();
  e.set_message(config_refused ? config_error_ : r.message);
  e.set_request_seq(request_seq);
  lifecycle_pub_->publish(e);
  notify_supervisor(r.to);
}

// A supervisor that started this process may pass the write end of a pipe in FELIS_NOTIFY_FD
// (like systemd's sd_notify): every state the node reaches is written there as one line, so the
// supervisor knows it at once, before DDS discovery has matched its lifecycle reader.
void Node::notify_supervisor(State state) {
  static const int fd = [] {
    const char* env = std::getenv("FELIS_NOTIFY_FD");
    return env && *env ? std::atoi(env) : -1;
  }();
  if (fd < 0) return;
  const std::string line = std::string(to_string(state)) + "\n";
  [[maybe_unused]] const auto n = ::write(fd, line.data(), line.size());
}

void Node::on_lifecycle_request(const v1::LifecycleRequest& r) {
  const auto t = from_proto(r.transition());
  if (!t) {
    logger_->warn("lifecycle request from {} without a valid transition ignored", r.requester());
    return;
  }
  current_request_seq_ = r.header().seq();
  lifecycle_.trigger(*t);
  current_request_seq_ = 0;
  if (lifecycle_.state() == State::kFinalized) request_shutdown();
}

TransitionStatus Node::trigger(Transition transition) {
  auto done = std::make_shared<std::promise<TransitionStatus>>();
  auto result = done->get_future();
  if (!executor_.post([this, transition, done] { done->set_value(lifecycle_.trigger(transition)); }))
    return TransitionStatus::kInvalidTransition;
  return result.get();
}

void Node::request_shutdown() {
  shutdown_requested_ = true;
  executor_.post([this] {
    const State s = lifecycle_.state();
    if (s == State::kActive) lifecycle_.trigger(Transition::kDeactivate);
    if (is_primary(lifecycle_.state()) && lifecycle_.state() != State::kFinalized)
      lifecycle_.trigger(Transition::kShutdown);
    executor_.stop();
  });
}

int Node::run() {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("pipe failed");
  g_signal_pipe_write = pipe_fds[1];
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Signals only write a byte; this thread turns it into an orderly shutdown.
  std::jthread signal_watch([this, fd = pipe_fds[0]](std::stop_token st) {
    while (!st.stop_requested()) {
      char c;
      if (read(fd, &c, 1) == 1) {
        logger_->info("signal received: shutting down");
        request_shutdown();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  if (options_.autostart) {
    executor_.post([this] {
      if (lifecycle_.trigger(Transition::kConfigure) != TransitionStatus::kOk) {
        configure_failed_ = true;
        request_shutdown();
        return;
      }
      if (lifecycle_.trigger(Transition::kActivate) != TransitionStatus::kOk) {
        logger_->error("activation failed; staying inactive");
        set_health(v1::HEALTH_LEVEL_ERROR, "activation failed");
      }
    });
  }
  executor_.spin();
  signal_watch.request_stop();
  signal_watch.join();
  g_signal_pipe_write = -1;
  close(pipe_fds[0]);
  close(pipe_fds[1]);
  // Last heartbeat with the final state, so that supervisors see the shutdown.
  heartbeat_thread_.request_stop();
  if (heartbeat_thread_.joinable()) heartbeat_thread_.join();
  if (configure_failed_) {
    std::cerr << name() << ": " << (config_error_.empty() ? std::string("configure failed") : config_error_) << "\n";
    return kExitConfigError;
  }
  return lifecycle_.state() == State::kFinalized ? kExitOk : kExitFailure;
}

void Node::heartbeat_loop(std::stop_token stop) {
  const auto host = host_name();
  auto [last_cpu, rss] = process_usage();
  auto last_wall = std::chrono::steady_clock::now();
  std::map<std::string, std::uint64_t> last_received;
  auto send = [&] {
    const auto wall = std::chrono::steady_clock::now();
    const auto [cpu, rss_now] = process_usage();
    v1::Heartbeat hb;
    hb.set_node(name());
    hb.set_pid(static_cast<std::uint32_t>(getpid()));
    hb.set_host(host);
    hb.set_state(to_proto(lifecycle_.state()));
    hb.set_uptime_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(wall - started_).count());
    hb.set_period_ns(options_.heartbeat_period.count());
    const double wall_s = std::chrono::duration<double>(wall - last_wall).count();
    hb.set_cpu_percent(wall_s > 0 ? 100.0 * static_cast<double>(cpu - last_cpu) / 1e9 / wall_s : 0.0);
    hb.set_rss_bytes(rss_now);
    {
      std::lock_guard lock(health_mutex_);
      hb.set_health(health_level_);
      hb.set_health_message(health_message_);
    }
    // The executor answers a ping every period; two periods without one means it is stuck.
    const auto ping_age = std::chrono::steady_clock::now().time_since_epoch().count() - executor_ping_ns_.load();
    if (!executor_.stopped() && ping_age > 2 * options_.heartbeat_period.count() + 100'000'000) {
      hb.set_health(v1::HEALTH_LEVEL_ERROR);
      hb.set_health_message("executor stalled for " + std::to_string(ping_age / 1'000'000) + " ms");
    }
    std::vector<LoopStatsSnapshot> loops = executor_.stats();
    {
      std::lock_guard lock(loops_mutex_);
      for (const auto& extra : extra_loops_) loops.push_back(extra->snapshot());
    }
    for (const auto& s : loops) {
      auto* l = hb.add_loops();
      l->set_name(s.name);
      l->set_period_ns(s.nominal_period.count());
      l->set_mean_period_ns(s.mean_period.count());
      l->set_jitter_p99_ns(s.jitter_p99.count());
      l->set_jitter_max_ns(s.jitter_max.count());
      l->set_exec_mean_ns(s.mean_duration.count());
      l->set_exec_max_ns(s.max_duration.count());
      l->set_overruns(s.overruns);
      l->set_iterations(s.ticks);
    }
    {
      std::lock_guard lock(counters_mutex_);
      for (const auto& c : counters_) {
        auto* t = hb.add_topics();
        t->set_topic(c->topic);
        t->set_published(c->published);
        t->set_received(c->received);
        t->set_rejected(c->rejected);
        const auto prev = last_received[c->topic];
        t->set_rate_hz(wall_s > 0 ? static_cast<double>(c->received - prev) / wall_s : 0.0);
        last_received[c->topic] = c->received;
      }
    }
    heartbeat_pub_->publish(hb);
    last_cpu = cpu;
    last_wall = wall;
  };
  executor_ping_ns_ = std::chrono::steady_clock::now().time_since_epoch().count();
  auto next = std::chrono::steady_clock::now();
  std::mutex wait_mutex;
  std::condition_variable_any wait_cv;
  while (!stop.stop_requested()) {
    executor_.post([this] { executor_ping_ns_ = std::chrono::steady_clock::now().time_since_epoch().count(); });
    send();
    next += options_.heartbeat_period;
    std::unique_lock lock(wait_mutex);
    wait_cv.wait_until(lock, stop, next, [] { return false; });
  }
  send();
  // The process may end right after: let the reliable writer deliver the final state first (on a
  // loaded machine the sample otherwise dies with the participant, unseen by supervisors).
  heartbeat_pub_->wait_for_acknowledgments(std::chrono::seconds(1));
}

int run_node_main(int argc, char** argv, const std::string& default_name, const std::string& description,
                  const std::function<ParamSchema(std::string)>& parameters,
                  const std::function<std::unique_ptr<Node>(NodeOptions)>& make) {
  NodeOptions o;
  o.name = default_name;
  std::string config, level = "info", format = "text";
  bool no_autostart = false, print_params = false;
  CLI::App app{description};
  app.add_option("--config", config, "Parameter file (YAML); without it the defaults apply")->check(CLI::ExistingFile);
  app.add_option("--name", o.name, "Node name, unique in the stack")->capture_default_str();
  app.add_option("--log-level", level, "Level, or per-node spec like info,imu=debug (FELIS_LOG_LEVEL)")
      ->capture_default_str()
      ->envname("FELIS_LOG_LEVEL");
  app.add_option("--log-format", format, "text or json")->capture_default_str()->check(CLI::IsMember({"text", "json"}));
  app.add_flag("--use-sim-time", o.use_sim_time, "Take time from /clock (simulation) instead of the system clock");
  app.add_flag("--no-autostart", no_autostart, "Stay unconfigured until a supervisor sends lifecycle requests");
  app.add_flag("--print-params", print_params, "Print the declared parameters and exit");
  app.add_option("-p,--param", o.param_overrides, "Set a parameter over the file: key=value (repeatable)");
  app.footer("Parameters:\n" + describe(parameters(default_name)));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  if (print_params) {
    std::cout << describe(parameters(o.name));
    return kExitOk;
  }
  try {
    o.log_level = LevelSpec::parse(level).level_for(o.name);
    o.log_format = parse_log_format(format);
    if (!config.empty()) o.config = config;
    o.autostart = !no_autostart;
    auto node = make(std::move(o));
    return node->run();
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    std::cerr << default_name << ": " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace felis::node
