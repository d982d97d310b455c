#include "felis/planner/planning_graph.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace felis::planner {

namespace {

using cognitive_map::kInfiniteCost;

// Fills the spatial hash of graph.positions with cells of `cell` metres.
void build_hash(PlanningGraph& g, double cell) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : g.positions) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  if (g.positions.empty()) lo = hi = Eigen::Vector2d::Zero();
  g.cell_origin = lo;
  g.cells_x = std::max(1, static_cast<int>(std::floor((hi.x() - lo.x()) / cell)) + 1);
  g.cells_y = std::max(1, static_cast<int>(std::floor((hi.y() - lo.y()) / cell)) + 1);
  const std::size_t cells = static_cast<std::size_t>(g.cells_x) * g.cells_y;
  std::vector<std::uint32_t> cell_of(g.positions.size());
  g.cell_start.assign(cells + 1, 0);
  for (std::size_t v = 0; v < g.positions.size(); ++v) {
    const int cx = std::clamp(static_cast<int>((g.positions[v].x() - lo.x()) / cell), 0, g.cells_x - 1);
    const int cy = std::clamp(static_cast<int>((g.positions[v].y() - lo.y()) / cell), 0, g.cells_y - 1);
    cell_of[v] = static_cast<std::uint32_t>(cy * g.cells_x + cx);
    ++g.cell_start[cell_of[v] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) g.cell_start[c + 1] += g.cell_start[c];
  g.cell_vertices.assign(g.positions.size(), 0);
  std::vector<std::uint32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
  for (std::size_t v = 0; v < g.positions.size(); ++v) g.cell_vertices[fill[cell_of[v]]++] = static_cast<std::uint32_t>(v);
}

// Calls f(u) for every vertex u in the cells that overlap the disc (p, r).
template <typename F>
void for_each_near(const PlanningGraph& g, const Eigen::Vector2d& p, double r, double cell, F&& f) {
  if (g.positions.empty()) return;
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - r - g.cell_origin.x()) / cell)));
  const int x1 = std::min(g.cells_x - 1, static_cast<int>(std::floor((p.x() + r - g.cell_origin.x()) / cell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - r - g.cell_origin.y()) / cell)));
  const int y1 = std::min(g.cells_y - 1, static_cast<int>(std::floor((p.y() + r - g.cell_origin.y()) / cell)));
  for (int cy = y0; cy <= y1; ++cy)
    for (int cx = x0; cx <= x1; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * g.cells_x + cx;
      for (std::uint32_t k = g.cell_start[c]; k < g.cell_start[c + 1]; ++k) f(g.cell_vertices[k]);
    }
}

}  // namespace

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

PlanningGraph build_planning_graph(const cognitive_map::CognitiveMap& map, const GraphOptions& options) {
  PlanningGraph g;
  const auto nodes = map.nodes();
  g.ids.reserve(nodes.size());
  g.positions.reserve(nodes.size());
  for (const auto& n : nodes) {
    g.ids.push_back(n.id);
    g.positions.push_back(n.position);
  }
  if (nodes.size() < 2) {
    g.offsets.assign(nodes.size() + 1, 0);
    build_hash(g, 1.0);
    return g;
  }
  g.gamma_inf = options.gamma_inf > 0 ? options.gamma_inf : 1.5 * map.median_edge_length();
  build_hash(g, g.gamma_inf);
  // Alg. 9: C_i = { j != i : ||r_i - r_j|| <= gamma_inf } (x-y distance on the 2.5D map).
  g.offsets.assign(1, 0);
  std::vector<std::uint32_t> near;
  for (std::uint32_t v = 0; v < g.size(); ++v) {
    near.clear();
    const Eigen::Vector2d p = g.positions[v].head<2>();
    for_each_near(g, p, g.gamma_inf, g.gamma_inf, [&](std::uint32_t u) {
      if (u != v && (g.positions[u].head<2>() - p).norm() <= g.gamma_inf) near.push_back(u);
    });
    std::sort(near.begin(), near.end());
    for (const auto u : near) {
      g.targets.push_back(u);
      g.costs.push_back(map.segment_cost_from(g.ids[v], g.positions[u].head<2>()));
    }
    g.offsets.push_back(static_cast<std::uint32_t>(g.targets.size()));
  }
  return g;
}

std::size_t update_costs(PlanningGraph& g, const cognitive_map::CognitiveMap& map, const Eigen::Vector2d& center,
                         double radius) {
  if (g.size() < 2) return 0;
  std::size_t updated = 0;
  // A connection is at most gamma_inf long: its source lies within radius + gamma_inf.
  for_each_near(g, center, radius + g.gamma_inf, g.gamma_inf, [&](std::uint32_t v) {
    for (std::uint32_t k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
      const std::uint32_t u = g.targets[k];
      if (segment_distance(center, g.positions[v].head<2>(), g.positions[u].head<2>()) > radius) continue;
      g.costs[k] = map.segment_cost_from(g.ids[v], g.positions[u].head<2>());
      ++updated;
    }
  });
  if (updated > 0) ++g.cost_version;
  return updated;
}

std::int64_t PlanningGraph::nearest(const Eigen::Vector2d& p, double max_distance) const {
  std::int64_t best = -1;
  double best_d = max_distance;
  const double cell = gamma_inf > 0 ? gamma_inf : 1.0;
  for_each_near(*this, p, max_distance, cell, [&](std::uint32_t v) {
    const double d = (positions[v].head<2>() - p).norm();
    if (d > best_d) return;
    bool usable = false;
    for (std::uint32_t k = offsets[v]; k < offsets[v + 1] && !usable; ++k) usable = std::isfinite(costs[k]);
    if (usable && (d < best_d || best < 0)) {
      best_d = d;
      best = v;
    }
  });
  return best;
}

double PlanningGraph::cost(std::uint32_t a, std::uint32_t b) const {
  const auto begin = targets.begin() + offsets[a], end = targets.begin() + offsets[a + 1];
  const auto it = std::lower_bound(begin, end, b);
  if (it == end || *it != b) return kInfiniteCost;
  return costs[static_cast<std::size_t>(it - targets.begin())];
}

}  // namespace felis::planner
