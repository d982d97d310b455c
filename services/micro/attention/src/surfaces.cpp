#include "felis/attention/surfaces.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace felis::attention {
namespace {

constexpr float kPi = 3.14159265358979f;

void require(bool ok, const char* field, const char* rule, float value) {
  if (ok) return;
  std::ostringstream s;
  s << "segmentation." << field << ": " << rule << " (got " << value << ")";
  throw std::invalid_argument(s.str());
}

bool is_angle(float a) { return std::isfinite(a) && a > 0 && a < kPi; }

int find_root(std::vector<std::int32_t>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

void unite(std::vector<std::int32_t>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

bool has_vertex(const Facet& f, int v) { return f.v[0] == v || f.v[1] == v || f.v[2] == v; }

bool candidate(Label l) { return l == Label::kObstacle; }

}  // namespace

const char* label_name(Label label) {
  switch (label) {
    case Label::kUnspecified: return "unspecified";
    case Label::kUnknown: return "unknown";
    case Label::kSafeGround: return "safe_ground";
    case Label::kWall: return "wall";
    case Label::kObstacle: return "obstacle";
    case Label::kObject: return "object";
  }
  return "?";
}

void SegmentationParams::validate() const {
  require(is_angle(psi), "psi", "must be an angle in (0, pi) rad", psi);
  require(is_angle(region_angle), "region_angle", "must be an angle in (0, pi) rad", region_angle);
  require(is_angle(slope_limit) && slope_limit < kPi / 2, "slope_limit", "must be in (0, pi/2) rad", slope_limit);
  require(slope_tolerance >= 0 && slope_limit + slope_tolerance < wall_angle, "slope_tolerance",
          "must be >= 0 with slope_limit + slope_tolerance < wall_angle", slope_tolerance);
  require(is_angle(wall_angle) && wall_angle < kPi / 2, "wall_angle", "must be in (0, pi/2) rad", wall_angle);
  require(std::isfinite(wall_min_height) && wall_min_height > 0, "wall_min_height", "must be > 0 m", wall_min_height);
  require(std::isfinite(obstacle_min_height) && obstacle_min_height >= 0, "obstacle_min_height", "must be >= 0 m",
          obstacle_min_height);
  require(std::isfinite(step_height) && step_height >= 0, "step_height", "must be >= 0 m", step_height);
  require(std::isfinite(local_ground_radius) && local_ground_radius >= 0, "local_ground_radius", "must be >= 0 m",
          local_ground_radius);
  require(std::isfinite(edge_margin) && edge_margin >= 0, "edge_margin", "must be >= 0 m", edge_margin);
  require(up.allFinite() && std::abs(up.norm() - 1.0f) < 1e-3f, "up", "must be a unit vector, norm", up.norm());
  require(viewpoint.allFinite(), "viewpoint", "must be finite, x", viewpoint.x());
  require(std::isfinite(pathway.x_min) && pathway.x_max > pathway.x_min, "pathway.x_max", "must be > pathway.x_min m",
          pathway.x_max);
  require(std::isfinite(pathway.half_width) && pathway.half_width > 0, "pathway.half_width", "must be > 0 m",
          pathway.half_width);
}

SegmentationState::SegmentationState(const GngParams& gng) {
  gng.validate();
  const auto n = static_cast<std::size_t>(gng.max_nodes);
  max_facets = 4 * n;
  facets.reserve(max_facets);
  regions.reserve(max_facets);
  objects.reserve(64);
  node_label.assign(n, Label::kUnspecified);
  node_region.assign(n, -1);
  node_object.assign(n, -1);
  incidence_offset.assign(n + 1, 0);
  incidence.assign(3 * max_facets, -1);
  queue.reserve(max_facets);
  parent.reserve(max_facets);
  boxes.reserve(4 * objects.capacity());
  ground_around.reserve(objects.capacity());
  graph_extent.reserve(objects.capacity());
}

float height_above_ground(const SegmentationState& s, const Eigen::Vector3f& p) {
  return s.ground_normal.dot(p) - s.ground_offset;
}

Label classify_surface(const SegmentationParams& prm, float slope, float min_height, float max_height,
                       bool connected_to_ground) {
  if (slope <= prm.slope_limit + prm.slope_tolerance && (connected_to_ground || min_height <= prm.step_height)) {
    return Label::kSafeGround;
  }
  if (std::abs(slope - kPi / 2) <= kPi / 2 - prm.wall_angle && max_height >= prm.wall_min_height) return Label::kWall;
  return Label::kObstacle;
}

Label classify_object(const SegmentationParams& prm, float height, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  if (height < prm.obstacle_min_height) return Label::kSafeGround;
  const bool in_path = hi.x() >= prm.pathway.x_min && lo.x() <= prm.pathway.x_max && hi.y() >= -prm.pathway.half_width &&
                       lo.y() <= prm.pathway.half_width;
  return in_path ? Label::kObstacle : Label::kObject;
}

SegmentationStats segment(const SegmentationParams& prm, const GngState& gng, SegmentationState& st) {
  SegmentationStats stats;
  const int n_slots = static_cast<int>(gng.nodes.size());
  assert(static_cast<int>(st.node_label.size()) == n_slots);
  st.facets.clear();
  st.regions.clear();
  st.objects.clear();
  std::fill(st.node_label.begin(), st.node_label.end(), Label::kUnspecified);
  std::fill(st.node_region.begin(), st.node_region.end(), -1);
  std::fill(st.node_object.begin(), st.node_object.end(), -1);

  // Facets: triangles of mutually connected nodes, each found once (a < b < c), Eq. 3.1 normals.
  for (int a = 0; a < n_slots && !stats.facets_truncated; ++a) {
    const GngNode& na = gng.nodes[a];
    if (!na.alive) continue;
    for (int i = 0; i < na.degree; ++i) {
      const int b = na.neighbour[i];
      if (b <= a) continue;
      for (int j = 0; j < na.degree; ++j) {
        const int c = na.neighbour[j];
        if (c <= b || !connected(gng, b, c)) continue;
        if (st.facets.size() == st.max_facets) {
          stats.facets_truncated = true;
          break;
        }
        const Eigen::Vector3f& n0 = na.h;
        const Eigen::Vector3f& n1 = gng.nodes[b].h;
        const Eigen::Vector3f& n2 = gng.nodes[c].h;
        Eigen::Vector3f cr = (n0 - n1).cross(n0 - n2);
        const float len = cr.norm();
        if (!(len > 1e-12f)) continue;
        cr /= len;
        if (cr.dot(prm.viewpoint - (n0 + n1 + n2) / 3.0f) < 0) cr = -cr;
        Facet f;
        f.v[0] = a;
        f.v[1] = b;
        f.v[2] = c;
        f.normal = cr;
        f.area = 0.5f * len;
        st.facets.push_back(f);
      }
      if (stats.facets_truncated) break;
    }
  }
  const int n_facets = static_cast<int>(st.facets.size());
  stats.facets = n_facets;

  // Node -> facet incidence (CSR).
  std::fill(st.incidence_offset.begin(), st.incidence_offset.end(), 0);
  for (const Facet& f : st.facets) {
    for (int v : f.v) ++st.incidence_offset[v + 1];
  }
  for (int s = 0; s < n_slots; ++s) st.incidence_offset[s + 1] += st.incidence_offset[s];
  {
    st.queue.assign(st.incidence_offset.begin(), st.incidence_offset.end() - 1);  // fill cursors
    for (int fi = 0; fi < n_facets; ++fi) {
      for (int v : st.facets[fi].v) st.incidence[st.queue[v]++] = fi;
    }
  }
  // Facets sharing an edge (the connections weighted by Eq. 3.2).
  for (int fi = 0; fi < n_facets; ++fi) {
    Facet& f = st.facets[fi];
    for (int e = 0; e < 3; ++e) {
      const int a = f.v[e], b = f.v[(e + 1) % 3];
      for (int k = st.incidence_offset[a]; k < st.incidence_offset[a + 1]; ++k) {
        const int g = st.incidence[k];
        if (g != fi && has_vertex(st.facets[g], b) && f.n_adjacent < 6) f.adjacent[f.n_adjacent++] = g;
      }
    }
  }

  // Region growing (Th. 3.1.1.1 steps 1-4): join a neighbour when w_ij < psi, and keep the
  // region's mean normal (Eq. 3.3) within region_angle so that a gentle fold does not chain on.
  const float cos_psi = std::cos(prm.psi);
  const float cos_region = std::cos(prm.region_angle);
  for (int seed = 0; seed < n_facets; ++seed) {
    if (st.facets[seed].region >= 0) continue;
    const int r = static_cast<int>(st.regions.size());
    st.regions.emplace_back();
    Eigen::Vector3f sum = st.facets[seed].normal;
    st.facets[seed].region = r;
    st.queue.clear();
    st.queue.push_back(seed);
    for (std::size_t q = 0; q < st.queue.size(); ++q) {
      const Facet& f = st.facets[st.queue[q]];
      for (int k = 0; k < f.n_adjacent; ++k) {
        Facet& g = st.facets[f.adjacent[k]];
        if (g.region >= 0 || f.normal.dot(g.normal) < cos_psi) continue;
        if (g.normal.dot(sum.normalized()) < cos_region) continue;
        g.region = r;
        sum += g.normal;
        st.queue.push_back(f.adjacent[k]);
      }
    }
  }
  for (const Facet& f : st.facets) {
    Region& r = st.regions[f.region];
    r.normal += f.normal;
    r.area += f.area;
    ++r.facets;
  }
  for (Region& r : st.regions) {
    r.normal.normalize();
    r.slope = std::acos(std::clamp(r.normal.dot(prm.up), -1.0f, 1.0f));
  }
  stats.regions = static_cast<int>(st.regions.size());

  // Each node belongs to the region holding most of its facets.
  for (int s = 0; s < n_slots; ++s) {
    if (!gng.nodes[s].alive) continue;
    int best = -1, best_votes = 0;
    for (int k = st.incidence_offset[s]; k < st.incidence_offset[s + 1]; ++k) {
      const int r = st.facets[st.incidence[k]].region;
      int votes = 0;
      for (int m = st.incidence_offset[s]; m < st.incidence_offset[s + 1]; ++m) votes += st.facets[st.incidence[m]].region == r;
      if (votes > best_votes) {
        best_votes = votes;
        best = r;
      }
    }
    st.node_region[s] = best;
  }
  // Nodes without facets (chains in sparsely sampled areas) take the region of the nearest node
  // with facets, by hops (breadth-first from all of those at once).
  st.queue.clear();
  for (int s = 0; s < n_slots; ++s) {
    if (st.node_region[s] >= 0) st.queue.push_back(s);
  }
  for (std::size_t q = 0; q < st.queue.size(); ++q) {
    const GngNode& n = gng.nodes[st.queue[q]];
    for (int i = 0; i < n.degree; ++i) {
      const int w = n.neighbour[i];
      if (st.node_region[w] < 0) {
        st.node_region[w] = st.node_region[st.queue[q]];
        st.queue.push_back(w);
      }
    }
  }

  // Ground plane: fitted to the nodes of the largest walkable region.
  const float walkable = prm.slope_limit + prm.slope_tolerance;
  int base = -1;
  for (int r = 0; r < static_cast<int>(st.regions.size()); ++r) {
    if (st.regions[r].slope <= walkable && (base < 0 || st.regions[r].area > st.regions[base].area)) base = r;
  }
  st.has_ground = false;
  {
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
    int count = 0;
    for (int s = 0; s < n_slots; ++s) {
      if (base < 0 || !gng.nodes[s].alive || st.node_region[s] != base) continue;
      mean += gng.nodes[s].h;
      ++count;
    }
    if (count >= 3) {
      mean /= static_cast<float>(count);
      for (int s = 0; s < n_slots; ++s) {
        if (!gng.nodes[s].alive || st.node_region[s] != base) continue;
        const Eigen::Vector3f d = gng.nodes[s].h - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(cov);
      Eigen::Vector3f n = eig.eigenvectors().col(0);
      if (n.dot(prm.up) < 0) n = -n;
      st.ground_normal = n;
      st.ground_offset = n.dot(mean);
      st.has_ground = true;
    } else {
      float lowest = std::numeric_limits<float>::infinity();
      for (const GngNode& node : gng.nodes) {
        if (node.alive) lowest = std::min(lowest, prm.up.dot(node.h));
      }
      st.ground_normal = prm.up;
      st.ground_offset = std::isfinite(lowest) ? lowest : 0.0f;
    }
  }

  // Region geometry from its nodes: centroid, principal-axes box, heights above the ground.
  for (Region& r : st.regions) {
    r.centroid.setZero();
    r.min_height = std::numeric_limits<float>::infinity();
    r.max_height = -std::numeric_limits<float>::infinity();
  }
  for (int s = 0; s < n_slots; ++s) {
    const int r = st.node_region[s];
    if (r < 0) continue;
    Region& reg = st.regions[r];
    reg.centroid += gng.nodes[s].h;
    ++reg.nodes;
    const float hgt = height_above_ground(st, gng.nodes[s].h);
    reg.min_height = std::min(reg.min_height, hgt);
    reg.max_height = std::max(reg.max_height, hgt);
  }
  for (Region& r : st.regions) {
    if (r.nodes > 0) r.centroid /= static_cast<float>(r.nodes);
    r.axes.setZero();  // covariance accumulator until the eigen-decomposition below
  }
  for (int s = 0; s < n_slots; ++s) {
    const int r = st.node_region[s];
    if (r < 0) continue;
    const Eigen::Vector3f d = gng.nodes[s].h - st.regions[r].centroid;
    st.regions[r].axes += d * d.transpose();
  }
  for (Region& r : st.regions) {
    if (r.nodes == 0) {
      r.axes.setIdentity();
      r.min_height = r.max_height = 0;
      continue;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(r.axes);
    r.axes = eig.eigenvectors();
    if (r.axes.determinant() < 0) r.axes.col(0) = -r.axes.col(0);
    r.extent.setZero();
  }
  for (int s = 0; s < n_slots; ++s) {
    const int r = st.node_region[s];
    if (r < 0) continue;
    Region& reg = st.regions[r];
    const Eigen::Vector3f local = reg.axes.transpose() * (gng.nodes[s].h - reg.centroid);
    reg.extent = reg.extent.cwiseMax(2.0f * local.cwiseAbs());
  }

  // Classification (Eq. 3.4): walkable surfaces reachable from the ground over walkable facets
  // (or starting at ground level) are safe ground; tall vertical ones are walls; the rest are
  // parts of objects (a box top is walkable but reached only over its steep sides).
  const int n_regions = static_cast<int>(st.regions.size());
  st.parent.resize(static_cast<std::size_t>(n_regions));
  for (int r = 0; r < n_regions; ++r) st.parent[r] = r;
  const auto is_walkable = [&](int r) { return st.regions[r].slope <= walkable; };
  for (const Facet& f : st.facets) {
    if (!is_walkable(f.region)) continue;
    for (int k = 0; k < f.n_adjacent; ++k) {
      const int g = st.facets[f.adjacent[k]].region;
      if (is_walkable(g)) unite(st.parent, f.region, g);
    }
  }
  const int base_root = base >= 0 ? find_root(st.parent, base) : -1;
  for (int ri = 0; ri < n_regions; ++ri) {
    Region& r = st.regions[ri];
    // kObstacle: a candidate until grouped below.
    r.label = classify_surface(prm, r.slope, r.min_height, r.max_height, find_root(st.parent, ri) == base_root);
  }
  // Group adjacent candidate regions into objects; a group touching a wall is the wall's foot.
  for (int r = 0; r < n_regions; ++r) st.parent[r] = r;
  // Candidate regions that share a node belong to one object (also across folds that leave no
  // shared facet edge, e.g. a facet spanning a box's corner).
  for (int s = 0; s < n_slots; ++s) {
    int first = -1;
    for (int k = st.incidence_offset[s]; k < st.incidence_offset[s + 1]; ++k) {
      const int r = st.facets[st.incidence[k]].region;
      if (!candidate(st.regions[r].label)) continue;
      if (first < 0) {
        first = r;
      } else {
        unite(st.parent, first, r);
      }
    }
  }
  for (const Facet& f : st.facets) {
    if (!candidate(st.regions[f.region].label)) continue;
    for (int k = 0; k < f.n_adjacent; ++k) {
      if (st.regions[st.facets[f.adjacent[k]].region].label == Label::kWall) {
        st.regions[find_root(st.parent, f.region)].object = -2;  // marks the group as wall foot
      }
    }
  }
  for (int r = 0; r < n_regions; ++r) {
    Region& reg = st.regions[r];
    if (!candidate(reg.label)) continue;
    const int root = find_root(st.parent, r);
    if (st.regions[root].object == -2) {
      reg.label = Label::kWall;
      continue;
    }
    if (st.regions[root].object < 0) {
      if (st.objects.size() == st.objects.capacity()) {
        reg.label = Label::kUnknown;
        continue;
      }
      st.regions[root].object = static_cast<int>(st.objects.size());
      st.objects.emplace_back();
    }
    reg.object = st.regions[root].object;
  }
  for (int r = 0; r < n_regions; ++r) {
    if (st.regions[r].label == Label::kWall) st.regions[r].object = -1;
  }

  // Object boxes: x, y from the nodes above ground level, z from the ground to the top.
  const int n_objects = static_cast<int>(st.objects.size());
  const float lift = 0.5f * prm.obstacle_min_height;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Per object: box of the nodes above ground level [0, 1] and of all its nodes [2, 3].
  st.boxes.assign(4 * static_cast<std::size_t>(n_objects), Eigen::Vector3f::Zero());
  for (int o = 0; o < n_objects; ++o) {
    st.boxes[4 * o] = st.boxes[4 * o + 2] = Eigen::Vector3f::Constant(kInf);
    st.boxes[4 * o + 1] = st.boxes[4 * o + 3] = Eigen::Vector3f::Constant(-kInf);
    st.objects[o].nodes = 0;
    st.objects[o].height = -kInf;
  }
  for (int s = 0; s < n_slots; ++s) {
    const int r = st.node_region[s];
    if (r < 0 || st.regions[r].object < 0) continue;
    const int o = st.regions[r].object;
    DetectedObject& ob = st.objects[o];
    const Eigen::Vector3f& h = gng.nodes[s].h;
    const float hgt = height_above_ground(st, h);
    ++ob.nodes;
    ob.height = std::max(ob.height, hgt);
    st.boxes[4 * o + 2] = st.boxes[4 * o + 2].cwiseMin(h);
    st.boxes[4 * o + 3] = st.boxes[4 * o + 3].cwiseMax(h);
    if (hgt >= lift) {
      st.boxes[4 * o] = st.boxes[4 * o].cwiseMin(h);
      st.boxes[4 * o + 1] = st.boxes[4 * o + 1].cwiseMax(h);
    }
  }
  for (int o = 0; o < n_objects; ++o) {
    const bool high = st.boxes[4 * o].allFinite();
    st.objects[o].position = st.boxes[4 * o + (high ? 0 : 2)];
    st.objects[o].size = st.boxes[4 * o + (high ? 1 : 3)];
  }
  // The supporting ground of each object: the safe ground within local_ground_radius around its
  // x-y box. On undulating ground the one fitted plane lies centimetres below a crest, so that a
  // crest would be an object as tall as the ground's amplitude.
  st.ground_around.assign(static_cast<std::size_t>(n_objects), Eigen::Vector2f::Zero());
  if (prm.local_ground_radius > 0) {
    const float rad = prm.local_ground_radius;
    for (int s = 0; s < n_slots; ++s) {
      const int r = st.node_region[s];
      if (!gng.nodes[s].alive || r < 0 || st.regions[r].label != Label::kSafeGround || st.regions[r].object >= 0) continue;
      const Eigen::Vector3f& h = gng.nodes[s].h;
      for (int o = 0; o < n_objects; ++o) {
        const Eigen::Vector3f& lo = st.objects[o].position;
        const Eigen::Vector3f& hi = st.objects[o].size;
        if (!lo.allFinite()) continue;
        const float dx = std::max({lo.x() - h.x(), 0.0f, h.x() - hi.x()});
        const float dy = std::max({lo.y() - h.y(), 0.0f, h.y() - hi.y()});
        // The inner half of the ring is left out: the graph rounds an object's edges off into it.
        const float d2 = dx * dx + dy * dy;
        if (d2 < 0.25f * rad * rad || d2 > rad * rad) continue;
        st.ground_around[o] += Eigen::Vector2f(height_above_ground(st, h), 1.0f);
      }
    }
  }
  // How far the graph reaches beside each object: nodes over its y span bound its far x, nodes
  // over its x span its y. The nodes at the edge of the region of interest or of the field of view
  // lag the ground that the walk brings in, and an object cut there has no true size yet.
  st.graph_extent.assign(static_cast<std::size_t>(n_objects), Eigen::Vector3f(-kInf, kInf, -kInf));
  if (prm.edge_margin > 0) {
    for (int s = 0; s < n_slots; ++s) {
      if (!gng.nodes[s].alive) continue;
      const Eigen::Vector3f& h = gng.nodes[s].h;
      for (int o = 0; o < n_objects; ++o) {
        const Eigen::Vector3f& lo = st.objects[o].position;
        const Eigen::Vector3f& hi = st.objects[o].size;
        if (!lo.allFinite()) continue;
        Eigen::Vector3f& e = st.graph_extent[o];
        if (h.y() >= lo.y() && h.y() <= hi.y()) e.x() = std::max(e.x(), h.x());
        if (h.x() >= lo.x() && h.x() <= hi.x()) e.y() = std::min(e.y(), h.y()), e.z() = std::max(e.z(), h.y());
      }
    }
  }
  for (int o = 0; o < n_objects; ++o) {
    DetectedObject& ob = st.objects[o];
    Eigen::Vector3f lo = ob.position, hi = ob.size;
    const Eigen::Vector3f& e = st.graph_extent[o];
    const bool cut = prm.edge_margin > 0 && lo.allFinite() &&
                     (hi.x() > e.x() - prm.edge_margin || lo.y() < e.y() + prm.edge_margin || hi.y() > e.z() - prm.edge_margin);
    if (!lo.allFinite()) lo = hi = Eigen::Vector3f::Zero();
    const Eigen::Vector2f c((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2);
    const Eigen::Vector3f& gn = st.ground_normal;
    float ground_z = std::abs(gn.z()) > 1e-3f ? (st.ground_offset - gn.x() * c.x() - gn.y() * c.y()) / gn.z() : lo.z();
    if (const Eigen::Vector2f& g = st.ground_around[o]; g.y() >= 3) {
      const float local = g.x() / g.y();
      ob.height -= local;
      ground_z += local;
    }
    lo.z() = std::min(lo.z(), ground_z);
    ob.position = 0.5f * (lo + hi);
    ob.size = hi - lo;
    const float volume = std::max(ob.size.prod(), 1e-9f);
    ob.density = static_cast<float>(ob.nodes) / volume;
    ob.label = classify_object(prm, ob.height, lo, hi);  // low objects (ground roughness) are dropped below
    if (cut && ob.label != Label::kSafeGround) ob.label = Label::kUnknown;
  }
  for (Region& r : st.regions) {
    if (r.object >= 0) r.label = st.objects[r.object].label;
  }
  for (int s = 0; s < n_slots; ++s) {
    if (!gng.nodes[s].alive) continue;
    const int r = st.node_region[s];
    if (r < 0) {
      // In a part of the graph without facets (sparse chains far away): ground if at its level.
      const bool level = st.has_ground && std::abs(height_above_ground(st, gng.nodes[s].h)) <= prm.obstacle_min_height;
      st.node_label[s] = level ? Label::kSafeGround : Label::kUnknown;
    } else {
      st.node_label[s] = st.regions[r].label;
    }
    st.node_object[s] = (r >= 0 && st.regions[r].label != Label::kSafeGround) ? st.regions[r].object : -1;
  }
  // Keep only the real objects, renumbered.
  int kept = 0;
  for (int o = 0; o < n_objects; ++o) {
    if (st.objects[o].height < prm.obstacle_min_height) {
      st.parent[o] = -1;
      continue;
    }
    st.parent[o] = kept;
    st.objects[kept++] = st.objects[o];
  }
  for (int s = 0; s < n_slots; ++s) {
    if (st.node_object[s] >= 0) st.node_object[s] = st.parent[st.node_object[s]];
  }
  for (Region& r : st.regions) {
    if (r.object >= 0) r.object = st.parent[r.object];
  }
  st.objects.resize(static_cast<std::size_t>(kept));
  stats.objects = kept;
  for (const DetectedObject& ob : st.objects) stats.obstacles += ob.label == Label::kObstacle;
  return stats;
}

}  // namespace felis::attention
