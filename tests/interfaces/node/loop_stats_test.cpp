// Loop statistics fed with controlled times: period, jitter percentiles, overruns, windows.
#include "felis/node/loop_stats.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>

namespace felis::node {
namespace {

using namespace std::chrono_literals;

constexpr Duration kPeriod = 10ms;

TEST(LoopStats, PerfectLoopHasNominalPeriodAndNoJitter) {
  LoopStats stats("loop", kPeriod);
  for (int k = 0; k < 100; ++k) {
    const Time t = k * kPeriod;
    stats.record(t, t, 1ms);
  }
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_EQ(s.name, "loop");
  EXPECT_EQ(s.nominal_period, kPeriod);
  EXPECT_EQ(s.ticks, 100U);
  EXPECT_EQ(s.mean_period, kPeriod);
  EXPECT_EQ(s.jitter_p99, Duration(0));
  EXPECT_EQ(s.jitter_max, Duration(0));
  EXPECT_EQ(s.overruns, 0U);
  EXPECT_EQ(s.window_samples, 99U);  // one period per pair of ticks
  EXPECT_EQ(s.mean_duration, 1ms);
  EXPECT_EQ(s.max_duration, 1ms);
}

TEST(LoopStats, JitterPercentileAndMax) {
  // Period i is nominal + i us for i = 1..100: |jitter| samples are 1..100 us.
  LoopStats stats("loop", kPeriod);
  Time t{0};
  stats.record(t, t, 0ms);
  for (int i = 1; i <= 100; ++i) {
    t += kPeriod + std::chrono::microseconds(i);
    stats.record(t, t, 0ms);
  }
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_EQ(s.window_samples, 100U);
  EXPECT_EQ(s.jitter_p99, 99us);  // nearest rank: the 99th of 100 sorted samples
  EXPECT_EQ(s.jitter_max, 100us);
  EXPECT_EQ(s.mean_period, kPeriod + Duration(50500ns));
}

TEST(LoopStats, EarlyAndLateTicksBothCountAsJitter) {
  LoopStats stats("loop", kPeriod);
  stats.record(0ms, 0ms, 0ms);
  stats.record(10ms, 13ms, 0ms);  // period 13 ms: 3 ms late
  stats.record(20ms, 20ms, 0ms);  // period 7 ms: 3 ms short
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_EQ(s.jitter_max, 3ms);
  EXPECT_EQ(s.jitter_p99, 3ms);
  EXPECT_EQ(s.max_lateness, 3ms);
  EXPECT_EQ(s.mean_period, kPeriod);
}

TEST(LoopStats, PercentileCoversOnlyTheLastWindowButMaxIsKept) {
  LoopStats stats("loop", kPeriod);
  Time t{0};
  stats.record(t, t, 0ms);
  for (int i = 0; i < 100; ++i) {  // bad start: 5 ms jitter
    t += kPeriod + 5ms;
    stats.record(t, t, 0ms);
  }
  for (std::size_t i = 0; i < LoopStats::kWindow; ++i) {  // then a perfect window
    t += kPeriod;
    stats.record(t, t, 0ms);
  }
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_EQ(s.window_samples, LoopStats::kWindow);
  EXPECT_EQ(s.jitter_p99, Duration(0));
  EXPECT_EQ(s.jitter_max, 5ms);
  EXPECT_EQ(s.ticks, 1U + 100U + LoopStats::kWindow);
}

TEST(LoopStats, OverrunsCountLongCallbacksAndMissedTicks) {
  LoopStats stats("loop", kPeriod);
  stats.record(0ms, 0ms, 2ms);
  stats.record(10ms, 10ms, 10ms);  // exactly the period: not an overrun
  stats.record(20ms, 20ms, 25ms);  // overran
  stats.record(50ms, 50ms, 1ms, 2);  // deadlines 30 and 40 ms were skipped
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_EQ(s.long_callbacks, 1U);
  EXPECT_EQ(s.missed_ticks, 2U);
  EXPECT_EQ(s.overruns, 3U);
  EXPECT_EQ(s.max_duration, 25ms);
  EXPECT_EQ(s.ticks, 4U);
}

TEST(LoopStats, RestartMeasuresNoPeriodAcrossAGap) {
  LoopStats stats("loop", kPeriod);
  stats.record(0ms, 0ms, 0ms);
  stats.record(10ms, 10ms, 0ms);
  stats.restart();
  stats.record(1000ms, 1000ms, 0ms);
  stats.record(1010ms, 1010ms, 0ms);
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_EQ(s.ticks, 4U);
  EXPECT_EQ(s.window_samples, 2U);
  EXPECT_EQ(s.jitter_max, Duration(0));
  EXPECT_EQ(s.mean_period, kPeriod);
}

TEST(LoopStats, ResetClearsEverything) {
  LoopStats stats("loop", kPeriod);
  stats.record(0ms, 0ms, 50ms);
  stats.record(10ms, 30ms, 0ms, 1);
  stats.reset();
  const LoopStatsSnapshot s = stats.snapshot();
  EXPECT_EQ(s.ticks, 0U);
  EXPECT_EQ(s.overruns, 0U);
  EXPECT_EQ(s.window_samples, 0U);
  EXPECT_EQ(s.jitter_max, Duration(0));
  EXPECT_EQ(s.mean_period, Duration(0));
}

TEST(LoopStats, RejectsNonPositivePeriod) {
  EXPECT_THROW(LoopStats("x", Duration(0)), std::invalid_argument);
}

}  // namespace
}  // namespace felis::node
