// The plant's model against Simbody and the robot description: two implementations, one answer.
#include <gtest/gtest.h>

#include <limits>

#include "felis/robot/kinematics.h"
#include "plant_test_support.h"

namespace felis::sim {
namespace {

using testing::cat;

Plant trotted(const PlantParams& params, double seconds) {
  Plant plant = Plant::create(cat(), flat_world(), params);
  const TrotParams trot;
  testing::run(plant, seconds, 0.005,
               [&](Plant& p, std::vector<JointCommand>& c) { trot_targets(cat(), trot, p.time(), c); },
               nullptr);
  return plant;
}

TEST(PlantModel, HasOneSpeedPerJointPlusTheFreeTorso) {
  const Plant plant = Plant::create(cat(), flat_world());
  EXPECT_EQ(plant.dof(), 6 + static_cast<int>(cat().joints().size()));
  EXPECT_EQ(plant.state().joints.size(), cat().joints().size());
  EXPECT_EQ(plant.state().feet.size(), 4u);
  EXPECT_EQ(plant.state().contacts.size(), cat().contacts().size());
}

TEST(PlantModel, MassMatrixIsSimbodysPlusTheRotorInertias) {
  const Plant plant = trotted(PlantParams{}, 1.5);  // a general configuration, mid-stride
  const Eigen::MatrixXd m = plant.mass_matrix();
  const Eigen::MatrixXd ms = plant.simbody_mass_matrix();
  Eigen::MatrixXd diff = m - ms;
  double rotor_sum = 0;
  for (std::size_t j = 0; j < cat().joints().size(); ++j) {
    rotor_sum += cat().servo_of(static_cast<int>(j)).rotor_inertia;
  }
  EXPECT_NEAR(diff.diagonal().sum(), rotor_sum, 1e-12);
  EXPECT_NEAR(diff.diagonal().head<6>().cwiseAbs().maxCoeff(), 0.0, 1e-12);
  diff.diagonal().setZero();
  EXPECT_LT(diff.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PlantModel, ForwardDynamicsMatchesSimbodysArticulatedBodyMethod) {
  const Plant walking = trotted(PlantParams{}, 1.0);  // mid-stride, feet in contact
  PlantParams p;
  p.rotor_inertia = false;  // Simbody has no rotor inertia: compare like with like
  Plant plant = Plant::create(cat(), flat_world(), p);
  plant.restore(walking.snapshot());
  EXPECT_LT(plant.forward_dynamics_discrepancy(), 1e-8);
}

TEST(PlantModel, InverseDynamicsMatchesSimbodys) {
  const Plant walking = trotted(PlantParams{}, 1.3);  // moving, feet in contact
  EXPECT_LT(walking.inverse_dynamics_discrepancy(), 1e-9);
}

TEST(PlantModel, SimbodyKinematicsEqualTheDescriptionsForwardKinematics) {
  const Plant plant = trotted(PlantParams{}, 1.2);
  const PlantState& s = plant.state();
  std::vector<double> q;
  for (const JointState& j : s.joints) q.push_back(j.position);
  std::vector<Eigen::Isometry3d> poses;
  robot::link_poses(cat(), q, poses);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = s.base.orientation.toRotationMatrix();
  base.translation() = s.base.position;
  for (std::size_t i = 0; i < cat().contacts().size(); ++i) {
    const robot::ContactSphere& c = cat().contacts()[i];
    const Eigen::Vector3d expected = base * (poses[c.link_index] * c.center);
    EXPECT_LT((s.contacts[i].center - expected).norm(), 1e-12) << c.name;
  }
}

TEST(PlantModel, StartsInThePostureWithTheLowestSphereJustClearOfTheGround) {
  PlantParams p;
  p.base_xy = Eigen::Vector2d(1.0, -0.5);
  p.base_yaw = 0.7;
  const Plant plant = Plant::create(cat(), flat_world(), p);
  const PlantState& s = plant.state();
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.contacts.size(); ++i) {
    lowest = std::min(lowest, s.contacts[i].center.z() - cat().contacts()[i].radius);
    EXPECT_FALSE(s.contacts[i].in_contact);
  }
  EXPECT_NEAR(lowest, p.base_clearance, 1e-9);
  EXPECT_NEAR(s.base.position.x(), 1.0, 1e-12);
  EXPECT_NEAR(s.base.position.y(), -0.5, 1e-12);
  const Eigen::Vector3d fwd = s.base.orientation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(fwd.y(), fwd.x()), 0.7, 1e-12);
  const auto& stand = cat().posture("stand").positions;
  for (std::size_t j = 0; j < stand.size(); ++j) {
    EXPECT_DOUBLE_EQ(s.joints[j].position, stand[j]);
  }
}

TEST(PlantModel, CommandsAreCheckedAtTheBoundary) {
  Plant plant = Plant::create(cat(), flat_world());
  std::vector<JointCommand> c = plant.commands();
  const std::vector<JointCommand> before = plant.commands();
  c.pop_back();
  EXPECT_EQ(plant.set_commands(c).status, CommandStatus::kWrongSize);
  c = before;
  const int knee = cat().joint_index("rh_knee");
  c[knee].position = std::numeric_limits<double>::quiet_NaN();
  const CommandResult r = plant.set_commands(c);
  EXPECT_EQ(r.status, CommandStatus::kNotFinite);
  EXPECT_EQ(r.rejected_joint, knee);
  EXPECT_EQ(plant.commands()[knee].position, before[knee].position);  // nothing applied
  c[knee].position = 10.0;  // beyond the limit: clamped like the servo's own limits do
  EXPECT_TRUE(plant.set_commands(c).ok());
  EXPECT_DOUBLE_EQ(plant.commands()[knee].position, cat().joints()[knee].limits.upper);
}

TEST(PlantModel, CreateRejectsBadParametersAndWorlds) {
  PlantParams p;
  p.step = 0;
  EXPECT_THROW(Plant::create(cat(), flat_world(), p), std::invalid_argument);
  p = PlantParams{};
  p.posture = "handstand";
  EXPECT_THROW(Plant::create(cat(), flat_world(), p), std::out_of_range);
  World w = flat_world();
  w.ground.kind = Ground::Kind::kHeightField;
  w.ground.field.nx = 3;
  w.ground.field.ny = 3;  // but no samples
  EXPECT_THROW(Plant::create(cat(), w), std::invalid_argument);
}

TEST(PlantModel, IntegratorsParseByName) {
  Integrator i{};
  for (const char* name : {"euler", "heun", "rk4", "dopri45"}) {
    ASSERT_TRUE(parse_integrator(name, &i)) << name;
    EXPECT_STREQ(to_string(i), name);
  }
  EXPECT_FALSE(parse_integrator("verlet", &i));
}

}  // namespace
}  // namespace felis::sim
