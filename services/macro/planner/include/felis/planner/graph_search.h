// Dijkstra and A* on the planning graph with its costs: the optimal reference of the neural
// planner (the thesis ran no such comparison, Th. 4.2.6). A*'s heuristic is the x-y distance times
// the map's lowest cost per metre (admissible), so both return the same optimum.
#pragma once

#include <memory>

#include "felis/planner/planner.h"

namespace felis::planner {

class GraphSearchPlanner : public Planner {
 public:
  enum class Kind { kDijkstra, kAStar };
  explicit GraphSearchPlanner(Kind kind) : kind_(kind) {}
  std::string_view name() const override { return kind_ == Kind::kDijkstra ? "dijkstra" : "astar"; }
  void setup(const PlanningProblem& problem) override;
  PlanResult solve(const PlanRequest& request) override;
  void clear() override;

 private:
  Kind kind_;
  PlanningProblem problem_;
  std::vector<double> dist_;
  std::vector<std::int64_t> parent_;
};

// Snaps a request's start and goal to graph vertices; sets the status on failure.
bool snap_endpoints(const PlanningGraph& graph, const PlanRequest& request, std::int64_t& start, std::int64_t& goal,
                    PlanResult& result);
// Fills waypoints and cost from result.vertices.
void finish_path(const PlanningProblem& problem, PlanResult& result);

}  // namespace felis::planner
