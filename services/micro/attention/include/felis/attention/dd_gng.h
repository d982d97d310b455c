// Dynamic Density Growing Neural Gas (DD-GNG, Th. 3.1.1, 3.3.1; Alg. 1-3, 5-7; Eq. 3.6, 3.23,
// 3.24): a GNG-U over the fused ToF cloud whose nodes carry a strength delta from the attended
// spheres. Every other learning sample is drawn inside the attended sphere(s), and strong nodes
// discount their error and utility more slowly, so the attended area grows dense while floor and
// walls stay sparse. With no sphere it is plain GNG-U (the same code).
//
// Pure core: GngParams (validated, immutable), GngState (preallocated at construction, cloneable),
// gng_step() once per frame. No allocation per sample or per frame; the nearest-neighbour search
// uses a spatial hash of the nodes, updated when a node moves, instead of scanning all nodes.
//
// Readings of the thesis's pseudo-code (see README.md): the edge s1-s2 is created or refreshed
// every step; edges older than g_max are removed; the insertion partner f is the highest-error
// neighbour of u; nodes left without edges are removed; error and utility are discounted once
// every kappa samples (Alg. 2 lines 16-22), by beta/delta^2 and chi/delta^2 (Alg. 6); GNG-U
// removes l when E_u delta_u^2 > k delta_l^2 U_l.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "felis/ipc/frames.h"

namespace felis::attention {

// An attended sphere (Eq. 3.24: mu, r; Th. 3.3.2.1: C_a, R_a), in the cloud's frame.
struct AttentionSphere {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();  // mu = C_a, m
  float radius = 0;                                   // r = R_a, m, > 0
};

struct GngParams {
  int lambda = 300;          // learning samples per frame (Table 3.1 lambda)
  int kappa = 10;            // samples between utility removal / insertion (Table 3.1 kappa)
  float eta1 = 0.08f;        // winner learning rate (eta_1)
  float eta2 = 0.008f;       // learning rate of the winner's neighbours (eta_2)
  int g_max = 100;           // edges older than this are removed, samples
  float alpha = 0.5f;        // error reduction of u and f at insertion
  float beta = 0.005f;       // error discount every kappa samples, at strength 1
  float chi = 0.005f;        // utility discount every kappa samples, at strength 1
  float k = 1000;            // GNG-U: remove l when E_u > k delta_l U_l
  int max_nodes = 1000;      // node cap
  // Strength delta = 1 + strength_gain * sum over spheres of a logistic membership that is 1/2
  // on the sphere's surface (Eq. 3.6 / 3.23 re-centred on the surface, see README.md).
  float strength_gain = 3.0f;
  float strength_softness = 0.2f;  // width of the membership's edge, fraction of the radius
  float cell_size = 0.08f;   // m, edge of the spatial-hash cells (about the node spacing)
  int max_spheres = 4;       // attended spheres used per frame (further ones are ignored)
  // Region of interest, an axis-aligned box in the cloud's frame: points outside it are not
  // sampled (as dropouts), so the node budget covers what the legs can reach rather than the
  // sensor's whole 4 m range. Unbounded by default.
  Eigen::Vector3f roi_min = Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity());
  Eigen::Vector3f roi_max = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  std::uint64_t seed = 1;    // sampling and initial nodes

  // Throws std::invalid_argument naming the field, the rule and the value.
  void validate() const;
};

constexpr int kMaxDegree = 16;  // edges per node; a new edge on a full node replaces its oldest

struct GngNode {
  Eigen::Vector3f h = Eigen::Vector3f::Zero();  // reference vector h_i, m
  float error = 0;                              // E_i, m^2
  float utility = 0;                            // U_i, m^2
  float strength = 1;                           // delta_i >= 1
  float error_decay = 1;                        // 1 - beta/delta^2, this frame
  float utility_decay = 1;                      // 1 - chi/delta^2, this frame
  std::uint32_t id = 0;                         // stable over the node's lifetime
  std::int32_t bucket = -1;                     // spatial-hash bucket
  std::int32_t bucket_next = -1;                // next node in the bucket's list
  std::int32_t degree = 0;
  bool alive = false;
  std::array<std::int32_t, kMaxDegree> neighbour{};   // slots of the connected nodes
  std::array<std::uint32_t, kMaxDegree> age{};        // g_ij of those edges, samples
};

// Everything that changes. Nodes live in fixed slots [0, max_nodes); a slot is free when !alive.
struct GngState {
  explicit GngState(const GngParams& params);  // validates params

  std::vector<GngNode> nodes;            // max_nodes slots
  std::vector<std::int32_t> free_slots;  // stack of free slots
  std::vector<std::int32_t> buckets;     // head node per bucket, -1: empty
  std::uint32_t bucket_mask = 0;
  int node_count = 0;
  int edge_count = 0;
  std::uint32_t next_id = 1;
  std::uint64_t t = 0;                    // learning samples since the start
  std::uint64_t rng = 0;                  // PCG32 state
  std::vector<std::uint32_t> valid;       // this frame: indices of finite points
  std::vector<std::uint32_t> attended;    // this frame: finite points inside a sphere
  std::vector<AttentionSphere> spheres;   // this frame's spheres (at most max_spheres)
  float cell_size = 0;

  void reset();  // back to the empty graph, same seed
};

struct GngStepStats {
  int samples = 0;            // learning samples this frame
  int attended_samples = 0;   // of which drawn inside the spheres
  int inserted = 0;           // nodes inserted
  int removed_utility = 0;    // nodes removed by the GNG-U criterion
  int removed_isolated = 0;   // nodes removed because they lost their last edge
  int edges_removed = 0;      // edges removed by age or replaced on a full node
  int search_fallbacks = 0;   // nearest-neighbour searches that scanned all nodes
  int nodes = 0;              // after the frame
  int edges = 0;
};

// One frame (Alg. 5/7): lambda learning samples from `cloud` (NaN points are dropouts and are
// skipped; at most PointCloudFrame::kMaxPoints points are read), every other one inside
// `attention` when given. A cloud with fewer than two finite points leaves the state unchanged.
GngStepStats gng_step(const GngParams& params, GngState& state, std::span<const ipc::PointXyz> cloud,
                      std::span<const AttentionSphere> attention);
GngStepStats gng_step(const GngParams& params, GngState& state, const ipc::PointCloudFrame& frame,
                      std::span<const AttentionSphere> attention);

// Strength delta of a point (Eq. 3.6 / 3.23, see GngParams).
float node_strength(const GngParams& params, const Eigen::Vector3f& h,
                    std::span<const AttentionSphere> spheres);

// The nearest and second-nearest node slots to v (s1, s2 of Alg. 2), as gng_step finds them.
std::pair<int, int> nearest_nodes(const GngState& state, const Eigen::Vector3f& v);

// Whether slots a and b are connected.
bool connected(const GngState& state, int a, int b);

}  // namespace felis::attention
