// An optimization problem: a genome spec, a fitness to minimize (through per-thread Evaluators,
// so each thread owns its plant and controller) and the result file a genome becomes.
// Locomotion problems are built from episodes (locomotion_problems.h); analytic ones (sphere,
// Rastrigin) test the algorithms and the distribution cheaply.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "felis/optimize/genome.h"

namespace felis::optimize {

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  virtual double evaluate(const Genome& genome) = 0;  // fitness to minimize; non-finite = worst
};

struct Problem {
  std::string name;
  std::string description;
  GenomeSpec genome;
  std::optional<Genome> initial;  // put into the first population (e.g. the base parameters)
  std::function<std::unique_ptr<Evaluator>()> make_evaluator;  // called once per worker thread
  // The result file for a genome (YAML; the optimizer prepends its provenance comments).
  std::function<std::string(const Genome&)> result_yaml;
};

// Σ x_i^2 over `dim` genes x1.. in [-5.12, 5.12], plus an integer gene k in 1..6 adding (k - 4)^2
// when with_integer: minimum 0 at x = 0 (k = 4).
Problem sphere_problem(std::size_t dim, bool with_integer = true);
// 10 n + Σ (x_i^2 - 10 cos 2π x_i), x_i in [-5.12, 5.12]: minimum 0 at 0, many local minima.
Problem rastrigin_problem(std::size_t dim);

// A problem from a plain function (thread-safe, pure).
Problem function_problem(std::string name, GenomeSpec genome,
                         std::function<double(const Genome&)> fitness);

// YAML map gene name -> value, in genome order.
std::string genes_yaml(const GenomeSpec& spec, const Genome& genome);

}  // namespace felis::optimize
