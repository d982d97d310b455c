#include "felis/sim/tof.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "felis/sim/random.h"
#include "param_check.h"

namespace felis::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kTofStream = 0x746f66;  // "tof"

void require(bool ok, const char* param, const std::string& expected, double value) {
  internal::require_param("QuadTofParams", ok, param, expected, value);
}

}  // namespace

std::array<Eigen::Isometry3d, 4> default_tof_sensors_in_head() {
  constexpr double deg = kPi / 180.0;
  const double yaws[4] = {60 * deg, 20 * deg, -20 * deg, -60 * deg};
  const double ys[4] = {0.045, 0.015, -0.015, -0.045};
  // felis_cat.yaml: frames.tof_array {parent: head, xyz: [0.11, 0, -0.01], rpy: [0, 20 deg, 0]},
  // sensors.tof.* {parent: tof_array, xyz: [0, y, 0], rpy: [90 deg, 0, yaw]}.
  const Eigen::Isometry3d array =
      Eigen::Translation3d(0.11, 0.0, -0.01) * Eigen::AngleAxisd(20 * deg, Eigen::Vector3d::UnitY());
  std::array<Eigen::Isometry3d, 4> out;
  for (int s = 0; s < 4; ++s) {
    out[s] = array * Eigen::Translation3d(0.0, ys[s], 0.0) * Eigen::AngleAxisd(yaws[s], Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(90 * deg, Eigen::Vector3d::UnitX());
  }
  return out;
}

Eigen::Isometry3d default_head_in_base() {
  return Eigen::Isometry3d(Eigen::Translation3d(0.3, 0.0, 0.08));
}

// Persistent workers: worker w (1..n-1) runs job(ctx, w) whenever a new generation starts; the
// caller runs job(ctx, 0) and waits for the others.
struct QuadTofWorkspace::Pool {
  using Job = void (*)(void*, int);
  std::vector<std::thread> threads;
  std::mutex m;
  std::condition_variable start, done;
  Job job = nullptr;
  void* ctx = nullptr;
  std::uint64_t generation = 0;
  int pending = 0;
  bool stop = false;

  explicit Pool(int n) {
    for (int w = 1; w < n; ++w) threads.emplace_back([this, w] { loop(w); });
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(m);
      stop = true;
    }
    start.notify_all();
    for (auto& t : threads) t.join();
  }
  void loop(int w) {
    std::uint64_t seen = 0;
    for (;;) {
      Job j = nullptr;
      void* c = nullptr;
      {
        std::unique_lock<std::mutex> lock(m);
        start.wait(lock, [&] { return stop || generation != seen; });
        if (stop) return;
        seen = generation;
        j = job;
        c = ctx;
      }
      j(c, w);
      {
        std::lock_guard<std::mutex> lock(m);
        if (--pending == 0) done.notify_one();
      }
    }
  }
  void run(Job j, void* c) {
    {
      std::lock_guard<std::mutex> lock(m);
      job = j;
      ctx = c;
      pending = static_cast<int>(threads.size());
      ++generation;
    }
    start.notify_all();
    j(c, 0);
    std::unique_lock<std::mutex> lock(m);
    done.wait(lock, [&] { return pending == 0; });
  }
};

QuadTofWorkspace::QuadTofWorkspace(const QuadTofModel& model) {
  const auto n = static_cast<std::size_t>(model.points_per_sensor());
  for (Scratch& s : scratch_) {
    s.wx.resize(n);
    s.wy.resize(n);
    s.wz.resize(n);
    s.range.resize(n);
    s.cos_incidence.resize(n);
  }
  if (model.params().threads > 1) pool_ = std::make_unique<Pool>(model.params().threads);
}

QuadTofWorkspace::~QuadTofWorkspace() = default;

QuadTofModel::QuadTofModel(const QuadTofParams& p) : params_(p) {
  const TofIntrinsics& in = p.intrinsics;
  require(in.width > 0 && in.width <= 4096, "intrinsics.width", "[1, 4096]", in.width);
  require(in.height > 0 && in.height <= 4096, "intrinsics.height", "[1, 4096]", in.height);
  require(in.fov_u > 0 && in.fov_u < kPi, "intrinsics.fov_u", "(0, pi) rad", in.fov_u);
  require(in.fov_v > 0 && in.fov_v < kPi, "intrinsics.fov_v", "(0, pi) rad", in.fov_v);
  require(p.range_min >= 0, "range_min", ">= 0 m", p.range_min);
  require(p.range_max > p.range_min && std::isfinite(p.range_max), "range_max", "> range_min, finite", p.range_max);
  require(p.noise_sigma_base >= 0, "noise_sigma_base", ">= 0 m", p.noise_sigma_base);
  require(p.noise_sigma_fraction >= 0 && p.noise_sigma_fraction < 1, "noise_sigma_fraction", "[0, 1)",
          p.noise_sigma_fraction);
  require(p.dropout_probability >= 0 && p.dropout_probability <= 1, "dropout_probability", "[0, 1]",
          p.dropout_probability);
  require(p.max_incidence > 0 && p.max_incidence <= 0.5 * kPi, "max_incidence", "(0, pi/2] rad", p.max_incidence);
  require(p.threads >= 1 && p.threads <= kSensors, "threads", "[1, 4]", p.threads);
  for (const auto& t : p.sensor_in_head) {
    require(t.matrix().allFinite(), "sensor_in_head", "finite poses", 0);
  }
  const auto n = static_cast<std::size_t>(points_per_sensor());
  ray_pixel_.reserve(n);
  // Tiles of 2 columns x 8 rows: with the default portrait mounting, 8 pixels across and 2 up-down
  // in the world, the most coherent packets over terrain (measured against 4 x 4, 8 x 2, 16 x 1).
  constexpr int kTileU = 2, kTileV = 8;
  for (int tv = 0; tv < in.height; tv += kTileV) {
    for (int tu = 0; tu < in.width; tu += kTileU) {
      for (int v = tv; v < std::min(in.height, tv + kTileV); ++v) {
        for (int u = tu; u < std::min(in.width, tu + kTileU); ++u) {
          ray_pixel_.push_back(static_cast<std::uint32_t>(v * in.width + u));
        }
      }
    }
  }
  dir_x_.resize(n);
  dir_y_.resize(n);
  dir_z_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int u = static_cast<int>(ray_pixel_[k] % static_cast<std::uint32_t>(in.width));
    const int v = static_cast<int>(ray_pixel_[k] / static_cast<std::uint32_t>(in.width));
    const Eigen::Vector3f d = pixel_direction(u, v);
    dir_x_[k] = d.x();
    dir_y_[k] = d.y();
    dir_z_[k] = d.z();
  }
}

Eigen::Vector3f QuadTofModel::pixel_direction(int u, int v) const {
  const TofIntrinsics& in = params_.intrinsics;
  const double fu = 0.5 * in.width / std::tan(0.5 * in.fov_u);
  const double fv = 0.5 * in.height / std::tan(0.5 * in.fov_v);
  const double cu = u + 0.5 - 0.5 * in.width, cv = v + 0.5 - 0.5 * in.height;
  return Eigen::Vector3d(1.0, -cu / fu, -cv / fv).normalized().cast<float>();
}

Eigen::Isometry3d QuadTofModel::sensor_in_world(const TofInput& input, int s) const {
  return input.base_in_world * input.head_in_base * params_.sensor_in_head.at(static_cast<std::size_t>(s));
}

void QuadTofModel::render_sensor(const RayScene& scene, const TofInput& input, int s, QuadTofWorkspace& ws,
                                 float* xyz) const {
  const std::size_t n = dir_x_.size();
  float* out = xyz + 3 * n * static_cast<std::size_t>(s);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  if (((input.sensor_mask >> s) & 1u) == 0) {
    for (std::size_t i = 0; i < 3 * n; ++i) out[i] = kNaN;
    return;
  }
  QuadTofWorkspace::Scratch& w = ws.scratch_[static_cast<std::size_t>(s)];
  const Eigen::Isometry3d sensor_in_base = input.head_in_base * params_.sensor_in_head[static_cast<std::size_t>(s)];
  const Eigen::Isometry3d sensor_world = input.base_in_world * sensor_in_base;
  const Eigen::Matrix3f r = sensor_world.linear().cast<float>();
  {
    // Distinct buffers: restrict lets the compiler vectorise the rotation.
    const float* __restrict dx = dir_x_.data();
    const float* __restrict dy = dir_y_.data();
    const float* __restrict dz = dir_z_.data();
    float* __restrict ox = w.wx.data();
    float* __restrict oy = w.wy.data();
    float* __restrict oz = w.wz.data();
    const float r00 = r(0, 0), r01 = r(0, 1), r02 = r(0, 2), r10 = r(1, 0), r11 = r(1, 1), r12 = r(1, 2);
    const float r20 = r(2, 0), r21 = r(2, 1), r22 = r(2, 2);
    for (std::size_t i = 0; i < n; ++i) {
      ox[i] = r00 * dx[i] + r01 * dy[i] + r02 * dz[i];
      oy[i] = r10 * dx[i] + r11 * dy[i] + r12 * dz[i];
      oz[i] = r20 * dx[i] + r21 * dy[i] + r22 * dz[i];
    }
  }
  const double far = params_.range_max * (1.0 + 5.0 * params_.noise_sigma_fraction) + 5.0 * params_.noise_sigma_base;
  scene.cast_fan(sensor_world.translation().cast<float>(), w.wx.data(), w.wy.data(), w.wz.data(), n, 1e-4f,
                 static_cast<float>(far), w.range.data(), w.cos_incidence.data());

  const Eigen::Matrix3f rb = sensor_in_base.linear().cast<float>();
  const Eigen::Vector3f tb = sensor_in_base.translation().cast<float>();
  const auto cos_min = static_cast<float>(std::cos(params_.max_incidence));
  const double p_drop = params_.dropout_probability;
  const double rmin = params_.range_min, rmax = params_.range_max;
  const double sb = params_.noise_sigma_base, sf = params_.noise_sigma_fraction;
  Rng rng(derive_seed(params_.seed, kTofStream, input.frame, static_cast<std::uint64_t>(s)));
  for (std::size_t k = 0; k < n; ++k) {
    // One draw per ray whatever happens to it, so each pixel's noise depends only on
    // (seed, frame, sensor, pixel).
    double drop = 0;
    const double g = rng.normal_and_uniform(drop);
    float* p = out + 3 * static_cast<std::size_t>(ray_pixel_[k]);
    double range = w.range[k];
    bool ok = range <= far && w.cos_incidence[k] >= cos_min && drop >= p_drop;
    if (ok) {
      range += (sb + sf * range) * g;
      ok = range >= rmin && range <= rmax;
    }
    if (!ok) {
      p[0] = p[1] = p[2] = kNaN;
      continue;
    }
    const auto rf = static_cast<float>(range);
    const float x = dir_x_[k], y = dir_y_[k], z = dir_z_[k];
    p[0] = tb.x() + rf * (rb(0, 0) * x + rb(0, 1) * y + rb(0, 2) * z);
    p[1] = tb.y() + rf * (rb(1, 0) * x + rb(1, 1) * y + rb(1, 2) * z);
    p[2] = tb.z() + rf * (rb(2, 0) * x + rb(2, 1) * y + rb(2, 2) * z);
  }
}

std::uint32_t QuadTofModel::render(const RayScene& scene, const TofInput& input, QuadTofWorkspace& ws,
                                   float* xyz) const {
  if (xyz == nullptr) throw std::invalid_argument("QuadTofModel::render: null output");
  if (!input.base_in_world.matrix().allFinite() || !input.head_in_base.matrix().allFinite()) {
    throw std::invalid_argument("QuadTofModel::render: base_in_world or head_in_base is not finite");
  }
  const int threads = params_.threads;
  if (threads <= 1 || !ws.pool_) {
    for (int s = 0; s < kSensors; ++s) render_sensor(scene, input, s, ws, xyz);
  } else {
    struct Ctx {
      const QuadTofModel* model;
      const RayScene* scene;
      const TofInput* input;
      QuadTofWorkspace* ws;
      float* xyz;
      int threads;
    } ctx{this, &scene, &input, &ws, xyz, threads};
    ws.pool_->run(
        [](void* c, int worker) {
          auto* x = static_cast<Ctx*>(c);
          for (int s = worker; s < kSensors; s += x->threads) x->model->render_sensor(*x->scene, *x->input, s, *x->ws, x->xyz);
        },
        &ctx);
  }
  return input.sensor_mask & 0xFu;
}

}  // namespace felis::sim
