// Stack files: which services make a stack, how to start them, in which order, and what to do
// when they fail. YAML, validated with `<file>:<line>: <key>: <problem>` errors.
//
//   name: minimal
//   search_paths: [${build_dir}/examples]      # where bare executable names are looked up (then PATH)
//   services:
//     - name: provision_talker                 # unique; also the node name (--name)
//       executable: felis_example_talker
//       args: []                               # extra arguments
//       config: configs/talker.yaml            # parameter file (--config), relative to the stack file
//       managed: true                          # a felis node: launched --no-autostart, configured and
//                                              # activated over /system/lifecycle/request
//       depends_on: []                         # started (and active) before this one
//       env: {FELIS_LOG_LEVEL: info}
//       log_level: info
//       restart: {policy: on-failure, max_restarts: 5, backoff_initial_s: 0.1, backoff_max_s: 5}
//       heartbeat_timeout_s: 3.5               # silent this long: killed and restarted
//       stop_timeout_s: 3                      # SIGTERM, then SIGKILL after this long
//       ends_stack: false                      # its clean exit (status 0) stops the whole stack
//                                              # (e.g. the simulation at the end of its scenario)
//
// Strings may use ${build_dir} (FELIS_BUILD_DIR, else the build tree of this felis binary),
// ${run_dir} (the launch's output directory) and ${stack_dir}.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace felis::launch {

enum class RestartPolicy { kNever, kOnFailure, kAlways };

struct RestartSpec {
  RestartPolicy policy = RestartPolicy::kOnFailure;
  int max_restarts = 5;            // within `window_s`; beyond: the service is failed
  double window_s = 60.0;
  double backoff_initial_s = 0.1;  // first restart delay; doubles per consecutive failure (exits
                                   // without 2 s of active running in between)
  double backoff_max_s = 5.0;
};

// Delay before restart number `attempt` (0-based) of consecutive failures. A restarted managed
// service is started with autostart (its dependencies are up) and reports its lifecycle states
// to the supervisor through a pipe (FELIS_NOTIFY_FD), so "active again" does not wait for DDS
// discovery.
double restart_delay(const RestartSpec& spec, int attempt);

struct ServiceSpec {
  std::string name;
  std::string executable;  // as written (variables expanded)
  std::vector<std::string> args;
  std::optional<std::filesystem::path> config;
  bool managed = true;
  std::vector<std::string> depends_on;
  std::map<std::string, std::string> env;
  std::string log_level = "info";
  RestartSpec restart;
  double heartbeat_timeout_s = 3.5;
  double stop_timeout_s = 3.0;
  bool ends_stack = false;  // a clean exit stops the stack (and is not restarted)
  int line = 0;  // where it is declared
};

struct Stack {
  std::string name;
  std::filesystem::path file;
  std::vector<std::filesystem::path> search_paths;
  std::vector<ServiceSpec> services;  // as declared
  std::vector<std::size_t> start_order;  // indices into services, dependencies first
};

struct StackError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct StackVariables {
  std::filesystem::path build_dir;
  std::filesystem::path run_dir;
};

// Parses, expands variables, checks names, dependencies (unknown, cycles) and resolves the
// start order. Throws StackError "<file>:<line>: <key>: <problem>".
Stack load_stack(const std::filesystem::path& file, const StackVariables& vars);

// The executable to run: absolute or relative paths as given (relative to the stack file),
// bare names in search_paths then PATH. Throws StackError naming the service when not found.
std::filesystem::path resolve_executable(const Stack& stack, const ServiceSpec& service);

// "service:key=value" each: `--param key=value` appended to that service's args (after the stack
// file's own, so that it wins). Throws StackError naming the bad entry (syntax, unknown service).
void override_params(Stack& stack, const std::vector<std::string>& overrides);

}  // namespace felis::launch
