#include "felis/node/clock.h"

namespace felis::node {

Clock::~Clock() = default;

Time SystemClock::now() const {
  return std::chrono::duration_cast<Time>(std::chrono::system_clock::now().time_since_epoch());
}

bool SystemClock::sleep_until(Time t, std::stop_token stop) const {
  const auto deadline = std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(t));
  std::mutex m;
  std::condition_variable_any cv;
  std::unique_lock lock(m);
  // Returns only on stop or at the deadline: the predicate is never true otherwise.
  cv.wait_until(lock, stop, deadline, [] { return false; });
  return !stop.stop_requested();
}

Time SimClock::now() const { return Time(now_ns_.load(std::memory_order_acquire)); }

ClockUpdate SimClock::set(Time t) {
  ClockUpdate update;
  {
    const std::lock_guard lock(mutex_);
    const std::int64_t previous = now_ns_.load(std::memory_order_relaxed);
    if (!has_time_.load(std::memory_order_relaxed)) {
      update = ClockUpdate::kFirst;
    } else if (t.count() > previous) {
      update = ClockUpdate::kAdvanced;
    } else if (t.count() == previous) {
      update = ClockUpdate::kUnchanged;
    } else {
      update = ClockUpdate::kJumpedBack;
      epoch_.fetch_add(1, std::memory_order_acq_rel);
    }
    now_ns_.store(t.count(), std::memory_order_release);
    has_time_.store(true, std::memory_order_release);
  }
  cv_.notify_all();
  const std::lock_guard lock(listeners_mutex_);
  for (auto& [id, listener] : listeners_) listener(update, t);
  return update;
}

WaitResult SimClock::wait_impl(Time t, const std::chrono::steady_clock::time_point* wall_deadline,
                               std::stop_token stop) const {
  std::unique_lock lock(mutex_);
  const std::uint64_t start_epoch = epoch_.load(std::memory_order_acquire);
  const auto done = [&] {
    return (has_time() && now() >= t) || epoch() != start_epoch;
  };
  bool finished = false;
  if (wall_deadline != nullptr) {
    finished = cv_.wait_until(lock, stop, *wall_deadline, done);
  } else {
    finished = cv_.wait(lock, stop, done);
  }
  if (epoch() != start_epoch) return WaitResult::kJumpedBack;
  if (finished) return WaitResult::kReached;
  if (stop.stop_requested()) return WaitResult::kStopped;
  return WaitResult::kTimedOut;
}

WaitResult SimClock::wait_until(Time t, std::stop_token stop) const {
  return wait_impl(t, nullptr, std::move(stop));
}

WaitResult SimClock::wait_until(Time t, std::chrono::steady_clock::time_point wall_deadline,
                                std::stop_token stop) const {
  return wait_impl(t, &wall_deadline, std::move(stop));
}

bool SimClock::sleep_until(Time t, std::stop_token stop) const {
  return wait_until(t, std::move(stop)) == WaitResult::kReached;
}

SimClock::ListenerId SimClock::add_listener(Listener listener) {
  const std::lock_guard lock(listeners_mutex_);
  const ListenerId id = next_listener_++;
  listeners_.emplace(id, std::move(listener));
  return id;
}

void SimClock::remove_listener(ListenerId id) {
  const std::lock_guard lock(listeners_mutex_);
  listeners_.erase(id);
}

std::shared_ptr<Clock> make_clock(bool use_sim_time) {
  if (use_sim_time) return std::make_shared<SimClock>();
  return std::make_shared<SystemClock>();
}

}  // namespace felis::node
