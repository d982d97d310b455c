// Time for stamps and timers: the system clock, or simulation time driven by /clock.
//
// A node picks its clock once, at startup, from its use_sim_time setting (make_clock()); it is
// not switched at runtime, because timers scheduled on one time base cannot be carried over to
// another meaningfully. With sim time, now() is 0 until the first /clock sample arrives (as in
// ROS 2), and timers wait for that first sample before they are armed.
//
//   Time          nanoseconds since the clock's epoch: the Unix epoch for SystemClock, the
//                 simulation's own epoch (usually its start) for SimClock.
//   SystemClock   std::chrono::system_clock: stamps comparable across processes and hosts.
//                 Timers on a system clock are scheduled on std::chrono::steady_clock by the
//                 Executor, so NTP steps or date changes do not disturb periodic loops.
//   SimClock      set() by whoever receives /clock; monotonic except for explicit resets (a
//                 backwards set() is reported and wakes waiters, who re-anchor).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stop_token>

namespace felis::node {

using Time = std::chrono::nanoseconds;      // since the clock's epoch
using Duration = std::chrono::nanoseconds;  // a span of time on any clock

class Clock {
 public:
  virtual ~Clock();
  virtual Time now() const = 0;
  virtual bool is_sim() const { return false; }
  // Blocks until now() >= t. Returns true if t was reached, false if `stop` was requested first
  // or (sim time) the clock jumped backwards.
  virtual bool sleep_until(Time t, std::stop_token stop) const = 0;
};

class SystemClock final : public Clock {
 public:
  Time now() const override;
  bool sleep_until(Time t, std::stop_token stop) const override;
};

// What a SimClock::set() did.
enum class ClockUpdate : std::uint8_t {
  kFirst,       // first sample: the clock now has time
  kAdvanced,    // moved forward
  kUnchanged,   // same time as before
  kJumpedBack,  // moved backwards (simulation reset): accepted, epoch() incremented
};

// How a SimClock wait ended.
enum class WaitResult : std::uint8_t {
  kReached,     // sim time reached the target
  kStopped,     // the stop token was triggered
  kTimedOut,    // the wall-time deadline passed first
  kJumpedBack,  // the clock jumped backwards while waiting; re-anchor and wait again
};

class SimClock final : public Clock {
 public:
  using ListenerId = std::uint64_t;
  // Called on the thread calling set(), after the time changed. Must be quick and must not
  // call set(), add_listener() or remove_listener().
  using Listener = std::function<void(ClockUpdate, Time)>;

  Time now() const override;  // 0 until the first set()
  bool is_sim() const override { return true; }
  bool sleep_until(Time t, std::stop_token stop) const override;

  bool has_time() const { return has_time_.load(std::memory_order_acquire); }
  // Number of backward jumps so far.
  std::uint64_t epoch() const { return epoch_.load(std::memory_order_acquire); }

  // Thread-safe. Wakes every waiter whose target is reached, and all waiters on a jump back.
  ClockUpdate set(Time t);

  WaitResult wait_until(Time t, std::stop_token stop = {}) const;
  WaitResult wait_until(Time t, std::chrono::steady_clock::time_point wall_deadline,
                        std::stop_token stop = {}) const;

  // After remove_listener() returns, the listener is not running and will not be called again.
  ListenerId add_listener(Listener listener);
  void remove_listener(ListenerId id);

 private:
  WaitResult wait_impl(Time t, const std::chrono::steady_clock::time_point* wall_deadline,
                       std::stop_token stop) const;

  std::atomic<std::int64_t> now_ns_{0};
  std::atomic<bool> has_time_{false};
  std::atomic<std::uint64_t> epoch_{0};
  mutable std::mutex mutex_;  // serializes set() and guards waiting
  mutable std::condition_variable_any cv_;
  std::mutex listeners_mutex_;  // held while listeners run
  std::map<ListenerId, Listener> listeners_;
  ListenerId next_listener_ = 1;
};

// SimClock if use_sim_time, else SystemClock. Feed a SimClock through
// std::dynamic_pointer_cast<SimClock>(clock)->set(t) from the /clock subscription.
std::shared_ptr<Clock> make_clock(bool use_sim_time);

}  // namespace felis::node
