#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace felis::bench {

enum class IpcMode { kZeroCopy, kShmCopy, kUdpLoopback };
enum class Wakeup { kListener, kWaitSet };

struct IpcBenchOptions {
  std::vector<IpcMode> modes = {IpcMode::kZeroCopy, IpcMode::kShmCopy, IpcMode::kUdpLoopback};
  std::vector<std::size_t> sizes = {64, 64 * 1024, 1'838'672};  // 1.8 MB: one fused ToF cloud
  std::vector<double> rates_hz = {100.0, 1000.0};
  double seconds_per_point = 3.0;  // measuring time per (mode, size, rate)
  int warmup_samples = 20;
  Wakeup wakeup = Wakeup::kListener;
  // Frame QoS of every mode. false: the sensor-data class of the frame topics (best effort,
  // keep-last 8). true: reliable keep-last 8, which costs an ACKNACK per sample on the reader.
  bool reliable = false;
  std::filesystem::path self_exe;  // the executable that serves the subscriber side
  std::vector<std::string> peer_args;  // arguments that make self_exe run run_ipc_bench_peer()
};

// Runs every point as publisher (this process) against a subscriber process and writes one JSON
// object per line to `out`: first a run record (host, build, options), then per point
// {"mode","size_bytes","rate_hz","p50_us","p99_us","max_us","samples","lost","wakeup","qos"},
// plus the physical references "memcpy" (per size) and "pipe_wakeup" (per rate). One-way
// latencies from CLOCK_MONOTONIC stamps shared by both processes. Returns 0 on success.
int run_ipc_bench(const IpcBenchOptions& options, std::ostream& out, std::ostream& err);

// Subscriber side: `args` = mode size rate samples wakeup[+reliable]. Prints "ready" then one JSON
// result line.
int run_ipc_bench_peer(const std::vector<std::string>& args);

const char* to_string(IpcMode m);

}  // namespace felis::bench
