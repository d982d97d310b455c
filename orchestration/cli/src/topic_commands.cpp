#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include "commands.h"
#include "felis/ipc/frame_channel.h"
#include "felis/ipc/participant.h"
#include "felis/registry/topic_registry.h"

namespace felis::cli {

namespace {

using Clock = std::chrono::steady_clock;
std::atomic<bool> g_interrupted{false};

void on_signal(int) { g_interrupted = true; }

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

const registry::TopicSpec* lookup(const std::string& name) {
  try {
    return &registry::require_topic(name);
  } catch (const std::out_of_range& e) {
    std::cerr << "felis: " << e.what() << "\n";
    return nullptr;
  }
}

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

// Receives every sample of a topic, whatever its encoding, as a callback on a middleware thread.
class AnySubscription {
 public:
  using OnMessage = std::function<void(const google::protobuf::Message*, const ipc::PointCloudFrame*)>;

  AnySubscription(ipc::Participant& p, const registry::TopicSpec& spec, OnMessage on) : on_(std::move(on)) {
    if (spec.encoding == registry::Encoding::kPlainFrame) {
      frames_ = std::make_unique<ipc::FrameSubscriber<ipc::PointCloudFrame>>(
          p, spec, [this](const ipc::PointCloudFrame& f, const ipc::SampleMeta&) { on_(nullptr, &f); });
      return;
    }
    const auto* d = registry::message_descriptor(spec);
    if (!d) throw std::runtime_error("no schema for " + std::string(spec.type));
    message_.reset(google::protobuf::MessageFactory::generated_factory()->GetPrototype(d)->New());
    raw_ = p.create_subscriber(std::string(spec.name), std::string(spec.type), ipc::options_for(spec),
                               [this](std::span<const std::uint8_t> bytes, const ipc::SampleMeta&) {
                                 message_->Clear();
                                 if (!message_->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
                                   raw_->count_rejected(true);
                                   return;
                                 }
                                 on_(message_.get(), nullptr);
                               });
  }
  ipc::SubscriberStats stats() const { return raw_ ? raw_->stats() : frames_->stats(); }

 private:
  OnMessage on_;
  std::unique_ptr<google::protobuf::Message> message_;
  std::unique_ptr<ipc::RawSubscriber> raw_;
  std::unique_ptr<ipc::FrameSubscriber<ipc::PointCloudFrame>> frames_;
};

std::string describe_frame(const ipc::PointCloudFrame& f, bool json) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                json ? "{\"stamp_ns\":%lld,\"seq\":%llu,\"frame_id\":\"%.31s\",\"width\":%u,\"height\":%u,\"sensor_mask\":%u}"
                     : "stamp_ns: %lld seq: %llu frame_id: \"%.31s\" width: %u height: %u sensor_mask: 0x%x",
                static_cast<long long>(f.header.stamp_ns), static_cast<unsigned long long>(f.header.seq),
                f.header.frame_id, f.width, f.height, f.sensor_mask);
  return buf;
}

}  // namespace

int topic_list(bool as_json) {
  const auto all = registry::topics();
  if (as_json) {
    for (const auto& t : all) {
      std::cout << "{\"name\":" << quoted(t.name) << ",\"type\":" << quoted(t.type)
                << ",\"encoding\":" << quoted(registry::to_string(t.encoding))
                << ",\"qos\":" << quoted(registry::to_string(t.qos)) << ",\"rate_hz\":" << t.nominal_rate_hz
                << ",\"deadline_ms\":" << t.deadline.count() << ",\"units\":" << quoted(t.units) << "}\n";
    }
    return kExitOk;
  }
  std::size_t w_name = 5, w_type = 4;
  for (const auto& t : all) {
    w_name = std::max(w_name, t.name.size());
    w_type = std::max(w_type, t.type.size());
  }
  std::printf("%-*s  %-*s  %-11s  %8s\n", static_cast<int>(w_name), "TOPIC", static_cast<int>(w_type), "TYPE", "QOS",
              "RATE_HZ");
  for (const auto& t : all) {
    std::printf("%-*s  %-*s  %-11s  %8.1f\n", static_cast<int>(w_name), std::string(t.name).c_str(),
                static_cast<int>(w_type), std::string(t.type).c_str(), std::string(registry::to_string(t.qos)).c_str(),
                t.nominal_rate_hz);
  }
  return kExitOk;
}

int topic_echo(const EchoOptions& o) {
  const auto* spec = lookup(o.topic);
  if (!spec) return kExitUsage;
  install_signal_handlers();
  ipc::Participant p("felis_topic_echo");
  std::mutex out_mutex;
  std::atomic<int> printed{0};
  google::protobuf::util::JsonPrintOptions jopt;
  jopt.preserve_proto_field_names = true;
  AnySubscription sub(p, *spec, [&](const google::protobuf::Message* m, const ipc::PointCloudFrame* f) {
    if (o.count && printed.load() >= *o.count) return;
    std::string text;
    if (f) {
      text = describe_frame(*f, o.json);
    } else if (o.json) {
      (void)google::protobuf::util::MessageToJsonString(*m, &text, jopt);
    } else {
      google::protobuf::TextFormat::PrintToString(*m, &text);
      text += "---";
    }
    std::lock_guard lock(out_mutex);
    std::cout << text << std::endl;
    ++printed;
  });
  const auto start = Clock::now();
  while (!g_interrupted) {
    if (o.count && printed.load() >= *o.count) break;
    if (o.timeout_s && Clock::now() - start > std::chrono::duration<double>(*o.timeout_s)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (o.count && printed.load() < *o.count) {
    std::cerr << "felis: topic echo " << o.topic << ": received " << printed.load() << " of " << *o.count
              << " messages before " << (g_interrupted ? "interrupt" : "timeout") << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

int topic_hz(const HzOptions& o) {
  const auto* spec = lookup(o.topic);
  if (!spec) return kExitUsage;
  install_signal_handlers();
  ipc::Participant p("felis_topic_hz");
  std::mutex m;
  std::deque<Clock::time_point> arrivals;
  std::uint64_t total = 0;
  AnySubscription sub(p, *spec, [&](const google::protobuf::Message*, const ipc::PointCloudFrame*) {
    std::lock_guard lock(m);
    arrivals.push_back(Clock::now());
    ++total;
  });
  const auto start = Clock::now();
  auto next_report = start + std::chrono::seconds(1);
  while (!g_interrupted) {
    if (o.duration_s && Clock::now() - start > std::chrono::duration<double>(*o.duration_s)) break;
    std::this_thread::sleep_until(next_report);
    next_report += std::chrono::seconds(1);
    std::lock_guard lock(m);
    const auto horizon = Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.window_s));
    while (!arrivals.empty() && arrivals.front() < horizon) arrivals.pop_front();
    if (arrivals.size() < 2) {
      std::printf("%s: no messages in the last %.1f s (received %llu)\n", o.topic.c_str(), o.window_s,
                  static_cast<unsigned long long>(total));
      std::fflush(stdout);
      continue;
    }
    double sum = 0, sum2 = 0, lo = 1e300, hi = 0;
    for (std::size_t i = 1; i < arrivals.size(); ++i) {
      const double dt = std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count();
      sum += dt;
      sum2 += dt * dt;
      lo = std::min(lo, dt);
      hi = std::max(hi, dt);
    }
    const double n = static_cast<double>(arrivals.size() - 1);
    const double mean = sum / n;
    const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    std::printf("%s: average rate %.2f Hz  min %.3f ms  max %.3f ms  std dev %.3f ms  window %zu\n", o.topic.c_str(),
                1.0 / mean, lo * 1e3, hi * 1e3, sd * 1e3, arrivals.size());
    std::fflush(stdout);
  }
  return total > 0 ? kExitOk : kExitFailure;
}

}  // namespace felis::cli
