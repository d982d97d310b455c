#include "felis/sim/imu_noise.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace felis::sim {

namespace {

constexpr std::uint64_t kImuStream = 0x696d75;  // "imu"

void require(bool ok, const char* param, double value) {
  if (!ok) {
    std::ostringstream s;
    s << "ImuNoiseParams: " << param << ": expected a finite value >= 0 (> 0 for ranges and times), got " << value;
    throw std::invalid_argument(s.str());
  }
}

Eigen::Vector3d normal3(Rng& rng) {
  const double x = rng.normal(), y = rng.normal(), z = rng.normal();
  return {x, y, z};
}

Eigen::Vector3d saturate(const Eigen::Vector3d& v, double range) {
  return v.cwiseMax(-range).cwiseMin(range);
}

}  // namespace

void check(const ImuNoiseParams& p) {
  const auto nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  const auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  require(nonneg(p.gyro_noise_density), "gyro_noise_density", p.gyro_noise_density);
  require(nonneg(p.gyro_bias_random_walk), "gyro_bias_random_walk", p.gyro_bias_random_walk);
  require(nonneg(p.gyro_bias_initial), "gyro_bias_initial", p.gyro_bias_initial);
  require(pos(p.gyro_range), "gyro_range", p.gyro_range);
  require(nonneg(p.accel_noise_density), "accel_noise_density", p.accel_noise_density);
  require(nonneg(p.accel_bias_random_walk), "accel_bias_random_walk", p.accel_bias_random_walk);
  require(nonneg(p.accel_bias_initial), "accel_bias_initial", p.accel_bias_initial);
  require(pos(p.accel_range), "accel_range", p.accel_range);
  require(nonneg(p.orientation_tilt_rms), "orientation_tilt_rms", p.orientation_tilt_rms);
  require(nonneg(p.orientation_heading_rms), "orientation_heading_rms", p.orientation_heading_rms);
  require(pos(p.orientation_correlation_time), "orientation_correlation_time", p.orientation_correlation_time);
}

ImuNoiseState make_imu_noise_state(const ImuNoiseParams& p) {
  check(p);
  ImuNoiseState s;
  s.rng = Rng(derive_seed(p.seed, kImuStream));
  s.gyro_bias = p.gyro_bias_initial * normal3(s.rng);
  s.accel_bias = p.accel_bias_initial * normal3(s.rng);
  const Eigen::Vector3d rms(p.orientation_tilt_rms, p.orientation_tilt_rms, p.orientation_heading_rms);
  s.orientation_error = rms.cwiseProduct(normal3(s.rng));
  return s;
}

ImuSample apply_imu_noise(const ImuNoiseParams& p, ImuNoiseState& s, double dt, const ImuSample& truth) {
  if (!(dt > 0) || !std::isfinite(dt)) {
    std::ostringstream m;
    m << "apply_imu_noise: dt: expected > 0 s, got " << dt;
    throw std::invalid_argument(m.str());
  }
  Rng& rng = s.rng;
  ImuSample out;
  const double sg = p.gyro_noise_density / std::sqrt(dt), sa = p.accel_noise_density / std::sqrt(dt);
  out.angular_velocity = saturate(truth.angular_velocity + s.gyro_bias + sg * normal3(rng), p.gyro_range);
  out.linear_acceleration = saturate(truth.linear_acceleration + s.accel_bias + sa * normal3(rng), p.accel_range);
  const Eigen::Vector3d& e = s.orientation_error;
  const double angle = e.norm();
  const Eigen::Quaterniond err =
      angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, e / angle)) : Eigen::Quaterniond::Identity();
  out.orientation = (err * truth.orientation).normalized();
  // Advance: bias random walks, AHRS error as Gauss-Markov with stationary RMS.
  s.gyro_bias += p.gyro_bias_random_walk * std::sqrt(dt) * normal3(rng);
  s.accel_bias += p.accel_bias_random_walk * std::sqrt(dt) * normal3(rng);
  const double phi = std::exp(-dt / p.orientation_correlation_time);
  const double q = std::sqrt(1.0 - phi * phi);
  const Eigen::Vector3d rms(p.orientation_tilt_rms, p.orientation_tilt_rms, p.orientation_heading_rms);
  s.orientation_error = phi * s.orientation_error + q * rms.cwiseProduct(normal3(rng));
  return out;
}

ImuVariances imu_variances(const ImuNoiseParams& p, double dt) {
  ImuVariances v;
  v.angular_velocity = p.gyro_noise_density * p.gyro_noise_density / dt + p.gyro_bias_initial * p.gyro_bias_initial;
  v.linear_acceleration =
      p.accel_noise_density * p.accel_noise_density / dt + p.accel_bias_initial * p.accel_bias_initial;
  v.orientation = Eigen::Vector3d(p.orientation_tilt_rms, p.orientation_tilt_rms, p.orientation_heading_rms).cwiseAbs2();
  return v;
}

}  // namespace felis::sim
