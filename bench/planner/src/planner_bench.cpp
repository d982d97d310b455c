// The planner benchmark (planner_bench.h): builds the maps, answers every query with every
// planner and prints JSON lines.
#include "felis/bench/planner_bench.h"

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <span>
#include <sstream>

#include "felis/attention/dd_gng.h"
#include "felis/bench/ompl_planners.h"
#include "felis/cognitive_map/cognitive_map.h"
#include "felis/planner/graph_search.h"
#include "felis/planner/neural_planner.h"
#include "felis/planner/planning_graph.h"
#include "felis/sim/worlds.h"

#ifndef FELIS_BUILD_TYPE
#define FELIS_BUILD_TYPE "unknown"
#endif

namespace felis::bench {
namespace {

using Clock = std::chrono::steady_clock;
using cognitive_map::CognitiveMap;
using cognitive_map::Label;
using cognitive_map::MapNode;
using planner::PlanResult;
using planner::Status;

const std::vector<std::string> kMaps = {"thesis_grid", "thesis_gng165", "main_job", "random_1k", "random_10k", "random_100k"};
const std::vector<std::string> kPlanners = {"neural", "dijkstra", "astar", "rrtstar", "prmstar", "bitstar"};
constexpr double kObstacleHalfSize = 0.15;  // m, the reported obstacle of the replanning test
constexpr std::uint32_t kObstacleId = 4242;
constexpr double kWithin = 0.05;            // "within 5 % of the optimum"

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}
std::string str(std::string_view s) { return "\"" + std::string(s) + "\""; }
std::string boolean(bool b) { return b ? "true" : "false"; }
double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}
std::string p50_p99(const std::vector<double>& v) {
  return "{\"p50\":" + num(quantile(v, 0.5)) + ",\"p99\":" + num(quantile(v, 0.99)) + ",\"min\":" + num(quantile(v, 0)) +
         ",\"max\":" + num(quantile(v, 1)) + "}";
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "";
}

struct Query {
  std::string name;
  Eigen::Vector2d start, goal;
};

struct BenchMap {
  std::string name;
  std::string description;
  CognitiveMap map;
  planner::PlanningGraph graph;
  std::vector<Query> queries;
  double build_ms = 0, graph_ms = 0;
  std::string extra;  // map-specific JSON fields, each with a leading comma
};

struct AxisBox {
  Eigen::Vector2d center, half;
  double height;
  bool contains(double x, double y) const {
    return std::abs(x - center.x()) <= half.x() && std::abs(y - center.y()) <= half.y();
  }
};

double raised(const std::vector<AxisBox>& boxes, double x, double y) {
  double dz = 0;
  for (const auto& b : boxes)
    if (b.contains(x, y)) dz = std::max(dz, b.height);
  return dz;
}

// The start/target pairs of Th. 4.2.4.1 in grid units.
std::vector<Query> thesis_queries(double unit) {
  return {{"S1T1", unit * Eigen::Vector2d(0.5, 11), unit * Eigen::Vector2d(11, 1)},
          {"S2T2", unit * Eigen::Vector2d(0.2, 7), unit * Eigen::Vector2d(6.5, 11.5)},
          {"S3T3", unit * Eigen::Vector2d(11.2, 9), unit * Eigen::Vector2d(7, 1)}};
}

std::size_t blocked_faces(const CognitiveMap& map, std::size_t* total) {
  const auto faces = map.faces();
  *total = faces.size();
  return static_cast<std::size_t>(std::count_if(faces.begin(), faces.end(), [](const auto& f) { return !f.traversable; }));
}

void finish_map(BenchMap& m) {
  const auto t = Clock::now();
  m.graph = planner::build_planning_graph(m.map);
  m.graph_ms = ms(Clock::now() - t);
}

// Th. Fig. 4.11c: the 20 x 20 grid over the 12 x 12-unit field (6 m), spacing 6/19 m.
BenchMap thesis_grid() {
  BenchMap m{"thesis_grid", "20 x 20 grid of planning_height_field (Th. Fig. 4.11c), 6 m field", CognitiveMap{}, {}, {}, 0, 0, ""};
  const sim::PlanningTerrainParams p;
  const auto t = Clock::now();
  const sim::HeightField hf = sim::planning_height_field(p);
  const double side = 12 * p.unit;
  m.map = cognitive_map::grid_map(20, 20, 0.0, 0.0, side / 19, [&](double x, double y) { return hf.height(x, y); });
  m.build_ms = ms(Clock::now() - t);
  m.queries = thesis_queries(p.unit);
  finish_map(m);
  return m;
}

// Th. 4.2.4.2: a topological map of the same terrain learned by GNG (DD-GNG with no attended
// sphere is plain GNG-U), capped at the thesis's 165 nodes, from points sampled on the surface.
BenchMap thesis_gng165(std::uint64_t seed) {
  BenchMap m{"thesis_gng165", "165-node GNG-U map (DD-GNG, attention off) of planning_height_field", CognitiveMap{}, {}, {}, 0, 0, ""};
  const sim::PlanningTerrainParams p;
  const auto t = Clock::now();
  const sim::HeightField hf = sim::planning_height_field(p);
  const double side = 12 * p.unit;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, side);
  std::vector<ipc::PointXyz> cloud(20000);
  for (auto& q : cloud) {
    const double x = u(rng), y = u(rng);
    q = {static_cast<float>(x), static_cast<float>(y), static_cast<float>(hf.height(x, y))};
  }
  attention::GngParams gp;
  gp.max_nodes = 165;
  gp.cell_size = 0.5f;  // about the node spacing of 165 nodes over 36 m^2
  gp.seed = seed;
  attention::GngState state(gp);
  constexpr int kFrames = 1000;  // 300k samples: the node count saturates after a few thousand
  for (int f = 0; f < kFrames; ++f)
    attention::gng_step(gp, state, std::span<const ipc::PointXyz>(cloud), std::span<const attention::AttentionSphere>{});
  for (const auto& n : state.nodes) {
    if (!n.alive) continue;
    m.map.upsert(MapNode{n.id, n.h.cast<double>(), Eigen::Vector3d::UnitZ(), Label::kSafeGround});
  }
  m.build_ms = ms(Clock::now() - t);
  m.queries = thesis_queries(p.unit);
  m.extra = ",\"gng_nodes\":" + std::to_string(state.node_count) + ",\"gng_edges\":" + std::to_string(state.edge_count) +
            ",\"gng_samples\":" + std::to_string(state.t);
  finish_map(m);
  return m;
}

// The main job's ground (simulation/scenarios/default.yaml): rough terrain and the two barriers,
// the barriers as raised height samples of a 0.2 m grid.
BenchMap main_job() {
  BenchMap m{"main_job", "default.yaml terrain (rough 3 cm, seed 42) + barriers, 0.2 m grid over x -2..10, y -4..4",
             CognitiveMap{}, {}, {}, 0, 0, ""};
  const auto t = Clock::now();
  sim::RoughTerrainParams rp;
  rp.seed = 42;
  rp.amplitude = 0.03;
  rp.size = 16;
  rp.center_x = 5;
  rp.wavelength = 1.2;
  rp.flat_radius = 0.6;
  const sim::HeightField hf = sim::rough_height_field(rp);
  const std::vector<AxisBox> boxes = {{{4.0, 0.2}, {0.125, 1.5}, 0.6}, {{3.0, 1.6}, {1.0, 0.125}, 0.6}};
  m.map = cognitive_map::grid_map(61, 41, -2.0, -4.0, 0.2,
                                  [&](double x, double y) { return hf.height(x, y) + raised(boxes, x, y); });
  m.build_ms = ms(Clock::now() - t);
  m.queries = {{"start_goal", {0, 0}, {7, 0}}};
  finish_map(m);
  return m;
}

// Uniform random nodes over a square sized for a mean spacing of 0.25 m, heights from seeded
// rough terrain (amplitude chosen for a few per cent of blocked faces) and boxes raised 0.3 m.
BenchMap random_map(std::size_t n, std::uint64_t seed) {
  const std::string name = "random_" + std::to_string(n / 1000) + "k";
  BenchMap m{name, std::to_string(n) + " uniform random nodes, rough terrain, raised boxes", CognitiveMap{}, {}, {}, 0, 0, ""};
  const auto t = Clock::now();
  const double side = 0.25 * std::sqrt(static_cast<double>(n));
  sim::RoughTerrainParams rp;
  rp.seed = seed;
  rp.amplitude = 0.15;
  rp.size = std::min(200.0, side + 1.0);
  rp.resolution = 0.1;
  rp.center_x = rp.center_y = side / 2;
  rp.wavelength = 2.0;
  rp.flat_radius = 0;
  const sim::HeightField hf = sim::rough_height_field(rp);
  std::mt19937_64 rng(seed * 1000003 + n);
  std::uniform_real_distribution<double> u(0.0, side), s(0.4, 1.5);
  std::vector<AxisBox> boxes(std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(side * side / 100))));
  for (auto& b : boxes) b = {{u(rng), u(rng)}, {s(rng) / 2, s(rng) / 2}, 0.3};
  for (std::size_t i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    m.map.upsert(MapNode{static_cast<std::uint32_t>(i), {x, y, hf.height(x, y) + raised(boxes, x, y)}, Eigen::Vector3d::UnitZ(),
                         Label::kSafeGround});
  }
  m.build_ms = ms(Clock::now() - t);
  finish_map(m);
  // Three pairs at least half the side apart that Dijkstra connects.
  planner::GraphSearchPlanner dijkstra(planner::GraphSearchPlanner::Kind::kDijkstra);
  dijkstra.setup({&m.map, &m.graph});
  std::uniform_int_distribution<std::size_t> pick(0, m.graph.size() - 1);
  for (int tries = 0; tries < 200 && m.queries.size() < 3; ++tries) {
    const Eigen::Vector2d a = m.graph.positions[pick(rng)].head<2>(), b = m.graph.positions[pick(rng)].head<2>();
    if ((a - b).norm() < side / 2) continue;
    planner::PlanRequest req;
    req.start = a;
    req.goal = b;
    req.snap_distance = 0.01;
    req.time_limit = std::chrono::seconds(60);
    if (dijkstra.solve(req).ok()) m.queries.push_back({"Q" + std::to_string(m.queries.size() + 1), a, b});
  }
  m.extra = ",\"side_m\":" + num(side) + ",\"boxes\":" + std::to_string(boxes.size()) + ",\"terrain_amplitude_m\":" +
            num(rp.amplitude);
  return m;
}

BenchMap make_map(const std::string& name, std::uint64_t seed) {
  if (name == "thesis_grid") return thesis_grid();
  if (name == "thesis_gng165") return thesis_gng165(seed);
  if (name == "main_job") return main_job();
  if (name == "random_1k") return random_map(1000, seed);
  if (name == "random_10k") return random_map(10000, seed);
  return random_map(100000, seed);
}

// Whether the x-y segment a-b meets the box (slab test).
bool segment_hits_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& h) {
  double t0 = 0, t1 = 1;
  const Eigen::Vector2d d = b - a;
  for (int i = 0; i < 2; ++i) {
    const double lo = c[i] - h[i], hi = c[i] + h[i];
    if (std::abs(d[i]) < 1e-15) {
      if (a[i] < lo || a[i] > hi) return false;
      continue;
    }
    double ta = (lo - a[i]) / d[i], tb = (hi - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

bool path_avoids(const std::vector<Eigen::Vector3d>& w, const Eigen::Vector2d& c, const Eigen::Vector2d& h) {
  for (std::size_t i = 1; i < w.size(); ++i)
    if (segment_hits_box(w[i - 1].head<2>(), w[i].head<2>(), c, h)) return false;
  return true;
}

// The obstacle of the replanning test sits on the path's middle vertex; on a path of two
// waypoints (after pruning), on the middle of its one segment.
Eigen::Vector2d obstacle_site(const std::vector<Eigen::Vector3d>& w) {
  if (w.size() <= 2) return (w.front().head<2>() + w.back().head<2>()) / 2;
  return w[w.size() / 2].head<2>();
}

// Connections whose cost the obstacle changes: its footprint grown by the body margin, plus four
// sigma of the s_unp Gaussian (beyond, the term is below 0.2 % of the flat-ground cost).
// The connections an obstacle report can change: those within its reach, widened by one
// connection length for the faces that straddle the reach.
double update_radius(const BenchMap& m) {
  return cognitive_map::obstacle_reach(m.map.embodiment(), {kObstacleId, Eigen::Vector2d::Zero(),
                                                            Eigen::Vector2d::Constant(kObstacleHalfSize)}) +
         m.graph.gamma_inf;
}

struct QueryOutcome {
  bool ok = false;
  double cost = std::nan("");
  double ratio = std::nan("");
  double time_p50 = std::nan(""), time_p99 = std::nan(""), replan_p50 = std::nan("");
  bool replan_avoids = false;
  std::size_t before = 0, after = 0;
  double time_to_within = -1;
};

struct Summary {
  std::vector<QueryOutcome> q;
  std::string line(const BenchMap& m, std::string_view planner, bool ompl) const {
    std::vector<double> ratios, p50, p99, replan, ttw;
    std::size_t ok = 0, avoids = 0, reached = 0, before = 0, after = 0;
    for (const auto& o : q) {
      if (!o.ok) continue;
      ++ok;
      ratios.push_back(o.ratio);
      p50.push_back(o.time_p50);
      p99.push_back(o.time_p99);
      if (std::isfinite(o.replan_p50)) replan.push_back(o.replan_p50);
      avoids += o.replan_avoids;
      before += o.before;
      after += o.after;
      if (o.time_to_within >= 0) {
        ++reached;
        ttw.push_back(o.time_to_within);
      }
    }
    double mean_ratio = 0;
    for (double r : ratios) mean_ratio += r / static_cast<double>(ratios.size());
    std::ostringstream s;
    s << "{\"record\":\"summary\",\"map\":" << str(m.name) << ",\"planner\":" << str(planner)
      << ",\"queries\":" << q.size() << ",\"successes\":" << ok
      << ",\"ratio_to_optimum_mean\":" << num(ratios.empty() ? std::nan("") : mean_ratio)
      << ",\"ratio_to_optimum_max\":" << num(quantile(ratios, 1)) << ",\"time_ms_p50_median\":" << num(quantile(p50, 0.5))
      << ",\"time_ms_p99_max\":" << num(quantile(p99, 1)) << ",\"replan_ms_p50_median\":" << num(quantile(replan, 0.5))
      << ",\"replan_avoids\":" << avoids;
    if (ompl)
      s << ",\"reached_within_5pct\":" << reached << ",\"time_to_within_5pct_s_median\":" << num(quantile(ttw, 0.5));
    else
      s << ",\"neurons_before_total\":" << before << ",\"neurons_after_total\":" << after;
    s << "}";
    return s.str();
  }
};

std::string query_head(const BenchMap& m, std::string_view planner, const Query& q) {
  std::ostringstream s;
  s << "{\"record\":\"query\",\"map\":" << str(m.name) << ",\"nodes\":" << m.graph.size()
    << ",\"connections\":" << m.graph.connections() << ",\"gamma_inf\":" << num(m.graph.gamma_inf)
    << ",\"planner\":" << str(planner) << ",\"query\":" << str(q.name) << ",\"start\":[" << num(q.start.x()) << ","
    << num(q.start.y()) << "],\"goal\":[" << num(q.goal.x()) << "," << num(q.goal.y()) << "]";
  return s.str();
}

planner::PlanRequest request_of(const Query& q, std::chrono::nanoseconds limit) {
  planner::PlanRequest r;
  r.start = q.start;
  r.goal = q.goal;
  r.time_limit = limit;
  return r;
}

std::unique_ptr<planner::Planner> make_graph_planner(const std::string& name) {
  if (name == "neural") return std::make_unique<planner::NeuralPlanner>();
  return std::make_unique<planner::GraphSearchPlanner>(name == "astar" ? planner::GraphSearchPlanner::Kind::kAStar
                                                                       : planner::GraphSearchPlanner::Kind::kDijkstra);
}

OmplPlanner::Kind ompl_kind(const std::string& name) {
  if (name == "rrtstar") return OmplPlanner::Kind::kRrtStar;
  if (name == "prmstar") return OmplPlanner::Kind::kPrmStar;
  return OmplPlanner::Kind::kBitStar;
}

bool is_ompl(const std::string& name) { return name == "rrtstar" || name == "prmstar" || name == "bitstar"; }

// The replanning test of one planner on one query: report the obstacle on the path, recompute the
// connections near it, solve again; then take the obstacle back. Returns the last replan's
// result; `times` gets one entry per replan (report + update_costs + solve, ms).
PlanResult replan(BenchMap& m, planner::Planner& p, const planner::PlanRequest& req, const Eigen::Vector2d& site, int repeats,
                  std::vector<double>& times, std::size_t& updated) {
  const double radius = update_radius(m);
  PlanResult r;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = Clock::now();
    m.map.report_obstacle({kObstacleId, site, Eigen::Vector2d::Constant(kObstacleHalfSize)});
    updated = planner::update_costs(m.graph, m.map, site, radius);
    r = p.solve(req);
    times.push_back(ms(Clock::now() - t0));
    m.map.clear_obstacle(kObstacleId);
    planner::update_costs(m.graph, m.map, site, radius);
  }
  return r;
}

QueryOutcome run_graph_planner(BenchMap& m, const std::string& name, const Query& q, double optimum, int repeats,
                               std::ostream& out) {
  auto p = make_graph_planner(name);
  const auto t_setup = Clock::now();
  p->setup({&m.map, &m.graph});
  const double setup_ms = m.graph_ms + ms(Clock::now() - t_setup);
  const auto req = request_of(q, std::chrono::seconds(120));
  std::vector<double> times;
  PlanResult r;
  for (int k = 0; k < repeats; ++k) {
    r = p->solve(req);
    times.push_back(ms(r.time));
  }
  QueryOutcome o;
  o.ok = r.ok();
  o.cost = r.ok() ? r.cost : std::nan("");
  o.ratio = r.ok() ? r.cost / optimum : std::nan("");
  o.time_p50 = quantile(times, 0.5);
  o.time_p99 = quantile(times, 0.99);
  o.before = r.neurons_before_pruning;
  o.after = r.vertices.size();
  std::ostringstream s;
  s << query_head(m, name, q) << ",\"status\":" << str(planner::to_string(r.status)) << ",\"success\":" << boolean(r.ok())
    << ",\"cost\":" << num(r.ok() ? r.cost : std::nan("")) << ",\"optimum\":" << num(optimum)
    << ",\"ratio_to_optimum\":" << num(o.ratio) << ",\"neurons_before\":" << o.before << ",\"neurons_after\":" << o.after
    << ",\"waypoints\":" << r.waypoints.size() << ",\"expanded\":" << r.expanded << ",\"repeats\":" << repeats
    << ",\"time_ms\":" << p50_p99(times) << ",\"setup_ms\":" << num(setup_ms);
  if (r.ok()) {
    const Eigen::Vector2d site = obstacle_site(r.waypoints);
    std::vector<double> replan_times;
    std::size_t updated = 0;
    const PlanResult rr = replan(m, *p, req, site, repeats, replan_times, updated);
    o.replan_p50 = quantile(replan_times, 0.5);
    o.replan_avoids = rr.ok() && path_avoids(rr.waypoints, site, Eigen::Vector2d::Constant(kObstacleHalfSize));
    // The replanned path's cost on the map with the obstacle (the graph's costs beyond the
    // update radius are those without it).
    m.map.report_obstacle({kObstacleId, site, Eigen::Vector2d::Constant(kObstacleHalfSize)});
    const double replan_cost = rr.ok() ? planner::path_cost(m.map, rr.waypoints) : std::nan("");
    m.map.clear_obstacle(kObstacleId);
    s << ",\"obstacle\":[" << num(site.x()) << "," << num(site.y()) << "],\"update_radius_m\":" << num(update_radius(m))
      << ",\"updated_connections\":" << updated << ",\"replan_status\":" << str(planner::to_string(rr.status))
      << ",\"replan_ms\":" << p50_p99(replan_times) << ",\"replan_avoids\":" << boolean(o.replan_avoids)
      << ",\"replan_cost\":" << num(replan_cost) << ",\"replan_neurons_before\":" << rr.neurons_before_pruning
      << ",\"replan_neurons_after\":" << rr.vertices.size();
  }
  s << "}";
  out << s.str() << std::endl;
  return o;
}

std::string trajectory_json(const std::vector<std::pair<double, double>>& t) {
  std::string s = "[";
  // At most 40 points: the first, the last and an even spread between.
  const std::size_t stride = std::max<std::size_t>(1, (t.size() + 39) / 40);
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i % stride != 0 && i + 1 != t.size()) continue;
    if (s.size() > 1) s += ",";
    s += "[" + num(t[i].first) + "," + num(t[i].second) + "]";
  }
  return s + "]";
}

QueryOutcome run_ompl_planner(BenchMap& m, const std::string& name, const Query& q, double optimum, const PlannerBenchOptions& o,
                              std::ostream& out) {
  OmplPlanner p(ompl_kind(name), o.seed);
  p.setup({&m.map, &m.graph});
  const auto budget = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(o.ompl_seconds));
  const auto req = request_of(q, budget);
  const PlanResult r = p.solve(req);
  const auto trajectory = p.cost_over_time();
  QueryOutcome res;
  res.ok = r.ok();
  res.cost = r.ok() ? r.cost : std::nan("");
  res.ratio = r.ok() ? r.cost / optimum : std::nan("");
  res.time_p50 = res.time_p99 = ms(r.time);
  res.time_to_within = std::isfinite(optimum) ? time_to_within(trajectory, optimum, kWithin) : -1;
  const double first = p.first_solution_s();
  std::ostringstream s;
  s << query_head(m, name, q) << ",\"status\":" << str(planner::to_string(r.status)) << ",\"success\":" << boolean(r.ok())
    << ",\"cost\":" << num(r.ok() ? r.cost : std::nan("")) << ",\"best_cost\":" << num(r.ok() ? r.cost : std::nan(""))
    << ",\"optimum\":" << num(optimum) << ",\"ratio_to_optimum\":" << num(res.ratio)
    << ",\"neurons_before\":null,\"neurons_after\":null,\"waypoints\":" << r.waypoints.size()
    << ",\"expanded\":" << r.expanded << ",\"budget_s\":" << num(o.ompl_seconds) << ",\"time_ms\":" << p50_p99({ms(r.time)})
    << ",\"setup_ms\":" << num(m.graph_ms) << ",\"first_solution_s\":" << num(first >= 0 ? first : std::nan(""))
    << ",\"time_to_within_5pct_s\":" << num(res.time_to_within >= 0 ? res.time_to_within : std::nan(""))
    << ",\"cost_over_time\":" << trajectory_json(trajectory);
  if (r.ok()) {
    // OMPL's replanning: a fresh solve on the map with the obstacle, the same budget; replan_ms
    // is the time to its first solution.
    const Eigen::Vector2d site = obstacle_site(r.waypoints);
    m.map.report_obstacle({kObstacleId, site, Eigen::Vector2d::Constant(kObstacleHalfSize)});
    p.setup({&m.map, &m.graph});
    const PlanResult rr = p.solve(req);
    const double replan_first = p.first_solution_s();
    res.replan_p50 = replan_first >= 0 ? replan_first * 1e3 : std::nan("");
    res.replan_avoids = rr.ok() && path_avoids(rr.waypoints, site, Eigen::Vector2d::Constant(kObstacleHalfSize));
    m.map.clear_obstacle(kObstacleId);
    s << ",\"obstacle\":[" << num(site.x()) << "," << num(site.y()) << "],\"replan_status\":" << str(planner::to_string(rr.status))
      << ",\"replan_ms\":" << p50_p99(std::isfinite(res.replan_p50) ? std::vector<double>{res.replan_p50} : std::vector<double>{})
      << ",\"replan_avoids\":" << boolean(res.replan_avoids) << ",\"replan_cost\":" << num(rr.ok() ? rr.cost : std::nan(""));
  }
  s << "}";
  out << s.str() << std::endl;
  return res;
}

}  // namespace

std::string check_options(const PlannerBenchOptions& o) {
  for (const auto& m : o.maps)
    if (std::find(kMaps.begin(), kMaps.end(), m) == kMaps.end()) return "unknown map '" + m + "'";
  for (const auto& p : o.planners)
    if (std::find(kPlanners.begin(), kPlanners.end(), p) == kPlanners.end()) return "unknown planner '" + p + "'";
  if (o.repeats < 1) return "--repeats must be at least 1";
  if (!(o.ompl_seconds > 0)) return "--ompl-seconds must be positive";
  return "";
}

int run_planner_bench(const PlannerBenchOptions& o, std::ostream& out, std::ostream& err) {
  if (const auto problem = check_options(o); !problem.empty()) {
    err << "felis bench planner: " << problem << "\n";
    return 2;
  }
  utsname u{};
  uname(&u);
  {
    std::ostringstream s;
    s << "{\"record\":\"run\",\"host\":" << str(u.nodename) << ",\"cpu\":" << str(cpu_model())
      << ",\"build_type\":" << str(FELIS_BUILD_TYPE) << ",\"repeats\":" << o.repeats << ",\"seed\":" << o.seed
      << ",\"ompl_seconds\":" << num(o.ompl_seconds) << ",\"ompl\":" << boolean(o.ompl)
      << ",\"ompl_on_100k\":" << boolean(o.ompl_on_100k) << ",\"maps\":[";
    for (std::size_t i = 0; i < o.maps.size(); ++i) s << (i ? "," : "") << str(o.maps[i]);
    s << "],\"planners\":[";
    for (std::size_t i = 0; i < o.planners.size(); ++i) s << (i ? "," : "") << str(o.planners[i]);
    s << "]}";
    out << s.str() << std::endl;
  }
  int rc = 0;
  for (const auto& map_name : o.maps) {
    err << "felis bench planner: building " << map_name << "\n";
    BenchMap m = make_map(map_name, o.seed);
    std::size_t faces = 0;
    const std::size_t blocked = blocked_faces(m.map, &faces);
    {
      std::ostringstream s;
      s << "{\"record\":\"map\",\"map\":" << str(m.name) << ",\"description\":" << str(m.description)
        << ",\"nodes\":" << m.graph.size() << ",\"connections\":" << m.graph.connections()
        << ",\"gamma_inf\":" << num(m.graph.gamma_inf) << ",\"faces\":" << faces
        << ",\"blocked_faces_pct\":" << num(faces ? 100.0 * static_cast<double>(blocked) / static_cast<double>(faces) : 0.0)
        << ",\"build_ms\":" << num(m.build_ms) << ",\"graph_ms\":" << num(m.graph_ms) << ",\"queries\":" << m.queries.size()
        << m.extra << "}";
      out << s.str() << std::endl;
    }
    // The optimum on this graph: Dijkstra, whether or not it is among the planners.
    std::vector<double> optimum;
    {
      planner::GraphSearchPlanner dijkstra(planner::GraphSearchPlanner::Kind::kDijkstra);
      dijkstra.setup({&m.map, &m.graph});
      for (const auto& q : m.queries) {
        const auto r = dijkstra.solve(request_of(q, std::chrono::seconds(120)));
        optimum.push_back(r.ok() ? r.cost : std::nan(""));
      }
    }
    // Per query: the cheapest path any planner found, and who found it.
    std::vector<double> best(m.queries.size(), std::nan(""));
    std::vector<std::string> best_by(m.queries.size());
    for (const auto& name : o.planners) {
      const bool ompl = is_ompl(name);
      if (ompl && !o.ompl) continue;
      Summary summary;
      const bool skip = ompl && map_name == "random_100k" && !o.ompl_on_100k;
      for (std::size_t i = 0; i < m.queries.size(); ++i) {
        const Query& q = m.queries[i];
        if (skip) {
          out << query_head(m, name, q) << ",\"status\":\"skipped\",\"success\":false,\"reason\":"
              << str("OMPL on random_100k is skipped by default (--ompl-100k runs it)") << "}" << std::endl;
          continue;
        }
        err << "felis bench planner: " << map_name << " " << name << " " << q.name << "\n";
        const QueryOutcome r = ompl ? run_ompl_planner(m, name, q, optimum[i], o, out)
                                    : run_graph_planner(m, name, q, optimum[i], o.repeats, out);
        if (!ompl && !r.ok && std::isfinite(optimum[i])) rc = 1;
        if (r.ok && !(r.cost >= best[i])) {
          best[i] = r.cost;
          best_by[i] = name;
        }
        summary.q.push_back(r);
      }
      if (!skip) out << summary.line(m, name, ompl) << std::endl;
    }
    // Dijkstra's optimum is over the graph's connections only; the pruned neural path and the
    // sampling planners' any-angle paths can be cheaper.
    for (std::size_t i = 0; i < m.queries.size(); ++i)
      out << "{\"record\":\"best_known\",\"map\":" << str(m.name) << ",\"query\":" << str(m.queries[i].name)
          << ",\"optimum\":" << num(optimum[i]) << ",\"best_cost\":" << num(best[i]) << ",\"best_planner\":"
          << (best_by[i].empty() ? std::string("null") : str(best_by[i])) << ",\"best_to_optimum\":" << num(best[i] / optimum[i])
          << "}" << std::endl;
  }
  return rc;
}

}  // namespace felis::bench
