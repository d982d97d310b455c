#include "pcl_peers.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>
#include <pcl/search/kdtree.h>

namespace felis::bench {

using Clock = std::chrono::steady_clock;
using Xyz = pcl::PointCloud<pcl::PointXYZ>;
using Xyzn = pcl::PointCloud<pcl::PointNormal>;

struct PclPeer::Impl {
  PeerParams params;
  double leaf = 0.05;
  Xyz::Ptr previous;          // downsampled previous frame
  Xyzn::Ptr previous_normals; // with normals (point-to-plane ICP)
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
};

PclPeer::PclPeer(const PeerParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->params = params;
  impl_->leaf = params.leaf;
  impl_->icp.setMaxCorrespondenceDistance(params.max_correspondence);
  impl_->icp.setMaximumIterations(params.max_iterations);
  impl_->icp.setTransformationEpsilon(1e-8);
  impl_->icp.setEuclideanFitnessEpsilon(1e-8);
  impl_->gicp.setMaxCorrespondenceDistance(params.max_correspondence);
  impl_->gicp.setMaximumIterations(params.max_iterations);
  impl_->gicp.setTransformationEpsilon(1e-8);
  // NDT cells of 0.3 m: the rooms' walls and boxes are 0.1-0.7 m; the step bounded to 5 cm
  // since the guess is within millimetres of the answer.
  impl_->ndt.setResolution(0.3f);
  impl_->ndt.setStepSize(0.05);
  impl_->ndt.setMaximumIterations(params.max_iterations);
  impl_->ndt.setTransformationEpsilon(1e-6);
}

PclPeer::~PclPeer() = default;

void PclPeer::set_target_points(int points) {
  if (impl_->params.target_points > 0) impl_->params.target_points = std::max(1, points);
}

PeerResult PclPeer::step(std::span<const ipc::PointXyz> cloud, const Eigen::Isometry3d& guess) {
  Impl& m = *impl_;
  PeerResult r;
  r.increment = guess;
  const auto t0 = Clock::now();
  Xyz::Ptr raw(new Xyz);
  raw->reserve(cloud.size());
  for (const ipc::PointXyz& p : cloud)
    if (std::isfinite(p.x)) raw->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  Xyz::Ptr down(new Xyz);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(raw);
  const auto leaf = static_cast<float>(m.leaf);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*down);
  r.points = static_cast<int>(down->size());
  if (m.params.target_points > 0 && !down->empty()) {
    // Surface samples scale with 1 / leaf^2: the next frame's leaf aims at target_points.
    const double ratio = static_cast<double>(down->size()) / m.params.target_points;
    m.leaf = std::clamp(m.leaf * std::sqrt(ratio), 0.01, 1.0);
  }
  Xyzn::Ptr with_normals;
  if (m.params.kind == PeerKind::kIcpPointToPlane) {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(down);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setKSearch(10);
    ne.setViewPoint(m.params.viewpoint.x(), m.params.viewpoint.y(), m.params.viewpoint.z());
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    with_normals.reset(new Xyzn);
    with_normals->reserve(down->size());
    for (std::size_t i = 0; i < down->size(); ++i) {
      if (!std::isfinite(normals[i].normal_x)) continue;
      pcl::PointNormal p;
      p.x = (*down)[i].x;
      p.y = (*down)[i].y;
      p.z = (*down)[i].z;
      p.normal_x = normals[i].normal_x;
      p.normal_y = normals[i].normal_y;
      p.normal_z = normals[i].normal_z;
      p.curvature = normals[i].curvature;
      with_normals->push_back(p);
    }
  }
  constexpr std::size_t kMinPoints = 20;
  const Eigen::Matrix4f g = guess.matrix().cast<float>();
  Eigen::Matrix4f found = g;
  if (m.previous && down->size() >= kMinPoints && m.previous->size() >= kMinPoints) {
    // Every PCL registration aligns a source onto a target from the guess the same way.
    const auto align = [&](auto& registration, const auto& source, const auto& target) {
      typename std::decay_t<decltype(*source)> aligned;
      registration.setInputSource(source);
      registration.setInputTarget(target);
      registration.align(aligned, g);
      r.converged = registration.hasConverged();
      found = registration.getFinalTransformation();
    };
    switch (m.params.kind) {
      case PeerKind::kIcpPointToPlane: align(m.icp, with_normals, m.previous_normals); break;
      case PeerKind::kGicp: align(m.gicp, down, m.previous); break;
      case PeerKind::kNdt: align(m.ndt, down, m.previous); break;
    }
    r.registered = true;
    if (r.converged && found.allFinite()) {
      Eigen::Isometry3d inc = Eigen::Isometry3d::Identity();
      const Eigen::Matrix4d d = found.cast<double>();
      // Re-orthonormalise the float rotation.
      inc.linear() = Eigen::Quaterniond(Eigen::Matrix3d(d.topLeftCorner<3, 3>())).normalized().toRotationMatrix();
      inc.translation() = d.topRightCorner<3, 1>();
      r.increment = inc;
    }
  }
  m.previous = down;
  m.previous_normals = with_normals;
  r.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

}  // namespace felis::bench
