// The localization benchmark (issue 17 item 5): the robot's base moved kinematically along a
// closed loop through a world, the fused quad ToF cloud rendered every `step` metres, the
// perception core run on it for the topology, and every method fed the same frames and started,
// frame by frame, from the same synthetic odometry increment. JSON lines on stdout: a run record,
// one "world" record per world (frame generation), one "method" record per (world, method).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace felis::bench {

struct LocalizationBenchOptions {
  std::vector<std::string> worlds = {"rooms", "planning"};
  std::vector<std::string> methods = {"odometry", "topology", "pcl_icp_p2plane", "pcl_gicp", "pcl_ndt",
                                      "pcl_icp_p2plane_voxel"};
  double length = 0;            // m, 0: the whole loop; else only its first `length` metres
  double step = 0.04;           // m of travel between frames
  std::uint64_t seed = 1;       // odometry drift, ToF noise, GNG
  double odom_scale_error = -0.01;      // relative distance error of the synthetic odometry
  double odom_heading_walk = 0.7;       // deg / sqrt(m), heading random walk
  double voxel_leaf = 0.07;             // m, voxel of the "raw" PCL methods
  // Perception frames per judged frame: the GNG learns from substeps - 1 frames in between (it
  // cannot follow a scene moving `step` per frame; see README.md). 1: only the judged frames.
  int gng_substeps = 8;
  double warmup = 0.5;                  // m travelled before the first timed/judged frame
};

// Runs the benchmark; returns 0, or 2 on bad options (message on `err`).
int run_localization_bench(const LocalizationBenchOptions& options, std::ostream& out, std::ostream& err);

}  // namespace felis::bench
