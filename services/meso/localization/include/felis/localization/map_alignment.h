// The map frame from the topology frames and the odometry between them: each frame is matched
// (topology_matcher.h) from the odometry's pose carried into the map by the last frame's
// alignment, and the alignment map -> odom is what the match made of it. Between frames the pose
// is the alignment times the odometry, its covariance that of the last frame grown by the
// odometry's growth since. The service, the replay benchmark and the tests share this core.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "felis/localization/topology_matcher.h"

namespace felis::localization {

// One odometry estimate: odom -> base_link and its covariance in odom axes (the matcher's
// (translation, rotation) left-perturbation convention).
struct OdometryPose {
  std::int64_t stamp_ns = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Covariance covariance = Covariance::Zero();
};

struct MapAlignment {
  Eigen::Isometry3d map_odom = Eigen::Isometry3d::Identity();
  Covariance frame_covariance = Covariance::Zero();  // map -> base_link at the last frame
  OdometryPose frame_sample;                          // the odometry the last frame was matched from
  bool have_frame = false;
};

// Adjoint of T for left-applied (translation, rotation) perturbations: a perturbation d on the
// left in T's child frame is Ad(T) d on the left in T's parent frame.
Covariance adjoint(const Eigen::Isometry3d& t);

// Symmetrized, eigenvalues clamped at zero (the odometry's growth is not PSD term by term: its
// propagation turns earlier variance into cross terms).
Covariance nearest_psd(const Covariance& c);

// map -> base_link at odometry estimate `s`.
inline Eigen::Isometry3d map_pose(const MapAlignment& a, const OdometryPose& s) { return a.map_odom * s.pose; }

// Its covariance: the last frame's grown by the odometry's growth since, in map axes.
Covariance map_covariance(const MapAlignment& a, const OdometryPose& s);

// One topology frame matched from the odometry estimate `s` of its stamp; updates the alignment.
MatchResult align_frame(const MatcherParams& params, MatcherState& matcher, MapAlignment& alignment,
                        const std::vector<FrameNode>& frame, const OdometryPose& s);

}  // namespace felis::localization
