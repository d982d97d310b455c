#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace felis::cli {

// Exit codes of every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the command ran and failed (e.g. nothing received)
inline constexpr int kExitUsage = 2;    // bad arguments

int topic_list(bool as_json);

struct EchoOptions {
  std::string topic;
  std::optional<int> count;        // exit after this many messages
  std::optional<double> timeout_s; // exit (failure if nothing came) after this long
  bool json = false;               // one JSON document per line instead of text format
};
int topic_echo(const EchoOptions& o);

struct HzOptions {
  std::string topic;
  double window_s = 5.0;            // rate over the messages of this window
  std::optional<double> duration_s; // stop after this long
};
int topic_hz(const HzOptions& o);

struct NodeListOptions {
  double listen_s = 2.5;  // heartbeats are 1 Hz: listen a little over two periods
  bool json = false;
};
int node_list(const NodeListOptions& o);

struct RecordOptions {
  std::filesystem::path output = "felis.mcap";
  std::vector<std::string> topics;   // empty: all
  std::vector<std::string> exclude;
  std::optional<double> split_size_mb;
  std::optional<double> split_duration_s;
  std::optional<double> duration_s;  // stop after this long; otherwise at SIGINT/SIGTERM
  int cloud_every_nth = 5;
  int cloud_point_stride = 4;
};
int record(const RecordOptions& o);

struct LaunchCommandOptions {
  std::filesystem::path stack_file;
  std::filesystem::path run_dir = "runs/latest";
  std::optional<double> duration_s;
  std::vector<std::string> params;  // "service:key=value": `--param key=value` appended to its args
};
// `build_dir` expands ${build_dir} in stack files.
int launch(const LaunchCommandOptions& o, const std::filesystem::path& build_dir);

struct DeployCommandOptions {
  std::filesystem::path stack_file;
  std::filesystem::path output = "deploy";
  std::string user = "felis";
  std::filesystem::path state_dir = "/var/lib/felis";
  std::optional<std::filesystem::path> transport_config;
  bool per_service = false;
};
int deploy(const DeployCommandOptions& o, const std::filesystem::path& felis_exe, const std::filesystem::path& build_dir);

struct DashboardOptions {
  std::filesystem::path log;  // a recorded .mcap
  bool serve = false;         // serve the log's directory read-only on 127.0.0.1 (exec's node)
  int port = 8080;            // 0: any free port
};
// Copies the built site (web_dashboard/dist) to <log dir>/dashboard; `build_dir` names the build
// tree in the message that says how to build the site when it is missing.
int dashboard(const DashboardOptions& o, const std::filesystem::path& build_dir);

struct LogCompareOptions {
  std::filesystem::path a, b;
  std::vector<std::string> topics;  // empty: /actuators/joint_commands
  bool all = false;                 // every topic of either log
};
// 0: the same messages on every topic compared, 1: they differ, 2: a log cannot be read.
int log_compare(const LogCompareOptions& o);

struct SimRunOptions {
  std::filesystem::path scenario;
  std::string motion = "stand";        // stand | trot (scripted, simulation/plant/scripted_motion.h)
                                       // | locomotion (the CPG core of services/micro/locomotion)
  // S_STIM of the locomotion motion; none: the scenario's walking_provision, else 2.0.
  std::optional<double> speed_stimulus;
  std::filesystem::path locomotion_params;  // parameter file of the locomotion core; empty: defaults
  std::filesystem::path behavior_params;    // path follower parameter file (navigate); empty: defaults
  std::string pose = "truth";               // navigate: truth | odometry (tools/navigation_episode)
  std::optional<std::uint64_t> seed;   // overrides the scenario's
  std::optional<double> duration_s;    // overrides the scenario's
  bool json = false;                   // one JSON document (felis.v1.ScenarioResult) on stdout
  bool tof = true;                     // render the ToF frames (their cost counts in the speed)
  bool lrf = true;
  bool progress = true;                // a progress line on stderr every 2 s
};
// Exit 0 when every success criterion held, 1 when one failed, 2 for a bad scenario file.
int sim_run(const SimRunOptions& o);

// `felis optimize <problem>` (tools/optimize) on `app` and `felis bench locomotion`
// (bench/locomotion) on the bench subcommand; their callbacks set rc (optimize_command.cpp).
void add_optimize_command(CLI::App& app, int& rc);
void add_bench_locomotion_command(CLI::App& bench, int& rc);
// `felis bench attention` (bench/attention) on the bench subcommand (bench_attention_command.cpp).
void add_bench_attention_command(CLI::App& bench, int& rc);
// `felis bench planner`, `felis bench localization`: exec felis_bench_planner and
// felis_bench_localization with the remaining arguments (bench_exec_commands.cpp).
void add_exec_bench_commands(CLI::App& bench, int& rc);

}  // namespace felis::cli
