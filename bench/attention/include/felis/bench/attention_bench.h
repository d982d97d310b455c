// The attention benchmark (`felis bench attention`, `felis_bench_attention`): the micro-scope
// perception of felis (DD-GNG with the attention loop closed, SPEC §6.1-6.2) against its peers on
// the same frames: plain GNG-U (the same code, attention off) and a PCL pipeline (normal
// estimation, region growing, each region labelled with the rules of felis' segmentation,
// classify_surface() / classify_object()). The frames are a synthetic floor + box + wall scene
// seen by the quad ToF head (4 x 224 x 171 = 153216 rays, 5 mm noise, 2 % dropouts).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace felis::bench {

struct AttentionBenchOptions {
  // dd_gng, gng_u, pcl_integral (IntegralImageNormalEstimation per sensor), pcl_omp
  // (NormalEstimationOMP over a kd-tree); "pcl" stands for both PCL variants.
  std::vector<std::string> pipelines = {"dd_gng", "gng_u", "pcl_integral", "pcl_omp"};
  int frames = 30;          // timed frames per pipeline, the same frames for all
  int warmup = 150;         // GNG frames before timing, for the graph to grow (PCL: 1 untimed frame)
  int variants = 8;         // noise draws rendered and cycled through
  std::uint64_t seed = 1;   // noise and GNG seed
  int max_nodes = 1000;     // GNG node cap
  int eval_stride = 4;      // label accuracy on every eval_stride-th point with a ground truth
  int pcl_threads = 1;      // NormalEstimationOMP threads (1: the one-core comparison)
  // pcl::RegionGrowing: largest angle of a point's normal to its region seed's, curvature above
  // which a point does not seed, k nearest neighbours.
  float pcl_smoothness_deg = 15.0f;
  float pcl_curvature = 0.2f;
  int pcl_neighbours = 20;
  bool sudden_obstacle = true;  // also the frames until a box that appears is reported (GNG)
  bool rungs = true;            // also the rung detector on a ladder (Th. 5.4.5)
};

// Expands "pcl" and checks the names; returns an empty string or the problem.
std::string normalize_pipelines(std::vector<std::string>& pipelines);

// JSON lines on `out`: {"record":"run",...} (host, cpu, build type, options, scene), one
// {"record":"pipeline","pipeline":NAME,...} per pipeline with per-frame thread-CPU and wall times
// of each stage and of the total (min, p50, p90, p99, max, mean, ms), what it used (nodes or
// points), the label accuracy over the evaluation points and per ground-truth class (a point takes
// its nearest node's label in the GNG pipelines, its region's in PCL), and for the GNG pipelines
// the node density inside vs outside the box's sphere; then {"record":"summary",...} with the
// speed-up of dd_gng over each PCL variant; then the optional sudden-obstacle and rung records.
// Problems go to `err`. Returns 0, or 2 for bad options.
int run_attention_bench(const AttentionBenchOptions& options, std::ostream& out, std::ostream& err);

}  // namespace felis::bench
