#include "felis/attention/dd_gng.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace felis::attention {
namespace {

template <class T>
void require(bool ok, const char* field, const char* rule, T value) {
  if (ok) return;
  std::ostringstream s;
  s << "gng." << field << ": " << rule << " (got " << value << ")";
  throw std::invalid_argument(s.str());
}

// PCG32 (O'Neill): small, fast, reproducible across standard libraries.
std::uint32_t next_u32(std::uint64_t& s) {
  const std::uint64_t old = s;
  s = old * 6364136223846793005ULL + 1442695040888963407ULL;
  const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
  const auto rot = static_cast<std::uint32_t>(old >> 59u);
  return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

// Uniform in [0, n) by multiply-shift (Lemire; the bias is below 2^-32 * n).
std::uint32_t below(std::uint64_t& s, std::uint32_t n) {
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(next_u32(s)) * n) >> 32);
}

// All three finite, without branches: x - x is 0 for a finite x and NaN for an infinite or NaN one.
bool finite(const ipc::PointXyz& p) { return (p.x - p.x) + (p.y - p.y) + (p.z - p.z) == 0.0f; }

struct Cell {
  std::int32_t x, y, z;
};

Cell cell_of(const GngState& st, const Eigen::Vector3f& p) {
  const float inv = 1.0f / st.cell_size;
  return {static_cast<std::int32_t>(std::floor(p.x() * inv)), static_cast<std::int32_t>(std::floor(p.y() * inv)),
          static_cast<std::int32_t>(std::floor(p.z() * inv))};
}

std::int32_t bucket_of(const GngState& st, Cell c) {
  const std::uint32_t hsh = (static_cast<std::uint32_t>(c.x) * 73856093u) ^ (static_cast<std::uint32_t>(c.y) * 19349663u) ^
                            (static_cast<std::uint32_t>(c.z) * 83492791u);
  return static_cast<std::int32_t>(hsh & st.bucket_mask);
}

void bucket_link(GngState& st, int slot, std::int32_t b) {
  GngNode& n = st.nodes[slot];
  n.bucket = b;
  n.bucket_next = st.buckets[b];
  st.buckets[b] = slot;
}

void bucket_unlink(GngState& st, int slot) {
  GngNode& n = st.nodes[slot];
  std::int32_t* link = &st.buckets[n.bucket];
  while (*link != slot) {
    assert(*link >= 0);
    link = &st.nodes[*link].bucket_next;
  }
  *link = n.bucket_next;
  n.bucket = -1;
  n.bucket_next = -1;
}

void move_to(GngState& st, int slot, const Eigen::Vector3f& h) {
  GngNode& n = st.nodes[slot];
  n.h = h;
  const std::int32_t b = bucket_of(st, cell_of(st, h));
  if (b != n.bucket) {
    bucket_unlink(st, slot);
    bucket_link(st, slot, b);
  }
}

void set_decays(const GngParams& p, GngNode& n) {
  const float inv_d2 = 1.0f / (n.strength * n.strength);
  n.error_decay = 1.0f - p.beta * inv_d2;
  n.utility_decay = 1.0f - p.chi * inv_d2;
}

int add_node(const GngParams& p, GngState& st, const Eigen::Vector3f& h) {
  assert(!st.free_slots.empty());
  const int slot = st.free_slots.back();
  st.free_slots.pop_back();
  GngNode& n = st.nodes[slot];
  n = GngNode{};
  n.h = h;
  n.id = st.next_id++;
  n.alive = true;
  n.strength = node_strength(p, h, st.spheres);
  set_decays(p, n);
  bucket_link(st, slot, bucket_of(st, cell_of(st, h)));
  ++st.node_count;
  return slot;
}

int edge_index(const GngNode& n, int other) {
  for (int i = 0; i < n.degree; ++i) {
    if (n.neighbour[i] == other) return i;
  }
  return -1;
}

// Removes the edge a-b (both directions); returns false if there was none.
bool unlink(GngState& st, int a, int b) {
  GngNode& na = st.nodes[a];
  GngNode& nb = st.nodes[b];
  const int ia = edge_index(na, b);
  if (ia < 0) return false;
  const int ib = edge_index(nb, a);
  assert(ib >= 0);
  na.neighbour[ia] = na.neighbour[na.degree - 1];
  na.age[ia] = na.age[na.degree - 1];
  --na.degree;
  nb.neighbour[ib] = nb.neighbour[nb.degree - 1];
  nb.age[ib] = nb.age[nb.degree - 1];
  --nb.degree;
  --st.edge_count;
  return true;
}

void remove_node(GngState& st, int slot) {
  GngNode& n = st.nodes[slot];
  while (n.degree > 0) unlink(st, slot, n.neighbour[n.degree - 1]);
  bucket_unlink(st, slot);
  n.alive = false;
  st.free_slots.push_back(slot);
  --st.node_count;
}

void remove_if_isolated(GngState& st, int slot, GngStepStats& stats) {
  if (st.nodes[slot].alive && st.nodes[slot].degree == 0 && st.node_count > 2) {
    remove_node(st, slot);
    ++stats.removed_isolated;
  }
}

// Makes room on a full node by dropping its oldest edge; `keep` is never dropped.
void make_room(GngState& st, int slot, int keep, GngStepStats& stats) {
  GngNode& n = st.nodes[slot];
  if (n.degree < kMaxDegree) return;
  int oldest = -1;
  for (int i = 0; i < n.degree; ++i) {
    if (n.neighbour[i] != keep && (oldest < 0 || n.age[i] > n.age[oldest])) oldest = i;
  }
  const int other = n.neighbour[oldest];
  unlink(st, slot, other);
  ++stats.edges_removed;
  remove_if_isolated(st, other, stats);
}

// Creates the edge a-b or refreshes its age to 0 (Alg. 2 lines 5-7, read as standard GNG).
void connect(GngState& st, int a, int b, GngStepStats& stats) {
  GngNode& na = st.nodes[a];
  const int ia = edge_index(na, b);
  if (ia >= 0) {
    na.age[ia] = 0;
    GngNode& nb = st.nodes[b];
    nb.age[edge_index(nb, a)] = 0;
    return;
  }
  make_room(st, a, b, stats);
  make_room(st, b, a, stats);
  GngNode& a2 = st.nodes[a];
  GngNode& b2 = st.nodes[b];
  a2.neighbour[a2.degree] = b;
  a2.age[a2.degree] = 0;
  ++a2.degree;
  b2.neighbour[b2.degree] = a;
  b2.age[b2.degree] = 0;
  ++b2.degree;
  ++st.edge_count;
}

struct Nearest {
  int s1 = -1, s2 = -1;
  float d1 = std::numeric_limits<float>::infinity();  // squared distances
  float d2 = std::numeric_limits<float>::infinity();
};

void consider(const GngState& st, const Eigen::Vector3f& v, int slot, Nearest& r) {
  if (slot == r.s1 || slot == r.s2) return;  // colliding cells may list a bucket twice
  const float d = (st.nodes[slot].h - v).squaredNorm();
  if (d < r.d1) {
    r.s2 = r.s1;
    r.d2 = r.d1;
    r.s1 = slot;
    r.d1 = d;
  } else if (d < r.d2) {
    r.s2 = slot;
    r.d2 = d;
  }
}

void scan_bucket(const GngState& st, const Eigen::Vector3f& v, std::int32_t b, Nearest& r) {
  for (std::int32_t s = st.buckets[b]; s >= 0; s = st.nodes[s].bucket_next) consider(st, v, s, r);
}

// s1, s2 of Alg. 2 lines 3-4. Visits cube shells of cells around v until the second-nearest is
// provably inside the visited region; after kMaxShell shells it scans all nodes instead.
Nearest nearest_two(const GngState& st, const Eigen::Vector3f& v, GngStepStats& stats) {
  constexpr int kMaxShell = 3;
  Nearest r;
  const Cell c = cell_of(st, v);
  const float cs = st.cell_size;
  // Distance from v to the faces of its own cell: the visited shells cover at least this much more.
  const Eigen::Vector3f lo(static_cast<float>(c.x) * cs, static_cast<float>(c.y) * cs, static_cast<float>(c.z) * cs);
  const Eigen::Vector3f in_lo = v - lo;
  const Eigen::Vector3f in_hi = Eigen::Vector3f::Constant(cs) - in_lo;
  const float margin = std::max(0.0f, std::min(in_lo.minCoeff(), in_hi.minCoeff()));
  for (int shell = 0; shell <= kMaxShell; ++shell) {
    for (int dx = -shell; dx <= shell; ++dx) {
      for (int dy = -shell; dy <= shell; ++dy) {
        const bool face_xy = std::abs(dx) == shell || std::abs(dy) == shell;
        for (int dz = -shell; dz <= shell; dz += (face_xy ? 1 : std::max(1, 2 * shell))) {
          scan_bucket(st, v, bucket_of(st, {c.x + dx, c.y + dy, c.z + dz}), r);
        }
      }
    }
    const float covered = static_cast<float>(shell) * cs + margin;
    if (r.s2 >= 0 && r.d2 <= covered * covered) return r;
  }
  ++stats.search_fallbacks;
  r = Nearest{};
  for (int s = 0; s < static_cast<int>(st.nodes.size()); ++s) {
    if (st.nodes[s].alive) consider(st, v, s, r);
  }
  return r;
}

void learn(const GngParams& p, GngState& st, const Eigen::Vector3f& v, GngStepStats& stats) {
  const Nearest nn = nearest_two(st, v, stats);
  const int s1 = nn.s1, s2 = nn.s2;
  assert(s1 >= 0 && s2 >= 0);
  GngNode& w = st.nodes[s1];
  for (int i = 0; i < w.degree; ++i) {
    ++w.age[i];
    GngNode& o = st.nodes[w.neighbour[i]];
    ++o.age[edge_index(o, s1)];
  }
  connect(st, s1, s2, stats);
  GngNode& win = st.nodes[s1];
  win.error += nn.d1;
  win.utility += nn.d2 - nn.d1;
  move_to(st, s1, win.h + p.eta1 * (v - win.h));
  for (int i = 0; i < win.degree; ++i) {
    const int j = win.neighbour[i];
    move_to(st, j, st.nodes[j].h + p.eta2 * (v - st.nodes[j].h));
  }
  // Edges older than g_max go (Alg. 2 line 14 with the comparison the right way round).
  for (int i = st.nodes[s1].degree - 1; i >= 0; --i) {
    GngNode& n = st.nodes[s1];
    if (i >= n.degree || n.age[i] <= static_cast<std::uint32_t>(p.g_max)) continue;
    const int j = n.neighbour[i];
    unlink(st, s1, j);
    ++stats.edges_removed;
    remove_if_isolated(st, j, stats);
  }
}

// Every kappa samples (Alg. 2 lines 16-30, Alg. 6): discount, GNG-U removal, insertion.
void grow(const GngParams& p, GngState& st, GngStepStats& stats) {
  int u = -1, l = -1;
  float e_max = -1, u_min = std::numeric_limits<float>::infinity();
  for (int s = 0; s < static_cast<int>(st.nodes.size()); ++s) {
    GngNode& n = st.nodes[s];
    if (!n.alive) continue;
    n.error *= n.error_decay;
    n.utility *= n.utility_decay;
    if (n.error > e_max) {
      e_max = n.error;
      u = s;
    }
    if (n.utility < u_min) {
      u_min = n.utility;
      l = s;
    }
  }
  if (u < 0) return;
  // GNG-U: the least useful node l goes when the largest error dwarfs its utility. Strengths
  // weigh both sides as in Alg. 6 (thesis: E_u / U_l > k delta): a strong u lowers the bar (new
  // nodes go to the attended area), a strong l raises it (attended nodes are kept longer).
  const float du2 = st.nodes[u].strength * st.nodes[u].strength;
  const float dl2 = st.nodes[l].strength * st.nodes[l].strength;
  if (st.node_count > 2 && l != u && st.nodes[u].error * du2 > p.k * dl2 * st.nodes[l].utility) {
    const GngNode& gone = st.nodes[l];
    std::array<std::int32_t, kMaxDegree> nbrs = gone.neighbour;
    const int deg = gone.degree;
    remove_node(st, l);
    ++stats.removed_utility;
    for (int i = 0; i < deg; ++i) remove_if_isolated(st, nbrs[i], stats);
  }
  if (st.node_count >= p.max_nodes || !st.nodes[u].alive) return;
  GngNode& nu = st.nodes[u];
  int f = -1;
  for (int i = 0; i < nu.degree; ++i) {
    const int j = nu.neighbour[i];
    if (f < 0 || st.nodes[j].error > st.nodes[f].error) f = j;
  }
  if (f < 0) return;
  const int r = add_node(p, st, 0.5f * (st.nodes[u].h + st.nodes[f].h));
  GngNode& a = st.nodes[u];
  GngNode& b = st.nodes[f];
  unlink(st, u, f);
  connect(st, u, r, stats);
  connect(st, r, f, stats);
  a.error -= p.alpha * a.error;
  b.error -= p.alpha * b.error;
  GngNode& nr = st.nodes[r];
  nr.error = 0.5f * (a.error + b.error);
  nr.utility = 0.5f * (a.utility + b.utility);
  ++stats.inserted;
}

}  // namespace

void GngParams::validate() const {
  require(lambda >= 1, "lambda", "must be >= 1", lambda);
  require(kappa >= 1, "kappa", "must be >= 1", kappa);
  require(eta1 > 0 && eta1 <= 1, "eta1", "must be in (0, 1]", eta1);
  require(eta2 >= 0 && eta2 <= eta1, "eta2", "must be in [0, eta1]", eta2);
  require(g_max >= 1, "g_max", "must be >= 1", g_max);
  require(alpha >= 0 && alpha < 1, "alpha", "must be in [0, 1)", alpha);
  require(beta >= 0 && beta < 1, "beta", "must be in [0, 1)", beta);
  require(chi >= 0 && chi < 1, "chi", "must be in [0, 1)", chi);
  require(k > 0 && std::isfinite(k), "k", "must be finite and > 0", k);
  require(max_nodes >= 3, "max_nodes", "must be >= 3", max_nodes);
  require(strength_gain >= 0 && std::isfinite(strength_gain), "strength_gain", "must be finite and >= 0", strength_gain);
  require(strength_softness > 0 && std::isfinite(strength_softness), "strength_softness", "must be finite and > 0",
          strength_softness);
  require(cell_size > 0 && std::isfinite(cell_size), "cell_size", "must be finite and > 0 m", cell_size);
  require(max_spheres >= 0, "max_spheres", "must be >= 0", max_spheres);
  for (int a = 0; a < 3; ++a)
    require(!std::isnan(roi_min[a]) && !std::isnan(roi_max[a]) && roi_min[a] < roi_max[a], "roi",
            "min must be below max on every axis", roi_max[a] - roi_min[a]);
}

GngState::GngState(const GngParams& params) {
  params.validate();
  nodes.resize(static_cast<std::size_t>(params.max_nodes));
  free_slots.reserve(nodes.size());
  std::uint32_t nb = 1;
  while (nb < 4u * static_cast<std::uint32_t>(params.max_nodes)) nb <<= 1;
  buckets.assign(nb, -1);
  bucket_mask = nb - 1;
  valid.reserve(ipc::PointCloudFrame::kMaxPoints);
  attended.reserve(ipc::PointCloudFrame::kMaxPoints);
  spheres.reserve(static_cast<std::size_t>(params.max_spheres));
  cell_size = params.cell_size;
  rng = params.seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL;
  reset();
}

void GngState::reset() {
  for (auto& n : nodes) n = GngNode{};
  free_slots.clear();
  for (int s = static_cast<int>(nodes.size()) - 1; s >= 0; --s) free_slots.push_back(s);
  std::fill(buckets.begin(), buckets.end(), -1);
  node_count = 0;
  edge_count = 0;
  next_id = 1;
  t = 0;
  valid.clear();
  attended.clear();
  spheres.clear();
}

float node_strength(const GngParams& params, const Eigen::Vector3f& h, std::span<const AttentionSphere> spheres) {
  float m = 0;
  for (const auto& s : spheres) {
    const float x = ((h - s.center).norm() - s.radius) / (params.strength_softness * s.radius);
    m += 1.0f / (1.0f + std::exp(std::min(x, 60.0f)));
  }
  return 1.0f + params.strength_gain * m;
}

std::pair<int, int> nearest_nodes(const GngState& state, const Eigen::Vector3f& v) {
  GngStepStats unused;
  const Nearest r = nearest_two(state, v, unused);
  return {r.s1, r.s2};
}

bool connected(const GngState& state, int a, int b) { return edge_index(state.nodes[a], b) >= 0; }

GngStepStats gng_step(const GngParams& p, GngState& st, std::span<const ipc::PointXyz> cloud,
                      std::span<const AttentionSphere> attention) {
  assert(st.nodes.size() == static_cast<std::size_t>(p.max_nodes));
  GngStepStats stats;
  st.spheres.clear();
  for (const auto& s : attention) {
    if (static_cast<int>(st.spheres.size()) >= p.max_spheres) break;
    if (s.radius > 0 && std::isfinite(s.radius) && s.center.allFinite()) st.spheres.push_back(s);
  }
  // The finite points in the region of interest, then those of them inside a sphere (the set Q of
  // Alg. 5). The frame has 153k points and only lambda are drawn, so the first pass appends
  // without a branch: each index is stored, and kept by advancing the count.
  const auto n_points = static_cast<std::uint32_t>(std::min<std::size_t>(cloud.size(), st.valid.capacity()));
  st.valid.resize(n_points);
  std::uint32_t* const valid = st.valid.data();
  std::uint32_t n_valid = 0;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if ((p.roi_min.array() > -kInf).any() || (p.roi_max.array() < kInf).any()) {
    for (std::uint32_t i = 0; i < n_points; ++i) {
      const auto& q = cloud[i];
      valid[n_valid] = i;
      n_valid += static_cast<std::uint32_t>(finite(q) && q.x >= p.roi_min.x() && q.x <= p.roi_max.x() &&
                                            q.y >= p.roi_min.y() && q.y <= p.roi_max.y() && q.z >= p.roi_min.z() &&
                                            q.z <= p.roi_max.z());
    }
  } else {
    for (std::uint32_t i = 0; i < n_points; ++i) {
      valid[n_valid] = i;
      n_valid += static_cast<std::uint32_t>(finite(cloud[i]));
    }
  }
  st.valid.resize(n_valid);
  st.attended.clear();
  if (!st.spheres.empty()) {
    for (const std::uint32_t i : st.valid) {
      const auto& q = cloud[i];
      for (const auto& s : st.spheres) {
        const float dx = q.x - s.center.x(), dy = q.y - s.center.y(), dz = q.z - s.center.z();
        if (dx * dx + dy * dy + dz * dz <= s.radius * s.radius) {
          st.attended.push_back(i);
          break;
        }
      }
    }
  }
  if (st.valid.size() < 2) {
    stats.nodes = st.node_count;
    stats.edges = st.edge_count;
    return stats;
  }
  const auto point = [&](std::uint32_t i) { return Eigen::Vector3f(cloud[i].x, cloud[i].y, cloud[i].z); };
  if (st.node_count < 2) {
    // Alg. 1 line 1: two initial nodes, here at two random points of the first usable frame.
    while (st.node_count > 0) {
      int s = 0;
      while (!st.nodes[s].alive) ++s;
      remove_node(st, s);
    }
    const auto n = static_cast<std::uint32_t>(st.valid.size());
    const std::uint32_t a = below(st.rng, n);
    std::uint32_t b = below(st.rng, n - 1);
    if (b >= a) ++b;
    add_node(p, st, point(st.valid[a]));
    add_node(p, st, point(st.valid[b]));
  }
  // Strengths from this frame's spheres (Alg. 3 / Eq. 3.23), and the discount factors (Alg. 6).
  for (auto& n : st.nodes) {
    if (!n.alive) continue;
    n.strength = node_strength(p, n.h, st.spheres);
    set_decays(p, n);
  }
  const bool attend = !st.attended.empty();
  for (int i = 0; i < p.lambda; ++i) {
    // Alg. 5/7: every other sample from Q when something is attended, else from all of P.
    const bool from_q = attend && (st.t % 2 == 0);
    const auto& pool = from_q ? st.attended : st.valid;
    const std::uint32_t idx = pool[below(st.rng, static_cast<std::uint32_t>(pool.size()))];
    learn(p, st, point(idx), stats);
    ++stats.samples;
    if (from_q) ++stats.attended_samples;
    ++st.t;
    if (st.t % static_cast<std::uint64_t>(p.kappa) == 0) grow(p, st, stats);
  }
  stats.nodes = st.node_count;
  stats.edges = st.edge_count;
  return stats;
}

GngStepStats gng_step(const GngParams& params, GngState& state, const ipc::PointCloudFrame& frame,
                      std::span<const AttentionSphere> attention) {
  const std::size_t n = std::min<std::size_t>(frame.point_count(), ipc::PointCloudFrame::kMaxPoints);
  return gng_step(params, state, std::span<const ipc::PointXyz>(frame.points, n), attention);
}

}  // namespace felis::attention
