// MCAP files (https://mcap.dev/spec, format version 0), written and read from the public
// specification: no MCAP library is packaged for Debian.
//
// The writer is crash-safe by construction: messages are buffered in a chunk that is written
// whole (and flushed to the kernel, optionally fsynced) when it spans `chunk_duration` of log
// time or `chunk_bytes`; schemas and channels are written to the data section as soon as they
// are added. A recorder killed at any moment therefore leaves a file whose complete chunks
// (all but at most the last `chunk_duration`) read with any streaming MCAP reader. close()
// writes the summary (schemas, channels, statistics, chunk indexes) and the footer, so that
// indexed readers (Foxglove Studio, @mcap/core's McapIndexedReader) seek directly.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace google::protobuf {
class Descriptor;
}

namespace felis::record {

struct McapWriterOptions {
  std::chrono::nanoseconds chunk_duration = std::chrono::seconds(1);  // of log time
  std::size_t chunk_bytes = 4u * 1024u * 1024u;
  bool fsync_chunks = false;  // fdatasync after each chunk (slower; survives power loss)
  std::string library = "felis";
  std::string profile;  // "" for protobuf
};

struct McapStatistics {
  std::uint64_t message_count = 0;
  std::uint64_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

class McapWriter {
 public:
  // Creates (truncates) the file. Throws std::runtime_error naming the path on failure.
  McapWriter(const std::filesystem::path& path, McapWriterOptions options = {});
  ~McapWriter();  // close()
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids start at 1. `data` for encoding "protobuf" is a serialized FileDescriptorSet.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, std::span<const std::uint8_t> data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  // Times in ns since the Unix epoch. Messages may come in any time order.
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time, std::uint64_t publish_time,
             std::span<const std::uint8_t> data);
  // Writes the open chunk now (e.g. on a timer, so that a quiet recorder is crash-safe too).
  void flush();
  // Writes the summary and footer; later calls do nothing.
  void close();

  std::uint64_t bytes_written() const { return offset_; }
  const McapStatistics& statistics() const { return stats_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct ChannelInfo;
  struct ChunkIndexEntry;
  void write_bytes(const void* data, std::size_t n);
  void write_record(std::uint8_t opcode, const std::vector<std::uint8_t>& body);
  void flush_chunk();

  std::filesystem::path path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;
  bool closed_ = false;

  std::vector<std::vector<std::uint8_t>> schema_records_;   // bodies, for the summary
  std::vector<std::vector<std::uint8_t>> channel_records_;  // bodies, for the summary
  std::uint16_t next_schema_ = 1, next_channel_ = 1;

  std::vector<std::uint8_t> chunk_;  // records of the open chunk
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // channel -> (time, offset)
  std::vector<std::vector<std::uint8_t>> chunk_indexes_;  // ChunkIndex bodies, for the summary
  McapStatistics stats_;
};

// A serialized FileDescriptorSet holding `descriptor`'s file and all its dependencies, the
// schema data MCAP's protobuf encoding expects.
std::vector<std::uint8_t> file_descriptor_set(const google::protobuf::Descriptor* descriptor);

struct McapMessage {
  std::uint16_t channel_id;
  std::uint32_t sequence;
  std::uint64_t log_time;
  std::uint64_t publish_time;
  std::vector<std::uint8_t> data;
};

struct McapSchema {
  std::uint16_t id;
  std::string name, encoding;
  std::vector<std::uint8_t> data;
};

struct McapChannel {
  std::uint16_t id, schema_id;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

// Everything a sequential read found. A file cut short (crashed writer) reads up to its last
// complete record: `complete` is false and `problem` says where it stopped.
struct McapContents {
  std::string profile, library;
  std::map<std::uint16_t, McapSchema> schemas;
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMessage> messages;  // in file order
  bool complete = false;              // footer and closing magic found
  bool has_summary = false;
  std::optional<McapStatistics> statistics;
  std::string problem;
};

// Reads a whole file sequentially (uncompressed chunks). Throws only when the file cannot be
// opened or does not start with the MCAP magic.
McapContents read_mcap(const std::filesystem::path& path);

std::uint32_t crc32(std::span<const std::uint8_t> data, std::uint32_t crc = 0);

}  // namespace felis::record
