// The planners of Th. 4.2 on the planning graph: forward transmission against Dijkstra, the
// clocked network against the event queue, synaptic pruning, replanning after an obstacle report.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "felis/cognitive_map/cognitive_map.h"
#include "felis/planner/graph_search.h"
#include "felis/planner/neural_planner.h"
#include "felis/planner/planning_graph.h"

namespace {

using namespace felis::planner;
using felis::cognitive_map::CognitiveMap;
using felis::cognitive_map::grid_map;
using Eigen::Vector2d;

CognitiveMap bumpy_grid(int n, double spacing, unsigned seed, double amplitude = 0.04) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, amplitude);
  std::vector<double> z(static_cast<std::size_t>(n * n));
  for (auto& v : z) v = u(rng);
  return grid_map(n, n, 0.0, 0.0, spacing, [&](double x, double y) {
    const int i = static_cast<int>(std::lround(x / spacing)), j = static_cast<int>(std::lround(y / spacing));
    return z[static_cast<std::size_t>(j * n + i)];
  });
}

struct Fixture {
  CognitiveMap map;
  PlanningGraph graph;
  explicit Fixture(CognitiveMap m) : map(std::move(m)), graph(build_planning_graph(map)) {}
  PlanningProblem problem() const { return {&map, &graph}; }
};

PlanResult plan(Planner& planner, const Fixture& f, Vector2d start, Vector2d goal) {
  planner.setup(f.problem());
  PlanRequest request;
  request.start = start;
  request.goal = goal;
  return planner.solve(request);
}

TEST(Planner, Alg9ConnectsAGridsEightNeighbours) {
  const Fixture f(bumpy_grid(6, 0.3, 1));
  EXPECT_NEAR(f.graph.gamma_inf, 0.45, 1e-9);
  const auto inner = static_cast<std::size_t>(2 * 6 + 2);
  EXPECT_EQ(f.graph.offsets[inner + 1] - f.graph.offsets[inner], 8u);
}

TEST(Planner, TravelStepsGrowWithCostAndASignalsRangeIsFinite) {
  const NeuralPlannerParams p;
  std::int64_t last = 0;
  for (double c = 0.05; c < 5.0; c += 0.05) {
    const auto n = travel_steps(p, c);
    ASSERT_GE(n, last);
    last = n;
  }
  EXPECT_EQ(travel_steps(p, p.p_psp * 1.01), -1);
  EXPECT_EQ(travel_steps(p, felis::cognitive_map::kInfiniteCost), -1);
}

TEST(Planner, ClockedNetworkAndEventQueueFireEveryNeuronAtTheSameStep) {
  const Fixture f(bumpy_grid(7, 0.3, 3, 0.08));
  NeuralPlannerParams p;
  p.tau_ft = 600;  // fewer steps per connection keeps the clocked network quick
  const auto clocked = forward_transmission_clocked(p, f.graph, 0, -1);
  const auto events = forward_transmission(p, f.graph, 0, -1);
  ASSERT_EQ(clocked.fired, f.graph.size());
  EXPECT_EQ(clocked.fire_step, events.fire_step);
  EXPECT_EQ(clocked.fired_by, events.fired_by);
}

TEST(Planner, ForwardTransmissionFiresInDijkstraOrderOfTravelSteps) {
  // The FT wave is a shortest-path wave over the travel steps T_ij (Eq. 4.4).
  const Fixture f(bumpy_grid(10, 0.3, 4, 0.08));
  const NeuralPlannerParams p;
  const auto ft = forward_transmission(p, f.graph, 0, -1);
  for (std::uint32_t v = 0; v < f.graph.size(); ++v)
    for (std::uint32_t k = f.graph.offsets[v]; k < f.graph.offsets[v + 1]; ++k) {
      const auto n = travel_steps(p, f.graph.costs[k]);
      if (n >= 0) {
        EXPECT_LE(ft.fire_step[f.graph.targets[k]], ft.fire_step[v] + n);
      }
    }
}

TEST(Planner, NeuralPathCostEqualsDijkstraWhereTheAnswerIsKnown) {
  // Flat 9 x 11 grid, a wall across the middle up to y = 3.5: the optimum is Dijkstra's path
  // round the wall's north end; FT without pruning finds a path of the same cost.
  auto map = grid_map(9, 11, 0.0, 0.0, 0.5, [](double, double) { return 0.0; });
  for (std::uint32_t j = 0; j < 8; ++j)
    map.upsert({j * 9 + 4, {2.0, 0.5 * j, 0.0}, Eigen::Vector3d::UnitZ(), felis::cognitive_map::Label::kWall});
  const Fixture f(std::move(map));
  GraphSearchPlanner dijkstra(GraphSearchPlanner::Kind::kDijkstra);
  NeuralPlannerParams p;
  p.pruning = false;
  NeuralPlanner neural(p);
  const auto d = plan(dijkstra, f, {0.0, 0.0}, {4.0, 0.0});
  const auto n = plan(neural, f, {0.0, 0.0}, {4.0, 0.0});
  ASSERT_TRUE(d.ok());
  ASSERT_TRUE(n.ok());
  EXPECT_NEAR(n.cost, d.cost, 1e-9);
  double north = 0;
  for (const auto& w : n.waypoints) north = std::max(north, w.y());
  EXPECT_GE(north, 4.0);
  EXPECT_GT(d.cost, 2 * std::hypot(2.0, 4.0));
}

TEST(Planner, NeuralPathCostIsWithinOnePercentOfDijkstraOnRoughGrids) {
  for (unsigned seed = 20; seed < 25; ++seed) {
    const Fixture f(bumpy_grid(20, 0.3, seed, 0.12));
    GraphSearchPlanner dijkstra(GraphSearchPlanner::Kind::kDijkstra);
    GraphSearchPlanner astar(GraphSearchPlanner::Kind::kAStar);
    NeuralPlannerParams p;
    p.pruning = false;
    NeuralPlanner neural(p);
    const Vector2d s(0.1, 0.2), g(5.6, 5.5);
    const auto d = plan(dijkstra, f, s, g), a = plan(astar, f, s, g), n = plan(neural, f, s, g);
    ASSERT_TRUE(d.ok() && a.ok() && n.ok()) << seed;
    EXPECT_NEAR(a.cost, d.cost, 1e-9 * d.cost) << seed;
    EXPECT_LE(a.expanded, d.expanded) << seed;
    EXPECT_LE(n.cost, 1.01 * d.cost) << seed;
  }
}

TEST(Planner, PruningRemovesCollinearNeurons) {
  const Fixture f(grid_map(24, 5, 0.0, 0.0, 0.25, [](double, double) { return 0.0; }));
  NeuralPlanner neural;
  const auto r = plan(neural, f, {0.0, 0.5}, {5.75, 0.5});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.neurons_before_pruning, 24u);
  EXPECT_LE(r.vertices.size(), 6u);
  for (const auto& w : r.waypoints) EXPECT_NEAR(w.y(), 0.5, 1e-9);
  EXPECT_NEAR(r.cost, 5.75, 1e-9);
}

TEST(Planner, PruningNeverRaisesTheCostAboveTenPercentOfTheOptimum) {
  for (unsigned seed = 30; seed < 36; ++seed) {
    const Fixture f(bumpy_grid(20, 0.3, seed, 0.15));
    GraphSearchPlanner dijkstra(GraphSearchPlanner::Kind::kDijkstra);
    NeuralPlanner neural;
    const auto d = plan(dijkstra, f, {0.0, 5.7}, {5.7, 0.3});
    const auto n = plan(neural, f, {0.0, 5.7}, {5.7, 0.3});
    ASSERT_TRUE(d.ok() && n.ok()) << seed;
    EXPECT_LT(n.vertices.size(), n.neurons_before_pruning) << seed;
    EXPECT_LE(n.cost, 1.10 * d.cost) << seed;
    EXPECT_NEAR(n.cost, path_cost(f.map, n.waypoints), 1e-9 * n.cost) << seed;
  }
}

TEST(Planner, ReplanningAvoidsAReportedObstacle) {
  Fixture f(grid_map(25, 15, 0.0, 0.0, 0.2, [](double, double) { return 0.0; }));
  NeuralPlanner neural;
  const auto first = plan(neural, f, {0.0, 1.4}, {4.8, 1.4});
  ASSERT_TRUE(first.ok());
  const felis::cognitive_map::ObstacleReport box{3, {2.4, 1.4}, {0.2, 0.3}};
  f.map.report_obstacle(box);
  EXPECT_GT(update_costs(f.graph, f.map, box.center, 0.8), 0u);
  const auto again = neural.solve({{0.0, 1.4}, {4.8, 1.4}});
  ASSERT_TRUE(again.ok());
  EXPECT_GT(again.cost, first.cost);
  const Eigen::Vector2d half = box.half_size.array() + f.map.embodiment().obstacle_margin;
  for (std::size_t i = 1; i < again.waypoints.size(); ++i)
    for (double t = 0; t <= 1.0; t += 0.02) {
      const Vector2d p = ((1 - t) * again.waypoints[i - 1] + t * again.waypoints[i]).head<2>();
      EXPECT_FALSE(((p - box.center).cwiseAbs().array() < half.array()).all()) << p.transpose();
    }
}

TEST(Planner, UpdatingCostsWithinAnObstaclesReachEqualsRebuildingTheGraph) {
  Fixture f(bumpy_grid(30, 0.2, 7, 0.06));
  const felis::cognitive_map::ObstacleReport box{9, {3.1, 2.7}, {0.15, 0.1}};
  f.map.report_obstacle(box);
  EXPECT_GT(update_costs(f.graph, f.map, box.center, obstacle_reach(f.map.embodiment(), box) + f.graph.gamma_inf), 0u);
  // The same map built with the obstacle from the start: every face and connection computed anew.
  auto fresh_map = bumpy_grid(30, 0.2, 7, 0.06);
  fresh_map.report_obstacle(box);
  const Fixture fresh(std::move(fresh_map));
  ASSERT_EQ(fresh.graph.costs.size(), f.graph.costs.size());
  for (std::size_t k = 0; k < fresh.graph.costs.size(); ++k) ASSERT_EQ(fresh.graph.costs[k], f.graph.costs[k]) << k;
  f.map.clear_obstacle(9);
  update_costs(f.graph, f.map, box.center, obstacle_reach(f.map.embodiment(), box) + f.graph.gamma_inf);
  const Fixture clean(bumpy_grid(30, 0.2, 7, 0.06));
  for (std::size_t k = 0; k < clean.graph.costs.size(); ++k) ASSERT_EQ(clean.graph.costs[k], f.graph.costs[k]) << k;
}

TEST(Planner, ReportsNoSolutionAndInvalidEndpoints) {
  auto map = grid_map(9, 9, 0.0, 0.0, 0.5, [](double, double) { return 0.0; });
  for (std::uint32_t j = 0; j < 9; ++j)
    map.upsert({j * 9 + 4, {2.0, 0.5 * j, 0.0}, Eigen::Vector3d::UnitZ(), felis::cognitive_map::Label::kWall});
  const Fixture f(std::move(map));
  NeuralPlanner neural;
  GraphSearchPlanner dijkstra(GraphSearchPlanner::Kind::kDijkstra);
  EXPECT_EQ(plan(neural, f, {0.0, 0.0}, {4.0, 0.0}).status, Status::kNoSolution);
  EXPECT_EQ(plan(dijkstra, f, {0.0, 0.0}, {4.0, 0.0}).status, Status::kNoSolution);
  EXPECT_EQ(plan(neural, f, {-5.0, 0.0}, {1.0, 0.0}).status, Status::kInvalidStart);
  EXPECT_EQ(plan(neural, f, {0.0, 0.0}, {9.0, 9.0}).status, Status::kInvalidGoal);
}

TEST(Planner, RefusesBadParametersByName) {
  NeuralPlannerParams p;
  p.theta = 1.5;
  try {
    NeuralPlanner bad(p);
    FAIL() << "accepted theta 1.5";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("theta"), std::string::npos) << e.what();
  }
  p = {};
  p.bt_weight = 0.5;
  EXPECT_THROW(NeuralPlanner{p}, std::invalid_argument);
}

}  // namespace
