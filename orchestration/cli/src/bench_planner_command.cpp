// `felis bench planner`: the planner benchmark of bench/planner, run as its own binary
// (felis_bench_planner, exec'd with the remaining arguments) so that OMPL and the planner cores
// stay out of the felis binary.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.h"

#ifndef FELIS_BENCH_PLANNER_EXE
#define FELIS_BENCH_PLANNER_EXE ""
#endif

namespace felis::cli {

namespace {

// Next to felis first (an installed tree), then where this build tree puts it.
std::filesystem::path find_bench_planner() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto sibling = self.parent_path() / "felis_bench_planner";
    if (std::filesystem::exists(sibling, ec)) return sibling;
  }
  return FELIS_BENCH_PLANNER_EXE;
}

}  // namespace

void add_bench_planner_command(CLI::App& bench, int& rc) {
  auto* cmd = bench.add_subcommand(
      "planner",
      "The neural planner, Dijkstra, A* and OMPL's RRT*, PRM*, BIT* on the same cognitive maps: cost ratio to the "
      "optimum, planning and replanning time, neurons on the path (runs felis_bench_planner; --help lists its "
      "options)");
  // Every argument, --help included, belongs to felis_bench_planner.
  cmd->set_help_flag();
  cmd->prefix_command();
  cmd->allow_extras();
  cmd->callback([cmd, &rc] {
    const std::filesystem::path exe = find_bench_planner();
    std::error_code ec;
    if (exe.empty() || !std::filesystem::exists(exe, ec)) {
      std::cerr << "felis bench planner: felis_bench_planner not found (" << (exe.empty() ? "no build path" : exe.string())
                << "); build it with: cmake --build <build dir> --target felis_bench_planner\n";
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
    std::cerr << "felis bench planner: exec " << exe.string() << ": " << std::strerror(errno) << "\n";
    rc = kExitFailure;
  });
}

}  // namespace felis::cli
