// The optimize command line, shared by `felis optimize` (threads) and felis_optimize_mpi (MPI
// ranks, each with threads): the same options, problems, progress lines and result file.
//
//   OptimizeCommand c;
//   CLI::App app;  add_optimize_options(app, c);  app.parse(argc, argv);
//   Problem p = make_problem(c);
//   ThreadPoolEvaluator pool(p, c.threads);
//   return run_optimize(c, p, pool, std::cout, std::cerr);
#pragma once

#include <cstddef>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "felis/optimize/locomotion_problems.h"
#include "felis/optimize/optimizer.h"

namespace CLI {
class App;
}

namespace felis::optimize {

struct OptimizeCommand {
  std::string problem;  // gait | injury | sphere | rastrigin
  OptimizerOptions optimizer;
  std::string algorithm = "ssga", crossover = "blx";
  std::size_t threads = 1;
  std::filesystem::path out;         // default: <problem>_params.yaml (gait, injury) / <problem>.yaml
  std::filesystem::path checkpoint;  // default: <out>.checkpoint
  bool resume = false;
  std::string base_params;           // locomotion parameter file; empty: built-in defaults
  std::string world = "flat";
  double amplitude = 0.02;
  std::uint64_t terrain_seed = 1;
  GaitProblemOptions gait;
  InjuryProblemOptions injury;
  SweepProblemOptions sweep;
  StabilityProblemOptions stability;  // episodes from the four options below
  double stability_speed = 1.0;
  double stability_seconds = 20.0;
  std::vector<std::uint64_t> stability_seeds = {1, 2};
  double stability_flat_seconds = 10.0;
  double stability_field_length = 10.0;
  double stability_flat_min_speed = 0;
  bool stability_injuries = false;
  bool stability_slow_end = false;   // genes on speed_schedule.slow.<key>
  bool stability_crawl_end = false;  // genes on speed_schedule.crawl.<key>
  std::string injury_mode = "weak";
  double episode_seconds = 0;        // > 0: overrides gait.episode_seconds and injury.seconds_after
  std::size_t dim = 8;               // sphere, rastrigin
  bool quiet = false;                // no progress lines
  std::string command_line;          // recorded in the result file
};

// Options and the problem positional; after parse, call finish_options().
void add_optimize_options(CLI::App& app, OptimizeCommand& c);
// Resolves algorithm/crossover names, defaults of out and checkpoint, episode overrides. Throws
// std::invalid_argument.
void finish_options(OptimizeCommand& c);
std::string command_line_of(int argc, char** argv);
Problem make_problem(const OptimizeCommand& c);
// Runs the optimizer (progress JSON lines on `out` unless quiet), writes the result file with its
// provenance comments, prints a final {"result":...} line. Returns 0.
int run_optimize(const OptimizeCommand& c, const Problem& problem, BatchEvaluator& evaluator,
                 std::ostream& out, std::ostream& err);
// The provenance comment block of a result file.
std::string provenance(const OptimizeCommand& c, const Problem& problem, const OptimizerState& s,
                       std::size_t workers);

}  // namespace felis::optimize
