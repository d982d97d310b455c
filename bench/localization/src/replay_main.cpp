// felis_bench_localization_replay: the localization core (map_alignment.h) replayed on recorded
// runs of the whole stack. Per run: the DD-GNG topology frames of /micro/attention/topology, each
// matched from the recorded leg odometry (/meso/localization/odometry, interpolated to the frame's
// stamp), against the plant's ground truth (/sim/ground_truth). The matcher's parameters are
// those of a localization config file (its `matcher:` map) with --set overrides, so one recorded
// run judges any number of matcher settings on the terrain, gait and GNG of the real stack.
// JSON lines on stdout: one record per (run, time mark), one summary per run.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "felis/localization/map_alignment.h"
#include "felis/localization/topology_matcher.h"
#include "felis/record/mcap.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/simulation.pb.h"

namespace fs = std::filesystem;
namespace loc = felis::localization;
namespace v1 = felis::v1;

namespace {

struct StampedPose {
  std::int64_t stamp_ns = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

Eigen::Isometry3d to_iso(const v1::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const auto& q = p.orientation();
  Eigen::Quaterniond r(q.w(), q.x(), q.y(), q.z());
  if (r.norm() < 1e-9) r = Eigen::Quaterniond::Identity();
  t.linear() = r.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position().x(), p.position().y(), p.position().z());
  return t;
}

double yaw_of(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  t.translation() = (1 - s) * a.translation() + s * b.translation();
  return t;
}

// The recorded odometry at `stamp`, interpolated between its neighbours (pose and covariance).
loc::OdometryPose odometry_at(const std::vector<loc::OdometryPose>& odom, std::int64_t stamp) {
  const auto it = std::lower_bound(odom.begin(), odom.end(), stamp,
                                   [](const loc::OdometryPose& o, std::int64_t t) { return o.stamp_ns < t; });
  if (it == odom.end()) return odom.back();
  if (it == odom.begin() || it->stamp_ns == stamp) return *it;
  const auto& a = *std::prev(it);
  const auto& b = *it;
  const double s = static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  loc::OdometryPose o;
  o.stamp_ns = stamp;
  o.pose = interpolate(a.pose, b.pose, s);
  o.covariance = (1 - s) * a.covariance + s * b.covariance;
  return o;
}

Eigen::Isometry3d pose_at(const std::vector<StampedPose>& poses, std::int64_t stamp) {
  const auto it = std::upper_bound(poses.begin(), poses.end(), stamp,
                                   [](std::int64_t t, const StampedPose& p) { return t < p.stamp_ns; });
  return it == poses.begin() ? poses.front().pose : std::prev(it)->pose;
}

struct Run {
  std::vector<loc::OdometryPose> odometry;
  std::vector<StampedPose> truth, recorded_pose;
  std::vector<std::pair<std::int64_t, std::vector<loc::FrameNode>>> frames;
};

Run load(const fs::path& path) {
  const auto mcap = felis::record::read_mcap(path);
  std::map<std::uint16_t, std::string> topic;
  for (const auto& [id, c] : mcap.channels) topic[id] = c.topic;
  Run run;
  v1::Odometry odom;
  v1::GroundTruth truth;
  v1::PoseWithCovariance pose;
  v1::TopologyGraph graph;
  for (const auto& m : mcap.messages) {
    const std::string& t = topic[m.channel_id];
    const auto* data = m.data.data();
    const int size = static_cast<int>(m.data.size());
    if (t == "/meso/localization/odometry") {
      if (!odom.ParseFromArray(data, size)) throw std::runtime_error(path.string() + ": unreadable odometry");
      loc::OdometryPose o;
      o.stamp_ns = odom.header().stamp_ns();
      o.pose = to_iso(odom.pose());
      if (odom.pose_covariance_size() == 36)
        for (int r = 0; r < 6; ++r)
          for (int k = 0; k < 6; ++k) o.covariance(r, k) = odom.pose_covariance(6 * r + k);
      if (run.odometry.empty() || o.stamp_ns > run.odometry.back().stamp_ns) run.odometry.push_back(o);
    } else if (t == "/sim/ground_truth") {
      if (!truth.ParseFromArray(data, size)) throw std::runtime_error(path.string() + ": unreadable ground truth");
      run.truth.push_back({truth.header().stamp_ns(), to_iso(truth.base().pose())});
    } else if (t == "/meso/localization/pose") {
      if (!pose.ParseFromArray(data, size)) throw std::runtime_error(path.string() + ": unreadable pose");
      run.recorded_pose.push_back({pose.header().stamp_ns(), to_iso(pose.pose())});
    } else if (t == "/micro/attention/topology") {
      if (!graph.ParseFromArray(data, size)) throw std::runtime_error(path.string() + ": unreadable topology");
      std::vector<loc::FrameNode> nodes;
      for (const auto& n : graph.nodes()) {
        const Eigen::Vector3d normal(n.normal().x(), n.normal().y(), n.normal().z());
        if (normal.norm() < 1e-6) continue;
        loc::FrameNode f;
        f.gng_id = n.id();
        f.position = Eigen::Vector3d(n.position().x(), n.position().y(), n.position().z());
        f.normal = normal.normalized();
        f.label = static_cast<loc::Label>(n.label());
        nodes.push_back(f);
      }
      run.frames.emplace_back(graph.header().stamp_ns(), std::move(nodes));
    }
  }
  const auto by_stamp = [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; };
  std::stable_sort(run.truth.begin(), run.truth.end(), by_stamp);
  std::stable_sort(run.recorded_pose.begin(), run.recorded_pose.end(), by_stamp);
  if (run.odometry.empty() || run.truth.empty() || run.frames.empty())
    throw std::runtime_error(path.string() + ": needs /meso/localization/odometry, /sim/ground_truth and "
                                             "/micro/attention/topology (a run of the whole stack)");
  return run;
}

// The matcher's fields by their config names (the `matcher:` map of the service's config).
void set_field(loc::MatcherParams& m, const std::string& key, double v) {
  const std::map<std::string, double loc::MatcherParams::*> doubles = {
      {"gng_lag", &loc::MatcherParams::gng_lag},
      {"lag_scale", &loc::MatcherParams::lag_scale},
      {"stable_angle", &loc::MatcherParams::stable_angle},
      {"stable_distance", &loc::MatcherParams::stable_distance},
      {"stable_fraction", &loc::MatcherParams::stable_fraction},
      {"match_radius", &loc::MatcherParams::match_radius},
      {"normal_angle", &loc::MatcherParams::normal_angle},
      {"converged_translation", &loc::MatcherParams::converged_translation},
      {"converged_rotation", &loc::MatcherParams::converged_rotation},
      {"degenerate_ratio", &loc::MatcherParams::degenerate_ratio},
      {"merge_distance", &loc::MatcherParams::merge_distance},
      {"merge_weight_cap", &loc::MatcherParams::merge_weight_cap},
      {"confidence_observations", &loc::MatcherParams::confidence_observations},
      {"residual_floor", &loc::MatcherParams::residual_floor},
      {"robust_scale", &loc::MatcherParams::robust_scale},
      {"independent_matches", &loc::MatcherParams::independent_matches},
      {"prior_floor_translation", &loc::MatcherParams::prior_floor_translation},
      {"prior_floor_rotation", &loc::MatcherParams::prior_floor_rotation},
      {"prior_floor_tilt", &loc::MatcherParams::prior_floor_tilt},
      {"gate_chi2", &loc::MatcherParams::gate_chi2},
      {"max_range", &loc::MatcherParams::max_range},
      {"label_normal_tolerance", &loc::MatcherParams::label_normal_tolerance}};
  const std::map<std::string, int loc::MatcherParams::*> ints = {{"stable_frames", &loc::MatcherParams::stable_frames},
                                                                  {"max_iterations", &loc::MatcherParams::max_iterations},
                                                                  {"min_matches", &loc::MatcherParams::min_matches}};
  if (key == "match_unknown" || key == "ground_constrains_horizontal") {
    if (v != 0 && v != 1) throw std::invalid_argument("matcher." + key + ": " + std::to_string(v) + " is not 0 or 1");
    (key == "match_unknown" ? m.match_unknown : m.ground_constrains_horizontal) = v != 0;
  } else if (const auto d = doubles.find(key); d != doubles.end()) {
    m.*(d->second) = v;
  } else if (const auto i = ints.find(key); i != ints.end()) {
    if (v != std::floor(v)) throw std::invalid_argument("matcher." + key + ": " + std::to_string(v) + " is not an integer");
    m.*(i->second) = static_cast<int>(v);
  } else {
    throw std::invalid_argument("matcher." + key + ": no such matcher parameter");
  }
}

loc::MatcherParams matcher_params(const std::string& config, const std::vector<std::string>& sets) {
  loc::MatcherParams m;
  if (!config.empty()) {
    const YAML::Node root = YAML::LoadFile(config);
    if (const YAML::Node mm = root["matcher"]) {
      if (!mm.IsMap()) throw std::invalid_argument(config + ": matcher: must be a map");
      for (const auto& kv : mm) {
        const auto key = kv.first.as<std::string>();
        set_field(m, key, key == "match_unknown" || key == "ground_constrains_horizontal" ? double(kv.second.as<bool>()) : kv.second.as<double>());
      }
    }
  }
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--set " + s + ": expected KEY=VALUE");
    std::string key = s.substr(0, eq);
    if (key.rfind("matcher.", 0) == 0) key = key.substr(8);
    std::size_t used = 0;
    const std::string value = s.substr(eq + 1);
    double v = 0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != value.size() || value.empty()) throw std::invalid_argument("--set " + s + ": '" + value + "' is not a number");
    set_field(m, key, v);
  }
  m.validate();
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> runs, sets;
  std::string config;
  std::vector<double> marks = {30, 60, 90, 120, 150};
  std::string label;
  std::vector<double> trace;
  CLI::App app{
      "felis_bench_localization_replay: the topology matcher replayed on recorded runs of the whole stack (MCAP with "
      "/micro/attention/topology, /meso/localization/odometry, /sim/ground_truth): each frame matched from the "
      "recorded odometry, the pose against ground truth beside the odometry alone and the pose the run recorded "
      "(JSON lines)"};
  app.add_option("runs", runs, "Recorded runs (run.mcap, or a run directory holding one)")->required();
  app.add_option("--config", config, "Localization config whose matcher: map is used (default: the core's defaults)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", sets, "Matcher override KEY=VALUE (repeatable; e.g. degenerate_ratio=0.05)");
  app.add_option("--at", marks, "Times (s, sim) at which the errors are reported")->delimiter(',')->capture_default_str();
  app.add_option("--label", label, "Label copied into every record (to tell settings apart)");
  app.add_option("--trace", trace, "FROM,TO (s, sim): one record per frame in between (the correction, the matches)")
      ->delimiter(',')
      ->expected(2);
  CLI11_PARSE(app, argc, argv);
  loc::MatcherParams params;
  try {
    params = matcher_params(config, sets);
  } catch (const std::exception& e) {
    std::cerr << "felis_bench_localization_replay: " << e.what() << "\n";
    return 2;
  }
  int status = 0;
  for (const auto& given : runs) {
    const fs::path path = fs::is_directory(given) ? fs::path(given) / "run.mcap" : fs::path(given);
    Run run;
    try {
      run = load(path);
    } catch (const std::exception& e) {
      std::cerr << "felis_bench_localization_replay: " << e.what() << "\n";
      status = 1;
      continue;
    }
    loc::MatcherState matcher(params);
    loc::MapAlignment alignment;
    std::vector<StampedPose> replayed;
    int corrected = 0, gated = 0;
    double cpu_ms = 0;
    for (const auto& [stamp, nodes] : run.frames) {
      const loc::OdometryPose s = odometry_at(run.odometry, stamp);
      const Eigen::Isometry3d prior = loc::map_pose(alignment, s);
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = loc::align_frame(params, matcher, alignment, nodes, s);
      cpu_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      corrected += r.corrected;
      gated += r.gated;
      replayed.push_back({stamp, r.pose});
      const double ts = static_cast<double>(stamp) * 1e-9;
      if (trace.size() == 2 && ts >= trace[0] && ts <= trace[1]) {
        const Eigen::Isometry3d truth = pose_at(run.truth, stamp);
        const Eigen::Vector3d correction = r.pose.translation() - prior.translation();
        int walls = 0;
        std::array<int, 6> steep_by_label{};
        for (const auto& n : nodes)
          if (std::abs(n.normal.z()) < 0.7) {
            ++walls;
            ++steep_by_label[std::min<std::size_t>(n.label, 5)];
          }
        std::string constrained;
        for (int k = 0; k < 6; ++k) constrained += r.constrained[static_cast<std::size_t>(k)] ? "xyzrpY"[k] : '-';
        std::cout << fmt::format(
            R"({{"record":"frame","t":{:.3f},"nodes":{},"steep_nodes":{},"steep_by_label":[{}],"confident":{},"matched":{},"constrained":"{}",)"
            R"("chi2":{:.2f},"corrected":{},"correction_x_mm":{:.2f},"correction_y_mm":{:.2f},"correction_yaw_mdeg":{:.1f},"error_x":{:.4f},"error_y":{:.4f},"error_yaw_deg":{:.2f}}})",
            ts, nodes.size(), walls, fmt::join(steep_by_label, ","), r.confident, r.matched, constrained, r.chi2, r.corrected, correction.x() * 1e3,
            correction.y() * 1e3, wrap(yaw_of(r.pose) - yaw_of(prior)) * 180e3 / M_PI,
            r.pose.translation().x() - truth.translation().x(), r.pose.translation().y() - truth.translation().y(),
            wrap(yaw_of(r.pose) - yaw_of(truth)) * 180 / M_PI)
                  << "\n";
      }
    }
    const auto error = [&](const std::vector<StampedPose>& est, std::int64_t t, bool is_odometry) {
      const Eigen::Isometry3d truth = pose_at(run.truth, t);
      const Eigen::Isometry3d e = is_odometry ? odometry_at(run.odometry, t).pose : pose_at(est, t);
      const Eigen::Vector2d d = (e.translation() - truth.translation()).head<2>();
      return std::pair<double, double>{d.norm(), wrap(yaw_of(e) - yaw_of(truth)) * 180 / M_PI};
    };
    const std::int64_t end = std::min({run.frames.back().first, run.truth.back().stamp_ns, run.odometry.back().stamp_ns});
    double max_replayed = 0, max_odometry = 0, sum_replayed = 0, sum_odometry = 0;
    int samples = 0;
    for (std::int64_t t = run.frames.front().first; t <= end; t += 100'000'000) {
      const double er = error(replayed, t, false).first, eo = error({}, t, true).first;
      max_replayed = std::max(max_replayed, er);
      max_odometry = std::max(max_odometry, eo);
      sum_replayed += er;
      sum_odometry += eo;
      ++samples;
    }
    for (const double mark : marks) {
      const auto t = static_cast<std::int64_t>(mark * 1e9);
      if (t > end) continue;
      const auto [er, yr] = error(replayed, t, false);
      const auto [eo, yo] = error({}, t, true);
      std::string rec = run.recorded_pose.empty()
                            ? std::string("null")
                            : fmt::format("{:.4f}", error(run.recorded_pose, t, false).first);
      std::cout << fmt::format(
          R"({{"record":"mark","run":"{}","label":"{}","t":{},"replayed_error_m":{:.4f},"replayed_yaw_deg":{:.2f},)"
          R"("odometry_error_m":{:.4f},"odometry_yaw_deg":{:.2f},"recorded_error_m":{}}})",
          path.parent_path().filename().string(), label, mark, er, yr, eo, yo, rec)
                << "\n";
    }
    const double final_t = static_cast<double>(end) * 1e-9;
    const auto [fr, fy] = error(replayed, end, false);
    const auto [fo, foy] = error({}, end, true);
    std::cout << fmt::format(
        R"({{"record":"run","run":"{}","label":"{}","frames":{},"corrected":{},"gated":{},"end_s":{:.2f},)"
        R"("final_replayed_error_m":{:.4f},"final_replayed_yaw_deg":{:.2f},"final_odometry_error_m":{:.4f},)"
        R"("final_odometry_yaw_deg":{:.2f},"mean_replayed_error_m":{:.4f},"mean_odometry_error_m":{:.4f},)"
        R"("max_replayed_error_m":{:.4f},"max_odometry_error_m":{:.4f},"match_ms_mean":{:.3f},"map_nodes":{}}})",
        path.parent_path().filename().string(), label, run.frames.size(), corrected, gated, final_t, fr, fy, fo, foy,
        sum_replayed / std::max(samples, 1), sum_odometry / std::max(samples, 1), max_replayed, max_odometry,
        cpu_ms / static_cast<double>(run.frames.size()), matcher.map.size())
              << std::endl;
  }
  return status;
}
