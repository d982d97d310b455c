// Reading inputs by stamp for deterministic lock-step (stamped_stream.h).
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "felis/node/stamped_stream.h"

using felis::node::PendingTriggers;
using felis::node::StampedStream;
using namespace std::chrono_literals;

TEST(StampedStream, ReadsTheNewestMessageStampedAtOrBeforeTheTimeMinusTheDelay) {
  StampedStream<std::string> s(100);
  EXPECT_EQ(s.at(1000), nullptr);
  s.push(200, "a");
  s.push(300, "b");
  s.push(450, "c");
  EXPECT_EQ(s.at(250), nullptr) << "250 - 100 is before the first";
  EXPECT_EQ(*s.at(300), "a");
  EXPECT_EQ(*s.at(449), "b");
  EXPECT_EQ(s.stamp_at_front(), 300);
  EXPECT_EQ(*s.at(550), "c");
  EXPECT_EQ(*s.at(10000), "c");
}

TEST(StampedStream, IsCompleteUpToAStampOnceAMessageAtOrAfterItArrivedAndBeforeTimeZeroAlways) {
  StampedStream<int> s(100);
  EXPECT_TRUE(s.complete(50)) << "nothing is due before time 0";
  EXPECT_FALSE(s.complete(100));
  s.push(65, 1);
  EXPECT_TRUE(s.complete(165));
  EXPECT_FALSE(s.complete(166));
  StampedStream<int> answers(0);
  EXPECT_FALSE(answers.complete(0)) << "delay 0: the answer to time 0 itself";
  answers.push(0, 1);
  EXPECT_TRUE(answers.complete(0));
}

TEST(StampedStream, RefusesAnOlderStampAndHandsOverEverythingUpToATimeInOrder) {
  StampedStream<int> s(0);
  EXPECT_TRUE(s.push(10, 1));
  EXPECT_TRUE(s.push(10, 2)) << "equal stamps keep their arrival order";
  EXPECT_TRUE(s.push(20, 3));
  EXPECT_FALSE(s.push(15, 4));
  std::vector<int> taken;
  s.take_until(10, [&](int v) { taken.push_back(v); });
  EXPECT_EQ(taken, (std::vector<int>{1, 2}));
  s.take_until(100, [&](int v) { taken.push_back(v); });
  EXPECT_EQ(taken, (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.latest(), 20);
}

TEST(PendingTriggers, AnswersInOrderOnlyWhenReadyOrOnceOneHasWaitedTheTimeoutWhichIsCounted) {
  PendingTriggers<int> p;
  const auto t0 = std::chrono::steady_clock::now();
  p.push(1, t0);
  p.push(2, t0);
  std::vector<int> answered;
  int ready_up_to = 0;
  const auto ready = [&](int t) { return t <= ready_up_to; };
  const auto answer = [&](int t) { answered.push_back(t); };
  p.drain(ready, answer, t0 + 10ms, 1s);
  EXPECT_TRUE(answered.empty());
  ready_up_to = 1;
  p.drain(ready, answer, t0 + 20ms, 1s);
  EXPECT_EQ(answered, (std::vector<int>{1}));
  EXPECT_EQ(p.size(), 1u);
  p.drain(ready, answer, t0 + 2s, 1s);
  EXPECT_EQ(answered, (std::vector<int>{1, 2}));
  EXPECT_EQ(p.timeouts(), 1u);
}
