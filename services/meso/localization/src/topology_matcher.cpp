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
constexpr double kResearchTranslation = 0.01;  // m, a sixth of the map's node spacing
constexpr double kResearchRotation = 0.003;    // rad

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
// Only the cells the ball overlaps are visited.
std::int64_t nearest_similar(const MatcherState& s, const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
                             double radius, double min_dot) {
  std::int64_t best = -1;
  double best_d2 = radius * radius;
  const Eigen::Vector3d lo = ((p.array() - radius) / s.cell).floor(), hi = ((p.array() + radius) / s.cell).floor();
  for (double cx = lo.x(); cx <= hi.x(); ++cx)
    for (double cy = lo.y(); cy <= hi.y(); ++cy)
      for (double cz = lo.z(); cz <= hi.z(); ++cz) {
        const auto it = s.cells.find(cell_key(Eigen::Vector3d(cx + 0.5, cy + 0.5, cz + 0.5) * s.cell, s.cell));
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

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The left perturbation about the map origin (the covariance's convention) from one
// about `c` (the base): t_o = t_c + c x w. About the base, the rotation is not mixed with
// translation by lever arms of metres, so the degeneracy test compares like with like.
Covariance about_origin(const Eigen::Vector3d& c) {
  Covariance a = Covariance::Identity();
  a.topRightCorner<3, 3>() = skew(c);
  return a;
}

// The departure of `pose` from `prior` as a left perturbation about `c`.
Vector6d departure_about(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& prior, const Eigen::Vector3d& c) {
  const Eigen::Isometry3d d = pose * prior.inverse();
  Vector6d e;
  e.head<3>() = d.translation() - c + d.linear() * c;
  const Eigen::AngleAxisd aa(d.linear());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

// Applies a left perturbation about `c`: translation delta.head<3>(), rotation vector delta.tail<3>().
Eigen::Isometry3d apply_about(const Vector6d& delta, const Eigen::Vector3d& c, const Eigen::Isometry3d& pose) {
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  const double angle = delta.tail<3>().norm();
  if (angle > 0) step.linear() = Eigen::AngleAxisd(angle, delta.tail<3>() / angle).toRotationMatrix();
  step.translation() = delta.head<3>() + c - step.linear() * c;
  return step * pose;
}

}  // namespace

void MatcherParams::validate() const {
  require(stable_frames >= 1 && stable_frames <= MatcherState::kMaxStableFrames, "stable_frames", stable_frames,
          "must lie in [1, 16]");
  require(gng_lag >= 0 && gng_lag <= 1000, "gng_lag", gng_lag, "must lie in [0, 1000] frames");
  require(lag_scale > 0 && std::isfinite(lag_scale), "lag_scale", lag_scale, "must be > 0 m");
  require(stable_angle > 0 && stable_angle < M_PI, "stable_angle", stable_angle, "must lie in (0, pi) rad");
  require(stable_distance > 0 && std::isfinite(stable_distance), "stable_distance", stable_distance, "must be > 0 m");
  require(stable_fraction >= 0 && stable_fraction <= 1, "stable_fraction", stable_fraction, "must lie in [0, 1]");
  require(match_radius > 0 && std::isfinite(match_radius), "match_radius", match_radius, "must be > 0 m");
  require(normal_angle > 0 && normal_angle < M_PI_2, "normal_angle", normal_angle, "must lie in (0, pi/2) rad");
  require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
  require(converged_translation > 0, "converged_translation", converged_translation, "must be > 0 m");
  require(converged_rotation > 0, "converged_rotation", converged_rotation, "must be > 0 rad");
  require(degenerate_ratio > 0 && degenerate_ratio < 1, "degenerate_ratio", degenerate_ratio, "must lie in (0, 1)");
  require(min_matches >= 3, "min_matches", min_matches, "must be >= 3");
  require(merge_distance > 0 && merge_distance <= match_radius, "merge_distance", merge_distance,
          "must lie in (0, match_radius] m");
  require(merge_weight_cap >= 1, "merge_weight_cap", merge_weight_cap, "must be >= 1");
  require(confidence_observations > 0, "confidence_observations", confidence_observations, "must be > 0");
  require(residual_floor > 0, "residual_floor", residual_floor, "must be > 0 m");
  require(max_range > 0, "max_range", max_range, "must be > 0 m");
  require(label_normal_tolerance > 0 && label_normal_tolerance <= M_PI_2, "label_normal_tolerance", label_normal_tolerance,
          "must lie in (0, pi/2] rad");
  require(robust_scale > 0 && std::isfinite(robust_scale), "robust_scale", robust_scale, "must be > 0 m");
  require(independent_matches > 0 && std::isfinite(independent_matches), "independent_matches", independent_matches, "must be > 0");
  require(prior_floor_translation > 0 && std::isfinite(prior_floor_translation), "prior_floor_translation",
          prior_floor_translation, "must be > 0 m");
  require(prior_floor_rotation > 0 && std::isfinite(prior_floor_rotation), "prior_floor_rotation", prior_floor_rotation,
          "must be > 0 rad");
  require(prior_floor_tilt > 0 && std::isfinite(prior_floor_tilt), "prior_floor_tilt", prior_floor_tilt, "must be > 0 rad");
  require(gate_chi2 > 0, "gate_chi2", gate_chi2, "must be > 0 (infinity: no gate)");
}

MatcherState::MatcherState(const MatcherParams& params) : cell(2 * params.match_radius) { params.validate(); }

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
  ++s.frames;
  // The prior as used: never more certain than the floors per frame (a standing robot's odometry
  // grows no covariance, and the match must still be able to move the pose).
  Covariance prior_used = prior_covariance;
  prior_used.diagonal().head<3>().array() += p.prior_floor_translation * p.prior_floor_translation;
  prior_used(3, 3) += p.prior_floor_tilt * p.prior_floor_tilt;
  prior_used(4, 4) += p.prior_floor_tilt * p.prior_floor_tilt;
  prior_used(5, 5) += p.prior_floor_rotation * p.prior_floor_rotation;
  result.covariance = prior_used;

  // 1. Confidence nodes (Th. 5.1.1): a stable normal, and a plane that stays put in the prior's
  // frame (motion along the node's own normal, compared over the window with the base's).
  const double stable_dot = std::cos(p.stable_angle);
  const auto window = static_cast<std::size_t>(p.stable_frames);
  const Eigen::Vector3d base = prior.translation();
  // GNG lag: a node trails the scene by about gng_lag frames of the base's motion, i.e. by
  // lag (t + w x p) ((t, w) the base's motion in base_link since the last frame); the part along
  // its normal biases the match, so it lowers the node's weight. (Moving the nodes forward by it
  // instead made the drift no better on the tuning runs: the lag is not a pure delay.)
  const Eigen::Isometry3d increment = s.frames > 1 ? Eigen::Isometry3d(s.last_pose.inverse() * prior) : Eigen::Isometry3d::Identity();
  const Eigen::Vector3d lag_t = p.gng_lag * increment.translation();
  const Eigen::AngleAxisd lag_aa(increment.linear());
  const Eigen::Vector3d lag_w = p.gng_lag * lag_aa.angle() * lag_aa.axis();
  s.compensated.assign(frame.begin(), frame.end());
  s.lags.assign(frame.size(), 0.0);
  std::vector<const FrameNode*> confident;
  const Eigen::Vector3d up = prior.linear().transpose() * Eigen::Vector3d::UnitZ();  // in base_link
  const double ground_min_up = std::cos(p.label_normal_tolerance), wall_max_up = std::sin(p.label_normal_tolerance);
  const auto label_consistent = [&](const FrameNode& n) {
    const double n_up = std::abs(n.normal.dot(up));
    if (n.label == kLabelSafeGround) return n_up >= ground_min_up;
    if (n.label == kLabelWall) return n_up <= wall_max_up;
    return p.match_unknown || (n.label != kLabelUnknown && n.label != kLabelUnspecified);
  };
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const FrameNode& n = s.compensated[i];
    if (!n.position.allFinite() || !n.normal.allFinite() || n.position.norm() > p.max_range) continue;
    if (!label_consistent(n)) continue;
    s.lags[i] = std::abs(n.normal.dot(lag_t + lag_w.cross(n.position)));
    const Eigen::Vector3d pos = prior * n.position;
    const Eigen::Vector3d nor = (prior.linear() * n.normal).normalized();
    auto [it, fresh] = s.tracks.try_emplace(n.gng_id);
    auto& track = it->second;
    const bool continued = !fresh && track.frame + 1 == s.frames && track.normal.dot(nor) >= stable_dot;
    track.stable = continued ? track.stable + 1 : 1;
    // Ring of the last `window` frames; the slot written now held the oldest one.
    const std::size_t slot = static_cast<std::size_t>(track.stable - 1) % window;
    const std::size_t oldest = static_cast<std::size_t>(track.stable) % window;
    track.positions[slot] = pos;
    track.bases[slot] = base;
    track.normal = nor;
    track.frame = s.frames;
    if (track.stable < p.stable_frames) continue;
    const std::size_t first = window == 1 ? slot : oldest;
    const double moved = std::abs(nor.dot(pos - track.positions[first]));
    const double base_moved = std::abs(nor.dot(base - track.bases[first]));
    if (moved <= p.stable_distance + p.stable_fraction * base_moved) confident.push_back(&n);
  }
  if (s.frames % 64 == 0) std::erase_if(s.tracks, [&](const auto& kv) { return kv.second.frame + 1 < s.frames; });
  result.confident = static_cast<int>(confident.size());

  // 2-4. Correspondences and the 6D point-to-plane match (Eq. 5.3-5.6), re-found every
  // iteration, Cauchy-weighted, fused with the prior's information.
  const double min_dot = std::cos(p.normal_angle);
  // Solved about the prior's base position; covariances in and out are about the map origin.
  const Covariance to_origin = about_origin(base);
  Covariance to_base = Covariance::Identity();
  to_base.topRightCorner<3, 3>() = -skew(base);
  const Covariance prior_centred = to_base * prior_used * to_base.transpose();
  const Covariance prior_information = prior_centred.ldlt().solve(Covariance::Identity());
  Eigen::Isometry3d pose = prior;
  Covariance information = Covariance::Zero();   // the match's, constrained directions, 1/m^2
  Covariance constrained_projector = Covariance::Zero();
  Covariance match_covariance = Covariance::Zero();  // pseudo-inverse of `information`
  Covariance unconstrained = Covariance::Identity();
  Covariance fused = prior_information;
  Eigen::SelfAdjointEigenSolver<Covariance> eig;
  const double c2 = p.robust_scale * p.robust_scale, l2 = p.lag_scale * p.lag_scale;
  double sigma2 = p.residual_floor * p.residual_floor;
  bool solved = false;
  if (!s.map.empty() && static_cast<int>(confident.size()) >= p.min_matches) {
    // Correspondences are re-found while the pose still moves by more than a fraction of the
    // node spacing since they were found (the searches are most of the time).
    std::vector<std::int64_t> partner(confident.size(), -1);
    Vector6d since_search = Vector6d::Constant(1e9);
    for (int iteration = 0; iteration < p.max_iterations; ++iteration) {
      const bool search = since_search.head<3>().norm() > kResearchTranslation || since_search.tail<3>().norm() > kResearchRotation;
      if (search) since_search.setZero();
      Covariance normal = Covariance::Zero();
      Vector6d gradient = Vector6d::Zero();
      double sum_sq = 0, sum_w = 0;
      int matched = 0;
      for (std::size_t i = 0; i < confident.size(); ++i) {
        const FrameNode* n = confident[i];
        const double lag = s.lags[static_cast<std::size_t>(n - s.compensated.data())];
        const Eigen::Vector3d pm = pose * n->position;
        if (search) partner[i] = nearest_similar(s, pm, pose.linear() * n->normal, p.match_radius, min_dot);
        const std::int64_t q = partner[i];
        if (q < 0) continue;
        const MapNode& m = s.map[static_cast<std::size_t>(q)];
        // Eq. 5.3's residual (Q_n - A_n) . v, with the map node's normal as the plane.
        const double r = m.normal.dot(pm - m.position);
        Vector6d j;
        j.head<3>() = m.normal;
        j.tail<3>() = (pm - base).cross(m.normal);
        if (!p.ground_constrains_horizontal && n->label == kLabelSafeGround) j(0) = j(1) = j(5) = 0;
        // Cauchy on the residual and on the lag the node may still carry along its normal.
        const double w = (0.5 + 0.5 * m.confidence) / ((1.0 + r * r / c2) * (1.0 + lag * lag / l2));
        normal += w * j * j.transpose();
        gradient += w * j * r;
        sum_sq += w * r * r;
        sum_w += w;
        ++matched;
      }
      result.matched = matched;
      result.iterations = iteration + 1;
      if (matched < p.min_matches) break;
      result.rms_residual = std::sqrt(sum_sq / sum_w);
      sigma2 = std::max(result.rms_residual * result.rms_residual, p.residual_floor * p.residual_floor) *
               std::max(1.0, sum_w / p.independent_matches);
      // Degeneracy on the match alone: the prior must not hide an unconstrained direction.
      eig.compute(normal);
      const double largest = eig.eigenvalues().maxCoeff();
      information.setZero();
      constrained_projector.setZero();
      match_covariance.setZero();
      for (int i = 0; i < 6; ++i) {
        const Vector6d v = eig.eigenvectors().col(i);
        if (eig.eigenvalues()(i) <= p.degenerate_ratio * largest) continue;
        information += (eig.eigenvalues()(i) / sigma2) * v * v.transpose();
        match_covariance += (sigma2 / eig.eigenvalues()(i)) * v * v.transpose();
        constrained_projector += v * v.transpose();
      }
      unconstrained = Covariance::Identity() - constrained_projector;
      const Vector6d e = departure_about(pose, prior, base);
      fused = information + prior_information;
      const Vector6d g = constrained_projector * gradient / sigma2 + prior_information * e;
      const Vector6d delta = -fused.ldlt().solve(g);
      pose = apply_about(delta, base, pose);
      since_search += delta.cwiseAbs();
      solved = true;
      if (delta.head<3>().norm() < p.converged_translation && delta.tail<3>().norm() < p.converged_rotation) break;
    }
  }
  if (solved && result.matched >= p.min_matches) {
    const Vector6d e = departure_about(pose, prior, base);
    // 5. Gate: the correction against the innovation covariance (prior + match).
    result.chi2 = e.dot((prior_centred + match_covariance).ldlt().solve(e));
    for (int k = 0; k < 6; ++k) result.constrained[k] = unconstrained(k, k) < 0.5;
    if (result.chi2 <= p.gate_chi2) {
      result.pose = pose;
      result.covariance = to_origin * fused.ldlt().solve(Covariance::Identity()) * to_origin.transpose();
      result.covariance = 0.5 * (result.covariance + result.covariance.transpose());
      result.corrected = true;
    } else {
      result.gated = true;
    }
  }
  // A gated frame disagrees with its prior: one of them is wrong, so the map is left alone.
  s.last_pose = result.pose;
  if (result.gated) return result;

  // 6. Insertion and merging of the confident nodes at the corrected pose.
  for (const FrameNode* n : confident) {
    const Eigen::Vector3d pm = result.pose * n->position;
    const Eigen::Vector3d nm = (result.pose.linear() * n->normal).normalized();
    const std::int64_t q = nearest_similar(s, pm, nm, p.merge_distance, min_dot);
    if (q >= 0) {
      MapNode& m = s.map[static_cast<std::size_t>(q)];
      const Eigen::Vector3d old = m.position;
      const double w = std::min(m.observations, p.merge_weight_cap);  // the map keeps adapting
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
