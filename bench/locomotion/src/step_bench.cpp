// felis_bench_locomotion: the locomotion benchmark (felis/bench/locomotion_bench.h), JSON lines:
// controller tick time, closed-loop real-time factor, gait-problem evaluations per second.
// `felis bench locomotion` runs the same.
#include <iostream>

#include <CLI/CLI.hpp>

#include "felis/bench/locomotion_bench.h"

int main(int argc, char** argv) {
  felis::bench::LocomotionBenchOptions o;
  bool only_ticks = false;
  CLI::App app{"felis_bench_locomotion: controller tick time, closed-loop real-time factor, optimizer evaluations/s (JSON lines)"};
  app.add_option("--ticks", o.ticks, "Ticks per controller measurement")->capture_default_str()->check(CLI::Range(100, 10000000));
  app.add_option("--seconds", o.seconds, "Closed loop: simulated seconds per world")->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  app.add_option("--worlds", o.worlds, "Closed loop: flat rough")->capture_default_str()->check(CLI::IsMember({"flat", "rough"}));
  app.add_option("--threads", o.threads, "Optimizer: N threads (also measured on 1)")->capture_default_str()->check(CLI::Range(1, 256));
  app.add_option("--evaluations", o.evaluations, "Optimizer: gait evaluations per thread count (0: 2 N)")->capture_default_str();
  app.add_option("--episode-seconds", o.episode_seconds, "Optimizer: seconds per gait episode")->capture_default_str()->check(CLI::Range(0.01, 600.0));
  app.add_flag("--ticks-only", only_ticks, "Only the controller tick measurement");
  CLI11_PARSE(app, argc, argv);
  if (only_ticks) o.closed_loop = o.optimizer = false;
  return felis::bench::run_locomotion_bench(o, std::cout, std::cerr);
}
