#include "felis/attention/affordance.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace felis::attention {
namespace {

constexpr float kPi = 3.14159265358979f;

void require(bool ok, const char* field, const char* rule, double value) {
  if (ok) return;
  std::ostringstream s;
  s << "affordance." << field << ": " << rule << " (got " << value << ")";
  throw std::invalid_argument(s.str());
}

bool positive(float v) { return std::isfinite(v) && v > 0; }

// Obstacle boxes of `objects` whose x-y gap is below merge_gap, joined until none are; `out` keeps
// its capacity (objects beyond it are left out, as the segmentation leaves out objects beyond its own).
void merge_obstacles(const AffordanceParams& prm, const std::vector<DetectedObject>& objects,
                     std::vector<DetectedObject>& out) {
  out.clear();
  for (const DetectedObject& ob : objects)
    if (ob.label == Label::kObstacle && out.size() < out.capacity()) out.push_back(ob);
  const auto lo = [](const DetectedObject& o) -> Eigen::Vector3f { return o.position - 0.5f * o.size; };
  const auto hi = [](const DetectedObject& o) -> Eigen::Vector3f { return o.position + 0.5f * o.size; };
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t a = 0; a < out.size() && !joined; ++a) {
      for (std::size_t b = a + 1; b < out.size(); ++b) {
        const Eigen::Vector3f la = lo(out[a]), ha = hi(out[a]), lb = lo(out[b]), hb = hi(out[b]);
        const float gap_x = std::max(la.x() - hb.x(), lb.x() - ha.x());
        const float gap_y = std::max(la.y() - hb.y(), lb.y() - ha.y());
        if (gap_x > prm.merge_gap || gap_y > prm.merge_gap) continue;
        const Eigen::Vector3f l = la.cwiseMin(lb), h = ha.cwiseMax(hb);
        DetectedObject& m = out[a];
        m.position = 0.5f * (l + h);
        m.size = h - l;
        m.height = std::max(m.height, out[b].height);
        m.nodes += out[b].nodes;
        m.density = static_cast<float>(m.nodes) / std::max(m.size.prod(), 1e-9f);
        out[b] = out.back();
        out.pop_back();
        joined = true;
        break;
      }
    }
  }
}

}  // namespace

void AffordanceParams::validate() const {
  require(std::isfinite(theta_non_h) && theta_non_h > 0 && theta_non_h < kPi / 2, "theta_non_h", "must be in (0, pi/2) rad",
          theta_non_h);
  require(positive(alpha_threshold), "alpha_threshold", "must be > 0 m per node", alpha_threshold);
  require(min_non_h_nodes >= 1, "min_non_h_nodes", "must be >= 1", min_non_h_nodes);
  require(std::isfinite(attention_margin) && attention_margin >= 0, "attention_margin", "must be >= 0 m", attention_margin);
  require(positive(min_radius), "min_radius", "must be > 0 m", min_radius);
  require(std::isfinite(max_radius) && max_radius >= min_radius, "max_radius", "must be >= min_radius m", max_radius);
  require(std::isfinite(min_pair_sine) && min_pair_sine >= 0 && min_pair_sine < 1, "min_pair_sine", "must be in [0, 1)",
          min_pair_sine);
  require(positive(track_gate), "track_gate", "must be > 0 m", track_gate);
  require(std::isfinite(merge_gap) && merge_gap >= 0, "merge_gap", "must be >= 0 m", merge_gap);
  require(track_timeout_ns >= 0, "track_timeout_ns", "must be >= 0 ns", static_cast<double>(track_timeout_ns));
  require(max_spheres >= 0, "max_spheres", "must be >= 0", max_spheres);
  require(max_obstacles >= 0, "max_obstacles", "must be >= 0", max_obstacles);
  require(up.allFinite() && std::abs(up.norm() - 1.0f) < 1e-3f, "up", "must be a unit vector, norm", up.norm());
  require(viewpoint.allFinite(), "viewpoint", "must be finite, x", viewpoint.x());
  require(std::isfinite(pathway.x_min) && pathway.x_max > pathway.x_min, "pathway.x_max", "must be > pathway.x_min m",
          pathway.x_max);
  require(positive(pathway.half_width), "pathway.half_width", "must be > 0 m", pathway.half_width);
  require(std::isfinite(neck.theta_off) && neck.theta_off >= neck.lower && neck.theta_off <= neck.upper, "neck.theta_off",
          "must lie within [neck.lower, neck.upper] rad", neck.theta_off);
  require(std::isfinite(neck.m_off), "neck.m_off", "must be finite", neck.m_off);
  require(std::isfinite(neck.rate) && neck.rate >= 0, "neck.rate", "must be >= 0 rad/s", neck.rate);
  require(std::isfinite(neck.lower) && std::isfinite(neck.upper) && neck.lower < neck.upper, "neck.upper",
          "must be > neck.lower rad", neck.upper);
  require(neck.pivot.allFinite(), "neck.pivot", "must be finite, x", neck.pivot.x());
  require(std::isfinite(neck.view_pitch), "neck.view_pitch", "must be finite rad", neck.view_pitch);
  require(positive(neck.half_fov) && neck.half_fov < kPi / 2, "neck.half_fov", "must be in (0, pi/2) rad", neck.half_fov);
}

AffordanceState::AffordanceState(const GngParams& gng, const AffordanceParams& params) {
  gng.validate();
  params.validate();
  const auto n = static_cast<std::size_t>(gng.max_nodes);
  node_normal.assign(n, Eigen::Vector3f::Zero());
  non_h.assign(n, 0);
  group.assign(n, -1);
  stack.reserve(n);
  members.reserve(n);
  attention.reserve(n);
  obstacles.reserve(static_cast<std::size_t>(params.max_obstacles));
  merged.reserve(64);
  neck_target = params.neck.theta_off;
}

float neck_rate(const NeckParams& neck, float theta, const Eigen::Vector3f* target) {
  // The law in the nose-up angle phi = -theta: neck_pitch turns about +y (felis_cat.yaml), so a
  // positive joint angle lowers the nose (REP-103).
  const float phi = -theta, phi_off = -neck.theta_off;
  float m_y = neck.m_off;
  if (target) {
    const Eigen::Vector3f d = *target - neck.pivot;
    const float elevation = std::atan2(d.z(), std::hypot(d.x(), d.y()));
    const float axis = phi - neck.view_pitch;
    m_y = -(elevation - axis) / neck.half_fov;  // image rows grow downwards
  }
  const float m = neck.m_off - m_y;
  return -neck.rate * std::tanh((phi_off - phi) + m * m * m) * std::pow(0.5f, phi * phi);
}

int attention_spheres(const AffordanceState& state, std::span<AttentionSphere> out) {
  const int n = static_cast<int>(std::min(out.size(), state.attention.size()));
  for (int i = 0; i < n; ++i) out[i] = state.attention[i].sphere;
  return n;
}

AffordanceStats affordance_step(const AffordanceParams& prm, const GngState& gng, const SegmentationState& seg,
                                AffordanceState& st, const AffordanceInput& in) {
  AffordanceStats stats;
  const int n_slots = static_cast<int>(gng.nodes.size());
  assert(static_cast<int>(st.node_normal.size()) == n_slots);
  const float cos_theta = std::cos(prm.theta_non_h);

  // Eq. 3.25: mean of the unit normals of consecutive edge pairs, each turned to face the sensor.
  for (int s = 0; s < n_slots; ++s) {
    const GngNode& n = gng.nodes[s];
    st.non_h[s] = 0;
    st.group[s] = -1;
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    if (n.alive && n.degree >= 2) {
      const Eigen::Vector3f to_view = prm.viewpoint - n.h;
      for (int k = 0; k < n.degree; ++k) {
        const Eigen::Vector3f a = n.h - gng.nodes[n.neighbour[k]].h;
        const Eigen::Vector3f b = n.h - gng.nodes[n.neighbour[(k + 1) % n.degree]].h;
        Eigen::Vector3f c = a.cross(b);
        const float len = c.norm();
        const float scale = a.norm() * b.norm();
        if (!(scale > 0) || len < prm.min_pair_sine * scale) continue;
        c /= len;
        sum += c.dot(to_view) < 0 ? -c : c;
      }
    }
    const float len = sum.norm();
    st.node_normal[s] = len > 1e-6f ? Eigen::Vector3f(sum / len) : Eigen::Vector3f::Zero();
    if (!n.alive || len <= 1e-6f) continue;
    if (!prm.pathway.contains_xy(n.h.x(), n.h.y())) continue;
    if (seg.node_label[s] == Label::kWall) continue;
    if (st.node_normal[s].dot(prm.up) < cos_theta) {
      st.non_h[s] = 1;
      ++stats.non_h_nodes;
    }
  }

  // Groups of connected non-homogeneous nodes, each a candidate attention area (Th. 3.3.2.1):
  // C_a their mean, R_a the farthest member from C_a (the thesis's "sum of argmax" read as the
  // maximum distance), alpha = R_a / N^(non-H) (Eq. 3.26).
  st.attention.clear();
  for (int s = 0; s < n_slots; ++s) {
    if (!st.non_h[s] || st.group[s] >= 0) continue;
    const int g = stats.groups++;
    st.members.clear();
    st.stack.clear();
    st.stack.push_back(s);
    st.group[s] = g;
    while (!st.stack.empty()) {
      const int v = st.stack.back();
      st.stack.pop_back();
      st.members.push_back(v);
      const GngNode& nv = gng.nodes[v];
      for (int i = 0; i < nv.degree; ++i) {
        const int w = nv.neighbour[i];
        if (st.non_h[w] && st.group[w] < 0) {
          st.group[w] = g;
          st.stack.push_back(w);
        }
      }
    }
    const int count = static_cast<int>(st.members.size());
    if (count < prm.min_non_h_nodes) continue;
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (int v : st.members) c += gng.nodes[v].h;
    c /= static_cast<float>(count);
    float r = 0;
    for (int v : st.members) r = std::max(r, (gng.nodes[v].h - c).norm());
    Attention a;
    a.sphere.center = c;
    a.sphere.radius = std::clamp(r + prm.attention_margin, prm.min_radius, prm.max_radius);
    a.alpha = r / static_cast<float>(count);
    a.non_h_nodes = count;
    // Closed loop (Th. 3.3.2.1): a compact group (alpha below its threshold) is attended; a
    // scattered one (noise over a wide area) is not.
    if (a.alpha < prm.alpha_threshold) st.attention.push_back(a);
  }
  std::sort(st.attention.begin(), st.attention.end(),
            [](const Attention& a, const Attention& b) { return a.non_h_nodes > b.non_h_nodes; });
  if (static_cast<int>(st.attention.size()) > prm.max_spheres) st.attention.resize(static_cast<std::size_t>(prm.max_spheres));
  stats.attended = static_cast<int>(st.attention.size());

  // Obstacles in the pathway, tracked by nearest centre (Th. 3.3.2.2), fragments merged first.
  merge_obstacles(prm, seg.objects, st.merged);
  for (TrackedObstacle& t : st.obstacles) t.seen = false;
  for (const DetectedObject& ob : st.merged) {
    TrackedObstacle* best = nullptr;
    float best_d = prm.track_gate;
    for (TrackedObstacle& t : st.obstacles) {
      const float d = (t.position - ob.position).norm();
      if (!t.seen && d <= best_d) {
        best_d = d;
        best = &t;
      }
    }
    if (!best) {
      if (static_cast<int>(st.obstacles.size()) >= prm.max_obstacles) continue;
      st.obstacles.emplace_back();
      best = &st.obstacles.back();
      best->id = st.next_track_id++;
      best->first_seen_ns = in.stamp_ns;
    }
    best->position = ob.position;
    best->size = ob.size;
    best->height = ob.height;
    best->last_seen_ns = in.stamp_ns;
    best->seen = true;
    ++stats.obstacles;
  }
  std::erase_if(st.obstacles, [&](const TrackedObstacle& t) { return in.stamp_ns - t.last_seen_ns > prm.track_timeout_ns; });
  std::sort(st.obstacles.begin(), st.obstacles.end(), [](const TrackedObstacle& a, const TrackedObstacle& b) {
    return a.position.head<2>().squaredNorm() < b.position.head<2>().squaredNorm();
  });

  // Neck (Th. 3.3.1): look at the largest attended area, else return to theta_off.
  const Eigen::Vector3f* target = st.attention.empty() ? nullptr : &st.attention.front().sphere.center;
  st.neck_rate = neck_rate(prm.neck, in.neck_angle, target);
  st.neck_target = std::clamp(in.neck_angle + st.neck_rate * in.dt, prm.neck.lower, prm.neck.upper);
  return stats;
}

}  // namespace felis::attention
