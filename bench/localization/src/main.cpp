// felis_bench_localization: the localization benchmark, JSON lines on stdout (see localization_bench.h).
#include <iostream>

#include <CLI/CLI.hpp>

#include "felis/bench/localization_bench.h"

int main(int argc, char** argv) {
  felis::bench::LocalizationBenchOptions o;
  CLI::App app{
      "felis_bench_localization: the base moved along a closed loop through the rooms world and the planning "
      "terrain, the fused quad ToF cloud and its DD-GNG topology per frame; the topology matcher (frame to map) and "
      "PCL point-to-plane ICP, GICP, NDT (frame to previous frame) from the same synthetic odometry prior; drift, "
      "final error, time per frame (JSON lines)"};
  app.add_option("--worlds", o.worlds, "Subset of rooms planning")->delimiter(',')->capture_default_str();
  app.add_option("--methods", o.methods,
                 "Subset of odometry topology pcl_icp_p2plane pcl_gicp pcl_ndt pcl_icp_p2plane_voxel")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--length", o.length, "Metres of the loop to travel (0: the whole closed loop)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--step", o.step, "Metres of travel between frames")->capture_default_str()->check(CLI::Range(0.006, 0.5));
  app.add_option("--warmup", o.warmup, "Metres walked before the judged part (the GNG grows)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--seed", o.seed, "Odometry drift, ToF noise and GNG seed")->capture_default_str();
  app.add_option("--odom-scale-error", o.odom_scale_error, "Relative distance error of the synthetic odometry")
      ->capture_default_str()
      ->check(CLI::Range(-0.5, 0.5));
  app.add_option("--odom-heading-walk", o.odom_heading_walk, "Heading random walk of the synthetic odometry, deg/sqrt(m)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 90.0));
  app.add_option("--voxel", o.voxel_leaf, "Voxel leaf of the pcl_icp_p2plane, pcl_gicp, pcl_ndt clouds, m")
      ->capture_default_str()
      ->check(CLI::Range(0.005, 1.0));
  app.add_option("--gng-substeps", o.gng_substeps,
                 "Perception frames per judged frame (the GNG also learns from the ones in between)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);
  return felis::bench::run_localization_bench(o, std::cout, std::cerr);
}
