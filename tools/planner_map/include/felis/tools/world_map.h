// A scenario world sampled as the planner's map nodes: the ground and the boxes present at t = 0
// (sudden obstacles are left for the robot to discover) on a regular grid, in the map (= world)
// frame. A node whose cell holds a box top more than `step` above the ground is a wall, lifted to
// that top. What felis_planner_map writes as a node file and what the in-process navigation
// (`felis sim run --motion navigate`) plans on.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "felis/sim/world.h"

namespace felis::tools {

struct WorldMapWindow {
  double spacing = 0.25;  // m
  double x_min = -1.5, x_max = 9.5, y_min = -4.0, y_max = 4.0;  // m
  double step = 0.05;     // m, the embodiment's max_step
};

struct WorldMapNode {
  std::uint32_t id = 0;  // j * nx + i
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool wall = false;
};

// Throws std::invalid_argument for an empty window or a spacing <= 0.
std::vector<WorldMapNode> sample_world_map(const sim::World& world, const WorldMapWindow& window);

}  // namespace felis::tools
