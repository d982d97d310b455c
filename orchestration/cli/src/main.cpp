// felis: the command line of the felis robot stack.
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "felis/bench/ipc_bench.h"
#include "felis/bench/sim_bench.h"
#include "felis/ipc/shm_janitor.h"

namespace {

std::filesystem::path self_exe() { return std::filesystem::read_symlink("/proc/self/exe"); }

// ${build_dir} of stack files: FELIS_BUILD_DIR, else the build tree this felis binary is in
// (<build>/orchestration/cli/felis).
std::filesystem::path build_dir() {
  const char* env = std::getenv("FELIS_BUILD_DIR");
  return env && *env ? std::filesystem::path(env) : self_exe().parent_path().parent_path().parent_path();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace felis;
  CLI::App app{"felis: run, inspect and benchmark the felis quadruped stack"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "felis 0.1.0");
  int rc = cli::kExitOk;

  auto* topic = app.add_subcommand("topic", "Inspect topics of the registry and the live traffic");
  topic->require_subcommand(1);
  bool list_json = false;
  auto* list = topic->add_subcommand("list", "List every topic: name, type, QoS class, nominal rate");
  list->add_flag("--json", list_json, "One JSON object per topic");
  list->callback([&] { rc = cli::topic_list(list_json); });

  cli::EchoOptions echo_o;
  auto* echo = topic->add_subcommand("echo", "Print the messages arriving on a topic");
  echo->add_option("topic", echo_o.topic, "Topic name, e.g. /sensors/imu")->required();
  echo->add_option("-n,--count", echo_o.count, "Exit after this many messages (non-zero exit if fewer came)")
      ->check(CLI::PositiveNumber);
  echo->add_option("-t,--timeout", echo_o.timeout_s, "Give up after this many seconds")->check(CLI::PositiveNumber);
  echo->add_flag("--json", echo_o.json, "One JSON document per message instead of protobuf text format");
  echo->callback([&] { rc = cli::topic_echo(echo_o); });

  cli::HzOptions hz_o;
  auto* hz = topic->add_subcommand("hz", "Print the receive rate of a topic every second");
  hz->add_option("topic", hz_o.topic, "Topic name")->required();
  hz->add_option("-w,--window", hz_o.window_s, "Averaging window in seconds")->capture_default_str()->check(CLI::PositiveNumber);
  hz->add_option("-d,--duration", hz_o.duration_s, "Stop after this many seconds")->check(CLI::PositiveNumber);
  hz->callback([&] { rc = cli::topic_hz(hz_o); });

  auto* node = app.add_subcommand("node", "Inspect running nodes");
  node->require_subcommand(1);
  cli::NodeListOptions nl_o;
  auto* node_list = node->add_subcommand("list", "List the nodes that send heartbeats, with state and health");
  node_list->add_option("--listen", nl_o.listen_s, "Seconds to listen for heartbeats")->capture_default_str()->check(CLI::PositiveNumber);
  node_list->add_flag("--json", nl_o.json, "One JSON heartbeat per node");
  node_list->callback([&] { rc = cli::node_list(nl_o); });

  cli::LaunchCommandOptions launch_o;
  auto* launch = app.add_subcommand("launch", "Start a stack file's services in order and supervise them");
  launch->add_option("stack", launch_o.stack_file, "Stack file (YAML), e.g. orchestration/stacks/minimal.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  launch->add_option("--run-dir", launch_o.run_dir, "Directory for the run's outputs (${run_dir})")->capture_default_str();
  launch->add_option("-d,--duration", launch_o.duration_s, "Stop after this many seconds (default: at Ctrl-C)")
      ->check(CLI::PositiveNumber);
  launch->add_option("--param", launch_o.params,
                     "SERVICE:KEY=VALUE, repeatable: a parameter of one service of the stack over its config file, "
                     "e.g. --param sim:seed=301");
  launch->callback([&] { rc = cli::launch(launch_o, build_dir()); });

  cli::DeployCommandOptions deploy_o;
  auto* deploy = app.add_subcommand("deploy", "Write systemd units that run a stack on the robot PC");
  deploy->add_option("stack", deploy_o.stack_file, "Stack file (YAML)")->required()->check(CLI::ExistingFile);
  deploy->add_option("-o,--output", deploy_o.output, "Directory for the unit files")->capture_default_str();
  deploy->add_option("--user", deploy_o.user, "Service account the units run as")->capture_default_str();
  deploy->add_option("--state-dir", deploy_o.state_dir, "Working directory; runs go to <state-dir>/runs")
      ->capture_default_str();
  deploy->add_option("--transport-config", deploy_o.transport_config, "Transport file (FELIS_TRANSPORT_CONFIG)");
  deploy->add_flag("--per-service", deploy_o.per_service, "One unit per service instead of one supervisor unit");
  deploy->callback([&] { rc = cli::deploy(deploy_o, self_exe(), build_dir()); });

  cli::DashboardOptions dash_o;
  auto* dash = app.add_subcommand("dashboard", "Put the static dashboard next to a recorded log and serve it on 127.0.0.1");
  dash->add_option("log", dash_o.log, "Recorded MCAP log")->required()->check(CLI::ExistingFile);
  dash->add_flag("--serve", dash_o.serve, "Serve the log's directory read-only on 127.0.0.1 until Ctrl-C");
  dash->add_option("--port", dash_o.port, "Port for --serve (0: any free port)")->capture_default_str()->check(CLI::Range(0, 65535));
  dash->callback([&] { rc = cli::dashboard(dash_o, build_dir()); });

  auto* log_cmd = app.add_subcommand("log", "Inspect recorded MCAP logs");
  log_cmd->require_subcommand(1);
  cli::LogCompareOptions cmp_o;
  auto* cmp = log_cmd->add_subcommand(
      "compare", "Compare two logs topic by topic, message for message (ordered by header stamp): exit 0 if the same");
  cmp->add_option("a", cmp_o.a, "First log")->required()->check(CLI::ExistingFile);
  cmp->add_option("b", cmp_o.b, "Second log")->required()->check(CLI::ExistingFile);
  cmp->add_option("-t,--topic", cmp_o.topics, "Topics to compare (default: /actuators/joint_commands)");
  cmp->add_flag("--all", cmp_o.all, "Every topic in either log");
  cmp->callback([&] { rc = cli::log_compare(cmp_o); });

  cli::RecordOptions rec_o;
  auto* rec = app.add_subcommand("record", "Record registry topics to an MCAP file (protobuf schemas; Foxglove opens it)");
  rec->add_option("-o,--output", rec_o.output, "Output file")->capture_default_str();
  rec->add_option("--topics", rec_o.topics, "Only these topics (default: every registry topic)");
  rec->add_option("--exclude", rec_o.exclude, "Leave these topics out");
  rec->add_option("--split-size", rec_o.split_size_mb, "Start a new file past this many MB")->check(CLI::PositiveNumber);
  rec->add_option("--split-duration", rec_o.split_duration_s, "Start a new file after this many seconds")
      ->check(CLI::PositiveNumber);
  rec->add_option("-d,--duration", rec_o.duration_s, "Stop after this many seconds (default: at Ctrl-C)")
      ->check(CLI::PositiveNumber);
  rec->add_option("--cloud-every", rec_o.cloud_every_nth, "Keep one ToF cloud frame in N")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  rec->add_option("--cloud-stride", rec_o.cloud_point_stride, "Keep every k-th row and column of a kept frame")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  rec->callback([&] { rc = cli::record(rec_o); });

  auto* sim = app.add_subcommand("sim", "Run simulation scenarios in-process");
  sim->require_subcommand(1);
  cli::SimRunOptions sim_o;
  auto* sim_run = sim->add_subcommand("run", "Run a scenario with a built-in motion and print its outcome");
  sim_run->add_option("scenario", sim_o.scenario, "Scenario file, e.g. simulation/scenarios/flat_walk.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  sim_run->add_option("--motion", sim_o.motion,
                      "stand (hold the posture), trot (open loop), locomotion (the CPG + reflex controller) or "
                      "navigate (planner + path follower + locomotion to the scenario's goal, on --pose)")
      ->capture_default_str()
      ->check(CLI::IsMember({"stand", "trot", "locomotion", "navigate"}));
  sim_run->add_option("--speed", sim_o.speed_stimulus,
                      "Constant S_STIM of --motion locomotion (default: the scenario's walking_provision, else 2)")
      ->check(CLI::Range(0.0, 10.0));
  sim_run->add_option("--params", sim_o.locomotion_params,
                      "Locomotion parameter file (services/micro/locomotion/config/*.yaml) for --motion locomotion, navigate "
                      "(default: the core's defaults; navigate: with the antisymmetric turn of config/steering.yaml)")
      ->check(CLI::ExistingFile);
  sim_run->add_option("--behavior-params", sim_o.behavior_params,
                      "Path follower parameter file (orchestration/stacks/sim/behavior.yaml) for --motion navigate")
      ->check(CLI::ExistingFile);
  sim_run->add_option("--pose", sim_o.pose,
                      "Pose of --motion navigate: truth (the plant's) or odometry (the leg-inertial odometry core on "
                      "the simulated device readings, the localization service's odometry)")
      ->capture_default_str()
      ->check(CLI::IsMember({"truth", "odometry"}));
  sim_run->add_option("--seed", sim_o.seed, "Seed instead of the scenario's (every random stream, and the rough ground unless the world gives its own seed)");
  sim_run->add_option("--duration", sim_o.duration_s, "Simulated seconds instead of the scenario's")
      ->check(CLI::Range(0.01, 3600.0));
  sim_run->add_flag("--json", sim_o.json, "Print the outcome as one JSON document (felis.v1.ScenarioResult)");
  bool sim_no_tof = false, sim_no_lrf = false, sim_quiet = false;
  sim_run->add_flag("--no-tof", sim_no_tof, "Do not render the ToF frames");
  sim_run->add_flag("--no-lrf", sim_no_lrf, "Do not simulate the LRFs");
  sim_run->add_flag("-q,--quiet", sim_quiet, "No progress lines");
  sim_run->callback([&] {
    sim_o.tof = !sim_no_tof;
    sim_o.lrf = !sim_no_lrf;
    sim_o.progress = !sim_quiet && !sim_o.json;
    rc = cli::sim_run(sim_o);
  });

  auto* shm = app.add_subcommand("shm", "Shared-memory housekeeping");
  shm->require_subcommand(1);
  auto* clean = shm->add_subcommand("clean", "Remove Fast DDS shared-memory files left by crashed processes");
  clean->callback([&] {
    const auto r = ipc::sweep_stale_shm();
    std::cout << "removed " << r.removed.size() << " stale files (" << r.bytes_freed << " bytes), "
              << r.in_use.size() << " in use kept\n";
  });

  auto* bench = app.add_subcommand("bench", "Benchmarks (machine-readable JSON lines)");
  bench->require_subcommand(1);
  bench::IpcBenchOptions bo;
  std::vector<std::string> modes;
  std::string wakeup = "listener";
  auto* ipc_bench = bench->add_subcommand(
      "ipc", "IPC latency vs size: zero_copy, shm_copy, udp_loopback, with memcpy and pipe wake-up references");
  ipc_bench->add_option("--modes", modes, "Subset of zero_copy shm_copy udp_loopback")
      ->check(CLI::IsMember({"zero_copy", "shm_copy", "udp_loopback"}));
  ipc_bench->add_option("--sizes", bo.sizes, "Sizes in bytes (64 65536 1838672)")->capture_default_str()
      ->check(CLI::IsMember({"64", "65536", "1838672"}));
  ipc_bench->add_option("--rates", bo.rates_hz, "Publishing rates in Hz")->capture_default_str()->check(CLI::Range(1.0, 5000.0));
  ipc_bench->add_option("--seconds", bo.seconds_per_point, "Measuring time per point")->capture_default_str()
      ->check(CLI::Range(0.1, 600.0));
  ipc_bench->add_option("--wakeup", wakeup, "How the subscriber wakes: listener or waitset")->capture_default_str()
      ->check(CLI::IsMember({"listener", "waitset"}));
  std::string bench_qos = "best_effort";
  ipc_bench->add_option("--qos", bench_qos, "Frame QoS: best_effort (the sensor class) or reliable")
      ->capture_default_str()
      ->check(CLI::IsMember({"best_effort", "reliable"}));
  ipc_bench->callback([&] {
    bo.reliable = bench_qos == "reliable";
    if (!modes.empty()) {
      bo.modes.clear();
      for (const auto& m : modes)
        bo.modes.push_back(m == "zero_copy" ? bench::IpcMode::kZeroCopy
                           : m == "shm_copy" ? bench::IpcMode::kShmCopy
                                             : bench::IpcMode::kUdpLoopback);
    }
    bo.wakeup = wakeup == "waitset" ? bench::Wakeup::kWaitSet : bench::Wakeup::kListener;
    bo.self_exe = self_exe();
    bo.peer_args = {"bench", "ipc-peer"};
    rc = bench::run_ipc_bench(bo, std::cout, std::cerr);
  });
  bench::SimBenchOptions so;
  bool sim_no_reference = false;
  auto* sim_bench = bench->add_subcommand(
      "sim", "Plant real-time factor per world, motion and integrator, with error against a reference run");
  sim_bench->add_option("--worlds", so.worlds, "Subset of flat rough slope")
      ->capture_default_str()
      ->check(CLI::IsMember({"flat", "rough", "slope"}));
  sim_bench->add_option("--motions", so.motions, "Subset of stand trot")
      ->capture_default_str()
      ->check(CLI::IsMember({"stand", "trot"}));
  sim_bench->add_option("--seconds", so.seconds, "Simulated seconds per run")->capture_default_str()->check(CLI::Range(0.1, 600.0));
  sim_bench->add_option("--parallel", so.parallel, "Also run N trot episodes at once, one thread each")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  sim_bench->add_flag("--no-reference", sim_no_reference, "Skip the accurate reference runs (no error figures)");
  sim_bench->callback([&] {
    if (sim_no_reference) so.reference_tolerance = 0;
    rc = bench::run_sim_bench(so, std::cout, std::cerr);
  });

  std::vector<std::string> peer_args;
  auto* ipc_peer = bench->add_subcommand("ipc-peer", "Subscriber side of `bench ipc` (internal)");
  ipc_peer->group("");
  ipc_peer->add_option("args", peer_args)->expected(5);
  ipc_peer->callback([&] { rc = bench::run_ipc_bench_peer(peer_args); });
  cli::add_bench_locomotion_command(*bench, rc);
  cli::add_bench_attention_command(*bench, rc);
  cli::add_exec_bench_commands(*bench, rc);
  cli::add_optimize_command(app, rc);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? cli::kExitOk : cli::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "felis: " << e.what() << "\n";
    return cli::kExitFailure;
  }
  return rc;
}
