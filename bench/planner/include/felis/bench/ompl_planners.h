// The OMPL peers of the neural planner (SPEC §8): RRT*, PRM* and BIT* on the cognitive map, through
// felis' Planner interface. The state space is the map's x-y bounds; a state is valid on a
// traversable face, a motion when the map's segment cost is finite, and the optimisation objective
// is that same segment cost (CognitiveMap::segment_cost), so every planner pays the same cost for
// the same motion. The cost-to-go and motion heuristics are min_cost_per_metre times the x-y
// distance (admissible), which keeps BIT*'s and informed RRT*'s informed sampling sound.
// OMPL headers stay in ompl_planners.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "felis/planner/planner.h"

namespace felis::bench {

class OmplPlanner : public planner::Planner {
 public:
  enum class Kind { kRrtStar, kPrmStar, kBitStar };
  // `seed` seeds OMPL's global RNG at every solve() (OMPL allows setting it once per process
  // only before the first RNG exists; see ompl_planners.cpp).
  OmplPlanner(Kind kind, std::uint64_t seed);
  ~OmplPlanner() override;
  OmplPlanner(const OmplPlanner&) = delete;
  OmplPlanner& operator=(const OmplPlanner&) = delete;

  std::string_view name() const override;
  // The graph is not searched; it only snaps start and goal to the vertices the graph planners
  // use, so that all planners answer the same query.
  void setup(const planner::PlanningProblem& problem) override;
  // Runs for request.time_limit (the anytime planners keep improving). Status exact_solution when
  // a path reaches the goal, else no_solution / invalid_start / invalid_goal.
  planner::PlanResult solve(const planner::PlanRequest& request) override;
  void clear() override;

  // (seconds since solve() began, cost) at every improvement of the last solve(), in time order.
  const std::vector<std::pair<double, double>>& cost_over_time() const { return trajectory_; }
  // Seconds to the first solution of the last solve(); negative when none.
  double first_solution_s() const { return trajectory_.empty() ? -1.0 : trajectory_.front().first; }

 private:
  struct Impl;
  Kind kind_;
  std::uint64_t seed_;
  planner::PlanningProblem problem_;
  std::vector<std::pair<double, double>> trajectory_;
};

// Seconds after which `trajectory` first has a cost within (1 + tolerance) of `optimum`; negative
// when it never does.
double time_to_within(const std::vector<std::pair<double, double>>& trajectory, double optimum, double tolerance);

}  // namespace felis::bench
