// Localization and mapping from the topology (Th. 5.1): the DD-GNG nodes of each frame are
// matched against a map of nodes with surface normals, the robot's 6D pose is corrected by a
// point-to-plane match, and the frame's nodes are merged into the map or added to it.
//
// Stages, with our readings (the thesis gives neither thresholds nor a merge rule, and garbles
// Eq. 5.2, 5.5 and 5.6):
//  1. Confidence nodes (Th. 5.1.1): a frame node is confident once its normal, carried into the
//     odom frame by the pose prior, has stayed within `stable_angle` of itself and its position
//     within `stable_distance` over `stable_frames` consecutive frames (tracked by the GNG node
//     id). A stable normal is one the GNG has settled on, not a node still moving over an edge.
//  2. Nearest map node (Eq. 5.1-5.2): within `match_radius` of the confident node (Eq. 5.1, the
//     distance), the nearest whose unit normal has a dot product with the node's of at least
//     cos(`normal_angle`) (Eq. 5.2 read as the similarity A_v . Q_v of the two unit normals).
//  3. 6D match (Eq. 5.3-5.6): Eq. 5.3 is the mean point-to-plane translation correction along the
//     normals, Eq. 5.4 its integration; Eq. 5.5-5.6 read as the rotational half. We solve both
//     halves together as Gauss-Newton on the point-to-plane residuals n_q . (R p + t - q), with
//     the correspondences re-found each iteration, from the prior pose until the update is below
//     `converged_translation` / `converged_rotation` or `max_iterations`.
//  4. Degeneracy: the 6x6 information matrix's eigenvalues below `degenerate_ratio` times its
//     largest mark directions the geometry does not constrain (a flat floor leaves x, y and yaw
//     free); the update is confined to the constrained directions, the prior holds in the others,
//     and the covariance there is the prior's.
//  5. Insertion (Th. 5.1.2.3): a confident node within `merge_distance` of a matched map node with
//     a similar normal is merged into it (observation-weighted mean of position and normal, the
//     latest non-zero label); others become new map nodes. A map node's confidence
//     is 1 - exp(-observations / `confidence_observations`).
#pragma once

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace felis::localization {

// Labels of the micro level (felis.v1.SurfaceLabel numbers).
using Label = std::uint8_t;

struct MatcherParams {
  int stable_frames = 3;
  double stable_angle = 0.1745;       // rad (10 deg)
  double stable_distance = 0.05;      // m
  double match_radius = 0.25;         // m, the "defined range" of Th. 5.1.2.1
  double normal_angle = 0.349;        // rad (20 deg)
  int max_iterations = 20;
  double converged_translation = 1e-5;  // m
  double converged_rotation = 1e-5;     // rad
  double degenerate_ratio = 1e-3;
  int min_matches = 6;                // below: no correction, the prior holds
  double merge_distance = 0.06;       // m
  double confidence_observations = 5.0;
  double residual_floor = 0.005;      // m, lower bound of the residual sigma in the covariance
  double max_range = 4.0;             // m, frame nodes farther from base_link are not used
  void validate() const;              // throws std::invalid_argument naming the field
};

struct FrameNode {
  std::uint32_t gng_id = 0;           // DD-GNG node slot, stable while the node lives
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, base_link
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, base_link
  Label label = 0;
};

struct MapNode {
  std::uint32_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, map
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Label label = 0;
  double observations = 0;
  double confidence = 0;
};

// Pose and covariance over (x, y, z, rot x, rot y, rot z), the rotation a small angle in the
// map frame applied on the left.
using Covariance = Eigen::Matrix<double, 6, 6>;

struct MatchResult {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // map -> base_link
  Covariance covariance = Covariance::Zero();
  int confident = 0;       // confident frame nodes
  int matched = 0;         // of those, matched to map nodes in the last iteration
  int iterations = 0;
  double rms_residual = 0; // m, point-to-plane, last iteration
  // Directions the geometry constrained: x, y, z, roll, pitch, yaw of the map frame.
  std::array<bool, 6> constrained{};
  bool corrected = false;  // false: too few matches, the prior was kept
  int inserted = 0;        // new map nodes
  int merged = 0;          // map nodes refreshed
};

struct MatcherState {
  std::vector<MapNode> map;                           // index = id
  std::vector<std::uint32_t> changed;                 // ids inserted or merged since take_changes()
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;  // spatial hash of map ids
  double cell = 0.25;
  struct Track {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // odom frame (prior), last frame
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    int stable = 0;
    std::uint64_t frame = 0;
  };
  std::unordered_map<std::uint32_t, Track> tracks;    // by GNG id
  std::uint64_t frames = 0;

  explicit MatcherState(const MatcherParams& params);
  // Map ids changed since the last call (for incremental map publication).
  std::vector<std::uint32_t> take_changes();
};

// One frame: confidence nodes, the 6D match from `prior` (map -> base_link predicted by the
// odometry, with covariance `prior_covariance`), then insertion. The first frame (empty map)
// seeds the map at the prior.
MatchResult match_topology(const MatcherParams& params, MatcherState& state, const std::vector<FrameNode>& frame,
                           const Eigen::Isometry3d& prior, const Covariance& prior_covariance);

}  // namespace felis::localization
