// Localization and mapping from the topology (Th. 5.1): the DD-GNG nodes of each frame are
// matched against a map of nodes with surface normals, the robot's 6D pose is corrected by a
// point-to-plane match fused with the odometry prior, and the frame's nodes are merged into the
// map or added to it.
//
// Stages, with our readings (the thesis gives neither thresholds nor a merge rule, and garbles
// Eq. 5.2, 5.5 and 5.6):
//  1. Confidence nodes (Th. 5.1.1): a frame node is confident once it has been tracked (by its GNG
//     id) over `stable_frames` consecutive frames, its normal, carried into the map frame by the
//     pose prior, within `stable_angle` from frame to frame, and its plane fixed in the map frame:
//     over those frames the node moved along its own normal by at most `stable_distance` plus
//     `stable_fraction` of the base's motion along that normal. The DD-GNG lags a moving scene, so
//     a lagging node moves with the robot (in base_link it barely moves) and matching it drags the
//     pose back; sliding within its own plane does not bias a point-to-plane match and is allowed.
//  2. Nearest map node (Eq. 5.1-5.2): within `match_radius` of the confident node (Eq. 5.1, the
//     distance), the nearest whose unit normal has a dot product with the node's of at least
//     cos(`normal_angle`) (Eq. 5.2 read as the similarity A_v . Q_v of the two unit normals).
//  3. 6D match (Eq. 5.3-5.6): Eq. 5.3 is the mean point-to-plane translation correction along the
//     normals, Eq. 5.4 its integration; Eq. 5.5-5.6 read as the rotational half. We solve both
//     halves together as Gauss-Newton on the point-to-plane residuals n_q . (R p + t - q), with
//     the correspondences re-found each iteration, from the prior pose until the update is below
//     `converged_translation` / `converged_rotation` or `max_iterations`. Each residual is
//     weighted by Cauchy's kernel of scale `robust_scale` (an iteratively reweighted least
//     squares) and by the map node's confidence; the residual sigma is max(rms, `residual_floor`).
//  4. Fusion with the odometry (information form): the normal equations of 3. plus the prior's
//     information (prior covariance + `prior_floor_*`^2: the prior is never trusted more than
//     that per frame) on the pose's departure from the prior. Degeneracy: the match's 6x6
//     information eigenvalues below `degenerate_ratio` times its largest mark directions the
//     geometry does not constrain (a flat floor leaves x, y and yaw free); those are dropped from
//     the match, so the prior holds there with its covariance.
//  5. Gate: a correction whose Mahalanobis distance from the prior (covariance prior + match)
//     exceeds `gate_chi2` is refused: the prior is kept and the frame's nodes are not inserted.
//  0. Label consistency: nodes the micro level could not classify (unknown: inconsistent normals),
//     and safe-ground or wall nodes whose normal contradicts their label, are not used; on rough
//     ground they were a third of the nodes, and their random steep normals made x and y look
//     constrained, so that the GNG lag dragged the pose back along them.
//  6. Insertion (Th. 5.1.2.3): a confident node within `merge_distance` of a matched map node with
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
inline constexpr Label kLabelUnspecified = 0, kLabelUnknown = 1, kLabelSafeGround = 2, kLabelWall = 3;

struct MatcherParams {
  int stable_frames = 3;
  // DD-GNG tracking lag, frames: a node trails a moving scene by about 1 / (its learning rate per
  // frame), about 9 frames at eta1 0.08, eta2 0.008 and one sample per node per frame.
  double gng_lag = 9.0;
  double lag_scale = 0.002;           // m, Cauchy scale of the lag along a node's normal (its weight)
  double stable_angle = 0.1745;       // rad (10 deg)
  double stable_distance = 0.01;      // m, along the node's normal over stable_frames
  double stable_fraction = 0.2;       // of the base's motion along the normal over stable_frames
  double match_radius = 0.15;         // m, the "defined range" of Th. 5.1.2.1
  double normal_angle = 0.349;        // rad (20 deg)
  int max_iterations = 20;
  double converged_translation = 1e-5;  // m
  double converged_rotation = 1e-5;     // rad
  double degenerate_ratio = 1e-3;
  int min_matches = 6;                // below: no correction, the prior holds
  double merge_distance = 0.06;       // m
  double merge_weight_cap = 50;       // observations a map node's mean weighs at most (it adapts)
  double confidence_observations = 5.0;
  double residual_floor = 0.005;      // m, lower bound of the residual sigma
  double robust_scale = 0.02;         // m, Cauchy kernel scale of the residuals
  // The nodes' errors are correlated (the GNG lag biases them together): the match's information
  // counts at most this many independent nodes.
  double independent_matches = 20;
  double prior_floor_translation = 0.005;  // m, added in quadrature to the prior's sigma per frame
  double prior_floor_rotation = 0.005;     // rad, about z (yaw)
  double prior_floor_tilt = 1e-4;          // rad, about x and y: the IMU measures roll and pitch
  double gate_chi2 = 22.5;            // Mahalanobis^2 of the correction; 6 dof at 99.9 %
  double max_range = 4.0;             // m, frame nodes farther from base_link are not used
  // Label consistency (the labels of Th. 5.1's input): a safe-ground node whose normal leans more
  // than this from the prior's vertical, or a wall node whose normal is more than this from
  // horizontal, has a normal its own surface contradicts (a sparse chain's edges, not a facet)
  // and is not used. pi/2: no test.
  double label_normal_tolerance = 0.25;  // rad (14 deg)
  bool match_unknown = false;         // use unlabelled and unknown-label nodes (inconsistent normals)
  // Safe ground constrains z, roll and pitch only: the bumps of rough ground are too small and
  // their GNG nodes too lagged to fix x, y and yaw (which walls and obstacles do).
  bool ground_constrains_horizontal = false;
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
  bool corrected = false;  // false: too few matches or gated, the prior was kept
  bool gated = false;      // the correction failed the chi-square gate against the prior
  double chi2 = 0;         // Mahalanobis^2 of the correction
  int inserted = 0;        // new map nodes
  int merged = 0;          // map nodes refreshed
};

struct MatcherState {
  static constexpr int kMaxStableFrames = 16;
  std::vector<MapNode> map;                           // index = id
  std::vector<std::uint32_t> changed;                 // ids inserted or merged since take_changes()
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;  // spatial hash of map ids
  double cell = 0.25;
  struct Track {
    // The node in the prior's frame (map) and the base's position, the last stable_frames frames.
    std::array<Eigen::Vector3d, kMaxStableFrames> positions, bases;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    int stable = 0;          // consecutive frames with a stable normal
    std::uint64_t frame = 0;
  };
  std::unordered_map<std::uint32_t, Track> tracks;    // by GNG id
  std::uint64_t frames = 0;
  Eigen::Isometry3d last_pose = Eigen::Isometry3d::Identity();  // the previous frame's result
  std::vector<FrameNode> compensated;                 // this frame's nodes (copy; confident points here)
  std::vector<double> lags;                           // m, their GNG lag along the normal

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
