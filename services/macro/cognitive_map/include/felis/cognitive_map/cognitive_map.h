// The cognitive map (Th. 4.1): the ground the robot can reach, as a 2.5D Delaunay triangulation
// (CGAL, x-y projection) of localized map nodes, with a traversal cost and a success estimate for
// this embodiment. Th. 4.1.1 says only that the map "analyzes the energy required and the
// successful rate of the robot movement from one node to another node"; the cost per metre here is
// the external influence of the neural planner (Eq. 4.7) evaluated on the mesh:
//   X_ext = s_f + s_w + s_s + s_unp
// s_f: friction constant (the flat-ground cost, 1 by default, which fixes the unit: a cost of 1 is
// one metre of flat ground); s_w: the robot's weight force along the direction of travel (Eq. 4.8),
// read as a magnitude divided by m*g, uphill and downhill weighted apart; s_s: the neighbour
// heights (Eq. 4.9), read as the roughness of the face's vertices against its plane, per leg
// length; s_unp: the influence of unpredictable obstacles, a Gaussian around each report. A face
// is not traversable when it is steeper than the robot's max slope over more than its max step,
// when a vertex is labelled wall or obstacle, or inside an obstacle report's footprint. The cost
// of a straight segment is the integral of X_ext / success over the faces it crosses, so any
// planner (graph or sampling) pays the same cost for the same motion.
//
// The CGAL types stay in cognitive_map.cpp; this header is plain C++ and Eigen.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace felis::cognitive_map {

inline constexpr double kInfiniteCost = std::numeric_limits<double>::infinity();

// Surface classes of the micro level (felis.v1.SurfaceLabel, same numbers).
enum class Label : std::uint8_t {
  kUnspecified = 0,
  kUnknown = 1,
  kSafeGround = 2,
  kWall = 3,
  kObstacle = 4,
  kObject = 5,
  kRung = 6,
};

// What this robot can walk on, and the weights of the cost terms. Immutable once the map exists.
struct Embodiment {
  double max_slope = 0.4363;     // rad (25 deg): steeper faces block unless lower than max_step
  double max_step = 0.05;        // m: a height span the legs step up or down
  double leg_length = 0.32;      // m (femur 145 mm + tibia 175 mm): scale of roughness
  double friction = 1.0;         // s_f per metre: flat ground
  double climb_weight = 3.0;     // s_w per metre per unit uphill grade (dz/dxy)
  double descent_weight = 1.0;   // s_w per metre per unit downhill grade
  double roughness_weight = 4.0; // s_s per metre per (RMS vertex deviation / leg length)
  double obstacle_weight = 4.0;  // peak s_unp per metre at an obstacle's edge
  double obstacle_influence = 0.3;  // m, sigma of the s_unp Gaussian outside the footprint
  double obstacle_margin = 0.2;  // m added to an obstacle's half-size: the body's half-width
  double wall_weight = 0.0;      // peak cost per metre at a wall node (0, the default: walls only block)
  double wall_influence = 0.25;  // m, sigma of that cost's Gaussian around each wall node
  double prior_successes = 4.0;  // Beta prior weight of the geometric success estimate
  // Validates; throws std::invalid_argument naming the field.
  void validate() const;
};

struct MapNode {
  std::uint32_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, map frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Label label = Label::kSafeGround;
};

// An unpredictable obstacle reported by the robot (Th. 4.2.2, s_unp): a box footprint on the
// ground, axis-aligned in the map frame.
struct ObstacleReport {
  std::uint32_t id = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m
  Eigen::Vector2d half_size = Eigen::Vector2d::Zero();  // m
};

// Distance from an obstacle report's centre beyond which it changes no cost (its footprint, the
// margin and the s_unp Gaussian cut at 4 sigma): the radius to pass to planner::update_costs.
double obstacle_reach(const Embodiment& embodiment, const ObstacleReport& obstacle);

// An obstacle next to the base is under the head, out of attention's view (Th. A.2.1: four ToF
// sensors in the head, 0.41 m ahead of the base and 20 deg down; the neck only pitches), so
// attention's silence about it says nothing and the planner, with obstacle_memory_distance > 0,
// keeps it (the short-term memory of s_unp, Th. 4.2.2; off in the stacks, services/macro/README.md).
// Elsewhere silence forgets, behind the robot too: the rough ground's false reports would
// otherwise pile up out of view (seed 341: 0.8 m tracks behind the robot closed the way round
// the barrier).
bool under_the_head(const Eigen::Vector2d& base, double near, const ObstacleReport& obstacle);

// A mesh edge with its attributes (felis.v1.CognitiveMap.Edge).
struct EdgeInfo {
  std::uint32_t a = 0, b = 0;     // node ids
  double cost = 0;                // segment cost a -> b
  double success = 1;             // 0..1
  double slope = 0;               // rad along the edge
  double step_height = 0;         // m, |z_b - z_a|
  double roughness = 0;           // m, mean of the adjacent faces
  bool traversable = true;
};

struct FaceInfo {
  std::uint32_t a = 0, b = 0, c = 0;  // node ids, counter-clockwise in x-y
  double slope = 0;                   // rad
  double roughness = 0;               // m
  double success = 1;                 // mean of the Beta estimate
  bool traversable = true;
};

// Straight motions that the robot walked (success) or fell on (failure), for the experience
// update of the success estimates.
struct Traversal {
  Eigen::Vector2d from = Eigen::Vector2d::Zero();
  Eigen::Vector2d to = Eigen::Vector2d::Zero();
  bool succeeded = true;
};

class CognitiveMap {
 public:
  explicit CognitiveMap(Embodiment embodiment = {});
  ~CognitiveMap();
  CognitiveMap(CognitiveMap&&) noexcept;
  CognitiveMap& operator=(CognitiveMap&&) noexcept;
  CognitiveMap(const CognitiveMap&) = delete;
  CognitiveMap& operator=(const CognitiveMap&) = delete;

  const Embodiment& embodiment() const;

  // Inserts a node, or moves and relabels the node with that id. Nodes whose x-y coincide with an
  // existing node (within 1 mm) replace it. Throws std::invalid_argument on non-finite input.
  void upsert(const MapNode& node);
  // Removes a node; false when the id is unknown.
  bool remove(std::uint32_t id);
  void clear();
  std::size_t size() const;
  std::optional<MapNode> node(std::uint32_t id) const;
  std::vector<MapNode> nodes() const;
  // The node nearest to p in x-y; nullopt when the map is empty.
  std::optional<MapNode> nearest(const Eigen::Vector2d& p) const;
  // Incremented by every change (nodes, obstacles, experience).
  std::uint64_t revision() const;

  void report_obstacle(const ObstacleReport& obstacle);  // same id: moved
  bool clear_obstacle(std::uint32_t id);
  const std::vector<ObstacleReport>& obstacles() const;

  // Experience: faces crossed by the motion count one success or one failure.
  void record_traversal(const Traversal& traversal);

  // Cost of walking the straight x-y segment p -> q on the mesh surface: the integral of
  // X_ext / success over the faces it crosses; kInfiniteCost when it leaves the mesh or crosses a
  // face that is not traversable.
  double segment_cost(const Eigen::Vector2d& p, const Eigen::Vector2d& q) const;
  // The same from a node's position (its mesh neighbourhood is the walk's start: no search).
  double segment_cost_from(std::uint32_t node_id, const Eigen::Vector2d& q) const;
  // True when (x, y) lies on a traversable face (on a node or edge: touches one).
  bool traversable(const Eigen::Vector2d& p) const;
  // Height of the mesh surface at (x, y); nullopt outside the mesh.
  std::optional<double> height(const Eigen::Vector2d& p) const;
  // Lower bound of the cost per metre of x-y distance anywhere (the A* and OMPL heuristic).
  double min_cost_per_metre() const;

  // Axis-aligned x-y bounds of the nodes (min, max); zero when empty.
  std::pair<Eigen::Vector2d, Eigen::Vector2d> bounds() const;

  // Median x-y length of the triangulation's edges (0 with fewer than two nodes): the map's
  // resolution.
  double median_edge_length() const;

  std::vector<EdgeInfo> edges() const;
  std::vector<FaceInfo> faces() const;
  // True when CGAL's validity check of the triangulation passes.
  bool is_valid() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A regular grid map (the thesis's 20 x 20 of Fig. 4.11c) through the same interface: nodes at
// (x0 + i*spacing, y0 + j*spacing) with heights from `height(x, y)`, ids j*nx + i.
template <typename HeightFn>
CognitiveMap grid_map(int nx, int ny, double x0, double y0, double spacing, HeightFn height,
                      Embodiment embodiment = {}) {
  CognitiveMap map(embodiment);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = x0 + i * spacing, y = y0 + j * spacing;
      map.upsert({static_cast<std::uint32_t>(j * nx + i), {x, y, height(x, y)}, Eigen::Vector3d::UnitZ(),
                  Label::kSafeGround});
    }
  return map;
}

}  // namespace felis::cognitive_map
