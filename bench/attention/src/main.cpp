// felis_bench_attention: the attention benchmark, JSON lines on stdout (see attention_bench.h).
#include <iostream>

#include <CLI/CLI.hpp>

#include "felis/bench/attention_bench.h"

int main(int argc, char** argv) {
  felis::bench::AttentionBenchOptions o;
  CLI::App app{
      "felis_bench_attention: DD-GNG (attention loop closed), plain GNG-U and a PCL pipeline (normals, region "
      "growing, the same labelling rules) on the same synthetic quad ToF frames (floor + box + wall, 153216 points); "
      "per-stage times, label accuracy, density ratio, speed-up (JSON lines)"};
  app.add_option("--pipelines", o.pipelines, "Subset of dd_gng gng_u pcl_integral pcl_omp (pcl: both PCL variants)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--frames", o.frames, "Timed frames per pipeline")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--warmup", o.warmup, "GNG frames before timing, for the graph to grow")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app.add_option("--variants", o.variants, "Noise draws rendered and cycled")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("--seed", o.seed, "Noise and GNG seed")->capture_default_str();
  app.add_option("--max-nodes", o.max_nodes, "GNG node cap")->capture_default_str()->check(CLI::Range(3, 100000));
  app.add_option("--eval-stride", o.eval_stride, "Label accuracy on every N-th point with a ground truth")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--pcl-threads", o.pcl_threads, "NormalEstimationOMP threads")->capture_default_str()->check(CLI::Range(1, 256));
  app.add_option("--pcl-smoothness", o.pcl_smoothness_deg, "RegionGrowing smoothness threshold (normal angle to the region seed), deg")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 89.0));
  app.add_option("--pcl-curvature", o.pcl_curvature, "RegionGrowing curvature threshold")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 10.0));
  app.add_option("--pcl-neighbours", o.pcl_neighbours, "RegionGrowing k nearest neighbours")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000));
  bool no_extras = false;
  app.add_flag("--no-extras", no_extras, "Skip the sudden-obstacle and rung records");
  CLI11_PARSE(app, argc, argv);
  o.sudden_obstacle = o.rungs = !no_extras;
  try {
    return felis::bench::run_attention_bench(o, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << "felis_bench_attention: " << e.what() << "\n";
    return 1;
  }
}
