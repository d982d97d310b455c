// Statistics of one periodic loop: achieved period, jitter, overruns, callback run time.
//
// Fed once per tick by the Executor (or by anything else running a loop); read from any thread
// through snapshot(). record() does not allocate: jitter samples go into a fixed ring buffer of
// the last kWindow ticks, from which snapshot() takes the 99th percentile.
//
// All times are on the loop's own time base: steady time for loops on the system clock,
// simulation time for loops on a SimClock (so a run replayed in lock-step gives the same
// figures).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>

#include "felis/node/clock.h"

namespace felis::node {

struct LoopStatsSnapshot {
  std::string name;
  Duration nominal_period{0};
  std::uint64_t ticks = 0;           // callbacks run
  std::uint64_t overruns = 0;        // long_callbacks + missed_ticks
  std::uint64_t long_callbacks = 0;  // callbacks that ran longer than the nominal period
  std::uint64_t missed_ticks = 0;    // deadlines skipped because the loop was > 1 period late
  Duration mean_period{0};           // mean time between consecutive tick starts; 0 if < 2 ticks
  Duration jitter_p99{0};            // 99th percentile of |period - nominal| over the window
  Duration jitter_max{0};            // max |period - nominal| since start or reset()
  Duration mean_duration{0};         // mean callback run time
  Duration max_duration{0};          // max callback run time
  Duration max_lateness{0};          // max (start - scheduled deadline)
  std::size_t window_samples = 0;    // jitter samples behind jitter_p99 (<= LoopStats::kWindow)
};

class LoopStats {
 public:
  static constexpr std::size_t kWindow = 1024;

  LoopStats(std::string name, Duration nominal_period);

  // One tick that was due at `scheduled`, started at `start` and ran for `duration`; `missed`
  // deadlines were skipped just before it. The period is measured from the previous start.
  void record(Time scheduled, Time start, Duration duration, std::uint64_t missed = 0);
  // The next tick starts a new period series (after a clock jump, a pause or re-activation):
  // no period is measured across the gap. Counters are kept.
  void restart();
  // Clears everything, counters included.
  void reset();

  LoopStatsSnapshot snapshot() const;
  Duration nominal_period() const { return nominal_period_; }

 private:
  const std::string name_;
  const Duration nominal_period_;

  mutable std::mutex mutex_;
  bool has_previous_ = false;
  Time previous_start_{0};
  std::uint64_t ticks_ = 0;
  std::uint64_t long_callbacks_ = 0;
  std::uint64_t missed_ticks_ = 0;
  std::int64_t period_sum_ns_ = 0;
  std::uint64_t period_samples_ = 0;
  std::int64_t duration_sum_ns_ = 0;
  Duration max_duration_{0};
  Duration max_lateness_{0};
  Duration jitter_max_{0};
  std::array<std::int64_t, kWindow> jitter_ns_{};  // ring buffer of |period - nominal|
  std::size_t jitter_head_ = 0;                    // next slot to write
  std::size_t jitter_count_ = 0;
};

}  // namespace felis::node
