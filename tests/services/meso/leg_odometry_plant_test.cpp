// The leg-inertial odometry on the Simbody plant (issue #17: "odometry of a scripted straight
// walk on the plant within 5 % of ground truth"; issue #19: the main job's slow turning walk on
// rough ground): the locomotion core walks, driven through the runner's device models as the
// locomotion service is; the odometry is fed the same simulated readings every 5 ms tick
// (quantised encoders, the foot board's FSR forces, the IMU's noisy orientation, gyro and
// accelerometer), never the ground truth, which only judges it.
//
// Seeds are scenario seeds (plant and sensor noise streams, the rough ground). The params are the
// defaults, chosen on seeds 1-3 (services/meso/README.md has every condition, tuning and
// evaluation seeds, before and after the slip test against the inertial prediction).
// 15 s of the tuned walk (S_STIM 2) on flat ground, about 4.2 m:
//   seed 101 (evaluation): path 4.801 m vs 4.817 m (-0.31 %), net 4.202 m vs 4.200 m (+0.04 %),
//     final error 0.066 m (1.57 % of the distance), final yaw error -1.84 deg, mean twist x
//     0.277 m/s vs 0.280 m/s (before the slip test: -0.63 %, -0.69 %, 1.75 %)
//   seeds 1, 2, 3 (tuning): net -0.02 / -0.12 / -0.20 %, final 2.65 / 1.95 / 1.82 %
// 60 s of the slow walk (S_STIM 1) on the main job's rough ground, turning at 0.2 sin(2 pi t / 40 s)
// rad/s with the antisymmetric turn: seed 401 (evaluation) walked 5.711 m vs 5.597 m (+2.0 %),
// final error 0.151 m (2.7 %), final yaw error -1.77 deg (before: -13.9 %, 8.8 %).
// The final error is mostly lateral, from the heading (the IMU's AHRS yaw error); without the
// rolling-contact model the distance reads about 10 % short.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "felis/localization/leg_odometry.h"
#include "felis/locomotion/controller.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/runner.h"
#include "felis/sim/scenario.h"
#include "felis/sim/scripted_motion.h"
#include "felis/tools/navigation_episode.h"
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

// The walk: the scenario's provision (S_STIM 2, straight) on flat ground by default.
struct Walk {
  double speed_stimulus = -1;   // S_STIM (Eq. 3.15), < 0: the scenario's provision
  double turn_amplitude = 0;    // rad/s, turning rate amplitude * sin(2 pi t / turn_period)
  double turn_period = 40;      // s
  bool rough = false;           // the main job's ground (simulation/scenarios/default.yaml)
  bool turn_antisymmetric = false;  // the locomotion core's turn (the stacks set it)
  double stand_seconds = 0;     // s standing in the posture before the walk (the stack's start)
};

struct Figures {
  double time = 0;            // s simulated
  double true_path = 0;       // m, horizontal path length of the ground truth (sampled every 0.1 s)
  double odom_path = 0;       // m, the same of the odometry
  double true_walked = 0;     // m, the truth's path sampled every 2 s (the gait's sway left out)
  double odom_walked = 0;     // m, the same of the odometry
  double true_net = 0;        // m, horizontal start-to-end distance of the ground truth
  double odom_net = 0;        // m, the same of the odometry
  double final_error = 0;     // m, horizontal, odometry vs ground truth in the start frame
  double final_yaw_error = 0; // rad
  double max_error = 0;       // m, horizontal, over the run
  bool fell = false;
  std::uint64_t unsupported_ticks = 0;
  std::uint64_t rejected = 0;
  std::uint64_t inertial_ticks = 0;  // carried by the accelerometer alone
  double mean_forward_velocity = 0;  // m/s, the twist's base x averaged over the run
  double still_time = 0;             // s the odometry saw the robot standing still

  double path_error() const { return std::abs(odom_path - true_path) / true_path; }
  double net_error() const { return std::abs(odom_net - true_net) / true_net; }
  double walked_error() const { return (odom_walked - true_walked) / true_walked; }  // signed
  double final_error_ratio() const { return final_error / true_net; }
  double final_error_per_walked() const { return final_error / true_walked; }
};

Figures walk(std::uint64_t seed, double seconds, const Walk& how = {}, const LegOdometryParams& params = {}) {
  const auto& robot = robot_description();
  const std::string world =
      how.rough ? "{kind: rough, amplitude: 0.03, size: 16, center_x: 5, wavelength: 1.2, flat_radius: 0.6}"
                : "{kind: flat}";
  const sim::Scenario scenario = sim::parse_scenario(
      "seed: " + std::to_string(seed) + "\nduration: " + std::to_string(seconds) + "\nworld: " + world +
          "\nstart: {x: 0, y: 0, yaw_deg: 0}\n",
      "leg_odometry_plant_test.yaml");
  sim::RunnerParams rp;
  rp.tof_rate = 0;
  rp.lrf = false;
  sim::Runner run(robot, scenario, rp);
  locomotion::LocomotionParams lp;
  lp.turn_antisymmetric = how.turn_antisymmetric;
  tools::ScenarioDriver driver(robot, lp);
  const sim::WalkingProvision provision = scenario.walking_provision.value_or(sim::WalkingProvision{});
  std::vector<sim::JointCommand> commands = sim::posture_commands(robot);

  const LegOdometry odo = make_leg_odometry(robot, params);
  LegOdometryState st = make_leg_odometry_state(odo);
  std::vector<double> q, qd;
  LegOdometryInputs in;

  const Eigen::Vector3d start = run.truth().base.position;
  const Eigen::Matrix3d start_heading =
      Eigen::AngleAxisd(yaw_of(run.truth().base.orientation), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double start_yaw = yaw_of(run.truth().base.orientation);
  const auto truth_in_start = [&] {
    return Eigen::Vector2d((start_heading.transpose() * (run.truth().base.position - start)).head<2>());
  };

  Figures f;
  Eigen::Vector2d last_truth = Eigen::Vector2d::Zero(), last_odom = Eigen::Vector2d::Zero();
  Eigen::Vector2d walked_truth = Eigen::Vector2d::Zero(), walked_odom = Eigen::Vector2d::Zero();
  Eigen::Vector2d truth = Eigen::Vector2d::Zero(), odom = Eigen::Vector2d::Zero();
  double odom_yaw = 0;
  std::uint64_t ticks = 0;
  for (;;) {
    const sim::PeriodMeasurements& m = run.measurements();
    tools::fill_leg_odometry_inputs(m, q, qd, in);
    const OdometryEstimate& e = step_leg_odometry(odo, st, in);
    if (m.period > 0 && e.supporting_legs == 0) ++f.unsupported_ticks;
    f.rejected += static_cast<std::uint64_t>(e.rejected_legs);
    f.inertial_ticks += e.inertial;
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
    if (m.period % 400 == 0) {
      f.true_walked += (truth - walked_truth).norm();
      f.odom_walked += (odom - walked_odom).norm();
      walked_truth = truth;
      walked_odom = odom;
    }
    if (run.finished() || run.fallen()) break;
    if (run.time() < how.stand_seconds) {
      run.set_commands(commands);
      run.step();
      continue;
    }
    const double speed = how.speed_stimulus < 0 ? provision.speed_stimulus_at(run.time()) : how.speed_stimulus;
    const double turning_rate = how.turn_amplitude * std::sin(2 * M_PI * run.time() / how.turn_period);
    driver.command(m, speed, provision.direction, commands, turning_rate);
    run.set_commands(commands);
    run.step();
  }
  f.true_path += (truth - last_truth).norm();
  f.odom_path += (odom - last_odom).norm();
  f.true_walked += (truth - walked_truth).norm();
  f.odom_walked += (odom - walked_odom).norm();
  f.time = run.time();
  f.mean_forward_velocity /= static_cast<double>(ticks);
  f.fell = run.fallen();
  f.still_time = st.still_time;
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
      "mean twist x %.3f m/s (truth net speed %.3f m/s); walked (2 s samples) truth %.3f m, odometry %.3f m "
      "(%+.2f %%), final error %.2f %% of it; unsupported ticks %llu (inertial %llu), rejected leg-ticks %llu; still %.2f s%s\n",
      static_cast<unsigned long long>(seed), f.time, f.true_path, f.true_net, f.odom_path, f.odom_net,
      100 * f.path_error(), 100 * f.net_error(), f.final_error, 100 * f.final_error_ratio(), f.max_error,
      f.final_yaw_error * 180 / M_PI, f.mean_forward_velocity, f.true_net / f.time, f.true_walked, f.odom_walked,
      100 * f.walked_error(), 100 * f.final_error_per_walked(), static_cast<unsigned long long>(f.unsupported_ticks),
      static_cast<unsigned long long>(f.inertial_ticks), static_cast<unsigned long long>(f.rejected), f.still_time,
      f.fell ? ", FELL" : "");
}

// The main job's walk: S_STIM 1 on its rough ground, the antisymmetric turn at up to 0.2 rad/s.
Walk main_job_walk() {
  Walk how;
  how.speed_stimulus = 1;
  how.turn_amplitude = 0.2;
  how.turn_period = 40;
  how.rough = true;
  how.turn_antisymmetric = true;
  return how;
}

constexpr double kSeconds = 15.0;
constexpr std::uint64_t kEvaluationSeed = 101;
constexpr std::uint64_t kSlowWalkEvaluationSeed = 401;

}  // namespace

TEST(LegOdometryPlant, StraightWalkOnFlatGroundWithinFivePercentOfGroundTruth) {
  const Figures f = walk(kEvaluationSeed, kSeconds);
  print(kEvaluationSeed, f);
  ASSERT_FALSE(f.fell);
  ASSERT_GT(f.true_net, 1.0) << "the walk should cover more than a metre in " << kSeconds << " s";
  // The issue asks for 5 %; the bounds sit near what seed 101 measures (0.3 %, 0.04 %, 1.6 %).
  EXPECT_LT(f.path_error(), 0.01);
  EXPECT_LT(f.net_error(), 0.01);
  EXPECT_LT(f.final_error_ratio(), 0.025);
  // The twist (leg Jacobian times the servos' velocities) agrees with the distance over the time.
  EXPECT_NEAR(f.mean_forward_velocity, f.true_net / f.time, 0.1 * f.true_net / f.time);
}

// The main job's case (issue #17/#19): the slow walk (S_STIM 1) on the default scenario's rough
// ground, steered by the antisymmetric turn at up to 0.2 rad/s both ways, a minute long. Its fore
// feet drag through their swing under load; before the slip test against the inertial prediction
// the odometry read this walk 10-16 % short (seed 401: -13.9 %, final error 8.8 %).
TEST(LegOdometryPlant, SlowTurningWalkOnRoughGroundWithinThreePercentOfGroundTruth) {
  const Figures f = walk(kSlowWalkEvaluationSeed, 60, main_job_walk());
  print(kSlowWalkEvaluationSeed, f);
  ASSERT_FALSE(f.fell);
  ASSERT_GT(f.true_walked, 5.0) << "S_STIM 1 walks about 0.1 m/s";
  // Measured on seed 401: walked +2.0 %, final error 2.7 % of the distance walked, yaw -1.8 deg.
  EXPECT_LT(std::abs(f.walked_error()), 0.03);
  EXPECT_LT(f.final_error_per_walked(), 0.035);
  EXPECT_LT(std::abs(f.final_yaw_error), 3 * M_PI / 180);
}

// The stack's start (issue #19): the behaviour stands for 2 s before the first step, the odometry
// learns the gyro's bias meanwhile (1.77 s still: the first 0.23 s the plant settles) and then
// follows the corrected gyro rather than the AHRS's wandering heading. The same minute of rough
// ground as above. Seeds 402-404 chose the 2 s; judged on 405-407, final yaw error -0.10 / -0.07 /
// 1.04 deg, final error 0.065 / 0.070 / 0.071 m (1.2-1.3 % of 5.4 m walked); with the AHRS
// heading instead (gyro_calibration_time infinite) 0.15 / -0.23 / -2.16 deg, 0.091 / 0.103 /
// 0.098 m.
TEST(LegOdometryPlant, AStandingStartCalibratesTheGyroAndTheHeadingHoldsWithinADegreeAndAHalfOverAMinute) {
  Walk how = main_job_walk();
  how.stand_seconds = 2.0;
  for (const std::uint64_t seed : {405u, 406u, 407u}) {
    const Figures f = walk(seed, 62, how);
    print(seed, f);
    ASSERT_FALSE(f.fell);
    EXPECT_GT(f.still_time, 1.5) << "seed " << seed;
    EXPECT_LT(std::abs(f.final_yaw_error), 1.5 * M_PI / 180) << "seed " << seed;
    EXPECT_LT(f.final_error_per_walked(), 0.02) << "seed " << seed;
  }
}
