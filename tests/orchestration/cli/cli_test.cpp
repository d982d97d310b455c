// The felis CLI as users run it: real processes, real DDS, private network namespace.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "felis/process/child_process.h"
#include "felis/record/mcap.h"
#include "felis/registry/topic_registry.h"
#include "felis/v1/actuation.pb.h"

using namespace std::chrono_literals;
using felis::process::ChildProcess;

namespace {

struct Run {
  int status;
  std::string out;
};

Run felis_cli(std::vector<std::string> args, std::chrono::seconds timeout = 60s) {
  args.insert(args.begin(), FELIS_CLI);
  ChildProcess p(args, ChildProcess::Stderr::kMerge);
  std::string out = p.read_all(timeout);
  const auto status = p.wait_exit(10s);
  return {status.value_or(-1), out};
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST(FelisCli, EverySubcommandHasHelpAndExitsZero) {
  for (const std::vector<std::string>& cmd :
       {std::vector<std::string>{}, {"topic"}, {"topic", "list"}, {"topic", "echo"}, {"topic", "hz"}, {"node"},
        {"node", "list"}, {"shm"}, {"shm", "clean"}, {"bench"}, {"bench", "ipc"}, {"bench", "sim"},
        {"record"}, {"launch"}, {"deploy"}, {"sim"}, {"sim", "run"}, {"log"}, {"log", "compare"}}) {
    auto args = cmd;
    args.push_back("--help");
    const auto r = felis_cli(args);
    EXPECT_EQ(r.status, 0) << "felis " << ::testing::PrintToString(cmd) << " --help\n" << r.out;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << r.out;
  }
}

TEST(FelisCli, MissingSubcommandAndUnknownTopicExitNonZeroWithAClearMessage) {
  const auto none = felis_cli({});
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.out.find("subcommand"), std::string::npos) << none.out;
  const auto bad = felis_cli({"topic", "echo", "/no/such/topic", "-n", "1"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("unknown topic '/no/such/topic'"), std::string::npos) << bad.out;
  const auto bad_count = felis_cli({"topic", "echo", "/clock", "-n", "-3"});
  EXPECT_EQ(bad_count.status, 2) << bad_count.out;
}

TEST(FelisCli, TopicListShowsEveryRegistryTopicAndItsJsonFormParses) {
  const auto text = felis_cli({"topic", "list"});
  ASSERT_EQ(text.status, 0);
  for (const auto& t : felis::registry::topics()) EXPECT_NE(text.out.find(std::string(t.name)), std::string::npos) << t.name;
  const auto json = felis_cli({"topic", "list", "--json"});
  ASSERT_EQ(json.status, 0);
  const auto ls = lines(json.out);
  EXPECT_EQ(ls.size(), felis::registry::topics().size());
  const std::regex shape(R"(^\{"name":"/[^"]+","type":"[^"]+","encoding":"\w+","qos":"\w+","rate_hz":[0-9.]+,"deadline_ms":\d+,"units":".*"\}$)");
  for (const auto& l : ls) EXPECT_TRUE(std::regex_match(l, shape)) << l;
}

TEST(FelisCli, EchoPrintsLiveMessagesAsTextAndJson) {
  ChildProcess talker({FELIS_TALKER, "--name", "cli_talker"});
  const auto text = felis_cli({"topic", "echo", "/meso/behavior/walking_provision", "-n", "3", "--timeout", "30"});
  EXPECT_EQ(text.status, 0) << text.out;
  std::size_t found = 0;
  for (auto at = text.out.find("speed_stimulus: 0.5"); at != std::string::npos; at = text.out.find("speed_stimulus: 0.5", at + 1))
    ++found;
  EXPECT_EQ(found, 3u) << text.out;
  const auto json = felis_cli({"topic", "echo", "/meso/behavior/walking_provision", "-n", "1", "--json", "--timeout", "30"});
  EXPECT_EQ(json.status, 0) << json.out;
  EXPECT_NE(json.out.find("\"speed_stimulus\":0.5"), std::string::npos) << json.out;
}

TEST(FelisCli, EchoWithNothingPublishedTimesOutWithFailure) {
  const auto r = felis_cli({"topic", "echo", "/macro/planner/goal", "-n", "1", "--timeout", "1"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("received 0 of 1"), std::string::npos) << r.out;
}

TEST(FelisCli, EchoShowsZeroCopyCloudFrames) {
  ChildProcess peer({FELIS_IPC_TEST_PEER, "frames", "/sensors/tof/cloud", "200", "45"});
  const auto r = felis_cli({"topic", "echo", "/sensors/tof/cloud", "-n", "2", "--timeout", "30"});
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("frame_id: \"base_link\" width: 224 height: 684"), std::string::npos) << r.out;
}

TEST(FelisCli, HzMeasuresTheTalkersRate) {
  ChildProcess talker({FELIS_TALKER, "--name", "hz_talker"});
  const auto r = felis_cli({"topic", "hz", "/meso/behavior/walking_provision", "--duration", "4", "--window", "2"});
  EXPECT_EQ(r.status, 0) << r.out;
  const std::regex rate(R"(average rate ([0-9.]+) Hz)");
  std::smatch m;
  double last = 0;
  for (const auto& l : lines(r.out))
    if (std::regex_search(l, m, rate)) last = std::stod(m[1]);
  // The talker publishes at 20 Hz (examples/minimal_node.cpp default).
  EXPECT_NEAR(last, 20.0, 2.0) << r.out;
}

TEST(FelisCli, NodeListShowsRunningNodesWithTheirState) {
  ChildProcess talker({FELIS_TALKER, "--name", "listed_talker"});
  std::this_thread::sleep_for(1500ms);
  const auto r = felis_cli({"node", "list"});
  EXPECT_EQ(r.status, 0) << r.out;
  const std::regex row(R"(listed_talker\s+active\s+\d+)");
  EXPECT_TRUE(std::regex_search(r.out, row)) << r.out;
}

TEST(FelisCli, BenchIpcPrintsOneJsonObjectPerLineWithTheRequiredFields) {
  const auto r = felis_cli({"bench", "ipc", "--modes", "zero_copy", "udp_loopback", "--sizes", "64", "--rates", "100",
                            "--seconds", "0.5"},
                           120s);
  EXPECT_EQ(r.status, 0) << r.out;
  const std::regex point(
      R"re(^\{"bench":"ipc","mode":"(zero_copy|udp_loopback|memcpy|pipe_wakeup)","size_bytes":\d+,"rate_hz":[0-9.]+,"p50_us":[0-9.e+-]+,"p99_us":[0-9.e+-]+,"max_us":[0-9.e+-]+,"samples":[1-9]\d*,.*\}$)re");
  int points = 0;
  for (const auto& l : lines(r.out)) {
    if (l.find("\"record\":\"run\"") != std::string::npos) continue;
    EXPECT_TRUE(std::regex_match(l, point)) << l;
    ++points;
  }
  EXPECT_EQ(points, 1 + 1 + 2);  // memcpy 64 B, pipe at 100 Hz, two modes
}

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/" + name + "_" + std::to_string(getpid());
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(FelisCli, SimRunPrintsTheOutcomeAsOneJsonDocumentWithItsEvents) {
  const auto scenario = write_temp("cli_sim.yaml", R"(name: cli_sim
seed: 11
duration: 1.0
world: {kind: flat}
events:
  - {at: 0.4, kind: obstacle_appears, box: cuboid_200x100x50, pose: {x: 1.5, y: 0}}
success:
  no_fall: true
  min_distance: 2.0
)");
  const auto r = felis_cli({"sim", "run", scenario, "--json", "--motion", "stand"});
  EXPECT_EQ(r.status, 1) << r.out;  // standing still cannot cover 2 m
  const auto doc = lines(r.out);
  ASSERT_EQ(doc.size(), 1u) << r.out;
  EXPECT_NE(doc[0].find("\"scenario\":\"cli_sim\""), std::string::npos);
  EXPECT_NE(doc[0].find("\"success\":false"), std::string::npos);
  EXPECT_NE(doc[0].find("\"name\":\"min_distance\",\"passed\":false"), std::string::npos) << doc[0];
  EXPECT_NE(doc[0].find("\"name\":\"no_fall\",\"passed\":true"), std::string::npos) << doc[0];
  EXPECT_NE(doc[0].find("\"kind\":\"obstacle_appears\""), std::string::npos) << doc[0];
  EXPECT_NE(doc[0].find("\"annotations\":[]"), std::string::npos) << doc[0];
}

TEST(FelisCli, SimRunRefusesABadScenarioNamingFileAndLine) {
  const auto scenario = write_temp("cli_bad_sim.yaml", "seed: 1\nduration: -4\nworld: {kind: flat}\n");
  const auto r = felis_cli({"sim", "run", scenario});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find(scenario + ":2: duration:"), std::string::npos) << r.out;
}

TEST(FelisCli, SimRunWithTheLocomotionControllerWalksAndListsGaitLabelsInTimeOrder) {
  const auto scenario = write_temp("cli_walk.yaml", "name: cli_walk\nseed: 3\nduration: 6.0\nworld: {kind: flat}\n"
                                                    "success:\n  no_fall: true\n  min_distance: 0.5\n");
  const auto r = felis_cli({"sim", "run", scenario, "--json", "--motion", "locomotion", "--no-tof"});
  EXPECT_EQ(r.status, 0) << r.out;
  const auto doc = lines(r.out);
  ASSERT_EQ(doc.size(), 1u) << r.out;
  EXPECT_NE(doc[0].find("\"success\":true"), std::string::npos) << doc[0];
  std::vector<double> starts;
  const std::regex gait(R"re("stamp_ns":"(\d+)"[^}]*\},"source":"felis sim run: gait analysis","kind":"gait","label":"(\w+)")re");
  std::vector<std::string> labels;
  for (auto it = std::sregex_iterator(doc[0].begin(), doc[0].end(), gait); it != std::sregex_iterator(); ++it) {
    starts.push_back(std::stod((*it)[1]));
    labels.push_back((*it)[2]);
  }
  ASSERT_FALSE(labels.empty()) << doc[0];
  EXPECT_TRUE(std::is_sorted(starts.begin(), starts.end()));
  EXPECT_NE(std::find(labels.begin(), labels.end(), "walk"), labels.end()) << doc[0];
}

// The shipped gait_sweep scenario (Th. 3.2.3.1) drives S_STIM from its walking_provision: the
// JSON outcome lists gait segments in time order, each with the S_STIM range it covered.
TEST(FelisCli, SimRunOfTheGaitSweepScenarioLabelsSegmentsWithTheirSpeedStimulus) {
  const std::string scenario = std::string(FELIS_SCENARIOS) + "/gait_sweep.yaml";
  const auto r = felis_cli({"sim", "run", scenario, "--json", "--motion", "locomotion", "--no-tof", "--no-lrf",
                            "--duration", "9"});
  const auto doc = lines(r.out);
  ASSERT_EQ(doc.size(), 1u) << r.out;
  const std::regex gait(
      R"re("stamp_ns":"(\d+)"[^}]*\},"source":"felis sim run: gait analysis","kind":"gait","label":"(\w+)".*?"key":"speed_stimulus_from","value":"([0-9.e+-]+)"\},\{"key":"speed_stimulus_to","value":"([0-9.e+-]+)")re");
  std::vector<double> starts, from;
  for (auto it = std::sregex_iterator(doc[0].begin(), doc[0].end(), gait); it != std::sregex_iterator(); ++it) {
    starts.push_back(std::stod((*it)[1]));
    from.push_back(std::stod((*it)[3]));
    EXPECT_LE(std::stod((*it)[3]), std::stod((*it)[4]));
  }
  ASSERT_FALSE(starts.empty()) << doc[0];
  EXPECT_TRUE(std::is_sorted(starts.begin(), starts.end()));
  // The ramp: 1/6 per second from 0 (time step / 1200), so S_STIM grows along the segments.
  EXPECT_TRUE(std::is_sorted(from.begin(), from.end()));
  for (std::size_t i = 0; i < starts.size(); ++i) EXPECT_NEAR(from[i], starts[i] * 1e-9 / 6.0, 0.01) << i;
}

// In-process navigation (planner + path follower + locomotion): the barrier_detour scenario's goal
// behind a wall is reached; a scenario without a goal is refused.
TEST(FelisCli, SimRunNavigateReachesTheGoalBehindAWallAndRefusesAScenarioWithoutOne) {
  const std::string scenario = std::string(FELIS_SCENARIOS) + "/barrier_detour.yaml";
  const auto r = felis_cli({"sim", "run", scenario, "--json", "--motion", "navigate", "--no-tof", "--no-lrf",
                            "--duration", "80"},
                           240s);
  const auto doc = lines(r.out);
  ASSERT_EQ(doc.size(), 1u) << r.out;
  EXPECT_EQ(r.status, 0) << doc[0];
  EXPECT_NE(doc[0].find("\"success\":true"), std::string::npos) << doc[0];
  EXPECT_NE(doc[0].find("{\"key\":\"follow_status\",\"value\":\"arrived\"}"), std::string::npos) << doc[0];
  EXPECT_NE(doc[0].find("{\"key\":\"plans\",\"value\":\"1\"}"), std::string::npos) << doc[0];

  const auto no_goal = felis_cli({"sim", "run", std::string(FELIS_SCENARIOS) + "/flat_walk.yaml", "--motion", "navigate"});
  EXPECT_EQ(no_goal.status, 2);
  EXPECT_NE(no_goal.out.find("has no goal"), std::string::npos) << no_goal.out;
}

namespace {

// A log of joint commands from two writers, (stamp s, position) each, written in the given order.
std::string command_log(const std::string& name, const std::vector<std::tuple<std::string, int, double>>& commands) {
  const std::string path = "/tmp/felis_cli_" + name + "_" + std::to_string(getpid()) + ".mcap";
  felis::record::McapWriter w(path);
  const auto schema = felis::record::file_descriptor_set(felis::v1::JointCommand::descriptor());
  const auto channel = w.add_channel(w.add_schema("felis.v1.JointCommand", "protobuf", schema), "/actuators/joint_commands",
                                     "protobuf");
  std::uint32_t seq = 0;
  for (const auto& [source, stamp_s, position] : commands) {
    felis::v1::JointCommand c;
    c.mutable_header()->set_stamp_ns(std::int64_t{stamp_s} * 1'000'000'000);
    c.set_source(source);
    auto* j = c.add_joints();
    j->set_name(source == "attention" ? "neck_pitch" : "lf_knee");
    j->set_position(position);
    const std::string bytes = c.SerializeAsString();
    ++seq;
    w.write(channel, seq, 1'000'000'000ull * (100 + seq), 0,
            std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  }
  w.close();
  return path;
}

}  // namespace

TEST(FelisCli, LogCompareTellsIdenticalRunsFromDifferentOnesWhateverTheWritersInterleaving) {
  const auto a = command_log("a", {{"locomotion", 1, 0.5}, {"attention", 1, -0.2}, {"locomotion", 2, 0.6}});
  const auto b = command_log("b", {{"attention", 1, -0.2}, {"locomotion", 1, 0.5}, {"locomotion", 2, 0.6}});
  const auto c = command_log("c", {{"locomotion", 1, 0.5}, {"attention", 1, -0.2}, {"locomotion", 2, 0.7}});
  const auto same = felis_cli({"log", "compare", a, b});
  EXPECT_EQ(same.status, 0) << same.out;
  EXPECT_NE(same.out.find("/actuators/joint_commands: 3 messages, identical"), std::string::npos) << same.out;
  const auto differ = felis_cli({"log", "compare", a, c});
  EXPECT_EQ(differ.status, 1) << differ.out;
  EXPECT_NE(differ.out.find("differ from stamp 2.000 s on (2 and 2 identical messages before)"), std::string::npos)
      << differ.out;
  const auto absent = felis_cli({"log", "compare", a, b, "--topic", "/sensors/imu"});
  EXPECT_EQ(absent.status, 1) << absent.out;
  EXPECT_NE(absent.out.find("/sensors/imu: in neither log"), std::string::npos) << absent.out;
  const std::string text = "/tmp/felis_cli_not_a_log_" + std::to_string(getpid()) + ".txt";
  std::ofstream(text) << "not an mcap file\n";
  const auto bad = felis_cli({"log", "compare", a, text});
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find(text), std::string::npos) << bad.out;
  const auto missing = felis_cli({"log", "compare", a, "/no/such.mcap"});
  EXPECT_EQ(missing.status, 2) << missing.out;
  for (const auto& f : {a, b, c, text}) std::remove(f.c_str());
}

// The default scenario with its cuboid placed under the robot (x 0 in the robot's frame, not 1.4 m
// ahead) at 6 s: it rises under the feet and the robot walks on (it used to be thrown, tilt 170
// deg, #22 item 7), and the run warns of what the box overlaps.
TEST(FelisCli, SimRunKeepsTheRobotUprightWhenTheCuboidAppearsUnderItAndWarnsOfTheOverlap) {
  std::ifstream in(std::string(FELIS_SCENARIOS) + "/default.yaml");
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string ahead = "pose: {x: 1.4, y: 0.0, yaw_deg: 90}, relative_to: robot";
  ASSERT_NE(yaml.find(ahead), std::string::npos);
  yaml.replace(yaml.find(ahead), ahead.size(), "pose: {x: 0.0, y: 0.0, yaw_deg: 90}, relative_to: robot");
  const auto scenario = write_temp("cli_cuboid_under.yaml", yaml);
  const auto r = felis_cli({"sim", "run", scenario, "--motion", "locomotion", "--duration", "12", "-q"});
  std::remove(scenario.c_str());
  EXPECT_NE(r.out.find("pass  no_fall"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("plant_stable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("warning: obstacle cuboid_300x200x40 appears at"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("overlapping the robot's"), std::string::npos) << r.out;
  const std::regex tilt(R"(max_tilt_deg = ([0-9.]+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, tilt)) << r.out;
  EXPECT_LT(std::stod(m[1]), 8.0) << "measured 4.3 deg";
}
