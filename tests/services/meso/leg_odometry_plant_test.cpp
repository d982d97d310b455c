// The leg-inertial odometry on the Simbody plant (issue #17: "odometry of a scripted straight
// walk on the plant within 5 % of ground truth"): the locomotion core walks straight ahead on flat
// ground, driven through the runner's device models as the locomotion service is; the odometry is
// fed the same simulated readings every 5 ms tick (quantised encoders, the foot board's FSR
// forces, the IMU's noisy orientation and gyro), never the ground truth, which only judges it.
//
// Evaluation seed 101 (the scenario seed: plant and sensor noise streams); the params are the
// defaults, chosen on seeds 1-3 (services/meso/README.md gives those figures with each choice
// undone). Measured, 15 s of the tuned walk (S_STIM 2), about 4.2 m:
//   seed 101 (evaluation): path 4.786 m vs 4.817 m (-0.63 %), net 4.171 m vs 4.200 m (-0.69 %),
//     final error 0.073 m (1.75 % of the distance), final yaw error -1.84 deg, mean twist x
//     0.274 m/s vs 0.280 m/s
//   seeds 1, 2, 3 (tuning): net -0.93 / -1.18 / -0.96 %, final 2.85 / 2.23 / 1.84 %
// The final error is mostly lateral, from the heading (the IMU's AHRS yaw error); without the
// rolling-contact model the distance reads about 10 % short.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "felis/localization/leg_odometry.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/runner.h"
#include "felis/sim/scenario.h"
#include "felis/sim/scripted_motion.h"
#include "felis/tools/scenario_walk.h"

using namespace felis;
using namespace felis::localization;

namespace {

const robot::RobotDescription& robot_description() {
  static const robot::RobotDescription r = robot::load_default_robot_description();
  return r;
}

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

struct Figures {
  double time = 0;            // s simulated
  double true_path = 0;       // m, horizontal path length of the ground truth (sampled every 0.1 s)
  double odom_path = 0;       // m, the same of the odometry
  double true_net = 0;        // m, horizontal start-to-end distance of the ground truth
  double odom_net = 0;        // m, the same of the odometry
  double final_error = 0;     // m, horizontal, odometry vs ground truth in the start frame
  double final_yaw_error = 0; // rad
  double max_error = 0;       // m, horizontal, over the run
  bool fell = false;
  std::uint64_t unsupported_ticks = 0;
  std::uint64_t rejected = 0;
  double mean_forward_velocity = 0;  // m/s, the twist's base x averaged over the run

  double path_error() const { return std::abs(odom_path - true_path) / true_path; }
  double net_error() const { return std::abs(odom_net - true_net) / true_net; }
  double final_error_ratio() const { return final_error / true_net; }
};

Figures walk(std::uint64_t seed, double seconds, const LegOdometryParams& params = {}) {
  const auto& robot = robot_description();
  const sim::Scenario scenario = sim::parse_scenario(
      "seed: " + std::to_string(seed) + "\nduration: " + std::to_string(seconds) +
          "\nworld: {kind: flat}\nstart: {x: 0, y: 0, yaw_deg: 0}\n",
      "leg_odometry_plant_test.yaml");
  sim::RunnerParams rp;
  rp.tof_rate = 0;
  rp.lrf = false;
  sim::Runner run(robot, scenario, rp);
  tools::ScenarioDriver driver(robot, {});
  const sim::WalkingProvision provision = scenario.walking_provision.value_or(sim::WalkingProvision{});
  std::vector<sim::JointCommand> commands = sim::posture_commands(robot);

  const LegOdometry odo = make_leg_odometry(robot, params);
  LegOdometryState st = make_leg_odometry_state(odo);
  std::vector<double> q(robot.joints().size()), qd(robot.joints().size());
  LegOdometryInputs in;
  in.joint_positions = q;
  in.joint_velocities = qd;

  const Eigen::Vector3d start = run.truth().base.position;
  const Eigen::Matrix3d start_heading =
      Eigen::AngleAxisd(yaw_of(run.truth().base.orientation), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double start_yaw = yaw_of(run.truth().base.orientation);
  const auto truth_in_start = [&] {
    return Eigen::Vector2d((start_heading.transpose() * (run.truth().base.position - start)).head<2>());
  };

  Figures f;
  Eigen::Vector2d last_truth = Eigen::Vector2d::Zero(), last_odom = Eigen::Vector2d::Zero();
  Eigen::Vector2d truth = Eigen::Vector2d::Zero(), odom = Eigen::Vector2d::Zero();
  double odom_yaw = 0;
  std::uint64_t ticks = 0;
  for (;;) {
    const sim::PeriodMeasurements& m = run.measurements();
    for (std::size_t j = 0; j < q.size(); ++j) {
      q[j] = m.joints[j].position;
      qd[j] = m.joints[j].velocity;
    }
    in.stamp = m.t;
    in.feet_valid = m.foot_valid;
    for (std::size_t l = 0; l < kOdometryLegs; ++l) {
      in.foot_force[l] = m.feet[l].normal_force;
      in.foot_touch[l] = m.feet[l].touch;
    }
    in.imu_valid = !m.imu.empty();
    if (in.imu_valid) {
      // The period's gyro samples averaged (two at 400 Hz), the latest orientation.
      in.imu_angular_velocity.setZero();
      for (const auto& s : m.imu) in.imu_angular_velocity += s.sample.angular_velocity;
      in.imu_angular_velocity /= static_cast<double>(m.imu.size());
      in.imu_orientation = m.imu.back().sample.orientation;
    }
    const OdometryEstimate& e = step_leg_odometry(odo, st, in);
    if (m.period > 0 && e.supporting_legs == 0) ++f.unsupported_ticks;
    f.rejected += static_cast<std::uint64_t>(e.rejected_legs);
    f.mean_forward_velocity += e.linear_velocity.x();
    ++ticks;
    truth = truth_in_start();
    odom = e.position.head<2>();
    odom_yaw = yaw_of(e.orientation);
    f.max_error = std::max(f.max_error, (odom - truth).norm());
    if (m.period % 20 == 0) {
      f.true_path += (truth - last_truth).norm();
      f.odom_path += (odom - last_odom).norm();
      last_truth = truth;
      last_odom = odom;
    }
    if (run.finished() || run.fallen()) break;
    driver.command(m, provision.speed_stimulus_at(run.time()), provision.direction, commands);
    run.set_commands(commands);
    run.step();
  }
  f.true_path += (truth - last_truth).norm();
  f.odom_path += (odom - last_odom).norm();
  f.time = run.time();
  f.mean_forward_velocity /= static_cast<double>(ticks);
  f.fell = run.fallen();
  f.true_net = truth.norm();
  f.odom_net = odom.norm();
  f.final_error = (odom - truth).norm();
  f.final_yaw_error = std::remainder(odom_yaw - (yaw_of(run.truth().base.orientation) - start_yaw), 2 * M_PI);
  return f;
}

void print(std::uint64_t seed, const Figures& f) {
  std::printf(
      "seed %llu: %.1f s, truth path %.3f m net %.3f m, odometry path %.3f m net %.3f m; path error %.2f %%, "
      "net error %.2f %%, final error %.3f m (%.2f %% of the distance), max error %.3f m, final yaw error %.2f deg, "
      "mean twist x %.3f m/s (truth net speed %.3f m/s), unsupported ticks %llu, rejected leg-ticks %llu%s\n",
      static_cast<unsigned long long>(seed), f.time, f.true_path, f.true_net, f.odom_path, f.odom_net,
      100 * f.path_error(), 100 * f.net_error(), f.final_error, 100 * f.final_error_ratio(), f.max_error,
      f.final_yaw_error * 180 / M_PI, f.mean_forward_velocity, f.true_net / f.time,
      static_cast<unsigned long long>(f.unsupported_ticks),
      static_cast<unsigned long long>(f.rejected), f.fell ? ", FELL" : "");
}

constexpr double kSeconds = 15.0;
constexpr std::uint64_t kEvaluationSeed = 101;

}  // namespace

TEST(LegOdometryPlant, StraightWalkOnFlatGroundWithinFivePercentOfGroundTruth) {
  const Figures f = walk(kEvaluationSeed, kSeconds);
  print(kEvaluationSeed, f);
  ASSERT_FALSE(f.fell);
  ASSERT_GT(f.true_net, 1.0) << "the walk should cover more than a metre in " << kSeconds << " s";
  // The issue asks for 5 %; the bounds sit near what seed 101 measures (0.6-0.7 %, 1.75 %).
  EXPECT_LT(f.path_error(), 0.015);
  EXPECT_LT(f.net_error(), 0.015);
  EXPECT_LT(f.final_error_ratio(), 0.03);
  // The twist (leg Jacobian times the servos' velocities) agrees with the distance over the time.
  EXPECT_NEAR(f.mean_forward_velocity, f.true_net / f.time, 0.1 * f.true_net / f.time);
}
