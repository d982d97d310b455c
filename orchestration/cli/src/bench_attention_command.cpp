// `felis bench attention`: the attention benchmark of bench/attention (attention_bench.h).
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "felis/bench/attention_bench.h"

namespace felis::cli {

void add_bench_attention_command(CLI::App& bench, int& rc) {
  auto o = std::make_shared<bench::AttentionBenchOptions>();
  auto no_extras = std::make_shared<bool>(false);
  auto* cmd = bench.add_subcommand(
      "attention",
      "DD-GNG (attention loop closed), plain GNG-U and a PCL pipeline (normals, region growing, the same labelling "
      "rules) on the same synthetic 153216-point quad ToF frames: per-stage times, label accuracy, density ratio, "
      "speed-up");
  cmd->add_option("--pipelines", o->pipelines, "Subset of dd_gng gng_u pcl_integral pcl_omp (pcl: both PCL variants)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::IsMember({"dd_gng", "gng_u", "pcl", "pcl_integral", "pcl_omp"}));
  cmd->add_option("--frames", o->frames, "Timed frames per pipeline")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--warmup", o->warmup, "GNG frames before timing, for the graph to grow")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--variants", o->variants, "Noise draws rendered and cycled")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--seed", o->seed, "Noise and GNG seed")->capture_default_str();
  cmd->add_option("--max-nodes", o->max_nodes, "GNG node cap")->capture_default_str()->check(CLI::Range(3, 100000));
  cmd->add_option("--eval-stride", o->eval_stride, "Label accuracy on every N-th point with a ground truth")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--pcl-threads", o->pcl_threads, "NormalEstimationOMP threads")->capture_default_str()->check(CLI::Range(1, 256));
  cmd->add_option("--pcl-smoothness", o->pcl_smoothness_deg, "RegionGrowing smoothness threshold (normal angle to the region seed), deg")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 89.0));
  cmd->add_option("--pcl-curvature", o->pcl_curvature, "RegionGrowing curvature threshold")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 10.0));
  cmd->add_option("--pcl-neighbours", o->pcl_neighbours, "RegionGrowing k nearest neighbours")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000));
  cmd->add_flag("--no-extras", *no_extras, "Skip the sudden-obstacle and rung records");
  cmd->callback([o, no_extras, &rc] {
    o->sudden_obstacle = o->rungs = !*no_extras;
    rc = bench::run_attention_bench(*o, std::cout, std::cerr);
  });
}

}  // namespace felis::cli
