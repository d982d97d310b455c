// tools/optimize: SSGA and SOEA on analytic problems; bounds, integer genes, determinism across
// thread counts, checkpoint and resume.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <unistd.h>

#include "felis/optimize/optimizer.h"

namespace opt = felis::optimize;

namespace {

opt::OptimizerOptions options(opt::Algorithm a, std::size_t population, std::size_t generations) {
  opt::OptimizerOptions o;
  o.algorithm = a;
  o.population = population;
  o.generations = generations;
  o.seed = 42;
  return o;
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()));
}

void expect_same_state(const opt::OptimizerState& a, const opt::OptimizerState& b) {
  EXPECT_EQ(a.generation, b.generation);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.best.fitness, b.best.fitness);
  EXPECT_EQ(a.best.genes, b.best.genes);
  ASSERT_EQ(a.population.size(), b.population.size());
  for (std::size_t i = 0; i < a.population.size(); ++i) {
    EXPECT_EQ(a.population[i].genes, b.population[i].genes) << i;
    EXPECT_EQ(a.population[i].steps, b.population[i].steps) << i;
    EXPECT_EQ(a.population[i].fitness, b.population[i].fitness) << i;
  }
  EXPECT_EQ(a.rng.state(), b.rng.state());
}

class Algorithms : public ::testing::TestWithParam<opt::Algorithm> {};

}  // namespace

TEST_P(Algorithms, ImproveTheBestFitnessOnTheSphere) {
  const opt::Problem p = opt::sphere_problem(6);
  opt::ThreadPoolEvaluator pool(p, 2);
  const auto o = options(GetParam(), 24, 40);
  const opt::OptimizerState first = opt::initialize(p, o, pool);
  const opt::OptimizerState last = opt::optimize(p, o, pool);
  EXPECT_EQ(last.evaluations, 24u * 40u);
  EXPECT_LT(last.best.fitness, 0.05 * first.best.fitness);
  EXPECT_LT(last.best.fitness, 1.0);
  EXPECT_EQ(last.best.genes.back(), 4.0);  // the integer gene found its optimum
}

TEST_P(Algorithms, ImproveTheBestFitnessOnRastrigin) {
  const opt::Problem p = opt::rastrigin_problem(4);
  opt::ThreadPoolEvaluator pool(p, 2);
  const auto o = options(GetParam(), 32, 60);
  const opt::OptimizerState first = opt::initialize(p, o, pool);
  const opt::OptimizerState last = opt::optimize(p, o, pool);
  EXPECT_LT(last.best.fitness, 0.5 * first.best.fitness);
}

TEST_P(Algorithms, EveryEvaluatedGenomeRespectsBoundsAndIntegerGenes) {
  opt::GenomeSpec spec;
  spec.genes = {{"a", -1, 1, false}, {"b", 2, 3, false}, {"n", 1, 6, true}, {"m", -2, 2, true}};
  std::mutex m;
  std::size_t seen = 0;
  bool all_feasible = true;
  std::set<double> n_values;
  // Optimum outside the box: pushes the search against the bounds.
  const opt::Problem p = opt::function_problem("edge", spec, [&](const opt::Genome& g) {
    std::lock_guard lock(m);
    ++seen;
    all_feasible = all_feasible && opt::feasible(spec, g);
    n_values.insert(g[2]);
    return std::pow(g[0] - 5, 2) + std::pow(g[1] + 5, 2) + std::pow(g[2] - 9.3, 2) + 10 * std::pow(g[3] - 0.2, 2);
  });
  opt::ThreadPoolEvaluator pool(p, 2);
  auto o = options(GetParam(), 16, 30);
  o.mutation_sigma = 0.5;
  o.initial_step = 0.5;
  const auto s = opt::optimize(p, o, pool);
  EXPECT_EQ(seen, 16u * 30u);
  EXPECT_TRUE(all_feasible);
  EXPECT_GT(n_values.size(), 2u);  // the integer gene does move
  for (double v : n_values) EXPECT_EQ(v, std::round(v));
  EXPECT_NEAR(s.best.genes[0], 1.0, 0.05);
  EXPECT_NEAR(s.best.genes[1], 2.0, 0.05);
  EXPECT_EQ(s.best.genes[2], 6.0);
  EXPECT_EQ(s.best.genes[3], 0.0);
}

TEST_P(Algorithms, ResultIsTheSameOnOneAndOnFourThreads) {
  const opt::Problem p = opt::sphere_problem(5);
  auto o = options(GetParam(), 20, 12);
  opt::ThreadPoolEvaluator one(p, 1), four(p, 4);
  expect_same_state(opt::optimize(p, o, one), opt::optimize(p, o, four));
}

TEST_P(Algorithms, CheckpointAndResumeEndWhereTheUninterruptedRunEnds) {
  const opt::Problem p = opt::rastrigin_problem(3);
  const auto path = temp_path(std::string("ckpt_") + opt::to_string(GetParam()));
  opt::ThreadPoolEvaluator pool(p, 2);
  const auto full = opt::optimize(p, options(GetParam(), 12, 9), pool);

  opt::RunOptions first;
  first.checkpoint = path;
  std::vector<std::size_t> generations;
  first.progress = [&](const opt::GenerationReport& r) { generations.push_back(r.generation); };
  opt::optimize(p, options(GetParam(), 12, 4), pool, first);
  EXPECT_EQ(generations, (std::vector<std::size_t>{1, 2, 3, 4}));
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  EXPECT_EQ(opt::load_checkpoint(path).generation, 4u);

  opt::RunOptions resume = first;
  resume.resume = true;
  generations.clear();
  auto other_seed = options(GetParam(), 12, 9);
  other_seed.seed = 7;  // ignored: a resumed run keeps the checkpoint's options
  const auto resumed = opt::optimize(p, other_seed, pool, resume);
  EXPECT_EQ(generations, (std::vector<std::size_t>{5, 6, 7, 8, 9}));
  expect_same_state(resumed, full);
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(SsgaAndSoea, Algorithms, ::testing::Values(opt::Algorithm::kSsga, opt::Algorithm::kSoea),
                         [](const auto& p) { return std::string(opt::to_string(p.param)); });

TEST(Ssga, SbxCrossoverAlsoImprovesTheSphere) {
  const opt::Problem p = opt::sphere_problem(4, false);
  opt::ThreadPoolEvaluator pool(p, 1);
  auto o = options(opt::Algorithm::kSsga, 20, 30);
  o.crossover = opt::Crossover::kSbx;
  const auto first = opt::initialize(p, o, pool);
  EXPECT_LT(opt::optimize(p, o, pool).best.fitness, 0.05 * first.best.fitness);
}

TEST(Ssga, InitialGenomeOfTheProblemIsInTheFirstPopulation) {
  opt::Problem p = opt::sphere_problem(3);
  p.initial = opt::Genome{0, 0, 0, 4};
  opt::ThreadPoolEvaluator pool(p, 1);
  const auto s = opt::initialize(p, options(opt::Algorithm::kSsga, 8, 1), pool);
  EXPECT_EQ(s.population[0].genes, *p.initial);
  EXPECT_EQ(s.best.fitness, 0.0);
}

TEST(Optimizer, ResumeRefusesACheckpointOfAnotherProblem) {
  const auto path = temp_path("ckpt_other");
  const opt::Problem sphere = opt::sphere_problem(3), rastrigin = opt::rastrigin_problem(3);
  opt::ThreadPoolEvaluator pool(sphere, 1);
  opt::RunOptions run;
  run.checkpoint = path;
  opt::optimize(sphere, options(opt::Algorithm::kSsga, 4, 2), pool, run);
  run.resume = true;
  opt::ThreadPoolEvaluator pool2(rastrigin, 1);
  EXPECT_THROW(opt::optimize(rastrigin, options(opt::Algorithm::kSsga, 4, 3), pool2, run), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(Optimizer, EvaluatorExceptionsReachTheCaller) {
  opt::GenomeSpec spec;
  spec.genes = {{"x", 0, 1, false}};
  const opt::Problem p = opt::function_problem("throws", spec, [](const opt::Genome&) -> double {
    throw std::runtime_error("boom");
  });
  opt::ThreadPoolEvaluator pool(p, 2);
  EXPECT_THROW(opt::optimize(p, options(opt::Algorithm::kSsga, 4, 2), pool), std::runtime_error);
}

TEST(Optimizer, ProgressLineIsJsonWithTheGenerationFigures) {
  opt::GenerationReport r;
  r.generation = 3;
  r.evaluations = 96;
  r.best = 1.5;
  r.mean = std::numeric_limits<double>::infinity();
  r.wall_seconds = 2;
  r.evals_per_second = 16;
  EXPECT_EQ(opt::to_json(r),
            "{\"generation\":3,\"evaluations\":96,\"best\":1.5,\"mean\":null,\"wall_s\":2,\"evals_per_s\":16}");
}

TEST(Rng, SameSeedSameSequenceAndUnbiasedBelow) {
  opt::Rng a(5), b(5);
  std::array<int, 6> counts{};
  for (int i = 0; i < 60000; ++i) {
    ASSERT_EQ(a.next(), b.next());
    ++counts[a.below(6)];
    b.below(6);
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
  double sum = 0, sq = 0;
  for (int i = 0; i < 20000; ++i) {
    const double x = a.normal();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / 20000, 0.0, 0.03);
  EXPECT_NEAR(sq / 20000, 1.0, 0.05);
}
