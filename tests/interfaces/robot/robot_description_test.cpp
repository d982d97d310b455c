// The cat's description (interfaces/robot/felis_cat.yaml) against Th. App. A.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include <Eigen/Eigenvalues>

#include "felis/robot/kinematics.h"
#include "felis/robot/robot_description.h"

namespace felis::robot {
namespace {

const RobotDescription& cat() {
  static const RobotDescription d = load_default_robot_description();
  return d;
}

TEST(RobotDescription, LoadsTheCatWithItsJointsLinksAndLegs) {
  const RobotDescription& d = cat();
  EXPECT_EQ(d.name(), "felis_cat");
  EXPECT_EQ(d.base_link(), "torso");
  EXPECT_EQ(d.joints().size(), 23u);  // 16 leg joints, 4 claws, neck, 2 LRF tilt (Th. A.3)
  EXPECT_EQ(d.links().size(), 24u);
  ASSERT_EQ(d.legs().size(), 4u);
  EXPECT_EQ(d.legs()[0].name, "lf");
  EXPECT_EQ(d.legs()[3].name, "rh");
  EXPECT_EQ(d.tof_sensors().size(), 4u);
  EXPECT_EQ(d.lrf_sensors().size(), 2u);
  EXPECT_EQ(d.foot_sensors().size(), 4u);
}

TEST(RobotDescription, TorsoIsTheBoxOfAppendixA1) {
  const Link& torso = cat().links()[0];
  ASSERT_TRUE(torso.box.has_value());
  EXPECT_DOUBLE_EQ(torso.box->x(), 0.60);
  EXPECT_DOUBLE_EQ(torso.box->y(), 0.25);
  EXPECT_DOUBLE_EQ(torso.box->z(), 0.30);
}

TEST(RobotDescription, MassesSumToAboutSixKilograms) {
  EXPECT_NEAR(cat().total_mass(), 6.0, 0.15);
  for (const Link& l : cat().links()) {
    EXPECT_GT(l.inertial.mass, 0) << l.name;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(l.inertial.inertia);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0) << l.name;
  }
}

TEST(RobotDescription, EveryJointHasAServoAndTheCountsMatchAppendixA3) {
  std::map<std::string, int> count;
  for (std::size_t j = 0; j < cat().joints().size(); ++j) {
    const ServoModel& s = cat().servo_of(static_cast<int>(j));
    EXPECT_GT(s.stall_torque, 0);
    ++count[s.name];
  }
  EXPECT_EQ(count["MX-106"], 12);
  EXPECT_EQ(count["MX-64"], 4);
  EXPECT_EQ(count["MX-28"], 7);
  for (const Leg& l : cat().legs()) {
    EXPECT_EQ(cat().joints()[l.hip_y].servo, "MX-106");
    EXPECT_EQ(cat().joints()[l.hip_x].servo, "MX-106");
    EXPECT_EQ(cat().joints()[l.knee].servo, "MX-106");
    EXPECT_EQ(cat().joints()[l.hip_z].servo, "MX-64");
    EXPECT_EQ(cat().joints()[l.claw].servo, "MX-28");
  }
}

TEST(RobotDescription, ServoFiguresAreTheEmanualOnesAt12V) {
  auto model = [](const char* n) {
    for (const ServoModel& s : cat().servo_models()) {
      if (s.name == n) return s;
    }
    return ServoModel{};
  };
  const double rpm = 2 * M_PI / 60;
  EXPECT_DOUBLE_EQ(model("MX-106").stall_torque, 8.4);
  EXPECT_NEAR(model("MX-106").no_load_speed, 45 * rpm, 1e-3);
  EXPECT_DOUBLE_EQ(model("MX-64").stall_torque, 6.0);
  EXPECT_NEAR(model("MX-64").no_load_speed, 63 * rpm, 1e-3);
  EXPECT_DOUBLE_EQ(model("MX-28").stall_torque, 2.5);
  EXPECT_NEAR(model("MX-28").no_load_speed, 55 * rpm, 1e-3);
}

TEST(RobotDescription, DynamixelIdsAreUniqueAndDirectionsAreSigns) {
  std::set<int> ids;
  for (const Joint& j : cat().joints()) {
    EXPECT_TRUE(ids.insert(j.dynamixel.id).second) << j.name;
    EXPECT_TRUE(j.dynamixel.direction == 1 || j.dynamixel.direction == -1) << j.name;
  }
  EXPECT_EQ(ids.size(), 23u);
}

TEST(RobotDescription, LookupsByNameFindJointsAndNameWhatIsMissing) {
  const RobotDescription& d = cat();
  const int knee = d.joint_index("rh_knee");
  EXPECT_EQ(d.joints()[knee].name, "rh_knee");
  EXPECT_EQ(d.leg("rh").knee, knee);
  EXPECT_FALSE(d.find_joint("rh_elbow").has_value());
  try {
    d.joint_index("rh_elbow");
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("rh_elbow"), std::string::npos);
  }
  EXPECT_THROW(d.leg("xx"), std::out_of_range);
  EXPECT_THROW(d.posture("dance"), std::out_of_range);
}

// Standard DH of Th. Table A.1: T_i = Rz(theta0_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
Eigen::Isometry3d dh(double theta, double d, double a, double alpha) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0, 0, d));
  t.translate(Eigen::Vector3d(a, 0, 0));
  t.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  return t;
}

Eigen::Vector3d dh_foot(const Eigen::Vector4d& q) {
  const double h = M_PI / 2;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(-h, Eigen::Vector3d::UnitX()));  // DH base: z0 = torso y
  t = t * dh(h + q[0], 0.035, 0.020, h) * dh(-h + q[1], 0, 0, -h) *
      dh(-h + q[2], 0.145, 0.025, -h) * dh(-h + q[3], 0, 0.172, 0);
  return t.translation();
}

TEST(RobotDescription, LegChainsReproduceTheDhTableOfAppendixA1) {
  const RobotDescription& d = cat();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Isometry3d> poses;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector4d q(u(rng), u(rng), u(rng), u(rng));
    std::vector<double> angles(d.joints().size(), 0.0);
    for (const Leg& l : d.legs()) {
      angles[l.hip_y] = q[0];
      angles[l.hip_x] = q[1];
      angles[l.hip_z] = q[2];
      angles[l.knee] = q[3];
    }
    link_poses(d, angles, poses);
    for (const Leg& l : d.legs()) {
      const Joint& hip = d.joints()[l.hip_y];
      const Eigen::Vector3d foot = poses[d.contacts()[l.foot].link_index] * d.contacts()[l.foot].center;
      Eigen::Vector3d expected = dh_foot(q);
      if (!l.left) expected.y() = -expected.y();  // right legs are mirror images
      EXPECT_LT((foot - hip.origin.translation() - expected).norm(), 1e-12)
          << l.name << " trial " << trial;
    }
  }
}

TEST(RobotDescription, StandPostureHasTheFeetUnderTheHips) {
  const RobotDescription& d = cat();
  const Posture& stand = d.posture("stand");
  for (const Leg& l : d.legs()) {
    const Eigen::Vector3d hip = d.joints()[l.hip_y].origin.translation();
    const Eigen::Vector3d foot = contact_position(d, stand.positions, l.foot);
    EXPECT_NEAR(foot.x(), hip.x(), 0.03) << l.name;
    EXPECT_LT(foot.z(), hip.z() - 0.25) << l.name;
    EXPECT_NEAR(std::abs(foot.y()), 0.12, 0.01) << l.name;
  }
}

// Azimuth and elevation, in the ToF array frame, of the four corners and edge midpoints of each
// sensor's frustum: the composite must span 165 x 62 deg (Th. A.2.1).
TEST(RobotDescription, QuadTofHeadSpansTheCompositeFieldOfView) {
  const RobotDescription& d = cat();
  double az_min = 1e9, az_max = -1e9, el_min = 1e9, el_max = -1e9;
  const auto [head, array_in_head] = d.resolve_frame("tof_array");
  for (const TofSensor& t : d.tof_sensors()) {
    const auto [link, sensor_in_link] = d.resolve_frame(t.parent);
    EXPECT_EQ(link, head);
    const Eigen::Isometry3d sensor = array_in_head.inverse() * sensor_in_link * t.pose;
    const double tw = std::tan(t.fov_width / 2), th = std::tan(t.fov_height / 2);
    for (double sy : {-1.0, 0.0, 1.0}) {
      for (double sz : {-1.0, 0.0, 1.0}) {
        const Eigen::Vector3d ray = sensor.linear() * Eigen::Vector3d(1, sy * tw, sz * th);
        const double az = std::atan2(ray.y(), ray.x());
        const double el = std::atan2(ray.z(), std::hypot(ray.x(), ray.y()));
        az_min = std::min(az_min, az);
        az_max = std::max(az_max, az);
        el_min = std::min(el_min, el);
        el_max = std::max(el_max, el);
      }
    }
  }
  const double deg = M_PI / 180;
  EXPECT_NEAR((az_max - az_min) / deg, 165, 1.0);
  EXPECT_NEAR((el_max - el_min) / deg, 62, 1.0);
  EXPECT_EQ(d.tof_sensors()[0].width, 224);
  EXPECT_EQ(d.tof_sensors()[0].height, 171);
}

TEST(RobotDescription, LrfTiltAxesAreMirroredForACounterRotatingSweep) {
  const RobotDescription& d = cat();
  const Joint& l = d.joint("lrf_left_tilt");
  const Joint& r = d.joint("lrf_right_tilt");
  EXPECT_EQ(l.servo, "MX-28");
  EXPECT_EQ(r.servo, "MX-28");
  EXPECT_DOUBLE_EQ(l.axis.x(), -r.axis.x());
  ASSERT_EQ(d.lrf_sensors().size(), 2u);
  EXPECT_NEAR(d.lrf_sensors()[0].fov, 240 * M_PI / 180, 1e-3);
  EXPECT_DOUBLE_EQ(d.lrf_sensors()[0].scan_period, 0.1);
}

TEST(RobotDescription, EveryLegHasAFootWithAForceSensorAndAHook) {
  const RobotDescription& d = cat();
  for (const Leg& l : d.legs()) {
    EXPECT_EQ(d.contacts()[l.foot].role, ContactRole::kFoot);
    EXPECT_EQ(d.foot_sensors()[l.foot_sensor].contact_index, l.foot);
    EXPECT_EQ(d.contacts()[d.contact_index(l.name + "_hook")].role, ContactRole::kHook);
  }
}

}  // namespace
}  // namespace felis::robot
