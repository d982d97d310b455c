// The map alignment between topology frames: the pose is the alignment times the odometry, its
// covariance the last frame's grown by the odometry's growth turned into map axes; a frame moves
// the alignment (map -> odom), never the odometry.
#include "felis/localization/map_alignment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

namespace {

using namespace felis::localization;

Eigen::Isometry3d planar(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0);
  return t;
}

// Floor and two walls as a GNG would sample them, in base_link of `pose`.
std::vector<FrameNode> room(const Eigen::Isometry3d& pose) {
  std::vector<FrameNode> out;
  std::uint32_t id = 0;
  const Eigen::Isometry3d inv = pose.inverse();
  const auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n, Label label) {
    out.push_back({id++, inv * p, inv.linear() * n, label});
  };
  for (double a = 0.05; a < 3.0; a += 0.1)
    for (double b = -1.45; b < 1.5; b += 0.1) add({a, b, 0}, Eigen::Vector3d::UnitZ(), kLabelSafeGround);
  for (double b = -1.45; b < 1.5; b += 0.1)
    for (double z = 0.05; z < 0.6; z += 0.1) add({3.0, b, z}, -Eigen::Vector3d::UnitX(), kLabelWall);
  for (double a = 0.05; a < 3.0; a += 0.1)
    for (double z = 0.05; z < 0.6; z += 0.1) add({a, 1.5, z}, -Eigen::Vector3d::UnitY(), kLabelWall);
  return out;
}

TEST(MapAlignment, PoseBetweenFramesIsTheAlignmentTimesTheOdometryWithTheGrowthTurnedIntoMapAxes) {
  MapAlignment a;
  a.map_odom = planar(1.0, 2.0, M_PI / 2);
  a.have_frame = true;
  a.frame_covariance = Covariance::Identity() * 1e-4;
  a.frame_sample.covariance = Covariance::Identity() * 1e-3;
  OdometryPose s;
  s.pose = planar(0.5, 0, 0);
  s.covariance = a.frame_sample.covariance;
  s.covariance(0, 0) += 4e-3;  // the odometry grew along odom x since the frame
  EXPECT_TRUE(map_pose(a, s).isApprox(planar(1.0, 2.5, M_PI / 2), 1e-12));
  const Covariance c = map_covariance(a, s);
  // odom x is map y under the alignment's quarter turn; the growth of other axes is none.
  EXPECT_NEAR(c(1, 1), 1e-4 + 4e-3, 1e-12);
  EXPECT_NEAR(c(0, 0), 1e-4, 1e-12);
  EXPECT_NEAR(c(2, 2), 1e-4, 1e-12);
}

TEST(MapAlignment, WithoutAFrameTheCovarianceIsTheOdometrysOwn) {
  MapAlignment a;
  OdometryPose s;
  s.covariance = Covariance::Identity() * 2e-3;
  EXPECT_TRUE(map_covariance(a, s).isApprox(s.covariance, 1e-12));
}

TEST(MapAlignment, NearestPsdClampsNegativeEigenvaluesAndSymmetrizes) {
  Covariance c = Covariance::Identity();
  c(0, 0) = -1;
  c(1, 2) = 0.2;
  const Covariance p = nearest_psd(c);
  EXPECT_TRUE(p.isApprox(p.transpose(), 1e-12));
  Eigen::SelfAdjointEigenSolver<Covariance> eig(p);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-12);
  EXPECT_NEAR(p(0, 0), 0, 1e-12);
}

TEST(MapAlignment, AFrameSeenFromADriftedOdometryMovesTheAlignmentBackOntoTheMap) {
  MatcherParams params;
  params.stable_frames = 1;
  params.gng_lag = 0;  // exact nodes: no DD-GNG lag to weigh them down by
  MatcherState matcher(params);
  MapAlignment a;
  // The map is seeded at the true start; the odometry then drifts 4 cm sideways and 1 deg in
  // heading over a short walk, while the frames show the room from the true pose.
  OdometryPose s;
  s.covariance = Covariance::Identity() * 1e-6;
  align_frame(params, matcher, a, room(planar(0, 0, 0)), s);
  ASSERT_TRUE(a.have_frame);
  EXPECT_TRUE(a.map_odom.isApprox(Eigen::Isometry3d::Identity(), 1e-12));
  const Eigen::Isometry3d truth = planar(0.3, 0.0, 0.0);
  s.stamp_ns = 1;
  s.pose = planar(0.3, 0.04, M_PI / 180);
  s.covariance = Covariance::Identity() * 1e-2;
  const MatchResult r = align_frame(params, matcher, a, room(truth), s);
  ASSERT_TRUE(r.corrected);
  EXPECT_LT((map_pose(a, s).translation() - truth.translation()).norm(), 0.005);
  EXPECT_EQ(a.frame_sample.pose.translation(), s.pose.translation());  // the odometry stays as it was
  EXPECT_TRUE(a.frame_covariance.isApprox(r.covariance));
}

}  // namespace
