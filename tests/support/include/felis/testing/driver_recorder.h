// What a device driver reports to its two callbacks (readings and events), recorded under a
// mutex for tests that wait on them from the test thread.
//
//   felis::testing::DriverRecorder<FootSample, FootEvent> rec;
//   FootDriver d(config, rec.on_reading(), rec.on_event());
//   ASSERT_TRUE(rec.wait([&] { return rec.readings.size() >= 10; }, 5s));
//   EXPECT_TRUE(rec.has_event(FootEvent::Kind::kWarning, "CRC"));
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace felis::testing {

template <class Reading, class Event>
struct DriverRecorder {
  std::mutex m;
  std::condition_variable cv;
  std::vector<Reading> readings;
  std::vector<Event> events;

  std::function<void(const Reading&)> on_reading() {
    return [this](const Reading& r) {
      std::lock_guard l(m);
      readings.push_back(r);
      cv.notify_all();
    };
  }
  std::function<void(const Event&)> on_event() {
    return [this](const Event& e) {
      std::lock_guard l(m);
      events.push_back(e);
      cv.notify_all();
    };
  }
  // Waits until pred() holds (evaluated under the lock) or the timeout passes.
  template <class Pred>
  bool wait(Pred pred, std::chrono::milliseconds timeout) {
    std::unique_lock l(m);
    return cv.wait_for(l, timeout, [&] { return pred(); });
  }
  // An event of kind k whose message contains text (callers hold the lock or the driver is stopped).
  bool has_event(typename Event::Kind k, const std::string& text = "") const {
    for (const auto& e : events)
      if (e.kind == k && e.message.find(text) != std::string::npos) return true;
    return false;
  }
};

}  // namespace felis::testing
