#include "felis/bench/ompl_planners.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "felis/planner/graph_search.h"

namespace felis::bench {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;
using cognitive_map::CognitiveMap;
using planner::PlanResult;
using planner::Status;

namespace {

Eigen::Vector2d xy(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1]};
}

// The validator and the objective ask for the same segment one after the other (RRT* checks a
// motion, then costs it): remember the last answer per thread (PRM* builds its roadmap in a
// thread of its own).
double cached_segment_cost(const CognitiveMap& map, const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
  thread_local const CognitiveMap* last_map = nullptr;
  thread_local Eigen::Vector2d last_p, last_q;
  thread_local double last_cost = 0;
  if (last_map != &map || p != last_p || q != last_q) {
    last_map = &map;
    last_p = p;
    last_q = q;
    last_cost = map.segment_cost(p, q);
  }
  return last_cost;
}

class MapValidity : public ob::StateValidityChecker {
 public:
  MapValidity(const ob::SpaceInformationPtr& si, const CognitiveMap& map) : ob::StateValidityChecker(si), map_(map) {}
  bool isValid(const ob::State* s) const override { return map_.traversable(xy(s)); }

 private:
  const CognitiveMap& map_;
};

// A motion is valid when the map can cost it: it stays on the mesh and on traversable faces.
class MapMotionValidator : public ob::MotionValidator {
 public:
  MapMotionValidator(const ob::SpaceInformationPtr& si, const CognitiveMap& map) : ob::MotionValidator(si), map_(map) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = std::isfinite(cached_segment_cost(map_, xy(s1), xy(s2)));
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    // The map does not say where along the segment it fails; none of these planners asks.
    if (last_valid.first) si_->copyState(last_valid.first, s1);
    last_valid.second = 0;
    return false;
  }

 private:
  const CognitiveMap& map_;
};

// The map's cost of a straight motion (the integral of X_ext / success, Eq. 4.7), directed:
// uphill costs more than downhill.
class TerrainObjective : public ob::OptimizationObjective {
 public:
  TerrainObjective(const ob::SpaceInformationPtr& si, const CognitiveMap& map)
      : ob::OptimizationObjective(si), map_(map), per_metre_(map.min_cost_per_metre()) {
    description_ = "cognitive map terrain cost";
    const double per_metre = per_metre_;
    setCostToGoHeuristic([per_metre](const ob::State* s, const ob::Goal* goal) {
      return ob::Cost(per_metre * std::max(0.0, goal->as<ob::GoalRegion>()->distanceGoal(s)));
    });
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* s1, const ob::State* s2) const override {
    const double c = cached_segment_cost(map_, xy(s1), xy(s2));
    return std::isfinite(c) ? ob::Cost(c) : infiniteCost();
  }
  // Admissible: no face costs less than min_cost_per_metre per metre of x-y travel.
  ob::Cost motionCostHeuristic(const ob::State* s1, const ob::State* s2) const override {
    return ob::Cost(per_metre_ * (xy(s1) - xy(s2)).norm());
  }
  // Uphill and downhill differ: RRT* must not reuse a motion's cost for its reverse.
  bool isSymmetric() const override { return false; }

 private:
  const CognitiveMap& map_;
  double per_metre_;
};

// OMPL reseeds its seed generator with the first seed it was given whenever setSeed() is called
// (and logs an error after the first RNG exists, which is harmless here): seeding before every
// solve makes each solve repeatable whatever ran before it.
void seed_ompl(std::uint64_t seed) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  const auto level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed % 4294967291u) + 1);
  ompl::msg::setLogLevel(level);
}

// A graph vertex can touch a blocked face, and locating it may land on that face: then the state
// is moved 1 cm along one of its traversable connections, onto ground the graph planners use.
Eigen::Vector2d valid_point_at(const planner::PlanningGraph& g, const CognitiveMap& map, std::int64_t v) {
  const Eigen::Vector2d p = g.positions[v].head<2>();
  if (map.traversable(p)) return p;
  for (std::uint32_t k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
    if (!std::isfinite(g.costs[k])) continue;
    const Eigen::Vector2d d = g.positions[g.targets[k]].head<2>() - p;
    const Eigen::Vector2d q = p + std::min(0.01, 0.25 * d.norm()) * d.normalized();
    if (map.traversable(q)) return q;
  }
  return p;
}

}  // namespace

double time_to_within(const std::vector<std::pair<double, double>>& trajectory, double optimum, double tolerance) {
  for (const auto& [t, c] : trajectory)
    if (c <= optimum * (1 + tolerance)) return t;
  return -1;
}

OmplPlanner::OmplPlanner(Kind kind, std::uint64_t seed) : kind_(kind), seed_(seed) {
  if (ompl::msg::getLogLevel() < ompl::msg::LOG_WARN) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}
OmplPlanner::~OmplPlanner() = default;

std::string_view OmplPlanner::name() const {
  switch (kind_) {
    case Kind::kRrtStar: return "rrtstar";
    case Kind::kPrmStar: return "prmstar";
    case Kind::kBitStar: return "bitstar";
  }
  return "ompl";
}

void OmplPlanner::setup(const planner::PlanningProblem& problem) { problem_ = problem; }

void OmplPlanner::clear() {
  problem_ = {};
  trajectory_.clear();
}

PlanResult OmplPlanner::solve(const planner::PlanRequest& request) {
  const auto t0 = Clock::now();
  PlanResult result;
  trajectory_.clear();
  const CognitiveMap& map = *problem_.map;
  std::int64_t start = -1, goal = -1;
  if (!planner::snap_endpoints(*problem_.graph, request, start, goal, result)) return result;
  const Eigen::Vector2d start_xy = valid_point_at(*problem_.graph, map, start);
  const Eigen::Vector2d goal_xy = valid_point_at(*problem_.graph, map, goal);

  seed_ompl(seed_);
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  const auto [lo, hi] = map.bounds();
  ob::RealVectorBounds bounds(2);
  for (int i = 0; i < 2; ++i) {
    bounds.setLow(i, lo[i]);
    bounds.setHigh(i, hi[i]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<MapValidity>(si, map));
  si->setMotionValidator(std::make_shared<MapMotionValidator>(si, map));
  si->setup();

  ob::ScopedState<ob::RealVectorStateSpace> s(space), g(space);
  s[0] = start_xy.x();
  s[1] = start_xy.y();
  g[0] = goal_xy.x();
  g[1] = goal_xy.y();
  if (!si->isValid(s.get())) {
    result.status = Status::kInvalidStart;
    return result;
  }
  if (!si->isValid(g.get())) {
    result.status = Status::kInvalidGoal;
    return result;
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g);
  pdef->setOptimizationObjective(std::make_shared<TerrainObjective>(si, map));
  pdef->setIntermediateSolutionCallback(
      [this, t0](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost cost) {
        const double t = std::chrono::duration<double>(Clock::now() - t0).count();
        if (trajectory_.empty() || cost.value() < trajectory_.back().second) trajectory_.emplace_back(t, cost.value());
      });

  ob::PlannerPtr planner;
  switch (kind_) {
    case Kind::kRrtStar: {
      auto rrt = std::make_shared<og::RRTstar>(si);
      rrt->setInformedSampling(true);
      planner = rrt;
      break;
    }
    case Kind::kPrmStar: planner = std::make_shared<og::PRMstar>(si); break;
    // OMPL names its default (k-nearest) BIT* kBITstar and warns under any other name.
    case Kind::kBitStar: planner = std::make_shared<og::BITstar>(si, "kBITstar"); break;
  }
  planner->setProblemDefinition(pdef);
  planner->setup();

  const auto path_of = [&]() {
    std::vector<Eigen::Vector3d> out;
    const auto path = pdef->getSolutionPath();
    if (!path) return out;
    for (const ob::State* st : path->as<og::PathGeometric>()->getStates()) {
      const Eigen::Vector2d p = xy(st);
      out.emplace_back(p.x(), p.y(), map.height(p).value_or(0.0));
    }
    return out;
  };
  const double budget = std::chrono::duration<double>(request.time_limit).count();
  if (planner->getSpecs().canReportIntermediateSolutions) {
    planner->solve(ob::timedPlannerTerminationCondition(budget));
  } else {
    // PRM* reports its solution only when solve() returns: solve in slices (the roadmap persists
    // between calls) and read the best path after each.
    const double slice = std::max(0.01, budget / 50);
    for (;;) {
      const double left = budget - std::chrono::duration<double>(Clock::now() - t0).count();
      if (left <= 0) break;
      planner->solve(ob::timedPlannerTerminationCondition(std::min(slice, left)));
      if (pdef->hasExactSolution()) {
        const double c = planner::path_cost(map, path_of());
        const double t = std::chrono::duration<double>(Clock::now() - t0).count();
        if (trajectory_.empty() || c < trajectory_.back().second) trajectory_.emplace_back(t, c);
      }
    }
  }
  result.time = Clock::now() - t0;
  if (!pdef->hasSolution()) {
    result.status = Status::kNoSolution;
    return result;
  }
  result.status = pdef->hasExactSolution() ? Status::kExactSolution : Status::kApproximateSolution;
  result.waypoints = path_of();
  result.cost = planner::path_cost(map, result.waypoints);
  const double t_end = std::chrono::duration<double>(result.time).count();
  if (result.ok() && (trajectory_.empty() || result.cost < trajectory_.back().second))
    trajectory_.emplace_back(t_end, result.cost);
  // Samples are not graph vertices; `expanded` counts the planner's motion checks instead.
  result.expanded = si->getMotionValidator()->getValidMotionCount() + si->getMotionValidator()->getInvalidMotionCount();
  return result;
}

}  // namespace felis::bench
