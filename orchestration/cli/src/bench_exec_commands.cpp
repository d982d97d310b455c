// `felis bench planner`, `localization` and `behaviour`: benchmarks that run as binaries of their
// own (exec'd with the remaining arguments, git-style), so that OMPL, PCL and the cores they
// measure stay out of the felis binary.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"

#ifndef FELIS_BENCH_PLANNER_EXE
#define FELIS_BENCH_PLANNER_EXE ""
#endif
#ifndef FELIS_BENCH_LOCALIZATION_EXE
#define FELIS_BENCH_LOCALIZATION_EXE ""
#endif
#ifndef FELIS_BENCH_BEHAVIOUR_EXE
#define FELIS_BENCH_BEHAVIOUR_EXE ""
#endif

namespace felis::cli {

namespace {

// Next to felis first (an installed tree), then where this build tree puts it.
std::filesystem::path find_executable(const std::string& name, const std::string& build_path) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto sibling = self.parent_path() / name;
    if (std::filesystem::exists(sibling, ec)) return sibling;
  }
  return build_path;
}

void add_exec_bench_command(CLI::App& bench, int& rc, const std::string& verb, const std::string& executable,
                            const std::string& build_path, const std::string& description) {
  auto* cmd = bench.add_subcommand(verb, description + " (runs " + executable + "; --help lists its options)");
  // Every argument, --help included, belongs to the benchmark's binary.
  cmd->set_help_flag();
  cmd->prefix_command();
  cmd->allow_extras();
  cmd->callback([cmd, &rc, verb, executable, build_path] {
    const std::filesystem::path exe = find_executable(executable, build_path);
    std::error_code ec;
    if (exe.empty() || !std::filesystem::exists(exe, ec)) {
      std::cerr << "felis bench " << verb << ": " << executable << " not found ("
                << (exe.empty() ? "no build path" : exe.string()) << "); build it with: cmake --build <build dir> --target "
                << executable << "\n";
      rc = kExitFailure;
      return;
    }
    std::vector<std::string> args = {exe.string()};
    for (const auto& a : cmd->remaining()) args.push_back(a);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::cout.flush();
    std::cerr.flush();
    ::execv(argv[0], argv.data());
    std::cerr << "felis bench " << verb << ": exec " << exe.string() << ": " << std::strerror(errno) << "\n";
    rc = kExitFailure;
  });
}

}  // namespace

void add_exec_bench_commands(CLI::App& bench, int& rc) {
  add_exec_bench_command(bench, rc, "planner", "felis_bench_planner", FELIS_BENCH_PLANNER_EXE,
                         "The neural planner, Dijkstra, A* and OMPL's RRT*, PRM*, BIT* on the same cognitive maps: "
                         "cost ratio to the optimum, planning and replanning time, neurons on the path");
  add_exec_bench_command(bench, rc, "localization", "felis_bench_localization", FELIS_BENCH_LOCALIZATION_EXE,
                         "The topology matcher, odometry alone and PCL ICP, GICP, NDT on the same simulated ToF frames "
                         "of a closed loop: drift per metre, final error, time per frame");
  add_exec_bench_command(bench, rc, "behaviour", "felis_bench_behaviour", FELIS_BENCH_BEHAVIOUR_EXE,
                         "Commanded vs achieved sagittal speed and turning rate of the locomotion core on the plant over a "
                         "grid of provisions, and the reference-table interpolation peer");
}

}  // namespace felis::cli
