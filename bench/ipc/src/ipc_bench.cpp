#include "felis/bench/ipc_bench.h"

#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "felis/ipc/frame_channel.h"
#include "felis/process/child_process.h"

namespace felis::bench {

namespace {

using Clock = std::chrono::steady_clock;  // CLOCK_MONOTONIC: one time base for all processes
constexpr std::uint64_t kWarmupBit = 1ull << 62;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

#pragma pack(push, 4)
struct BenchHeader {
  std::int64_t sent_ns;
  std::uint64_t seq;
};
template <std::size_t N>
struct BenchFrame {
  static constexpr const char* kTypeName = N == 64 ? "felis::bench::Frame64"
                                           : N == 65536 ? "felis::bench::Frame64KiB"
                                                        : "felis::bench::Frame1_8MB";
  BenchHeader header;
  std::uint8_t payload[N - sizeof(BenchHeader)];
};
#pragma pack(pop)
static_assert(sizeof(BenchFrame<64>) == 64);
static_assert(sizeof(BenchFrame<65536>) == 65536);
static_assert(sizeof(BenchFrame<1'838'672>) == 1'838'672);
static_assert(ipc::PlainFrame<BenchFrame<64>>);

struct Percentiles {
  double p50_us = 0, p99_us = 0, max_us = 0;
  std::size_t samples = 0;
};

Percentiles summarize(std::vector<double> us) {
  Percentiles p;
  p.samples = us.size();
  if (us.empty()) return p;
  std::sort(us.begin(), us.end());
  auto at = [&](double q) { return us[std::min(us.size() - 1, static_cast<std::size_t>(q * (us.size() - 1) + 0.5))]; };
  p.p50_us = at(0.50);
  p.p99_us = at(0.99);
  p.max_us = us.back();
  return p;
}

std::string json_point(const std::string& mode, std::size_t size, double rate, const Percentiles& p,
                       std::uint64_t lost, const char* wakeup, const char* qos) {
  std::ostringstream o;
  o.precision(6);
  o << "{\"bench\":\"ipc\",\"mode\":\"" << mode << "\",\"size_bytes\":" << size << ",\"rate_hz\":" << rate
    << ",\"p50_us\":" << p.p50_us << ",\"p99_us\":" << p.p99_us << ",\"max_us\":" << p.max_us
    << ",\"samples\":" << p.samples << ",\"lost\":" << lost;
  if (wakeup) o << ",\"wakeup\":\"" << wakeup << "\"";
  if (qos) o << ",\"qos\":\"" << qos << "\"";
  o << "}";
  return o.str();
}

std::optional<IpcMode> mode_from(const std::string& s) {
  if (s == "zero_copy") return IpcMode::kZeroCopy;
  if (s == "shm_copy") return IpcMode::kShmCopy;
  if (s == "udp_loopback") return IpcMode::kUdpLoopback;
  return std::nullopt;
}

ipc::TransportConfig transport_for(IpcMode m) {
  auto c = ipc::TransportConfig::from_environment();
  if (m == IpcMode::kUdpLoopback) c.shared_memory = false;
  return c;
}

// The peer's last argument carries the wake-up and the QoS: "listener", "waitset",
// "listener+reliable", "waitset+reliable" (the CLI passes exactly five peer arguments).
std::string peer_arg(Wakeup w, bool reliable) {
  return std::string(w == Wakeup::kWaitSet ? "waitset" : "listener") + (reliable ? "+reliable" : "");
}

ipc::FrameOptions frame_options_for(IpcMode m, Wakeup w, bool reliable) {
  ipc::FrameOptions o;
  // Default: the sensor-data class of the frame topics (registry: the ToF cloud), best effort
  // keep-last 8; the peer counts sequence gaps, so losses show in "lost". Reliable makes every
  // take() send an ACKNACK to the writer before the callback runs (+50-60 us p50 on a 2-core VM).
  o.endpoint.qos = reliable ? ipc::QosClass::kCommand : ipc::QosClass::kSensorData;
  o.endpoint.depth = 8;
  o.delivery = m == IpcMode::kZeroCopy ? ipc::FrameDelivery::kZeroCopy : ipc::FrameDelivery::kCopy;
  o.dispatch = w == Wakeup::kWaitSet ? ipc::FrameDispatch::kWaitSet : ipc::FrameDispatch::kListener;
  return o;
}

std::string topic_for(IpcMode m, std::size_t size) { return std::string("/bench/ipc/") + to_string(m) + "/" + std::to_string(size); }

template <std::size_t N>
int peer_typed(IpcMode mode, double rate, std::size_t samples, Wakeup wakeup, bool reliable) {
  ipc::Participant p("bench_ipc_peer", transport_for(mode));
  std::mutex m;
  std::condition_variable done_cv;
  std::vector<double> latencies;
  latencies.reserve(samples);
  std::uint64_t expected_seq = 0, lost = 0;
  bool done = false;
  const auto options = frame_options_for(mode, wakeup, reliable);
  ipc::FrameSubscriber<BenchFrame<N>> sub(p, topic_for(mode, N), options,
                                          [&](const BenchFrame<N>& f, const ipc::SampleMeta&) {
                                            const auto t = now_ns();
                                            std::lock_guard lock(m);
                                            if (f.header.seq == UINT64_MAX) {
                                              done = true;
                                              done_cv.notify_one();
                                              return;
                                            }
                                            // Warm-up samples carry bit 62; the count runs on across both.
                                            const std::uint64_t seq = f.header.seq & ~kWarmupBit;
                                            if (seq > expected_seq) lost += seq - expected_seq;
                                            expected_seq = seq + 1;
                                            if (f.header.seq & kWarmupBit) return;
                                            if (latencies.size() < samples)
                                              latencies.push_back(static_cast<double>(t - f.header.sent_ns) / 1e3);
                                          });
  std::cout << "ready" << std::endl;
  // Blocks without polling: a main thread waking every few ms would compete with the measured
  // wake-ups on a 2-core machine.
  const auto timeout = std::chrono::duration<double>(static_cast<double>(samples) / rate + 30.0);
  std::unique_lock lock(m);
  done_cv.wait_for(lock, timeout, [&] { return done; });
  std::cout << json_point(to_string(mode), N, rate, summarize(latencies), lost,
                          wakeup == Wakeup::kWaitSet ? "waitset" : "listener", reliable ? "reliable" : "best_effort")
            << std::endl;
  return 0;
}

template <std::size_t N>
int publish_typed(IpcMode mode, double rate, std::size_t samples, int warmup, Wakeup wakeup, bool reliable) {
  ipc::Participant p("bench_ipc_pub", transport_for(mode));
  ipc::FramePublisher<BenchFrame<N>> pub(p, topic_for(mode, N), frame_options_for(mode, wakeup, reliable));
  if (!pub.wait_for_subscribers(1, std::chrono::seconds(20))) return 2;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  auto next = Clock::now();
  std::unique_ptr<BenchFrame<N>> copy_buffer(new BenchFrame<N>);
  std::memset(copy_buffer.get(), 0, sizeof(BenchFrame<N>));
  auto send = [&](std::uint64_t seq) {
    if (mode == IpcMode::kZeroCopy) {
      auto loan = pub.loan();
      if (!loan) return false;
      (*loan)->header.seq = seq;
      (*loan)->header.sent_ns = now_ns();
      return pub.publish(std::move(*loan)) == ipc::PublishResult::kOk;
    }
    copy_buffer->header.seq = seq;
    copy_buffer->header.sent_ns = now_ns();
    return pub.publish_copy(*copy_buffer) == ipc::PublishResult::kOk;
  };
  std::uint64_t seq = 0;
  for (int i = 0; i < warmup; ++i, ++seq) {
    send(seq | kWarmupBit);
    next += period;
    std::this_thread::sleep_until(next);
  }
  for (std::size_t i = 0; i < samples; ++i, ++seq) {
    send(seq);
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  send(UINT64_MAX);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  return 0;
}

template <class F>
int dispatch_size(std::size_t size, F&& f) {
  switch (size) {
    case 64: return f(std::integral_constant<std::size_t, 64>{});
    case 65536: return f(std::integral_constant<std::size_t, 65536>{});
    case 1'838'672: return f(std::integral_constant<std::size_t, 1'838'672>{});
    default: return 64;
  }
}

Percentiles memcpy_reference(std::size_t size, std::size_t samples) {
  std::vector<std::uint8_t> a(size, 1), b(size, 2);
  std::vector<double> us;
  us.reserve(samples);
  for (std::size_t i = 0; i < samples; ++i) {
    a[i % size] = static_cast<std::uint8_t>(i);
    const auto t0 = Clock::now();
    std::memcpy(b.data(), a.data(), size);
    const auto t1 = Clock::now();
    asm volatile("" : : "r"(b.data()) : "memory");
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  return summarize(us);
}

// One-way latency of a bare wake-up: the parent writes a stamp into a pipe, a blocked child
// reads it. This is what any cross-process notification costs at this rate on this machine.
Percentiles pipe_reference(double rate, std::size_t samples) {
  int to_child[2], to_parent[2];
  if (pipe(to_child) != 0 || pipe(to_parent) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(to_child[1]);
    close(to_parent[0]);
    std::vector<double> us;
    us.reserve(samples);
    std::int64_t stamp = 0;
    while (read(to_child[0], &stamp, sizeof stamp) == sizeof stamp) {
      const auto t = now_ns();
      if (stamp < 0) break;
      us.push_back(static_cast<double>(t - stamp) / 1e3);
    }
    const auto p = summarize(us);
    const double out[4] = {p.p50_us, p.p99_us, p.max_us, static_cast<double>(p.samples)};
    (void)!write(to_parent[1], out, sizeof out);
    _exit(0);
  }
  close(to_child[0]);
  close(to_parent[1]);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  auto next = Clock::now() + std::chrono::milliseconds(50);
  for (std::size_t i = 0; i < samples; ++i) {
    std::this_thread::sleep_until(next);
    const auto stamp = now_ns();
    (void)!write(to_child[1], &stamp, sizeof stamp);
    next += period;
  }
  const std::int64_t end = -1;
  (void)!write(to_child[1], &end, sizeof end);
  double in[4] = {};
  (void)!read(to_parent[0], in, sizeof in);
  close(to_child[1]);
  close(to_parent[0]);
  waitpid(pid, nullptr, 0);
  return Percentiles{in[0], in[1], in[2], static_cast<std::size_t>(in[3])};
}

}  // namespace

const char* to_string(IpcMode m) {
  switch (m) {
    case IpcMode::kZeroCopy: return "zero_copy";
    case IpcMode::kShmCopy: return "shm_copy";
    case IpcMode::kUdpLoopback: return "udp_loopback";
  }
  return "?";
}

int run_ipc_bench_peer(const std::vector<std::string>& args) {
  if (args.size() != 5) return 64;
  const auto mode = mode_from(args[0]);
  if (!mode) return 64;
  const std::size_t size = std::stoul(args[1]);
  const double rate = std::stod(args[2]);
  const std::size_t samples = std::stoul(args[3]);
  const Wakeup w = args[4].starts_with("waitset") ? Wakeup::kWaitSet : Wakeup::kListener;
  const bool reliable = args[4].ends_with("+reliable");
  return dispatch_size(size,
                       [&](auto n) { return peer_typed<decltype(n)::value>(*mode, rate, samples, w, reliable); });
}

int run_ipc_bench(const IpcBenchOptions& o, std::ostream& out, std::ostream& err) {
  for (auto s : o.sizes) {
    if (s != 64 && s != 65536 && s != 1'838'672) {
      err << "bench ipc: size " << s << " not supported (64, 65536, 1838672)\n";
      return 64;
    }
  }
  utsname u{};
  uname(&u);
  out << "{\"bench\":\"ipc\",\"record\":\"run\",\"host\":\"" << u.nodename << "\",\"kernel\":\"" << u.release
      << "\",\"cpus\":" << std::thread::hardware_concurrency() << ",\"seconds_per_point\":" << o.seconds_per_point
      << ",\"wakeup\":\"" << (o.wakeup == Wakeup::kWaitSet ? "waitset" : "listener") << "\",\"qos\":\""
      << (o.reliable ? "reliable" : "best_effort") << "\"}" << std::endl;
  for (auto size : o.sizes) {
    out << json_point("memcpy", size, 0, memcpy_reference(size, 1000), 0, nullptr, nullptr) << std::endl;
  }
  for (auto rate : o.rates_hz) {
    const auto n = static_cast<std::size_t>(std::max(50.0, rate * o.seconds_per_point));
    out << json_point("pipe_wakeup", 8, rate, pipe_reference(rate, n), 0, nullptr, nullptr) << std::endl;
  }
  int failures = 0;
  for (auto mode : o.modes) {
    for (auto size : o.sizes) {
      for (auto rate : o.rates_hz) {
        const auto samples = static_cast<std::size_t>(std::max(50.0, rate * o.seconds_per_point));
        std::vector<std::string> argv = {o.self_exe.string()};
        argv.insert(argv.end(), o.peer_args.begin(), o.peer_args.end());
        for (const auto& a : {std::string(to_string(mode)), std::to_string(size), std::to_string(rate),
                              std::to_string(samples), peer_arg(o.wakeup, o.reliable)})
          argv.push_back(a);
        process::ChildProcess peer(argv);
        if (!peer.expect_line("ready", std::chrono::seconds(20))) {
          err << "bench ipc: subscriber for " << to_string(mode) << "/" << size << " did not start\n";
          ++failures;
          continue;
        }
        const int rc = dispatch_size(size, [&](auto n) {
          return publish_typed<decltype(n)::value>(mode, rate, samples, o.warmup_samples, o.wakeup, o.reliable);
        });
        const auto line = peer.expect_line("{", std::chrono::seconds(40));
        if (rc != 0 || !line) {
          err << "bench ipc: " << to_string(mode) << "/" << size << "/" << rate << " Hz failed\n";
          ++failures;
          continue;
        }
        out << *line << std::endl;
        peer.wait_exit(std::chrono::seconds(5));
      }
    }
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace felis::bench
