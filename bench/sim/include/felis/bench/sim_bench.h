// The simulation benchmark (`felis_bench_sim`): real-time factor of the Simbody plant per world
// (flat, rough height field), motion (standing, scripted open-loop trot) and integrator, each
// fixed-step run compared with an error-controlled reference run of the same episode.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "felis/sim/plant.h"

namespace felis::bench {

struct SimBenchCase {
  sim::Integrator integrator = sim::Integrator::kHeun;
  double step = 1e-3;        // s; dopri45: the largest step
  double tolerance = 1e-7;   // dopri45 only
};

struct SimBenchOptions {
  std::vector<std::string> worlds = {"flat", "rough"};  // flat, rough, slope
  std::vector<std::string> motions = {"stand", "trot"};
  std::vector<SimBenchCase> cases = {
      {sim::Integrator::kSemiImplicitEuler, 1e-3, 0}, {sim::Integrator::kHeun, 1e-3, 0},
      {sim::Integrator::kRungeKutta4, 1e-3, 0},       {sim::Integrator::kRungeKutta4, 2e-3, 0},
      {sim::Integrator::kDormandPrince45, 2e-3, 1e-6}};
  double seconds = 10.0;               // simulated per run
  double control_period = 0.005;       // s: commands set and state read (IMU, joints, feet) per period
  double reference_tolerance = 1e-8;   // 0: no reference runs, no errors
  std::uint64_t seed = 7;              // rough terrain
  double rough_amplitude = 0.03;       // m
  int parallel = 0;                    // > 0: also N trot episodes at once, one thread each,
                                       // first world, default integrator (heun 1 ms)
};

// One JSON object per line: a run record (host, kernel, cpus, build type, compiler, seed), then
// per (world, motion, case) {"record":"sim", world, motion, integrator, step_s, tolerance,
// real_time_factor, cpu_real_time_factor, sim_seconds, wall_seconds, cpu_seconds, evaluations,
// distance_m, and when a reference ran: reference, error_base_max_m, error_base_final_m,
// error_joint_max_rad}; the reference runs themselves as "record":"reference". Returns 0.
int run_sim_bench(const SimBenchOptions& options, std::ostream& out, std::ostream& err);

}  // namespace felis::bench
