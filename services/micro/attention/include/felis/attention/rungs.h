// Rung and grasp affordance over the DD-GNG graph (Th. 3.1.3.2, 5.4.3; Eq. 3.7-3.8 = 5.34-5.35,
// 3.10-3.13 = 5.36-5.39; Alg. 14-15): candidate axes between pairs of strong (attended) nodes,
// accepted when the nodes along the axis are connected and the evaluation
// Theta = (c_i / (1 + c_o)) / ||n2 - n1|| passes lambda_Theta; tracked axes are corrected towards
// their inlier nodes every frame, gain age while they pass and lose it while they fail, and count
// as detected above lambda_g2. The grasp direction is against the inliers' mean normal
// (Eq. 3.14 simplified, see README.md); the safe grasp zone is the axis without its end margins.
//
// Pure core: RungParams, RungState (preallocated), rung_step() once per frame after
// affordance_step() (it uses the node normals).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "felis/attention/affordance.h"
#include "felis/attention/dd_gng.h"
#include "felis/attention/surfaces.h"

namespace felis::attention {

struct RungParams {
  float min_strength = 1.5f;      // nodes at least this strong (attended) are candidates ("vital")
  // 1/m: Theta threshold (Eq. 3.8 / 5.35; the thesis gives no value): a 0.45 m rung seen by the
  // quad ToF head at 1.5 m has c_i 25-55 and c_o 1-8, a wall strip between rungs falls below.
  float lambda_theta = 8.0f;
  float min_length = 0.15f;       // m, shortest axis
  float max_length = 0.6f;        // m, longest axis (rung length plus margin)
  float inlier_radius = 0.025f;   // m, nodes this close to the axis are inliers (c_i)
  float outlier_radius = 0.05f;   // m, nodes between the radii are outliers (c_o)
  float tightness = 0.06f;        // m, l_max: thickest tube the paw / gripper closes around
  float correction_gain = 0.5f;   // epsilon of Eq. 3.12-3.13 / 5.38-5.39
  float merge_distance = 0.05f;   // m, a new axis this close to a tracked one is the same rung
  float end_margin = 0.06f;       // m, unsafe zone at each end of the axis
  float max_tilt = 0.5236f;       // rad (30 deg), steepest axis against the horizontal (pi/2: any)
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  int min_inliers = 10;
  int candidates_per_frame = 30;  // random node pairs tried per frame (Alg. 14 lines 6-9)
  float age_initial = 2;          // lambda_g1
  float age_detected = 8;         // lambda_g2
  float age_max = 20;
  int max_rungs = 16;
  std::uint64_t seed = 7;

  void validate() const;  // throws std::invalid_argument "rungs.<field>: ..."
};

struct Rung {
  std::uint32_t id = 0;
  Eigen::Vector3f start = Eigen::Vector3f::Zero();  // m, h_1
  Eigen::Vector3f end = Eigen::Vector3f::Zero();    // m, h_2
  Eigen::Vector3f grasp_direction = Eigen::Vector3f::Zero();  // unit approach direction
  float diameter = 0;     // m, tube diameter of the inliers
  float evaluation = 0;   // Theta, 1/m
  int inliers = 0;        // c_i
  int outliers = 0;       // c_o
  float age = 0;
  bool detected = false;  // age > lambda_g2
  bool safe = false;      // long enough for a grasp zone between the end margins
  // The safe grasp zone: the axis without end_margin at each end (the unsafe zones); equal to
  // start / end when the rung is not safe.
  Eigen::Vector3f safe_start = Eigen::Vector3f::Zero();
  Eigen::Vector3f safe_end = Eigen::Vector3f::Zero();
  float length() const { return (end - start).norm(); }
};

struct RungState {
  RungState(const GngParams& gng, const RungParams& params);

  std::vector<Rung> rungs;
  std::vector<std::int32_t> strong;     // this frame's candidate nodes
  std::vector<std::int32_t> mark, stack, members;  // scratch, per GNG slot / of members
  std::uint32_t next_id = 1;
  std::uint64_t rng = 0;
};

struct RungStats {
  int candidates = 0;  // pairs evaluated
  int accepted = 0;    // new rungs
  int removed = 0;     // tracks whose age fell below 0
  int detected = 0;    // rungs with age > lambda_g2
};

// With `segmentation`, nodes on large surfaces (labelled wall or safe ground) are no candidates:
// a strip of wall seen between two rungs is a line of nodes too, but not a graspable bar.
RungStats rung_step(const RungParams& params, const GngState& gng, const AffordanceState& affordance,
                    RungState& state, const SegmentationState* segmentation = nullptr);

}  // namespace felis::attention
