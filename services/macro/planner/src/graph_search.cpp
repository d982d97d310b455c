#include "felis/planner/graph_search.h"

#include <cassert>
#include <cmath>
#include <queue>

namespace felis::planner {

using Clock = std::chrono::steady_clock;
using cognitive_map::kInfiniteCost;

std::string_view to_string(Status status) {
  switch (status) {
    case Status::kUnspecified: return "unspecified";
    case Status::kExactSolution: return "exact_solution";
    case Status::kApproximateSolution: return "approximate_solution";
    case Status::kNoSolution: return "no_solution";
    case Status::kInvalidStart: return "invalid_start";
    case Status::kInvalidGoal: return "invalid_goal";
    case Status::kTimeout: return "timeout";
  }
  return "unspecified";
}

double path_cost(const cognitive_map::CognitiveMap& map, const std::vector<Eigen::Vector3d>& waypoints) {
  double total = 0;
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    total += map.segment_cost(waypoints[i - 1].head<2>(), waypoints[i].head<2>());
  return total;
}

bool snap_endpoints(const PlanningGraph& graph, const PlanRequest& request, std::int64_t& start, std::int64_t& goal,
                    PlanResult& result) {
  start = graph.nearest(request.start, request.snap_distance);
  goal = graph.nearest(request.goal, request.snap_distance);
  if (start < 0) result.status = Status::kInvalidStart;
  else if (goal < 0) result.status = Status::kInvalidGoal;
  return start >= 0 && goal >= 0;
}

void finish_path(const PlanningProblem& problem, PlanResult& result) {
  result.waypoints.clear();
  for (const auto v : result.vertices) result.waypoints.push_back(problem.graph->positions[v]);
  double total = 0;
  for (std::size_t i = 1; i < result.vertices.size(); ++i) {
    const double c = problem.graph->cost(result.vertices[i - 1], result.vertices[i]);
    // Vertices that are not graph neighbours (after pruning) are joined by their straight segment.
    total += std::isfinite(c) ? c : problem.map->segment_cost_from(problem.graph->ids[result.vertices[i - 1]],
                                                                   result.waypoints[i].head<2>());
  }
  result.cost = total;
}

void GraphSearchPlanner::setup(const PlanningProblem& problem) {
  assert(problem.map && problem.graph);
  problem_ = problem;
  dist_.assign(problem.graph->size(), kInfiniteCost);
  parent_.assign(problem.graph->size(), -1);
}

void GraphSearchPlanner::clear() {
  problem_ = {};
  dist_.clear();
  parent_.clear();
}

PlanResult GraphSearchPlanner::solve(const PlanRequest& request) {
  const auto t0 = Clock::now();
  PlanResult result;
  const PlanningGraph& g = *problem_.graph;
  std::int64_t start = -1, goal = -1;
  if (!snap_endpoints(g, request, start, goal, result)) return result;
  std::fill(dist_.begin(), dist_.end(), kInfiniteCost);
  std::fill(parent_.begin(), parent_.end(), -1);
  const Eigen::Vector2d goal_xy = g.positions[goal].head<2>();
  const double per_metre = kind_ == Kind::kAStar ? problem_.map->min_cost_per_metre() : 0.0;
  const auto h = [&](std::uint32_t v) { return per_metre * (g.positions[v].head<2>() - goal_xy).norm(); };
  using Item = std::pair<double, std::uint32_t>;  // (f = g + h, vertex)
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist_[start] = 0;
  open.emplace(h(static_cast<std::uint32_t>(start)), static_cast<std::uint32_t>(start));
  const auto deadline = t0 + request.time_limit;
  bool reached = false;
  while (!open.empty()) {
    const auto [f, v] = open.top();
    open.pop();
    if (f - h(v) > dist_[v] + 1e-12) continue;  // stale entry
    ++result.expanded;
    if (v == static_cast<std::uint32_t>(goal)) {
      reached = true;
      break;
    }
    if ((result.expanded & 1023) == 0 && Clock::now() > deadline) {
      result.status = Status::kTimeout;
      result.time = Clock::now() - t0;
      return result;
    }
    for (std::uint32_t k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
      const double c = g.costs[k];
      if (!std::isfinite(c)) continue;
      const std::uint32_t u = g.targets[k];
      const double d = dist_[v] + c;
      if (d < dist_[u]) {
        dist_[u] = d;
        parent_[u] = v;
        open.emplace(d + h(u), u);
      }
    }
  }
  if (!reached) {
    result.status = Status::kNoSolution;
    result.time = Clock::now() - t0;
    return result;
  }
  for (std::int64_t v = goal; v >= 0; v = parent_[v]) result.vertices.push_back(static_cast<std::uint32_t>(v));
  std::reverse(result.vertices.begin(), result.vertices.end());
  result.neurons_before_pruning = result.vertices.size();
  finish_path(problem_, result);
  result.status = Status::kExactSolution;
  result.time = Clock::now() - t0;
  return result;
}

}  // namespace felis::planner
