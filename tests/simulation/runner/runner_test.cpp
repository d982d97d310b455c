// The scenario runner: timing of the simulated devices per control period, scenario events
// reaching the plant at their time, sensor dropouts, the unfused ToF frames, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "felis/sim/runner.h"

using namespace felis;
using namespace felis::sim;

namespace {

Scenario make(const std::string& events, double duration = 0.6) {
  std::string yaml = "seed: 5\nduration: " + std::to_string(duration) + "\nworld:\n  kind: flat\n  boxes:\n"
                     "    - {box: {name: crate, size: [0.3, 0.3, 0.3]}, pose: {x: 1.0, y: 0}}\n";
  if (!events.empty()) yaml += "events:\n" + events;
  return parse_scenario(yaml, "runner_test.yaml");
}

const robot::RobotDescription& robot_description() {
  static const robot::RobotDescription r = robot::load_default_robot_description();
  return r;
}

TEST(Runner, ImuSamplesTwicePerPeriodAndEncodersOncePerPeriod) {
  Runner run(robot_description(), make(""));
  EXPECT_EQ(run.measurements().imu.size(), 1u);  // the power-on sample at t = 0
  run.step();
  const PeriodMeasurements& m = run.measurements();
  EXPECT_NEAR(m.t, 0.005, 1e-12);
  EXPECT_EQ(m.period, 1u);
  ASSERT_EQ(m.imu.size(), 2u);
  EXPECT_NEAR(m.imu[0].t, 0.0025, 1e-12);
  EXPECT_NEAR(m.imu[1].t, 0.005, 1e-12);
  EXPECT_EQ(m.joints.size(), robot_description().joints().size());
  EXPECT_EQ(m.feet.size(), 4u);
  // The robot starts a millimetre above the ground (free fall: no specific force); once it
  // stands, the IMU feels gravity within the noise.
  EXPECT_LT(m.imu[1].sample.linear_acceleration.norm(), 1.0);
  while (run.time() < 0.5) run.step();
  EXPECT_NEAR(run.measurements().imu[1].sample.linear_acceleration.norm(), 9.81, 0.5);
}

TEST(Runner, EncodersReportWholePulses) {
  Runner run(robot_description(), make(""));
  run.step();
  const double pulse = 2 * M_PI / 4096;
  for (const auto& j : run.measurements().joints) {
    const double pulses = j.position / pulse;
    EXPECT_NEAR(pulses, std::round(pulses), 1e-6);
  }
}

TEST(Runner, LrfScansArriveWhenTheir100msHavePassedStampedAtTheirStart) {
  Runner run(robot_description(), make(""));
  std::vector<std::uint64_t> periods;
  while (!run.finished()) {
    run.step();
    const auto& m = run.measurements();
    if (m.lrf[0]) {
      periods.push_back(m.period);
      EXPECT_NEAR(m.lrf[0]->t, m.t - 0.1, 1e-9);
      ASSERT_TRUE(m.lrf[1]);
      EXPECT_EQ(m.lrf[0]->ranges.size(), 683u);
    }
  }
  EXPECT_EQ(periods, (std::vector<std::uint64_t>{20, 40, 60, 80, 100, 120}));
}

TEST(Runner, ALegInjuryReachesThePlantAtItsEventTime) {
  Runner run(robot_description(), make("  - {at: 0.2, kind: leg_injured, leg: lh, mode: weak, factor: 0.4}\n"));
  const int knee = robot_description().leg("lh").knee;
  bool fired = false;
  while (!run.finished()) {
    const double before = run.time();
    run.step();
    const auto& m = run.measurements();
    if (!m.events.empty()) {
      EXPECT_FALSE(fired);
      fired = true;
      EXPECT_EQ(m.events[0].kind, "leg_injured");
      EXPECT_NEAR(before, 0.2, 1e-9);
    }
    const double scale = run.truth().joints[knee].limit_scale;
    if (run.time() <= 0.2 + 1e-9) {
      EXPECT_EQ(scale, 1.0) << run.time();
    } else {
      EXPECT_NEAR(scale, 0.4, 1e-12) << run.time();
    }
  }
  EXPECT_TRUE(fired);
}

// The fired obstacle event of a run of `yaml`'s scenario, with the robot's planar pose then.
struct Appearance {
  FiredEvent event;
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  // x, y, yaw
  Box box;
};
Appearance run_until_obstacle(const std::string& yaml) {
  Runner run(robot_description(), parse_scenario(yaml, "runner_test.yaml"));
  while (!run.finished()) {
    const sim::PlantState& st = run.truth();
    const Eigen::Matrix3d r = st.base.orientation.toRotationMatrix();
    const Eigen::Vector3d base(st.base.position.x(), st.base.position.y(), std::atan2(r(1, 0), r(0, 0)));
    run.step();
    for (const auto& e : run.measurements().events)
      if (e.kind == "obstacle_appears") return {e, base, run.world().boxes.back()};
  }
  ADD_FAILURE() << "no obstacle event";
  return {};
}

TEST(Runner, AnObstacleRelativeToTheRobotAppearsInItsHeadingFrameWhereItStandsAtTheEventTime) {
  const Appearance a = run_until_obstacle(
      "seed: 5\nduration: 0.6\nworld: {kind: flat}\nstart: {x: 0.5, y: -0.3, yaw_deg: 90}\nevents:\n"
      "  - {at: 0.3, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 0.8, y: 0.1}, relative_to: robot}\n");
  const double c = std::cos(a.base.z()), s = std::sin(a.base.z());
  const Eigen::Vector2d expected = a.base.head<2>() + Eigen::Vector2d(c * 0.8 - s * 0.1, s * 0.8 + c * 0.1);
  EXPECT_NEAR(a.box.pose.translation().x(), expected.x(), 1e-9);
  EXPECT_NEAR(a.box.pose.translation().y(), expected.y(), 1e-9);
  EXPECT_NEAR(expected.x(), 0.4, 0.02);  // the robot has stood, not walked
  EXPECT_NEAR(expected.y(), 0.5, 0.02);
  const Eigen::Vector3d axis = a.box.pose.linear().col(0);
  EXPECT_NEAR(std::atan2(axis.y(), axis.x()), a.base.z(), 1e-9);
  EXPECT_FALSE(a.event.warning);
  EXPECT_NE(a.event.text.find("appears at (" + std::to_string(a.box.pose.translation().x())), std::string::npos) << a.event.text;
}

TEST(Runner, AnObstacleAppearingInsideTheRobotIsAWarningNamingTheContactsItOverlaps) {
  const Appearance a = run_until_obstacle(
      "seed: 5\nduration: 0.6\nworld: {kind: flat}\nevents:\n"
      "  - {at: 0.3, kind: obstacle_appears, box: {name: slab, size: [0.6, 0.4, 0.04]}, pose: {x: 0, y: 0}}\n");
  EXPECT_TRUE(a.event.warning);
  std::string overlaps;
  for (const auto& [k, v] : a.event.fields)
    if (k == "overlaps") overlaps = v;
  EXPECT_NE(overlaps.find("lf_foot"), std::string::npos) << overlaps;  // every paw stands on its place
  EXPECT_NE(overlaps.find("rh_foot"), std::string::npos) << overlaps;
  EXPECT_NE(a.event.text.find("overlapping the robot's " + overlaps), std::string::npos) << a.event.text;
}

// #22 item 7: a box appearing through the torso (0.3 m tall, the belly 0.28 m up), on flat and on
// rough ground, rises under the body over its quarter second and lifts the robot onto it; the
// plant stays stable and the base no faster than the rise (0.3 m in 0.25 s: 1.2 m/s).
TEST(Runner, ABoxAppearingThroughTheBodyLiftsTheRobotAtBoundedSpeed) {
  for (const char* world : {"{kind: flat}", "{kind: rough, amplitude: 0.03, size: 4, flat_radius: 0}"}) {
    SCOPED_TRACE(world);
    Runner run(robot_description(),
               parse_scenario(std::string("seed: 5\nduration: 1.5\nworld: ") + world +
                                  "\nevents:\n  - {at: 0.5, kind: obstacle_appears, box: {name: block, size: [0.3, 0.3, 0.3]},"
                                  " pose: {x: 0, y: 0}, relative_to: robot}\n",
                              "runner_test.yaml"));
    double fastest = 0, highest = 0;
    bool warned = false;
    while (!run.finished()) {
      run.step();
      for (const auto& e : run.measurements().events) warned = warned || e.warning;
      highest = std::max(highest, run.truth().base.position.z());
      fastest = std::max(fastest, run.truth().base.linear_velocity.norm());
    }
    EXPECT_FALSE(run.diverged());
    EXPECT_TRUE(warned);
    EXPECT_LT(fastest, 1.5);
    // Lifted onto it, not pushed through or thrown: the belly bumpers (0.15 m under the base
    // origin) come to rest on its top.
    const Box& block = run.world().boxes.back();
    EXPECT_GT(highest, block.pose.translation().z() + block.size.z() / 2 + 0.10);
    EXPECT_LT(highest, block.pose.translation().z() + block.size.z() / 2 + 0.30);
  }
}

TEST(Runner, SensorDropoutsBlankTheirSensorOverTheirWindow) {
  Runner run(robot_description(), make("  - {at: 0.1, kind: sensor_dropout, sensor: imu, duration: 0.1}\n"
                                       "  - {at: 0.1, kind: sensor_dropout, sensor: tof, duration: 0.2}\n"
                                       "  - {at: 0.1, kind: sensor_dropout, sensor: lf_foot, duration: 0.2}\n"));
  auto frame = std::make_unique<ipc::PointCloudFrame>();
  while (!run.finished()) {
    run.step();
    const auto& m = run.measurements();
    const bool imu_out = m.t > 0.1 + 1e-9 && m.t < 0.2 - 1e-9;
    if (imu_out) {
      EXPECT_TRUE(m.imu.empty()) << m.t;
    }
    if (m.t > 0.25) {
      EXPECT_EQ(m.imu.size(), 2u) << m.t;
    }
    if (m.t >= 0.1 && m.t < 0.3) {
      EXPECT_EQ(run.render_tof(*frame, true), 0u) << m.t;
      EXPECT_EQ(m.feet[0].normal_force, 0.0);
      EXPECT_GT(m.feet[3].normal_force, 1.0);
    }
    if (m.t > 0.35) {
      EXPECT_EQ(run.render_tof(*frame, true), 0xFu) << m.t;
    }
  }
}

TEST(Runner, UnfusedToFRowsAreEachSensorsOwnFrame) {
  Runner run(robot_description(), make(""));
  run.step();
  auto in_sensor = std::make_unique<ipc::PointCloudFrame>();
  auto in_base = std::make_unique<ipc::PointCloudFrame>();
  ASSERT_EQ(run.render_tof(*in_sensor, true), 0xFu);
  ASSERT_EQ(run.render_tof(*in_base, false), 0xFu);
  EXPECT_STREQ(in_sensor->header.frame_id, "tof_optical");
  EXPECT_STREQ(in_base->header.frame_id, "base_link");
  const std::size_t per_sensor = 224 * 171;
  std::size_t compared = 0;
  for (int s = 0; s < 4; ++s) {
    const Eigen::Isometry3d to_base = run.tof_in_base(s);
    for (std::size_t i = s * per_sensor; i < (s + 1) * per_sensor; i += 97) {
      const auto& a = in_sensor->points[i];
      const auto& b = in_base->points[i];
      ASSERT_EQ(std::isnan(a.x), std::isnan(b.x));
      if (std::isnan(a.x)) continue;
      EXPECT_GT(a.x, 0.09f);  // in front of the sensor, along its optical axis
      const Eigen::Vector3d p = to_base * Eigen::Vector3d(a.x, a.y, a.z);
      EXPECT_NEAR((p - Eigen::Vector3d(b.x, b.y, b.z)).norm(), 0.0, 1e-4);
      ++compared;
    }
  }
  EXPECT_GT(compared, 500u);
}

TEST(Runner, SameScenarioAndCommandsGiveBitIdenticalMeasurements) {
  const Scenario sc = make("  - {at: 0.3, kind: leg_injured, leg: rf, mode: limp}\n", 0.5);
  Runner a(robot_description(), sc), b(robot_description(), sc);
  std::vector<JointCommand> cmd = a.commands();
  while (!a.finished()) {
    cmd[0].position = 0.1 * std::sin(10 * a.time());
    a.set_commands(cmd);
    b.set_commands(cmd);
    a.step();
    b.step();
    const auto& ma = a.measurements();
    const auto& mb = b.measurements();
    for (std::size_t j = 0; j < ma.joints.size(); ++j) ASSERT_EQ(ma.joints[j].position, mb.joints[j].position);
    for (std::size_t k = 0; k < ma.imu.size(); ++k)
      ASSERT_EQ(ma.imu[k].sample.linear_acceleration, mb.imu[k].sample.linear_acceleration);
    for (std::size_t l = 0; l < ma.feet.size(); ++l) ASSERT_EQ(ma.feet[l].normal_force, mb.feet[l].normal_force);
  }
  EXPECT_TRUE(b.finished());
  EXPECT_EQ(a.outcome().distance, b.outcome().distance);
}

TEST(Runner, RejectsAnImuRateThatDoesNotDivideThePeriod) {
  RunnerParams p;
  p.imu_rate = 300;
  EXPECT_THROW(Runner(robot_description(), make(""), p), std::invalid_argument);
}

}  // namespace
