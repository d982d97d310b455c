// felis_planner: the macro-scope planner service (SPEC §8), a thin shell over the cognitive map
// (felis_cognitive_map) and the planners (felis_planner). It keeps the map from
// /meso/localization/map (or a node file), places the micro level's obstacles on it with the
// latest pose, and plans from the pose to the goal on events only: a new goal, an obstacle whose
// inflated footprint crosses the current path, the robot off the path, a map change while no
// valid path exists (or one that blocks the current path). Never on a timer.
// In lock-step (/clock says so; stamped_stream.h) each pose is answered once the affordances up
// to its stamp minus lockstep.affordance_delay are in, those first, with the pose's stamp as the
// time; the path is then published for every pose (stamped with it, the same path again when
// nothing changed), so that the behaviour knows it has every path up to a stamp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "felis/cognitive_map/cognitive_map.h"
#include "felis/node/node.h"
#include "felis/node/stamped_stream.h"
#include "felis/planner/graph_search.h"
#include "felis/planner/neural_planner.h"
#include "felis/planner/planner.h"
#include "felis/planner/planning_graph.h"
#include "felis/planner/progress_monitor.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/sensors.pb.h"

namespace felis::planner {
namespace {

namespace topic = registry::topic;
namespace cm = cognitive_map;
using namespace std::chrono_literals;

constexpr const char* kMapFrame = "map";
constexpr const char* kBaseFrame = "base_link";
// Map node ids of LRF cells (high bit set), apart from the topological map's.
constexpr std::uint32_t kLrfNodeIds = 0x80000000u;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// A default in degrees from a struct's radians, to 0.01 deg (25, not 24.998).
double degrees(double rad) { return std::round(rad * 180.0 / std::numbers::pi * 100.0) / 100.0; }

std::optional<cm::Label> label_of(int value) {
  if (value < 0 || value > static_cast<int>(cm::Label::kRung)) return std::nullopt;
  return static_cast<cm::Label>(value);
}

// Node-file label: a SurfaceLabel name (safe_ground, wall, ...) or its number.
std::optional<cm::Label> parse_label(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  if (text.rfind("surface_label_", 0) == 0) text = text.substr(14);
  static const std::pair<const char*, cm::Label> names[] = {
      {"unspecified", cm::Label::kUnspecified}, {"unknown", cm::Label::kUnknown},
      {"safe_ground", cm::Label::kSafeGround},  {"wall", cm::Label::kWall},
      {"obstacle", cm::Label::kObstacle},       {"object", cm::Label::kObject},
      {"rung", cm::Label::kRung}};
  for (const auto& [name, label] : names)
    if (text == name) return label;
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (!text.empty() && end && *end == '\0') return label_of(static_cast<int>(n));
  return std::nullopt;
}

// The node file of map_source height_field_file: one node a line, "id x y z [label]", blank or
// comma separated, '#' starts a comment. Throws std::runtime_error "<file>:<line>: <problem>".
std::vector<cm::MapNode> load_node_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::vector<cm::MapNode> nodes;
  std::unordered_map<std::uint32_t, int> seen;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (f.empty()) continue;
    const auto where = file.string() + ":" + std::to_string(number) + ": ";
    if (f.size() < 4 || f.size() > 5)
      throw std::runtime_error(where + "expected 'id x y z [label]', got " + std::to_string(f.size()) + " fields");
    cm::MapNode n;
    try {
      std::size_t used = 0;
      const long long id = std::stoll(f[0], &used);
      if (used != f[0].size() || id < 0 || id > 0xffffffffLL) throw std::invalid_argument("id");
      n.id = static_cast<std::uint32_t>(id);
      for (int k = 0; k < 3; ++k) {
        n.position[k] = std::stod(f[static_cast<std::size_t>(k + 1)], &used);
        if (used != f[static_cast<std::size_t>(k + 1)].size()) throw std::invalid_argument("coordinate");
      }
    } catch (const std::exception&) {
      throw std::runtime_error(where + "id must be an unsigned 32-bit integer and x y z numbers (m)");
    }
    if (!n.position.allFinite()) throw std::runtime_error(where + "node " + f[0] + ": position is not finite");
    if (f.size() == 5) {
      const auto label = parse_label(f[4]);
      if (!label) throw std::runtime_error(where + "unknown label '" + f[4] + "' (safe_ground, wall, obstacle, ...)");
      n.label = *label;
    }
    if (const auto [it, fresh] = seen.emplace(n.id, number); !fresh)
      throw std::runtime_error(where + "node id " + f[0] + " already given at line " + std::to_string(it->second));
    nodes.push_back(n);
  }
  if (nodes.size() < 3) throw std::runtime_error(file.string() + ": " + std::to_string(nodes.size()) +
                                                 " nodes; a map needs at least 3");
  return nodes;
}

// True when the segment a-b meets the axis-aligned box (centre, half) (slab clipping).
bool segment_hits_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& center,
                      const Eigen::Vector2d& half) {
  double t0 = 0, t1 = 1;
  const Eigen::Vector2d d = b - a;
  for (int k = 0; k < 2; ++k) {
    const double lo = center[k] - half[k] - a[k], hi = center[k] + half[k] - a[k];
    if (std::abs(d[k]) < 1e-15) {
      if (lo > 0 || hi < 0) return false;
      continue;
    }
    double s0 = lo / d[k], s1 = hi / d[k];
    if (s0 > s1) std::swap(s0, s1);
    t0 = std::max(t0, s0);
    t1 = std::min(t1, s1);
    if (t0 > t1) return false;
  }
  return true;
}

void set_vec(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

Eigen::Vector3d vec(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

// The frame rule of every input: the planner works in map; odom drifts and is refused by name.
void require_frame(const std::string& what, const std::string& frame, const std::string& expected) {
  if (frame == expected) return;
  if (frame.empty()) throw std::invalid_argument(what + " has no header.frame_id (expected '" + expected + "')");
  if (frame == "odom" && expected == kMapFrame)
    throw std::invalid_argument(what + " in frame 'odom' is refused: the planner works in 'map' (odom drifts; "
                                       "transform it into map first)");
  throw std::invalid_argument(what + " in unknown frame '" + frame + "' (expected '" + expected + "')");
}

}  // namespace

class PlannerService : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    using node::Range;
    const NeuralPlannerParams n;
    const cm::Embodiment e;
    const PlanRequest r;
    node::ParamSchema s(std::move(name));
    s.add_string("planner", "neural", "Planner: the neural planner (Th. 4.2) or the Dijkstra / A* reference",
                 {"neural", "dijkstra", "astar"});
    s.add_double("gamma_inf", 0.0, Range::closed(0, 100), "m",
                 "Connection range of Alg. 9 (Eq. 4.10); 0: 1.5 x the median node spacing");
    s.add_double("snap_distance", r.snap_distance, Range::positive(), "m",
                 "Start and goal snap to the nearest usable map node within this distance");
    s.add_double("time_limit", std::chrono::duration<double>(r.time_limit).count(), Range::closed(0.001, 60), "s",
                 "Wall time one plan may take");
    s.add_double("obstacle_margin", e.obstacle_margin, Range::closed(0, 100), "m",
                 "Added to an obstacle's half-size: the body's half-width (Embodiment::obstacle_margin)");
    s.add_double("off_path_distance", 0.5, Range::positive(), "m",
                 "The robot farther than this from the current path: replan from where it is");
    s.add_double("lockstep.affordance_delay", 0.1, Range::closed(0.001, 10), "s",
                 "In lock-step: a pose at t is answered with the affordances stamped at or before t minus this (at "
                 "least the ToF period)");
    s.add_double("lockstep.timeout", 1.0, Range::closed(0.01, 60), "s",
                 "In lock-step: wall time a pose waits for the affordances");
    s.add_double("obstacle_forget_time", 0.0, Range::at_least(0), "s",
                 "An obstacle track not reported for this long leaves the map (0: never)");
    s.add_double("obstacle_memory_distance", 0.0, Range::at_least(0), "m",
                 "An obstacle whose footprint comes closer to the base is under the head, out of attention's view: "
                 "its forget clock stops (0: off)");
    s.add_double("obstacle_update_distance", 0.1, Range::positive(), "m",
                 "An obstacle track that moved or grew less than this is not re-reported to the map");
    const ProgressParams pp;
    s.add_double("progress.window", pp.window, Range::positive(), "s",
                 "With a path to follow, a robot that stayed within progress.distance for this long is stuck: a "
                 "contact obstacle goes ahead of its body and it replans");
    s.add_double("progress.distance", pp.distance, Range::positive(), "m", "Movement within the window that is no progress");
    s.add_double("progress.goal_radius", 0.5, Range::at_least(0), "m",
                 "Within this of the goal (or the goal's tolerance, the larger) progress is not judged: the robot stands "
                 "there on arrival");
    s.add_double("progress.contact_ahead", 0.35, Range::at_least(0), "m",
                 "Centre of the contact obstacle ahead of the base (the body is 0.54 m long)");
    s.add_double("progress.contact_size", 0.2, Range::positive(), "m", "Side of the contact obstacle's square footprint");
    s.add_double("experience_step", 0.3, Range::positive(), "m",
                 "Every this much walked, the stretch counts as one success on the faces it crossed");
    s.add_double("fall_tilt", 45.0, Range::closed(1, 90), "deg",
                 "A pose tilted more than this is a fall: the stretch since the last success counts as a failure");
    s.add_bool("lrf_sweeps", true, "Add the assembled LRF sweeps (/sensors/lrf/sweep) to the map as nodes");
    s.add_double("lrf_cell", 0.2, Range::closed(0.02, 5), "m",
                 "LRF points are binned into x-y cells this wide, one map node a cell (its highest point)");
    s.add_string("map_source", "topological_map",
                 "topological_map: /meso/localization/map; height_field_file: the nodes of map_file",
                 {"topological_map", "height_field_file"});
    s.add_string("map_file", "",
                 "Node file (lines 'id x y z [label]', m, map frame) for map_source height_field_file; "
                 "relative to the parameter file");
    s.add_double("neural.p_psp", n.p_psp, Range::positive(), "", "P^PSP (Table 4.1)");
    s.add_double("neural.tau_ft", n.tau_ft, Range::at_least(1), "steps", "FT PSP time constant");
    s.add_double("neural.gamma_syn", n.gamma_syn, Range::closed(0, 1), "", "gamma_syn (Table 4.1)");
    s.add_double("neural.gamma_ref", n.gamma_ref, Range::closed(0, 1), "", "gamma_ref (Table 4.1)");
    s.add_double("neural.refractory", n.refractory, Range::positive(), "", "R (Table 4.1)");
    s.add_double("neural.theta", n.theta, {0, 1, true, true}, "", "Theta, BT firing threshold (Table 4.1)");
    s.add_double("neural.bt_weight", n.bt_weight, Range::positive(), "", "X^w of an FT connection in BT");
    s.add_double("neural.tau_bt", n.tau_bt, Range::positive(), "steps", "BT PSP time constant");
    s.add_double("neural.alpha_l", n.alpha_l, Range::at_least(0), "", "alpha_l (Table 4.1)");
    s.add_double("neural.alpha_d", n.alpha_d, Range::at_least(0), "", "alpha_d (Table 4.1)");
    s.add_double("neural.eta", n.eta, Range::at_least(0), "gamma_inf", "Pruning threshold");
    s.add_double("neural.age_exponent", n.age_exponent, Range::closed(0, 1), "", "alpha of Eq. 4.11");
    s.add_double("neural.initial_age", n.initial_age, Range::positive(), "", "W0 of Eq. 4.11");
    s.add_double("neural.pruning_tolerance", n.pruning_tolerance, Range::at_least(0), "",
                 "A shortcut may cost this fraction more than the FT path it replaces");
    s.add_bool("neural.pruning", n.pruning, "Synaptic pruning (SP) during BT");
    s.add_int("neural.max_steps", n.max_steps, Range::at_least(1), "steps", "FT gives up after this many steps");
    s.add_double("embodiment.max_slope", degrees(e.max_slope), Range::closed(0, 85.9), "deg",
                 "Steeper faces block unless their height span is below max_step");
    s.add_double("embodiment.max_step", e.max_step, Range::closed(0, 1), "m", "Height span the legs step");
    s.add_double("embodiment.leg_length", e.leg_length, Range::closed(1e-3, 10), "m", "Scale of roughness");
    s.add_double("embodiment.friction", e.friction, Range::closed(1e-6, 1e6), "1/m", "s_f: flat-ground cost");
    s.add_double("embodiment.climb_weight", e.climb_weight, Range::closed(0, 1e6), "1/m", "s_w per unit uphill grade");
    s.add_double("embodiment.descent_weight", e.descent_weight, Range::closed(0, 1e6), "1/m",
                 "s_w per unit downhill grade");
    s.add_double("embodiment.roughness_weight", e.roughness_weight, Range::closed(0, 1e6), "1/m",
                 "s_s per (RMS vertex deviation / leg length)");
    s.add_double("embodiment.obstacle_weight", e.obstacle_weight, Range::closed(0, 1e6), "1/m",
                 "Peak s_unp at an obstacle's edge");
    s.add_double("embodiment.obstacle_influence", e.obstacle_influence, Range::closed(1e-6, 100), "m",
                 "Sigma of the s_unp Gaussian outside the footprint");
    s.add_double("embodiment.wall_weight", e.wall_weight, Range::closed(0, 1e6), "1/m",
                 "Peak cost per metre at a wall node (0: walls only block)");
    s.add_double("embodiment.wall_influence", e.wall_influence, Range::closed(1e-6, 100), "m",
                 "Sigma of the wall cost's Gaussian around each wall node");
    s.add_double("embodiment.prior_successes", e.prior_successes, Range::closed(1e-6, 1e6), "",
                 "Beta prior weight of the geometric success estimate");
    return s;
  }

  explicit PlannerService(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    cm::Embodiment e;
    e.max_slope = p.get_double("embodiment.max_slope") * std::numbers::pi / 180.0;
    e.max_step = p.get_double("embodiment.max_step");
    e.leg_length = p.get_double("embodiment.leg_length");
    e.friction = p.get_double("embodiment.friction");
    e.climb_weight = p.get_double("embodiment.climb_weight");
    e.descent_weight = p.get_double("embodiment.descent_weight");
    e.roughness_weight = p.get_double("embodiment.roughness_weight");
    e.obstacle_weight = p.get_double("embodiment.obstacle_weight");
    e.obstacle_influence = p.get_double("embodiment.obstacle_influence");
    e.obstacle_margin = p.get_double("obstacle_margin");
    e.wall_weight = p.get_double("embodiment.wall_weight");
    e.wall_influence = p.get_double("embodiment.wall_influence");
    e.prior_successes = p.get_double("embodiment.prior_successes");
    NeuralPlannerParams n;
    const auto d = [&](const char* key) { return p.get_double(std::string("neural.") + key); };
    n.p_psp = d("p_psp"), n.tau_ft = d("tau_ft"), n.gamma_syn = d("gamma_syn"), n.gamma_ref = d("gamma_ref");
    n.refractory = d("refractory"), n.theta = d("theta"), n.bt_weight = d("bt_weight"), n.tau_bt = d("tau_bt");
    n.alpha_l = d("alpha_l"), n.alpha_d = d("alpha_d"), n.eta = d("eta"), n.age_exponent = d("age_exponent");
    n.initial_age = d("initial_age"), n.pruning_tolerance = d("pruning_tolerance");
    n.pruning = p.get_bool("neural.pruning");
    n.max_steps = p.get_int("neural.max_steps");
    const std::string& kind = p.get_string("planner");
    try {
      map_ = cm::CognitiveMap(e);
      if (kind == "neural")
        planner_ = std::make_unique<NeuralPlanner>(n);
      else
        planner_ = std::make_unique<GraphSearchPlanner>(kind == "astar" ? GraphSearchPlanner::Kind::kAStar
                                                                        : GraphSearchPlanner::Kind::kDijkstra);
    } catch (const std::invalid_argument& ex) {
      log().error("configure: {}", located(ex.what()));
      return node::CallbackResult::kFailure;
    }
    graph_options_.gamma_inf = p.get_double("gamma_inf");
    snap_distance_ = p.get_double("snap_distance");
    time_limit_ = seconds(p.get_double("time_limit"));
    off_path_distance_ = p.get_double("off_path_distance");
    obstacle_update_distance_ = p.get_double("obstacle_update_distance");
    obstacle_forget_time_ = seconds(p.get_double("obstacle_forget_time"));
    obstacle_memory_distance_ = p.get_double("obstacle_memory_distance");
    progress_.window = p.get_double("progress.window");
    progress_.distance = p.get_double("progress.distance");
    progress_goal_radius_ = p.get_double("progress.goal_radius");
    contact_ahead_ = p.get_double("progress.contact_ahead");
    contact_size_ = p.get_double("progress.contact_size");
    reset_progress(progress_state_);
    affordance_stream_ = node::StampedStream<v1::Affordances>(seconds(p.get_double("lockstep.affordance_delay")).count(), 256);
    lockstep_timeout_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(seconds(p.get_double("lockstep.timeout")));
    pending_.clear();
    obstacle_seen_.clear();
    experience_step_ = p.get_double("experience_step");
    fall_tilt_ = p.get_double("fall_tilt") * std::numbers::pi / 180.0;
    lrf_cell_ = p.get_double("lrf_cell");
    walked_from_.reset();
    fallen_ = false;
    graph_.reset();
    graph_stale_ = true;
    path_ = {};
    goal_.reset();
    pose_.reset();
    map_revision_in_ = 0;

    from_file_ = p.get_string("map_source") == "height_field_file";
    if (from_file_) {
      const std::string& file = p.get_string("map_file");
      if (file.empty()) {
        log().error("configure: {}: map_file: required with map_source height_field_file",
                    params().source("map_source"));
        return node::CallbackResult::kFailure;
      }
      const std::filesystem::path path = resolve(file, params().source("map_file"));
      try {
        for (const auto& mn : load_node_file(path)) map_.upsert(mn);
      } catch (const std::exception& ex) {
        log().error("configure: map_file: {}", ex.what());
        return node::CallbackResult::kFailure;
      }
      log().info("map: {} nodes from {}", map_.size(), path.string());
    }

    path_pub_ = create_publisher<v1::Path>(topic::kPath);
    map_pub_ = create_publisher<v1::CognitiveMap>(topic::kCognitiveMap);
    goal_sub_ = create_subscription<v1::Goal>(topic::kGoal, [this](const v1::Goal& m) { on_goal(m); });
    pose_sub_ = create_subscription<v1::PoseWithCovariance>(topic::kPose, [this](const v1::PoseWithCovariance& m) {
      if (!lockstep()) return on_pose(m);
      pending_.push(m, std::chrono::steady_clock::now());
      answer_pending();
    });
    affordances_sub_ = create_subscription<v1::Affordances>(topic::kAffordances, [this](const v1::Affordances& m) {
      if (!lockstep()) return on_affordances(m);
      if (!affordance_stream_.push(m.header().stamp_ns(), m))
        throw std::invalid_argument(fmt::format("affordances stamped {} ns, older than the newest taken", m.header().stamp_ns()));
      answer_pending();
    });
    if (p.get_bool("lrf_sweeps"))
      sweep_sub_ = create_subscription<v1::LaserSweep>(topic::kLrfSweep,
                                                      [this](const v1::LaserSweep& m) { on_sweep(m); });
    if (!from_file_)
      map_sub_ = create_subscription<v1::TopologicalMap>(
          topic::kTopologicalMap, [this](const v1::TopologicalMap& m) { on_map(m); });
    const double rate = registry::require_topic(topic::kCognitiveMap).nominal_rate_hz;
    map_period_ = seconds(rate > 0 ? 1.0 / rate : 1.0);
    housekeeping_ = create_timer("housekeeping", 250ms, [this](const node::TimerTick&) {
      if (!lockstep()) forget_obstacles();
      publish_map_if_due();
      update_health();
    });
    log().info("planner {}, map from {}, snap {} m, off-path {} m, obstacle margin {} m", planner_->name(),
               from_file_ ? "map_file" : std::string(topic::kTopologicalMap), snap_distance_, off_path_distance_,
               e.obstacle_margin);
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_cleanup() override {
    goal_sub_.reset();
    pose_sub_.reset();
    affordances_sub_.reset();
    map_sub_.reset();
    sweep_sub_.reset();
    cancel_timer(housekeeping_);
    if (planner_) planner_->clear();
    return node::CallbackResult::kSuccess;
  }

 private:
  // "neural planner: theta: ..." / "embodiment: max_step: ..." -> "<file>:<line>: neural.theta: ...".
  std::string located(const std::string& what) const {
    for (const auto& [prefix, group] : {std::pair<std::string, std::string>{"neural planner: ", "neural."},
                                        {"embodiment: ", "embodiment."}}) {
      if (what.rfind(prefix, 0) != 0) continue;
      const std::string rest = what.substr(prefix.size());
      const auto colon = rest.find(':');
      if (colon == std::string::npos) break;
      std::string key = group + rest.substr(0, colon);
      if (key == "embodiment.obstacle_margin") key = "obstacle_margin";
      const auto keys = params().keys();
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) break;
      return params().source(key) + ": " + key + rest.substr(colon);
    }
    return what;
  }

  // A relative map_file is read next to the parameter file it was written in.
  static std::filesystem::path resolve(const std::string& file, const std::string& source) {
    const std::filesystem::path path(file);
    if (path.is_absolute()) return path;
    const auto colon = source.rfind(':');
    if (source == "default" || source == "--param" || colon == std::string::npos) return path;
    return std::filesystem::path(source.substr(0, colon)).parent_path() / path;
  }

  void on_goal(const v1::Goal& m) {
    require_frame("goal " + std::to_string(m.header().seq()), m.header().frame_id(), kMapFrame);
    if (m.position_tolerance() < 0)
      throw std::invalid_argument("goal " + std::to_string(m.header().seq()) + ": position_tolerance " +
                                  std::to_string(m.position_tolerance()) + " m is negative");
    goal_ = m;
    published_for_goal_ = false;
    path_ = {};
    log().info("goal {}: ({:.3f}, {:.3f}) in map", m.header().seq(), m.target().position().x(),
               m.target().position().y());
    plan("new goal");
  }

  // The time of the planner's events: in lock-step the stamp of the pose being answered.
  node::Time event_time() const { return lockstep() ? node::Time(std::chrono::nanoseconds(answering_ns_)) : now(); }

  // Lock-step: each pose whose affordances are in, in order, with those first; then the path.
  void answer_pending() {
    pending_.drain(
        [this](const v1::PoseWithCovariance& m) { return affordance_stream_.complete(m.header().stamp_ns()); },
        [this](const v1::PoseWithCovariance& m) {
          answering_ns_ = m.header().stamp_ns();
          const std::uint64_t published = paths_published_;
          affordance_stream_.take_until(answering_ns_, [this](const v1::Affordances& a) {
            try {
              on_affordances(a);
            } catch (const std::exception& e) {
              log().warn("affordances at {} ns: {}", a.header().stamp_ns(), e.what());
            }
          });
          forget_obstacles();
          try {
            on_pose(m);
          } catch (const std::exception& e) {
            log().warn("pose at {} ns: {}", answering_ns_, e.what());
          }
          if (paths_published_ == published) {
            if (!have_path_msg_) {  // nothing planned yet (no goal or map): say so, the behaviour stands
              path_msg_.mutable_header()->set_frame_id(kMapFrame);
              path_msg_.set_planner(std::string(planner_->name()));
              path_msg_.set_status(v1::PLANNER_STATUS_UNSPECIFIED);
            }
            path_msg_.mutable_header()->set_stamp_ns(answering_ns_);
            path_pub_->publish(path_msg_, ipc::Stamp::kKeep);
          }
        },
        std::chrono::steady_clock::now(), lockstep_timeout_);
    if (const auto n = pending_.timeouts_to_report())
      log().warn("lock-step: a pose waited {:.0f} ms for the affordances ({} so far); answered with what there was",
                 std::chrono::duration<double, std::milli>(lockstep_timeout_).count(), *n);
  }

  void on_pose(const v1::PoseWithCovariance& m) {
    require_frame("pose", m.header().frame_id(), kMapFrame);
    if (!m.child_frame_id().empty() && m.child_frame_id() != kBaseFrame)
      throw std::invalid_argument("pose of child frame '" + m.child_frame_id() + "' (expected '" + kBaseFrame + "')");
    const auto& q = m.pose().orientation();
    const Eigen::Quaterniond rotation(q.w(), q.x(), q.y(), q.z());
    if (rotation.norm() < 1e-6) throw std::invalid_argument("pose orientation is not a rotation (zero quaternion)");
    const bool first = !pose_;
    pose_ = Eigen::Isometry3d::Identity();
    pose_->linear() = rotation.normalized().toRotationMatrix();
    pose_->translation() = vec(m.pose().position());
    record_experience();
    if (!goal_) return;
    if (first && !path_.valid) {
      plan("first pose");
    } else if (path_.valid) {
      const double off = distance_to_path(pose_->translation().head<2>());
      if (off > off_path_distance_) {
        plan(fmt::format("robot {:.2f} m off the path", off));
      } else if (stuck()) {
        const std::uint32_t id = report_contact();
        plan(fmt::format("no progress for {:.1f} s: contact obstacle {} ahead", progress_.window, id));
      }
    }
  }

  // Progress along the path (progress_monitor.h); not judged without a path, near the goal or
  // fallen (seed 346 lay 0.8 m from the goal, and contact obstacles piled up round it).
  bool stuck() {
    const Eigen::Vector2d here = pose_->translation().head<2>();
    const Eigen::Vector2d goal(goal_->target().position().x(), goal_->target().position().y());
    if (!path_.valid || fallen_ ||
        (here - goal).norm() <= std::max(progress_goal_radius_, goal_->position_tolerance())) {
      reset_progress(progress_state_);
      return false;
    }
    const double t = std::chrono::duration<double>(event_time()).count();
    return step_progress(progress_, progress_state_, t, here);
  }

  // A bumper's reading made from the pose: the robot pushes against something ahead of its body.
  std::uint32_t report_contact() {
    const Eigen::Vector2d here = pose_->translation().head<2>();
    const Eigen::Vector2d ahead = (pose_->linear() * Eigen::Vector3d::UnitX()).head<2>().normalized();
    const cm::ObstacleReport contact{kContactObstacleId + contacts_++, here + contact_ahead_ * ahead,
                                     Eigen::Vector2d::Constant(0.5 * contact_size_)};
    map_.report_obstacle(contact);
    if (graph_ && !graph_stale_) update_costs(*graph_, map_, contact.center, influence_radius(contact.half_size));
    log().warn("no progress for {:.1f} s at ({:.2f}, {:.2f}): contact obstacle {} at ({:.2f}, {:.2f}), never forgotten",
               progress_.window, here.x(), here.y(), contact.id, contact.center.x(), contact.center.y());
    return contact.id;
  }

  void on_map(const v1::TopologicalMap& m) {
    require_frame("topological map revision " + std::to_string(m.revision()), m.header().frame_id(), kMapFrame);
    // A full map always replaces ours (a restarted publisher starts its revisions again at 1); an
    // incremental one applies only on top of an older revision.
    const bool stale = m.incremental() && m.revision() <= map_revision_in_;
    if (map_revision_in_ > 0 && stale) {
      log().debug("map revision {} is not newer than {}: ignored", m.revision(), map_revision_in_);
      return;
    }
    std::vector<cm::MapNode> nodes;
    nodes.reserve(static_cast<std::size_t>(m.nodes_size()));
    for (const auto& n : m.nodes()) {
      const auto label = label_of(n.label());
      if (!label)
        throw std::invalid_argument("map revision " + std::to_string(m.revision()) + ": node " +
                                    std::to_string(n.id()) + ": unknown label " + std::to_string(n.label()));
      cm::MapNode mn{n.id(), vec(n.position()), vec(n.normal()), *label};
      if (mn.normal.squaredNorm() < 1e-12) mn.normal = Eigen::Vector3d::UnitZ();
      nodes.push_back(mn);
    }
    if (!m.incremental()) {
      std::unordered_map<std::uint32_t, bool> keep;
      for (const auto& n : nodes) keep[n.id] = true;
      for (const auto& n : map_.nodes())
        if (!keep.count(n.id)) map_.remove(n.id);
    } else {
      for (const auto id : m.removed_ids()) map_.remove(id);
    }
    for (const auto& n : nodes) map_.upsert(n);
    map_revision_in_ = m.revision();
    graph_stale_ = true;
    log().info("map revision {}: {} nodes ({}{} removed), cognitive map revision {}", m.revision(), map_.size(),
               m.incremental() ? "incremental, " : "full, ", m.removed_ids_size(), map_.revision());
    if (!goal_ || !pose_) return;
    if (!path_.valid)
      plan("map changed, no valid path");
    else if (!std::isfinite(path_cost(map_, path_.waypoints)))
      plan("map change blocks the path");
  }

  void on_affordances(const v1::Affordances& m) {
    if (m.obstacles().empty()) return;
    require_frame("affordances", m.header().frame_id(), kBaseFrame);
    if (!pose_) {
      if (++unplaced_ == 1 || unplaced_ % 100 == 0)
        log().warn("obstacles without a pose on {}: not placed on the map ({} messages so far)", topic::kPose,
                   unplaced_);
      return;
    }
    const Eigen::Matrix2d r = pose_->linear().topLeftCorner<2, 2>();
    bool blocks_path = false;
    std::vector<std::uint32_t> blocking;
    for (const auto& ob : m.obstacles()) {
      obstacle_seen_[ob.id()] = event_time();
      const Eigen::Vector3d size = vec(ob.size());
      if ((size.array() < 0).any())
        throw std::invalid_argument("obstacle " + std::to_string(ob.id()) + ": negative size");
      const Eigen::Vector2d center = (*pose_ * vec(ob.position())).head<2>();
      // The x-y bounding box in map of the base_link box turned by the robot's heading.
      const Eigen::Vector2d half = r.cwiseAbs() * (0.5 * size.head<2>());
      const auto& known = map_.obstacles();
      const auto it = std::find_if(known.begin(), known.end(), [&](const auto& o) { return o.id == ob.id(); });
      std::optional<cm::ObstacleReport> before;
      if (it != known.end()) {
        if ((it->center - center).norm() < obstacle_update_distance_ &&
            (it->half_size - half).cwiseAbs().maxCoeff() < obstacle_update_distance_)
          continue;
        before = *it;
      }
      map_.report_obstacle({ob.id(), center, half});
      if (graph_ && !graph_stale_) {
        update_costs(*graph_, map_, center, influence_radius(half));
        if (before) update_costs(*graph_, map_, before->center, influence_radius(before->half_size));
      }
      const Eigen::Vector2d inflated = half.array() + map_.embodiment().obstacle_margin;
      // A new obstacle is news; a track's drift is not.
      log().log(before ? spdlog::level::debug : spdlog::level::info,
                "obstacle {}: centre ({:.3f}, {:.3f}) half-size ({:.3f}, {:.3f}) m in map{}", ob.id(), center.x(),
                center.y(), half.x(), half.y(), before ? " (moved)" : "");
      if (path_.valid && path_hits_box(center, inflated)) {
        blocks_path = true;
        blocking.push_back(ob.id());
      }
    }
    if (blocks_path) plan("obstacle " + std::to_string(blocking.front()) + " on the path");
  }

  // Attention reports an obstacle track while it sees it; one not reported for
  // obstacle_forget_time is forgotten (the robot's short-term memory of unpredictable obstacles,
  // Th. 4.2.2's s_unp), unless it is under the head, where silence says nothing. A fragment does
  // not refresh an overlapping track: small reports inside a large false track of the rough
  // ground kept it, and the way round stack_short's wall closed (seed 7 missed its goal).
  void forget_obstacles() {
    if (obstacle_forget_time_.count() <= 0) return;
    if (pose_ && obstacle_memory_distance_ > 0) {
      const Eigen::Vector2d base = pose_->translation().head<2>();
      for (const auto& o : map_.obstacles())
        if (o.id < kContactObstacleId && cm::under_the_head(base, obstacle_memory_distance_, o))
          obstacle_seen_[o.id] = event_time();
    }
    bool forgot = false;
    for (auto it = obstacle_seen_.begin(); it != obstacle_seen_.end();) {
      if (event_time() - it->second <= obstacle_forget_time_) {
        ++it;
        continue;
      }
      const auto& known = map_.obstacles();
      const auto ob = std::find_if(known.begin(), known.end(), [&](const auto& o) { return o.id == it->first; });
      if (ob != known.end()) {
        const cm::ObstacleReport gone = *ob;
        map_.clear_obstacle(gone.id);
        if (graph_ && !graph_stale_) update_costs(*graph_, map_, gone.center, influence_radius(gone.half_size));
        log().info("obstacle {}: forgotten (not reported for {:.1f} s)", gone.id,
                   std::chrono::duration<double>(obstacle_forget_time_).count());
        forgot = true;
      }
      it = obstacle_seen_.erase(it);
    }
    if (forgot && goal_ && pose_ && !path_.valid) plan("obstacle forgotten, no valid path");
  }

  // Experience for the success estimates (Th. 4.1.1's "successful rate"): each stretch of
  // experience_step walked upright is a success on the faces it crossed; a fall makes the stretch
  // since the last success a failure. Costs change everywhere a little: the graph is rebuilt at the
  // next plan.
  void record_experience() {
    const Eigen::Vector2d here = pose_->translation().head<2>();
    const double tilt = std::acos(std::clamp(pose_->linear()(2, 2), -1.0, 1.0));
    if (tilt > fall_tilt_) {
      if (!fallen_ && walked_from_) {
        map_.record_traversal({*walked_from_, here, false});
        graph_stale_ = true;
        ++falls_;
        log().warn("fall at ({:.2f}, {:.2f}) (tilt {:.0f} deg): the stretch from ({:.2f}, {:.2f}) counts as a failure",
                   here.x(), here.y(), tilt * 180 / std::numbers::pi, walked_from_->x(), walked_from_->y());
      }
      fallen_ = true;
      walked_from_.reset();
      return;
    }
    fallen_ = false;
    if (!walked_from_) {
      walked_from_ = here;
    } else if ((here - *walked_from_).norm() >= experience_step_) {
      map_.record_traversal({*walked_from_, here, true});
      graph_stale_ = true;
      walked_from_ = here;
    }
  }

  // An assembled LRF sweep (base_link) into map nodes: one per lrf_cell x-y cell, at the cell's
  // highest point, unless it is level and another node is closer than half a cell; a cell whose points
  // leave a plane fitted to them by more than max_step in height is labelled obstacle. The plane
  // takes up the ground's slope within the cell (judged by the map's max_slope between nodes) and
  // a tilt error of the pose, so that neither reads as a step.
  void on_sweep(const v1::LaserSweep& m) {
    require_frame("LRF sweep", m.header().frame_id(), kBaseFrame);
    if (!pose_ || m.points_size() < 3) return;
    if (m.points_size() % 3 != 0)
      throw std::invalid_argument("LRF sweep: " + std::to_string(m.points_size()) + " values is not x, y, z triples");
    struct Cell {
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();  // sums of the least-squares z = a + b dx + c dy
      Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
      Eigen::Vector3d plane = Eigen::Vector3d::Zero();   // a, b, c
      Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // the cell's corner, for conditioning
      double low = std::numeric_limits<double>::infinity(), high = -std::numeric_limits<double>::infinity();
      double high_z = -std::numeric_limits<double>::infinity();
      Eigen::Vector2d xy = Eigen::Vector2d::Zero();
      int count = 0;
    };
    std::unordered_map<std::uint32_t, Cell> cells;
    const auto key_of = [](long ix, long iy) {
      return static_cast<std::uint32_t>(((ix & 0x7FFF) << 16) | (iy & 0xFFFF)) | kLrfNodeIds;
    };
    const auto cell_of = [&](const Eigen::Vector3d& p) -> std::pair<std::uint32_t, Eigen::Vector2d> {
      const long ix = std::lround(std::floor(p.x() / lrf_cell_)), iy = std::lround(std::floor(p.y() / lrf_cell_));
      return {key_of(ix, iy), Eigen::Vector2d(static_cast<double>(ix), static_cast<double>(iy)) * lrf_cell_};
    };
    const auto point = [&](int i) { return *pose_ * Eigen::Vector3d(m.points(i), m.points(i + 1), m.points(i + 2)); };
    for (int i = 0; i + 2 < m.points_size(); i += 3) {
      const Eigen::Vector3d p = point(i);
      const auto [key, origin] = cell_of(p);
      Cell& c = cells[key];
      c.origin = origin;
      const Eigen::Vector3d row(1.0, p.x() - origin.x(), p.y() - origin.y());
      c.normal += row * row.transpose();
      c.rhs += row * p.z();
      if (p.z() > c.high_z) {
        c.high_z = p.z();
        c.xy = p.head<2>();
      }
      ++c.count;
    }
    // Points along one scan line leave the slope across it undetermined: a small ridge keeps it 0.
    const Eigen::Matrix3d ridge = Eigen::Vector3d(0.0, 1e-6, 1e-6).asDiagonal();
    for (auto& [id, c] : cells) c.plane = (c.normal + c.count * ridge).ldlt().solve(c.rhs);
    for (int i = 0; i + 2 < m.points_size(); i += 3) {
      const Eigen::Vector3d p = point(i);
      Cell& c = cells[cell_of(p).first];
      const double residual = p.z() - c.plane.dot(Eigen::Vector3d(1.0, p.x() - c.origin.x(), p.y() - c.origin.y()));
      c.low = std::min(c.low, residual);
      c.high = std::max(c.high, residual);
    }
    int added = 0;
    for (const auto& [id, c] : cells) {
      if (c.count < 3) continue;
      const auto label = c.high - c.low > map_.embodiment().max_step ? cm::Label::kObstacle : cm::Label::kSafeGround;
      if (const auto known = map_.node(id);
          known && known->label == label && (known->position - Eigen::Vector3d(c.xy.x(), c.xy.y(), c.high_z)).norm() < 0.02)
        continue;
      // A step is news even beside a known node; level ground there is not.
      const auto near = map_.nearest(c.xy);
      if (label == cm::Label::kSafeGround && near && near->id != id &&
          (near->position.head<2>() - c.xy).norm() < 0.5 * lrf_cell_)
        continue;
      map_.upsert({id, {c.xy.x(), c.xy.y(), c.high_z}, Eigen::Vector3d::UnitZ(), label});
      ++added;
    }
    if (added == 0) return;
    graph_stale_ = true;
    ++sweeps_;
    log().debug("LRF sweep: {} cells into the map ({} nodes)", added, map_.size());
    if (!goal_) return;
    if (!path_.valid)
      plan("LRF sweep, no valid path");
    else if (!std::isfinite(path_cost(map_, path_.waypoints)))
      plan("LRF sweep blocks the path");
  }

  // The connections an obstacle can change: within its reach, widened by one connection length
  // for the faces that straddle the reach.
  double influence_radius(const Eigen::Vector2d& half) const {
    return cm::obstacle_reach(map_.embodiment(), {0, Eigen::Vector2d::Zero(), half}) +
           (graph_ ? graph_->gamma_inf : 0.0);
  }

  // The current path as walked: from where the robot was when it was planned to the last pose.
  double distance_to_path(const Eigen::Vector2d& p) const {
    double best = (p - path_.start).norm();
    Eigen::Vector2d prev = path_.start;
    for (const auto& w : path_.waypoints) {
      best = std::min(best, segment_distance(p, prev, w.head<2>()));
      prev = w.head<2>();
    }
    return best;
  }

  bool path_hits_box(const Eigen::Vector2d& center, const Eigen::Vector2d& half) const {
    Eigen::Vector2d prev = path_.start;
    for (const auto& w : path_.waypoints) {
      if (segment_hits_box(prev, w.head<2>(), center, half)) return true;
      prev = w.head<2>();
    }
    return false;
  }

  void plan(const std::string& reason) {
    if (!goal_) return;
    if (!pose_) {
      log().info("goal {}: waiting for a pose on {}", goal_->header().seq(), topic::kPose);
      return;
    }
    if (map_.size() < 3) {
      log().info("goal {}: waiting for a map ({} nodes)", goal_->header().seq(), map_.size());
      return;
    }
    if (graph_stale_ || !graph_) {
      const auto t0 = std::chrono::steady_clock::now();
      graph_ = build_planning_graph(map_, graph_options_);
      planner_->setup({&map_, &*graph_});
      graph_stale_ = false;
      log().info("planning graph: {} vertices, {} connections, gamma_inf {:.3f} m ({:.1f} ms)", graph_->size(),
                 graph_->connections(), graph_->gamma_inf,
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    PlanRequest request;
    request.start = pose_->translation().head<2>();
    request.goal = Eigen::Vector2d(goal_->target().position().x(), goal_->target().position().y());
    request.snap_distance = snap_distance_;
    request.time_limit = time_limit_;
    const PlanResult result = planner_->solve(request);
    const bool replanned = published_for_goal_;
    ++plans_;
    if (replanned) ++replans_;
    path_.valid = result.ok();
    path_.start = request.start;
    path_.waypoints = result.ok() ? result.waypoints : std::vector<Eigen::Vector3d>{};
    last_status_ = result.status;

    v1::Path msg;
    msg.mutable_header()->set_frame_id(kMapFrame);
    msg.set_planner(std::string(planner_->name()));
    msg.set_goal_seq(goal_->header().seq());
    msg.set_replanned(replanned);
    msg.set_status(static_cast<v1::PlannerStatus>(result.status));
    msg.set_planning_time_ns(result.time.count());
    if (result.ok()) {
      const auto& w = result.waypoints;
      for (std::size_t i = 0; i < w.size(); ++i) {
        // Heading along the path: towards the next waypoint; the last keeps the previous one.
        const Eigen::Vector2d dir = i + 1 < w.size() ? Eigen::Vector2d((w[i + 1] - w[i]).head<2>())
                                    : i > 0          ? Eigen::Vector2d((w[i] - w[i - 1]).head<2>())
                                                     : Eigen::Vector2d::UnitX();
        const double yaw = std::atan2(dir.y(), dir.x());
        auto* pose = msg.add_poses();
        set_vec(pose->mutable_position(), w[i]);
        pose->mutable_orientation()->set_z(std::sin(yaw / 2));
        pose->mutable_orientation()->set_w(std::cos(yaw / 2));
      }
      for (const auto v : result.vertices) msg.add_vertex_ids(graph_->ids[v]);
      msg.set_cost(result.cost);
      msg.set_neurons_on_path(static_cast<std::uint32_t>(result.vertices.size()));
    }
    if (lockstep()) {
      msg.mutable_header()->set_stamp_ns(answering_ns_);
      path_pub_->publish(msg, ipc::Stamp::kKeep);
    } else {
      path_pub_->publish(msg);
    }
    path_msg_ = msg;
    have_path_msg_ = true;
    ++paths_published_;
    published_for_goal_ = true;
    const double ms = std::chrono::duration<double, std::milli>(result.time).count();
    if (result.ok())
      log().info("{} goal {} ({}): {} waypoints, cost {:.3f}, {} neurons ({} before pruning), {:.2f} ms",
                 replanned ? "replanned" : "planned", goal_->header().seq(), reason, result.waypoints.size(),
                 result.cost, result.vertices.size(), result.neurons_before_pruning, ms);
    else
      log().warn("{} goal {} ({}): {} after {:.2f} ms", replanned ? "replanned" : "planned", goal_->header().seq(),
                 reason, to_string(result.status), ms);
  }

  void publish_map_if_due() {
    if (map_.revision() == published_revision_ || map_.size() == 0) return;
    const node::Time t = now();
    if (map_published_ && t - last_map_publish_ < map_period_) return;
    v1::CognitiveMap msg;
    msg.mutable_header()->set_frame_id(kMapFrame);
    std::unordered_map<std::uint32_t, std::uint32_t> index;
    for (const auto& n : map_.nodes()) {
      index[n.id] = static_cast<std::uint32_t>(msg.vertices_size());
      auto* v = msg.add_vertices();
      v->set_id(n.id);
      set_vec(v->mutable_position(), n.position);
      set_vec(v->mutable_normal(), n.normal);
      v->set_label(static_cast<v1::SurfaceLabel>(n.label));
    }
    for (const auto& f : map_.faces())
      for (const auto id : {f.a, f.b, f.c}) msg.add_triangles(index.at(id));
    for (const auto& e : map_.edges()) {
      auto* out = msg.add_edges();
      out->set_a(index.at(e.a));
      out->set_b(index.at(e.b));
      out->set_cost(std::isfinite(e.cost) ? e.cost : 0.0);
      out->set_success(e.success);
      out->set_slope(e.slope);
      out->set_step_height(e.step_height);
      out->set_roughness(e.roughness);
      out->set_traversable(e.traversable);
    }
    msg.set_revision(map_.revision());
    map_pub_->publish(msg);
    published_revision_ = map_.revision();
    last_map_publish_ = t;
    map_published_ = true;
  }

  void update_health() {
    std::string text = "map " + std::to_string(map_.size()) + " nodes (revision " + std::to_string(map_.revision()) +
                       "), " + std::to_string(map_.obstacles().size()) + " obstacles; ";
    v1::HealthLevel level = v1::HEALTH_LEVEL_OK;
    if (!goal_) {
      text += "no goal";
    } else {
      text += "goal " + std::to_string(goal_->header().seq()) + ": ";
      if (!pose_ || map_.size() < 3) {
        text += !pose_ ? "waiting for a pose" : "waiting for a map";
        level = v1::HEALTH_LEVEL_WARN;
      } else {
        text += std::string(to_string(last_status_));
        if (!path_.valid) level = v1::HEALTH_LEVEL_WARN;
      }
    }
    text += "; plans " + std::to_string(plans_) + " (replans " + std::to_string(replans_) + "), falls " +
            std::to_string(falls_) + ", LRF sweeps " + std::to_string(sweeps_);
    set_health(level, text);
  }

  struct CurrentPath {
    bool valid = false;
    Eigen::Vector2d start = Eigen::Vector2d::Zero();  // robot position it was planned from
    std::vector<Eigen::Vector3d> waypoints;
  };

  cm::CognitiveMap map_;
  std::unique_ptr<Planner> planner_;
  GraphOptions graph_options_;
  std::optional<PlanningGraph> graph_;
  bool graph_stale_ = true;
  bool from_file_ = false;
  double snap_distance_ = 1.0;
  std::chrono::nanoseconds time_limit_{1s};
  double off_path_distance_ = 0.5;
  double obstacle_update_distance_ = 0.05;
  std::chrono::nanoseconds obstacle_forget_time_{0};
  double obstacle_memory_distance_ = 0.0;
  // Contact obstacles (report_contact) take ids from here on, apart from attention's tracks.
  static constexpr std::uint32_t kContactObstacleId = 0xC0000000u;
  ProgressParams progress_;
  ProgressState progress_state_;
  double progress_goal_radius_ = 0.5, contact_ahead_ = 0.35, contact_size_ = 0.2;
  std::uint32_t contacts_ = 0;
  std::unordered_map<std::uint32_t, node::Time> obstacle_seen_;  // last report of each obstacle track
  std::uint64_t map_revision_in_ = 0;

  std::optional<v1::Goal> goal_;
  std::optional<Eigen::Isometry3d> pose_;
  CurrentPath path_;
  bool published_for_goal_ = false;
  Status last_status_ = Status::kUnspecified;
  std::uint64_t plans_ = 0, replans_ = 0, unplaced_ = 0, falls_ = 0, sweeps_ = 0;
  double experience_step_ = 0.3, fall_tilt_ = 0.785, lrf_cell_ = 0.2;
  std::optional<Eigen::Vector2d> walked_from_;  // start of the stretch walked since the last success
  bool fallen_ = false;

  std::uint64_t published_revision_ = 0;
  node::Time last_map_publish_{0};
  node::Duration map_period_{1s};
  bool map_published_ = false;

  std::unique_ptr<Publisher<v1::Path>> path_pub_;
  node::StampedStream<v1::Affordances> affordance_stream_;
  node::PendingTriggers<v1::PoseWithCovariance> pending_;
  std::chrono::steady_clock::duration lockstep_timeout_{};
  std::int64_t answering_ns_ = 0;  // lock-step: stamp of the pose being answered
  v1::Path path_msg_;              // the last path published
  bool have_path_msg_ = false;
  std::uint64_t paths_published_ = 0;
  std::unique_ptr<Publisher<v1::CognitiveMap>> map_pub_;
  std::unique_ptr<ipc::Subscriber<v1::Goal>> goal_sub_;
  std::unique_ptr<ipc::Subscriber<v1::PoseWithCovariance>> pose_sub_;
  std::unique_ptr<ipc::Subscriber<v1::Affordances>> affordances_sub_;
  std::unique_ptr<ipc::Subscriber<v1::TopologicalMap>> map_sub_;
  std::unique_ptr<ipc::Subscriber<v1::LaserSweep>> sweep_sub_;
  node::TimerId housekeeping_{};
};

}  // namespace felis::planner

int main(int argc, char** argv) {
  return felis::node::run_node<felis::planner::PlannerService>(
      argc, argv, "planner",
      "Macro-scope planner service: the cognitive map (Th. 4.1) over /meso/localization/map or a node file, "
      "obstacles from /micro/attention/affordances, and the neural planner (Th. 4.2) or Dijkstra/A* from "
      "/meso/localization/pose to /macro/planner/goal, replanning on events");
}
