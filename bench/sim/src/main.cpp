// felis_bench_sim: the simulation benchmark, JSON lines on stdout (see sim_bench.h).
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "felis/bench/sim_bench.h"

namespace {

// "heun:0.001", "rk4:0.002", "dopri45:0.002:1e-6".
bool parse_case(const std::string& text, felis::bench::SimBenchCase* c) {
  std::stringstream s(text);
  std::string name, step, tol;
  std::getline(s, name, ':');
  std::getline(s, step, ':');
  std::getline(s, tol, ':');
  if (!felis::sim::parse_integrator(name, &c->integrator)) return false;
  try {
    if (!step.empty()) c->step = std::stod(step);
    if (!tol.empty()) c->tolerance = std::stod(tol);
  } catch (const std::exception&) {
    return false;
  }
  return c->step > 0 && c->tolerance > 0;
}

}  // namespace

int main(int argc, char** argv) {
  felis::bench::SimBenchOptions o;
  std::vector<std::string> cases;
  CLI::App app{"felis_bench_sim: real-time factor and accuracy of the Simbody plant (JSON lines)"};
  app.add_option("--worlds", o.worlds, "Worlds: flat rough slope")->capture_default_str();
  app.add_option("--motions", o.motions, "Motions: stand trot")->capture_default_str();
  app.add_option("--cases", cases,
                 "Integrator cases name:step[:tolerance], e.g. heun:0.001 rk4:0.002 dopri45:0.002:1e-6 "
                 "(default: euler, heun, rk4 at 1 ms; rk4 at 2 ms; dopri45 1e-6)");
  app.add_option("--seconds", o.seconds, "Simulated seconds per run")->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  app.add_option("--control-period", o.control_period, "Control period, s")->capture_default_str()->check(CLI::Range(1e-4, 0.1));
  app.add_option("--reference-tolerance", o.reference_tolerance,
                 "Tolerance of the error-controlled reference run (0: none)")->capture_default_str()->check(CLI::Range(0.0, 1e-2));
  app.add_option("--seed", o.seed, "Seed of the rough terrain")->capture_default_str();
  app.add_option("--rough-amplitude", o.rough_amplitude, "Rough terrain amplitude, m")->capture_default_str()->check(CLI::Range(0.0, 0.2));
  app.add_option("--parallel", o.parallel, "Also run N trot episodes at once (episodes per second)")->capture_default_str()->check(CLI::Range(0, 256));
  CLI11_PARSE(app, argc, argv);
  if (!cases.empty()) {
    o.cases.clear();
    for (const std::string& text : cases) {
      felis::bench::SimBenchCase c;
      if (!parse_case(text, &c)) {
        std::cerr << "felis_bench_sim: bad case '" << text << "' (name:step[:tolerance], names euler heun rk4 dopri45)\n";
        return 2;
      }
      o.cases.push_back(c);
    }
  }
  try {
    return felis::bench::run_sim_bench(o, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << "felis_bench_sim: " << e.what() << "\n";
    return 1;
  }
}
