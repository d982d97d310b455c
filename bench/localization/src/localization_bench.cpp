#include "felis/bench/localization_bench.h"

#include <sys/utsname.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <memory>
#include <numbers>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <Eigen/Geometry>

#include "felis/attention/perception.h"
#include "felis/localization/topology_matcher.h"
#include "felis/sim/ray_scene.h"
#include "felis/sim/tof.h"
#include "felis/sim/worlds.h"
#include "pcl_peers.h"

#ifndef FELIS_BUILD_TYPE
#define FELIS_BUILD_TYPE "unknown"
#endif

namespace felis::bench {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kStandHeight = 0.41;                 // m, torso centre above the ground ("stand")
constexpr double kHalfLength = 0.30, kHalfWidth = 0.125;  // m, the body's footprint (SPEC §5)

// CPU time of the calling thread, ms (excludes waiting for the core on a shared machine).
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      return c == std::string::npos ? "" : line.substr(c + 2);
    }
  return "";
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

// A closed path in the plane: straight lines between waypoints, each corner rounded by an arc of
// `radius`; it starts where the arc of corner 0 ends.
class LoopPath {
 public:
  struct Pose2 {
    double x, y, yaw;
  };
  LoopPath(const std::vector<Eigen::Vector2d>& corners, double radius) {
    const std::size_t n = corners.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& c = corners[(i + 1) % n];
      const Eigen::Vector2d d_in = (c - corners[i]).normalized();
      const Eigen::Vector2d d_out = (corners[(i + 2) % n] - c).normalized();
      const double turn = std::atan2(d_in.x() * d_out.y() - d_in.y() * d_out.x(), d_in.dot(d_out));
      const double e = radius * std::tan(0.5 * std::abs(turn));
      // The straight before this corner, from the previous corner's exit.
      const Eigen::Vector2d prev_c = corners[i];
      const Eigen::Vector2d d_prev = (prev_c - corners[(i + n - 1) % n]).normalized();
      const double prev_turn = std::atan2(d_prev.x() * d_in.y() - d_prev.y() * d_in.x(), d_prev.dot(d_in));
      const Eigen::Vector2d start = prev_c + d_in * radius * std::tan(0.5 * std::abs(prev_turn));
      const Eigen::Vector2d end = c - d_in * e;
      pieces_.push_back({start, std::atan2(d_in.y(), d_in.x()), (end - start).norm(), 0.0});
      pieces_.push_back({end, std::atan2(d_in.y(), d_in.x()), radius * std::abs(turn), turn > 0 ? 1.0 / radius : -1.0 / radius});
    }
    for (const Piece& p : pieces_) length_ += p.length;
  }
  double length() const { return length_; }
  Pose2 at(double s) const {
    s = std::fmod(std::fmod(s, length_) + length_, length_);
    for (const Piece& p : pieces_) {
      if (s > p.length) {
        s -= p.length;
        continue;
      }
      if (p.curvature == 0) return {p.start.x() + s * std::cos(p.yaw), p.start.y() + s * std::sin(p.yaw), p.yaw};
      const double r = 1.0 / p.curvature, yaw = p.yaw + s * p.curvature;
      // Centre of the arc left (curvature > 0) or right of the heading.
      const Eigen::Vector2d centre = p.start + r * Eigen::Vector2d(-std::sin(p.yaw), std::cos(p.yaw));
      return {centre.x() + r * std::sin(yaw), centre.y() - r * std::cos(yaw), yaw};
    }
    const Piece& p = pieces_.front();
    return {p.start.x(), p.start.y(), p.yaw};
  }

 private:
  struct Piece {
    Eigen::Vector2d start;
    double yaw, length, curvature;  // curvature 0: straight
  };
  std::vector<Piece> pieces_;
  double length_ = 0;
};

struct BenchWorld {
  std::string name;
  sim::World world;
  LoopPath path;
};

BenchWorld make_world(const std::string& name) {
  if (name == "rooms") {
    const sim::RoomsParams p;
    const double pitch = p.room_size + p.corridor_length;
    return {name, sim::rooms_world(p),
            LoopPath({{0, 0}, {pitch, 0}, {pitch, pitch}, {0, pitch}}, 0.8)};
  }
  if (name == "planning") {
    // The 6 x 6 m field of Th. Fig. 4.11 (unit 0.5 m), a loop 0.3 m inside its border.
    return {name, sim::planning_world(), LoopPath({{0.3, 0.3}, {5.7, 0.3}, {5.7, 5.7}, {0.3, 5.7}}, 0.5)};
  }
  throw std::invalid_argument("unknown world '" + name + "' (rooms, planning)");
}

// The base at arc length s: on the ground under the body's footprint at walking height, with a
// bob of 8 mm twice per stride (0.2 m) and a sway of 1 cm / 1.5 deg roll once per stride.
Eigen::Isometry3d base_pose(const BenchWorld& w, double s) {
  const LoopPath::Pose2 q = w.path.at(s);
  constexpr double kStride = 0.2;
  const double phase = 2 * std::numbers::pi * s / kStride;
  const Eigen::Vector2d fwd(std::cos(q.yaw), std::sin(q.yaw)), left(-fwd.y(), fwd.x());
  const Eigen::Vector2d c = Eigen::Vector2d(q.x, q.y) + 0.01 * std::sin(phase) * left;
  const auto h = [&](double a, double b) {
    const Eigen::Vector2d p = c + a * fwd + b * left;
    return w.world.ground_height(p.x(), p.y());
  };
  const double front = 0.5 * (h(kHalfLength, kHalfWidth) + h(kHalfLength, -kHalfWidth));
  const double back = 0.5 * (h(-kHalfLength, kHalfWidth) + h(-kHalfLength, -kHalfWidth));
  const double lft = 0.5 * (h(kHalfLength, kHalfWidth) + h(-kHalfLength, kHalfWidth));
  const double rgt = 0.5 * (h(kHalfLength, -kHalfWidth) + h(-kHalfLength, -kHalfWidth));
  const double pitch = -std::atan2(front - back, 2 * kHalfLength) + 0.8 * kDeg * std::sin(2 * phase + 1.0);
  const double roll = std::atan2(lft - rgt, 2 * kHalfWidth) + 1.5 * kDeg * std::sin(phase);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(q.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(c.x(), c.y(), 0.5 * (front + back) + kStandHeight + 0.008 * std::sin(2 * phase));
  return t;
}

double yaw_of(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

// The heading of `heading` with the roll and pitch of `tilt` (z-y-x Euler angles).
Eigen::Matrix3d with_tilt_of(const Eigen::Matrix3d& heading, const Eigen::Matrix3d& tilt) {
  return Eigen::AngleAxisd(yaw_of(heading), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
         Eigen::AngleAxisd(-yaw_of(tilt), Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
}

// Synthetic odometry from ground truth: roll and pitch exact (the IMU's), heading = truth + a
// random walk of `walk` rad/sqrt(m), distance scaled by (1 + scale_error) along the drifted
// heading. The plant's leg-inertial odometry measured -0.7 % distance and 1.75 % final error
// (services/meso/README.md, seed 101); this model is of that order.
class SyntheticOdometry {
 public:
  SyntheticOdometry(double scale_error, double walk, std::uint64_t seed)
      : scale_(1 + scale_error), walk_(walk), rng_(seed ^ 0x6f646f6dULL) {}
  Eigen::Isometry3d step(const Eigen::Isometry3d& truth) {
    if (!started_) {
      started_ = true;
      previous_ = truth;
      pose_ = truth;
      return pose_;
    }
    const Eigen::Vector3d dp = truth.translation() - previous_.translation();
    heading_ += walk_ * std::sqrt(dp.head<2>().norm()) * normal_(rng_);
    const Eigen::Matrix3d rz = Eigen::AngleAxisd(heading_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    pose_.translation() += scale_ * (rz * dp);
    pose_.linear() = rz * truth.linear();
    previous_ = truth;
    return pose_;
  }

 private:
  double scale_, walk_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool started_ = false;
  double heading_ = 0;
  Eigen::Isometry3d previous_ = Eigen::Isometry3d::Identity(), pose_ = Eigen::Isometry3d::Identity();
};

struct Trajectory {
  std::vector<Eigen::Isometry3d> poses;
  std::vector<double> ms, cpu_ms;
  double points = 0;       // sum over frames, for the mean
  int failures = 0;        // frames where the method gave no correction (kept the prior)
};

struct Errors {
  double drift_pct = 0, yaw_deg_per_m = 0, final_m = 0, final_pct = 0, final_yaw_deg = 0;
  int segments = 0;
};

// KITTI-style relative errors over sub-paths of 2, 4, ..., 10 m (those that fit), from every
// frame; when the run is shorter than 2 m, the whole run is the one segment.
Errors judge(const std::vector<Eigen::Isometry3d>& truth, const std::vector<Eigen::Isometry3d>& est,
             const std::vector<double>& dist) {
  Errors e;
  const std::size_t n = truth.size();
  if (n < 2) return e;
  double t_sum = 0, y_sum = 0;
  const auto add = [&](std::size_t i, std::size_t j, double len) {
    const Eigen::Isometry3d dt = truth[i].inverse() * truth[j], de = est[i].inverse() * est[j];
    const Eigen::Isometry3d err = dt.inverse() * de;
    t_sum += err.translation().norm() / len;
    y_sum += std::abs(yaw_of(err.linear())) / kDeg / len;
    ++e.segments;
  };
  for (const double len : {2.0, 4.0, 6.0, 8.0, 10.0}) {
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; ++i) {
      j = std::max(j, i);
      while (j < n && dist[j] - dist[i] < len) ++j;
      if (j >= n) break;
      add(i, j, dist[j] - dist[i]);
    }
  }
  if (e.segments == 0 && dist.back() - dist.front() > 1e-6) add(0, n - 1, dist.back() - dist.front());
  if (e.segments > 0) {
    e.drift_pct = 100 * t_sum / e.segments;
    e.yaw_deg_per_m = y_sum / e.segments;
  }
  // The poses are compared from the first judged frame on (both start there).
  const Eigen::Isometry3d err = (truth.front().inverse() * truth.back()).inverse() * (est.front().inverse() * est.back());
  e.final_m = err.translation().norm();
  e.final_pct = 100 * e.final_m / std::max(1e-9, dist.back() - dist.front());
  e.final_yaw_deg = yaw_of(err.linear()) / kDeg;
  return e;
}

// Scan-to-scan peers keep their own chain; the topology matches frame to map.
struct Method {
  std::string name;
  std::string reference;  // what a frame is matched against
  std::unique_ptr<PclPeer> peer;
  std::unique_ptr<localization::MatcherState> matcher;
  Eigen::Isometry3d estimate = Eigen::Isometry3d::Identity();
  Trajectory trajectory;
  double matched = 0;     // topology: sum of matched nodes
  localization::Covariance covariance = localization::Covariance::Zero();  // topology: last result's
  int gated = 0;          // topology: corrections refused by the chi-square gate
  double confident = 0, iterations = 0;  // topology: sums over the judged frames
};

std::string fixed(double v, int digits = 4) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << (std::isfinite(v) ? v : -1.0);
  return s.str();
}

}  // namespace

int run_localization_bench(const LocalizationBenchOptions& o, std::ostream& out, std::ostream& err) {
  const std::vector<std::string> known = {"odometry", "topology", "pcl_icp_p2plane", "pcl_gicp", "pcl_ndt",
                                          "pcl_icp_p2plane_voxel"};
  for (const std::string& m : o.methods)
    if (std::find(known.begin(), known.end(), m) == known.end()) {
      err << "felis_bench_localization: unknown method '" << m << "'\n";
      return 2;
    }
  if (!(o.step > 0.005 && o.step <= 0.5) || o.length < 0 || o.warmup < 0 || !(o.voxel_leaf > 0) || o.gng_substeps < 1) {
    err << "felis_bench_localization: --step must be in (0.005, 0.5] m, --length, --warmup >= 0, --voxel > 0, --gng-substeps >= 1\n";
    return 2;
  }
  std::vector<BenchWorld> worlds;
  try {
    for (const std::string& w : o.worlds) worlds.push_back(make_world(w));
  } catch (const std::exception& e) {
    err << "felis_bench_localization: " << e.what() << "\n";
    return 2;
  }

  utsname u{};
  uname(&u);
  out << "{\"bench\":\"localization\",\"record\":\"run\",\"host\":" << quote(u.nodename)
      << ",\"kernel\":" << quote(u.release) << ",\"cpus\":" << std::thread::hardware_concurrency()
      << ",\"cpu_model\":" << quote(cpu_model()) << ",\"build_type\":" << quote(FELIS_BUILD_TYPE) << ",\"seed\":" << o.seed
      << ",\"step_m\":" << o.step << ",\"length_m\":" << o.length << ",\"warmup_m\":" << o.warmup
      << ",\"voxel_leaf_m\":" << o.voxel_leaf << ",\"gng_substeps\":" << o.gng_substeps << ",\"odometry\":{\"synthetic\":true,\"scale_error\":" << o.odom_scale_error
      << ",\"heading_walk_deg_per_sqrt_m\":" << o.odom_heading_walk << "},\"threads\":1}" << std::endl;

  sim::QuadTofParams tp;
  tp.seed = o.seed;
  const sim::QuadTofModel tof(tp);
  sim::QuadTofWorkspace tws(tof);
  std::vector<ipc::PointXyz> cloud(static_cast<std::size_t>(tof.point_count()));
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  for (int s = 0; s < sim::QuadTofModel::kSensors; ++s)
    viewpoint += tof.sensor_in_world(sim::TofInput{}, s).translation() / sim::QuadTofModel::kSensors;

  for (const BenchWorld& bw : worlds) {
    sim::RayScene scene;
    scene.update(bw.world, 0.0);
    const double loop = bw.path.length();
    const double travel = o.length > 0 ? std::min(o.length, loop) : loop;
    const int frames = static_cast<int>(std::floor((travel + o.warmup) / o.step + 1e-9)) + 1;

    attention::PerceptionParams pp;
    pp.gng.lambda = 900;  // orchestration/stacks/sim/attention.yaml: 15 Hz frames
    // Wider than the stack's region of interest (x 0..1.8 m, |y| <= 0.6 m, the ground the legs
    // reach): localization needs the walls, which that box leaves out in rooms.
    pp.gng.roi_min = Eigen::Vector3f(0.0f, -3.0f, -1.0f);
    pp.gng.roi_max = Eigen::Vector3f(4.0f, 3.0f, 1.5f);
    pp.gng.seed = o.seed;
    pp.segmentation.viewpoint = pp.affordance.viewpoint = viewpoint.cast<float>();
    pp.validate();
    attention::PerceptionState ps(pp);
    // The matcher as in orchestration/stacks/sim/localization.yaml: odometry of the order of the
    // plant's leg odometry (about 1 %) is trusted over the GNG-lagged match frame by frame (the
    // core's defaults trust the match more, for an odometry of unknown quality).
    localization::MatcherParams mp;
    mp.independent_matches = 0.1;
    mp.prior_floor_translation = 0.001;
    mp.prior_floor_rotation = 0.001;
    // The matcher sees one frame per gng_substeps perception frames: its lag is in its frames.
    mp.gng_lag /= o.gng_substeps;
    mp.validate();

    std::vector<Method> methods;
    for (const std::string& name : o.methods) {
      Method m;
      m.name = name;
      if (name == "odometry") m.reference = "none";
      if (name == "topology") {
        m.reference = "map";
        m.matcher = std::make_unique<localization::MatcherState>(mp);
      }
      if (name.rfind("pcl_", 0) == 0) {
        m.reference = "previous_frame";
        PeerParams peer;
        peer.leaf = o.voxel_leaf;
        peer.viewpoint = viewpoint.cast<float>();
        peer.kind = name == "pcl_gicp" ? PeerKind::kGicp : name == "pcl_ndt" ? PeerKind::kNdt : PeerKind::kIcpPointToPlane;
        if (name == "pcl_icp_p2plane_voxel") peer.target_points = 1000;  // set to the node count per frame
        m.peer = std::make_unique<PclPeer>(peer);
      }
      methods.push_back(std::move(m));
    }
    SyntheticOdometry odometry(o.odom_scale_error, o.odom_heading_walk * kDeg, o.seed);
    std::vector<Eigen::Isometry3d> truth;
    std::vector<double> dist, render_ms, perception_ms, nodes_per_frame;
    Eigen::Isometry3d odom_previous = Eigen::Isometry3d::Identity();
    std::vector<localization::FrameNode> frame_nodes;
    // The walk starts `warmup` metres before the judged part, so that the GNG has grown.
    const double s0 = -o.warmup;
    double travelled = 0;
    Eigen::Vector3d last_position = base_pose(bw, s0).translation();
    for (int f = 0; f < frames; ++f) {
      const double s = s0 + f * o.step;
      const Eigen::Isometry3d gt = base_pose(bw, s);
      travelled += (gt.translation() - last_position).norm();
      last_position = gt.translation();
      const Eigen::Isometry3d odom = odometry.step(gt);
      const Eigen::Isometry3d odom_increment = f == 0 ? Eigen::Isometry3d::Identity() : odom_previous.inverse() * odom;
      odom_previous = odom;

      // The GNG also learns from the frames between judged ones (the robot's walking speed at the
      // service's 15 Hz gives a few mm per frame; the graph lags a faster-moving scene).
      for (int k = 1; k < o.gng_substeps && f > 0; ++k) {
        sim::TofInput sub;
        sub.base_in_world = base_pose(bw, s - o.step * (o.gng_substeps - k) / o.gng_substeps);
        sub.frame = static_cast<std::uint64_t>(f * o.gng_substeps + k) + (1ULL << 32);
        tof.render(scene, sub, tws, reinterpret_cast<float*>(cloud.data()));
        attention::AffordanceInput sai{0, 0.0f, 1.0f / 15};
        attention::perception_step(pp, ps, cloud, sai);
      }
      sim::TofInput in;
      in.base_in_world = gt;
      in.frame = static_cast<std::uint64_t>(f);
      auto t0 = Clock::now();
      tof.render(scene, in, tws, reinterpret_cast<float*>(cloud.data()));
      const double rms = ms_since(t0);
      t0 = Clock::now();
      attention::AffordanceInput ai{static_cast<std::int64_t>(f) * 66'666'667, 0.0f, f == 0 ? 0.0f : 1.0f / 15};
      attention::perception_step(pp, ps, cloud, ai);
      const double pms = ms_since(t0);
      frame_nodes.clear();
      for (std::size_t k = 0; k < ps.gng.nodes.size(); ++k) {
        const attention::GngNode& n = ps.gng.nodes[k];
        const Eigen::Vector3f& normal = ps.affordance.node_normal[k];
        if (!n.alive || normal.squaredNorm() < 1e-12f) continue;
        localization::FrameNode fn;
        fn.gng_id = n.id;
        fn.position = n.h.cast<double>();
        fn.normal = normal.cast<double>().normalized();
        fn.label = static_cast<localization::Label>(ps.segmentation.node_label[k]);
        frame_nodes.push_back(fn);
      }
      const bool judged = s >= -1e-9;
      if (judged) {
        truth.push_back(gt);
        dist.push_back(travelled);
        render_ms.push_back(rms);
        perception_ms.push_back(pms);
        nodes_per_frame.push_back(static_cast<double>(frame_nodes.size()));
      }
      // The methods start at the first judged frame, once the GNG has organised itself over the
      // warmup (a map seeded by a GNG still unfolding is rotated for good).
      if (!judged) continue;
      const bool first = truth.size() == 1;
      for (Method& m : methods) {
        // Every method starts from its own last estimate moved by the odometry's increment.
        Eigen::Isometry3d prior = first ? gt : Eigen::Isometry3d(m.estimate * odom_increment);
        // The topology's prior takes roll and pitch from the odometry as they are (the IMU's,
        // against gravity), not chained through its own estimate: a tilt error would turn the
        // forward motion into climbing.
        if (m.matcher && !first) prior.linear() = with_tilt_of(prior.linear(), odom.linear());
        double ms = 0;
        const double c0 = thread_cpu_ms();
        int points = 0;
        bool failed = false;
        if (m.name == "odometry") {
          m.estimate = prior;
        } else if (m.matcher) {
          // The prior's covariance: the last result's grown by the odometry's (as the service does),
          // from the synthetic odometry's own error model at twice its sigmas.
          const double d = odom_increment.translation().norm();
          const double st = 2 * std::max(std::abs(o.odom_scale_error), 0.005) * d;
          const double walk = o.odom_heading_walk * kDeg;
          localization::Covariance growth = localization::Covariance::Zero();
          growth.diagonal() << st * st, st * st, st * st, 0, 0, 4 * walk * walk * d;
          localization::Covariance cov = first ? localization::Covariance(growth) : m.covariance + growth;
          // Roll and pitch: the IMU's variance (0.1 deg), not the chain's.
          cov.row(3).setZero();
          cov.row(4).setZero();
          cov.col(3).setZero();
          cov.col(4).setZero();
          cov(3, 3) = cov(4, 4) = std::pow(0.1 * kDeg, 2);
          t0 = Clock::now();
          const localization::MatchResult r = localization::match_topology(mp, *m.matcher, frame_nodes, prior, cov);
          ms = ms_since(t0);
          m.estimate = r.pose;
          m.covariance = r.covariance;
          if (judged) {
            m.gated += r.gated ? 1 : 0;
            m.confident += r.confident;
            m.iterations += r.iterations;
          }
          points = static_cast<int>(frame_nodes.size());
          failed = !r.corrected;
          if (judged) m.matched += r.matched;
        } else {
          if (m.name == "pcl_icp_p2plane_voxel") {
            m.peer->set_target_points(std::max(20, static_cast<int>(frame_nodes.size())));
          }
          const PeerResult r = m.peer->step(cloud, odom_increment);
          // The peer estimates the increment; the guess it was given is the odometry's.
          m.estimate = first ? gt : Eigen::Isometry3d(m.estimate * r.increment);
          ms = r.ms;
          points = r.points;
          failed = !r.converged;
        }
        if (judged) {
          m.trajectory.poses.push_back(m.estimate);
          m.trajectory.ms.push_back(ms);
          m.trajectory.cpu_ms.push_back(m.name == "odometry" ? 0.0 : thread_cpu_ms() - c0);
          m.trajectory.points += points;
          m.trajectory.failures += failed ? 1 : 0;
        }
      }
    }
    const double n = static_cast<double>(truth.size());
    out << "{\"bench\":\"localization\",\"record\":\"world\",\"world\":" << quote(bw.name)
        << ",\"loop_m\":" << fixed(loop, 3) << ",\"frames\":" << truth.size() << ",\"warmup_frames\":" << frames - truth.size()
        << ",\"distance_m\":" << fixed(dist.empty() ? 0 : dist.back() - dist.front(), 3)
        << ",\"closed_loop\":" << (o.length <= 0 || o.length >= loop ? "true" : "false")
        << ",\"boxes\":" << bw.world.boxes.size() << ",\"render_p50_ms\":" << fixed(quantile(render_ms, 0.5))
        << ",\"perception_p50_ms\":" << fixed(quantile(perception_ms, 0.5))
        << ",\"perception_p99_ms\":" << fixed(quantile(perception_ms, 0.99)) << ",\"nodes_mean\":" << fixed(mean(nodes_per_frame), 1)
        << "}" << std::endl;
    for (const Method& m : methods) {
      const Errors e = judge(truth, m.trajectory.poses, dist);
      out << "{\"bench\":\"localization\",\"record\":\"method\",\"world\":" << quote(bw.name) << ",\"method\":" << quote(m.name)
          << ",\"reference\":" << quote(m.reference) << ",\"frames\":" << truth.size()
          << ",\"distance_m\":" << fixed(dist.empty() ? 0 : dist.back() - dist.front(), 3)
          << ",\"drift_pct\":" << fixed(e.drift_pct, 3) << ",\"yaw_drift_deg_per_m\":" << fixed(e.yaw_deg_per_m)
          << ",\"final_error_m\":" << fixed(e.final_m) << ",\"final_error_pct\":" << fixed(e.final_pct, 3)
          << ",\"final_yaw_error_deg\":" << fixed(e.final_yaw_deg, 3) << ",\"segments\":" << e.segments
          << ",\"p50_ms\":" << fixed(quantile(m.trajectory.ms, 0.5)) << ",\"p99_ms\":" << fixed(quantile(m.trajectory.ms, 0.99))
          << ",\"cpu_p50_ms\":" << fixed(quantile(m.trajectory.cpu_ms, 0.5))
          << ",\"cpu_p99_ms\":" << fixed(quantile(m.trajectory.cpu_ms, 0.99)) << ",\"points_mean\":" << fixed(n > 0 ? m.trajectory.points / n : 0, 1)
          << ",\"uncorrected_frames\":" << m.trajectory.failures;
      if (m.matcher) {
        out << ",\"matched_mean\":" << fixed(n > 0 ? m.matched / n : 0, 1) << ",\"map_nodes\":" << m.matcher->map.size()
            << ",\"gated_frames\":" << m.gated << ",\"confident_mean\":" << fixed(n > 0 ? m.confident / n : 0, 1)
            << ",\"iterations_mean\":" << fixed(n > 0 ? m.iterations / n : 0, 1);
      }
      out << "}" << std::endl;
    }
  }
  return 0;
}

}  // namespace felis::bench
