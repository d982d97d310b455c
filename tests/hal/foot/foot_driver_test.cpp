// The host-side foot driver against the board emulator on a pty (no DDS).
#include "felis/hal/foot/foot_driver.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

#include "felis/hal/foot/foot_emulator.h"
#include "felis/testing/driver_recorder.h"

using namespace felis::hal::foot;
using namespace std::chrono_literals;

namespace {

std::filesystem::path link_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("felis_foot_" + name + "_" + std::to_string(getpid()));
}

struct Recorder : felis::testing::DriverRecorder<FootSample, FootEvent> {
  std::unique_ptr<FootDriver> make(const std::filesystem::path& port, std::uint16_t rate = 200) {
    FootDriverConfig c;
    c.port = port;
    c.rate_hz = rate;
    c.reconnect_period = 100ms;
    return std::make_unique<FootDriver>(c, on_reading(), on_event());
  }
};

}  // namespace

TEST(FootDriver, SetsTheRateAndDeliversTheBoardReadingsInOrder) {
  const auto link = link_path("a");
  FootEmulator emu({.link = link, .rate_hz = 50});
  emu.set_reading({100, 200, 300, 400}, 0x09);
  emu.start();
  Recorder rec;
  auto d = rec.make(link, 200);
  d->start();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 100; }, 10s));
  d->stop();
  EXPECT_EQ(emu.rate_hz(), 200);  // SET_RATE reached the board
  std::lock_guard l(rec.m);
  EXPECT_TRUE(rec.has_event(FootEvent::Kind::kConnected));
  const auto& s = rec.readings.back().sample;
  EXPECT_EQ(s.force_raw[0], 100);
  EXPECT_EQ(s.force_raw[3], 400);
  EXPECT_TRUE(s.touched(0));
  EXPECT_TRUE(s.touched(3));
  EXPECT_FALSE(s.touched(1));
  for (std::size_t i = 1; i < rec.readings.size(); ++i)
    EXPECT_EQ(lost_between(rec.readings[i - 1].sample.seq, rec.readings[i].sample.seq), 0) << i;
  EXPECT_FALSE(rec.has_event(FootEvent::Kind::kBadFrame));
}

TEST(FootDriver, CorruptAndDroppedFramesAreReportedPreciselyAndReadingGoesOn) {
  const auto link = link_path("b");
  FootEmulator emu({.link = link});
  emu.start();
  Recorder rec;
  auto d = rec.make(link);
  d->start();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 20; }, 10s));
  emu.corrupt_frames(1);
  ASSERT_TRUE(rec.wait([&] { return rec.has_event(FootEvent::Kind::kBadFrame); }, 5s));
  emu.drop_frames(3);
  ASSERT_TRUE(rec.wait([&] { return rec.has_event(FootEvent::Kind::kLostSamples, "3 sample(s) lost"); }, 5s)) << [&] {
    std::lock_guard l(rec.m);
    std::string all;
    for (const auto& e : rec.events) all += e.message + "\n";
    return all;
  }();
  std::size_t n;
  {
    std::lock_guard l(rec.m);
    n = rec.readings.size();
    EXPECT_TRUE(
        rec.has_event(FootEvent::Kind::kBadFrame, "foot board (" + link.string() + "): CRC mismatch in frame type 0x01"));
  }
  EXPECT_TRUE(rec.wait([&] { return rec.readings.size() >= n + 20; }, 5s));
  std::lock_guard l(rec.m);
  EXPECT_FALSE(rec.has_event(FootEvent::Kind::kTimeout));
}

TEST(FootDriver, UnplugIsReportedAndReplugReconnects) {
  const auto link = link_path("c");
  FootEmulator emu({.link = link});
  emu.start();
  Recorder rec;
  auto d = rec.make(link);
  d->start();
  ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 10; }, 10s));
  emu.unplug();
  ASSERT_TRUE(
      rec.wait([&] { return rec.has_event(FootEvent::Kind::kDisconnected) || rec.has_event(FootEvent::Kind::kTimeout); }, 5s));
  ASSERT_TRUE(rec.wait([&] { return rec.has_event(FootEvent::Kind::kConnectFailed, "No such file"); }, 5s));
  std::size_t n;
  {
    std::lock_guard l(rec.m);
    n = rec.readings.size();
  }
  emu.replug();
  EXPECT_TRUE(rec.wait([&] { return rec.readings.size() >= n + 20; }, 10s));
}
