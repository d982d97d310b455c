// felis_behavior as a real process inside a private network namespace: the test plays
// localization (poses at 20 Hz) and the planner (paths), and checks the walking provisions: STAND
// without a path, walking along one at the cruise speed and steering back onto it, STAND on
// arrival, on a planner without a solution and with a stale pose, and the refusal of a pose in the
// wrong frame.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "felis/ipc/channel.h"
#include "felis/registry/topic_registry.h"
#include "felis/testing/eventually.h"
#include "felis/testing/service_process.h"
#include "felis/v1/locomotion.pb.h"
#include "felis/v1/navigation.pb.h"

using namespace felis;
using namespace std::chrono_literals;
namespace topic = registry::topic;
using felis::testing::eventually;

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class Localization {
 public:
  explicit Localization(ipc::Participant& p) : pub_(p, registry::require_topic(topic::kPose)) {}
  ~Localization() { stop(); }
  void set(double x, double y, double yaw, std::string frame = "map") {
    std::lock_guard lock(m_);
    x_ = x, y_ = y, yaw_ = yaw, frame_ = std::move(frame);
  }
  void start() {
    thread_ = std::jthread([this](std::stop_token stop) {
      while (!stop.stop_requested()) {
        v1::PoseWithCovariance m;
        {
          std::lock_guard lock(m_);
          m.mutable_header()->set_frame_id(frame_);
          m.set_child_frame_id("base_link");
          m.mutable_pose()->mutable_position()->set_x(x_);
          m.mutable_pose()->mutable_position()->set_y(y_);
          m.mutable_pose()->mutable_orientation()->set_w(std::cos(yaw_ / 2));
          m.mutable_pose()->mutable_orientation()->set_z(std::sin(yaw_ / 2));
        }
        m.mutable_header()->set_stamp_ns(now_ns());
        pub_.publish(m);
        std::this_thread::sleep_for(50ms);
      }
    });
  }
  void stop() {
    if (thread_.joinable()) {
      thread_.request_stop();
      thread_.join();
    }
  }
  bool wait_for_service(std::chrono::milliseconds timeout) { return pub_.wait_for_subscribers(1, timeout); }

 private:
  ipc::Publisher<v1::PoseWithCovariance> pub_;
  std::mutex m_;
  double x_ = 0, y_ = 0, yaw_ = 0;
  std::string frame_ = "map";
  std::jthread thread_;
};

class Provisions {
 public:
  explicit Provisions(ipc::Participant& p)
      : sub_(p, registry::require_topic(topic::kWalkingProvision),
             [this](const v1::WalkingProvision& m, const ipc::SampleMeta&) {
               std::lock_guard lock(m_);
               last_ = m;
               ++count_;
             }) {}
  std::size_t count() {
    std::lock_guard lock(m_);
    return count_;
  }
  v1::WalkingProvision last() {
    std::lock_guard lock(m_);
    return last_;
  }
  // The next provision after those seen so far that satisfies `pred`, within the timeout.
  template <class Pred>
  bool next(Pred pred, std::chrono::milliseconds timeout = 3000ms) {
    const std::size_t seen = count();
    return eventually([&] { return count() > seen + 2 && pred(last()); }, timeout);
  }

 private:
  ipc::Subscriber<v1::WalkingProvision> sub_;
  std::mutex m_;
  v1::WalkingProvision last_;
  std::size_t count_ = 0;
};

v1::Path path(const std::vector<std::pair<double, double>>& points, v1::PlannerStatus status) {
  v1::Path m;
  m.mutable_header()->set_frame_id("map");
  m.mutable_header()->set_stamp_ns(now_ns());
  m.set_status(status);
  if (status == v1::PLANNER_STATUS_EXACT_SOLUTION)
    for (const auto& [x, y] : points) {
      auto* p = m.add_poses();
      p->mutable_position()->set_x(x);
      p->mutable_position()->set_y(y);
      p->mutable_orientation()->set_w(1);
    }
  return m;
}

bool stands(const v1::WalkingProvision& p) {
  return p.gait_hint() == v1::GAIT_HINT_STAND && p.speed_stimulus() == 0 && p.sagittal_speed() == 0;
}

}  // namespace

TEST(BehaviorService, FollowsThePathAndStandsWithoutOneOnArrivalAndWithAStalePose) {
  ipc::Participant participant("behavior_test");
  Provisions provisions(participant);
  Localization localization(participant);
  ipc::Publisher<v1::Path> planner(participant, registry::require_topic(topic::kPath));
  felis::testing::ServiceProcess service(FELIS_BEHAVIOR, "behavior_it", "rate: 20\n");
  ASSERT_TRUE(localization.wait_for_service(20000ms)) << service.output();
  ASSERT_TRUE(planner.wait_for_subscribers(1, 20000ms)) << service.output();

  // No path yet: STAND, at about the configured rate.
  ASSERT_TRUE(eventually([&] { return provisions.count() >= 3; }, 10000ms)) << service.output();
  EXPECT_TRUE(stands(provisions.last()));
  EXPECT_EQ(provisions.last().header().frame_id(), "base_link");
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n0 = provisions.count();
  std::this_thread::sleep_for(1000ms);
  const double rate = static_cast<double>(provisions.count() - n0) /
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(rate, 10.0);
  EXPECT_LT(rate, 30.0);

  // On the path's start, facing along it: walk at the cruise speed (the default 0.115 m/s, S_STIM 1).
  localization.set(0.0, 0.0, 0.0);
  localization.start();
  {
    auto m = path({{0, 0}, {3, 0}, {3, 2}}, v1::PLANNER_STATUS_EXACT_SOLUTION);
    planner.publish(m);
  }
  ASSERT_TRUE(provisions.next([](const auto& p) { return !stands(p); })) << service.output();
  const v1::WalkingProvision walk = provisions.last();
  EXPECT_NEAR(walk.sagittal_speed(), 0.115, 1e-9);
  EXPECT_NEAR(walk.speed_stimulus(), 1.0, 1e-9);
  EXPECT_NEAR(walk.turning_rate(), 0.0, 1e-9);

  // Left of the path: steer right (negative turning rate); right of it: steer left.
  localization.set(1.0, 0.3, 0.0);
  ASSERT_TRUE(provisions.next([](const auto& p) { return p.turning_rate() < -0.05; })) << service.output();
  localization.set(1.0, -0.3, 0.0);
  ASSERT_TRUE(provisions.next([](const auto& p) { return p.turning_rate() > 0.05; })) << service.output();

  // Far off the path: stand.
  localization.set(1.0, 2.0, 0.0);
  ASSERT_TRUE(provisions.next(stands)) << service.output();

  // At the end: arrived, stand.
  localization.set(3.0, 1.9, 1.57);
  ASSERT_TRUE(provisions.next(stands)) << service.output();

  // A new path walks again; the planner without a solution stands the robot.
  localization.set(0.0, 0.0, 0.0);
  {
    auto m = path({{0, 0}, {3, 0}}, v1::PLANNER_STATUS_EXACT_SOLUTION);
    planner.publish(m);
  }
  ASSERT_TRUE(provisions.next([](const auto& p) { return !stands(p); })) << service.output();
  {
    auto m = path({}, v1::PLANNER_STATUS_NO_SOLUTION);
    planner.publish(m);
  }
  ASSERT_TRUE(provisions.next(stands)) << service.output();

  // Poses stop: the last one goes stale (0.5 s) and the robot stands.
  {
    auto m = path({{0, 0}, {3, 0}}, v1::PLANNER_STATUS_EXACT_SOLUTION);
    planner.publish(m);
  }
  ASSERT_TRUE(provisions.next([](const auto& p) { return !stands(p); })) << service.output();
  localization.stop();
  ASSERT_TRUE(provisions.next(stands)) << service.output();

  // A pose in another frame is refused, named in the log, and does not move the robot.
  localization.set(0.0, 0.0, 0.0, "odom");
  localization.start();
  ASSERT_TRUE(eventually([&] { return service.output().find("expected 'map'") != std::string::npos; }, 5000ms))
      << service.output();
  EXPECT_TRUE(stands(provisions.last()));
}
