// Affordance detection and the attention loop (Th. 3.3.1, 3.3.2; Eq. 3.25, 3.26): node normals
// from the node's edges (Eq. 3.25); nodes in the robot's pathway whose normal is further than
// Theta from the vertical are non-homogeneous; each compact group of them gives an attention
// sphere C_a, R_a with density alpha = R_a / N^(non-H) (Eq. 3.26) that goes back into the DD-GNG
// sampling of the next frame (closed loop); obstacles in the pathway are tracked with the time
// they were first seen; the superior-colliculus neck law of Th. 3.3.1 turns the attention's
// position in the view into a neck joint target.
//
// Pure core: AffordanceParams, AffordanceState (preallocated), affordance_step() once per frame
// after segment().
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "felis/attention/dd_gng.h"
#include "felis/attention/surfaces.h"

namespace felis::attention {

// The neck law of Th. 3.3.1 (see README.md for the reading):
//   d theta/dt = rate * tanh((theta_off - theta) + (M_off - M_y)^3) * 0.5^(theta^2)
// with M_y the attention centre's vertical position in the view, in half fields of view, positive
// downwards (image rows), and theta the neck pitch, positive nose up (felis_cat.yaml neck_pitch).
struct NeckParams {
  float theta_off = 0;          // rad, default neck angle
  float m_off = 0;              // centre of the view, half fields of view
  float rate = 1.0f;            // rad/s at saturation
  float lower = -0.8f;          // rad, joint limits (felis_cat.yaml neck_pitch)
  float upper = 0.6f;
  Eigen::Vector3f pivot = Eigen::Vector3f(0.3f, 0.0f, 0.08f);  // m, neck axis in the cloud frame
  float view_pitch = 0.349f;    // rad, sensor axis below the head's x axis at theta = 0
  float half_fov = 0.3927f;     // rad, half the vertical field of view
};

struct AffordanceParams {
  float theta_non_h = 0.4363f;     // rad (25 deg), Theta: normals steeper than this are non-homogeneous
  float alpha_threshold = 0.1f;    // m per node: a group is attended while alpha < this (Eq. 3.26)
  int min_non_h_nodes = 2;         // smallest group worth attention
  float attention_margin = 0.08f;  // m added to R_a so the sphere covers the object's rim
  float min_radius = 0.12f;        // m
  float max_radius = 0.8f;         // m
  float min_pair_sine = 0.2f;      // neighbour pairs closer to collinear are left out of Eq. 3.25
  float track_gate = 0.2f;         // m, a detection this close to a track continues it
  // m: obstacle boxes closer than this (in x, y) are one obstacle; a low cuboid seen through a
  // sparse graph segments into pieces, and no paw fits between them anyway.
  float merge_gap = 0.06f;
  std::int64_t track_timeout_ns = 500'000'000;  // a track unseen this long is dropped
  int max_spheres = 4;
  int max_obstacles = 16;
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  // m, normals face it
  Pathway pathway;
  NeckParams neck;

  void validate() const;  // throws std::invalid_argument "affordance.<field>: ..."
};

struct Attention {
  AttentionSphere sphere;  // C_a, R_a (+ margin)
  float alpha = 0;         // R_a / N^(non-H), m per node (Eq. 3.26)
  int non_h_nodes = 0;     // N^(non-H) of the group
};

struct TrackedObstacle {
  std::uint32_t id = 0;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // m, box centre
  Eigen::Vector3f size = Eigen::Vector3f::Zero();      // m, along x, y, z
  float height = 0;                                     // m, top above the ground
  std::int64_t first_seen_ns = 0;
  std::int64_t last_seen_ns = 0;
  bool seen = false;  // in this frame
};

struct AffordanceState {
  AffordanceState(const GngParams& gng, const AffordanceParams& params);

  std::vector<Eigen::Vector3f> node_normal;  // per GNG slot, unit, zero when undefined (Eq. 3.25)
  std::vector<std::uint8_t> non_h;           // per GNG slot: non-homogeneous and in the pathway
  std::vector<std::int32_t> group;           // per GNG slot, scratch
  std::vector<std::int32_t> stack, members;  // scratch
  std::vector<Attention> attention;          // this frame's attended spheres (fed back)
  std::vector<TrackedObstacle> obstacles;    // tracks, nearest first
  std::vector<DetectedObject> merged;        // scratch: this frame's obstacles after merge_gap
  std::uint32_t next_track_id = 1;
  float neck_target = 0;                     // rad
  float neck_rate = 0;                       // rad/s
};

struct AffordanceInput {
  std::int64_t stamp_ns = 0;  // of the cloud
  float neck_angle = 0;       // rad, measured
  float dt = 0.0f;            // s since the previous frame (neck target = angle + rate dt)
};

struct AffordanceStats {
  int non_h_nodes = 0;  // N^(non-H) over the pathway
  int groups = 0;       // non-homogeneous groups found
  int attended = 0;     // groups fed back as spheres
  int obstacles = 0;    // tracks seen this frame
};

AffordanceStats affordance_step(const AffordanceParams& params, const GngState& gng, const SegmentationState& seg,
                                AffordanceState& state, const AffordanceInput& input);

// The spheres of state.attention, for gng_step(); `out` must hold params.max_spheres.
int attention_spheres(const AffordanceState& state, std::span<AttentionSphere> out);

// The neck law alone (Th. 3.3.1): d theta/dt for the attention at `target` (cloud frame), or the
// return towards theta_off when `target` is null.
float neck_rate(const NeckParams& neck, float theta, const Eigen::Vector3f* target);

}  // namespace felis::attention
