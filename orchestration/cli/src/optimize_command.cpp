// felis optimize <problem> (tools/optimize: SSGA/SOEA over the locomotion problems of Th. 3.2.2
// on threads) and felis bench locomotion (bench/locomotion).
#include <algorithm>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "felis/bench/locomotion_bench.h"
#include "felis/optimize/command.h"

namespace felis::cli {
namespace {

// The whole command line, for the result file's provenance.
std::string own_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!raw.empty() && raw.back() == '\0') raw.pop_back();
  std::replace(raw.begin(), raw.end(), '\0', ' ');
  return raw;
}

}  // namespace

void add_optimize_command(CLI::App& app, int& rc) {
  auto command = std::make_shared<optimize::OptimizeCommand>();
  auto* sub = app.add_subcommand(
      "optimize",
      "Optimize locomotion parameters offline (Th. 3.2.2: gait Eq. 3.21, injury Eq. 3.22) on threads; "
      "JSON progress per generation, resumable; felis_optimize_mpi spreads it over MPI ranks");
  optimize::add_optimize_options(*sub, *command);
  sub->callback([command, &rc] {
    try {
      command->command_line = own_command_line();
      optimize::finish_options(*command);
      const optimize::Problem problem = optimize::make_problem(*command);
      optimize::ThreadPoolEvaluator pool(problem, command->threads);
      rc = optimize::run_optimize(*command, problem, pool, std::cout, std::cerr);
    } catch (const std::invalid_argument& e) {
      std::cerr << "felis optimize: " << e.what() << "\n";
      rc = kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "felis optimize: " << e.what() << "\n";
      rc = kExitFailure;
    }
  });
}

void add_bench_locomotion_command(CLI::App& bench, int& rc) {
  auto o = std::make_shared<bench::LocomotionBenchOptions>();
  auto* sub = bench.add_subcommand(
      "locomotion",
      "Controller tick time, plant real-time factor with the controller in the loop, optimizer evaluations/s");
  sub->add_option("--ticks", o->ticks, "Ticks per controller measurement")->capture_default_str()->check(CLI::Range(100, 10000000));
  sub->add_option("--seconds", o->seconds, "Closed loop: simulated seconds per world")->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  sub->add_option("--worlds", o->worlds, "Closed loop: subset of flat rough")->capture_default_str()->check(CLI::IsMember({"flat", "rough"}));
  sub->add_option("--threads", o->threads, "Optimizer: N threads (also measured on 1)")->capture_default_str()->check(CLI::Range(1, 256));
  sub->add_option("--evaluations", o->evaluations, "Optimizer: gait evaluations per thread count (0: 2 N)")->capture_default_str();
  sub->add_option("--episode-seconds", o->episode_seconds, "Optimizer: seconds per gait episode")->capture_default_str()->check(CLI::Range(0.01, 600.0));
  auto only = std::make_shared<std::vector<std::string>>();
  sub->add_option("--only", *only, "Subset of controller closed_loop optimizer")->check(CLI::IsMember({"controller", "closed_loop", "optimizer"}));
  sub->callback([o, only, &rc] {
    if (!only->empty()) {
      const auto has = [&](const char* s) { return std::find(only->begin(), only->end(), s) != only->end(); };
      o->controller = has("controller");
      o->closed_loop = has("closed_loop");
      o->optimizer = has("optimizer");
    }
    try {
      rc = bench::run_locomotion_bench(*o, std::cout, std::cerr);
    } catch (const std::exception& e) {
      std::cerr << "felis bench locomotion: " << e.what() << "\n";
      rc = kExitFailure;
    }
  });
}

}  // namespace felis::cli
