// Surfaces and segmentation over the DD-GNG graph (Th. 3.1.1.1, Eq. 3.1-3.5): triangles of
// mutually connected nodes become facets with unit normals (Eq. 3.1), neighbouring facets are
// weighted by the angle between their normals (Eq. 3.2), region growing with threshold psi joins
// them into surfaces with a mean normal (Eq. 3.3), and each surface is classified by its angle to
// the vertical (Eq. 3.4) and its height above the ground into safe ground, wall, obstacle (an
// object in the robot's pathway) or object (elsewhere). Objects are groups of adjacent non-ground,
// non-wall surfaces, reported with position, size, height and node density (Eq. 3.5).
//
// Pure core: SegmentationParams, SegmentationState (preallocated for the GNG's node cap),
// segment() once per frame after gng_step().
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "felis/attention/dd_gng.h"

namespace felis::attention {

// Class of a node, surface or object; values match felis.v1.SurfaceLabel.
enum class Label : std::uint8_t { kUnspecified = 0, kUnknown = 1, kSafeGround = 2, kWall = 3, kObstacle = 4, kObject = 5 };
const char* label_name(Label label);

// The corridor ahead of the robot that its next steps cross, in the cloud frame (base_link).
struct Pathway {
  float x_min = 0.0f;       // m
  float x_max = 2.0f;       // m
  float half_width = 0.35f; // m, |y| limit
  bool contains_xy(float x, float y) const { return x >= x_min && x <= x_max && y >= -half_width && y <= half_width; }
};

struct SegmentationParams {
  float psi = 0.2618f;             // rad (15 deg): neighbouring facets join below this angle (Eq. 3.3)
  float region_angle = 0.5236f;    // rad (30 deg): and when within this of the region's mean normal
  float slope_limit = 0.3491f;     // rad (20 deg): steepest walkable slope of the robot
  float slope_tolerance = 0.0873f; // rad (5 deg): normal estimation error allowed on slope_limit
  float wall_angle = 1.2217f;      // rad (70 deg): surfaces steeper than this are vertical
  float wall_min_height = 0.5f;    // m: a vertical surface reaching this high above ground is a wall
  float obstacle_min_height = 0.03f;  // m: lower objects are ground roughness (safe ground)
  float step_height = 0.03f;       // m: a walkable surface starting higher than this is an object top
  // m: an object's height is taken above the safe ground within this of its x-y box (the ground
  // that supports it), not above the one plane fitted to all the ground; 0: that plane.
  float local_ground_radius = 0.3f;
  // m: an object within this of the edge of the graph (its farthest node along x over the
  // object's y span, its outermost along y over its x span) is cut by the edge of the view and
  // labelled unknown until it is seen whole; 0: objects at the edge count.
  float edge_margin = 0.1f;
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();         // gravity-aligned vertical, cloud frame
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();   // m, sensor position: normals face it
  Pathway pathway;

  void validate() const;  // throws std::invalid_argument "segmentation.<field>: ..."
};

struct Facet {
  std::int32_t v[3] = {-1, -1, -1};  // node slots
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit (Eq. 3.1), facing the viewpoint
  float area = 0;                    // m^2
  std::int32_t region = -1;
  std::int32_t adjacent[6] = {-1, -1, -1, -1, -1, -1};  // facets sharing an edge
  std::int32_t n_adjacent = 0;
};

struct Region {
  Label label = Label::kUnspecified;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit mean facet normal (Eq. 3.3)
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  // m, mean of its nodes
  Eigen::Vector3f extent = Eigen::Vector3f::Zero();    // m, oriented bounding box size
  Eigen::Matrix3f axes = Eigen::Matrix3f::Identity();  // columns: box axes (principal axes)
  float area = 0;         // m^2
  float slope = 0;        // rad, gamma of Eq. 3.4
  float min_height = 0;   // m, lowest node above the ground plane
  float max_height = 0;   // m, highest node above the ground plane
  std::int32_t facets = 0;
  std::int32_t nodes = 0;
  std::int32_t object = -1;  // index into objects when part of one
};

// A group of adjacent obstacle/object surfaces (Ob of Th. 3.1.1.1).
struct DetectedObject {
  Label label = Label::kObstacle;                   // kObstacle (in the pathway) or kObject
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // m, centre of the box from ground to top
  Eigen::Vector3f size = Eigen::Vector3f::Zero();      // m, along x, y, z of the cloud frame
  float height = 0;        // m, top above the ground
  std::int32_t nodes = 0;  // nodes labelled with it
  float density = 0;       // d of Eq. 3.5: nodes per m^3 of its box
};

struct SegmentationState {
  explicit SegmentationState(const GngParams& gng);  // sized for gng.max_nodes

  std::vector<Facet> facets;
  std::vector<Region> regions;
  std::vector<DetectedObject> objects;
  std::vector<Label> node_label;          // per GNG slot
  std::vector<std::int32_t> node_region;  // per GNG slot, -1: none
  std::vector<std::int32_t> node_object;  // per GNG slot, -1: none
  // Ground plane n . p = d fitted to the base ground surface (the largest walkable one).
  Eigen::Vector3f ground_normal = Eigen::Vector3f::UnitZ();
  float ground_offset = 0;  // m
  bool has_ground = false;
  // Scratch, preallocated.
  std::vector<std::int32_t> incidence_offset, incidence, queue, parent;
  std::vector<Eigen::Vector3f> boxes;
  std::vector<Eigen::Vector2f> ground_around;  // per object: summed height and count of the safe ground around it
  std::vector<Eigen::Vector3f> graph_extent;   // per object: farthest x, lowest and highest y of the graph beside it
  std::size_t max_facets = 0;
};

struct SegmentationStats {
  int facets = 0;
  int regions = 0;
  int objects = 0;
  int obstacles = 0;
  bool facets_truncated = false;  // more triangles than the preallocated facet capacity
};

SegmentationStats segment(const SegmentationParams& params, const GngState& gng, SegmentationState& state);

// The rules of Eq. 3.4 that segment() applies, as pure functions, so that other segmentations
// (the PCL peer of bench/attention) label their surfaces the same way. A surface with slope
// `slope` (rad from `up`) whose nodes lie between min_height and max_height above the ground:
// kSafeGround when walkable (slope <= slope_limit + slope_tolerance) and either connected to the
// base ground over walkable surfaces or starting within step_height of it; kWall when within
// pi/2 - wall_angle of vertical and reaching wall_min_height; otherwise kObstacle, a part of an
// object still to be grouped.
Label classify_surface(const SegmentationParams& params, float slope, float min_height, float max_height,
                       bool connected_to_ground);
// A group of such parts whose top is `height` above the ground and whose box spans [lo, hi]:
// kSafeGround (roughness) below obstacle_min_height, kObstacle when the box overlaps the
// pathway, kObject elsewhere.
Label classify_object(const SegmentationParams& params, float height, const Eigen::Vector3f& lo,
                      const Eigen::Vector3f& hi);

// Height of p above the fitted ground plane, m (p's height above z = 0 when there is none).
float height_above_ground(const SegmentationState& state, const Eigen::Vector3f& p);

}  // namespace felis::attention
