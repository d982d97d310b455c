#include "felis/localization/map_alignment.h"

#include <Eigen/Eigenvalues>

namespace felis::localization {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace

Covariance adjoint(const Eigen::Isometry3d& t) {
  Covariance a = Covariance::Zero();
  a.topLeftCorner<3, 3>() = t.linear();
  a.topRightCorner<3, 3>() = skew(t.translation()) * t.linear();
  a.bottomRightCorner<3, 3>() = t.linear();
  return a;
}

Covariance nearest_psd(const Covariance& c) {
  const Covariance s = 0.5 * (c + c.transpose());
  Eigen::SelfAdjointEigenSolver<Covariance> eig(s);
  const Eigen::Matrix<double, 6, 1> values = eig.eigenvalues().cwiseMax(0.0);
  return eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
}

Covariance map_covariance(const MapAlignment& a, const OdometryPose& s) {
  const Covariance growth = a.have_frame ? Covariance(s.covariance - a.frame_sample.covariance) : s.covariance;
  const Covariance ad = adjoint(a.map_odom);
  return nearest_psd(a.frame_covariance + ad * growth * ad.transpose());
}

MatchResult align_frame(const MatcherParams& params, MatcherState& matcher, MapAlignment& a,
                        const std::vector<FrameNode>& frame, const OdometryPose& s) {
  const MatchResult r = match_topology(params, matcher, frame, map_pose(a, s), map_covariance(a, s));
  a.map_odom = r.pose * s.pose.inverse();
  a.frame_covariance = r.covariance;
  a.frame_sample = s;
  a.have_frame = true;
  return r;
}

}  // namespace felis::localization
