#include "felis/localization/topology_matcher.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace felis::localization {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

void require(bool ok, const char* field, double value, const char* rule) {
  if (!ok)
    throw std::invalid_argument(std::string("topology matcher: ") + field + ": " + std::to_string(value) + " " + rule);
}

std::int64_t cell_key(const Eigen::Vector3d& p, double cell) {
  const auto c = [cell](double v) { return static_cast<std::int64_t>(std::floor(v / cell)) & 0x1FFFFF; };
  return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
}

void hash_insert(MatcherState& s, std::uint32_t id) {
  s.cells[cell_key(s.map[id].position, s.cell)].push_back(id);
}

void hash_erase(MatcherState& s, std::uint32_t id, const Eigen::Vector3d& old_position) {
  auto& bucket = s.cells[cell_key(old_position, s.cell)];
  bucket.erase(std::remove(bucket.begin(), bucket.end(), id), bucket.end());
}

// Nearest map node within `radius` whose normal is within acos(min_dot) of `normal`; -1 if none.
std::int64_t nearest_similar(const MatcherState& s, const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
                             double radius, double min_dot) {
  std::int64_t best = -1;
  double best_d2 = radius * radius;
  const int reach = static_cast<int>(std::ceil(radius / s.cell));
  const Eigen::Vector3d base = (p / s.cell).array().floor();
  for (int dx = -reach; dx <= reach; ++dx)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dz = -reach; dz <= reach; ++dz) {
        const Eigen::Vector3d c = (base + Eigen::Vector3d(dx, dy, dz) + Eigen::Vector3d::Constant(0.5)) * s.cell;
        const auto it = s.cells.find(cell_key(c, s.cell));
        if (it == s.cells.end()) continue;
        for (const auto id : it->second) {
          const MapNode& q = s.map[id];
          const double d2 = (q.position - p).squaredNorm();
          if (d2 <= best_d2 && q.normal.dot(normal) >= min_dot) {
            best_d2 = d2;
            best = id;
          }
        }
      }
  return best;
}

// Left-multiplied small motion: translation delta.head<3>(), rotation vector delta.tail<3>().
Eigen::Isometry3d apply(const Vector6d& delta, const Eigen::Isometry3d& pose) {
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  const double angle = delta.tail<3>().norm();
  if (angle > 0) step.linear() = Eigen::AngleAxisd(angle, delta.tail<3>() / angle).toRotationMatrix();
  step.translation() = delta.head<3>();
  return step * pose;
}

}  // namespace

void MatcherParams::validate() const {
  require(stable_frames >= 1, "stable_frames", stable_frames, "must be >= 1");
  require(stable_angle > 0 && stable_angle < M_PI, "stable_angle", stable_angle, "must lie in (0, pi) rad");
  require(stable_distance > 0 && std::isfinite(stable_distance), "stable_distance", stable_distance, "must be > 0 m");
  require(match_radius > 0 && std::isfinite(match_radius), "match_radius", match_radius, "must be > 0 m");
  require(normal_angle > 0 && normal_angle < M_PI_2, "normal_angle", normal_angle, "must lie in (0, pi/2) rad");
  require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  require(converged_translation > 0, "converged_translation", converged_translation, "must be > 0 m");
  require(converged_rotation > 0, "converged_rotation", converged_rotation, "must be > 0 rad");
  require(degenerate_ratio > 0 && degenerate_ratio < 1, "degenerate_ratio", degenerate_ratio, "must lie in (0, 1)");
  require(min_matches >= 3, "min_matches", min_matches, "must be >= 3");
  require(merge_distance > 0 && merge_distance <= match_radius, "merge_distance", merge_distance,
          "must lie in (0, match_radius] m");
  require(confidence_observations > 0, "confidence_observations", confidence_observations, "must be > 0");
  require(residual_floor > 0, "residual_floor", residual_floor, "must be > 0 m");
  require(max_range > 0, "max_range", max_range, "must be > 0 m");
}

MatcherState::MatcherState(const MatcherParams& params) : cell(params.match_radius) { params.validate(); }

std::vector<std::uint32_t> MatcherState::take_changes() {
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  std::vector<std::uint32_t> out;
  out.swap(changed);
  return out;
}

MatchResult match_topology(const MatcherParams& p, MatcherState& s, const std::vector<FrameNode>& frame,
                           const Eigen::Isometry3d& prior, const Covariance& prior_covariance) {
  MatchResult result;
  result.pose = prior;
  result.covariance = prior_covariance;
  ++s.frames;

  // 1. Confidence nodes: stable normal and position in the prior's frame over stable_frames frames.
  const double stable_dot = std::cos(p.stable_angle);
  std::vector<const FrameNode*> confident;
  for (const auto& n : frame) {
    if (!n.position.allFinite() || !n.normal.allFinite() || n.position.norm() > p.max_range) continue;
    const Eigen::Vector3d pos = prior * n.position;
    const Eigen::Vector3d nor = (prior.linear() * n.normal).normalized();
    auto [it, fresh] = s.tracks.try_emplace(n.gng_id);
    auto& track = it->second;
    const bool continued = !fresh && track.frame + 1 == s.frames && track.normal.dot(nor) >= stable_dot &&
                           (track.position - pos).norm() <= p.stable_distance;
    track.stable = continued ? track.stable + 1 : 1;
    track.position = pos;
    track.normal = nor;
    track.frame = s.frames;
    if (track.stable >= p.stable_frames) confident.push_back(&n);
  }
  if (s.frames % 64 == 0) std::erase_if(s.tracks, [&](const auto& kv) { return kv.second.frame + 1 < s.frames; });
  result.confident = static_cast<int>(confident.size());

  // 2-4. Correspondences and the 6D point-to-plane match, re-found every iteration.
  const double min_dot = std::cos(p.normal_angle);
  Eigen::Isometry3d pose = prior;
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> unconstrained = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig;
  if (!s.map.empty() && static_cast<int>(confident.size()) >= p.min_matches) {
    for (int iteration = 0; iteration < p.max_iterations; ++iteration) {
      information.setZero();
      Vector6d gradient = Vector6d::Zero();
      double sum_sq = 0;
      int matched = 0;
      for (const FrameNode* n : confident) {
        const Eigen::Vector3d pm = pose * n->position;
        const Eigen::Vector3d nm = pose.linear() * n->normal;
        const std::int64_t q = nearest_similar(s, pm, nm, p.match_radius, min_dot);
        if (q < 0) continue;
        const MapNode& m = s.map[static_cast<std::size_t>(q)];
        // Eq. 5.3's residual (Q_n - A_n) . v, with the map node's normal as the plane.
        const double r = m.normal.dot(pm - m.position);
        Vector6d j;
        j.head<3>() = m.normal;
        j.tail<3>() = pm.cross(m.normal);
        const double w = 0.5 + 0.5 * m.confidence;
        information += w * j * j.transpose();
        gradient += w * j * r;
        sum_sq += r * r;
        ++matched;
      }
      result.matched = matched;
      result.iterations = iteration + 1;
      if (matched < p.min_matches) break;
      result.rms_residual = std::sqrt(sum_sq / matched);
      eig.compute(information);
      const double largest = eig.eigenvalues().maxCoeff();
      Vector6d delta = Vector6d::Zero();
      unconstrained.setZero();
      for (int i = 0; i < 6; ++i) {
        const Vector6d v = eig.eigenvectors().col(i);
        if (eig.eigenvalues()(i) > p.degenerate_ratio * largest)
          delta -= (v.dot(gradient) / eig.eigenvalues()(i)) * v;
        else
          unconstrained += v * v.transpose();
      }
      pose = apply(delta, pose);
      result.corrected = true;
      if (delta.head<3>().norm() < p.converged_translation && delta.tail<3>().norm() < p.converged_rotation) break;
    }
  }
  if (result.corrected && result.matched >= p.min_matches) {
    result.pose = pose;
    const double sigma2 = std::max(result.rms_residual * result.rms_residual, p.residual_floor * p.residual_floor);
    Covariance measured = Covariance::Zero();
    const double largest = eig.eigenvalues().maxCoeff();
    for (int i = 0; i < 6; ++i) {
      if (eig.eigenvalues()(i) <= p.degenerate_ratio * largest) continue;
      const Vector6d v = eig.eigenvectors().col(i);
      measured += (sigma2 / eig.eigenvalues()(i)) * v * v.transpose();
    }
    result.covariance = measured + unconstrained * prior_covariance * unconstrained;
    for (int k = 0; k < 6; ++k) result.constrained[k] = unconstrained(k, k) < 0.5;
  } else {
    result.corrected = false;
  }

  // 5. Insertion and merging of the confident nodes at the corrected pose.
  for (const FrameNode* n : confident) {
    const Eigen::Vector3d pm = result.pose * n->position;
    const Eigen::Vector3d nm = (result.pose.linear() * n->normal).normalized();
    const std::int64_t q = nearest_similar(s, pm, nm, p.merge_distance, min_dot);
    if (q >= 0) {
      MapNode& m = s.map[static_cast<std::size_t>(q)];
      const Eigen::Vector3d old = m.position;
      const double w = std::min(m.observations, 50.0);  // the map keeps adapting
      m.position = (w * m.position + pm) / (w + 1);
      m.normal = (w * m.normal + nm).normalized();
      if (n->label != 0) m.label = n->label;
      m.observations += 1;
      m.confidence = 1.0 - std::exp(-m.observations / p.confidence_observations);
      if (cell_key(old, s.cell) != cell_key(m.position, s.cell)) {
        hash_erase(s, m.id, old);
        hash_insert(s, m.id);
      }
      s.changed.push_back(m.id);
      ++result.merged;
    } else {
      const auto id = static_cast<std::uint32_t>(s.map.size());
      s.map.push_back({id, pm, nm, n->label, 1.0, 1.0 - std::exp(-1.0 / p.confidence_observations)});
      hash_insert(s, id);
      s.changed.push_back(id);
      ++result.inserted;
    }
  }
  return result;
}

}  // namespace felis::localization
