// felis_bench_planner: the macro-scope planner benchmark, JSON lines on stdout (planner_bench.h).
// `felis bench planner` execs this binary with its arguments.
#include <iostream>

#include <CLI/CLI.hpp>

#include "felis/bench/planner_bench.h"

int main(int argc, char** argv) {
  felis::bench::PlannerBenchOptions o;
  CLI::App app{
      "felis_bench_planner: the neural planner (Th. 4.2), Dijkstra, A* and the OMPL peers RRT*, PRM*, BIT* on the "
      "same cognitive maps with the same terrain cost: path cost against the Dijkstra optimum, planning and "
      "replanning time, neurons on the path (JSON lines)"};
  app.add_option("--maps", o.maps, "Subset of thesis_grid thesis_gng165 main_job random_1k random_10k random_100k")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--planners", o.planners, "Subset of neural dijkstra astar rrtstar prmstar bitstar")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--repeats", o.repeats, "Timed solves and replans per query (graph planners)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", o.seed, "Seed of the random maps, their queries, the GNG map and OMPL")->capture_default_str();
  app.add_option("--ompl-seconds", o.ompl_seconds, "Time budget of one OMPL solve, s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 3600.0));
  bool no_ompl = false;
  app.add_flag("--no-ompl", no_ompl, "Leave the OMPL planners out");
  app.add_flag("--ompl-100k", o.ompl_on_100k, "Also run the OMPL planners on random_100k (skipped by default)");
  CLI11_PARSE(app, argc, argv);
  o.ompl = !no_ompl;
  if (const auto problem = felis::bench::check_options(o); !problem.empty()) {
    std::cerr << "felis_bench_planner: " << problem << "\n";
    return 2;
  }
  try {
    return felis::bench::run_planner_bench(o, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << "felis_bench_planner: " << e.what() << "\n";
    return 1;
  }
}
