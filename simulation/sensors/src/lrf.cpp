#include "felis/sim/lrf.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "felis/sim/random.h"
#include "param_check.h"

namespace felis::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kLrfStream = 0x6c7266;  // "lrf"

void require(bool ok, const char* param, const std::string& expected, double value) {
  internal::require_param("LrfParams", ok, param, expected, value);
}

}  // namespace

std::array<LrfMount, 2> default_lrf_mounts() {
  std::array<LrfMount, 2> m;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    m[side].name = side == 0 ? "lrf_left" : "lrf_right";
    m[side].joint_in_base = Eigen::Isometry3d(Eigen::Translation3d(0.2, sign * 0.155, 0.08));
    m[side].tilt_axis = Eigen::Vector3d(sign, 0.0, 0.0);
    m[side].sensor_in_link = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.02));
    m[side].id = static_cast<std::uint64_t>(side);
  }
  return m;
}

LrfModel::LrfModel(const LrfParams& p, const LrfMount& mount) : params_(p), mount_(mount) {
  require(p.steps >= 1 && p.steps <= 4096, "steps", "[1, 4096]", p.steps);
  require(p.angular_resolution > 0 && p.angular_resolution * (p.steps - 1) <= 2 * kPi, "angular_resolution",
          "> 0 with the scan within one revolution", p.angular_resolution);
  require(p.scan_period > 0, "scan_period", "> 0 s", p.scan_period);
  require(p.range_min >= 0, "range_min", ">= 0 m", p.range_min);
  require(p.range_max > p.range_min && std::isfinite(p.range_max), "range_max", "> range_min, finite", p.range_max);
  require(p.sigma_near >= 0, "sigma_near", ">= 0 m", p.sigma_near);
  require(p.sigma_far_fraction >= 0 && p.sigma_far_fraction < 1, "sigma_far_fraction", "[0, 1)", p.sigma_far_fraction);
  require(p.near_far_boundary >= 0, "near_far_boundary", ">= 0 m", p.near_far_boundary);
  require(p.quantization >= 0, "quantization", ">= 0 m", p.quantization);
  require(p.dropout_probability >= 0 && p.dropout_probability <= 1, "dropout_probability", "[0, 1]",
          p.dropout_probability);
  require(p.max_incidence > 0 && p.max_incidence <= 0.5 * kPi, "max_incidence", "(0, pi/2] rad", p.max_incidence);
  require(std::abs(mount.tilt_axis.norm() - 1.0) < 1e-9, "tilt_axis", "a unit vector, norm", mount.tilt_axis.norm());
  require(mount.joint_in_base.matrix().allFinite(), "joint_in_base", "a finite pose", 0);
  require(mount.sensor_in_link.matrix().allFinite(), "sensor_in_link", "a finite pose", 0);
}

double LrfModel::angle(int i) const {
  return (params_.first_step + i - params_.front_step) * params_.angular_resolution;
}

double LrfModel::time_increment() const {
  return params_.scan_period * params_.angular_resolution / (2.0 * kPi);
}

Eigen::Isometry3d LrfModel::lrf_in_base(double tilt) const {
  return mount_.joint_in_base * Eigen::AngleAxisd(tilt, mount_.tilt_axis) * mount_.sensor_in_link;
}

LrfWorkspace::LrfWorkspace(const LrfModel& model) {
  const auto n = static_cast<std::size_t>(model.steps());
  ox.resize(n);
  oy.resize(n);
  oz.resize(n);
  dx.resize(n);
  dy.resize(n);
  dz.resize(n);
  range.resize(n);
  cos_incidence.resize(n);
}

void LrfModel::scan(const RayScene& scene, const LrfInput& in, LrfWorkspace& ws, float* ranges) const {
  if (ranges == nullptr) throw std::invalid_argument("LrfModel::scan: null output");
  if (!in.base_in_world.matrix().allFinite() || !std::isfinite(in.tilt) || !std::isfinite(in.tilt_velocity)) {
    throw std::invalid_argument("LrfModel::scan: base_in_world, tilt or tilt_velocity is not finite");
  }
  const double dt = time_increment();
  const auto n = static_cast<std::size_t>(params_.steps);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = angle(static_cast<int>(i));
    const double tilt = in.tilt + in.tilt_velocity * dt * static_cast<double>(i);
    const Eigen::Isometry3d lrf_world = in.base_in_world * lrf_in_base(tilt);
    const Eigen::Vector3d d = lrf_world.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const Eigen::Vector3d o = lrf_world.translation();
    ws.ox[i] = static_cast<float>(o.x());
    ws.oy[i] = static_cast<float>(o.y());
    ws.oz[i] = static_cast<float>(o.z());
    ws.dx[i] = static_cast<float>(d.x());
    ws.dy[i] = static_cast<float>(d.y());
    ws.dz[i] = static_cast<float>(d.z());
  }
  const double far = params_.range_max * (1.0 + 5.0 * params_.sigma_far_fraction) + 5.0 * params_.sigma_near;
  scene.cast_rays(ws.ox.data(), ws.oy.data(), ws.oz.data(), ws.dx.data(), ws.dy.data(), ws.dz.data(), n, 1e-4f,
                  static_cast<float>(far), ws.range.data(), ws.cos_incidence.data());
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const auto cos_min = static_cast<float>(std::cos(params_.max_incidence));
  const double q = params_.quantization;
  Rng rng(derive_seed(params_.seed, kLrfStream, mount_.id, in.scan));
  for (std::size_t i = 0; i < n; ++i) {
    double drop = 0;
    const double g = rng.normal_and_uniform(drop);
    double d = ws.range[i];
    if (!std::isfinite(d)) {
      ranges[i] = kInf;
      continue;
    }
    if (ws.cos_incidence[i] < cos_min || drop < params_.dropout_probability) {
      ranges[i] = kNaN;
      continue;
    }
    const double sigma = d < params_.near_far_boundary ? params_.sigma_near : params_.sigma_far_fraction * d;
    d += sigma * g;
    if (q > 0) d = std::round(d / q) * q;
    if (d < params_.range_min) ranges[i] = -kInf;
    else if (d > params_.range_max) ranges[i] = kInf;
    else ranges[i] = static_cast<float>(d);
  }
}

}  // namespace felis::sim
