// The host-side URG driver against the byte-level emulator on a pty (no DDS): the handshake,
// streamed scans of the emulated wall, and the faults: bad checksums, lost scans, unplug/replug.
#include "felis/hal/lrf/urg_driver.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <thread>
#include <vector>

#include "felis/hal/lrf/scan_conversion.h"
#include "felis/serial/serial_port.h"
#include "felis/hal/lrf/urg_emulator.h"
#include "felis/testing/driver_recorder.h"

using namespace felis::hal::lrf;
using namespace std::chrono_literals;

namespace {

std::filesystem::path link_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("felis_" + name + "_" + std::to_string(getpid()));
}

// Records what a driver reports.
struct Recorder : felis::testing::DriverRecorder<UrgScan, UrgEvent> {
  UrgDriver make(const std::filesystem::path& port) {
    UrgDriverConfig c;
    c.name = "lrf test";
    c.port = port;
    c.scan_timeout = 400ms;
    c.reconnect_period = 100ms;
    return UrgDriver(c, on_reading(), on_event());
  }
};

}  // namespace

TEST(UrgDriver, ConnectsAndStreamsScansOfTheEmulatedWall) {
  const auto link = link_path("urg_a");
  UrgEmulator emu({.link = link, .wall_distance = 1.5});
  emu.start();
  Recorder rec;
  auto driver = rec.make(link);
  driver.start();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 5; }, 10s));
  driver.stop();
  std::lock_guard l(rec.m);
  EXPECT_TRUE(rec.has_event(UrgEvent::Kind::kConnected, "URG-04LX"));
  const UrgScan& s = rec.readings.back();
  EXPECT_EQ(s.sensor.amin, 44);
  EXPECT_EQ(s.sensor.amax, 725);
  ASSERT_EQ(s.scan.values.size(), 682u);
  // The front step 384 is value index 340 and sees the wall straight ahead.
  EXPECT_EQ(s.scan.values[384 - 44], 1500u);
  const auto g = scan_geometry(s.sensor, s.scan.request);
  for (std::size_t i = 0; i < s.scan.values.size(); ++i) {
    const double a = g.angle_min + i * g.angle_increment;
    const float r = range_of(s.sensor, s.scan.values[i]);
    if (std::cos(a) > 0.3) {
      EXPECT_NEAR(r, 1.5 / std::cos(a), 1e-3) << i;
    } else if (std::cos(a) <= 0) {
      EXPECT_TRUE(std::isinf(r)) << i;
    }
  }
  // Successive time stamps are one scan period apart.
  const auto& prev = rec.readings[rec.readings.size() - 2];
  EXPECT_NEAR(static_cast<double>(s.scan.timestamp - prev.scan.timestamp), 100.0, 30.0);
}

TEST(UrgDriver, ChecksumFaultDropsOneScanWithAPreciseMessageAndStreamingContinues) {
  const auto link = link_path("urg_b");
  UrgEmulator emu({.link = link});
  emu.start();
  Recorder rec;
  auto driver = rec.make(link);
  driver.start();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 2; }, 10s));
  emu.corrupt_scans(1);
  ASSERT_TRUE(rec.wait([&] { return rec.has_event(UrgEvent::Kind::kBadScan); }, 5s));
  std::size_t after;
  {
    std::lock_guard l(rec.m);
    after = rec.readings.size();
    EXPECT_TRUE(rec.has_event(UrgEvent::Kind::kBadScan, "lrf test: scan dropped: MD0044072501000: line"));
    EXPECT_TRUE(rec.has_event(UrgEvent::Kind::kBadScan, "checksum mismatch (got"));
  }
  EXPECT_TRUE(rec.wait([&] { return rec.readings.size() >= after + 3; }, 5s));
  std::lock_guard l(rec.m);
  EXPECT_FALSE(rec.has_event(UrgEvent::Kind::kTimeout));
  EXPECT_FALSE(rec.has_event(UrgEvent::Kind::kDisconnected));
}

TEST(UrgDriver, DroppedScansAreReportedFromTheTimeStampGap) {
  const auto link = link_path("urg_c");
  UrgEmulator emu({.link = link});
  emu.start();
  Recorder rec;
  auto driver = rec.make(link);
  driver.start();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 2; }, 10s));
  emu.drop_scans(2);
  ASSERT_TRUE(rec.wait([&] { return rec.has_event(UrgEvent::Kind::kMissedScans); }, 5s));
  std::lock_guard l(rec.m);
  EXPECT_TRUE(rec.has_event(UrgEvent::Kind::kMissedScans, "2 scan(s) missing")) << rec.events.back().message;
}

TEST(UrgDriver, UnplugIsReportedAndReplugReconnects) {
  const auto link = link_path("urg_d");
  UrgEmulator emu({.link = link});
  emu.start();
  Recorder rec;
  auto driver = rec.make(link);
  driver.start();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 2; }, 10s));
  emu.unplug();
  ASSERT_TRUE(rec.wait(
      [&] { return rec.has_event(UrgEvent::Kind::kDisconnected) || rec.has_event(UrgEvent::Kind::kTimeout); }, 5s));
  ASSERT_TRUE(rec.wait([&] { return rec.has_event(UrgEvent::Kind::kConnectFailed, "No such file"); }, 5s));
  std::size_t before;
  {
    std::lock_guard l(rec.m);
    before = rec.readings.size();
  }
  emu.replug();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= before + 3; }, 10s));
  std::lock_guard l(rec.m);
  int connects = 0;
  for (const auto& e : rec.events) connects += e.kind == UrgEvent::Kind::kConnected;
  EXPECT_EQ(connects, 2);
}

TEST(UrgEmulator, AnswersGdOnlyWithTheLaserOnAndIiWithItsState) {
  const auto link = link_path("urg_e");
  UrgEmulator emu({.link = link, .wall_distance = 0.8});
  emu.start();
  felis::serial::SerialPort port;
  ASSERT_TRUE(port.open(link)) << port.error();
  scip::ResponseFramer f;
  auto ask = [&](const std::string& cmd) {
    port.write_all(cmd);
    std::string bytes;
    for (int i = 0; i < 100; ++i) {
      if (auto t = f.next()) return *t;
      bytes.clear();
      port.read_some(bytes, 20ms);
      f.feed(bytes);
    }
    return std::string();
  };
  scip::RangeRequest gd;
  gd.continuous = false;
  scip::Response r;
  ASSERT_TRUE(scip::parse_response(ask(scip::range_command(gd)), r));
  EXPECT_EQ(r.status, "10");  // laser off
  ASSERT_TRUE(scip::parse_response(ask("BM\n"), r));
  EXPECT_EQ(r.status, "00");
  ASSERT_TRUE(scip::parse_response(ask(scip::range_command(gd)), r));
  scip::Scan scan;
  ASSERT_TRUE(scip::decode_scan(r, scan));
  EXPECT_EQ(scan.values[384 - 44], 800u);
  ASSERT_TRUE(scip::parse_response(ask("II\n"), r));
  std::vector<scip::InfoLine> info;
  ASSERT_TRUE(scip::decode_info(r, info));
  bool laser_on = false;
  for (const auto& l : info) laser_on |= l.key == "LASR" && l.value == "ON";
  EXPECT_TRUE(laser_on);
  ASSERT_TRUE(scip::parse_response(ask("XX\n"), r));
  EXPECT_EQ(r.status, "0E");  // undefined command
}
