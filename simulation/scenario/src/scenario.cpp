#include "felis/sim/scenario.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace felis::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string join(const std::vector<std::string>& items, const char* last_sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? last_sep : ", ";
    out += items[i];
  }
  return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// An interval with open or closed ends, printed as "[0, 20]" or "(0, 3600]".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range open_closed(double a, double b) { return {a, b, true, false}; }
  static Range open(double a, double b) { return {a, b, true, true}; }
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string to_string() const {
    return std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
  }
};

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return "\"" + n.Scalar() + "\"";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    default: return "an undefined value";
  }
}

int line_of(const YAML::Node& n, int fallback) {
  const YAML::Mark m = n.Mark();
  return m.is_null() || m.line < 0 ? fallback : m.line + 1;
}

bool is_plain(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

class Parser;

// One YAML map being read: its entries by key (duplicates refused), the dotted path of the map
// and the line that introduced it (for missing keys).
class Map {
 public:
  struct Entry {
    YAML::Node value;
    int line = 0;  // of the key
  };

  Map(const Parser& parser, const YAML::Node& node, std::string path, int line);

  const std::string& path() const { return path_; }
  int line() const { return line_; }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const { return entries_.count(key) != 0; }
  const Entry& at(const std::string& key) const {
    if (!has(key)) missing(key);
    return entries_.at(key);
  }
  int key_line(const std::string& key) const { return has(key) ? entries_.at(key).line : line_; }

  // Refuses keys outside `allowed`: keys of `foreign` (another kind's) as "not a key of
  // <context>", others as "unknown key", with a suggestion when one allowed key is close.
  void allow(const std::vector<std::string>& allowed, const std::string& context = "",
             const std::vector<std::string>& foreign = {}) const;

  [[noreturn]] void missing(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  double number(const std::string& key, const Range& range) const;
  double number_or(const std::string& key, const Range& range, double fallback) const {
    return has(key) ? number(key, range) : fallback;
  }
  std::optional<double> number_opt(const std::string& key, const Range& range) const {
    if (!has(key)) return std::nullopt;
    return number(key, range);
  }
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) const;
  std::uint64_t unsigned_integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string string(const std::string& key) const;
  std::string choice(const std::string& key, const std::vector<std::string>& options, const std::string& what) const;
  Map map(const std::string& key) const;
  const YAML::Node& list(const std::string& key) const;

 private:
  const Parser& parser_;
  std::string path_;
  int line_;
  std::vector<std::string> order_;
  std::map<std::string, Entry> entries_;
};

class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(int line, const std::string& key, const std::string& problem) const {
    throw ScenarioError(file_, line, key, problem);
  }

  Map as_map(const YAML::Node& node, const std::string& path, int line) const {
    if (!node.IsMap()) fail(line, path.empty() ? "(document)" : path, "expected a map, got " + describe(node));
    return Map(*this, node, path, line);
  }

  Scenario document(const YAML::Node& root);

 private:
  WorldSpec world(const Map& m, std::uint64_t scenario_seed) const;
  BoxPlacement box(const Map& m) const;
  void pose(const Map& m, BoxPlacement& b) const;
  StartPose start(const Map& m) const;
  Goal goal(const Map& m) const;
  Event event(const Map& m, double duration) const;
  SuccessCriteria success(const Map& m, const Scenario& s) const;

  std::string file_;
};

Map::Map(const Parser& parser, const YAML::Node& node, std::string path, int line)
    : parser_(parser), path_(std::move(path)), line_(line) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node k = it->first;
    const int kl = line_of(k, line);
    if (!k.IsScalar()) parser_.fail(kl, path_.empty() ? "(document)" : path_, "expected a plain key, got " + describe(k));
    const std::string key = k.Scalar();
    if (entries_.count(key) != 0) parser_.fail(kl, key_path(key), "duplicate key");
    entries_.emplace(key, Entry{it->second, kl});
    order_.push_back(key);
  }
}

void Map::allow(const std::vector<std::string>& allowed, const std::string& context,
                const std::vector<std::string>& foreign) const {
  for (const std::string& key : order_) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const int l = entries_.at(key).line;
    if (std::find(foreign.begin(), foreign.end(), key) != foreign.end()) {
      parser_.fail(l, key_path(key), "not a key of " + context);
    }
    std::string best;
    std::size_t best_d = 3;
    for (const std::string& a : allowed) {
      const std::size_t d = edit_distance(key, a);
      if (d < best_d) {
        best_d = d;
        best = a;
      }
    }
    parser_.fail(l, key_path(key), best.empty() ? "unknown key" : "unknown key (did you mean '" + best + "'?)");
  }
}

void Map::missing(const std::string& key) const { parser_.fail(line_, key_path(key), "missing required key"); }

void Map::fail(const std::string& key, const std::string& problem) const {
  parser_.fail(key_line(key), key_path(key), problem);
}

double Map::number(const std::string& key, const Range& range) const {
  const Entry& e = at(key);
  static const std::regex kNumber(R"([-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?)");
  if (!is_plain(e.value) || !std::regex_match(e.value.Scalar(), kNumber)) {
    fail(key, "expected a number, got " + describe(e.value) + (e.value.IsScalar() && !is_plain(e.value) ? " (quoted)" : ""));
  }
  const double v = std::strtod(e.value.Scalar().c_str(), nullptr);
  if (!std::isfinite(v)) fail(key, "expected a finite number, got " + e.value.Scalar());
  if (!range.contains(v)) fail(key, e.value.Scalar() + " out of range " + range.to_string());
  return v;
}

std::int64_t Map::integer(const std::string& key, std::int64_t lo, std::int64_t hi) const {
  const Entry& e = at(key);
  static const std::regex kInt(R"([-+]?[0-9]{1,18})");
  if (!is_plain(e.value) || !std::regex_match(e.value.Scalar(), kInt)) {
    fail(key, "expected an integer, got " + describe(e.value));
  }
  const std::int64_t v = std::stoll(e.value.Scalar());
  if (v < lo || v > hi) fail(key, e.value.Scalar() + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::uint64_t Map::unsigned_integer(const std::string& key) const {
  const Entry& e = at(key);
  static const std::regex kUint(R"([0-9]{1,20})");
  if (!is_plain(e.value) || !std::regex_match(e.value.Scalar(), kUint)) {
    fail(key, "expected an unsigned integer, got " + describe(e.value));
  }
  errno = 0;
  const unsigned long long v = std::strtoull(e.value.Scalar().c_str(), nullptr, 10);
  if (errno == ERANGE) fail(key, e.value.Scalar() + " out of range [0, 18446744073709551615]");
  return v;
}

bool Map::boolean(const std::string& key) const {
  const Entry& e = at(key);
  if (is_plain(e.value)) {
    const std::string& t = e.value.Scalar();
    if (t == "true" || t == "True" || t == "TRUE") return true;
    if (t == "false" || t == "False" || t == "FALSE") return false;
  }
  fail(key, "expected true or false, got " + describe(e.value));
}

std::string Map::string(const std::string& key) const {
  const Entry& e = at(key);
  if (!e.value.IsScalar()) fail(key, "expected a string, got " + describe(e.value));
  return e.value.Scalar();
}

std::string Map::choice(const std::string& key, const std::vector<std::string>& options, const std::string& what) const {
  const std::string v = string(key);
  if (std::find(options.begin(), options.end(), v) == options.end()) {
    fail(key, "unknown " + what + " \"" + v + "\" (expected " + join(options, " or ") + ")");
  }
  return v;
}

Map Map::map(const std::string& key) const {
  const Entry& e = at(key);
  if (!e.value.IsMap()) fail(key, "expected a map, got " + describe(e.value));
  return Map(parser_, e.value, key_path(key), e.line);
}

const YAML::Node& Map::list(const std::string& key) const {
  const Entry& e = at(key);
  if (!e.value.IsSequence()) fail(key, "expected a list, got " + describe(e.value));
  return e.value;
}

const std::vector<std::string> kWorldKinds = {"flat", "slope", "rough", "planning", "ladder"};
const std::vector<std::string> kWorldCommon = {"kind", "mu_static", "mu_dynamic", "boxes"};
const std::vector<std::string> kSlopeKeys = {"angle_deg"};
const std::vector<std::string> kRoughKeys = {"seed",        "amplitude", "size",     "resolution",  "wavelength", "octaves",
                                             "persistence", "center_x",  "center_y", "flat_radius", "flat_blend"};
const std::vector<std::string> kPlanningKeys = {"unit", "resolution", "roughness", "seed"};
const std::vector<std::string> kLadderKeys = {"distance",   "rungs",    "rung_spacing", "rung_length", "rung_radius",
                                              "top_height", "wall_gap", "floor_depth",  "floor_width", "stile_width"};
const std::vector<std::string> kEventKinds = {"obstacle_appears", "leg_injured", "sensor_dropout"};
const std::vector<std::string> kObstacleKeys = {"box", "name", "pose", "relative_to"};
const std::vector<std::string> kInjuryKeys = {"leg", "mode", "factor"};
const std::vector<std::string> kDropoutKeys = {"sensor", "duration"};

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<std::string> minus(const std::vector<std::string>& all, const std::vector<std::string>& keep) {
  std::vector<std::string> out;
  for (const auto& k : all) {
    if (std::find(keep.begin(), keep.end(), k) == keep.end() &&
        std::find(out.begin(), out.end(), k) == out.end()) {
      out.push_back(k);
    }
  }
  return out;
}

std::string file_stem(const std::string& file) { return std::filesystem::path(file).stem().string(); }

Scenario Parser::document(const YAML::Node& root) {
  if (!root.IsDefined() || root.IsNull()) fail(1, "(document)", "empty: expected a map with seed, duration and world");
  const Map m = as_map(root, "", 1);
  m.allow({"name", "description", "seed", "duration", "control_period", "world", "start", "goal", "events", "success",
           "walking_provision"});
  Scenario s;
  s.file = file_;
  s.name = m.has("name") ? m.string("name") : file_stem(file_);
  s.description = m.has("description") ? m.string("description") : "";
  s.seed = m.unsigned_integer("seed");
  s.duration = m.number("duration", Range::open_closed(0, 3600));
  s.control_period = m.number_or("control_period", Range::closed(0.0005, 0.05), 0.005);
  if (s.control_period > s.duration) m.fail("control_period", fmt(s.control_period) + " s exceeds the duration " + fmt(s.duration) + " s");
  s.world = world(m.map("world"), s.seed);
  if (m.has("start")) s.start = start(m.map("start"));
  if (m.has("goal")) s.goal = goal(m.map("goal"));
  if (m.has("events")) {
    const YAML::Node& list = m.list("events");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = "events[" + std::to_string(i) + "]";
      const int line = line_of(list[i], m.key_line("events"));
      s.events.push_back(event(as_map(list[i], path, line), s.duration));
    }
  }
  if (m.has("success")) s.success = success(m.map("success"), s);
  if (m.has("walking_provision")) {
    const Map w = m.map("walking_provision");
    w.allow({"speed_stimulus", "ramp", "max", "direction", "turning_rate"});
    WalkingProvision p;
    p.speed_stimulus = w.number_or("speed_stimulus", Range::closed(0, 10), p.speed_stimulus);
    p.ramp = w.number_or("ramp", Range::closed(-10, 10), p.ramp);
    p.max = w.number_or("max", Range::closed(0, 10), p.max);
    p.direction = w.number_or("direction", Range::closed(-1, 1), p.direction);
    p.turning_rate = w.number_or("turning_rate", Range::closed(-5, 5), p.turning_rate);
    if (p.max < p.speed_stimulus) w.fail("max", fmt(p.max) + " is below speed_stimulus " + fmt(p.speed_stimulus));
    s.walking_provision = p;
  }

  // Box names are unique in the world, including the boxes the world kind makes itself.
  std::map<std::string, int> names;
  if (s.world.kind == WorldKind::kLadder) {
    for (const Box& b : ladder_world(s.world.ladder).boxes) names.emplace(b.name, 0);
  }
  const auto claim = [&](const BoxPlacement& b, const std::string& entry) {
    const std::string key = entry + (b.name == b.cuboid ? ".box" : ".name");
    const auto it = names.find(b.name);
    if (it != names.end()) {
      fail(b.line, key, it->second == 0 ? "box name \"" + b.name + "\" is used by world kind ladder"
                                        : "box name \"" + b.name + "\" already used (line " + std::to_string(it->second) + ")");
    }
    names.emplace(b.name, b.line);
  };
  for (std::size_t i = 0; i < s.world.boxes.size(); ++i) claim(s.world.boxes[i], "world.boxes[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < s.events.size(); ++i) {  // still in file order
    if (const auto* o = std::get_if<ObstacleAppears>(&s.events[i].what)) claim(o->box, "events[" + std::to_string(i) + "]");
  }
  std::stable_sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) { return a.at < b.at; });
  return s;
}

WorldSpec Parser::world(const Map& m, std::uint64_t scenario_seed) const {
  WorldSpec w;
  const std::string kind = m.choice("kind", kWorldKinds, "world kind");
  const std::vector<std::string> all = concat(concat(concat(kSlopeKeys, kRoughKeys), kPlanningKeys), kLadderKeys);
  std::vector<std::string> own;
  if (kind == "flat") {
    w.kind = WorldKind::kFlat;
  } else if (kind == "slope") {
    w.kind = WorldKind::kSlope;
    own = kSlopeKeys;
  } else if (kind == "rough") {
    w.kind = WorldKind::kRough;
    own = kRoughKeys;
  } else if (kind == "planning") {
    w.kind = WorldKind::kPlanning;
    own = kPlanningKeys;
  } else {
    w.kind = WorldKind::kLadder;
    own = kLadderKeys;
  }
  m.allow(concat(kWorldCommon, own), "world kind " + kind, minus(all, own));

  w.mu_static = m.number_or("mu_static", Range::closed(0, 2), 0.9);
  w.mu_dynamic = m.number_or("mu_dynamic", Range::closed(0, 2), std::min(0.7, w.mu_static));
  if (w.mu_dynamic > w.mu_static) m.fail("mu_dynamic", fmt(w.mu_dynamic) + " exceeds mu_static " + fmt(w.mu_static));

  switch (w.kind) {
    case WorldKind::kFlat: break;
    case WorldKind::kSlope:
      w.slope = m.number("angle_deg", Range::closed(-20, 20)) * kDeg;
      break;
    case WorldKind::kRough: {
      RoughTerrainParams& r = w.rough;
      w.rough_seed_given = m.has("seed");
      r.seed = w.rough_seed_given ? m.unsigned_integer("seed") : scenario_seed;
      r.amplitude = m.number_or("amplitude", Range::closed(0, 0.5), r.amplitude);
      r.size = m.number_or("size", Range::closed(1, 200), r.size);
      r.resolution = m.number_or("resolution", Range::closed(0.01, 0.5), r.resolution);
      r.wavelength = m.number_or("wavelength", Range::closed(2 * r.resolution, r.size), r.wavelength);
      r.octaves = static_cast<int>(m.has("octaves") ? m.integer("octaves", 1, 8) : r.octaves);
      r.persistence = m.number_or("persistence", Range::open_closed(0, 1), r.persistence);
      r.center_x = m.number_or("center_x", Range::closed(-1000, 1000), r.center_x);
      r.center_y = m.number_or("center_y", Range::closed(-1000, 1000), r.center_y);
      r.flat_radius = m.number_or("flat_radius", Range::closed(0, 0.5 * r.size), r.flat_radius);
      r.flat_blend = m.number_or("flat_blend", Range::open_closed(0, r.size), r.flat_blend);
      if (!m.has("wavelength") && r.wavelength < 2 * r.resolution) m.fail("resolution", "leaves the default wavelength below 2 samples");
      break;
    }
    case WorldKind::kPlanning: {
      PlanningTerrainParams& p = w.planning;
      p.unit = m.number_or("unit", Range::closed(0.1, 2), p.unit);
      p.resolution = m.number_or("resolution", Range::closed(0.01, 0.25), p.resolution);
      p.roughness = m.number_or("roughness", Range::closed(0, 0.05), p.roughness);
      if (m.has("seed")) p.seed = m.unsigned_integer("seed");
      break;
    }
    case WorldKind::kLadder: {
      LadderParams& l = w.ladder;
      l.distance = m.number_or("distance", Range::closed(0.3, 10), l.distance);
      l.rungs = static_cast<int>(m.has("rungs") ? m.integer("rungs", 1, 10) : l.rungs);
      l.rung_spacing = m.number_or("rung_spacing", Range::open_closed(0, 0.5), l.rung_spacing);
      l.rung_length = m.number_or("rung_length", Range::open_closed(0, 2), l.rung_length);
      l.rung_radius = m.number_or("rung_radius", Range::open_closed(0, 0.05), l.rung_radius);
      l.stile_width = m.number_or("stile_width", Range::open_closed(0, 0.1), l.stile_width);
      l.top_height = m.number_or("top_height", Range::closed((l.rungs - 1) * l.rung_spacing + 2 * l.rung_radius, 5),
                                 l.top_height);
      if (!m.has("top_height") && l.top_height < (l.rungs - 1) * l.rung_spacing + 2 * l.rung_radius) {
        m.fail(m.has("rungs") ? "rungs" : "rung_spacing", "the rungs do not fit under top_height " + fmt(l.top_height));
      }
      l.wall_gap = m.number_or("wall_gap", Range::open_closed(l.rung_radius + 0.5 * l.stile_width, 1), l.wall_gap);
      l.floor_depth = m.number_or("floor_depth", Range::closed(0.1, 20), l.floor_depth);
      l.floor_width = m.number_or("floor_width", Range::closed(l.rung_length, 20), l.floor_width);
      break;
    }
  }
  if (m.has("boxes")) {
    const YAML::Node& list = m.list("boxes");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = m.key_path("boxes") + "[" + std::to_string(i) + "]";
      const Map e = as_map(list[i], path, line_of(list[i], m.key_line("boxes")));
      e.allow({"box", "name", "pose", "appears_at"});
      BoxPlacement b = box(e);
      if (e.has("appears_at")) b.appears_at = e.number("appears_at", Range::closed(0, 3600));
      w.boxes.push_back(b);
    }
  }
  return w;
}

// The box of a world.boxes entry or an obstacle_appears event: `box` (catalogue name or inline
// {name, size}), optional `name`, required `pose`.
BoxPlacement Parser::box(const Map& e) const {
  BoxPlacement b;
  b.line = e.line();
  const Map::Entry& v = e.at("box");
  if (v.value.IsMap()) {
    const Map inline_box = e.map("box");
    inline_box.allow({"name", "size"});
    const YAML::Node& size = inline_box.list("size");
    if (size.size() != 3) inline_box.fail("size", "expected a list of 3 numbers [length, width, height], got " + std::to_string(size.size()));
    for (std::size_t k = 0; k < 3; ++k) {
      static const std::regex kNumber(R"([-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?)");
      if (!is_plain(size[k]) || !std::regex_match(size[k].Scalar(), kNumber)) {
        inline_box.fail("size", "expected a list of 3 numbers [length, width, height], got " + describe(size[k]) + " at " + std::to_string(k));
      }
      b.size[static_cast<int>(k)] = std::strtod(size[k].Scalar().c_str(), nullptr);
      if (!Range::open_closed(0, 10).contains(b.size[static_cast<int>(k)])) {
        inline_box.fail("size", size[k].Scalar() + " out of range (0, 10]");
      }
    }
    if (inline_box.has("name")) b.name = inline_box.string("name");
    else if (!e.has("name")) inline_box.missing("name");
  } else {
    const std::string cuboid = e.string("box");
    const CuboidSpec* spec = find_cuboid(cuboid);
    if (spec == nullptr) {
      std::vector<std::string> names;
      for (const CuboidSpec& c : sudden_obstacle_catalogue()) names.emplace_back(c.name);
      e.fail("box", "unknown cuboid \"" + cuboid + "\" (catalogue: " + join(names, ", ") + "; or an inline {name, size})");
    }
    b.cuboid = cuboid;
    b.size = spec->size;
    b.name = cuboid;
  }
  if (e.has("name")) b.name = e.string("name");
  if (b.name.empty()) e.fail(e.has("name") ? "name" : "box", "empty box name");
  pose(e.map("pose"), b);
  return b;
}

void Parser::pose(const Map& m, BoxPlacement& b) const {
  m.allow({"x", "y", "z", "yaw_deg"});
  b.x = m.number("x", Range::closed(-1000, 1000));
  b.y = m.number("y", Range::closed(-1000, 1000));
  b.z = m.number_opt("z", Range::closed(-100, 100));
  b.yaw = m.number_or("yaw_deg", Range::closed(-360, 360), 0.0) * kDeg;
}

StartPose Parser::start(const Map& m) const {
  m.allow({"x", "y", "z", "yaw_deg"});
  StartPose p;
  p.x = m.number_or("x", Range::closed(-1000, 1000), 0.0);
  p.y = m.number_or("y", Range::closed(-1000, 1000), 0.0);
  p.z = m.number_opt("z", Range::closed(-100, 100));
  p.yaw = m.number_or("yaw_deg", Range::closed(-360, 360), 0.0) * kDeg;
  return p;
}

Goal Parser::goal(const Map& m) const {
  m.allow({"x", "y", "z", "tolerance"});
  Goal g;
  g.x = m.number("x", Range::closed(-1000, 1000));
  g.y = m.number("y", Range::closed(-1000, 1000));
  g.z = m.number_opt("z", Range::closed(-100, 100));
  g.tolerance = m.number_or("tolerance", Range::open_closed(0, 10), g.tolerance);
  return g;
}

Event Parser::event(const Map& m, double duration) const {
  Event e;
  e.line = m.line();
  const std::string kind = m.choice("kind", kEventKinds, "event kind");
  const std::vector<std::string> all = concat(concat(kObstacleKeys, kInjuryKeys), kDropoutKeys);
  const std::vector<std::string>& own =
      kind == "obstacle_appears" ? kObstacleKeys : kind == "leg_injured" ? kInjuryKeys : kDropoutKeys;
  m.allow(concat({"at", "kind"}, own), "event kind " + kind, minus(all, own));
  e.at = m.number("at", Range::closed(0, duration));
  if (kind == "obstacle_appears") {
    ObstacleAppears o;
    o.box = box(m);
    o.box.appears_at = e.at;
    if (m.has("relative_to")) o.box.relative_to_robot = m.choice("relative_to", {"world", "robot"}, "placement frame") == "robot";
    if (o.box.relative_to_robot && o.box.z) {
      m.map("pose").fail("z", "not allowed with relative_to: robot (the box rests on the ground ahead of the robot)");
    }
    e.what = o;
  } else if (kind == "leg_injured") {
    LegInjured l;
    l.leg = m.choice("leg", scenario_legs(), "leg");
    const std::string mode = m.choice("mode", {"limp", "weak"}, "mode");
    l.mode = mode == "limp" ? InjuryKind::kLimp : InjuryKind::kWeak;
    if (l.mode == InjuryKind::kWeak) {
      l.factor = m.number("factor", Range::open(0, 1));
    } else if (m.has("factor")) {
      m.fail("factor", "only used with mode weak (a limp leg has no torque left)");
    }
    e.what = l;
  } else {
    SensorDropout d;
    d.sensor = m.choice("sensor", scenario_sensors(), "sensor");
    d.duration = m.number("duration", Range::open_closed(0, duration));
    e.what = d;
  }
  return e;
}

SuccessCriteria Parser::success(const Map& m, const Scenario& s) const {
  m.allow({"reach_goal", "max_time_to_goal", "no_fall", "min_distance", "max_heading_drift_deg"});
  SuccessCriteria c;
  if (m.has("reach_goal")) {
    c.reach_goal = m.boolean("reach_goal");
    if (c.reach_goal && !s.goal) m.fail("reach_goal", "needs a goal");
  }
  if (m.has("max_time_to_goal")) {
    c.max_time_to_goal = m.number("max_time_to_goal", Range::open_closed(0, s.duration));
    if (!s.goal) m.fail("max_time_to_goal", "needs a goal");
    c.reach_goal = true;
  }
  if (m.has("no_fall")) {
    const Map::Entry& v = m.at("no_fall");
    if (v.value.IsMap()) {
      const Map nf = m.map("no_fall");
      nf.allow({"min_base_height", "max_tilt_deg"});
      NoFall n;
      n.min_base_height = nf.number_or("min_base_height", Range::closed(0, 2), n.min_base_height);
      if (nf.has("max_tilt_deg")) n.max_tilt = nf.number("max_tilt_deg", Range::open_closed(0, 180)) * kDeg;
      c.no_fall = n;
    } else if (m.boolean("no_fall")) {
      NoFall n;
      n.max_tilt = 45 * kDeg;
      c.no_fall = n;
    }
  }
  c.min_distance = m.number_opt("min_distance", Range::closed(0, 10000));
  if (m.has("max_heading_drift_deg")) {
    c.max_heading_drift = m.number("max_heading_drift_deg", Range::open_closed(0, 180)) * kDeg;
  }
  return c;
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

ScenarioError::ScenarioError(std::string f, int l, std::string k, std::string p)
    : std::runtime_error(f + ":" + std::to_string(l) + ": " + k + ": " + p),
      file(std::move(f)), line(l), key(std::move(k)), problem(std::move(p)) {}

const char* to_string(WorldKind kind) {
  switch (kind) {
    case WorldKind::kFlat: return "flat";
    case WorldKind::kSlope: return "slope";
    case WorldKind::kRough: return "rough";
    case WorldKind::kPlanning: return "planning";
    case WorldKind::kLadder: return "ladder";
  }
  return "?";
}

double WalkingProvision::speed_stimulus_at(double t) const {
  return std::clamp(speed_stimulus + ramp * t, 0.0, max);
}

const char* to_string(InjuryKind mode) { return mode == InjuryKind::kLimp ? "limp" : "weak"; }

const char* kind_name(const Event& e) {
  if (std::holds_alternative<ObstacleAppears>(e.what)) return "obstacle_appears";
  if (std::holds_alternative<LegInjured>(e.what)) return "leg_injured";
  return "sensor_dropout";
}

const std::vector<std::string>& scenario_legs() {
  static const std::vector<std::string> legs = {"lf", "rf", "lh", "rh"};
  return legs;
}

const std::vector<std::string>& scenario_sensors() {
  static const std::vector<std::string> sensors = {"imu",     "tof",     "tof_0",   "tof_1",   "tof_2",
                                                   "tof_3",   "lrf",     "lrf_left", "lrf_right", "foot",
                                                   "lf_foot", "rf_foot", "lh_foot", "rh_foot", "encoders"};
  return sensors;
}

Scenario parse_scenario(const std::string& yaml, const std::string& file_name) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(yaml);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() || e.mark.line < 0 ? 1 : e.mark.line + 1;
    throw ScenarioError(file_name, line, "(yaml)", "syntax error: " + e.msg);
  }
  if (docs.size() > 1) {
    throw ScenarioError(file_name, line_of(docs[1], 1), "(yaml)",
                        "expected one YAML document, got " + std::to_string(docs.size()));
  }
  Parser p(file_name);
  return p.document(docs.empty() ? YAML::Node() : docs.front());
}

Scenario load_scenario(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(file, ec)) throw ScenarioError(file.string(), 0, "(file)", "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), file.string());
}

World build_world(const Scenario& s) {
  const WorldSpec& spec = s.world;
  World w;
  switch (spec.kind) {
    case WorldKind::kFlat: w = flat_world(); break;
    case WorldKind::kSlope: w = slope_world(spec.slope); break;
    case WorldKind::kRough: w = rough_world(spec.rough); break;
    case WorldKind::kPlanning: w = planning_world(spec.planning); break;
    case WorldKind::kLadder: w = ladder_world(spec.ladder); break;
  }
  w.name = s.name;
  w.ground.mu_static = spec.mu_static;
  w.ground.mu_dynamic = spec.mu_dynamic;
  const auto place = [&](const BoxPlacement& b) { return place_box(w, b, s.start.x, s.start.y, s.start.yaw); };
  for (const BoxPlacement& b : spec.boxes) w.boxes.push_back(place(b));
  for (const Event& e : s.events) {
    if (const auto* o = std::get_if<ObstacleAppears>(&e.what)) w.boxes.push_back(place(o->box));
  }
  validate(w);
  return w;
}

Box place_box(const World& world, const BoxPlacement& b, double base_x, double base_y, double base_yaw) {
  double x = b.x, y = b.y, yaw = b.yaw;
  if (b.relative_to_robot) {
    const double c = std::cos(base_yaw), s = std::sin(base_yaw);
    x = base_x + c * b.x - s * b.y;
    y = base_y + s * b.x + c * b.y;
    yaw = base_yaw + b.yaw;
  }
  if (b.z) {
    Box box;
    box.name = b.name;
    box.size = b.size;
    box.pose = Eigen::Translation3d(x, y, *b.z) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    box.appears_at = b.appears_at;
    return box;
  }
  return place_on_ground(world.ground, b.name, b.size, x, y, yaw, b.appears_at);
}

ScenarioOutcome evaluate(const Scenario& s, const World& w, const std::vector<BaseSample>& trajectory) {
  ScenarioOutcome o;
  const SuccessCriteria& c = s.success;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  o.min_base_height = trajectory.empty() ? nan : std::numeric_limits<double>::infinity();
  Eigen::Vector2d start(s.start.x, s.start.y);
  if (!trajectory.empty()) start = trajectory.front().position.head<2>();
  double previous_yaw = s.start.yaw;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const BaseSample& b = trajectory[i];
    if (i > 0) o.path_length += (b.position.head<2>() - trajectory[i - 1].position.head<2>()).norm();
    const Eigen::Matrix3d r = b.orientation.normalized().toRotationMatrix();
    const double yaw = std::atan2(r(1, 0), r(0, 0));
    o.max_heading_drift = std::max(o.max_heading_drift, std::abs(wrap(yaw - s.start.yaw)));
    if (i == 0) o.heading_change = wrap(yaw - s.start.yaw);
    else o.heading_change += wrap(yaw - previous_yaw);
    previous_yaw = yaw;
    const double tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0));
    o.max_tilt = std::max(o.max_tilt, tilt);
    const double support = support_height(w, b.position.x(), b.position.y(), b.t);
    const double height = b.position.z() - support;
    o.min_base_height = std::min(o.min_base_height, height);
    if (c.no_fall && !o.fell) {
      const bool low = height < c.no_fall->min_base_height;
      const bool tipped = c.no_fall->max_tilt && tilt > *c.no_fall->max_tilt;
      if (low || tipped) {
        o.fell = true;
        o.fall_time = b.t;
      }
    }
    if (s.goal && !o.reached_goal) {
      const double d = std::hypot(b.position.x() - s.goal->x, b.position.y() - s.goal->y);
      const bool level_ok = !s.goal->z || std::abs(support - *s.goal->z) <= 0.05;
      if (d <= s.goal->tolerance && level_ok && !o.fell) {
        o.reached_goal = true;
        o.time_to_goal = b.t;
      }
    }
  }
  if (!trajectory.empty()) {
    o.distance = (trajectory.back().position.head<2>() - start).norm();
    if (s.goal) o.final_goal_distance = std::hypot(trajectory.back().position.x() - s.goal->x, trajectory.back().position.y() - s.goal->y);
  }
  const auto failure = [&](const std::string& f) { o.failures.push_back(f); };
  if (trajectory.empty()) failure("trajectory: no samples");
  if (c.reach_goal && !o.reached_goal) {
    failure("reach_goal: not within " + fmt(s.goal->tolerance) + " m of the goal (" +
            fmt(o.final_goal_distance) + " m at the end)");
  }
  if (c.max_time_to_goal && o.reached_goal && *o.time_to_goal > *c.max_time_to_goal) {
    failure("max_time_to_goal: " + fmt(*o.time_to_goal) + " s > " + fmt(*c.max_time_to_goal) + " s");
  }
  if (c.no_fall && o.fell) failure("no_fall: fell at " + fmt(*o.fall_time) + " s");
  if (c.min_distance && o.distance < *c.min_distance) {
    failure("min_distance: " + fmt(o.distance) + " m < " + fmt(*c.min_distance) + " m");
  }
  if (c.max_heading_drift && o.max_heading_drift > *c.max_heading_drift) {
    failure("max_heading_drift: " + fmt(o.max_heading_drift / kDeg) + " deg > " + fmt(*c.max_heading_drift / kDeg) + " deg");
  }
  o.success = o.failures.empty();
  return o;
}

void reseed(Scenario& scenario, std::uint64_t seed) {
  scenario.seed = seed;
  if (scenario.world.kind == WorldKind::kRough && !scenario.world.rough_seed_given) scenario.world.rough.seed = seed;
}

}  // namespace felis::sim
