#include <csignal>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "commands.h"
#include "felis/record/recorder.h"

namespace felis::cli {

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int record(const RecordOptions& o) {
  record::RecorderOptions ro;
  ro.output = o.output;
  ro.topics = o.topics;
  ro.exclude = o.exclude;
  if (o.split_size_mb) ro.split_bytes = static_cast<std::uint64_t>(*o.split_size_mb * 1e6);
  if (o.split_duration_s) ro.split_duration = std::chrono::seconds(static_cast<long>(*o.split_duration_s));
  ro.cloud_every_nth = o.cloud_every_nth;
  ro.cloud_point_stride = o.cloud_point_stride;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ipc::Participant participant("felis_record");
  std::unique_ptr<record::Recorder> recorder;
  try {
    recorder = std::make_unique<record::Recorder>(participant, ro);
  } catch (const std::invalid_argument& e) {
    std::cerr << "felis: record: " << e.what() << "\n";
    return kExitUsage;
  }
  std::cerr << "felis: recording to " << o.output.string() << " (Ctrl-C to stop)\n";
  const auto start = std::chrono::steady_clock::now();
  while (!g_stop) {
    if (o.duration_s && std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(*o.duration_s)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  recorder->stop();
  const auto s = recorder->stats();
  std::uint64_t total = 0;
  for (const auto& [topic, n] : s.messages) {
    std::printf("%-40s %10llu\n", topic.c_str(), static_cast<unsigned long long>(n));
    total += n;
  }
  std::printf("recorded %llu messages, %.1f MB in", static_cast<unsigned long long>(total), static_cast<double>(s.bytes) / 1e6);
  for (const auto& f : s.files) std::printf(" %s", f.c_str());
  std::printf("\n");
  return kExitOk;
}

}  // namespace felis::cli
