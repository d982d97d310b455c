// One small interface for every planner, as OMPL's: setup() on a problem (the cognitive map and
// its planning graph), solve() a request, clear() to forget. The neural planner (Th. 4.2),
// Dijkstra and A* (graph_search.h) and the OMPL peers (bench/planner) all implement it.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "felis/cognitive_map/cognitive_map.h"
#include "felis/planner/planning_graph.h"

namespace felis::planner {

// felis.v1.PlannerStatus, same numbers.
enum class Status : std::uint8_t {
  kUnspecified = 0,
  kExactSolution = 1,
  kApproximateSolution = 2,
  kNoSolution = 3,
  kInvalidStart = 4,
  kInvalidGoal = 5,
  kTimeout = 6,
};
std::string_view to_string(Status status);

// The map and its graph; both must outlive the planner's use of them.
struct PlanningProblem {
  const cognitive_map::CognitiveMap* map = nullptr;
  const PlanningGraph* graph = nullptr;
};

struct PlanRequest {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // m, map frame
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  // Start and goal snap to the nearest usable vertex within this distance.
  double snap_distance = 1.0;
  std::chrono::nanoseconds time_limit = std::chrono::seconds(1);
};

struct PlanResult {
  Status status = Status::kUnspecified;
  std::vector<std::uint32_t> vertices;        // graph vertex indices along the path, start first
  std::vector<Eigen::Vector3d> waypoints;     // their positions (or the sampling planners' states)
  double cost = 0;                            // map cost of walking the waypoints' straight segments
  std::size_t neurons_before_pruning = 0;     // path vertices before synaptic pruning (neural only)
  std::size_t expanded = 0;                   // vertices settled (search) or fired (neural)
  std::chrono::nanoseconds time{0};           // wall time of solve()
  bool ok() const { return status == Status::kExactSolution; }
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string_view name() const = 0;
  virtual void setup(const PlanningProblem& problem) = 0;
  virtual PlanResult solve(const PlanRequest& request) = 0;
  virtual void clear() = 0;
};

// Cost on the map of walking straight from waypoint to waypoint.
double path_cost(const cognitive_map::CognitiveMap& map, const std::vector<Eigen::Vector3d>& waypoints);

}  // namespace felis::planner
