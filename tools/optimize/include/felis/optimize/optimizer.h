// The offline optimizers of SPEC §6.5 (Th. 3.2.2: SSGA / SOEA), over a Problem (problem.h),
// with the evaluations of each batch handed to a BatchEvaluator (threads here, MPI ranks in
// felis_optimize_mpi), seeded, checkpointed each generation and resumable.
//
//   Problem p = sphere_problem(8);
//   OptimizerOptions o;  o.algorithm = Algorithm::kSsga;  o.population = 32;  o.generations = 50;
//   ThreadPoolEvaluator pool(p, 2);
//   RunOptions run;  run.checkpoint = "opt.ckpt";  run.progress = [](const GenerationReport& g) {..};
//   OptimizerState s = optimize(p, o, pool, run);    // s.best.genes, s.best.fitness
//
// Fitness is minimized. A generation is `population` evaluations; generation 1 is the initial
// population (so evaluations = population x generations, as Th. 3.2.3.2 counts 64 x 200 =
// 12800). Every random decision is drawn on the calling thread from one seeded Rng, in a fixed
// order, and evaluations are pure functions of the genome: the result depends on the seed and the
// options only, not on the number of threads or ranks, and a run resumed from a checkpoint ends
// exactly where the uninterrupted run ends.
//
// SSGA (steady-state GA): per generation, rounds of `batch` offspring (independent of the thread
// count); each child from two parents chosen by tournament (size `tournament`), crossover (BLX-α
// or SBX, with probability crossover_rate) and Gaussian mutation (per gene with probability
// mutation_rate, σ = mutation_sigma (upper - lower)); after a round is evaluated, each child in
// turn replaces the worst individual if it is better (the best is never lost: elitist).
// SOEA: a (μ+λ) evolution strategy with self-adaptive step sizes (Schwefel 1977; Beyer & Schwefel
// 2002), μ = λ = population: each child from two uniformly drawn parents, discrete recombination of
// the genes and intermediate of the step sizes, log-normal step mutation σ'_i = σ_i exp(τ' N +
// τ N_i) with τ' = 1/sqrt(2n), τ = 1/sqrt(2 sqrt(n)), then x'_i = x_i + σ'_i N_i; the λ children
// are one batch; the best μ of parents and children survive (ties keep the earlier).
// Bounds by reflection then clamping; integer genes rounded (their steps kept >= 0.3 so that
// rounding does not freeze them).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "felis/optimize/genome.h"
#include "felis/optimize/problem.h"

namespace felis::optimize {

enum class Algorithm : std::uint8_t { kSsga, kSoea };
enum class Crossover : std::uint8_t { kBlx, kSbx };
const char* to_string(Algorithm a);
const char* to_string(Crossover c);
bool parse_algorithm(const std::string& s, Algorithm* out);  // "ssga" | "soea"
bool parse_crossover(const std::string& s, Crossover* out);  // "blx" | "sbx"

struct OptimizerOptions {
  Algorithm algorithm = Algorithm::kSsga;
  std::size_t population = 32;
  std::size_t generations = 10;   // total, the initial population included
  std::uint64_t seed = 1;
  // SSGA
  std::size_t batch = 0;          // offspring per replacement round; 0: max(1, population / 4)
  std::size_t tournament = 3;
  Crossover crossover = Crossover::kBlx;
  double crossover_rate = 0.9;
  double blx_alpha = 0.5;
  double sbx_eta = 15;
  double mutation_rate = 0;       // per gene; 0: 1 / genes
  double mutation_sigma = 0.1;    // fraction of (upper - lower)
  // SOEA
  double initial_step = 0.1;      // σ at the start, fraction of (upper - lower)
  double min_step = 1e-6;         // fraction of (upper - lower)
  // Throws std::invalid_argument naming the option.
  void validate() const;
  std::size_t ssga_batch() const;
};

struct Individual {
  Genome genes;
  std::vector<double> steps;  // SOEA step sizes (absolute); empty for SSGA
  double fitness = 0;
};

struct OptimizerState {
  std::string problem;
  std::vector<std::string> gene_names;
  OptimizerOptions options;
  std::size_t generation = 0;     // completed generations (1 after the initial population)
  std::uint64_t evaluations = 0;
  Rng rng;
  std::vector<Individual> population;
  Individual best;                // best ever
  double wall_seconds = 0;        // spent evaluating and breeding, summed over resumed sessions
};

// Evaluates a batch of genomes into fitness values (same order). Implementations: threads
// (ThreadPoolEvaluator), MPI ranks (felis_optimize_mpi). Exceptions propagate to optimize().
class BatchEvaluator {
 public:
  virtual ~BatchEvaluator() = default;
  virtual void evaluate(const std::vector<Genome>& genomes, std::vector<double>& fitness) = 0;
  virtual std::size_t workers() const = 0;
};

// N worker threads, each with its own Evaluator of the problem (its own plant and controller).
class ThreadPoolEvaluator final : public BatchEvaluator {
 public:
  ThreadPoolEvaluator(const Problem& problem, std::size_t threads);
  ~ThreadPoolEvaluator() override;
  void evaluate(const std::vector<Genome>& genomes, std::vector<double>& fitness) override;
  std::size_t workers() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct GenerationReport {
  std::size_t generation = 0;
  std::uint64_t evaluations = 0;
  double best = 0;               // best fitness so far
  double mean = 0;               // mean fitness of the population
  double wall_seconds = 0;       // total
  double evals_per_second = 0;   // of this generation
};
// {"generation":..,"evaluations":..,"best":..,"mean":..,"wall_s":..,"evals_per_s":..}
// (non-finite values as null).
std::string to_json(const GenerationReport& report);

struct RunOptions {
  std::filesystem::path checkpoint;  // empty: none; else written after every generation
  bool resume = false;               // start from `checkpoint` (options, except generations, from it)
  std::function<void(const GenerationReport&)> progress;
};

// Runs to options.generations (or, resuming, from the checkpoint's generation to it). Throws
// std::invalid_argument for bad options, std::runtime_error for an unreadable or mismatching
// checkpoint.
OptimizerState optimize(const Problem& problem, const OptimizerOptions& options,
                        BatchEvaluator& evaluator, const RunOptions& run = {});

// The steps of optimize(), for tests and other drivers.
OptimizerState initialize(const Problem& problem, const OptimizerOptions& options,
                          BatchEvaluator& evaluator);
void step_generation(const Problem& problem, OptimizerState& state, BatchEvaluator& evaluator);
GenerationReport report_of(const OptimizerState& state, double generation_seconds,
                           std::uint64_t generation_evaluations);

// Exact (hex-float) text; written to <path>.tmp, flushed, then renamed over <path>.
void save_checkpoint(const OptimizerState& state, const std::filesystem::path& path);
OptimizerState load_checkpoint(const std::filesystem::path& path);

}  // namespace felis::optimize
