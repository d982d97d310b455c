// Clocks: system time, simulation time from /clock samples, waits and backward jumps.
#include "felis/node/clock.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <memory>
#include <thread>
#include <vector>

namespace felis::node {
namespace {

using namespace std::chrono_literals;

TEST(MakeClock, PicksTheClockFromUseSimTime) {
  const auto sys = make_clock(false);
  EXPECT_FALSE(sys->is_sim());
  EXPECT_EQ(std::dynamic_pointer_cast<SimClock>(sys), nullptr);
  const auto sim = make_clock(true);
  EXPECT_TRUE(sim->is_sim());
  EXPECT_NE(std::dynamic_pointer_cast<SimClock>(sim), nullptr);
}

TEST(SystemClock, IsUnixTime) {
  const SystemClock clock;
  const Time t = clock.now();
  const auto expected = std::chrono::duration_cast<Time>(
      std::chrono::system_clock::now().time_since_epoch());
  // Same epoch (not steady_clock's boot epoch): within a minute of system_clock.
  EXPECT_LT(std::chrono::abs(expected - t), std::chrono::minutes(1));
  EXPECT_GT(t, Time(std::chrono::hours(24 * 365 * 50)));  // after 2020
}

TEST(SystemClock, SleepUntilThePastReturnsAtOnceAndStopInterrupts) {
  const SystemClock clock;
  EXPECT_TRUE(clock.sleep_until(clock.now() - 1s, {}));
  std::stop_source stop;
  auto waiter = std::async(std::launch::async, [&] {
    return clock.sleep_until(clock.now() + std::chrono::hours(1), stop.get_token());
  });
  stop.request_stop();
  EXPECT_FALSE(waiter.get());
}

TEST(SimClock, NowIsZeroUntilTheFirstSampleThenFollowsSet) {
  SimClock clock;
  EXPECT_FALSE(clock.has_time());
  EXPECT_EQ(clock.now(), Time(0));
  EXPECT_EQ(clock.set(5s), ClockUpdate::kFirst);
  EXPECT_TRUE(clock.has_time());
  EXPECT_EQ(clock.now(), Time(5s));
  EXPECT_EQ(clock.set(6s), ClockUpdate::kAdvanced);
  EXPECT_EQ(clock.now(), Time(6s));
  EXPECT_EQ(clock.set(6s), ClockUpdate::kUnchanged);
  EXPECT_EQ(clock.epoch(), 0U);
}

TEST(SimClock, BackwardJumpIsReportedAcceptedAndCounted) {
  SimClock clock;
  clock.set(10s);
  EXPECT_EQ(clock.set(2s), ClockUpdate::kJumpedBack);
  EXPECT_EQ(clock.now(), Time(2s));
  EXPECT_EQ(clock.epoch(), 1U);
  EXPECT_EQ(clock.set(3s), ClockUpdate::kAdvanced);
  EXPECT_EQ(clock.epoch(), 1U);
}

TEST(SimClock, WaitUntilReturnsWhenSimTimeReachesTheTarget) {
  SimClock clock;
  clock.set(1s);
  EXPECT_EQ(clock.wait_until(1s), WaitResult::kReached);  // already there
  auto waiter = std::async(std::launch::async, [&] { return clock.wait_until(3s); });
  clock.set(2s);
  // Still waiting: a wall-clock deadline in the far future would otherwise have been hit.
  EXPECT_EQ(waiter.wait_for(20ms), std::future_status::timeout);
  clock.set(3s);
  EXPECT_EQ(waiter.get(), WaitResult::kReached);
}

TEST(SimClock, WaitIsNotEndedByWallTime) {
  SimClock clock;
  clock.set(1s);
  // The sim target is 1 ns ahead; wall time passes but sim time does not.
  const auto deadline = std::chrono::steady_clock::now() + 30ms;
  EXPECT_EQ(clock.wait_until(Time(1s) + Time(1), deadline), WaitResult::kTimedOut);
}

TEST(SimClock, WaitBeforeFirstSampleWaitsEvenForTimeZero) {
  SimClock clock;
  const auto deadline = std::chrono::steady_clock::now() + 10ms;
  EXPECT_EQ(clock.wait_until(Time(0), deadline), WaitResult::kTimedOut);
  clock.set(Time(0));
  EXPECT_EQ(clock.wait_until(Time(0)), WaitResult::kReached);
}

TEST(SimClock, BackwardJumpWakesWaiters) {
  SimClock clock;
  clock.set(10s);
  // The target is never reached; only a jump back can end the wait. Jumps are repeated until
  // the waiter returns, so it does not matter when its thread starts waiting.
  auto waiter = std::async(std::launch::async, [&] { return clock.wait_until(20s); });
  while (waiter.wait_for(1ms) == std::future_status::timeout) {
    clock.set(10s);
    clock.set(1s);
  }
  EXPECT_EQ(waiter.get(), WaitResult::kJumpedBack);
}

TEST(SimClock, StopTokenEndsAWait) {
  SimClock clock;
  std::stop_source stop;
  auto waiter = std::async(std::launch::async,
                           [&] { return clock.wait_until(100s, stop.get_token()); });
  stop.request_stop();
  EXPECT_EQ(waiter.get(), WaitResult::kStopped);
}

TEST(SimClock, ListenersSeeEveryUpdateUntilRemoved) {
  SimClock clock;
  std::vector<std::pair<ClockUpdate, Time>> seen;
  const auto id = clock.add_listener([&](ClockUpdate u, Time t) { seen.emplace_back(u, t); });
  clock.set(1s);
  clock.set(2s);
  clock.set(1s);
  clock.remove_listener(id);
  clock.set(5s);
  ASSERT_EQ(seen.size(), 3U);
  EXPECT_EQ(seen[0], std::make_pair(ClockUpdate::kFirst, Time(1s)));
  EXPECT_EQ(seen[1], std::make_pair(ClockUpdate::kAdvanced, Time(2s)));
  EXPECT_EQ(seen[2], std::make_pair(ClockUpdate::kJumpedBack, Time(1s)));
}

}  // namespace
}  // namespace felis::node
