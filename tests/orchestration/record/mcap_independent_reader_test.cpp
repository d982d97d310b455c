// felis's MCAP files read by @mcap/core (Foxglove's TypeScript implementation), complete and cut.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "felis/process/child_process.h"
#include "felis/record/mcap.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/system.pb.h"

using namespace felis;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("felis_mcap_js_" + name + "_" + std::to_string(getpid()) + ".mcap");
}

template <class Msg>
std::vector<std::uint8_t> bytes_of(const Msg& m) {
  std::vector<std::uint8_t> b(m.ByteSizeLong());
  m.SerializeToArray(b.data(), static_cast<int>(b.size()));
  return b;
}

// Two topics, 1000 IMU samples at 400 Hz and 3 heartbeats, in 0.5 s chunks.
fs::path write_two_topics(const std::string& name) {
  const auto path = temp_file(name);
  record::McapWriterOptions o;
  o.chunk_duration = 500ms;
  record::McapWriter w(path, o);
  const auto imu_schema = w.add_schema("felis.v1.Imu", "protobuf", record::file_descriptor_set(v1::Imu::descriptor()));
  const auto hb_schema =
      w.add_schema("felis.v1.Heartbeat", "protobuf", record::file_descriptor_set(v1::Heartbeat::descriptor()));
  const auto imu = w.add_channel(imu_schema, "/sensors/imu", "protobuf");
  const auto hb = w.add_channel(hb_schema, "/system/heartbeat", "protobuf");
  v1::Imu sample;
  v1::Heartbeat beat;
  beat.set_node("imu");
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t t = 2'000'000'000ull + static_cast<std::uint64_t>(i) * 2'500'000ull;
    sample.mutable_linear_acceleration()->set_z(9.81 + i * 1e-3);
    w.write(imu, static_cast<std::uint32_t>(i), t, t, bytes_of(sample));
    if (i % 400 == 0) w.write(hb, static_cast<std::uint32_t>(i / 400), t, t, bytes_of(beat));
  }
  w.close();
  return path;
}

std::string summary_of(const fs::path& file) {
  const fs::path modules = fs::path(FELIS_MCAP_SUMMARY).parent_path().parent_path() / "node_modules" / "@mcap" / "core";
  if (!fs::exists(modules)) ADD_FAILURE() << modules << " missing: run scripts/install-deps (npm ci in web_dashboard)";
  process::ChildProcess node({FELIS_NODE, FELIS_MCAP_SUMMARY, file.string()}, process::ChildProcess::Stderr::kMerge);
  const auto out = node.read_all(60s);
  EXPECT_EQ(node.wait_exit(10s), 0) << out;
  return out;
}

int json_int(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\":(\\d+)"))) return -1;
  return std::stoi(m[1]);
}

}  // namespace

TEST(McapIndependentReader, CompleteFileOpensWithTheIndexedReaderWithEveryMessageAndSchema) {
  const auto path = write_two_topics("complete");
  const auto s = summary_of(path);
  EXPECT_NE(s.find("\"reader\":\"indexed\""), std::string::npos) << s;
  EXPECT_EQ(json_int(s, "messages"), 1003) << s;
  EXPECT_EQ(json_int(s, "statisticsMessageCount"), 1003) << s;
  EXPECT_NE(s.find("\"/sensors/imu\":1000"), std::string::npos) << s;
  EXPECT_NE(s.find("\"/system/heartbeat\":3"), std::string::npos) << s;
  EXPECT_NE(s.find("\"name\":\"felis.v1.Imu\",\"encoding\":\"protobuf\""), std::string::npos) << s;
  EXPECT_EQ(json_int(s, "chunks"), 5) << s;  // 2.5 s of log time in 0.5 s chunks
  fs::remove(path);
}

TEST(McapIndependentReader, FileCutMidwayStreamsEveryCompleteChunkBeforeTheCut) {
  const auto path = write_two_topics("cut");
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut_path = temp_file("cut_part");
  std::ofstream(cut_path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 6 / 10));
  const auto ours = record::read_mcap(cut_path);
  const auto s = summary_of(cut_path);
  EXPECT_NE(s.find("\"reader\":\"stream\""), std::string::npos) << s;
  EXPECT_EQ(json_int(s, "messages"), static_cast<int>(ours.messages.size())) << s;
  // 60 % of the bytes hold at least two complete 0.5 s chunks (400 IMU samples).
  EXPECT_GE(json_int(s, "messages"), 400) << s;
  fs::remove(path);
  fs::remove(cut_path);
}
