#include "felis/optimize/optimizer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <yaml-cpp/yaml.h>

namespace felis::optimize {

const char* to_string(Algorithm a) { return a == Algorithm::kSoea ? "soea" : "ssga"; }
const char* to_string(Crossover c) { return c == Crossover::kSbx ? "sbx" : "blx"; }

bool parse_algorithm(const std::string& s, Algorithm* out) {
  if (s == "ssga") *out = Algorithm::kSsga;
  else if (s == "soea") *out = Algorithm::kSoea;
  else return false;
  return true;
}

bool parse_crossover(const std::string& s, Crossover* out) {
  if (s == "blx") *out = Crossover::kBlx;
  else if (s == "sbx") *out = Crossover::kSbx;
  else return false;
  return true;
}

void OptimizerOptions::validate() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("optimizer: " + what); };
  if (population < 2) fail("population must be >= 2");
  if (generations < 1) fail("generations must be >= 1");
  if (tournament < 1) fail("tournament must be >= 1");
  if (!(crossover_rate >= 0 && crossover_rate <= 1)) fail("crossover_rate must be in [0, 1]");
  if (!(blx_alpha >= 0)) fail("blx_alpha must be >= 0");
  if (!(sbx_eta >= 0)) fail("sbx_eta must be >= 0");
  if (!(mutation_rate >= 0 && mutation_rate <= 1)) fail("mutation_rate must be in [0, 1]");
  if (!(mutation_sigma >= 0)) fail("mutation_sigma must be >= 0");
  if (!(initial_step > 0)) fail("initial_step must be > 0");
  if (!(min_step >= 0)) fail("min_step must be >= 0");
}

std::size_t OptimizerOptions::ssga_batch() const {
  const std::size_t b = batch ? batch : std::max<std::size_t>(1, population / 4);
  return std::min(b, population);
}

// --- threads ---------------------------------------------------------------------------------

struct ThreadPoolEvaluator::Impl {
  const Problem& problem;
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::condition_variable work_cv, done_cv;
  const std::vector<Genome>* genomes = nullptr;
  std::vector<double>* fitness = nullptr;
  std::atomic<std::size_t> next{0};
  std::size_t generation = 0;  // batch counter: wakes the workers
  std::size_t busy = 0;
  bool stop = false;
  std::exception_ptr error;

  Impl(const Problem& p, std::size_t n) : problem(p) {
    for (std::size_t i = 0; i < n; ++i) threads.emplace_back([this] { worker(); });
  }

  void worker() {
    std::unique_ptr<Evaluator> evaluator;
    std::size_t seen = 0;
    while (true) {
      {
        std::unique_lock lock(mutex);
        work_cv.wait(lock, [&] { return stop || generation != seen; });
        if (stop) return;
        seen = generation;
      }
      try {
        if (!evaluator) evaluator = problem.make_evaluator();
        while (true) {
          const std::size_t i = next.fetch_add(1);
          if (i >= genomes->size()) break;
          const double f = evaluator->evaluate((*genomes)[i]);
          (*fitness)[i] = std::isnan(f) ? std::numeric_limits<double>::infinity() : f;
        }
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        next = genomes->size();
      }
      std::lock_guard lock(mutex);
      if (--busy == 0) done_cv.notify_all();
    }
  }
};

ThreadPoolEvaluator::ThreadPoolEvaluator(const Problem& problem, std::size_t threads)
    : impl_(std::make_unique<Impl>(problem, std::max<std::size_t>(1, threads))) {}

ThreadPoolEvaluator::~ThreadPoolEvaluator() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->work_cv.notify_all();
  for (auto& t : impl_->threads) t.join();
}

std::size_t ThreadPoolEvaluator::workers() const { return impl_->threads.size(); }

void ThreadPoolEvaluator::evaluate(const std::vector<Genome>& genomes, std::vector<double>& fitness) {
  fitness.assign(genomes.size(), std::numeric_limits<double>::infinity());
  if (genomes.empty()) return;
  std::unique_lock lock(impl_->mutex);
  impl_->genomes = &genomes;
  impl_->fitness = &fitness;
  impl_->next = 0;
  impl_->error = nullptr;
  impl_->busy = impl_->threads.size();
  ++impl_->generation;
  impl_->work_cv.notify_all();
  impl_->done_cv.wait(lock, [&] { return impl_->busy == 0; });
  if (impl_->error) std::rethrow_exception(impl_->error);
}

// --- breeding --------------------------------------------------------------------------------

namespace {

using Clock = std::chrono::steady_clock;

double range_of(const Gene& g) { return g.upper - g.lower; }

// Reflect into [lower, upper] (repeatedly, for far excursions), then clamp and round.
double reflect(const Gene& g, double v) {
  if (!std::isfinite(v)) return 0.5 * (g.lower + g.upper);
  const double r = range_of(g);
  if (r <= 0) return g.lower;
  for (int k = 0; k < 8 && (v < g.lower || v > g.upper); ++k) {
    v = v < g.lower ? 2 * g.lower - v : 2 * g.upper - v;
  }
  v = std::clamp(v, g.lower, g.upper);
  return g.integer ? std::clamp(std::round(v), g.lower, g.upper) : v;
}

Genome random_genome(const GenomeSpec& spec, Rng& rng) {
  Genome g(spec.size());
  for (std::size_t i = 0; i < spec.size(); ++i) {
    const Gene& gene = spec.genes[i];
    if (gene.integer) {
      const auto n = static_cast<std::size_t>(gene.upper - gene.lower) + 1;
      g[i] = gene.lower + static_cast<double>(rng.below(n));
    } else {
      g[i] = rng.uniform(gene.lower, gene.upper);
    }
  }
  return g;
}

double sanitize(double f) { return std::isnan(f) ? std::numeric_limits<double>::infinity() : f; }

void evaluate_into(BatchEvaluator& evaluator, std::vector<Individual>& individuals,
                   OptimizerState& state) {
  std::vector<Genome> genomes;
  genomes.reserve(individuals.size());
  for (const Individual& ind : individuals) genomes.push_back(ind.genes);
  std::vector<double> fitness;
  evaluator.evaluate(genomes, fitness);
  if (fitness.size() != genomes.size()) throw std::runtime_error("evaluator returned a wrong count");
  for (std::size_t i = 0; i < individuals.size(); ++i) {
    individuals[i].fitness = sanitize(fitness[i]);
    if (individuals[i].fitness < state.best.fitness) state.best = individuals[i];
  }
  state.evaluations += individuals.size();
}

std::size_t tournament(const std::vector<Individual>& pop, std::size_t size, Rng& rng) {
  std::size_t best = rng.below(pop.size());
  for (std::size_t k = 1; k < size; ++k) {
    const std::size_t c = rng.below(pop.size());
    if (pop[c].fitness < pop[best].fitness) best = c;
  }
  return best;
}

// Deb & Agrawal 1995, simulated binary crossover, one child (bounded form omitted: reflected).
double sbx(double a, double b, double eta, Rng& rng) {
  const double u = rng.uniform();
  const double beta = u <= 0.5 ? std::pow(2 * u, 1 / (eta + 1)) : std::pow(1 / (2 * (1 - u)), 1 / (eta + 1));
  const double c1 = 0.5 * ((1 + beta) * a + (1 - beta) * b);
  const double c2 = 0.5 * ((1 - beta) * a + (1 + beta) * b);
  return rng.uniform() < 0.5 ? c1 : c2;
}

Individual ssga_child(const GenomeSpec& spec, const OptimizerOptions& o,
                      const std::vector<Individual>& pop, Rng& rng) {
  const Individual& p1 = pop[tournament(pop, o.tournament, rng)];
  const Individual& p2 = pop[tournament(pop, o.tournament, rng)];
  Individual child;
  child.genes = p1.genes;
  const bool cross = rng.uniform() < o.crossover_rate;
  const double pm = o.mutation_rate > 0 ? o.mutation_rate : 1.0 / static_cast<double>(spec.size());
  for (std::size_t i = 0; i < spec.size(); ++i) {
    const Gene& g = spec.genes[i];
    double v = p1.genes[i];
    if (cross) {
      const double a = p1.genes[i], b = p2.genes[i];
      if (o.crossover == Crossover::kBlx) {
        const double lo = std::min(a, b), hi = std::max(a, b), d = hi - lo;
        v = rng.uniform(lo - o.blx_alpha * d, hi + o.blx_alpha * d);  // BLX-α, Eshelman & Schaffer 1993
      } else {
        v = sbx(a, b, o.sbx_eta, rng);
      }
    }
    if (rng.uniform() < pm) {
      const double sigma = std::max(o.mutation_sigma * range_of(g), g.integer ? 0.5 : 0.0);
      v += sigma * rng.normal();
    }
    child.genes[i] = reflect(g, v);
  }
  return child;
}

void ssga_generation(const Problem& problem, OptimizerState& s, BatchEvaluator& evaluator) {
  const auto& o = s.options;
  const std::size_t batch = o.ssga_batch();
  std::size_t produced = 0;
  while (produced < o.population) {
    const std::size_t n = std::min(batch, o.population - produced);
    std::vector<Individual> children;
    children.reserve(n);
    for (std::size_t k = 0; k < n; ++k) children.push_back(ssga_child(problem.genome, o, s.population, s.rng));
    evaluate_into(evaluator, children, s);
    for (Individual& c : children) {
      std::size_t worst = 0;
      for (std::size_t i = 1; i < s.population.size(); ++i) {
        if (!(s.population[i].fitness < s.population[worst].fitness)) worst = i;
      }
      if (c.fitness < s.population[worst].fitness) s.population[worst] = std::move(c);
    }
    produced += n;
  }
}

double min_step(const Gene& g, const OptimizerOptions& o) {
  return std::max(o.min_step * range_of(g), g.integer ? 0.3 : 0.0);
}

void soea_generation(const Problem& problem, OptimizerState& s, BatchEvaluator& evaluator) {
  const auto& o = s.options;
  const auto& spec = problem.genome;
  const double n = static_cast<double>(spec.size());
  const double tau_global = 1 / std::sqrt(2 * n), tau_local = 1 / std::sqrt(2 * std::sqrt(n));
  std::vector<Individual> children;
  children.reserve(o.population);
  for (std::size_t k = 0; k < o.population; ++k) {
    const Individual& p1 = s.population[s.rng.below(s.population.size())];
    const Individual& p2 = s.population[s.rng.below(s.population.size())];
    Individual c;
    c.genes.resize(spec.size());
    c.steps.resize(spec.size());
    const double global = tau_global * s.rng.normal();
    for (std::size_t i = 0; i < spec.size(); ++i) {
      const Gene& g = spec.genes[i];
      const double x = s.rng.uniform() < 0.5 ? p1.genes[i] : p2.genes[i];
      double step = 0.5 * (p1.steps[i] + p2.steps[i]) * std::exp(global + tau_local * s.rng.normal());
      step = std::clamp(step, min_step(g, o), std::max(range_of(g), min_step(g, o)));
      c.steps[i] = step;
      c.genes[i] = reflect(g, x + step * s.rng.normal());
    }
    children.push_back(std::move(c));
  }
  evaluate_into(evaluator, children, s);
  std::vector<Individual> all = std::move(s.population);
  for (auto& c : children) all.push_back(std::move(c));
  std::stable_sort(all.begin(), all.end(),
                   [](const Individual& a, const Individual& b) { return a.fitness < b.fitness; });
  all.resize(o.population);
  s.population = std::move(all);
}

}  // namespace

OptimizerState initialize(const Problem& problem, const OptimizerOptions& options,
                          BatchEvaluator& evaluator) {
  options.validate();
  problem.genome.validate();
  OptimizerState s;
  s.problem = problem.name;
  s.gene_names = problem.genome.names();
  s.options = options;
  s.rng = Rng(options.seed);
  s.best.fitness = std::numeric_limits<double>::infinity();
  const auto t0 = Clock::now();
  s.population.resize(options.population);
  for (std::size_t k = 0; k < options.population; ++k) {
    Individual& ind = s.population[k];
    if (k == 0 && problem.initial) {
      if (problem.initial->size() != problem.genome.size()) {
        throw std::invalid_argument("problem " + problem.name + ": initial genome of the wrong size");
      }
      ind.genes = *problem.initial;
      repair(problem.genome, ind.genes);
    } else {
      ind.genes = random_genome(problem.genome, s.rng);
    }
    if (options.algorithm == Algorithm::kSoea) {
      for (const Gene& g : problem.genome.genes) {
        ind.steps.push_back(std::max(options.initial_step * range_of(g), min_step(g, options)));
      }
    }
  }
  evaluate_into(evaluator, s.population, s);
  s.generation = 1;
  s.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return s;
}

void step_generation(const Problem& problem, OptimizerState& state, BatchEvaluator& evaluator) {
  const auto t0 = Clock::now();
  if (state.options.algorithm == Algorithm::kSsga) {
    ssga_generation(problem, state, evaluator);
  } else {
    soea_generation(problem, state, evaluator);
  }
  ++state.generation;
  state.wall_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
}

GenerationReport report_of(const OptimizerState& s, double generation_seconds,
                           std::uint64_t generation_evaluations) {
  GenerationReport r;
  r.generation = s.generation;
  r.evaluations = s.evaluations;
  r.best = s.best.fitness;
  double sum = 0;
  for (const Individual& i : s.population) sum += i.fitness;
  r.mean = s.population.empty() ? 0 : sum / static_cast<double>(s.population.size());
  r.wall_seconds = s.wall_seconds;
  r.evals_per_second = generation_seconds > 0 ? static_cast<double>(generation_evaluations) / generation_seconds : 0;
  return r;
}

namespace {
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
}  // namespace

std::string to_json(const GenerationReport& r) {
  std::ostringstream out;
  out << "{\"generation\":" << r.generation << ",\"evaluations\":" << r.evaluations
      << ",\"best\":" << json_number(r.best) << ",\"mean\":" << json_number(r.mean)
      << ",\"wall_s\":" << json_number(r.wall_seconds) << ",\"evals_per_s\":" << json_number(r.evals_per_second)
      << "}";
  return out.str();
}

// --- checkpoint ------------------------------------------------------------------------------

namespace {

constexpr const char* kFormat = "felis-optimize-checkpoint-1";

std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return std::string("\"") + buf + "\"";
}

std::string hex_list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + hex(v[i]);
  return out + "]";
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void write_individual(std::ostream& out, const Individual& i) {
  out << "{fitness: " << hex(i.fitness) << ", genes: " << hex_list(i.genes)
      << ", steps: " << hex_list(i.steps) << "}";
}

double read_double(const YAML::Node& n, const std::string& what) {
  const std::string s = n.as<std::string>();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') throw std::runtime_error("checkpoint: " + what + ": not a number: " + s);
  return v;
}

std::vector<double> read_list(const YAML::Node& n, const std::string& what) {
  std::vector<double> out;
  for (const auto& e : n) out.push_back(read_double(e, what));
  return out;
}

Individual read_individual(const YAML::Node& n, const std::string& what) {
  Individual i;
  i.fitness = read_double(n["fitness"], what + ".fitness");
  i.genes = read_list(n["genes"], what + ".genes");
  i.steps = read_list(n["steps"], what + ".steps");
  return i;
}

}  // namespace

void save_checkpoint(const OptimizerState& s, const std::filesystem::path& path) {
  const auto& o = s.options;
  std::ostringstream out;
  out << "# felis optimize checkpoint (tools/optimize): exact state after a generation; doubles as hex floats\n";
  out << "format: " << kFormat << "\n";
  out << "problem: " << quoted(s.problem) << "\n";
  out << "genes: [";
  for (std::size_t i = 0; i < s.gene_names.size(); ++i) out << (i ? ", " : "") << quoted(s.gene_names[i]);
  out << "]\n";
  out << "options:\n"
      << "  algorithm: " << to_string(o.algorithm) << "\n"
      << "  population: " << o.population << "\n"
      << "  generations: " << o.generations << "\n"
      << "  seed: " << o.seed << "\n"
      << "  batch: " << o.batch << "\n"
      << "  tournament: " << o.tournament << "\n"
      << "  crossover: " << to_string(o.crossover) << "\n"
      << "  crossover_rate: " << hex(o.crossover_rate) << "\n"
      << "  blx_alpha: " << hex(o.blx_alpha) << "\n"
      << "  sbx_eta: " << hex(o.sbx_eta) << "\n"
      << "  mutation_rate: " << hex(o.mutation_rate) << "\n"
      << "  mutation_sigma: " << hex(o.mutation_sigma) << "\n"
      << "  initial_step: " << hex(o.initial_step) << "\n"
      << "  min_step: " << hex(o.min_step) << "\n";
  out << "generation: " << s.generation << "\n";
  out << "evaluations: " << s.evaluations << "\n";
  out << "wall_seconds: " << hex(s.wall_seconds) << "\n";
  const auto rs = s.rng.state();
  out << "rng: [" << rs[0] << ", " << rs[1] << ", " << rs[2] << ", " << rs[3] << "]\n";
  out << "best: ";
  write_individual(out, s.best);
  out << "\npopulation:\n";
  for (const Individual& i : s.population) {
    out << "  - ";
    write_individual(out, i);
    out << "\n";
  }
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << out.str();
    f.flush();
    if (!f) throw std::runtime_error("checkpoint: cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

OptimizerState load_checkpoint(const std::filesystem::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": " + e.what());
  }
  try {
    if (!root["format"] || root["format"].as<std::string>() != kFormat) {
      throw std::runtime_error(std::string("not a checkpoint (format ") + kFormat + " expected)");
    }
    OptimizerState s;
    s.problem = root["problem"].as<std::string>();
    for (const auto& g : root["genes"]) s.gene_names.push_back(g.as<std::string>());
    const YAML::Node o = root["options"];
    if (!parse_algorithm(o["algorithm"].as<std::string>(), &s.options.algorithm)) {
      throw std::runtime_error("options.algorithm: unknown");
    }
    s.options.population = o["population"].as<std::size_t>();
    s.options.generations = o["generations"].as<std::size_t>();
    s.options.seed = o["seed"].as<std::uint64_t>();
    s.options.batch = o["batch"].as<std::size_t>();
    s.options.tournament = o["tournament"].as<std::size_t>();
    if (!parse_crossover(o["crossover"].as<std::string>(), &s.options.crossover)) {
      throw std::runtime_error("options.crossover: unknown");
    }
    s.options.crossover_rate = read_double(o["crossover_rate"], "crossover_rate");
    s.options.blx_alpha = read_double(o["blx_alpha"], "blx_alpha");
    s.options.sbx_eta = read_double(o["sbx_eta"], "sbx_eta");
    s.options.mutation_rate = read_double(o["mutation_rate"], "mutation_rate");
    s.options.mutation_sigma = read_double(o["mutation_sigma"], "mutation_sigma");
    s.options.initial_step = read_double(o["initial_step"], "initial_step");
    s.options.min_step = read_double(o["min_step"], "min_step");
    s.generation = root["generation"].as<std::size_t>();
    s.evaluations = root["evaluations"].as<std::uint64_t>();
    s.wall_seconds = read_double(root["wall_seconds"], "wall_seconds");
    std::array<std::uint64_t, 4> rs{};
    if (root["rng"].size() != 4) throw std::runtime_error("rng: 4 values expected");
    for (std::size_t i = 0; i < 4; ++i) rs[i] = root["rng"][i].as<std::uint64_t>();
    s.rng.set_state(rs);
    s.best = read_individual(root["best"], "best");
    for (const auto& n : root["population"]) s.population.push_back(read_individual(n, "population"));
    if (s.population.size() != s.options.population) {
      throw std::runtime_error("population: " + std::to_string(s.population.size()) + " individuals, options say " +
                               std::to_string(s.options.population));
    }
    for (const auto& i : s.population) {
      if (i.genes.size() != s.gene_names.size()) throw std::runtime_error("population: genome of the wrong size");
    }
    return s;
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("checkpoint " + path.string() + ": " + e.what());
  }
}

OptimizerState optimize(const Problem& problem, const OptimizerOptions& options,
                        BatchEvaluator& evaluator, const RunOptions& run) {
  options.validate();
  OptimizerState s;
  const auto publish = [&](double seconds, std::uint64_t evals) {
    if (!run.checkpoint.empty()) save_checkpoint(s, run.checkpoint);
    if (run.progress) run.progress(report_of(s, seconds, evals));
  };
  if (run.resume) {
    if (run.checkpoint.empty()) throw std::invalid_argument("resume: no checkpoint file given");
    s = load_checkpoint(run.checkpoint);
    if (s.problem != problem.name) {
      throw std::runtime_error("checkpoint " + run.checkpoint.string() + ": problem '" + s.problem +
                               "', not '" + problem.name + "'");
    }
    if (s.gene_names != problem.genome.names()) {
      throw std::runtime_error("checkpoint " + run.checkpoint.string() + ": genes differ from problem '" +
                               problem.name + "'");
    }
    s.options.generations = options.generations;
  } else {
    const auto t0 = Clock::now();
    s = initialize(problem, options, evaluator);
    publish(std::chrono::duration<double>(Clock::now() - t0).count(), s.evaluations);
  }
  while (s.generation < s.options.generations) {
    const auto t0 = Clock::now();
    const std::uint64_t e0 = s.evaluations;
    step_generation(problem, s, evaluator);
    publish(std::chrono::duration<double>(Clock::now() - t0).count(), s.evaluations - e0);
  }
  return s;
}

}  // namespace felis::optimize
