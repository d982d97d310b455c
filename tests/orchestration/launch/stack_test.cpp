#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "felis/launch/stack.h"

using namespace felis::launch;
namespace fs = std::filesystem;

namespace {

fs::path write(const std::string& name, const std::string& text) {
  const auto dir = fs::temp_directory_path() / ("felis_stack_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::string error_of(const fs::path& f) {
  try {
    load_stack(f, {"/b", "/r"});
  } catch (const StackError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(StackFile, StartOrderPutsDependenciesFirstAndKeepsDeclarationOrderOtherwise) {
  const auto f = write("order.yaml", R"(name: s
services:
  - {name: planner, executable: /bin/true, depends_on: [map, pose]}
  - {name: map, executable: /bin/true, depends_on: [pose]}
  - {name: pose, executable: /bin/true}
  - {name: logger, executable: /bin/true, managed: false}
)");
  const auto s = load_stack(f, {"/b", "/r"});
  std::vector<std::string> order;
  for (auto i : s.start_order) order.push_back(s.services[i].name);
  EXPECT_EQ(order, (std::vector<std::string>{"pose", "map", "planner", "logger"}));
  EXPECT_FALSE(s.services[3].managed);
}

TEST(StackFile, VariablesExpandInStrings) {
  const auto f = write("vars.yaml", R"(services:
  - name: rec
    executable: "${build_dir}/felis"
    args: [record, -o, "${run_dir}/x.mcap"]
)");
  const auto s = load_stack(f, {"/opt/felis", "/var/run1"});
  EXPECT_EQ(s.services[0].executable, "/opt/felis/felis");
  EXPECT_EQ(s.services[0].args[2], "/var/run1/x.mcap");
  EXPECT_EQ(s.name, "vars");
}

// `felis launch --param sim:seed=301`: the service's args end with the override, after the stack
// file's own --param (so that it wins); a bad entry or an unknown service is refused by name.
TEST(StackFile, ParamOverridesGoToTheirServiceAfterItsOwnArgs) {
  const auto f = write("override.yaml", R"(services:
  - {name: sim, executable: /bin/true, args: [--param, "scenario=a.yaml"]}
  - {name: planner, executable: /bin/true}
)");
  auto s = load_stack(f, {"/b", "/r"});
  override_params(s, {"sim:seed=301", "planner:map_file=/r/map.txt", "sim:scenario=b.yaml"});
  EXPECT_EQ(s.services[0].args, (std::vector<std::string>{"--param", "scenario=a.yaml", "--param", "seed=301", "--param",
                                                          "scenario=b.yaml"}));
  EXPECT_EQ(s.services[1].args, (std::vector<std::string>{"--param", "map_file=/r/map.txt"}));
  const auto refused = [&](const std::string& o) {
    try {
      override_params(s, {o});
    } catch (const StackError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refused("nosuch:seed=1"), "--param nosuch:seed=1: no service 'nosuch' in the stack (sim, planner)");
  EXPECT_EQ(refused("sim-seed=1"), "--param sim-seed=1: expected SERVICE:KEY=VALUE");
  EXPECT_EQ(refused("sim:=1"), "--param sim:=1: expected SERVICE:KEY=VALUE");
  EXPECT_EQ(refused(":seed=1"), "--param :seed=1: expected SERVICE:KEY=VALUE");
}

TEST(StackFile, BadFilesAreRefusedWithFileLineAndKey) {
  EXPECT_EQ(error_of(write("a.yaml", "services:\n  - {name: a, executable: /bin/true, restrat: {}}\n")),
            write("a.yaml", "services:\n  - {name: a, executable: /bin/true, restrat: {}}\n").string() +
                ":2: services[0].restrat: unknown key (known: args, config, depends_on, ends_stack, env, executable, "
                "heartbeat_timeout_s, log_level, managed, name, restart, stop_timeout_s)");
  const auto b = write("b.yaml", "services:\n  - name: a\n    executable: /bin/true\n    depends_on: [ghost]\n");
  EXPECT_EQ(error_of(b), b.string() + ":4: a.depends_on: unknown service 'ghost'");
  const auto c = write("c.yaml",
                       "services:\n  - {name: a, executable: x, depends_on: [b]}\n  - {name: b, executable: x, depends_on: [a]}\n");
  EXPECT_NE(error_of(c).find("dependency cycle a -> b -> a"), std::string::npos) << error_of(c);
  const auto d = write("d.yaml", "services:\n  - name: a\n    executable: x\n    restart: {policy: sometimes}\n");
  EXPECT_EQ(error_of(d), d.string() + ":4: a.restart.policy: expected never, on-failure or always, got \"sometimes\"");
  const auto e = write("e.yaml", "services:\n  - {name: a, executable: x}\n  - {name: a, executable: y}\n");
  EXPECT_EQ(error_of(e), e.string() + ":3: a: declared twice (first on line 2)");
  const auto g = write("g.yaml", "services:\n  - {name: a, executable: x, heartbeat_timeout_s: 0}\n");
  EXPECT_EQ(error_of(g), g.string() + ":2: a.heartbeat_timeout_s: 0 out of range [0.5, 600]");
  const auto h = write("h.yaml", "services: [\n");
  EXPECT_NE(error_of(h).find(":2: YAML syntax error"), std::string::npos) << error_of(h);
  EXPECT_EQ(error_of("/nonexistent/stack.yaml"), "/nonexistent/stack.yaml: cannot open");
}

TEST(StackFile, MissingExecutableIsNamedWithItsService) {
  const auto f = write("exe.yaml", "services:\n  - {name: ghost_node, executable: no_such_binary_felis}\n");
  const auto s = load_stack(f, {"/b", "/r"});
  try {
    resolve_executable(s, s.services[0]);
    FAIL() << "resolved a missing executable";
  } catch (const StackError& e) {
    EXPECT_EQ(std::string(e.what()), f.string() + ":2: ghost_node.executable: 'no_such_binary_felis' not found in search_paths or PATH");
  }
}

TEST(RestartBackoff, DoublesFromTheInitialDelayUpToTheMaximum) {
  RestartSpec r;
  r.backoff_initial_s = 0.1;
  r.backoff_max_s = 1.0;
  EXPECT_DOUBLE_EQ(restart_delay(r, 0), 0.1);
  EXPECT_DOUBLE_EQ(restart_delay(r, 1), 0.2);
  EXPECT_DOUBLE_EQ(restart_delay(r, 3), 0.8);
  EXPECT_DOUBLE_EQ(restart_delay(r, 4), 1.0);
  EXPECT_DOUBLE_EQ(restart_delay(r, 40), 1.0);
}

// The shipped stacks load and every executable of them is built (orchestration/stacks).
TEST(ShippedStacks, EveryStackFileLoadsAndItsExecutablesExistInTheBuildTree) {
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(FELIS_STACK_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const Stack s = load_stack(entry.path(), {FELIS_BUILD_DIR, "/tmp/felis_stack_test_run"});
    EXPECT_FALSE(s.services.empty());
    for (const auto& service : s.services) EXPECT_NO_THROW(resolve_executable(s, service)) << service.name;
  }
  EXPECT_GE(files, 4u);
}
