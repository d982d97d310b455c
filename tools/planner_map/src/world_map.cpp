#include "felis/tools/world_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace felis::tools {

std::vector<WorldMapNode> sample_world_map(const sim::World& world, const WorldMapWindow& w) {
  if (!(w.spacing > 0) || !(w.x_max > w.x_min) || !(w.y_max > w.y_min)) {
    throw std::invalid_argument("world map: empty window or spacing <= 0");
  }
  const int nx = static_cast<int>(std::floor((w.x_max - w.x_min) / w.spacing + 1e-9)) + 1;
  const int ny = static_cast<int>(std::floor((w.y_max - w.y_min) / w.spacing + 1e-9)) + 1;
  std::vector<WorldMapNode> nodes;
  nodes.reserve(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = w.x_min + i * w.spacing, y = w.y_min + j * w.spacing;
      const double ground = world.ground_height(x, y);
      // The highest support in the node's cell, so that walls thinner than the grid are seen.
      double top = ground;
      for (const double dx : {-0.5, 0.0, 0.5})
        for (const double dy : {-0.5, 0.0, 0.5}) {
          const double cx = x + dx * w.spacing * 0.99, cy = y + dy * w.spacing * 0.99;
          top = std::max(top, sim::support_height(world, cx, cy, 0.0) - world.ground_height(cx, cy) + ground);
        }
      WorldMapNode& n = nodes.emplace_back();
      n.id = static_cast<std::uint32_t>(j * nx + i);
      n.wall = top - ground > w.step;
      n.position = {x, y, n.wall ? top : ground};
    }
  return nodes;
}

}  // namespace felis::tools
