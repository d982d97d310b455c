#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <google/protobuf/descriptor.pb.h>

#include "felis/record/mcap.h"
#include "felis/v1/sensors.pb.h"

using namespace felis;
namespace fs = std::filesystem;

namespace {

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("felis_mcap_" + name + "_" + std::to_string(getpid()) + ".mcap");
}

std::vector<std::uint8_t> imu_bytes(double wx) {
  v1::Imu imu;
  imu.mutable_angular_velocity()->set_x(wx);
  std::vector<std::uint8_t> b(imu.ByteSizeLong());
  imu.SerializeToArray(b.data(), static_cast<int>(b.size()));
  return b;
}

// 0.5 s chunks: 600 messages at 200 Hz span 3 s of log time.
fs::path write_sample(const std::string& name, int messages) {
  const auto path = temp_file(name);
  record::McapWriterOptions o;
  o.chunk_duration = std::chrono::milliseconds(500);
  record::McapWriter w(path, o);
  const auto schema = w.add_schema("felis.v1.Imu", "protobuf", record::file_descriptor_set(v1::Imu::descriptor()));
  const auto channel = w.add_channel(schema, "/sensors/imu", "protobuf", {{"qos", "sensor_data"}});
  for (int i = 0; i < messages; ++i) {
    const auto t = 1'000'000'000ull + static_cast<std::uint64_t>(i) * 5'000'000ull;
    w.write(channel, static_cast<std::uint32_t>(i), t, t, imu_bytes(i * 0.01));
  }
  w.close();
  return path;
}

}  // namespace

TEST(Mcap, WrittenFileReadsBackCompleteWithSchemasChannelsMessagesAndStatistics) {
  const auto path = write_sample("roundtrip", 600);
  const auto c = record::read_mcap(path);
  EXPECT_TRUE(c.complete) << c.problem;
  EXPECT_TRUE(c.has_summary);
  ASSERT_EQ(c.schemas.size(), 1u);
  EXPECT_EQ(c.schemas.begin()->second.name, "felis.v1.Imu");
  EXPECT_EQ(c.schemas.begin()->second.encoding, "protobuf");
  google::protobuf::FileDescriptorSet set;
  ASSERT_TRUE(set.ParseFromArray(c.schemas.begin()->second.data.data(), static_cast<int>(c.schemas.begin()->second.data.size())));
  EXPECT_EQ(set.file(set.file_size() - 1).name(), "felis/v1/sensors.proto");
  ASSERT_EQ(c.channels.size(), 1u);
  EXPECT_EQ(c.channels.begin()->second.topic, "/sensors/imu");
  EXPECT_EQ(c.channels.begin()->second.metadata.at("qos"), "sensor_data");
  ASSERT_EQ(c.messages.size(), 600u);
  for (std::size_t i = 0; i < c.messages.size(); ++i) {
    v1::Imu imu;
    ASSERT_TRUE(imu.ParseFromArray(c.messages[i].data.data(), static_cast<int>(c.messages[i].data.size())));
    EXPECT_DOUBLE_EQ(imu.angular_velocity().x(), static_cast<double>(i) * 0.01);
    EXPECT_EQ(c.messages[i].sequence, i);
  }
  ASSERT_TRUE(c.statistics);
  EXPECT_EQ(c.statistics->message_count, 600u);
  EXPECT_EQ(c.statistics->chunk_count, 6u);  // 3 s of messages in 0.5 s chunks
  EXPECT_EQ(c.statistics->message_start_time, 1'000'000'000u);
  fs::remove(path);
}

TEST(Mcap, FileCutAnywhereReadsEveryCompleteChunkBeforeTheCut) {
  const auto path = write_sample("cut", 600);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto full = record::read_mcap(path).messages.size();
  std::size_t previous = 0;
  // Cut at many points: the message count never decreases as the cut moves later, never
  // exceeds what was written, and a cut loses at most one chunk (100 messages = 0.5 s).
  for (std::size_t cut = 16; cut < bytes.size(); cut += 997) {
    const auto cut_path = temp_file("cut_part");
    std::ofstream(cut_path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    const auto c = record::read_mcap(cut_path);
    EXPECT_FALSE(c.complete);
    EXPECT_FALSE(c.problem.empty());
    EXPECT_GE(c.messages.size(), previous);
    EXPECT_LE(c.messages.size(), full);
    const double fraction_written = static_cast<double>(cut) / static_cast<double>(bytes.size());
    EXPECT_GE(static_cast<double>(c.messages.size()), fraction_written * 600.0 - 100.0 - 30.0) << "cut at " << cut;
    previous = c.messages.size();
    fs::remove(cut_path);
  }
  fs::remove(path);
}

TEST(Mcap, CorruptedChunkIsReportedByItsCrc) {
  const auto path = write_sample("crc", 300);
  // The middle of the file lies inside a chunk (chunks are most of the file).
  const auto size = fs::file_size(path);
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(static_cast<std::streamoff>(size / 2));
  f.put('\x55');
  f.close();
  const auto c = record::read_mcap(path);
  EXPECT_FALSE(c.complete);
  EXPECT_NE(c.problem.find("CRC"), std::string::npos) << c.problem;
  fs::remove(path);
}

TEST(Mcap, NotAnMcapFileIsRefused) {
  const auto path = temp_file("junk");
  std::ofstream(path) << "hello world, not mcap";
  EXPECT_THROW(record::read_mcap(path), std::runtime_error);
  fs::remove(path);
}

TEST(Mcap, Crc32MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(record::crc32({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0xCBF43926u);
}
