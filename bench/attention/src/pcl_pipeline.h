// The PCL peer of the attention benchmark: per-point normals (IntegralImageNormalEstimation on
// each sensor's organised 224 x 171 block in that sensor's optical frame, or NormalEstimationOMP
// over a kd-tree of the fused cloud), pcl::RegionGrowing (smoothness and curvature thresholds)
// over the fused cloud, and each region labelled with felis' rules (classify_surface(),
// classify_object() of felis/attention/surfaces.h). PCL's headers stay in pcl_pipeline.cpp.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "felis/attention/surfaces.h"
#include "felis/ipc/frames.h"

namespace felis::bench {

enum class PclNormals { kIntegralImage, kOmp };

struct PclPipelineParams {
  PclNormals normals = PclNormals::kIntegralImage;
  attention::SegmentationParams rules;  // thresholds, up, viewpoint, pathway of the felis rules
  // Sensor mounts (for the optical frames of the integral-image variant): the head position, its
  // pitch down about y, and each sensor's yaw (rows [s*171, (s+1)*171) of the fused frame).
  Eigen::Vector3f head = Eigen::Vector3f::Zero();
  float pitch = 0;
  std::array<float, 4> yaws = {1.0472f, 0.3491f, -0.3491f, -1.0472f};
  float max_depth_change_factor = 0.02f;  // integral image: depth jump that ends a surface, fraction of depth
  float smoothing_size = 10.0f;           // integral image: window, pixels
  int normal_neighbours = 20;             // OMP: k nearest neighbours per normal
  int threads = 1;                        // OMP threads
  // Region growing. smooth_mode false compares a candidate's normal with the region seed's (as
  // felis' region_angle test bounds the drift from the region's mean); in smooth mode (with the
  // neighbour's normal) the smoothed normals let regions creep round the box's and the wall's
  // folds on these frames and the floor, box and wall become one region.
  bool smooth_mode = false;
  float smoothness = 0.2618f;             // rad (15 deg, felis' psi): largest normal angle in a region
  float curvature = 0.2f;                 // points above this curvature do not seed
  int neighbours = 20;                    // k nearest neighbours
  int min_cluster = 30;                   // points: smaller regions are left unlabelled (then filled)
  float adjacency_gate = 0.1f;            // m: image neighbours closer than this make regions adjacent
};

struct PclStageTimes {
  double normals = 0, regions = 0, labels = 0;        // thread CPU, ms
  double normals_wall = 0, regions_wall = 0, labels_wall = 0;  // wall, ms
};

struct PclFrameStats {
  int points = 0;      // finite points in
  int regions = 0;     // regions of RegionGrowing
  int unassigned = 0;  // finite points in no region (labels filled from image neighbours)
  int objects = 0, obstacles = 0;
};

class PclPipeline {
 public:
  explicit PclPipeline(const PclPipelineParams& params);
  ~PclPipeline();
  PclPipeline(const PclPipeline&) = delete;
  PclPipeline& operator=(const PclPipeline&) = delete;

  // Labels every point of `frame` (kUnspecified for dropouts) into `labels` (resized to the
  // frame's point count).
  PclFrameStats run(const ipc::PointCloudFrame& frame, std::vector<attention::Label>& labels, PclStageTimes& times);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::bench
