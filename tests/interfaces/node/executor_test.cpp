// Executor: timers on simulation time (counts, arming, catch-up, jumps, overruns), posted
// tasks, error handling, the owned thread. Timer behaviour is checked on a SimClock only, so
// nothing depends on how fast the machine is.
#include "felis/node/executor.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace felis::node {
namespace {

using namespace std::chrono_literals;

class SimExecutor : public ::testing::Test {
 protected:
  std::shared_ptr<SimClock> clock_ = std::make_shared<SimClock>();
  Executor exec_{clock_};

  // Sets sim time to t and runs whatever became ready; returns the callbacks run.
  std::size_t step_to(Time t) {
    clock_->set(t);
    return exec_.spin_once(Duration(0));
  }
};

TEST_F(SimExecutor, TimerFiresOncePerPeriodOfSimTime) {
  clock_->set(0ms);
  std::vector<TimerTick> ticks;
  const TimerId id =
      exec_.add_timer({"control", 10ms, [&](const TimerTick& t) { ticks.push_back(t); }});
  for (int ms = 1; ms <= 100; ++ms) step_to(std::chrono::milliseconds(ms));
  ASSERT_EQ(ticks.size(), 10U);
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    EXPECT_EQ(ticks[k].now, Time(10ms * static_cast<int>(k + 1)));
    EXPECT_EQ(ticks[k].period, 10ms);
    EXPECT_EQ(ticks[k].missed, 0U);
  }
  const auto s = exec_.stats(id);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->name, "control");
  EXPECT_EQ(s->ticks, 10U);
  EXPECT_EQ(s->overruns, 0U);
  EXPECT_EQ(s->mean_period, 10ms);
  EXPECT_EQ(s->jitter_max, Duration(0));
}

TEST_F(SimExecutor, TimersWithDifferentPeriodsKeepTheirOwnCounts) {
  clock_->set(0ms);
  int fast = 0;
  int slow = 0;
  exec_.add_timer({"fast", 10ms, [&](const TimerTick&) { ++fast; }});
  exec_.add_timer({"slow", 25ms, [&](const TimerTick&) { ++slow; }});
  for (int ms = 1; ms <= 100; ++ms) step_to(std::chrono::milliseconds(ms));
  EXPECT_EQ(fast, 10);
  EXPECT_EQ(slow, 4);
  EXPECT_EQ(exec_.stats().size(), 2U);
}

TEST_F(SimExecutor, WallTimeAloneNeverFiresASimTimer) {
  clock_->set(0ms);
  int fired = 0;
  exec_.add_timer({"t", 1ms, [&](const TimerTick&) { ++fired; }});
  EXPECT_EQ(exec_.spin_once(50ms), 0U);  // 50 ms of wall time, no sim time
  EXPECT_EQ(fired, 0);
  EXPECT_EQ(step_to(1ms), 1U);
  EXPECT_EQ(fired, 1);
}

TEST_F(SimExecutor, TimersWaitForTheFirstSimTimeSample) {
  std::vector<Time> at;
  exec_.add_timer({"t", 10ms, [&](const TimerTick& t) { at.push_back(t.now); }});
  EXPECT_EQ(exec_.spin_once(Duration(0)), 0U);
  // First /clock sample at 5 s: the timer is armed there, first tick one period later.
  EXPECT_EQ(step_to(5s), 0U);
  EXPECT_EQ(step_to(5s + 9ms), 0U);
  EXPECT_EQ(step_to(5s + 10ms), 1U);
  EXPECT_EQ(at, std::vector<Time>{5s + 10ms});
}

TEST_F(SimExecutor, LateLoopSkipsMissedTicksInsteadOfBursting) {
  clock_->set(0ms);
  std::vector<TimerTick> ticks;
  const TimerId id =
      exec_.add_timer({"t", 10ms, [&](const TimerTick& t) { ticks.push_back(t); }});
  // Sim time jumps forward 55 ms at once: deadlines 10..50 ms all passed.
  EXPECT_EQ(step_to(55ms), 1U);
  ASSERT_EQ(ticks.size(), 1U);
  EXPECT_EQ(ticks[0].missed, 4U);  // 10, 20, 30, 40 skipped; runs for 50
  // Back on the grid: next deadline is 60 ms, not 65.
  EXPECT_EQ(step_to(59ms), 0U);
  EXPECT_EQ(step_to(60ms), 1U);
  EXPECT_EQ(ticks[1].missed, 0U);
  EXPECT_EQ(ticks[1].period, 5ms);  // 55 -> 60
  const auto s = exec_.stats(id);
  EXPECT_EQ(s->missed_ticks, 4U);
  EXPECT_EQ(s->overruns, 4U);
  EXPECT_EQ(s->max_lateness, 5ms);  // ran at 55 for the 50 ms deadline
}

TEST_F(SimExecutor, BackwardJumpReanchorsTimers) {
  clock_->set(0ms);
  std::vector<TimerTick> ticks;
  const TimerId id =
      exec_.add_timer({"t", 10ms, [&](const TimerTick& t) { ticks.push_back(t); }});
  for (int ms = 1; ms <= 30; ++ms) step_to(std::chrono::milliseconds(ms));
  ASSERT_EQ(ticks.size(), 3U);
  // Simulation reset to 5 ms: the old deadline (40 ms) would stall the loop; the timer is
  // re-anchored at 5 ms instead.
  EXPECT_EQ(step_to(5ms), 0U);
  EXPECT_EQ(step_to(14ms), 0U);
  EXPECT_EQ(step_to(15ms), 1U);
  ASSERT_EQ(ticks.size(), 4U);
  EXPECT_EQ(ticks[3].now, Time(15ms));
  EXPECT_EQ(ticks[3].period, 10ms);  // nominal: no period measured across the jump
  const auto s = exec_.stats(id);
  EXPECT_EQ(s->jitter_max, Duration(0));
  EXPECT_EQ(s->overruns, 0U);
}

TEST_F(SimExecutor, CallbackLongerThanThePeriodIsAnOverrun) {
  clock_->set(0ms);
  int calls = 0;
  const TimerId id = exec_.add_timer({"t", 10ms, [&](const TimerTick&) {
                                        // A free-running simulation moves on while the callback
                                        // computes: 15 ms of sim time pass.
                                        if (calls++ == 0) clock_->set(25ms);
                                      }});
  EXPECT_EQ(step_to(10ms), 1U);
  EXPECT_EQ(exec_.spin_once(Duration(0)), 1U);  // 20 ms deadline, run 5 ms late at 25 ms
  const auto s = exec_.stats(id);
  EXPECT_EQ(s->long_callbacks, 1U);
  EXPECT_EQ(s->missed_ticks, 0U);
  EXPECT_EQ(s->overruns, 1U);
  EXPECT_EQ(s->max_duration, 15ms);
  EXPECT_EQ(s->max_lateness, 5ms);
}

TEST_F(SimExecutor, CancelStopsATimerEvenFromItsOwnCallback) {
  clock_->set(0ms);
  int a = 0;
  int b = 0;
  TimerId self = 0;
  const TimerId other = exec_.add_timer({"a", 10ms, [&](const TimerTick&) { ++a; }});
  self = exec_.add_timer({"b", 10ms, [&](const TimerTick&) {
    if (++b == 2) exec_.cancel_timer(self);
  }});
  for (int ms = 10; ms <= 50; ms += 10) step_to(std::chrono::milliseconds(ms));
  EXPECT_EQ(b, 2);
  EXPECT_EQ(a, 5);
  EXPECT_TRUE(exec_.cancel_timer(other));
  EXPECT_FALSE(exec_.cancel_timer(other));
  EXPECT_FALSE(exec_.stats(other).has_value());
  step_to(60ms);
  EXPECT_EQ(a, 5);
}

TEST_F(SimExecutor, DisabledTimerDoesNotFireAndResumesOnAFreshGrid) {
  clock_->set(0ms);
  std::vector<TimerTick> ticks;
  const TimerId id =
      exec_.add_timer({"t", 10ms, [&](const TimerTick& t) { ticks.push_back(t); }});
  step_to(10ms);
  ASSERT_EQ(ticks.size(), 1U);
  EXPECT_TRUE(exec_.set_timer_enabled(id, false));
  for (int ms = 11; ms <= 100; ++ms) step_to(std::chrono::milliseconds(ms));
  EXPECT_EQ(ticks.size(), 1U);
  // Enabled at 103 ms: first tick at 113 ms, no missed ticks, no period across the pause.
  clock_->set(103ms);
  EXPECT_TRUE(exec_.set_timer_enabled(id, true));
  EXPECT_EQ(step_to(112ms), 0U);
  EXPECT_EQ(step_to(113ms), 1U);
  ASSERT_EQ(ticks.size(), 2U);
  EXPECT_EQ(ticks[1].missed, 0U);
  EXPECT_EQ(ticks[1].period, 10ms);
  const auto s = exec_.stats(id);
  EXPECT_EQ(s->ticks, 2U);
  EXPECT_EQ(s->overruns, 0U);
  EXPECT_EQ(s->jitter_max, Duration(0));
  EXPECT_FALSE(exec_.set_timer_enabled(id + 100, true));
}

TEST_F(SimExecutor, TimerAddedFromACallbackStartsOnePeriodLater) {
  clock_->set(0ms);
  std::vector<Time> late;
  exec_.add_timer({"once", 10ms, [&](const TimerTick&) {
    if (late.empty()) {
      late.push_back(Time(-1));
      exec_.add_timer({"new", 5ms, [&](const TimerTick& t) { late.push_back(t.now); }});
    }
  }});
  for (int ms = 1; ms <= 20; ++ms) step_to(std::chrono::milliseconds(ms));
  EXPECT_EQ(late, (std::vector<Time>{Time(-1), 15ms, 20ms}));
}

TEST_F(SimExecutor, PostedTasksRunInOrderOnTheExecutor) {
  std::vector<int> order;
  std::thread::id ran_on;
  std::thread poster([&] {
    for (int i = 0; i < 100; ++i) exec_.post([&, i] { order.push_back(i); });
  });
  poster.join();
  exec_.post([&] { ran_on = std::this_thread::get_id(); });
  EXPECT_EQ(exec_.spin_once(Duration(0)), 101U);
  ASSERT_EQ(order.size(), 100U);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(order[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(ran_on, std::this_thread::get_id());
}

TEST_F(SimExecutor, ExceptionsGoToTheHandlerAndTheLoopGoesOn) {
  clock_->set(0ms);
  std::vector<std::string> sources;
  exec_.set_error_handler([&](std::string_view source, std::exception_ptr e) {
    try {
      std::rethrow_exception(e);
    } catch (const std::runtime_error& err) {
      sources.push_back(std::string(source) + ": " + err.what());
    }
  });
  int ticks = 0;
  exec_.add_timer({"faulty", 10ms, [&](const TimerTick&) {
    ++ticks;
    throw std::runtime_error("boom");
  }});
  exec_.post([] { throw std::runtime_error("bad task"); });
  step_to(10ms);
  step_to(20ms);
  EXPECT_EQ(ticks, 2);
  EXPECT_EQ(sources,
            (std::vector<std::string>{"task: bad task", "faulty: boom", "faulty: boom"}));
}

TEST_F(SimExecutor, WithoutHandlerTheFirstExceptionIsRethrownAfterTheBatch) {
  bool later_ran = false;
  exec_.post([] { throw std::runtime_error("bad task"); });
  exec_.post([&] { later_ran = true; });
  EXPECT_THROW(exec_.spin_once(Duration(0)), std::runtime_error);
  EXPECT_TRUE(later_ran);
  EXPECT_EQ(exec_.spin_once(Duration(0)), 0U);  // nothing left over
}

TEST_F(SimExecutor, StopIsFinal) {
  exec_.stop();
  EXPECT_TRUE(exec_.stopped());
  EXPECT_FALSE(exec_.post([] {}));
  EXPECT_EQ(exec_.spin_once(10ms), 0U);
  exec_.spin();  // returns at once
}

TEST_F(SimExecutor, RejectsBadTimers) {
  EXPECT_THROW(exec_.add_timer({"zero", Duration(0), [](const TimerTick&) {}}),
               std::invalid_argument);
  EXPECT_THROW(exec_.add_timer({"empty", 1ms, nullptr}), std::invalid_argument);
}

// Waits until everything ready on `exec` before this call has run: the round that runs the
// first barrier runs the timers due at that time after it; the second barrier runs in a
// later round.
void drain(Executor& exec) {
  for (int i = 0; i < 2; ++i) {
    std::promise<void> done;
    auto f = done.get_future();
    ASSERT_TRUE(exec.post([&] { done.set_value(); }));
    f.wait();
  }
}

TEST(ExecutorThread, OwnedThreadIsWokenBySimTime) {
  auto clock = std::make_shared<SimClock>();
  clock->set(0ms);
  Executor exec(clock);
  std::atomic<int> ticks{0};
  std::atomic<bool> on_other_thread{true};
  const auto main_id = std::this_thread::get_id();
  exec.add_timer({"t", 10ms, [&](const TimerTick&) {
    ++ticks;
    if (std::this_thread::get_id() == main_id) on_other_thread = false;
  }});
  exec.start();
  EXPECT_THROW(exec.spin(), std::logic_error);  // already spinning
  for (int ms = 5; ms <= 100; ms += 5) {
    clock->set(std::chrono::milliseconds(ms));
    drain(exec);
  }
  EXPECT_EQ(ticks.load(), 10);
  EXPECT_TRUE(on_other_thread.load());
  const auto stats = exec.stats();
  ASSERT_EQ(stats.size(), 1U);
  EXPECT_EQ(stats[0].missed_ticks, 0U);
  exec.stop();
}

TEST(ExecutorThread, StopEndsSpinFromAnotherThread) {
  Executor exec(std::make_shared<SystemClock>());
  auto spinning = std::async(std::launch::async, [&] { exec.spin(); });
  exec.stop();
  spinning.get();  // returns: the test would time out otherwise
  EXPECT_TRUE(exec.stopped());
}

TEST(ExecutorSystemClock, TimerFiresOnWallTime) {
  Executor exec(std::make_shared<SystemClock>());
  int fired = 0;
  Time stamp{0};
  exec.add_timer({"t", 1ms, [&](const TimerTick& t) {
    ++fired;
    stamp = t.now;
  }});
  // Generous timeout: asserts that it fires, not how fast.
  std::size_t ran = 0;
  for (int i = 0; i < 100 && ran == 0; ++i) ran = exec.spin_once(100ms);
  EXPECT_GE(ran, 1U);
  EXPECT_GE(fired, 1);
  // Ticks are stamped with system (Unix) time, not the steady time they are scheduled on.
  EXPECT_LT(std::chrono::abs(SystemClock().now() - stamp), std::chrono::minutes(1));
}

TEST(ExecutorSystemClock, PostWakesASleepingSpin) {
  Executor exec(std::make_shared<SystemClock>());
  exec.start();
  std::promise<std::thread::id> ran;
  auto f = ran.get_future();
  exec.post([&] { ran.set_value(std::this_thread::get_id()); });
  EXPECT_NE(f.get(), std::this_thread::get_id());
}

}  // namespace
}  // namespace felis::node
