// `felis record` against live topics: real processes, real DDS, private network namespace.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <thread>

#include "felis/process/child_process.h"
#include "felis/record/mcap.h"
#include "felis/v1/locomotion.pb.h"
#include "felis/v1/sensors.pb.h"

using namespace felis;
using namespace std::chrono_literals;
using process::ChildProcess;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("felis_rec_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<const record::McapMessage*> on_topic(const record::McapContents& c, const std::string& topic) {
  std::vector<const record::McapMessage*> out;
  for (const auto& m : c.messages)
    if (c.channels.at(m.channel_id).topic == topic) out.push_back(&m);
  return out;
}

int summary_messages(const fs::path& file, const std::string& reader) {
  ChildProcess node({FELIS_NODE, FELIS_MCAP_SUMMARY, file.string()}, ChildProcess::Stderr::kMerge);
  const auto out = node.read_all(60s);
  node.wait_exit(10s);
  std::smatch m;
  if (out.find("\"reader\":\"" + reader + "\"") == std::string::npos) ADD_FAILURE() << out;
  if (!std::regex_search(out, m, std::regex("\"messages\":(\\d+)"))) return -1;
  return std::stoi(m[1]);
}

constexpr const char* kProvision = "/meso/behavior/walking_provision";

}  // namespace

TEST(Recorder, RecordsLiveTopicsWithProtobufSchemasIntoACompleteIndexedFile) {
  const auto dir = temp_dir("live");
  ChildProcess talker({FELIS_TALKER, "--name", "rec_talker"});
  std::this_thread::sleep_for(1s);
  ChildProcess rec({FELIS_CLI, "record", "-o", (dir / "run.mcap").string(), "-d", "3"}, ChildProcess::Stderr::kMerge);
  const auto out = rec.read_all(60s);
  ASSERT_EQ(rec.wait_exit(10s), 0) << out;
  const auto c = record::read_mcap(dir / "run.mcap");
  ASSERT_TRUE(c.complete) << c.problem;
  const auto provisions = on_topic(c, kProvision);
  EXPECT_GE(provisions.size(), 40u) << out;  // 20 Hz for 3 s
  std::uint64_t last_seq = 0;
  for (std::size_t i = 0; i < provisions.size(); ++i) {
    v1::WalkingProvision w;
    ASSERT_TRUE(w.ParseFromArray(provisions[i]->data.data(), static_cast<int>(provisions[i]->data.size())));
    EXPECT_DOUBLE_EQ(w.speed_stimulus(), 0.5);
    if (i > 0) {
      EXPECT_EQ(w.header().seq(), last_seq + 1) << "message lost between " << i - 1 << " and " << i;
    }
    last_seq = w.header().seq();
  }
  EXPECT_FALSE(on_topic(c, "/system/heartbeat").empty());
  for (const auto& [id, ch] : c.channels) {
    EXPECT_EQ(ch.message_encoding, "protobuf");
    EXPECT_EQ(c.schemas.at(ch.schema_id).encoding, "protobuf");
  }
  EXPECT_EQ(summary_messages(dir / "run.mcap", "indexed"), static_cast<int>(c.messages.size()));
  fs::remove_all(dir);
}

TEST(Recorder, KilledRecorderLeavesAReadableFileMissingAtMostAboutOneSecond) {
  const auto dir = temp_dir("killed");
  ChildProcess talker({FELIS_TALKER, "--name", "rec_talker_k"});
  std::this_thread::sleep_for(1s);
  ChildProcess rec({FELIS_CLI, "record", "-o", (dir / "cut.mcap").string(), "--topics", kProvision},
                   ChildProcess::Stderr::kMerge);
  std::this_thread::sleep_for(4s);
  rec.kill(SIGKILL);
  rec.wait_exit(10s);
  const auto c = record::read_mcap(dir / "cut.mcap");
  EXPECT_FALSE(c.complete);
  // 4 s at 20 Hz less start-up and the last unflushed second (plus one flush period of slack).
  EXPECT_GE(on_topic(c, kProvision).size(), 40u) << c.problem;
  EXPECT_EQ(summary_messages(dir / "cut.mcap", "stream"), static_cast<int>(c.messages.size()));
  fs::remove_all(dir);
}

TEST(Recorder, SplitByDurationWritesSeveralCompleteFiles) {
  const auto dir = temp_dir("split");
  ChildProcess talker({FELIS_TALKER, "--name", "rec_talker_s"});
  std::this_thread::sleep_for(1s);
  ChildProcess rec({FELIS_CLI, "record", "-o", (dir / "part.mcap").string(), "--topics", kProvision,
                    "--split-duration", "1", "-d", "3.5"},
                   ChildProcess::Stderr::kMerge);
  const auto out = rec.read_all(60s);
  ASSERT_EQ(rec.wait_exit(10s), 0) << out;
  int files = 0;
  std::size_t total = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto c = record::read_mcap(e.path());
    EXPECT_TRUE(c.complete) << e.path() << ": " << c.problem;
    EXPECT_EQ(c.channels.size(), 1u);
    total += c.messages.size();
    ++files;
  }
  EXPECT_GE(files, 3) << out;
  EXPECT_GE(total, 50u);
  fs::remove_all(dir);
}

TEST(Recorder, ZeroCopyCloudIsDecimatedIntoPointCloudMessages) {
  const auto dir = temp_dir("cloud");
  ChildProcess rec({FELIS_CLI, "record", "-o", (dir / "cloud.mcap").string(), "--topics", "/sensors/tof/cloud",
                    "--cloud-every", "5", "--cloud-stride", "4", "-d", "8"},
                   ChildProcess::Stderr::kMerge);
  std::this_thread::sleep_for(1s);
  ChildProcess peer({FELIS_IPC_TEST_PEER, "frames", "/sensors/tof/cloud", "100", "45"});
  ASSERT_TRUE(peer.expect_line("done", 60s));
  const auto out = rec.read_all(60s);
  ASSERT_EQ(rec.wait_exit(10s), 0) << out;
  const auto c = record::read_mcap(dir / "cloud.mcap");
  const auto clouds = on_topic(c, "/sensors/tof/cloud");
  EXPECT_EQ(clouds.size(), 20u) << out;  // 100 frames, one in five
  ASSERT_FALSE(clouds.empty());
  v1::PointCloud pc;
  ASSERT_TRUE(pc.ParseFromArray(clouds[0]->data.data(), static_cast<int>(clouds[0]->data.size())));
  EXPECT_EQ(pc.width(), 56u);    // 224 / 4
  EXPECT_EQ(pc.height(), 171u);  // 4 x 171 rows / 4
  EXPECT_EQ(pc.xyz_size(), static_cast<int>(3 * 56 * 171));
  EXPECT_EQ(pc.header().frame_id(), "base_link");
  EXPECT_EQ(pc.header().seq() % 5, 0u);
  fs::remove_all(dir);
}
