// Periodic timer descriptions, run by an Executor (executor.h).
//
// A timer ticks on an absolute grid: the k-th deadline is anchor + k * period, so periods do
// not drift. A loop late by more than one period does not burst to catch up: it runs once for
// the latest deadline passed and counts the skipped ones (TimerTick::missed, LoopStats).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "felis/node/clock.h"

namespace felis::node {

// What a timer callback is told about the tick it runs for.
struct TimerTick {
  Time now{0};            // the executor's Clock::now() at the start of the tick
  Time scheduled{0};      // the deadline on the timer's grid this tick serves (for stamps: with
                          // simulation time, now may be a clock step past it)
  Duration period{0};     // time since the previous tick started; the nominal period for the
                          // first tick (or the first after a clock jump)
  std::uint64_t missed = 0;  // deadlines skipped just before this tick
};

struct PeriodicTimer {
  std::string name;    // for statistics and error reports, e.g. "control_loop"
  Duration period{0};  // > 0, on the executor's clock (sim time for a SimClock)
  std::function<void(const TimerTick&)> callback;
};

using TimerId = std::uint64_t;  // 0 is never a valid id

}  // namespace felis::node
