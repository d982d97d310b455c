// The cognitive map over a CGAL 2.5D Delaunay triangulation (Projection_traits_xy_3). The only
// translation unit that includes CGAL.
#include "felis/cognitive_map/cognitive_map.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Geometry>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

namespace felis::cognitive_map {

namespace {

// Per-face values derived from the vertices; recomputed after every change.
struct FaceData {
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // dz/dx, dz/dy of the face plane
  double slope = 0;
  double roughness = 0;
  double success = 1;
  double obstacle_cost = 0;  // s_unp per metre, of reported obstacles and of walls nearby
  bool traversable = true;
};

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Gt = CGAL::Projection_traits_xy_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, Gt>;
using Fb = CGAL::Triangulation_face_base_with_info_2<FaceData, Gt>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Delaunay = CGAL::Delaunay_triangulation_2<Gt, Tds>;
using Point = K::Point_3;
using VertexHandle = Delaunay::Vertex_handle;
using FaceHandle = Delaunay::Face_handle;

constexpr double kDuplicateXy = 1e-3;  // m: nodes closer than this in x-y are one node
constexpr double kInfluenceSigmas = 4.0;  // s_unp is cut beyond 4 sigma (exp(-8) of its peak)

Eigen::Vector3d to_eigen(const Point& p) { return {p.x(), p.y(), p.z()}; }
Point to_point(const Eigen::Vector2d& p) { return {p.x(), p.y(), 0.0}; }

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void require_in(const char* field, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw std::invalid_argument(std::string("embodiment: ") + field + ": " + std::to_string(v) + " is outside [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// Distance from p to an axis-aligned box (0 inside).
double box_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& center, const Eigen::Vector2d& half) {
  const Eigen::Vector2d d = ((p - center).cwiseAbs() - half).cwiseMax(0.0);
  return d.norm();
}

}  // namespace

double obstacle_reach(const Embodiment& e, const ObstacleReport& o) {
  return o.half_size.norm() + std::sqrt(2.0) * e.obstacle_margin + kInfluenceSigmas * e.obstacle_influence;
}

bool under_the_head(const Eigen::Vector2d& base, double near, const ObstacleReport& o) {
  assert(near >= 0);
  return box_distance(base, o.center, o.half_size) < near;
}

void Embodiment::validate() const {
  require_in("max_slope", max_slope, 0.0, 1.5);
  require_in("max_step", max_step, 0.0, 1.0);
  require_in("leg_length", leg_length, 1e-3, 10.0);
  require_in("friction", friction, 1e-6, 1e6);
  require_in("climb_weight", climb_weight, 0.0, 1e6);
  require_in("descent_weight", descent_weight, 0.0, 1e6);
  require_in("roughness_weight", roughness_weight, 0.0, 1e6);
  require_in("obstacle_weight", obstacle_weight, 0.0, 1e6);
  require_in("obstacle_influence", obstacle_influence, 1e-6, 100.0);
  require_in("obstacle_margin", obstacle_margin, 0.0, 100.0);
  require_in("wall_weight", wall_weight, 0.0, 1e6);
  require_in("wall_influence", wall_influence, 1e-6, 100.0);
  require_in("prior_successes", prior_successes, 1e-6, 1e6);
}

struct CognitiveMap::Impl {
  struct Entry {
    VertexHandle vertex;
    MapNode node;
    double successes = 0, failures = 0;  // experience of the faces around this node
  };

  Embodiment embodiment;
  Delaunay dt;
  std::unordered_map<std::uint32_t, Entry> entries;
  std::vector<ObstacleReport> obstacles;
  std::uint64_t revision = 0;
  mutable std::mutex refresh_mutex;
  mutable bool dirty = false;                          // every face needs recomputing
  mutable std::vector<std::pair<Eigen::Vector2d, double>> dirty_regions;  // or only those near these
  // Wall nodes in x-y buckets of the wall cost's reach, rebuilt with every full recompute.
  mutable std::unordered_map<std::int64_t, std::vector<Eigen::Vector2d>> wall_buckets;

  double wall_reach() const { return kInfluenceSigmas * embodiment.wall_influence; }
  std::int64_t bucket_key(long ix, long iy) const { return (static_cast<std::int64_t>(ix) << 32) ^ (iy & 0xffffffffL); }
  long bucket_of(double v) const { return static_cast<long>(std::floor(v / wall_reach())); }

  void bucket_walls() const {
    wall_buckets.clear();
    if (embodiment.wall_weight <= 0) return;
    for (const auto& [id, en] : entries) {
      if (en.node.label != Label::kWall) continue;
      const Eigen::Vector2d p = en.node.position.head<2>();
      wall_buckets[bucket_key(bucket_of(p.x()), bucket_of(p.y()))].push_back(p);
    }
  }

  // The walls' share of the cost per metre at x-y point c: each wall node within reach adds a
  // Gaussian of its distance, as an obstacle report's s_unp does (the body keeps off walls too).
  double wall_cost(const Eigen::Vector2d& c) const {
    double cost = 0;
    const double reach = wall_reach(), two_s2 = 2 * embodiment.wall_influence * embodiment.wall_influence;
    const long bx = bucket_of(c.x()), by = bucket_of(c.y());
    for (long ix = bx - 1; ix <= bx + 1; ++ix)
      for (long iy = by - 1; iy <= by + 1; ++iy) {
        const auto it = wall_buckets.find(bucket_key(ix, iy));
        if (it == wall_buckets.end()) continue;
        for (const Eigen::Vector2d& w : it->second) {
          const double d2 = (w - c).squaredNorm();
          if (d2 <= reach * reach) cost += embodiment.wall_weight * std::exp(-d2 / two_s2);
        }
      }
    return cost;
  }

  void changed() {
    ++revision;
    dirty = true;
  }
  // An obstacle report or its removal changes only the faces within its reach.
  void changed_near(const ObstacleReport& o) {
    ++revision;
    dirty_regions.emplace_back(o.center, obstacle_reach(embodiment, o));
  }

  const Entry& entry(VertexHandle v) const { return entries.at(v->info()); }

  void refresh() const {
    std::lock_guard lock(refresh_mutex);
    if (dirty) {
      bucket_walls();
      for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) compute_face(f);
      dirty = false;
      dirty_regions.clear();
      return;
    }
    if (dirty_regions.empty() || dt.dimension() < 2) return;
    // Faces with a vertex within a region: a flood from the face under its centre.
    std::vector<FaceHandle> stack;
    std::unordered_map<const void*, bool> seen;
    for (const auto& [center, reach] : dirty_regions) {
      const FaceHandle start = dt.locate(to_point(center));
      if (dt.is_infinite(start)) continue;
      stack.assign(1, start);
      seen.clear();
      seen[&*start] = true;
      while (!stack.empty()) {
        const FaceHandle f = stack.back();
        stack.pop_back();
        compute_face(f);
        for (int i = 0; i < 3; ++i) {
          const FaceHandle g = f->neighbor(i);
          if (dt.is_infinite(g) || seen[&*g]) continue;
          seen[&*g] = true;
          Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
          bool near = false;
          for (int k = 0; k < 3; ++k) {
            const Eigen::Vector2d v = to_eigen(g->vertex(k)->point()).head<2>();
            near = near || (v - center).norm() <= reach;
            centroid += v / 3.0;
          }
          near = near || (centroid - center).norm() <= reach;
          if (near) stack.push_back(g);
        }
      }
    }
    dirty_regions.clear();
  }

  void compute_face(FaceHandle f) const {
    FaceData& d = f->info();
    const Eigen::Vector3d p0 = to_eigen(f->vertex(0)->point()), p1 = to_eigen(f->vertex(1)->point()),
                          p2 = to_eigen(f->vertex(2)->point());
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
    d.gradient = std::abs(n.z()) > 1e-15 ? Eigen::Vector2d(-n.x() / n.z(), -n.y() / n.z()) : Eigen::Vector2d::Zero();
    d.slope = std::atan(d.gradient.norm());
    const double span = std::max({p0.z(), p1.z(), p2.z()}) - std::min({p0.z(), p1.z(), p2.z()});
    // Neighbour heights (Eq. 4.9, read as roughness): the opposite vertices of the adjacent
    // faces against this face's plane.
    double sum_sq = 0;
    int count = 0;
    for (int i = 0; i < 3; ++i) {
      const FaceHandle g = f->neighbor(i);
      if (dt.is_infinite(g)) continue;
      const Eigen::Vector3d v = to_eigen(g->vertex(g->index(f))->point());
      const double plane_z = p0.z() + d.gradient.dot(v.head<2>() - p0.head<2>());
      sum_sq += (v.z() - plane_z) * (v.z() - plane_z);
      ++count;
    }
    d.roughness = count > 0 ? std::sqrt(sum_sq / count) : 0.0;

    const Embodiment& e = embodiment;
    bool blocked = d.slope > e.max_slope && span > e.max_step;
    double successes = 0, failures = 0;
    for (int i = 0; i < 3; ++i) {
      const Entry& en = entry(f->vertex(i));
      blocked = blocked || en.node.label == Label::kWall || en.node.label == Label::kObstacle;
      successes += en.successes;
      failures += en.failures;
    }
    const Eigen::Vector2d centroid = (p0 + p1 + p2).head<2>() / 3.0;
    d.obstacle_cost = wall_cost(centroid);
    for (const auto& o : obstacles) {
      const Eigen::Vector2d half = o.half_size.array() + e.obstacle_margin;
      bool inside = box_distance(centroid, o.center, half) == 0.0;
      for (const Eigen::Vector3d* p : {&p0, &p1, &p2}) inside = inside || box_distance(p->head<2>(), o.center, half) == 0.0;
      if (inside) {
        blocked = true;
        continue;
      }
      const double dist = box_distance(centroid, o.center, half);
      if (dist > kInfluenceSigmas * e.obstacle_influence) continue;
      d.obstacle_cost += e.obstacle_weight * std::exp(-dist * dist / (2 * e.obstacle_influence * e.obstacle_influence));
    }
    d.traversable = !blocked;
    // Geometric prior of success: falls grow with slope and roughness against the leg.
    const double slope_share = std::min(1.0, d.slope / std::max(e.max_slope, 1e-9));
    const double rough_share = std::min(1.0, d.roughness / (0.25 * e.leg_length));
    const double prior = (1.0 - 0.3 * slope_share * slope_share) * (1.0 - 0.3 * rough_share);
    d.success = (e.prior_successes * prior + successes / 3.0) / (e.prior_successes + (successes + failures) / 3.0);
  }

  // Cost per metre of x-y travel along unit direction `dir` on face data d.
  double cost_per_metre(const FaceData& d, const Eigen::Vector2d& dir) const {
    const Embodiment& e = embodiment;
    const double grade = d.gradient.dot(dir);
    const double x_ext = e.friction + e.climb_weight * std::max(0.0, grade) + e.descent_weight * std::max(0.0, -grade) +
                         e.roughness_weight * d.roughness / e.leg_length + d.obstacle_cost;
    return x_ext * std::sqrt(1.0 + grade * grade) / std::max(d.success, 1e-3);
  }

  double cost_of(const Eigen::Vector2d& p, const Eigen::Vector2d& q, FaceHandle hint) const;

  // The face that a motion from p along d enters. A point on the mesh's border (a segment along
  // the convex hull) is located in a finite face on that border rather than outside.
  FaceHandle face_along(const Eigen::Vector2d& p, const Eigen::Vector2d& d, FaceHandle hint) const {
    Delaunay::Locate_type lt;
    int li = 0;
    const FaceHandle f = dt.locate(to_point(p), lt, li, hint);
    if (!dt.is_infinite(f)) return f;
    if (lt == Delaunay::EDGE) return f->neighbor(li);
    if (lt != Delaunay::VERTEX) return f;
    const Eigen::Vector2d ahead = p + 1e-6 * d.normalized();
    auto c = dt.incident_faces(f->vertex(li)), done = c;
    do {
      if (!dt.is_infinite(c)) {
        bool inside = true;
        for (int i = 0; i < 3; ++i) {
          const Eigen::Vector2d a = to_eigen(c->vertex(Delaunay::ccw(i))->point()).head<2>();
          const Eigen::Vector2d b = to_eigen(c->vertex(Delaunay::cw(i))->point()).head<2>();
          inside = inside && cross2(b - a, ahead - a) >= -1e-12;
        }
        if (inside) return c;
      }
    } while (++c != done);
    return f;
  }

  // Walks the x-y segment p -> q face by face: visit(face, t0, t1) for each stretch [t0, t1] of
  // the segment parameter inside a face. Stops (returns false) at the first infinite face or when
  // visit returns false.
  template <typename Visit>
  bool walk(const Eigen::Vector2d& p, const Eigen::Vector2d& q, Visit&& visit,
            FaceHandle hint = FaceHandle()) const {
    if (dt.dimension() < 2) return false;
    const Eigen::Vector2d d = q - p;
    FaceHandle f = face_along(p, d, hint);
    const double length = d.norm();
    double t = 0;
    const double nudge = length > 0 ? 1e-7 / length : 0.0;
    for (std::size_t guard = 0; guard < 4 * dt.number_of_faces() + 16; ++guard) {
      if (dt.is_infinite(f)) return false;
      if (length == 0) return visit(f, 0.0, 1.0);
      double t_exit = 1.0;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector2d a = to_eigen(f->vertex(Delaunay::ccw(i))->point()).head<2>();
        const Eigen::Vector2d b = to_eigen(f->vertex(Delaunay::cw(i))->point()).head<2>();
        // Inside is left of a -> b (counter-clockwise face): s(t) = cross(b - a, p + t d - a).
        const double s0 = cross2(b - a, p - a), s1 = cross2(b - a, d);
        if (s1 < 0) t_exit = std::min(t_exit, -s0 / s1);
      }
      t_exit = std::max(t_exit, t);
      if (!visit(f, t, t_exit)) return false;
      if (t_exit >= 1.0) return true;
      const double t_next = std::min(1.0, t_exit + nudge);
      const FaceHandle g = face_along(p + t_next * d, d, f);
      if (g == f) {
        // Numerically still inside: step over the nudge in this face.
        if (!visit(f, t_exit, t_next)) return false;
        if (t_next >= 1.0) return true;
        t = t_next;
        continue;
      }
      t = t_exit;
      f = g;
    }
    return false;
  }
};

CognitiveMap::CognitiveMap(Embodiment embodiment) : impl_(std::make_unique<Impl>()) {
  embodiment.validate();
  impl_->embodiment = embodiment;
}
CognitiveMap::~CognitiveMap() = default;
CognitiveMap::CognitiveMap(CognitiveMap&&) noexcept = default;
CognitiveMap& CognitiveMap::operator=(CognitiveMap&&) noexcept = default;

const Embodiment& CognitiveMap::embodiment() const { return impl_->embodiment; }

void CognitiveMap::upsert(const MapNode& node) {
  if (!finite(node.position) || !finite(node.normal))
    throw std::invalid_argument("cognitive map: node " + std::to_string(node.id) + ": position or normal not finite");
  auto& im = *impl_;
  Impl::Entry kept;
  if (auto it = im.entries.find(node.id); it != im.entries.end()) {
    kept = it->second;
    im.dt.remove(it->second.vertex);
    im.entries.erase(it);
  }
  const Point p(node.position.x(), node.position.y(), node.position.z());
  if (im.dt.number_of_vertices() > 0) {
    const VertexHandle near = im.dt.nearest_vertex(p);
    if (near != VertexHandle() &&
        (to_eigen(near->point()).head<2>() - node.position.head<2>()).norm() < kDuplicateXy) {
      im.entries.erase(near->info());
      im.dt.remove(near);
    }
  }
  const VertexHandle v = im.dt.insert(p);
  v->info() = node.id;
  kept.vertex = v;
  kept.node = node;
  im.entries[node.id] = kept;
  im.changed();
}

bool CognitiveMap::remove(std::uint32_t id) {
  auto& im = *impl_;
  const auto it = im.entries.find(id);
  if (it == im.entries.end()) return false;
  im.dt.remove(it->second.vertex);
  im.entries.erase(it);
  im.changed();
  return true;
}

void CognitiveMap::clear() {
  impl_->dt.clear();
  impl_->entries.clear();
  impl_->obstacles.clear();
  impl_->changed();
}

std::size_t CognitiveMap::size() const { return impl_->entries.size(); }

std::optional<MapNode> CognitiveMap::node(std::uint32_t id) const {
  const auto it = impl_->entries.find(id);
  if (it == impl_->entries.end()) return std::nullopt;
  return it->second.node;
}

std::vector<MapNode> CognitiveMap::nodes() const {
  std::vector<MapNode> out;
  out.reserve(impl_->entries.size());
  for (auto v = impl_->dt.finite_vertices_begin(); v != impl_->dt.finite_vertices_end(); ++v)
    out.push_back(impl_->entry(v).node);
  return out;
}

std::optional<MapNode> CognitiveMap::nearest(const Eigen::Vector2d& p) const {
  if (impl_->dt.number_of_vertices() == 0) return std::nullopt;
  const VertexHandle v = impl_->dt.nearest_vertex(to_point(p));
  return impl_->entry(v).node;
}

std::uint64_t CognitiveMap::revision() const { return impl_->revision; }

void CognitiveMap::report_obstacle(const ObstacleReport& obstacle) {
  if (!obstacle.center.allFinite() || !obstacle.half_size.allFinite() || (obstacle.half_size.array() < 0).any())
    throw std::invalid_argument("cognitive map: obstacle " + std::to_string(obstacle.id) +
                                ": centre or half-size not finite, or a negative half-size");
  auto& list = impl_->obstacles;
  const auto it = std::find_if(list.begin(), list.end(), [&](const auto& o) { return o.id == obstacle.id; });
  if (it != list.end()) {
    impl_->changed_near(*it);
    *it = obstacle;
  } else {
    list.push_back(obstacle);
  }
  impl_->changed_near(obstacle);
}

bool CognitiveMap::clear_obstacle(std::uint32_t id) {
  auto& list = impl_->obstacles;
  const auto it = std::find_if(list.begin(), list.end(), [&](const auto& o) { return o.id == id; });
  if (it == list.end()) return false;
  const ObstacleReport gone = *it;
  list.erase(it);
  impl_->changed_near(gone);
  return true;
}

const std::vector<ObstacleReport>& CognitiveMap::obstacles() const { return impl_->obstacles; }

void CognitiveMap::record_traversal(const Traversal& traversal) {
  auto& im = *impl_;
  std::vector<std::uint32_t> touched;
  im.walk(traversal.from, traversal.to, [&](FaceHandle f, double, double) {
    for (int i = 0; i < 3; ++i) touched.push_back(f->vertex(i)->info());
    return true;
  });
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  for (const auto id : touched) (traversal.succeeded ? im.entries.at(id).successes : im.entries.at(id).failures) += 1;
  if (!touched.empty()) im.changed();
}

double CognitiveMap::segment_cost(const Eigen::Vector2d& p, const Eigen::Vector2d& q) const {
  return impl_->cost_of(p, q, FaceHandle());
}

double CognitiveMap::segment_cost_from(std::uint32_t node_id, const Eigen::Vector2d& q) const {
  const auto it = impl_->entries.find(node_id);
  if (it == impl_->entries.end()) return kInfiniteCost;
  return impl_->cost_of(to_eigen(it->second.vertex->point()).head<2>(), q, it->second.vertex->face());
}

double CognitiveMap::Impl::cost_of(const Eigen::Vector2d& p, const Eigen::Vector2d& q, FaceHandle hint) const {
  const auto& im = *this;
  im.refresh();
  const Eigen::Vector2d d = q - p;
  const double length = d.norm();
  const Eigen::Vector2d dir = length > 0 ? Eigen::Vector2d(d / length) : Eigen::Vector2d::UnitX();
  double total = 0;
  const bool ok = im.walk(p, q, [&](FaceHandle f, double t0, double t1) {
    // Stretches shorter than a micrometre (crossing a vertex) neither cost nor block.
    if (length > 0 && (t1 - t0) * length < 1e-6) return true;
    if (!f->info().traversable) return false;
    double per_metre = im.cost_per_metre(f->info(), dir);
    // A stretch along an edge of the mesh borders two faces: it pays the dearer and is blocked
    // by either, whichever of the two the walk happened to enter.
    const Eigen::Vector2d m = p + 0.5 * (t0 + t1) * d;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d a = to_eigen(f->vertex(Delaunay::ccw(i))->point()).head<2>();
      const Eigen::Vector2d b = to_eigen(f->vertex(Delaunay::cw(i))->point()).head<2>();
      if (std::abs(cross2(b - a, m - a)) > 1e-9 * (b - a).norm()) continue;
      const FaceHandle g = f->neighbor(i);
      if (im.dt.is_infinite(g)) continue;
      if (!g->info().traversable) return false;
      per_metre = std::max(per_metre, im.cost_per_metre(g->info(), dir));
    }
    total += (t1 - t0) * length * per_metre;
    return true;
  }, hint);
  return ok ? total : kInfiniteCost;
}

bool CognitiveMap::traversable(const Eigen::Vector2d& p) const {
  const auto& im = *impl_;
  if (im.dt.dimension() < 2) return false;
  im.refresh();
  Delaunay::Locate_type lt;
  int li = 0;
  const FaceHandle f = im.dt.locate(to_point(p), lt, li);
  const auto usable = [&](FaceHandle g) { return !im.dt.is_infinite(g) && g->info().traversable; };
  // On a node or an edge, the point is walkable when a face it touches is.
  if (lt == Delaunay::VERTEX) {
    auto c = im.dt.incident_faces(f->vertex(li)), done = c;
    do {
      if (usable(c)) return true;
    } while (++c != done);
    return false;
  }
  if (lt == Delaunay::EDGE) return usable(f) || usable(f->neighbor(li));
  return usable(f);
}

std::optional<double> CognitiveMap::height(const Eigen::Vector2d& p) const {
  const auto& im = *impl_;
  if (im.dt.dimension() < 2) return std::nullopt;
  im.refresh();
  const FaceHandle f = im.dt.locate(to_point(p));
  if (im.dt.is_infinite(f)) return std::nullopt;
  const Eigen::Vector3d p0 = to_eigen(f->vertex(0)->point());
  return p0.z() + f->info().gradient.dot(p - p0.head<2>());
}

double CognitiveMap::min_cost_per_metre() const { return impl_->embodiment.friction; }

std::pair<Eigen::Vector2d, Eigen::Vector2d> CognitiveMap::bounds() const {
  const auto& im = *impl_;
  if (im.dt.number_of_vertices() == 0) return {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (auto v = im.dt.finite_vertices_begin(); v != im.dt.finite_vertices_end(); ++v) {
    const Eigen::Vector2d p = to_eigen(v->point()).head<2>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

double CognitiveMap::median_edge_length() const {
  const auto& im = *impl_;
  std::vector<double> lengths;
  lengths.reserve(3 * im.dt.number_of_vertices());
  for (auto e = im.dt.finite_edges_begin(); e != im.dt.finite_edges_end(); ++e) {
    const Eigen::Vector3d a = to_eigen(e->first->vertex(Delaunay::ccw(e->second))->point());
    const Eigen::Vector3d b = to_eigen(e->first->vertex(Delaunay::cw(e->second))->point());
    lengths.push_back((b - a).head<2>().norm());
  }
  if (lengths.empty()) return 0;
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  return lengths[lengths.size() / 2];
}

std::vector<EdgeInfo> CognitiveMap::edges() const {
  const auto& im = *impl_;
  im.refresh();
  std::vector<EdgeInfo> out;
  for (auto e = im.dt.finite_edges_begin(); e != im.dt.finite_edges_end(); ++e) {
    const FaceHandle f = e->first;
    const int i = e->second;
    const VertexHandle va = f->vertex(Delaunay::ccw(i)), vb = f->vertex(Delaunay::cw(i));
    const Eigen::Vector3d a = to_eigen(va->point()), b = to_eigen(vb->point());
    EdgeInfo info;
    info.a = va->info();
    info.b = vb->info();
    const double run = (b - a).head<2>().norm();
    info.step_height = std::abs(b.z() - a.z());
    info.slope = std::atan2(info.step_height, run);
    double rough = 0, success = 0;
    int n = 0;
    for (const FaceHandle g : {f, f->neighbor(i)}) {
      if (im.dt.is_infinite(g)) continue;
      rough += g->info().roughness;
      success += g->info().success;
      ++n;
    }
    info.roughness = n ? rough / n : 0.0;
    info.success = n ? success / n : 0.0;
    info.cost = segment_cost(a.head<2>(), b.head<2>());
    info.traversable = std::isfinite(info.cost);
    out.push_back(info);
  }
  return out;
}

std::vector<FaceInfo> CognitiveMap::faces() const {
  const auto& im = *impl_;
  im.refresh();
  std::vector<FaceInfo> out;
  out.reserve(im.dt.number_of_faces());
  for (auto f = im.dt.finite_faces_begin(); f != im.dt.finite_faces_end(); ++f) {
    const FaceData& d = f->info();
    out.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info(), d.slope, d.roughness, d.success,
                   d.traversable});
  }
  return out;
}

bool CognitiveMap::is_valid() const { return impl_->dt.is_valid(); }

}  // namespace felis::cognitive_map
