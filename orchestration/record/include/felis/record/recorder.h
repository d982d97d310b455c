// Records registry topics into MCAP files with protobuf schemas, so that Foxglove Studio or
// Lichtblick open them directly. Protobuf topics are written as received (no re-encoding); the
// zero-copy ToF cloud is decimated into felis.v1.PointCloud messages.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "felis/ipc/participant.h"
#include "felis/record/mcap.h"

namespace felis::record {

struct RecorderOptions {
  std::filesystem::path output = "felis.mcap";  // with splits: felis_000.mcap, felis_001.mcap, ...
  std::vector<std::string> topics;              // empty: every registry topic
  std::vector<std::string> exclude;             // topics left out
  std::optional<std::uint64_t> split_bytes;     // start a new file past this size
  std::optional<std::chrono::seconds> split_duration;
  int cloud_every_nth = 5;     // keep one ToF frame in N (45 Hz -> 9 Hz)
  int cloud_point_stride = 4;  // keep every k-th column and row of each kept frame
  std::chrono::milliseconds flush_period{1000};  // at most this much is lost if killed
};

struct RecorderStats {
  std::map<std::string, std::uint64_t> messages;  // per topic
  std::uint64_t bytes = 0;                        // all files
  std::vector<std::filesystem::path> files;
};

class Recorder {
 public:
  // Subscribes at once. Throws std::invalid_argument for a topic not in the registry.
  Recorder(ipc::Participant& participant, RecorderOptions options);
  ~Recorder();  // stop()
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Unsubscribes, closes the file (summary and footer). Idempotent.
  void stop();
  RecorderStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::record
