#include "felis/node/executor.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace felis::node {

struct Executor::TimerEntry {
  TimerEntry(TimerId id_, PeriodicTimer t)
      : id(id_),
        name(std::move(t.name)),
        period(t.period),
        callback(std::move(t.callback)),
        stats(name, period) {}

  const TimerId id;
  const std::string name;
  const Duration period;
  const std::function<void(const TimerTick&)> callback;
  // Guarded by Executor::mutex_.
  bool armed = false;      // has a deadline (sim: waits for the first time sample)
  bool enabled = true;
  bool cancelled = false;
  Time next{0};            // next deadline on the time base
  bool has_last = false;
  Time last_start{0};
  LoopStats stats;         // has its own lock
};

namespace {
using SteadyTime = std::chrono::steady_clock::time_point;

SteadyTime to_steady(Time t) {
  return SteadyTime(std::chrono::duration_cast<std::chrono::steady_clock::duration>(t));
}

// Clears a flag on scope exit.
class FlagGuard {
 public:
  explicit FlagGuard(std::atomic<bool>& flag) : flag_(flag) {}
  ~FlagGuard() { flag_.store(false); }
  FlagGuard(const FlagGuard&) = delete;
  FlagGuard& operator=(const FlagGuard&) = delete;

 private:
  std::atomic<bool>& flag_;
};
}  // namespace

Executor::Executor(std::shared_ptr<Clock> clock)
    : clock_(std::move(clock)), sim_(std::dynamic_pointer_cast<SimClock>(clock_)) {
  if (!clock_) throw std::invalid_argument("Executor: null clock");
  if (clock_->is_sim() && !sim_) {
    throw std::invalid_argument("Executor: a clock with is_sim() must be a SimClock");
  }
  if (sim_) {
    seen_epoch_ = sim_->epoch();
    // Taking the lock orders the wake-up after the executor's last look at the time: no
    // notification can fall between its check and its wait.
    listener_ = sim_->add_listener([this](ClockUpdate, Time) {
      { const std::lock_guard lock(mutex_); }
      cv_.notify_all();
    });
  }
}

Executor::~Executor() {
  stop();
  if (thread_.joinable()) thread_.join();
  if (sim_) sim_->remove_listener(listener_);
}

Time Executor::base_now() const {
  if (sim_) return sim_->now();
  return std::chrono::duration_cast<Time>(
      std::chrono::steady_clock::now().time_since_epoch());
}

// Arms new timers and re-anchors all after a backward sim time jump. Returns the time base now.
Time Executor::sync_time_locked() {
  if (sim_) {
    if (!sim_->has_time()) return Time{0};
    const std::uint64_t epoch = sim_->epoch();  // before now(): a later jump is seen next time
    const Time base = sim_->now();
    if (epoch != seen_epoch_) {
      seen_epoch_ = epoch;
      for (const auto& t : timers_) {
        t->next = base + t->period;
        t->armed = true;
        t->has_last = false;
        t->stats.restart();
      }
    }
    for (const auto& t : timers_) {
      if (!t->armed) {
        t->next = base + t->period;
        t->armed = true;
      }
    }
    return base;
  }
  return base_now();
}

bool Executor::work_ready_locked(Time base) const {
  if (!tasks_.empty()) return true;
  return std::any_of(timers_.begin(), timers_.end(), [&](const auto& t) {
    return t->armed && t->enabled && !t->cancelled && base >= t->next;
  });
}

TimerId Executor::add_timer(PeriodicTimer timer) {
  if (timer.period <= Duration::zero()) {
    throw std::invalid_argument("Executor: timer '" + timer.name + "': period must be > 0");
  }
  if (!timer.callback) {
    throw std::invalid_argument("Executor: timer '" + timer.name + "': empty callback");
  }
  std::unique_lock lock(mutex_);
  const TimerId id = next_timer_id_++;
  auto entry = std::make_shared<TimerEntry>(id, std::move(timer));
  if (!sim_ || sim_->has_time()) {
    entry->next = base_now() + entry->period;
    entry->armed = true;
  }
  timers_.push_back(std::move(entry));
  lock.unlock();
  cv_.notify_all();  // a sleeping spin must recompute its wake-up time
  return id;
}

bool Executor::cancel_timer(TimerId id) {
  const std::lock_guard lock(mutex_);
  const auto it = std::find_if(timers_.begin(), timers_.end(),
                               [&](const auto& t) { return t->id == id; });
  if (it == timers_.end()) return false;
  (*it)->cancelled = true;
  timers_.erase(it);
  return true;
}

bool Executor::set_timer_enabled(TimerId id, bool enabled) {
  std::unique_lock lock(mutex_);
  const auto it = std::find_if(timers_.begin(), timers_.end(),
                               [&](const auto& t) { return t->id == id; });
  if (it == timers_.end()) return false;
  TimerEntry& t = **it;
  if (enabled && !t.enabled) {
    if (!sim_ || sim_->has_time()) {
      t.next = base_now() + t.period;
      t.armed = true;
    } else {
      t.armed = false;  // armed at the first sim time sample
    }
    t.has_last = false;
    t.stats.restart();
  }
  t.enabled = enabled;
  lock.unlock();
  cv_.notify_all();
  return true;
}

std::optional<LoopStatsSnapshot> Executor::stats(TimerId id) const {
  const std::lock_guard lock(mutex_);
  for (const auto& t : timers_) {
    if (t->id == id) return t->stats.snapshot();
  }
  return std::nullopt;
}

std::vector<LoopStatsSnapshot> Executor::stats() const {
  const std::lock_guard lock(mutex_);
  std::vector<LoopStatsSnapshot> out;
  out.reserve(timers_.size());
  for (const auto& t : timers_) out.push_back(t->stats.snapshot());
  return out;
}

bool Executor::post(std::function<void()> task) {
  {
    const std::lock_guard lock(mutex_);
    if (stopped_) return false;
    tasks_.push_back(std::move(task));
  }
  cv_.notify_all();
  return true;
}

void Executor::set_error_handler(ErrorHandler handler) {
  if (spinning_.load()) throw std::logic_error("Executor: set_error_handler while spinning");
  const std::lock_guard lock(mutex_);
  error_handler_ = std::move(handler);
}

void Executor::handle_error(std::string_view source, std::exception_ptr error) {
  if (error_handler_) {
    error_handler_(source, std::move(error));
  } else if (!pending_error_) {
    pending_error_ = std::move(error);
  }
}

std::size_t Executor::run_ready(std::unique_lock<std::mutex>& lock) {
  std::size_t count = 0;

  // Tasks posted so far, in order; tasks they post run in the next round.
  running_tasks_.swap(tasks_);
  lock.unlock();
  for (auto& task : running_tasks_) {
    try {
      task();
    } catch (...) {
      handle_error("task", std::current_exception());
    }
    ++count;
  }
  running_tasks_.clear();
  lock.lock();

  // Timers due now, each once.
  const Time base = sync_time_locked();
  due_.clear();
  for (const auto& t : timers_) {
    if (t->armed && t->enabled && !t->cancelled && base >= t->next) due_.push_back(t);
  }
  for (const auto& t : due_) {
    if (t->cancelled || !t->enabled) continue;  // by an earlier callback of this round
    const Time start = std::max(base_now(), t->next);
    const Duration late = start - t->next;
    const auto missed = static_cast<std::uint64_t>(late / t->period);
    const Time scheduled = t->next + static_cast<std::int64_t>(missed) * t->period;
    t->next = scheduled + t->period;
    const TimerTick tick{clock_->now(), scheduled, t->has_last ? start - t->last_start : t->period, missed};
    t->last_start = start;
    t->has_last = true;
    lock.unlock();
    try {
      t->callback(tick);
    } catch (...) {
      handle_error(t->name, std::current_exception());
    }
    const Duration duration = std::max(base_now() - start, Duration::zero());
    t->stats.record(scheduled, start, duration, missed);
    ++count;
    lock.lock();
  }
  due_.clear();
  return count;
}

std::size_t Executor::spin_once_impl(const SteadyTime* wall_deadline) {
  std::unique_lock lock(mutex_);
  while (true) {
    if (stopped_) return 0;
    const Time base = sync_time_locked();
    if (work_ready_locked(base)) break;
    const SteadyTime wall_now = std::chrono::steady_clock::now();
    if (wall_deadline != nullptr && wall_now >= *wall_deadline) return 0;
    std::optional<SteadyTime> wake;
    if (wall_deadline != nullptr) wake = *wall_deadline;
    if (!sim_) {
      for (const auto& t : timers_) {
        if (t->armed && t->enabled && !t->cancelled &&
            (!wake || to_steady(t->next) < *wake)) {
          wake = to_steady(t->next);
        }
      }
    }
    // Sim time: woken by SimClock::set() through the listener, by post(), stop() or timers.
    if (wake) {
      cv_.wait_until(lock, *wake);
    } else {
      cv_.wait(lock);
    }
  }
  const std::size_t count = run_ready(lock);
  lock.unlock();
  if (pending_error_) std::rethrow_exception(std::exchange(pending_error_, nullptr));
  return count;
}

void Executor::spin_loop() {
  while (!stopped()) spin_once_impl(nullptr);
}

void Executor::spin() {
  if (spinning_.exchange(true)) throw std::logic_error("Executor: already spinning");
  const FlagGuard guard(spinning_);
  spin_loop();
}

std::size_t Executor::spin_once(Duration timeout) {
  if (spinning_.exchange(true)) throw std::logic_error("Executor: already spinning");
  const FlagGuard guard(spinning_);
  const SteadyTime deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::max(timeout, Duration::zero()));
  return spin_once_impl(&deadline);
}

void Executor::start() {
  if (thread_.joinable() || spinning_.exchange(true)) {
    throw std::logic_error("Executor: already spinning");
  }
  thread_ = std::jthread([this] {
    const FlagGuard guard(spinning_);
    spin_loop();
  });
}

void Executor::stop() {
  {
    const std::lock_guard lock(mutex_);
    stopped_ = true;
  }
  cv_.notify_all();
}

bool Executor::stopped() const {
  const std::lock_guard lock(mutex_);
  return stopped_;
}

}  // namespace felis::node
