#include "felis/node/loop_stats.h"

#include <algorithm>
#include <stdexcept>
#include <utility>
#include <vector>

namespace felis::node {

LoopStats::LoopStats(std::string name, Duration nominal_period)
    : name_(std::move(name)), nominal_period_(nominal_period) {
  if (nominal_period_ <= Duration::zero()) {
    throw std::invalid_argument("LoopStats '" + name_ + "': nominal period must be > 0");
  }
}

void LoopStats::record(Time scheduled, Time start, Duration duration, std::uint64_t missed) {
  const std::lock_guard lock(mutex_);
  ++ticks_;
  missed_ticks_ += missed;
  if (duration > nominal_period_) ++long_callbacks_;
  duration_sum_ns_ += duration.count();
  max_duration_ = std::max(max_duration_, duration);
  max_lateness_ = std::max(max_lateness_, start - scheduled);
  if (has_previous_) {
    const Duration period = start - previous_start_;
    period_sum_ns_ += period.count();
    ++period_samples_;
    const Duration jitter = period > nominal_period_ ? period - nominal_period_
                                                     : nominal_period_ - period;
    jitter_max_ = std::max(jitter_max_, jitter);
    jitter_ns_[jitter_head_] = jitter.count();
    jitter_head_ = (jitter_head_ + 1) % kWindow;
    jitter_count_ = std::min(jitter_count_ + 1, kWindow);
  }
  previous_start_ = start;
  has_previous_ = true;
}

void LoopStats::restart() {
  const std::lock_guard lock(mutex_);
  has_previous_ = false;
}

void LoopStats::reset() {
  const std::lock_guard lock(mutex_);
  has_previous_ = false;
  previous_start_ = Time{0};
  ticks_ = long_callbacks_ = missed_ticks_ = period_samples_ = 0;
  period_sum_ns_ = duration_sum_ns_ = 0;
  max_duration_ = max_lateness_ = jitter_max_ = Duration{0};
  jitter_head_ = jitter_count_ = 0;
}

LoopStatsSnapshot LoopStats::snapshot() const {
  LoopStatsSnapshot s;
  s.name = name_;
  s.nominal_period = nominal_period_;
  std::vector<std::int64_t> window;
  {
    const std::lock_guard lock(mutex_);
    s.ticks = ticks_;
    s.long_callbacks = long_callbacks_;
    s.missed_ticks = missed_ticks_;
    s.overruns = long_callbacks_ + missed_ticks_;
    if (period_samples_ > 0) {
      s.mean_period = Duration(period_sum_ns_ / static_cast<std::int64_t>(period_samples_));
    }
    if (ticks_ > 0) {
      s.mean_duration = Duration(duration_sum_ns_ / static_cast<std::int64_t>(ticks_));
    }
    s.max_duration = max_duration_;
    s.max_lateness = max_lateness_;
    s.jitter_max = jitter_max_;
    window.assign(jitter_ns_.begin(),
                  jitter_ns_.begin() + static_cast<std::ptrdiff_t>(jitter_count_));
  }
  s.window_samples = window.size();
  if (!window.empty()) {
    // Nearest-rank percentile: the smallest sample >= 99% of the samples.
    const std::size_t rank = (window.size() * 99 + 99) / 100;  // ceil(0.99 n), >= 1
    const auto nth = window.begin() + static_cast<std::ptrdiff_t>(rank - 1);
    std::nth_element(window.begin(), nth, window.end());
    s.jitter_p99 = Duration(*nth);
  }
  return s;
}

}  // namespace felis::node
