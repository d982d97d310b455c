// The locomotion benchmark (`felis bench locomotion`, felis_bench_locomotion): JSON lines of
//   {"bench":"locomotion_tick",...}        controller tick (RG, PF, the 20 Hill muscles of the four
//                                           legs) with synthetic inputs, per S_STIM
//   {"bench":"locomotion_closed_loop",...} real-time factor of the plant with the controller in
//                                           the loop (tools/locomotion_episode), per world
//   {"bench":"optimize_gait",...}          gait-problem evaluations (Eq. 3.21: 6 episodes) per
//                                           second on 1 and N threads, and seconds per evaluation
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace felis::bench {

struct LocomotionBenchOptions {
  bool controller = true, closed_loop = true, optimizer = true;
  int ticks = 20000;                                   // controller ticks per measurement
  std::vector<double> speeds = {1.0, 2.0, 4.0, 8.0};   // S_STIM of the tick measurement
  double seconds = 10.0;                               // closed loop: simulated seconds per world
  std::vector<std::string> worlds = {"flat", "rough"};
  double amplitude = 0.02;                             // m, rough terrain
  std::size_t threads = 2;                             // optimizer: N (also measured on 1)
  std::size_t evaluations = 0;                         // per thread count; 0: 2 N
  double episode_seconds = 5.0;                        // per gait episode (1000 ticks)
};

// Returns 0; errors (bad world name) are reported on `err` with 2.
int run_locomotion_bench(const LocomotionBenchOptions& options, std::ostream& out, std::ostream& err);

}  // namespace felis::bench
