// Noise of the simulated NG-IMU (Th. App. A.2, Table A.2; 400 Hz): applied to the plant's
// noise-free signals. A pure step: params (immutable) + state (biases, AHRS error, random
// stream; copyable, so it can be logged, reset and replayed) + inputs -> outputs.
//
//   ImuNoiseState st = make_imu_noise_state(params);         // turn-on biases from the seed
//   ImuSample measured = apply_imu_noise(params, st, 1.0 / 400, truth);
//
// Model, per axis (discrete, sample period dt; the continuous-time densities of Kalibr/IEEE 952):
//   gyro  = w_true + b_g + n_g,  n_g ~ N(0, gyro_noise_density^2 / dt),
//           b_g(k+1) = b_g(k) + N(0, gyro_bias_random_walk^2 dt),  b_g(0) ~ N(0, gyro_bias_initial^2)
//   accel = f_true + b_a + n_a,  likewise with the accel_* parameters,
// each saturated at the sensor's range. The orientation output (the NG-IMU's on-board AHRS) is
// the true orientation turned by a small error rotation about the world (gravity-aligned) axes
// whose roll/pitch/yaw components are first-order Gauss-Markov processes with RMS
// orientation_tilt_rms (roll, pitch; Table A.2: < 1 deg RMS) and orientation_heading_rms (yaw;
// < 2 deg RMS) and correlation time orientation_correlation_time.
//
// Default densities are those of a typical MEMS IMU of the NG-IMU's class (its datasheet gives
// no densities); set them from an Allan-variance fit of the real device.
// C++17-clean.
#pragma once

#include <cstdint>

#include <Eigen/Geometry>

#include "felis/sim/random.h"

namespace felis::sim {

struct ImuNoiseParams {
  double gyro_noise_density = 2.0e-4;      // rad/s/sqrt(Hz) (~0.011 deg/s/sqrt(Hz))
  double gyro_bias_random_walk = 2.0e-5;   // rad/s^2/sqrt(Hz)
  double gyro_bias_initial = 5.0e-3;       // rad/s, sigma of the turn-on bias
  double gyro_range = 34.9;                // rad/s (+-2000 deg/s)
  double accel_noise_density = 2.0e-3;     // m/s^2/sqrt(Hz) (~200 ug/sqrt(Hz))
  double accel_bias_random_walk = 3.0e-4;  // m/s^3/sqrt(Hz)
  double accel_bias_initial = 0.05;        // m/s^2, sigma of the turn-on bias
  double accel_range = 156.9;              // m/s^2 (+-16 g)
  double orientation_tilt_rms = 0.5 * 3.14159265358979323846 / 180;     // rad (roll, pitch)
  double orientation_heading_rms = 1.5 * 3.14159265358979323846 / 180;  // rad (yaw)
  double orientation_correlation_time = 10.0;                           // s
  std::uint64_t seed = 0;
};

struct ImuSample {
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // rad/s, imu_link
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  // m/s^2, specific force, imu_link
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // imu_link in a gravity-aligned frame
};

struct ImuNoiseState {
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();          // rad/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();         // m/s^2
  Eigen::Vector3d orientation_error = Eigen::Vector3d::Zero();  // rad, roll/pitch/yaw about world axes
  Rng rng;
};

// Throws std::invalid_argument naming the parameter for negative densities, ranges or times.
void check(const ImuNoiseParams& params);
// The state at power-on: biases and AHRS error drawn from the stationary distributions.
ImuNoiseState make_imu_noise_state(const ImuNoiseParams& params);
// One sample: measures `truth` with the current state, then advances the state by dt (s, > 0).
ImuSample apply_imu_noise(const ImuNoiseParams& params, ImuNoiseState& state, double dt, const ImuSample& truth);

// Per-axis variances for felis.v1.Imu covariances at sample period dt: white noise plus the
// turn-on bias uncertainty (gyro, accel), and the AHRS error (orientation: roll, pitch, yaw).
struct ImuVariances {
  double angular_velocity = 0, linear_acceleration = 0;
  Eigen::Vector3d orientation = Eigen::Vector3d::Zero();
};
ImuVariances imu_variances(const ImuNoiseParams& params, double dt);

}  // namespace felis::sim
