// The macro-scope planner benchmark (`felis bench planner`, `felis_bench_planner`, SPEC §8): the
// neural planner (Th. 4.2), Dijkstra and A* on the same planning graph (the optimal reference),
// and the OMPL peers RRT*, PRM*, BIT* (ompl_planners.h) on the same cognitive maps with the same
// terrain cost: the thesis's 20 x 20 grid and a 165-node GNG map of its Fig. 4.11-style terrain,
// the main job's terrain, and random maps of 1k, 10k and 100k nodes.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace felis::bench {

struct PlannerBenchOptions {
  std::vector<std::string> maps = {"thesis_grid", "thesis_gng165", "main_job", "random_1k", "random_10k", "random_100k"};
  std::vector<std::string> planners = {"neural", "dijkstra", "astar", "rrtstar", "prmstar", "bitstar"};
  int repeats = 20;            // timed solves (and replans) per query, graph planners
  std::uint64_t seed = 1;      // random maps, their queries, the GNG map and OMPL's RNG
  double ompl_seconds = 2.0;   // time budget of one OMPL solve, s
  bool ompl = true;            // false: the OMPL planners are left out
  bool ompl_on_100k = false;   // OMPL on random_100k (skipped by default: its budget is too short)
};

// Checks the map and planner names; returns an empty string or the problem.
std::string check_options(const PlannerBenchOptions& options);

// JSON lines on `out`: {"record":"run",...}; per map {"record":"map",...}; per (map, planner,
// query) {"record":"query",...}; per (map, planner) {"record":"summary",...}. README.md lists
// the fields. Progress and problems go to `err`. Returns 0, 1 when a graph planner failed a
// query that Dijkstra solved, 2 for bad options.
int run_planner_bench(const PlannerBenchOptions& options, std::ostream& out, std::ostream& err);

}  // namespace felis::bench
