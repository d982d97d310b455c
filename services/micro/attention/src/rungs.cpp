#include "felis/attention/rungs.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace felis::attention {
namespace {

void require(bool ok, const char* field, const char* rule, double value) {
  if (ok) return;
  std::ostringstream s;
  s << "rungs." << field << ": " << rule << " (got " << value << ")";
  throw std::invalid_argument(s.str());
}

bool positive(float v) { return std::isfinite(v) && v > 0; }

std::uint32_t next_u32(std::uint64_t& s) {
  s = s * 6364136223846793005ULL + 1442695040888963407ULL;
  const std::uint64_t old = s;
  const auto x = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
  const auto rot = static_cast<std::uint32_t>(old >> 59u);
  return (x >> rot) | (x << ((32u - rot) & 31u));
}

std::uint32_t below(std::uint64_t& s, std::uint32_t n) {
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(next_u32(s)) * n) >> 32);
}

// Inliers and outliers of the axis a + t dir, t in [0, length] (Fig. 3.8 / 5.48).
struct AxisFit {
  int inliers = 0, outliers = 0;
  float t_min = 0, t_max = 0;       // extreme projections of the inliers (v^(1), v^(2) of Alg. 15)
  Eigen::Vector3f e1 = Eigen::Vector3f::Zero();  // Delta e_1 (Eq. 3.10 / 5.36)
  Eigen::Vector3f e2 = Eigen::Vector3f::Zero();  // Delta e_2 (Eq. 3.11 / 5.37)
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // sum of inlier node normals
  float perp2 = 0;                                   // sum of squared distances to the axis
};

// Classifies every node against the axis; inliers get mark[s] = tag. With `connected_from` >= 0
// only inliers connected to that node over inlier edges count (Get_Connection_Condition).
AxisFit fit_axis(const RungParams& p, const GngState& gng, const AffordanceState& aff, RungState& st,
                 const Eigen::Vector3f& a, const Eigen::Vector3f& b, int connected_from, std::int32_t tag) {
  AxisFit fit;
  const float len = (b - a).norm();
  const Eigen::Vector3f dir = (b - a) / len;
  const float reach = p.inlier_radius;
  for (int s = 0; s < static_cast<int>(gng.nodes.size()); ++s) {
    const GngNode& n = gng.nodes[s];
    if (!n.alive) continue;
    const Eigen::Vector3f r = n.h - a;
    const float t = r.dot(dir);
    if (t < -reach || t > len + reach) continue;
    const float d = (r - t * dir).norm();
    if (d < p.inlier_radius) {
      st.mark[s] = tag;
    } else if (d < p.outlier_radius) {
      ++fit.outliers;
    }
  }
  st.members.clear();
  if (connected_from >= 0) {
    if (st.mark[connected_from] != tag) return fit;
    st.stack.clear();
    st.stack.push_back(connected_from);
    st.mark[connected_from] = -tag;
    while (!st.stack.empty()) {
      const int v = st.stack.back();
      st.stack.pop_back();
      st.members.push_back(v);
      const GngNode& nv = gng.nodes[v];
      for (int i = 0; i < nv.degree; ++i) {
        const int w = nv.neighbour[i];
        if (st.mark[w] == tag) {
          st.mark[w] = -tag;
          st.stack.push_back(w);
        }
      }
    }
  } else {
    for (int s = 0; s < static_cast<int>(gng.nodes.size()); ++s) {
      if (st.mark[s] == tag) st.members.push_back(s);
    }
  }
  fit.t_min = len;
  fit.t_max = 0;
  for (int s : st.members) {
    const Eigen::Vector3f r = gng.nodes[s].h - a;
    const float t = r.dot(dir);
    const Eigen::Vector3f perp = r - t * dir;
    const float w = std::clamp(t / len, 0.0f, 1.0f);
    fit.e1 += (1 - w) * perp;
    fit.e2 += w * perp;
    fit.perp2 += perp.squaredNorm();
    fit.normal += aff.node_normal[s];
    fit.t_min = std::min(fit.t_min, t);
    fit.t_max = std::max(fit.t_max, t);
  }
  fit.inliers = static_cast<int>(st.members.size());
  if (fit.inliers > 0) {
    // Interpolation weights average 1/2: doubled so that a uniform offset is corrected in full.
    fit.e1 *= 2.0f / static_cast<float>(fit.inliers);
    fit.e2 *= 2.0f / static_cast<float>(fit.inliers);
  }
  return fit;
}

// Eq. 3.7 / 5.34.
float evaluation(const AxisFit& f, float length) {
  return length > 0 ? (static_cast<float>(f.inliers) / (1.0f + static_cast<float>(f.outliers))) / length : 0.0f;
}

void describe(const RungParams& p, const AxisFit& f, Rung& r) {
  r.inliers = f.inliers;
  r.outliers = f.outliers;
  r.diameter = f.inliers > 0 ? 2.0f * std::sqrt(2.0f * f.perp2 / static_cast<float>(f.inliers)) : 0.0f;
  const Eigen::Vector3f dir = (r.end - r.start).normalized();
  const Eigen::Vector3f n = f.normal - f.normal.dot(dir) * dir;
  r.grasp_direction = n.norm() > 1e-6f ? Eigen::Vector3f(-n.normalized()) : Eigen::Vector3f::Zero();
  r.evaluation = evaluation(f, r.length());
  r.safe = r.length() >= 2 * p.end_margin + p.tightness;
  r.safe_start = r.safe ? Eigen::Vector3f(r.start + p.end_margin * dir) : r.start;
  r.safe_end = r.safe ? Eigen::Vector3f(r.end - p.end_margin * dir) : r.end;
}

// A bar from a to b lies on the tracked rung `o`: about parallel, near its axis line, and
// overlapping it or within merge_distance of its ends (two halves of one bar are one rung).
bool same_bar(const RungParams& p, const Rung& o, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3f od = (o.end - o.start).normalized();
  if (std::abs(od.dot((b - a).normalized())) < 0.9f) return false;
  const Eigen::Vector3f mid = 0.5f * (a + b) - o.start;
  if ((mid - mid.dot(od) * od).norm() >= p.merge_distance) return false;
  const float ta = (a - o.start).dot(od), tb = (b - o.start).dot(od);
  return std::max(ta, tb) >= -p.merge_distance && std::min(ta, tb) <= o.length() + p.merge_distance;
}

// Grows `o` along its axis to cover the bar from a to b.
void absorb(Rung& o, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3f od = (o.end - o.start).normalized();
  const Eigen::Vector3f origin = o.start;
  const float ta = (a - origin).dot(od), tb = (b - origin).dot(od);
  const float t0 = std::min({0.0f, ta, tb}), t1 = std::max({o.length(), ta, tb});
  o.start = origin + t0 * od;
  o.end = origin + t1 * od;
}

// A rung is about level (a ladder's rungs); a chain of nodes between two rungs is not.
bool level_enough(const RungParams& p, const Rung& r) {
  const float sine = std::abs((r.end - r.start).normalized().dot(p.up));
  return sine <= std::sin(p.max_tilt) + 1e-6f;
}

}  // namespace

void RungParams::validate() const {
  require(std::isfinite(min_strength) && min_strength >= 1, "min_strength", "must be >= 1", min_strength);
  require(positive(lambda_theta), "lambda_theta", "must be > 0 1/m", lambda_theta);
  require(positive(min_length), "min_length", "must be > 0 m", min_length);
  require(std::isfinite(max_length) && max_length > min_length, "max_length", "must be > min_length m", max_length);
  require(positive(inlier_radius), "inlier_radius", "must be > 0 m", inlier_radius);
  require(std::isfinite(outlier_radius) && outlier_radius > inlier_radius, "outlier_radius", "must be > inlier_radius m",
          outlier_radius);
  require(positive(tightness), "tightness", "must be > 0 m", tightness);
  require(std::isfinite(correction_gain) && correction_gain >= 0 && correction_gain <= 1, "correction_gain",
          "must be in [0, 1]", correction_gain);
  require(std::isfinite(merge_distance) && merge_distance >= 0, "merge_distance", "must be >= 0 m", merge_distance);
  require(std::isfinite(end_margin) && end_margin >= 0, "end_margin", "must be >= 0 m", end_margin);
  require(std::isfinite(max_tilt) && max_tilt > 0 && max_tilt <= 1.5707964f, "max_tilt", "must be in (0, pi/2] rad", max_tilt);
  require(up.allFinite() && std::abs(up.norm() - 1.0f) < 1e-3f, "up", "must be a unit vector, norm", up.norm());
  require(min_inliers >= 2, "min_inliers", "must be >= 2", min_inliers);
  require(candidates_per_frame >= 0, "candidates_per_frame", "must be >= 0", candidates_per_frame);
  require(std::isfinite(age_initial) && age_initial >= 0, "age_initial", "must be >= 0", age_initial);
  require(std::isfinite(age_detected) && age_detected > age_initial, "age_detected", "must be > age_initial", age_detected);
  require(std::isfinite(age_max) && age_max >= age_detected, "age_max", "must be >= age_detected", age_max);
  require(max_rungs >= 0, "max_rungs", "must be >= 0", max_rungs);
}

RungState::RungState(const GngParams& gng, const RungParams& params) {
  gng.validate();
  params.validate();
  const auto n = static_cast<std::size_t>(gng.max_nodes);
  rungs.reserve(static_cast<std::size_t>(params.max_rungs));
  strong.reserve(n);
  mark.assign(n, 0);
  stack.reserve(n);
  members.reserve(n);
  rng = params.seed * 0x9E3779B97F4A7C15ULL + 1;
}

RungStats rung_step(const RungParams& p, const GngState& gng, const AffordanceState& aff, RungState& st,
                    const SegmentationState* seg) {
  RungStats stats;
  std::int32_t tag = 1;
  const auto next_tag = [&] {
    if (++tag > (1 << 30)) tag = 1;
    std::fill(st.mark.begin(), st.mark.end(), 0);
    return tag;
  };
  std::fill(st.mark.begin(), st.mark.end(), 0);

  // Tracked rungs: correct the axis towards its inliers (Eq. 3.10-3.13 / 5.36-5.39), then age.
  for (Rung& r : st.rungs) {
    if (r.length() <= 0) {
      r.age = -1;
      continue;
    }
    const AxisFit f = fit_axis(p, gng, aff, st, r.start, r.end, -1, next_tag());
    if (f.inliers >= p.min_inliers) {
      const Eigen::Vector3f dir = (r.end - r.start).normalized();
      const Eigen::Vector3f s = r.start + f.t_min * dir, e = r.start + f.t_max * dir;
      r.start += p.correction_gain * ((s - r.start) + f.e1);
      r.end += p.correction_gain * ((e - r.end) + f.e2);
    }
    const AxisFit g = r.length() > 0 ? fit_axis(p, gng, aff, st, r.start, r.end, -1, next_tag()) : AxisFit{};
    describe(p, g, r);
    const bool pass = g.inliers >= p.min_inliers && r.evaluation >= p.lambda_theta && r.diameter <= p.tightness &&
                      r.length() >= p.min_length && level_enough(p, r);
    r.age = std::min(p.age_max, r.age + (pass ? 1.0f : -1.0f));
  }
  // Two tracks corrected onto the same bar: the younger one goes.
  for (std::size_t i = 0; i < st.rungs.size(); ++i) {
    for (std::size_t j = 0; j < st.rungs.size(); ++j) {
      Rung& a = st.rungs[i];
      Rung& b = st.rungs[j];
      if (i == j || a.age < 0 || b.age < 0 || b.age > a.age || (b.age == a.age && j < i)) continue;
      if (!same_bar(p, a, b.start, b.end)) continue;
      absorb(a, b.start, b.end);
      b.age = -1;
    }
  }
  const auto before = st.rungs.size();
  std::erase_if(st.rungs, [](const Rung& r) { return r.age < 0; });
  stats.removed = static_cast<int>(before - st.rungs.size());

  // New candidates from random pairs of strong nodes (Alg. 14 lines 6-9, Alg. 15).
  st.strong.clear();
  for (int s = 0; s < static_cast<int>(gng.nodes.size()); ++s) {
    if (!gng.nodes[s].alive || gng.nodes[s].strength < p.min_strength) continue;
    if (seg && (seg->node_label[s] == Label::kWall || seg->node_label[s] == Label::kSafeGround)) continue;
    st.strong.push_back(s);
  }
  const auto n_strong = static_cast<std::uint32_t>(st.strong.size());
  for (int c = 0; c < p.candidates_per_frame && n_strong >= 2; ++c) {
    const int n1 = st.strong[below(st.rng, n_strong)];
    const int n2 = st.strong[below(st.rng, n_strong)];
    const Eigen::Vector3f a = gng.nodes[n1].h, b = gng.nodes[n2].h;
    const float len = (b - a).norm();
    if (n1 == n2 || len < p.min_length || len > p.max_length) continue;
    ++stats.candidates;
    const AxisFit f = fit_axis(p, gng, aff, st, a, b, n1, next_tag());
    if (st.mark[n2] != -tag || f.inliers < p.min_inliers) continue;  // n2 not connected to n1 (Fig. 5.47)
    const Eigen::Vector3f dir = (b - a) / len;
    Rung r;
    r.start = a + f.t_min * dir;
    r.end = a + f.t_max * dir;
    if (r.length() < p.min_length) continue;
    describe(p, f, r);
    if (r.evaluation < p.lambda_theta || r.diameter > p.tightness || !level_enough(p, r)) continue;  // Eq. 3.8 / 5.35
    const bool known = std::any_of(st.rungs.begin(), st.rungs.end(), [&](const Rung& o) { return same_bar(p, o, r.start, r.end); });
    if (known || static_cast<int>(st.rungs.size()) >= p.max_rungs) continue;
    r.id = st.next_id++;
    r.age = p.age_initial;
    st.rungs.push_back(r);
    ++stats.accepted;
  }
  for (Rung& r : st.rungs) {
    r.detected = r.age > p.age_detected;
    stats.detected += r.detected;
  }
  return stats;
}

}  // namespace felis::attention
