#include "felis/robot/robot_description.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <yaml-cpp/yaml.h>

#ifndef FELIS_ROBOT_DESCRIPTION_DIR
#error "FELIS_ROBOT_DESCRIPTION_DIR must be defined by the build"
#endif

namespace felis::robot {

namespace {

std::string located(const std::string& file, int line, const std::string& key,
                    const std::string& problem) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  if (!key.empty()) s += key + ": ";
  return s + problem;
}

const char* kind_of(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Null: return "nothing";
    default: return "an undefined node";
  }
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

Eigen::Isometry3d make_pose(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  // URDF convention: fixed-axis roll about x, then pitch about y, then yaw about z.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = xyz;
  return t;
}

}  // namespace

DescriptionError::DescriptionError(std::string file_, int line_, std::string key_,
                                   std::string problem_)
    : std::runtime_error(located(file_, line_, key_, problem_)),
      file(std::move(file_)),
      line(line_),
      key(std::move(key_)),
      problem(std::move(problem_)) {}

// Walks the YAML tree with the schema in code: every map is checked for unknown, duplicate and
// missing keys, every value for type and range, then the cross references are resolved.
class DescriptionParser {
 public:
  explicit DescriptionParser(std::string file) : file_(std::move(file)) {}

  RobotDescription parse(const YAML::Node& root) {
    RobotDescription d;
    d.source_ = file_;
    expect_map(root, "");
    keys(root, "", {"schema", "name", "base_link", "servo_models", "links", "joints",
                    "contact_material", "contacts", "frames", "sensors", "postures"},
         {});
    const std::string schema = text(root, "", "schema");
    if (schema != "felis.robot/1") {
      fail(root["schema"], "schema", fmt::format("'{}' is not supported (expected felis.robot/1)",
                                                 schema));
    }
    d.name_ = text(root, "", "name");
    parse_servos(d, root["servo_models"]);
    parse_links(d, root["links"], text(root, "", "base_link"), root["base_link"]);
    parse_joints(d, root["joints"]);
    parse_material(d, root["contact_material"]);
    parse_contacts(d, root["contacts"]);
    parse_frames(d, root["frames"]);
    parse_sensors(d, root["sensors"]);
    parse_postures(d, root["postures"]);
    build_legs(d, root["joints"], root["contacts"]);
    return d;
  }

 private:
  std::string file_;

  // -- error reporting and primitive readers ----------------------------------------------------

  static int line_of(const YAML::Node& n) {
    if (!n.IsDefined()) return 0;
    const YAML::Mark m = n.Mark();
    return m.is_null() || m.line < 0 ? 0 : m.line + 1;
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key,
                         const std::string& problem) const {
    throw DescriptionError(file_, line_of(n), key, problem);
  }
  [[noreturn]] void fail_at(int line, const std::string& key, const std::string& problem) const {
    throw DescriptionError(file_, line, key, problem);
  }
  static std::string sub(const std::string& key, const std::string& name) {
    return key.empty() ? name : key + "." + name;
  }

  void expect_map(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) fail(n, key.empty() ? "(document)" : key,
                         fmt::format("expected a map, got {}", kind_of(n)));
  }

  // Checks that `map` has all `required` keys, only keys from required + optional, and no key
  // twice. An empty `required` and `optional` pair means "any keys" (name-keyed maps).
  void keys(const YAML::Node& map, const std::string& key,
            std::initializer_list<const char*> required,
            std::initializer_list<const char*> optional) const {
    expect_map(map, key);
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) fail(it->first, key, "keys must be scalars");
      const std::string k = it->first.Scalar();
      if (!seen.insert(k).second) fail(it->first, sub(key, k), "given twice");
      const bool known =
          std::any_of(required.begin(), required.end(), [&](const char* r) { return k == r; }) ||
          std::any_of(optional.begin(), optional.end(), [&](const char* o) { return k == o; });
      if (!known) {
        std::vector<std::string> all(required.begin(), required.end());
        all.insert(all.end(), optional.begin(), optional.end());
        fail(it->first, sub(key, k), fmt::format("unknown key (expected one of: {})", join(all)));
      }
    }
    for (const char* r : required) {
      if (!seen.count(r)) fail(map, sub(key, r), "missing");
    }
  }
  // For maps keyed by names: rejects duplicate names, returns them in file order.
  std::vector<std::pair<std::string, YAML::Node>> named(const YAML::Node& map,
                                                        const std::string& key) const {
    expect_map(map, key);
    std::vector<std::pair<std::string, YAML::Node>> out;
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) fail(it->first, key, "keys must be scalars");
      const std::string k = it->first.Scalar();
      if (k.empty()) fail(it->first, key, "empty name");
      if (!seen.insert(k).second) fail(it->first, sub(key, k), "given twice");
      out.emplace_back(k, it->second);
      // Keep the key's line for messages about the entry as a whole.
      key_lines_[sub(key, k)] = line_of(it->first);
    }
    return out;
  }
  int key_line(const std::string& key) const {
    const auto it = key_lines_.find(key);
    return it == key_lines_.end() ? 0 : it->second;
  }
  mutable std::map<std::string, int> key_lines_;

  std::string text(const YAML::Node& map, const std::string& key, const char* name) const {
    const YAML::Node n = map[name];
    if (!n.IsScalar()) fail(n.IsDefined() ? n : map, sub(key, name),
                            fmt::format("expected a string, got {}", kind_of(n)));
    return n.Scalar();
  }
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, fmt::format("expected a number, got {}", kind_of(n)));
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, fmt::format("expected a number, got '{}'", n.Scalar()));
    }
    if (!std::isfinite(v)) fail(n, key, fmt::format("{} is not a finite number", n.Scalar()));
    return v;
  }
  double number(const YAML::Node& map, const std::string& key, const char* name, double lo,
                double hi, bool lo_open = false) const {
    const YAML::Node n = map[name];
    const std::string k = sub(key, name);
    const double v = number(n, k);
    if ((lo_open ? v <= lo : v < lo) || v > hi) {
      fail(n, k, fmt::format("{} out of range {}{}, {}]", v, lo_open ? "(" : "[", lo, hi));
    }
    return v;
  }
  int integer(const YAML::Node& map, const std::string& key, const char* name, int lo,
              int hi) const {
    const YAML::Node n = map[name];
    const std::string k = sub(key, name);
    if (!n.IsScalar()) fail(n.IsDefined() ? n : map, k,
                            fmt::format("expected an integer, got {}", kind_of(n)));
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail(n, k, fmt::format("expected an integer, got '{}'", n.Scalar()));
    }
    if (v < lo || v > hi) fail(n, k, fmt::format("{} out of range [{}, {}]", v, lo, hi));
    return static_cast<int>(v);
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& key, std::size_t size) const {
    if (!n.IsSequence() || n.size() != size) {
      fail(n, key, fmt::format("expected a list of {} numbers, got {}", size,
                               n.IsSequence() ? fmt::format("{} entries", n.size())
                                              : std::string(kind_of(n))));
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < size; ++i) v.push_back(number(n[i], fmt::format("{}[{}]", key, i)));
    return v;
  }
  Eigen::Vector3d vec3(const YAML::Node& map, const std::string& key, const char* name) const {
    const auto v = numbers(map[name], sub(key, name), 3);
    return {v[0], v[1], v[2]};
  }
  Eigen::Vector3d unit3(const YAML::Node& map, const std::string& key, const char* name) const {
    const Eigen::Vector3d v = vec3(map, key, name);
    if (std::abs(v.norm() - 1.0) > 1e-6) {
      fail(map[name], sub(key, name), fmt::format("not a unit vector (norm {:.6g})", v.norm()));
    }
    return v;
  }
  Eigen::Isometry3d pose(const YAML::Node& map, const std::string& key) const {
    return make_pose(vec3(map, key, "xyz"), vec3(map, key, "rpy"));
  }
  template <typename Enum>
  Enum choice(const YAML::Node& map, const std::string& key, const char* name,
              std::initializer_list<std::pair<const char*, Enum>> options) const {
    const std::string v = text(map, key, name);
    std::vector<std::string> names;
    for (const auto& [n, e] : options) {
      if (v == n) return e;
      names.emplace_back(n);
    }
    fail(map[name], sub(key, name), fmt::format("'{}' is not one of: {}", v, join(names)));
  }

  // -- sections -----------------------------------------------------------------------------------

  void parse_servos(RobotDescription& d, const YAML::Node& map) {
    for (const auto& [name, n] : named(map, "servo_models")) {
      const std::string k = "servo_models." + name;
      keys(n, k,
           {"stall_torque", "stall_current", "no_load_speed", "voltage", "gear_ratio",
            "rotor_inertia", "viscous_friction", "coulomb_friction", "mass", "resolution",
            "pwm_limit", "position_p_gain", "position_i_gain", "position_d_gain"},
           {"reference"});
      ServoModel s;
      s.name = name;
      s.stall_torque = number(n, k, "stall_torque", 0, 1e3, true);
      s.stall_current = number(n, k, "stall_current", 0, 1e3, true);
      s.no_load_speed = number(n, k, "no_load_speed", 0, 1e3, true);
      s.voltage = number(n, k, "voltage", 0, 100, true);
      s.gear_ratio = number(n, k, "gear_ratio", 0, 1e5, true);
      s.rotor_inertia = number(n, k, "rotor_inertia", 0, 10);
      s.viscous_friction = number(n, k, "viscous_friction", 0, 100);
      s.coulomb_friction = number(n, k, "coulomb_friction", 0, s.stall_torque);
      s.mass = number(n, k, "mass", 0, 100, true);
      s.resolution = integer(n, k, "resolution", 2, 1 << 20);
      s.pwm_limit = integer(n, k, "pwm_limit", 1, 1 << 16);
      s.position_p_gain = integer(n, k, "position_p_gain", 0, 16383);
      s.position_i_gain = integer(n, k, "position_i_gain", 0, 16383);
      s.position_d_gain = integer(n, k, "position_d_gain", 0, 16383);
      if (n["reference"]) s.reference = text(n, k, "reference");
      d.servos_.push_back(std::move(s));
    }
    if (d.servos_.empty()) fail(map, "servo_models", "no servo model given");
  }

  Eigen::Matrix3d inertia(const YAML::Node& n, const std::string& k, double mass) const {
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    if (n.IsMap()) {
      keys(n, k, {"box"}, {});
      const auto b = numbers(n["box"], k + ".box", 3);
      for (int i = 0; i < 3; ++i) {
        if (b[i] <= 0) fail(n["box"][i], fmt::format("{}.box[{}]", k, i), "must be > 0");
      }
      I.diagonal() << mass / 12 * (b[1] * b[1] + b[2] * b[2]),
          mass / 12 * (b[0] * b[0] + b[2] * b[2]), mass / 12 * (b[0] * b[0] + b[1] * b[1]);
      return I;
    }
    const auto v = numbers(n, k, 6);  // ixx iyy izz ixy ixz iyz
    I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    const Eigen::Vector3d p = eig.eigenvalues();
    if (p.minCoeff() <= 0) fail(n, k, "not positive definite");
    if (p[0] + p[1] < p[2] * (1 - 1e-9)) {
      fail(n, k, "violates the triangle inequality (no rigid body has these moments)");
    }
    return I;
  }

  void parse_links(RobotDescription& d, const YAML::Node& map, const std::string& base,
                   const YAML::Node& base_node) {
    for (const auto& [name, n] : named(map, "links")) {
      const std::string k = "links." + name;
      keys(n, k, {"mass", "com", "inertia"}, {"box"});
      Link l;
      l.name = name;
      l.inertial.mass = number(n, k, "mass", 0, 1e3, true);
      l.inertial.com = vec3(n, k, "com");
      l.inertial.inertia = inertia(n["inertia"], k + ".inertia", l.inertial.mass);
      if (n["box"]) l.box = vec3(n, k, "box");
      d.links_.push_back(std::move(l));
    }
    const auto base_it = std::find_if(d.links_.begin(), d.links_.end(),
                                      [&](const Link& l) { return l.name == base; });
    if (base_it == d.links_.end()) fail(base_node, "base_link", fmt::format("no link '{}'", base));
    std::rotate(d.links_.begin(), base_it, base_it + 1);  // the base is link 0
    for (std::size_t i = 0; i < d.links_.size(); ++i) {
      d.link_by_name_[d.links_[i].name] = static_cast<int>(i);
    }
  }

  void parse_joints(RobotDescription& d, const YAML::Node& map) {
    std::set<int> ids;
    for (const auto& [name, n] : named(map, "joints")) {
      const std::string k = "joints." + name;
      keys(n, k, {"parent", "child", "origin", "axis", "limits", "servo", "dynamixel", "group"}, {});
      Joint j;
      j.name = name;
      j.parent = text(n, k, "parent");
      j.child = text(n, k, "child");
      const auto pl = d.find_link(j.parent);
      if (!pl) fail(n["parent"], k + ".parent", fmt::format("no link '{}'", j.parent));
      const auto cl = d.find_link(j.child);
      if (!cl) fail(n["child"], k + ".child", fmt::format("no link '{}'", j.child));
      if (*cl == 0) fail(n["child"], k + ".child", "the base link cannot be moved by a joint");
      if (d.links_[*cl].parent_joint >= 0) {
        fail(n["child"], k + ".child",
             fmt::format("link '{}' is already moved by joint '{}'", j.child,
                         d.joints_[d.links_[*cl].parent_joint].name));
      }
      if (*pl != 0 && d.links_[*pl].parent_joint < 0) {
        fail(n["parent"], k + ".parent",
             fmt::format("link '{}' is not the base and no earlier joint moves it (list joints "
                         "parent before child)", j.parent));
      }
      j.parent_link = *pl;
      j.child_link = *cl;
      keys(n["origin"], k + ".origin", {"xyz", "rpy"}, {});
      j.origin = pose(n["origin"], k + ".origin");
      j.axis = unit3(n, k, "axis");
      const auto lim = numbers(n["limits"], k + ".limits", 2);
      if (!(lim[0] < lim[1])) fail(n["limits"], k + ".limits", "lower limit must be < upper limit");
      if (lim[0] < -2 * M_PI || lim[1] > 2 * M_PI) {
        fail(n["limits"], k + ".limits", "limits must lie within [-2 pi, 2 pi]");
      }
      j.limits = {lim[0], lim[1]};
      j.servo = text(n, k, "servo");
      const auto s = std::find_if(d.servos_.begin(), d.servos_.end(),
                                  [&](const ServoModel& m) { return m.name == j.servo; });
      if (s == d.servos_.end()) {
        fail(n["servo"], k + ".servo", fmt::format("no servo model '{}'", j.servo));
      }
      j.servo_model = static_cast<int>(s - d.servos_.begin());
      const YAML::Node dx = n["dynamixel"];
      keys(dx, k + ".dynamixel", {"id", "direction", "offset"}, {});
      j.dynamixel.id = integer(dx, k + ".dynamixel", "id", 1, 252);
      if (!ids.insert(j.dynamixel.id).second) {
        fail(dx["id"], k + ".dynamixel.id", fmt::format("id {} is used twice", j.dynamixel.id));
      }
      j.dynamixel.direction = integer(dx, k + ".dynamixel", "direction", -1, 1);
      if (j.dynamixel.direction == 0) fail(dx["direction"], k + ".dynamixel.direction", "must be 1 or -1");
      j.dynamixel.offset = number(dx, k + ".dynamixel", "offset", -2 * M_PI, 2 * M_PI);
      j.group = choice<JointGroup>(n, k, "group",
                                   {{"leg", JointGroup::kLeg}, {"claw", JointGroup::kClaw},
                                    {"neck", JointGroup::kNeck}, {"lrf_tilt", JointGroup::kLrfTilt}});
      d.links_[*cl].parent_joint = static_cast<int>(d.joints_.size());
      d.joint_by_name_[name] = static_cast<int>(d.joints_.size());
      d.joints_.push_back(std::move(j));
    }
    for (const Link& l : d.links_) {
      if (&l != &d.links_[0] && l.parent_joint < 0) {
        fail(map, "joints", fmt::format("link '{}' is not moved by any joint (every link but the "
                                        "base needs one)", l.name));
      }
    }
  }

  void parse_material(RobotDescription& d, const YAML::Node& n) {
    const std::string k = "contact_material";
    keys(n, k, {"stiffness", "exponent", "dissipation", "tangential_stiffness",
                "tangential_damping"}, {});
    d.material_.stiffness = number(n, k, "stiffness", 0, 1e12, true);
    d.material_.exponent = number(n, k, "exponent", 1, 2);
    d.material_.dissipation = number(n, k, "dissipation", 0, 100);
    d.material_.tangential_stiffness = number(n, k, "tangential_stiffness", 0, 1e9, true);
    d.material_.tangential_damping = number(n, k, "tangential_damping", 0, 1e6);
  }

  void parse_contacts(RobotDescription& d, const YAML::Node& map) {
    for (const auto& [name, n] : named(map, "contacts")) {
      const std::string k = "contacts." + name;
      keys(n, k, {"link", "center", "radius", "role"}, {});
      ContactSphere c;
      c.name = name;
      c.link = text(n, k, "link");
      const auto li = d.find_link(c.link);
      if (!li) fail(n["link"], k + ".link", fmt::format("no link '{}'", c.link));
      c.link_index = *li;
      c.center = vec3(n, k, "center");
      c.radius = number(n, k, "radius", 0, 1, true);
      c.role = choice<ContactRole>(n, k, "role",
                                   {{"foot", ContactRole::kFoot}, {"hook", ContactRole::kHook},
                                    {"claw", ContactRole::kClaw}, {"body", ContactRole::kBody}});
      d.contact_by_name_[name] = static_cast<int>(d.contacts_.size());
      d.contacts_.push_back(std::move(c));
    }
  }

  bool is_link_or_frame(const RobotDescription& d, const std::string& name) const {
    return d.find_link(name) ||
           std::any_of(d.frames_.begin(), d.frames_.end(),
                       [&](const Frame& f) { return f.name == name; });
  }
  void check_parent(const RobotDescription& d, const YAML::Node& n, const std::string& k,
                    const std::string& parent) const {
    if (!is_link_or_frame(d, parent)) {
      fail(n["parent"], k + ".parent",
           fmt::format("no link or frame '{}' (frames must be declared before use)", parent));
    }
  }

  void parse_frames(RobotDescription& d, const YAML::Node& map) {
    for (const auto& [name, n] : named(map, "frames")) {
      const std::string k = "frames." + name;
      keys(n, k, {"parent", "xyz", "rpy"}, {});
      if (d.find_link(name)) fail_at(key_line(k), k, "a link has the same name");
      Frame f;
      f.name = name;
      f.parent = text(n, k, "parent");
      check_parent(d, n, k, f.parent);
      f.pose = pose(n, k);
      d.frames_.push_back(std::move(f));
    }
  }

  void parse_sensors(RobotDescription& d, const YAML::Node& s) {
    keys(s, "sensors", {"imu", "tof", "tof_model", "lrf", "lrf_model", "feet"}, {});
    {
      const YAML::Node n = s["imu"];
      const std::string k = "sensors.imu";
      keys(n, k, {"parent", "xyz", "rpy", "rate", "model"}, {});
      d.imu_.name = "imu";
      d.imu_.parent = text(n, k, "parent");
      check_parent(d, n, k, d.imu_.parent);
      d.imu_.pose = pose(n, k);
      d.imu_.rate = number(n, k, "rate", 0, 1e5, true);
      d.imu_.model = text(n, k, "model");
    }
    TofSensor tof_model;
    {
      const YAML::Node n = s["tof_model"];
      const std::string k = "sensors.tof_model";
      keys(n, k, {"model", "width", "height", "fov_width", "fov_height", "range", "max_rate"}, {});
      tof_model.model = text(n, k, "model");
      tof_model.width = integer(n, k, "width", 1, 1 << 14);
      tof_model.height = integer(n, k, "height", 1, 1 << 14);
      tof_model.fov_width = number(n, k, "fov_width", 0, M_PI, true);
      tof_model.fov_height = number(n, k, "fov_height", 0, M_PI, true);
      const auto r = numbers(n["range"], k + ".range", 2);
      if (!(r[0] > 0 && r[0] < r[1])) fail(n["range"], k + ".range", "need 0 < min < max");
      tof_model.range_min = r[0];
      tof_model.range_max = r[1];
      tof_model.max_rate = number(n, k, "max_rate", 0, 1e4, true);
    }
    for (const auto& [name, n] : named(s["tof"], "sensors.tof")) {
      const std::string k = "sensors.tof." + name;
      keys(n, k, {"parent", "xyz", "rpy"}, {});
      TofSensor t = tof_model;
      t.name = name;
      t.parent = text(n, k, "parent");
      check_parent(d, n, k, t.parent);
      t.pose = pose(n, k);
      d.tofs_.push_back(std::move(t));
    }
    LrfSensor lrf_model;
    {
      const YAML::Node n = s["lrf_model"];
      const std::string k = "sensors.lrf_model";
      keys(n, k, {"model", "fov", "steps", "range", "scan_period"}, {});
      lrf_model.model = text(n, k, "model");
      lrf_model.fov = number(n, k, "fov", 0, 2 * M_PI, true);
      lrf_model.steps = integer(n, k, "steps", 2, 1 << 16);
      const auto r = numbers(n["range"], k + ".range", 2);
      if (!(r[0] > 0 && r[0] < r[1])) fail(n["range"], k + ".range", "need 0 < min < max");
      lrf_model.range_min = r[0];
      lrf_model.range_max = r[1];
      lrf_model.scan_period = number(n, k, "scan_period", 0, 10, true);
    }
    for (const auto& [name, n] : named(s["lrf"], "sensors.lrf")) {
      const std::string k = "sensors.lrf." + name;
      keys(n, k, {"parent", "xyz", "rpy", "tilt_joint"}, {});
      LrfSensor l = lrf_model;
      l.name = name;
      l.parent = text(n, k, "parent");
      check_parent(d, n, k, l.parent);
      l.pose = pose(n, k);
      l.tilt_joint = text(n, k, "tilt_joint");
      const auto tj = d.find_joint(l.tilt_joint);
      if (!tj || d.joints_[*tj].group != JointGroup::kLrfTilt) {
        fail(n["tilt_joint"], k + ".tilt_joint", fmt::format("no lrf_tilt joint '{}'", l.tilt_joint));
      }
      d.lrfs_.push_back(std::move(l));
    }
    for (const auto& [name, n] : named(s["feet"], "sensors.feet")) {
      const std::string k = "sensors.feet." + name;
      keys(n, k, {"contact", "axis", "touch_center", "touch_radius"}, {});
      FootSensor f;
      f.name = name;
      f.contact = text(n, k, "contact");
      const auto it = d.contact_by_name_.find(f.contact);
      if (it == d.contact_by_name_.end() || d.contacts_[it->second].role != ContactRole::kFoot) {
        fail(n["contact"], k + ".contact", fmt::format("no foot contact '{}'", f.contact));
      }
      f.contact_index = it->second;
      f.axis = unit3(n, k, "axis");
      f.touch_center = vec3(n, k, "touch_center");
      f.touch_radius = number(n, k, "touch_radius", 0, 1, true);
      d.feet_.push_back(std::move(f));
    }
  }

  void parse_postures(RobotDescription& d, const YAML::Node& map) {
    for (const auto& [name, n] : named(map, "postures")) {
      const std::string k = "postures." + name;
      Posture p;
      p.name = name;
      p.positions.assign(d.joints_.size(), 0.0);
      if (!n.IsNull()) {
        for (const auto& [joint, v] : named(n, k)) {
          const auto j = d.find_joint(joint);
          if (!j) fail_at(key_line(k + "." + joint), k + "." + joint, "no such joint");
          const double q = number(v, k + "." + joint);
          const JointLimits& lim = d.joints_[*j].limits;
          if (q < lim.lower || q > lim.upper) {
            fail(v, k + "." + joint,
                 fmt::format("{} outside the joint limits [{}, {}]", q, lim.lower, lim.upper));
          }
          p.positions[*j] = q;
        }
      }
      d.postures_.push_back(std::move(p));
    }
  }

  void build_legs(RobotDescription& d, const YAML::Node& joints, const YAML::Node& contacts) {
    for (const char* leg : {"lf", "rf", "lh", "rh"}) {
      Leg l;
      l.name = leg;
      l.left = leg[0] == 'l';
      l.fore = leg[1] == 'f';
      auto need = [&](const char* role, JointGroup group) {
        const std::string n = std::string(leg) + "_" + role;
        const auto j = d.find_joint(n);
        if (!j) fail(joints, "joints", fmt::format("leg '{}' has no joint '{}'", leg, n));
        if (d.joints_[*j].group != group) {
          fail_at(key_line("joints." + n), "joints." + n + ".group",
                  fmt::format("must be '{}' for a leg's {} joint", to_string(group), role));
        }
        return *j;
      };
      l.hip_y = need("hip_y", JointGroup::kLeg);
      l.hip_x = need("hip_x", JointGroup::kLeg);
      l.hip_z = need("hip_z", JointGroup::kLeg);
      l.knee = need("knee", JointGroup::kLeg);
      l.claw = need("claw", JointGroup::kClaw);
      const std::string foot = std::string(leg) + "_foot";
      const auto fc = d.contact_by_name_.find(foot);
      if (fc == d.contact_by_name_.end()) {
        fail(contacts, "contacts", fmt::format("leg '{}' has no foot contact '{}'", leg, foot));
      }
      if (d.contacts_[fc->second].link_index != d.joints_[l.knee].child_link) {
        fail_at(key_line("contacts." + foot), "contacts." + foot + ".link",
                fmt::format("a foot must sit on the link moved by '{}'", d.joints_[l.knee].name));
      }
      l.foot = fc->second;
      for (std::size_t i = 0; i < d.feet_.size(); ++i) {
        if (d.feet_[i].contact_index == l.foot) l.foot_sensor = static_cast<int>(i);
      }
      if (l.foot_sensor < 0) {
        fail_at(0, "sensors.feet", fmt::format("no foot sensor for contact '{}'", foot));
      }
      d.legs_.push_back(l);
    }
  }
};

// -------------------------------------------------------------------------------------------------
// RobotDescription

std::optional<int> RobotDescription::find_joint(const std::string& name) const {
  const auto it = joint_by_name_.find(name);
  if (it == joint_by_name_.end()) return std::nullopt;
  return it->second;
}

int RobotDescription::joint_index(const std::string& name) const {
  const auto j = find_joint(name);
  if (!j) throw std::out_of_range(fmt::format("robot '{}': no joint '{}'", name_, name));
  return *j;
}

std::optional<int> RobotDescription::find_link(const std::string& name) const {
  const auto it = link_by_name_.find(name);
  if (it == link_by_name_.end()) return std::nullopt;
  return it->second;
}

int RobotDescription::link_index(const std::string& name) const {
  const auto l = find_link(name);
  if (!l) throw std::out_of_range(fmt::format("robot '{}': no link '{}'", name_, name));
  return *l;
}

int RobotDescription::contact_index(const std::string& name) const {
  const auto it = contact_by_name_.find(name);
  if (it == contact_by_name_.end()) {
    throw std::out_of_range(fmt::format("robot '{}': no contact '{}'", name_, name));
  }
  return it->second;
}

const Leg& RobotDescription::leg(const std::string& name) const {
  for (const Leg& l : legs_) {
    if (l.name == name) return l;
  }
  throw std::out_of_range(fmt::format("robot '{}': no leg '{}' (legs: lf, rf, lh, rh)", name_, name));
}

const Posture& RobotDescription::posture(const std::string& name) const {
  for (const Posture& p : postures_) {
    if (p.name == name) return p;
  }
  throw std::out_of_range(fmt::format("robot '{}': no posture '{}'", name_, name));
}

std::pair<int, Eigen::Isometry3d> RobotDescription::resolve_frame(const std::string& name) const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string current = name;
  for (std::size_t guard = 0; guard <= frames_.size(); ++guard) {
    if (const auto l = find_link(current)) return {*l, pose};
    const auto f = std::find_if(frames_.begin(), frames_.end(),
                                [&](const Frame& fr) { return fr.name == current; });
    if (f == frames_.end()) break;
    pose = f->pose * pose;
    current = f->parent;
  }
  throw std::out_of_range(fmt::format("robot '{}': no link or frame '{}'", name_, name));
}

double RobotDescription::total_mass() const {
  double m = 0;
  for (const Link& l : links_) m += l.inertial.mass;
  return m;
}

const char* to_string(JointGroup group) {
  switch (group) {
    case JointGroup::kLeg: return "leg";
    case JointGroup::kClaw: return "claw";
    case JointGroup::kNeck: return "neck";
    case JointGroup::kLrfTilt: return "lrf_tilt";
  }
  return "?";
}

const char* to_string(ContactRole role) {
  switch (role) {
    case ContactRole::kFoot: return "foot";
    case ContactRole::kHook: return "hook";
    case ContactRole::kClaw: return "claw";
    case ContactRole::kBody: return "body";
  }
  return "?";
}

// -------------------------------------------------------------------------------------------------
// Loading

RobotDescription parse_robot_description(const std::string& yaml_text,
                                         const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw DescriptionError(source_name, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  return DescriptionParser(source_name).parse(root);
}

RobotDescription load_robot_description(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DescriptionError(path, 0, "", "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_robot_description(text.str(), path);
}

std::string default_robot_description_path() {
  if (const char* env = std::getenv("FELIS_ROBOT_DESCRIPTION"); env != nullptr && *env != '\0') {
    return env;
  }
  return std::string(FELIS_ROBOT_DESCRIPTION_DIR) + "/felis_cat.yaml";
}

RobotDescription load_default_robot_description() {
  return load_robot_description(default_robot_description_path());
}

}  // namespace felis::robot
