// Deterministic lock-step (SPEC §3): a consumer that answers a trigger stamped t reads each of
// its other inputs as it stood at t - delay, and only once that input is complete up to there.
// Every reading then depends on stamps alone, never on the order in which messages of
// different topics happened to arrive.
//
// Complete up to s means a message stamped at or after s has arrived (each writer's samples
// arrive in order). That holds without waiting on the future when the producer publishes at
// least once per `delay` of simulated time, its first message stamped at or before `delay`,
// and its outputs stamped with the stamps of the inputs they answer: then the message that
// completes the stream is stamped at or before t, and the simulation, which waits for its
// lock-step sources before it steps past t, has already published everything it depends on.
// Nothing is due before time 0 (the simulation's start): a stream is complete up to any s < 0.
#pragma once

#include <cassert>
#include <cstddef>
#include <chrono>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <utility>

namespace felis::node {

template <class T>
class StampedStream {
 public:
  StampedStream() = default;
  explicit StampedStream(std::int64_t delay_ns, std::size_t capacity = 1024) : delay_ns_(delay_ns), capacity_(capacity) {
    assert(delay_ns >= 0 && capacity > 0);
  }

  std::int64_t delay_ns() const { return delay_ns_; }

  // Keeps `m` stamped `stamp_ns`. A stamp older than the newest kept is refused (false): it
  // would rewrite what was already read. The oldest message is dropped beyond the capacity.
  bool push(std::int64_t stamp_ns, T m) {
    if (!messages_.empty() && stamp_ns < messages_.back().first) return false;
    messages_.emplace_back(stamp_ns, std::move(m));
    if (messages_.size() > capacity_) messages_.pop_front();
    latest_ = stamp_ns;
    return true;
  }

  // True when everything stamped at or before t - delay has arrived.
  bool complete(std::int64_t t_ns) const {
    const std::int64_t s = t_ns - delay_ns_;
    return s < 0 || latest_ >= s;
  }

  // The newest message stamped at or before t - delay (null: none). Older ones are let go: a
  // consumer reads at non-decreasing t.
  const T* at(std::int64_t t_ns) {
    const std::int64_t s = t_ns - delay_ns_;
    while (messages_.size() > 1 && messages_[1].first <= s) messages_.pop_front();
    if (messages_.empty() || messages_.front().first > s) return nullptr;
    return &messages_.front().second;
  }

  // Hands every message stamped at or before t - delay to `f`, oldest first, and lets it go
  // (for inputs read in full, not just as they stood: samples to integrate, frames to match).
  template <class F>
  void take_until(std::int64_t t_ns, F&& f) {
    const std::int64_t s = t_ns - delay_ns_;
    while (!messages_.empty() && messages_.front().first <= s) {
      T m = std::move(messages_.front().second);
      messages_.pop_front();
      f(m);
    }
  }

  // Stamp of the message `at(t)` returned (meaningful only when it returned one).
  std::int64_t stamp_at_front() const { return messages_.empty() ? kNone : messages_.front().first; }

  // Stamp of the newest message received (kNone before the first).
  std::int64_t latest() const { return latest_; }
  bool empty() const { return messages_.empty(); }

  void clear() {
    messages_.clear();
    latest_ = kNone;
  }

  static constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::min();

 private:
  std::int64_t delay_ns_ = 0;
  std::size_t capacity_ = 1024;
  std::deque<std::pair<std::int64_t, T>> messages_;
  std::int64_t latest_ = kNone;
};

// Triggers (e.g. joint states) waiting until their inputs are complete, answered in arrival
// order (a writer's samples arrive in stamp order). One that has waited `timeout` of wall time
// is answered with what there is and counted: a producer is gone or silent, and the run is no
// longer reproducible.
template <class Trigger>
class PendingTriggers {
 public:
  using SteadyTime = std::chrono::steady_clock::time_point;

  void push(Trigger t, SteadyTime arrived) { pending_.emplace_back(std::move(t), arrived); }

  template <class Ready, class Answer>
  void drain(Ready&& ready, Answer&& answer, SteadyTime now, std::chrono::steady_clock::duration timeout) {
    while (!pending_.empty()) {
      auto& [trigger, arrived] = pending_.front();
      if (!ready(trigger)) {
        if (now - arrived < timeout) return;
        ++timeouts_;
      }
      Trigger t = std::move(trigger);
      pending_.pop_front();
      answer(t);
    }
  }

  std::size_t size() const { return pending_.size(); }
  std::uint64_t timeouts() const { return timeouts_; }

  // The timeout count when it grew since the last call and is worth a log line (the first five,
  // then every thousandth); nullopt otherwise.
  std::optional<std::uint64_t> timeouts_to_report() {
    if (timeouts_ == reported_) return std::nullopt;
    reported_ = timeouts_;
    if (reported_ <= 5 || reported_ % 1000 == 0) return reported_;
    return std::nullopt;
  }
  void clear() { pending_.clear(); }

 private:
  std::deque<std::pair<Trigger, SteadyTime>> pending_;
  std::uint64_t timeouts_ = 0;
  std::uint64_t reported_ = 0;
};

}  // namespace felis::node
