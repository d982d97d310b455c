// One thread of execution for a node: posted tasks and periodic timers, run one at a time.
//
// Callbacks never run concurrently with each other, so a node's state needs no locks as long
// as other threads (DDS listeners, signal handlers) hand work over through post().
//
// Time base of timers:
//   - a SystemClock (or any non-sim Clock): deadlines on std::chrono::steady_clock, slept
//     with absolute sleep_until-style waits;
//   - a SimClock: deadlines in simulation time. A timer fires when set() moves sim time to or
//     past its deadline (set() wakes the executor), never because wall time passed. Timers are
//     armed at the first sim time sample; after a backward jump every timer is re-anchored at
//     the new time (first tick one period later) and no period is measured across the jump.
// In both, a timer's first tick is one period after it is added (or armed), and a loop more
// than one period late skips the missed deadlines (counted, see timer.h / loop_stats.h).
// Callback run time is measured on the same time base.
//
// Exceptions thrown by tasks or timer callbacks go to the error handler if one is set (the
// loop goes on); without one, the first is rethrown from spin() / spin_once() after the rest of
// the batch ran. (In a thread from start() an unhandled one ends in std::terminate: a node that
// uses start() sets a handler.)
//
// Steady state (no add/cancel, posts within the capacity reached so far) allocates nothing
// per tick, apart from what a std::function with a large capture allocates in post().
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

#include "felis/node/clock.h"
#include "felis/node/loop_stats.h"
#include "felis/node/timer.h"

namespace felis::node {

class Executor {
 public:
  // `source`: the timer name, or "task" for posted tasks.
  using ErrorHandler = std::function<void(std::string_view source, std::exception_ptr error)>;

  explicit Executor(std::shared_ptr<Clock> clock);
  ~Executor();  // stop(), join the thread of start(); pending tasks are dropped
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  // Thread-safe, also from callbacks. Throws std::invalid_argument for period <= 0 or an empty
  // callback.
  TimerId add_timer(PeriodicTimer timer);
  // Thread-safe. False if unknown. A callback already running finishes; no tick starts after.
  bool cancel_timer(TimerId id);
  // Thread-safe. A disabled timer does not fire (e.g. while its node is inactive). Enabling
  // re-anchors it (first tick one period after enabling) and starts a new period series in its
  // statistics, so the pause is neither a burst of missed ticks nor a jitter sample. False if
  // unknown.
  bool set_timer_enabled(TimerId id, bool enabled);
  std::optional<LoopStatsSnapshot> stats(TimerId id) const;
  std::vector<LoopStatsSnapshot> stats() const;  // every timer, in creation order

  // Thread-safe. Runs `task` on the executor's thread, in post order. False (task dropped)
  // after stop().
  bool post(std::function<void()> task);

  // Set before spinning; throws std::logic_error while spinning.
  void set_error_handler(ErrorHandler handler);

  // Runs callbacks on the caller's thread until stop().
  void spin();
  // Waits up to `timeout` (wall time) for work, then runs the posted tasks and due timers that
  // are ready at that moment, each once. Returns the number of callbacks run (0 on timeout or
  // after stop()). For tests and for embedding in an outer loop.
  std::size_t spin_once(Duration timeout);
  // Runs spin() on a thread owned by the executor. Throws std::logic_error if already spinning.
  void start();
  // Thread-safe, final: spin() returns after the callback in progress; later spins return at
  // once. Does not join (safe from a callback); the destructor joins.
  void stop();
  bool stopped() const;

  const std::shared_ptr<Clock>& clock() const { return clock_; }

 private:
  struct TimerEntry;
  Time base_now() const;
  Time sync_time_locked();
  bool work_ready_locked(Time base) const;
  std::size_t run_ready(std::unique_lock<std::mutex>& lock);
  std::size_t spin_once_impl(const std::chrono::steady_clock::time_point* wall_deadline);
  void spin_loop();
  void handle_error(std::string_view source, std::exception_ptr error);

  const std::shared_ptr<Clock> clock_;
  const std::shared_ptr<SimClock> sim_;  // null unless clock_ is a SimClock
  SimClock::ListenerId listener_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stopped_ = false;
  std::uint64_t seen_epoch_ = 0;    // SimClock epoch the timers are anchored in
  std::vector<std::shared_ptr<TimerEntry>> timers_;
  TimerId next_timer_id_ = 1;
  std::vector<std::function<void()>> tasks_;
  ErrorHandler error_handler_;

  // Used only by the spinning thread (reused buffers: no allocation per tick).
  std::vector<std::function<void()>> running_tasks_;
  std::vector<std::shared_ptr<TimerEntry>> due_;
  std::exception_ptr pending_error_;

  std::atomic<bool> spinning_{false};
  std::jthread thread_;
};

}  // namespace felis::node
