// The other process of the IPC integration tests. Each mode does one thing and reports on stdout.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <random>
#include <string>
#include <thread>

#include "felis/ipc/channel.h"
#include "felis/ipc/frame_channel.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/system.pb.h"

using namespace felis;
using namespace std::chrono_literals;

namespace {

ipc::EndpointOptions reliable() {
  ipc::EndpointOptions o;
  o.qos = ipc::QosClass::kSystem;
  return o;
}

void say(const std::string& line) {
  std::cout << line << std::endl;
}

int stream(const std::string& topic, int count) {
  ipc::Participant p("peer_stream");
  ipc::Publisher<v1::SystemEvent> pub(p, topic, reliable());
  if (!pub.wait_for_subscribers(1, 20s)) return say("error no subscriber"), 2;
  const auto start = std::chrono::steady_clock::now();
  v1::SystemEvent e;
  e.set_kind("stream");
  for (int i = 0; i < count; ++i) {
    e.set_text(std::to_string(i));
    if (pub.publish(e) != ipc::PublishResult::kOk) return say("error publish " + std::to_string(i)), 3;
  }
  if (!pub.wait_for_acknowledgments(30s)) return say("error not acknowledged"), 4;
  std::cerr << "stream: " << count << " messages in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s\n";
  say("done " + std::to_string(count));
  return 0;
}

void fill_frame(ipc::PointCloudFrame& f, std::uint64_t seq, std::mt19937& rng) {
  f.header.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch()).count();
  f.header.seq = seq;
  std::memset(f.header.frame_id, 0, sizeof f.header.frame_id);
  std::strcpy(f.header.frame_id, "base_link");
  f.header.reserved = 0;
  f.width = ipc::PointCloudFrame::kSensorWidth;
  f.height = ipc::PointCloudFrame::kSensorHeight * ipc::PointCloudFrame::kSensors;
  f.sensor_mask = 0xF;
  f.neck_angle = 0;
  std::uniform_real_distribution<float> d(-4.f, 4.f);
  const float base = d(rng);
  for (std::size_t i = 0; i < f.point_count(); ++i) {
    f.points[i] = {base + static_cast<float>(i % 97) * 1e-3f, static_cast<float>(seq), static_cast<float>(i)};
  }
  f.header.checksum = ipc::frame_checksum(std::as_bytes(std::span(f.points, f.point_count())));
}

int frames(const std::string& topic, int count, double rate_hz) {
  ipc::Participant p("peer_frames");
  ipc::FramePublisher<ipc::PointCloudFrame> pub(p, topic, ipc::FrameOptions{});
  if (!pub.wait_for_subscribers(1, 20s)) return say("error no subscriber"), 2;
  std::this_thread::sleep_for(200ms);
  std::mt19937 rng(7);
  const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < count; ++i) {
    auto loan = pub.loan();
    if (!loan) return say("error no loan at " + std::to_string(i)), 3;
    fill_frame(**loan, static_cast<std::uint64_t>(i), rng);
    if (pub.publish(std::move(*loan)) != ipc::PublishResult::kOk) return say("error publish"), 4;
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(500ms);
  say("done loans=" + std::to_string(pub.loans_written()));
  return 0;
}

int mixed(const std::string& topic, int valid, int garbage, int nan) {
  ipc::Participant p("peer_mixed");
  ipc::Publisher<v1::Imu> pub(p, topic, reliable());
  if (!pub.wait_for_subscribers(1, 20s)) return say("error no subscriber"), 2;
  const std::vector<std::uint8_t> junk = {0xff, 0xff, 0xff, 0xff, 0x0f, 0x12, 0x99};
  v1::Imu imu;
  imu.mutable_angular_velocity()->set_x(0.5);
  int v = 0, g = 0, n = 0;
  while (v < valid || g < garbage || n < nan) {
    if (v < valid) {
      imu.mutable_angular_velocity()->set_x(0.5);
      pub.publish(imu);
      ++v;
    }
    if (g < garbage) {
      pub.raw().publish(junk);
      ++g;
    }
    if (n < nan) {
      imu.mutable_angular_velocity()->set_x(std::nan(""));
      pub.publish(imu);
      ++n;
    }
  }
  if (!pub.wait_for_acknowledgments(30s)) return say("error not acknowledged"), 4;
  say("done");
  return 0;
}

int ticker(const std::string& topic, double rate_hz) {
  ipc::Participant p("peer_ticker");
  ipc::Publisher<v1::SystemEvent> pub(p, topic, reliable());
  say("started " + std::to_string(getpid()));
  v1::SystemEvent e;
  e.set_kind("tick");
  e.set_source(std::to_string(getpid()));
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  while (true) {
    pub.publish(e);
    std::this_thread::sleep_for(period);
  }
}

int hold_frames(const std::string& topic) {
  ipc::Participant p("peer_hold");
  ipc::FramePublisher<ipc::PointCloudFrame> pub(p, topic, ipc::FrameOptions{});
  auto loan = pub.loan();
  if (loan) pub.publish(std::move(*loan));
  say("ready");
  while (true) std::this_thread::sleep_for(1s);
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> a(argv + 1, argv + argc);
  try {
    if (a.size() == 3 && a[0] == "stream") return stream(a[1], std::stoi(a[2]));
    if (a.size() == 4 && a[0] == "frames") return frames(a[1], std::stoi(a[2]), std::stod(a[3]));
    if (a.size() == 5 && a[0] == "mixed") return mixed(a[1], std::stoi(a[2]), std::stoi(a[3]), std::stoi(a[4]));
    if (a.size() == 3 && a[0] == "ticker") return ticker(a[1], std::stod(a[2]));
    if (a.size() == 2 && a[0] == "hold-frames") return hold_frames(a[1]);
  } catch (const std::exception& e) {
    say(std::string("error ") + e.what());
    return 1;
  }
  std::cerr << "usage: ipc_test_peer stream <topic> <n> | frames <topic> <n> <hz> | mixed <topic> <valid> <garbage> <nan>"
               " | ticker <topic> <hz> | hold-frames <topic>\n";
  return 64;
}
