// PCL registration peers (point-to-plane ICP, GICP, NDT) behind a PCL-free interface: PCL headers
// are included by pcl_peers.cpp only. Each peer registers a frame against the previous frame
// (scan-to-scan), from a guess of the increment.
#pragma once

#include <memory>
#include <span>

#include <Eigen/Geometry>

#include "felis/ipc/frames.h"

namespace felis::bench {

enum class PeerKind { kIcpPointToPlane, kGicp, kNdt };

struct PeerParams {
  PeerKind kind = PeerKind::kIcpPointToPlane;
  double leaf = 0.05;            // m, voxel grid leaf
  int target_points = 0;         // > 0: the leaf is adapted frame to frame towards this many points
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  // m, base_link: normals face it
  double max_correspondence = 0.2;  // m
  int max_iterations = 30;
};

struct PeerResult {
  Eigen::Isometry3d increment = Eigen::Isometry3d::Identity();  // current base in previous base
  bool registered = false;   // false: first frame or too few points, the guess is returned
  bool converged = false;
  int points = 0;            // after downsampling
  double ms = 0;             // wall clock of the whole step (filter, normals, registration)
};

class PclPeer {
 public:
  explicit PclPeer(const PeerParams& params);
  ~PclPeer();
  PclPeer(const PclPeer&) = delete;
  PclPeer& operator=(const PclPeer&) = delete;

  // `cloud` in base_link, NaN points are dropouts; `guess` the increment from the odometry.
  // The point count the adapted leaf aims at (target_points > 0 only).
  void set_target_points(int points);

  PeerResult step(std::span<const ipc::PointXyz> cloud, const Eigen::Isometry3d& guess);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::bench
