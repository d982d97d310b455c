#include "felis/optimize/problem.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>

#include "felis/node/params.h"

namespace felis::optimize {
namespace {

class FunctionEvaluator final : public Evaluator {
 public:
  explicit FunctionEvaluator(std::function<double(const Genome&)> f) : f_(std::move(f)) {}
  double evaluate(const Genome& genome) override { return f_(genome); }

 private:
  std::function<double(const Genome&)> f_;
};

}  // namespace

std::string genes_yaml(const GenomeSpec& spec, const Genome& genome) {
  std::ostringstream out;
  for (std::size_t i = 0; i < spec.size(); ++i) {
    out << spec.genes[i].name << ": " << node::format_value(node::ParamValue(genome[i])) << "\n";
  }
  return out.str();
}

Problem function_problem(std::string name, GenomeSpec genome,
                         std::function<double(const Genome&)> fitness) {
  genome.validate();
  Problem p;
  p.name = std::move(name);
  p.genome = genome;
  p.make_evaluator = [fitness] { return std::make_unique<FunctionEvaluator>(fitness); };
  p.result_yaml = [genome](const Genome& g) { return genes_yaml(genome, g); };
  return p;
}

Problem sphere_problem(std::size_t dim, bool with_integer) {
  GenomeSpec spec;
  for (std::size_t i = 0; i < dim; ++i) spec.genes.push_back({"x" + std::to_string(i + 1), -5.12, 5.12, false});
  if (with_integer) spec.genes.push_back({"k", 1, 6, true});
  Problem p = function_problem("sphere", spec, [dim, with_integer](const Genome& g) {
    double f = 0;
    for (std::size_t i = 0; i < dim; ++i) f += g[i] * g[i];
    if (with_integer) f += (g[dim] - 4) * (g[dim] - 4);
    return f;
  });
  p.description = "sphere: sum of squares (analytic test problem)";
  return p;
}

Problem rastrigin_problem(std::size_t dim) {
  GenomeSpec spec;
  for (std::size_t i = 0; i < dim; ++i) spec.genes.push_back({"x" + std::to_string(i + 1), -5.12, 5.12, false});
  Problem p = function_problem("rastrigin", spec, [dim](const Genome& g) {
    double f = 10.0 * static_cast<double>(dim);
    for (std::size_t i = 0; i < dim; ++i) f += g[i] * g[i] - 10 * std::cos(2 * std::numbers::pi * g[i]);
    return f;
  });
  p.description = "rastrigin: multimodal analytic test problem";
  return p;
}

}  // namespace felis::optimize
