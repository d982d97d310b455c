// The whole stack under `felis launch` (orchestration/stacks/sim_full.yaml: simulation, HAL sim
// backends, attention, locomotion, localization, planner, behaviour, recorder) on
// simulation/scenarios/stack_short.yaml: rough ground, a wall to go round, a cuboid appearing on
// the way at 3 s, the goal 4.5 m ahead; 90 s simulated. The outcome is read from the recording
// (/sim/scenario_result, /sim/ground_truth, attention's obstacles, the planner's paths), and two
// runs of the same scenario and seed must record the same joint commands (SPEC §3). The runs'
// directories (300 MB of log each) are removed when every test passed, kept otherwise (and with
// FELIS_KEEP_RUNS set).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "felis/process/child_process.h"
#include "felis/record/mcap.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/simulation.pb.h"
#include "felis/v1/system.pb.h"

using namespace std::chrono_literals;
using felis::process::ChildProcess;
namespace fs = std::filesystem;
namespace v1 = felis::v1;

namespace {

const fs::path kScenario = fs::path(FELIS_SOURCE_DIR) / "simulation/scenarios/stack_short.yaml";

struct StackRun {
  fs::path dir;
  std::optional<int> exit_code;
  std::string output;
};

std::vector<fs::path>& run_dirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}

class RemoveRunDirs : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("FELIS_KEEP_RUNS") || !::testing::UnitTest::GetInstance()->Passed()) return;
    for (const auto& d : run_dirs()) fs::remove_all(d);
  }
};
::testing::Environment* const kRemoveRunDirs = ::testing::AddGlobalTestEnvironment(new RemoveRunDirs);

// felis_planner_map for the scenario's ground, then the stack until the scenario ends it.
StackRun run_stack(const std::string& name) {
  StackRun r;
  r.dir = fs::temp_directory_path() / ("felis_sim_full_" + name + "_" + std::to_string(getpid()));
  run_dirs().push_back(r.dir);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  const std::string map = (r.dir / "map.txt").string();
  ChildProcess mapper({FELIS_PLANNER_MAP, kScenario.string(), "-o", map, "--x-min", "-1.5", "--x-max", "6.5", "--y-min",
                       "-3", "--y-max", "3"},
                      ChildProcess::Stderr::kMerge);
  r.output = mapper.read_all(60s);
  if (mapper.wait_exit(10s) != 0) return r;
  ChildProcess launcher({FELIS_CLI, "launch", (fs::path(FELIS_SOURCE_DIR) / "orchestration/stacks/sim_full.yaml").string(),
                         "--run-dir", r.dir.string(), "--param", "sim:scenario=" + kScenario.string(), "--param",
                         "planner:map_file=" + map},
                        ChildProcess::Stderr::kMerge);
  r.output += launcher.read_all(600s);
  r.exit_code = launcher.wait_exit(30s);
  if (!r.exit_code) {
    launcher.kill(SIGINT);
    launcher.wait_exit(20s);
  }
  return r;
}

template <class Msg>
std::vector<Msg> messages(const felis::record::McapContents& log, const std::string& topic) {
  std::vector<Msg> out;
  for (const auto& m : log.messages) {
    const auto ch = log.channels.find(m.channel_id);
    if (ch == log.channels.end() || ch->second.topic != topic) continue;
    Msg msg;
    if (msg.ParseFromArray(m.data.data(), static_cast<int>(m.data.size()))) out.push_back(std::move(msg));
  }
  return out;
}

const StackRun& first_run() {
  static const StackRun r = run_stack("a");
  return r;
}

}  // namespace

TEST(SimFullStack, ReachesTheGoalRoundTheWallAndTheSuddenCuboidOnRoughGroundWithoutAFall) {
  const StackRun& r = first_run();
  ASSERT_EQ(r.exit_code, 0) << r.dir << "\n" << r.output;
  const auto log = felis::record::read_mcap(r.dir / "run.mcap");

  const auto results = messages<v1::ScenarioResult>(log, "/sim/scenario_result");
  ASSERT_EQ(results.size(), 1u) << "the outcome is in the recording";
  const auto& result = results.front();
  EXPECT_EQ(result.scenario(), "stack_short");
  for (const auto& c : result.criteria()) EXPECT_TRUE(c.passed()) << c.name() << ": " << c.value() << " " << c.unit() << " (" << c.text() << ")";
  EXPECT_TRUE(result.success());

  // From the plant's own record: the goal reached, upright throughout.
  const auto truth = messages<v1::GroundTruth>(log, "/sim/ground_truth");
  ASSERT_GT(truth.size(), 1000u);
  double closest = 1e9, lowest = 1e9;
  bool fallen = false;
  for (const auto& t : truth) {
    const auto& p = t.base().pose().position();
    closest = std::min(closest, std::hypot(p.x() - 4.5, p.y() - 0.0));
    lowest = std::min(lowest, p.z());
    fallen = fallen || t.fallen();
  }
  EXPECT_LT(closest, 0.35) << "the goal's tolerance";
  EXPECT_GT(lowest, 0.2) << "the base stays up (it stands at 0.4 m)";
  EXPECT_FALSE(fallen);

  // The cuboid was seen by attention, and the planner planned more than once.
  int obstacle_frames_after_appearing = 0;
  for (const auto& a : messages<v1::Affordances>(log, "/micro/attention/affordances"))
    if (a.header().stamp_ns() > 3'000'000'000 && a.obstacles_size() > 0) ++obstacle_frames_after_appearing;
  EXPECT_GT(obstacle_frames_after_appearing, 5);
  std::set<std::string> plans;
  for (const auto& p : messages<v1::Path>(log, "/macro/planner/path"))
    if (p.status() == v1::PLANNER_STATUS_EXACT_SOLUTION) {
      std::string key;
      for (const auto& w : p.poses()) key += std::to_string(w.position().x()) + "," + std::to_string(w.position().y()) + ";";
      plans.insert(key);
    }
  EXPECT_GE(plans.size(), 2u) << "a first plan and at least one replan";
}

TEST(SimFullStack, TwoRunsOfTheSameScenarioAndSeedRecordTheSameJointCommands) {
  const StackRun& a = first_run();
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const StackRun b = run_stack("b");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  ChildProcess compare(std::vector<std::string>{FELIS_CLI, "log", "compare", (a.dir / "run.mcap").string(),
                                                (b.dir / "run.mcap").string(), "--topic", "/actuators/joint_commands", "--topic",
                                                "/meso/behavior/walking_provision", "--topic", "/meso/localization/pose"},
                       ChildProcess::Stderr::kMerge);
  const std::string report = compare.read_all(300s);
  EXPECT_EQ(compare.wait_exit(30s), 0) << report;
  EXPECT_NE(report.find("/actuators/joint_commands:"), std::string::npos) << report;
  EXPECT_EQ(report.find("differ"), std::string::npos) << report;
}
