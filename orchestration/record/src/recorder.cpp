#include "felis/record/recorder.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <google/protobuf/descriptor.h>
#include <spdlog/spdlog.h>

#include "felis/ipc/frame_channel.h"
#include "felis/registry/topic_registry.h"
#include "felis/v1/sensors.pb.h"

namespace felis::record {

namespace {

std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

bool selected(const RecorderOptions& o, std::string_view topic) {
  const auto in = [&](const std::vector<std::string>& v) { return std::find(v.begin(), v.end(), topic) != v.end(); };
  return (o.topics.empty() || in(o.topics)) && !in(o.exclude);
}

}  // namespace

struct Recorder::Impl {
  struct Channel {
    std::string topic;
    const google::protobuf::Descriptor* descriptor;
    std::uint16_t id = 0;
    std::uint32_t sequence = 0;
    std::string qos;
  };

  RecorderOptions options;
  mutable std::mutex mutex;
  std::unique_ptr<McapWriter> writer;
  std::vector<Channel> channels;  // index = position in the subscription list
  RecorderStats stats;
  std::uint64_t bytes_closed = 0;
  std::chrono::steady_clock::time_point file_started;
  int file_index = 0;
  std::uint64_t cloud_frames_seen = 0;
  v1::PointCloud cloud_msg;
  std::vector<std::uint8_t> cloud_bytes;

  std::vector<std::unique_ptr<ipc::RawSubscriber>> subscribers;
  std::unique_ptr<ipc::FrameSubscriber<ipc::PointCloudFrame>> cloud;

  std::mutex flush_mutex;
  std::condition_variable flush_cv;
  bool stopping = false;
  std::thread flusher;
  bool stopped = false;

  std::filesystem::path next_path() {
    if (!options.split_bytes && !options.split_duration) return options.output;
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "_%03d", file_index);
    auto p = options.output;
    p.replace_filename(options.output.stem().string() + suffix + options.output.extension().string());
    return p;
  }

  // With the mutex held.
  void open_file() {
    const auto path = next_path();
    ++file_index;
    McapWriterOptions wo;
    wo.chunk_duration = options.flush_period;
    wo.library = "felis record";
    writer = std::make_unique<McapWriter>(path, wo);
    std::map<std::string, std::uint16_t> schema_ids;
    for (auto& c : channels) {
      const auto name = c.descriptor->full_name();
      if (!schema_ids.count(name)) schema_ids[name] = writer->add_schema(name, "protobuf", file_descriptor_set(c.descriptor));
      c.id = writer->add_channel(schema_ids[name], c.topic, "protobuf", {{"qos", c.qos}});
    }
    stats.files.push_back(path);
    file_started = std::chrono::steady_clock::now();
  }

  void close_file() {
    if (!writer) return;
    writer->close();
    bytes_closed += writer->bytes_written();
    writer.reset();
  }

  void maybe_split() {
    const bool too_big = options.split_bytes && writer->bytes_written() >= *options.split_bytes;
    const bool too_long = options.split_duration && std::chrono::steady_clock::now() - file_started >= *options.split_duration;
    if (too_big || too_long) {
      close_file();
      open_file();
    }
  }

  void write(std::size_t channel, std::span<const std::uint8_t> bytes, std::int64_t publish_ns) {
    std::lock_guard lock(mutex);
    if (!writer) return;
    auto& c = channels[channel];
    writer->write(c.id, c.sequence++, wall_ns(), static_cast<std::uint64_t>(std::max<std::int64_t>(publish_ns, 0)), bytes);
    ++stats.messages[c.topic];
    maybe_split();
  }

  void on_cloud(std::size_t channel, const ipc::PointCloudFrame& f, const ipc::SampleMeta& meta) {
    if (cloud_frames_seen++ % static_cast<std::uint64_t>(options.cloud_every_nth) != 0) return;
    const auto k = static_cast<std::uint32_t>(options.cloud_point_stride);
    cloud_msg.Clear();
    auto* h = cloud_msg.mutable_header();
    h->set_stamp_ns(f.header.stamp_ns);
    h->set_seq(f.header.seq);
    h->set_frame_id(std::string(f.header.frame_id, strnlen(f.header.frame_id, sizeof f.header.frame_id)));
    const std::uint32_t width = (f.width + k - 1) / k, height = (f.height + k - 1) / k;
    cloud_msg.set_width(width);
    cloud_msg.set_height(height);
    auto* xyz = cloud_msg.mutable_xyz();
    xyz->Reserve(static_cast<int>(3 * width * height));
    for (std::uint32_t r = 0; r < f.height; r += k)
      for (std::uint32_t col = 0; col < f.width; col += k) {
        const auto& p = f.points[std::size_t{r} * f.width + col];
        xyz->Add(p.x);
        xyz->Add(p.y);
        xyz->Add(p.z);
      }
    cloud_bytes.resize(cloud_msg.ByteSizeLong());
    cloud_msg.SerializeToArray(cloud_bytes.data(), static_cast<int>(cloud_bytes.size()));
    write(channel, cloud_bytes, meta.source_stamp_ns);
  }

  void flush_loop() {
    std::unique_lock lock(flush_mutex);
    while (!stopping) {
      flush_cv.wait_for(lock, options.flush_period);
      std::lock_guard w(mutex);
      if (writer) writer->flush();
    }
  }
};

Recorder::Recorder(ipc::Participant& participant, RecorderOptions options) : impl_(std::make_unique<Impl>()) {
  auto& im = *impl_;
  im.options = std::move(options);
  if (im.options.cloud_every_nth < 1 || im.options.cloud_point_stride < 1)
    throw std::invalid_argument("recorder: cloud_every_nth and cloud_point_stride must be >= 1");
  for (const auto& t : im.options.topics) registry::require_topic(t);
  for (const auto& t : im.options.exclude) registry::require_topic(t);
  for (const auto& spec : registry::topics()) {
    if (!selected(im.options, spec.name)) continue;
    const auto* d = spec.encoding == registry::Encoding::kPlainFrame ? v1::PointCloud::descriptor()
                                                                    : registry::message_descriptor(spec);
    if (!d) throw std::runtime_error("recorder: no schema for " + std::string(spec.type));
    im.channels.push_back({std::string(spec.name), d, 0, 0, std::string(registry::to_string(spec.qos))});
  }
  {
    std::lock_guard lock(im.mutex);
    im.open_file();
  }
  for (std::size_t i = 0; i < im.channels.size(); ++i) {
    const auto& spec = registry::require_topic(im.channels[i].topic);
    if (spec.encoding == registry::Encoding::kPlainFrame) {
      im.cloud = std::make_unique<ipc::FrameSubscriber<ipc::PointCloudFrame>>(
          participant, spec, [&im, i](const ipc::PointCloudFrame& f, const ipc::SampleMeta& m) { im.on_cloud(i, f, m); });
      continue;
    }
    im.subscribers.push_back(participant.create_subscriber(
        std::string(spec.name), std::string(spec.type), ipc::options_for(spec),
        [&im, i](std::span<const std::uint8_t> bytes, const ipc::SampleMeta& m) { im.write(i, bytes, m.source_stamp_ns); }));
  }
  im.flusher = std::thread([&im] { im.flush_loop(); });
}

Recorder::~Recorder() { stop(); }

void Recorder::stop() {
  auto& im = *impl_;
  if (im.stopped) return;
  im.stopped = true;
  im.subscribers.clear();
  im.cloud.reset();
  {
    std::lock_guard lock(im.flush_mutex);
    im.stopping = true;
  }
  im.flush_cv.notify_all();
  if (im.flusher.joinable()) im.flusher.join();
  std::lock_guard lock(im.mutex);
  im.close_file();
}

RecorderStats Recorder::stats() const {
  std::lock_guard lock(impl_->mutex);
  RecorderStats s = impl_->stats;
  s.bytes = impl_->bytes_closed + (impl_->writer ? impl_->writer->bytes_written() : 0);
  return s;
}

}  // namespace felis::record
