#include "felis/record/mcap.h"

#include <unistd.h>

#include <array>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

namespace felis::record {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian serialization of the spec's primitive types.
class Buf {
 public:
  explicit Buf(std::vector<std::uint8_t>& out) : out_(out) {}
  template <class T>
  Buf& num(T v) {
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // x86-64 and aarch64 are little-endian
    out_.insert(out_.end(), b, b + sizeof(T));
    return *this;
  }
  Buf& str(const std::string& s) {
    num<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
    return *this;
  }
  Buf& bytes32(std::span<const std::uint8_t> b) {
    num<std::uint32_t>(static_cast<std::uint32_t>(b.size()));
    out_.insert(out_.end(), b.begin(), b.end());
    return *this;
  }
  Buf& raw(std::span<const std::uint8_t> b) {
    out_.insert(out_.end(), b.begin(), b.end());
    return *this;
  }
  Buf& string_map(const std::map<std::string, std::string>& m) {
    std::vector<std::uint8_t> inner;
    Buf b(inner);
    for (const auto& [k, v] : m) b.str(k).str(v);
    return bytes32(inner);
  }

 private:
  std::vector<std::uint8_t>& out_;
};

void append_record(std::vector<std::uint8_t>& out, std::uint8_t op, const std::vector<std::uint8_t>& body) {
  Buf b(out);
  b.num<std::uint8_t>(op).num<std::uint64_t>(body.size()).raw(body);
}

const std::array<std::uint32_t, 256>& crc_table() {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> data, std::uint32_t crc) {
  const auto& t = crc_table();
  crc = ~crc;
  for (auto b : data) crc = t[(crc ^ b) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

McapWriter::McapWriter(const std::filesystem::path& path, McapWriterOptions options)
    : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot create " + path.string() + ": " + std::strerror(errno));
  write_bytes(kMagic, sizeof kMagic);
  std::vector<std::uint8_t> header;
  Buf(header).str(options_.profile).str(options_.library);
  write_record(kHeader, header);
  std::fflush(file_);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {
  }
}

void McapWriter::write_bytes(const void* data, std::size_t n) {
  if (std::fwrite(data, 1, n, file_) != n) throw std::runtime_error("write to " + path_.string() + " failed");
  offset_ += n;
}

void McapWriter::write_record(std::uint8_t opcode, const std::vector<std::uint8_t>& body) {
  std::vector<std::uint8_t> rec;
  append_record(rec, opcode, body);
  write_bytes(rec.data(), rec.size());
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     std::span<const std::uint8_t> data) {
  const std::uint16_t id = next_schema_++;
  std::vector<std::uint8_t> body;
  Buf(body).num<std::uint16_t>(id).str(name).str(encoding).bytes32(data);
  write_record(kSchema, body);
  std::fflush(file_);
  schema_records_.push_back(std::move(body));
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const std::uint16_t id = next_channel_++;
  std::vector<std::uint8_t> body;
  Buf(body).num<std::uint16_t>(id).num<std::uint16_t>(schema_id).str(topic).str(message_encoding).string_map(metadata);
  write_record(kChannel, body);
  std::fflush(file_);
  channel_records_.push_back(std::move(body));
  return id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                       std::uint64_t publish_time, std::span<const std::uint8_t> data) {
  if (closed_) throw std::logic_error("McapWriter::write after close");
  if (chunk_.empty()) {
    chunk_start_ = chunk_end_ = log_time;
  }
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Buf b(chunk_);
  b.num<std::uint8_t>(kMessage)
      .num<std::uint64_t>(2 + 4 + 8 + 8 + data.size())
      .num<std::uint16_t>(channel_id)
      .num<std::uint32_t>(sequence)
      .num<std::uint64_t>(log_time)
      .num<std::uint64_t>(publish_time)
      .raw(data);
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (stats_.message_count == 0 || log_time < stats_.message_start_time) stats_.message_start_time = log_time;
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_bytes ||
      chunk_end_ - chunk_start_ >= static_cast<std::uint64_t>(options_.chunk_duration.count()))
    flush_chunk();
}

void McapWriter::flush() {
  if (!closed_) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  const std::uint64_t chunk_offset = offset_;
  std::vector<std::uint8_t> body;
  Buf(body)
      .num<std::uint64_t>(chunk_start_)
      .num<std::uint64_t>(chunk_end_)
      .num<std::uint64_t>(chunk_.size())
      .num<std::uint32_t>(crc32(chunk_))
      .str("")
      .num<std::uint64_t>(chunk_.size())
      .raw(chunk_);
  write_record(kChunk, body);
  const std::uint64_t chunk_length = offset_ - chunk_offset;
  // One MessageIndex per channel in the chunk, right after it.
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::vector<std::uint8_t> inner;
    Buf ib(inner);
    for (const auto& [t, off] : entries) ib.num<std::uint64_t>(t).num<std::uint64_t>(off);
    std::vector<std::uint8_t> idx;
    Buf(idx).num<std::uint16_t>(channel).bytes32(inner);
    index_offsets[channel] = offset_;
    write_record(kMessageIndex, idx);
  }
  std::vector<std::uint8_t> ci;
  Buf cb(ci);
  cb.num<std::uint64_t>(chunk_start_).num<std::uint64_t>(chunk_end_).num<std::uint64_t>(chunk_offset).num<std::uint64_t>(
      chunk_length);
  std::vector<std::uint8_t> offsets;
  Buf ob(offsets);
  for (const auto& [channel, off] : index_offsets) ob.num<std::uint16_t>(channel).num<std::uint64_t>(off);
  cb.bytes32(offsets)
      .num<std::uint64_t>(offset_ - indexes_start)
      .str("")
      .num<std::uint64_t>(chunk_.size())
      .num<std::uint64_t>(chunk_.size());
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  std::fflush(file_);
  if (options_.fsync_chunks) fdatasync(fileno(file_));
}

void McapWriter::close() {
  if (closed_ || !file_) return;
  flush_chunk();
  closed_ = true;
  std::vector<std::uint8_t> data_end;
  Buf(data_end).num<std::uint32_t>(0);
  write_record(kDataEnd, data_end);

  const std::uint64_t summary_start = offset_;
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, const std::vector<std::vector<std::uint8_t>>& bodies) {
    if (bodies.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& b : bodies) write_record(op, b);
    groups.push_back({op, start, offset_ - start});
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  std::vector<std::uint8_t> st;
  Buf sb(st);
  sb.num<std::uint64_t>(stats_.message_count)
      .num<std::uint16_t>(static_cast<std::uint16_t>(schema_records_.size()))
      .num<std::uint32_t>(static_cast<std::uint32_t>(channel_records_.size()))
      .num<std::uint32_t>(0)
      .num<std::uint32_t>(0)
      .num<std::uint32_t>(static_cast<std::uint32_t>(stats_.chunk_count))
      .num<std::uint64_t>(stats_.message_start_time)
      .num<std::uint64_t>(stats_.message_end_time);
  std::vector<std::uint8_t> counts;
  Buf counts_b(counts);
  for (const auto& [c, n] : stats_.channel_message_counts) counts_b.num<std::uint16_t>(c).num<std::uint64_t>(n);
  sb.bytes32(counts);
  group(kStatistics, {st});
  group(kChunkIndex, chunk_indexes_);

  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    std::vector<std::uint8_t> so;
    Buf(so).num<std::uint8_t>(g.op).num<std::uint64_t>(g.start).num<std::uint64_t>(g.length);
    write_record(kSummaryOffset, so);
  }
  std::vector<std::uint8_t> footer;
  Buf(footer).num<std::uint64_t>(summary_start).num<std::uint64_t>(summary_offset_start).num<std::uint32_t>(0);
  write_record(kFooter, footer);
  write_bytes(kMagic, sizeof kMagic);
  std::fflush(file_);
  if (options_.fsync_chunks) fdatasync(fileno(file_));
  std::fclose(file_);
  file_ = nullptr;
}

std::vector<std::uint8_t> file_descriptor_set(const google::protobuf::Descriptor* descriptor) {
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> seen;
  // Dependencies first, as protoc writes them.
  std::function<void(const google::protobuf::FileDescriptor*)> add = [&](const google::protobuf::FileDescriptor* f) {
    if (!seen.insert(f->name()).second) return;
    for (int i = 0; i < f->dependency_count(); ++i) add(f->dependency(i));
    f->CopyTo(set.add_file());
  };
  add(descriptor->file());
  std::vector<std::uint8_t> out(set.ByteSizeLong());
  set.SerializeToArray(out.data(), static_cast<int>(out.size()));
  return out;
}

namespace {

// Bounds-checked little-endian reader over one record body.
class Reader {
 public:
  Reader(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  template <class T>
  T num() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string str() {
    const auto len = num<std::uint32_t>();
    need(len);
    std::string s(reinterpret_cast<const char*>(p_ + at_), len);
    at_ += len;
    return s;
  }
  std::vector<std::uint8_t> bytes(std::size_t len) {
    need(len);
    std::vector<std::uint8_t> b(p_ + at_, p_ + at_ + len);
    at_ += len;
    return b;
  }
  std::vector<std::uint8_t> rest() { return bytes(n_ - at_); }
  std::map<std::string, std::string> string_map() {
    const auto len = num<std::uint32_t>();
    need(len);
    Reader inner(p_ + at_, len);
    at_ += len;
    std::map<std::string, std::string> m;
    while (!inner.done()) {
      auto k = inner.str();
      m[k] = inner.str();
    }
    return m;
  }
  bool done() const { return at_ >= n_; }
  std::size_t at() const { return at_; }

 private:
  void need(std::size_t k) const {
    if (at_ + k > n_) throw std::runtime_error("record field runs past its record");
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t at_ = 0;
};

void read_records(const std::uint8_t* data, std::size_t size, std::size_t base, McapContents& out, bool in_chunk);

bool handle(std::uint8_t op, Reader body, std::size_t where, McapContents& out) {
  switch (op) {
    case kHeader:
      out.profile = body.str();
      out.library = body.str();
      return true;
    case kSchema: {
      McapSchema s;
      s.id = body.num<std::uint16_t>();
      s.name = body.str();
      s.encoding = body.str();
      s.data = body.bytes(body.num<std::uint32_t>());
      out.schemas[s.id] = std::move(s);
      return true;
    }
    case kChannel: {
      McapChannel c;
      c.id = body.num<std::uint16_t>();
      c.schema_id = body.num<std::uint16_t>();
      c.topic = body.str();
      c.message_encoding = body.str();
      c.metadata = body.string_map();
      out.channels[c.id] = std::move(c);
      return true;
    }
    case kMessage: {
      McapMessage m;
      m.channel_id = body.num<std::uint16_t>();
      m.sequence = body.num<std::uint32_t>();
      m.log_time = body.num<std::uint64_t>();
      m.publish_time = body.num<std::uint64_t>();
      m.data = body.rest();
      out.messages.push_back(std::move(m));
      return true;
    }
    case kChunk: {
      body.num<std::uint64_t>();
      body.num<std::uint64_t>();
      const auto uncompressed = body.num<std::uint64_t>();
      const auto crc = body.num<std::uint32_t>();
      const auto compression = body.str();
      const auto len = body.num<std::uint64_t>();
      if (!compression.empty()) throw std::runtime_error("chunk compression '" + compression + "' not supported");
      const auto records = body.bytes(len);
      if (records.size() != uncompressed) throw std::runtime_error("chunk size mismatch");
      if (crc != 0 && crc32(records) != crc) throw std::runtime_error("chunk CRC mismatch at offset " + std::to_string(where));
      read_records(records.data(), records.size(), 0, out, true);
      return true;
    }
    case kStatistics: {
      McapStatistics s;
      s.message_count = body.num<std::uint64_t>();
      body.num<std::uint16_t>();
      body.num<std::uint32_t>();
      body.num<std::uint32_t>();
      body.num<std::uint32_t>();
      s.chunk_count = body.num<std::uint32_t>();
      s.message_start_time = body.num<std::uint64_t>();
      s.message_end_time = body.num<std::uint64_t>();
      const auto len = body.num<std::uint32_t>();
      for (std::size_t read = 0; read < len; read += 10) {
        const auto c = body.num<std::uint16_t>();
        s.channel_message_counts[c] = body.num<std::uint64_t>();
      }
      out.statistics = s;
      return true;
    }
    case kDataEnd:
      return false;  // end of the data section
    default:
      return true;  // indexes and records we do not need
  }
}

void read_records(const std::uint8_t* data, std::size_t size, std::size_t base, McapContents& out, bool in_chunk) {
  std::size_t at = 0;
  while (at < size) {
    if (size - at < 9) throw std::runtime_error("truncated record header at offset " + std::to_string(base + at));
    const std::uint8_t op = data[at];
    std::uint64_t len;
    std::memcpy(&len, data + at + 1, 8);
    if (len > size - at - 9)
      throw std::runtime_error("truncated record (opcode " + std::to_string(op) + ") at offset " +
                               std::to_string(base + at));
    Reader body(data + at + 9, len);
    const bool go_on = handle(op, body, base + at, out);
    at += 9 + len;
    if (!go_on && !in_chunk) {
      // After DataEnd: summary records (for statistics), footer, closing magic.
      while (at + 9 <= size) {
        const std::uint8_t sop = data[at];
        std::uint64_t slen;
        std::memcpy(&slen, data + at + 1, 8);
        if (slen > size - at - 9) throw std::runtime_error("truncated summary");
        if (sop == kFooter) {
          at += 9 + slen;
          out.complete = size - at == 8 && std::memcmp(data + at, kMagic, 8) == 0;
          if (!out.complete) out.problem = "footer not followed by the closing magic";
          return;
        }
        out.has_summary = true;
        if (sop == kStatistics) handle(sop, Reader(data + at + 9, slen), base + at, out);
        at += 9 + slen;
      }
      throw std::runtime_error("no footer after the data section");
    }
  }
}

}  // namespace

McapContents read_mcap(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::vector<std::uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < 8 || std::memcmp(file.data(), kMagic, 8) != 0)
    throw std::runtime_error(path.string() + ": not an MCAP file (bad magic)");
  McapContents out;
  try {
    read_records(file.data() + 8, file.size() - 8, 8, out, false);
    if (!out.complete && out.problem.empty()) out.problem = "file ends without DataEnd/Footer (truncated)";
  } catch (const std::exception& e) {
    out.complete = false;
    out.problem = e.what();
  }
  return out;
}

}  // namespace felis::record
