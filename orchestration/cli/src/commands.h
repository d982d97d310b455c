#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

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

}  // namespace felis::cli
