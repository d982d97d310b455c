// `felis launch` on real stacks: real processes, real DDS, private network namespace.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "felis/process/child_process.h"
#include "felis/record/mcap.h"

using namespace std::chrono_literals;
using felis::process::ChildProcess;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("felis_launch_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path write_stack(const fs::path& dir, const std::string& text) {
  std::ofstream(dir / "stack.yaml") << text;
  return dir / "stack.yaml";
}

const std::string kMinimal = std::string(R"(name: test_minimal
search_paths: [")") + FELIS_EXAMPLES_DIR + R"("]
services:
  - name: recorder
    executable: )" + FELIS_CLI + R"(
    managed: false
    args: [record, -o, "${run_dir}/run.mcap"]
  - name: provision_talker
    executable: felis_example_talker
    depends_on: [recorder]
  - name: provision_listener
    executable: felis_example_listener
    depends_on: [provision_talker]
)";

// Reads launcher lines until one matches `re`; returns the match.
std::optional<std::smatch> wait_for(ChildProcess& launcher, const std::regex& re, std::chrono::seconds timeout,
                                    std::vector<std::string>* seen = nullptr) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto line = launcher.read_line(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
    if (!line) return std::nullopt;
    if (seen) seen->push_back(*line);
    static thread_local std::string keep;
    keep = *line;
    std::smatch m;
    if (std::regex_search(keep, m, re)) return m;
  }
  return std::nullopt;
}

}  // namespace

TEST(Launch, StackStartsInDependencyOrderAllActiveAndSigintStopsItWithTheRecordingFinalized) {
  const auto dir = temp_dir("order");
  ChildProcess launcher({FELIS_CLI, "launch", write_stack(dir, kMinimal).string(), "--run-dir", dir.string()});
  std::vector<std::string> seen;
  ASSERT_TRUE(wait_for(launcher, std::regex(R"(provision_listener active)"), 60s, &seen));
  std::vector<std::string> active_order;
  const std::regex active(R"(\] (\w+) active)");
  for (const auto& l : seen) {
    std::smatch m;
    if (std::regex_search(l, m, active)) active_order.push_back(m[1]);
  }
  EXPECT_EQ(active_order, (std::vector<std::string>{"recorder", "provision_talker", "provision_listener"}));
  std::this_thread::sleep_for(1s);
  launcher.kill(SIGINT);
  EXPECT_EQ(launcher.wait_exit(10s), 0);
  const auto rec = felis::record::read_mcap(dir / "run.mcap");
  EXPECT_TRUE(rec.complete) << rec.problem;
  EXPECT_FALSE(rec.messages.empty());
  fs::remove_all(dir);
}

TEST(Launch, KilledServiceIsRestartedAndActiveAgainWithTheEventsReported) {
  const auto dir = temp_dir("restart");
  ChildProcess launcher({FELIS_CLI, "launch", write_stack(dir, kMinimal).string(), "--run-dir", dir.string()});
  std::vector<std::string> seen;
  ASSERT_TRUE(wait_for(launcher, std::regex(R"(provision_listener active)"), 60s, &seen));
  pid_t talker = -1;
  for (const auto& l : seen) {
    std::smatch m;
    if (std::regex_search(l, m, std::regex(R"(provision_talker started: pid (\d+))"))) talker = std::stoi(m[1]);
  }
  ASSERT_GT(talker, 0);
  kill(talker, SIGKILL);
  EXPECT_TRUE(wait_for(launcher, std::regex(R"(provision_talker exited: killed by signal 9)"), 10s));
  EXPECT_TRUE(wait_for(launcher, std::regex(R"(provision_talker restart_scheduled: restart 1 in 0.1 s)"), 10s));
  ASSERT_TRUE(wait_for(launcher, std::regex(R"(provision_talker active)"), 20s));
  launcher.kill(SIGINT);
  EXPECT_EQ(launcher.wait_exit(10s), 0);
  fs::remove_all(dir);
}

TEST(Launch, ServiceThatKeepsExitingBacksOffAndIsReportedFailed) {
  const auto dir = temp_dir("backoff");
  const auto stack = write_stack(dir, R"(name: crashing
services:
  - name: crasher
    executable: /bin/false
    managed: false
    restart: {policy: on-failure, max_restarts: 3, backoff_initial_s: 0.05, backoff_max_s: 1}
)");
  ChildProcess launcher({FELIS_CLI, "launch", stack.string(), "--run-dir", dir.string()});
  std::vector<std::string> seen;
  ASSERT_TRUE(wait_for(launcher, std::regex(R"(crasher failed: 3 restarts)"), 30s, &seen));
  std::vector<double> delays;
  for (const auto& l : seen) {
    std::smatch m;
    if (std::regex_search(l, m, std::regex(R"(restart \d+ in ([0-9.]+) s)"))) delays.push_back(std::stod(m[1]));
  }
  EXPECT_EQ(delays, (std::vector<double>{0.05, 0.1, 0.2}));
  // Nothing left to run: the launcher ends by itself, reporting the failure.
  EXPECT_EQ(launcher.wait_exit(10s), 1);
  fs::remove_all(dir);
}

TEST(Launch, AServiceThatEndsTheStackStopsEveryServiceWhenItFinishesCleanly) {
  const auto dir = temp_dir("ends_stack");
  const auto stack = write_stack(dir, std::string(R"(name: finishing
search_paths: [")") + FELIS_EXAMPLES_DIR + R"("]
services:
  - name: provision_talker
    executable: felis_example_talker
  - name: episode
    executable: /bin/sleep
    managed: false
    args: ["1.5"]
    ends_stack: true
    depends_on: [provision_talker]
)");
  ChildProcess launcher({FELIS_CLI, "launch", stack.string(), "--run-dir", dir.string()});
  std::vector<std::string> seen;
  EXPECT_TRUE(wait_for(launcher, std::regex(R"(episode finished: ended cleanly: stopping the stack)"), 30s, &seen));
  EXPECT_TRUE(wait_for(launcher, std::regex(R"(provision_talker stopped)"), 10s, &seen));
  EXPECT_EQ(launcher.wait_exit(10s), 0);
  for (const auto& l : seen) EXPECT_EQ(l.find("restart_scheduled"), std::string::npos) << l;
  fs::remove_all(dir);
}

TEST(Launch, BadStackFileIsRefusedWithFileLineBeforeAnythingStarts) {
  const auto dir = temp_dir("bad");
  const auto stack = write_stack(dir, "services:\n  - name: a\n    executable: /bin/true\n    depends_on: [b]\n");
  ChildProcess launcher({FELIS_CLI, "launch", stack.string(), "--run-dir", dir.string()}, ChildProcess::Stderr::kMerge);
  const auto out = launcher.read_all(20s);
  EXPECT_EQ(launcher.wait_exit(10s), 2);
  EXPECT_NE(out.find(stack.string() + ":4: a.depends_on: unknown service 'b'"), std::string::npos) << out;
  EXPECT_EQ(out.find("started"), std::string::npos) << out;
  fs::remove_all(dir);
}
