#include "felis/launch/stack.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <regex>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace felis::launch {

namespace fs = std::filesystem;

double restart_delay(const RestartSpec& spec, int attempt) {
  return std::min(spec.backoff_max_s, spec.backoff_initial_s * std::pow(2.0, std::max(attempt, 0)));
}

namespace {

class Parser {
 public:
  Parser(fs::path file, StackVariables vars) : file_(std::move(file)), vars_(std::move(vars)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& problem) const {
    const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 1;
    throw StackError(file_.string() + ":" + std::to_string(line) + ": " + key + ": " + problem);
  }

  std::string expand(const YAML::Node& node, const std::string& key, std::string s) const {
    static const std::regex var(R"(\$\{([a-z_]+)\})");
    std::smatch m;
    std::string out;
    while (std::regex_search(s, m, var)) {
      out += m.prefix();
      const auto name = m[1].str();
      if (name == "build_dir") out += vars_.build_dir.string();
      else if (name == "run_dir") out += vars_.run_dir.string();
      else if (name == "stack_dir") out += file_.parent_path().string();
      else fail(node, key, "unknown variable ${" + name + "} (known: build_dir, run_dir, stack_dir)");
      s = m.suffix();
    }
    return out + s;
  }

  std::string str(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a string");
    return expand(node, key, node.Scalar());
  }
  double number(const YAML::Node& node, const std::string& key, double lo, double hi) const {
    double v = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v))
      fail(node, key, "expected a number, got \"" + (node.IsScalar() ? node.Scalar() : std::string("a map or list")) + "\"");
    if (v < lo || v > hi) {
      std::ostringstream o;
      o << v << " out of range [" << lo << ", " << hi << "]";
      fail(node, key, o.str());
    }
    return v;
  }
  bool boolean(const YAML::Node& node, const std::string& key) const {
    bool v = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v)) fail(node, key, "expected true or false");
    return v;
  }
  std::vector<std::string> list(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence()) fail(node, key, "expected a list");
    std::vector<std::string> out;
    for (const auto& item : node) out.push_back(str(item, key));
    return out;
  }
  void only_keys(const YAML::Node& map, const std::string& where, const std::set<std::string>& allowed) const {
    for (const auto& kv : map) {
      const auto k = kv.first.Scalar();
      if (!allowed.count(k)) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        fail(kv.first, where.empty() ? k : where + "." + k, "unknown key (known: " + known + ")");
      }
    }
  }

  RestartSpec restart(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) fail(node, key, "expected a map");
    only_keys(node, key, {"policy", "max_restarts", "window_s", "backoff_initial_s", "backoff_max_s"});
    RestartSpec r;
    if (node["policy"]) {
      const auto p = str(node["policy"], key + ".policy");
      if (p == "never") r.policy = RestartPolicy::kNever;
      else if (p == "on-failure") r.policy = RestartPolicy::kOnFailure;
      else if (p == "always") r.policy = RestartPolicy::kAlways;
      else fail(node["policy"], key + ".policy", "expected never, on-failure or always, got \"" + p + "\"");
    }
    if (node["max_restarts"]) r.max_restarts = static_cast<int>(number(node["max_restarts"], key + ".max_restarts", 0, 1000));
    if (node["window_s"]) r.window_s = number(node["window_s"], key + ".window_s", 1, 86400);
    if (node["backoff_initial_s"]) r.backoff_initial_s = number(node["backoff_initial_s"], key + ".backoff_initial_s", 0, 60);
    if (node["backoff_max_s"]) r.backoff_max_s = number(node["backoff_max_s"], key + ".backoff_max_s", 0, 600);
    if (r.backoff_max_s < r.backoff_initial_s) fail(node, key + ".backoff_max_s", "smaller than backoff_initial_s");
    return r;
  }

  ServiceSpec service(const YAML::Node& node, std::size_t index) const {
    const std::string at = "services[" + std::to_string(index) + "]";
    if (!node.IsMap()) fail(node, at, "expected a map with name and executable");
    only_keys(node, at,
              {"name", "executable", "args", "config", "managed", "depends_on", "env", "log_level", "restart",
               "heartbeat_timeout_s", "stop_timeout_s", "ends_stack"});
    ServiceSpec s;
    s.line = node.Mark().line + 1;
    if (!node["name"]) fail(node, at, "missing required key 'name'");
    s.name = str(node["name"], at + ".name");
    static const std::regex name_re("[a-z][a-z0-9_]*");
    if (!std::regex_match(s.name, name_re))
      fail(node["name"], at + ".name", "\"" + s.name + "\" is not a node name ([a-z][a-z0-9_]*)");
    const std::string key = s.name;
    if (!node["executable"]) fail(node, key, "missing required key 'executable'");
    s.executable = str(node["executable"], key + ".executable");
    if (node["args"]) s.args = list(node["args"], key + ".args");
    if (node["config"]) {
      fs::path c = str(node["config"], key + ".config");
      if (c.is_relative()) c = file_.parent_path() / c;
      if (!fs::exists(c)) fail(node["config"], key + ".config", "no such file " + c.string());
      s.config = c;
    }
    if (node["managed"]) s.managed = boolean(node["managed"], key + ".managed");
    if (node["depends_on"]) s.depends_on = list(node["depends_on"], key + ".depends_on");
    if (node["env"]) {
      if (!node["env"].IsMap()) fail(node["env"], key + ".env", "expected a map of NAME: value");
      for (const auto& kv : node["env"]) s.env[kv.first.Scalar()] = str(kv.second, key + ".env." + kv.first.Scalar());
    }
    if (node["log_level"]) s.log_level = str(node["log_level"], key + ".log_level");
    if (node["restart"]) s.restart = restart(node["restart"], key + ".restart");
    if (node["heartbeat_timeout_s"])
      s.heartbeat_timeout_s = number(node["heartbeat_timeout_s"], key + ".heartbeat_timeout_s", 0.5, 600);
    if (node["stop_timeout_s"]) s.stop_timeout_s = number(node["stop_timeout_s"], key + ".stop_timeout_s", 0.1, 600);
    if (node["ends_stack"]) s.ends_stack = boolean(node["ends_stack"], key + ".ends_stack");
    return s;
  }

  Stack parse() const {
    YAML::Node root;
    try {
      root = YAML::LoadFile(file_.string());
    } catch (const YAML::BadFile&) {
      throw StackError(file_.string() + ": cannot open");
    } catch (const YAML::ParserException& e) {
      throw StackError(file_.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    }
    if (!root.IsMap()) fail(root, "(root)", "expected a map with name and services");
    only_keys(root, "", {"name", "search_paths", "services"});
    Stack st;
    st.file = file_;
    st.name = root["name"] ? str(root["name"], "name") : file_.stem().string();
    if (root["search_paths"])
      for (const auto& p : list(root["search_paths"], "search_paths")) {
        fs::path sp = p;
        st.search_paths.push_back(sp.is_relative() ? file_.parent_path() / sp : sp);
      }
    if (!root["services"] || !root["services"].IsSequence() || root["services"].size() == 0)
      fail(root["services"] ? root["services"] : root, "services", "expected a non-empty list of services");
    std::map<std::string, std::size_t> by_name;
    for (std::size_t i = 0; i < root["services"].size(); ++i) {
      auto s = service(root["services"][i], i);
      if (by_name.count(s.name))
        fail(root["services"][i]["name"], s.name, "declared twice (first on line " +
                                                      std::to_string(st.services[by_name[s.name]].line) + ")");
      by_name[s.name] = i;
      st.services.push_back(std::move(s));
    }
    for (std::size_t i = 0; i < st.services.size(); ++i)
      for (const auto& d : st.services[i].depends_on)
        if (!by_name.count(d))
          fail(root["services"][i]["depends_on"], st.services[i].name + ".depends_on", "unknown service '" + d + "'");
    // Depth-first topological order; a back edge is a cycle, reported with its path.
    std::vector<int> mark(st.services.size(), 0);
    std::vector<std::string> path;
    std::function<void(std::size_t)> visit = [&](std::size_t i) {
      if (mark[i] == 2) return;
      path.push_back(st.services[i].name);
      if (mark[i] == 1) {
        std::string cycle;
        for (const auto& n : path) cycle += (cycle.empty() ? "" : " -> ") + n;
        fail(root["services"][i], st.services[i].name + ".depends_on", "dependency cycle " + cycle);
      }
      mark[i] = 1;
      for (const auto& d : st.services[i].depends_on) visit(by_name[d]);
      mark[i] = 2;
      path.pop_back();
      st.start_order.push_back(i);
    };
    for (std::size_t i = 0; i < st.services.size(); ++i) visit(i);
    return st;
  }

 private:
  fs::path file_;
  StackVariables vars_;
};

}  // namespace

Stack load_stack(const fs::path& file, const StackVariables& vars) { return Parser(fs::absolute(file), vars).parse(); }

fs::path resolve_executable(const Stack& stack, const ServiceSpec& s) {
  const fs::path e = s.executable;
  auto runnable = [](const fs::path& p) { return fs::is_regular_file(p) && access(p.c_str(), X_OK) == 0; };
  if (e.has_parent_path()) {
    const auto p = e.is_relative() ? stack.file.parent_path() / e : e;
    if (runnable(p)) return p;
    throw StackError(stack.file.string() + ":" + std::to_string(s.line) + ": " + s.name + ".executable: " + p.string() +
                     " is not an executable file");
  }
  for (const auto& dir : stack.search_paths)
    if (runnable(dir / e)) return dir / e;
  if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    for (std::string dir; std::getline(ss, dir, ':');)
      if (!dir.empty() && runnable(fs::path(dir) / e)) return fs::path(dir) / e;
  }
  throw StackError(stack.file.string() + ":" + std::to_string(s.line) + ": " + s.name + ".executable: '" + s.executable +
                   "' not found in search_paths or PATH");
}

void override_params(Stack& stack, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const auto colon = o.find(':'), equals = o.find('=');
    if (colon == std::string::npos || colon == 0 || equals == std::string::npos || equals < colon + 2)
      throw StackError("--param " + o + ": expected SERVICE:KEY=VALUE");
    const std::string name = o.substr(0, colon);
    const auto it = std::find_if(stack.services.begin(), stack.services.end(),
                                 [&](const ServiceSpec& s) { return s.name == name; });
    if (it == stack.services.end()) {
      std::string known;
      for (const auto& s : stack.services) known += (known.empty() ? "" : ", ") + s.name;
      throw StackError("--param " + o + ": no service '" + name + "' in the stack (" + known + ")");
    }
    it->args.push_back("--param");
    it->args.push_back(o.substr(colon + 1));
  }
}

}  // namespace felis::launch
