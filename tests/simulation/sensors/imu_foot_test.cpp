// IMU noise and bias model, foot force/touch model: statistics, hysteresis, determinism.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "felis/sim/foot_sensor.h"
#include "felis/sim/imu_noise.h"

namespace felis::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1.0 / 400;  // NG-IMU rate

ImuSample at_rest() {
  ImuSample s;
  s.linear_acceleration = {0, 0, 9.81};
  return s;
}

TEST(ImuNoise, WhiteNoiseHasTheDensityOverSqrtDt) {
  ImuNoiseParams p;
  p.gyro_bias_initial = p.gyro_bias_random_walk = 0;
  p.accel_bias_initial = p.accel_bias_random_walk = 0;
  p.seed = 3;
  ImuNoiseState st = make_imu_noise_state(p);
  const int n = 40000;
  double g2 = 0, a2 = 0, gm = 0;
  for (int k = 0; k < n; ++k) {
    const ImuSample m = apply_imu_noise(p, st, kDt, at_rest());
    g2 += m.angular_velocity.squaredNorm() / 3;
    gm += m.angular_velocity.x();
    a2 += (m.linear_acceleration - Eigen::Vector3d(0, 0, 9.81)).squaredNorm() / 3;
  }
  EXPECT_NEAR(std::sqrt(g2 / n), p.gyro_noise_density / std::sqrt(kDt), 0.02 * p.gyro_noise_density / std::sqrt(kDt));
  EXPECT_NEAR(std::sqrt(a2 / n), p.accel_noise_density / std::sqrt(kDt), 0.02 * p.accel_noise_density / std::sqrt(kDt));
  EXPECT_NEAR(gm / n, 0.0, 4 * p.gyro_noise_density / std::sqrt(kDt) / std::sqrt(n));
}

TEST(ImuNoise, BiasesStartFromTheTurnOnSpreadAndRandomWalk) {
  ImuNoiseParams p;
  const int devices = 400;
  const double T = 20.0;  // s
  double b0 = 0, drift = 0;
  for (int d = 0; d < devices; ++d) {
    p.seed = static_cast<std::uint64_t>(d);
    ImuNoiseState st = make_imu_noise_state(p);
    const Eigen::Vector3d start = st.gyro_bias;
    b0 += start.squaredNorm() / 3;
    for (int k = 0; k < static_cast<int>(T / kDt); ++k) apply_imu_noise(p, st, kDt, at_rest());
    drift += (st.gyro_bias - start).squaredNorm() / 3;
  }
  EXPECT_NEAR(std::sqrt(b0 / devices), p.gyro_bias_initial, 0.06 * p.gyro_bias_initial);
  // Var(b(T) - b(0)) = rw^2 T.
  const double expected = p.gyro_bias_random_walk * std::sqrt(T);
  EXPECT_NEAR(std::sqrt(drift / devices), expected, 0.06 * expected);
}

TEST(ImuNoise, OrientationErrorMatchesTableA2) {
  ImuNoiseParams p;
  double tilt2 = 0, yaw2 = 0;
  int n = 0;
  for (int d = 0; d < 300; ++d) {
    p.seed = 1000 + static_cast<std::uint64_t>(d);
    ImuNoiseState st = make_imu_noise_state(p);
    for (int k = 0; k < 4000; ++k) {  // 10 s
      const ImuSample m = apply_imu_noise(p, st, kDt, at_rest());
      if (k % 1000 != 0) continue;
      const Eigen::Vector3d e = Eigen::AngleAxisd(m.orientation).angle() * Eigen::AngleAxisd(m.orientation).axis();
      tilt2 += 0.5 * (e.x() * e.x() + e.y() * e.y());
      yaw2 += e.z() * e.z();
      ++n;
    }
  }
  const double tilt = std::sqrt(tilt2 / n) * 180 / kPi, yaw = std::sqrt(yaw2 / n) * 180 / kPi;
  EXPECT_NEAR(tilt, 0.5, 0.05);
  EXPECT_NEAR(yaw, 1.5, 0.15);
  EXPECT_LT(tilt, 1.0);  // Table A.2: < 1 deg RMS pitch/roll
  EXPECT_LT(yaw, 2.0);   // < 2 deg RMS heading
}

TEST(ImuNoise, DeterministicReplayableAndSaturating) {
  ImuNoiseParams p;
  p.seed = 8;
  ImuNoiseState a = make_imu_noise_state(p), b = make_imu_noise_state(p);
  ImuSample truth = at_rest();
  truth.angular_velocity = {0.3, -0.2, 100.0};
  for (int k = 0; k < 10; ++k) apply_imu_noise(p, a, kDt, truth);
  const ImuNoiseState saved = a;  // a state copy replays the same future
  ImuNoiseState replay = saved;
  for (int k = 0; k < 10; ++k) apply_imu_noise(p, b, kDt, truth);
  for (int k = 0; k < 5; ++k) {
    const ImuSample x = apply_imu_noise(p, a, kDt, truth), y = apply_imu_noise(p, b, kDt, truth),
                    z = apply_imu_noise(p, replay, kDt, truth);
    EXPECT_EQ(x.angular_velocity, y.angular_velocity);
    EXPECT_EQ(x.linear_acceleration, z.linear_acceleration);
    EXPECT_EQ(x.orientation.coeffs(), z.orientation.coeffs());
    EXPECT_DOUBLE_EQ(x.angular_velocity.z(), p.gyro_range);  // 100 rad/s saturates
  }
  EXPECT_THROW(apply_imu_noise(p, a, 0.0, truth), std::invalid_argument);
  p.accel_range = -1;
  EXPECT_THROW(make_imu_noise_state(p), std::invalid_argument);
  const ImuVariances v = imu_variances(ImuNoiseParams{}, kDt);
  EXPECT_GT(v.angular_velocity, 0);
  EXPECT_NEAR(v.orientation.z(), std::pow(1.5 * kPi / 180, 2), 1e-12);
}

TEST(FootSensor, TouchSwitchHasHysteresis) {
  FootSensorParams p;
  FootSensorState st = make_foot_sensor_state(p, 0);
  std::vector<bool> touch;
  for (double f : {0.0, 1.0, 1.49, 1.5, 1.2, 0.81, 0.79, 1.2, 2.0}) {
    touch.push_back(read_foot_sensor(p, st, {5.0, f}).touch);
  }
  EXPECT_EQ(touch, (std::vector<bool>{false, false, false, true, true, true, false, false, true}));
}

TEST(FootSensor, ForceNoiseClampAndQuantisation) {
  FootSensorParams p;
  p.seed = 4;
  FootSensorState st = make_foot_sensor_state(p, 2);
  const double lsb = 100.0 / 1023;
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double f = read_foot_sensor(p, st, {20.0, 0.0}).normal_force;
    EXPECT_NEAR(std::remainder(f, lsb), 0.0, 1e-9);
    sum += f - 20.0;
    sq += (f - 20.0) * (f - 20.0);
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sq / n), std::sqrt(0.04 + lsb * lsb / 12), 0.01);
  EXPECT_EQ(read_foot_sensor(p, st, {0.0, 0.0}).normal_force >= 0.0, true);
  EXPECT_DOUBLE_EQ(read_foot_sensor(p, st, {500.0, 0.0}).normal_force, 100.0);
  // Feet have independent streams; the same foot and seed repeat.
  FootSensorState a = make_foot_sensor_state(p, 0), b = make_foot_sensor_state(p, 1), c = make_foot_sensor_state(p, 0);
  const double fa = read_foot_sensor(p, a, {10, 0}).normal_force, fb = read_foot_sensor(p, b, {10, 0}).normal_force,
               fc = read_foot_sensor(p, c, {10, 0}).normal_force;
  EXPECT_EQ(fa, fc);
  EXPECT_NE(fa, fb);
  p.touch_off = 2.0;  // above touch_on
  EXPECT_THROW(make_foot_sensor_state(p, 0), std::invalid_argument);
  EXPECT_THROW(read_foot_sensor(FootSensorParams{}, a, {std::nan(""), 0}), std::invalid_argument);
}

}  // namespace
}  // namespace felis::sim
