// The graph every graph planner searches: one vertex per cognitive-map node and the possible
// connections of Alg. 9 (every other node within gamma_inf, Eq. 4.10), each with the map's cost
// of walking its straight segment (directed: uphill costs more than downhill). Dijkstra, A* and
// the neural planner read the same graph and the same costs.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "felis/cognitive_map/cognitive_map.h"

namespace felis::planner {

struct GraphOptions {
  // gamma_inf of Eq. 4.10, m. The thesis leaves it open ("adjusted according to the resolution of
  // the topological map"); <= 0 takes 1.5 x the median edge length of the map's triangulation,
  // which joins a grid's 8 neighbours and about 9 neighbours of scattered or GNG nodes.
  double gamma_inf = 0;
};

struct PlanningGraph {
  std::vector<std::uint32_t> ids;            // map node id of each vertex
  std::vector<Eigen::Vector3d> positions;    // m, map frame
  std::vector<std::uint32_t> offsets;        // CSR: connections of v are [offsets[v], offsets[v+1])
  std::vector<std::uint32_t> targets;
  std::vector<double> costs;                 // kInfiniteCost: not traversable
  double gamma_inf = 0;
  std::uint64_t cost_version = 1;            // incremented whenever costs change

  std::size_t size() const { return ids.size(); }
  std::size_t connections() const { return targets.size(); }
  // The vertex nearest to p in x-y that has at least one traversable connection; -1 when none
  // lies within `max_distance`.
  std::int64_t nearest(const Eigen::Vector2d& p, double max_distance) const;
  // Finite cost of the connection a -> b, or kInfiniteCost when there is none.
  double cost(std::uint32_t a, std::uint32_t b) const;

  // Spatial hash over x-y with cells of gamma_inf (Alg. 9's neighbour search).
  Eigen::Vector2d cell_origin = Eigen::Vector2d::Zero();
  int cells_x = 0, cells_y = 0;
  std::vector<std::uint32_t> cell_start;     // CSR over cells
  std::vector<std::uint32_t> cell_vertices;
};

// Distance in x-y from p to the segment a-b.
double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

PlanningGraph build_planning_graph(const cognitive_map::CognitiveMap& map, const GraphOptions& options = {});

// Recomputes, from the map, the costs of the connections that pass within `radius` of `center`
// (after an obstacle report). Returns how many connections were recomputed.
std::size_t update_costs(PlanningGraph& graph, const cognitive_map::CognitiveMap& map, const Eigen::Vector2d& center,
                         double radius);

}  // namespace felis::planner
