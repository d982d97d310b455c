// felis_localization as a real process inside a private network namespace: the test plays the HAL
// (IMU, joint states of the stand posture, loaded feet: a robot standing still) and attention (the
// topology of a box-and-walls scene seen from a base that moves by a known offset the odometry
// does not see), and checks the corrected pose, the map (full, then incremental), the odometry's
// frames, the refusal of bad input, and a restart after kill -9.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "felis/ipc/channel.h"
#include "felis/process/child_process.h"
#include "felis/registry/topic_registry.h"
#include "felis/robot/robot_description.h"
#include "felis/testing/eventually.h"
#include "felis/testing/service_process.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/system.pb.h"

using namespace felis;
using namespace std::chrono_literals;
namespace topic = registry::topic;
using felis::testing::eventually;

namespace {

constexpr const char* kName = "localization_it";

// The service process with its output drained (tests/support/include/felis/testing).
struct Service : felis::testing::ServiceProcess {
  explicit Service(const std::string& config_text) : ServiceProcess(FELIS_LOCALIZATION, kName, config_text) {}
};

struct Surfel {
  Eigen::Vector3d p, n;
  v1::SurfaceLabel label;
};

// Floor, four walls and a box, on a 0.15 m lattice, in the world (= map) frame.
std::vector<Surfel> box_and_walls() {
  std::vector<Surfel> out;
  const double step = 0.15;
  const auto plane = [&](Eigen::Vector3d origin, Eigen::Vector3d u, Eigen::Vector3d v, double lu, double lv,
                         Eigen::Vector3d n, v1::SurfaceLabel label) {
    for (double a = 0.5 * step; a < lu; a += step)
      for (double b = 0.5 * step; b < lv; b += step) out.push_back({origin + a * u + b * v, n, label});
  };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  plane({-1.5, -1.5, 0.0}, X, Y, 4.0, 3.0, Z, v1::SURFACE_LABEL_SAFE_GROUND);
  plane({2.5, -1.5, 0.0}, Y, Z, 3.0, 0.6, -X, v1::SURFACE_LABEL_WALL);
  plane({-1.5, -1.5, 0.0}, Y, Z, 3.0, 0.6, X, v1::SURFACE_LABEL_WALL);
  plane({-1.5, 1.5, 0.0}, X, Z, 4.0, 0.6, -Y, v1::SURFACE_LABEL_WALL);
  plane({-1.5, -1.5, 0.0}, X, Z, 4.0, 0.6, Y, v1::SURFACE_LABEL_WALL);
  plane({1.0, 0.2, 0.0}, Y, Z, 0.45, 0.3, -X, v1::SURFACE_LABEL_OBSTACLE);  // box front
  plane({1.0, 0.2, 0.0}, X, Z, 0.45, 0.3, -Y, v1::SURFACE_LABEL_OBSTACLE);  // box right side
  plane({1.0, 0.2, 0.3}, X, Y, 0.45, 0.45, Z, v1::SURFACE_LABEL_OBSTACLE);  // box top
  return out;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Eigen::Isometry3d pose_of(const v1::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const auto& q = p.orientation();
  t.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position().x(), p.position().y(), p.position().z());
  return t;
}

double yaw_of(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

// The HAL and attention: IMU, feet and joint states at 200 Hz (standing still), the topology at
// 20 Hz from `truth` (map -> base_link), once the truth is set.
class Player {
 public:
  explicit Player(ipc::Participant& p)
      : robot_(robot::load_default_robot_description()),
        imu_(p, registry::require_topic(topic::kImu)),
        feet_(p, registry::require_topic(topic::kFootContacts)),
        joints_(p, registry::require_topic(topic::kJointStates)),
        topology_(p, registry::require_topic(topic::kTopology)),
        scene_(box_and_walls()) {
    const auto& stand = robot_.posture("stand");
    for (std::size_t j = 0; j < robot_.joints().size(); ++j) {
      auto* joint = joint_msg_.add_joints();
      joint->set_name(robot_.joints()[j].name);
      joint->set_position(stand.positions[j]);
    }
    imu_msg_.mutable_header()->set_frame_id("imu_link");
    imu_msg_.mutable_orientation()->set_w(1.0);
    imu_msg_.mutable_linear_acceleration()->set_z(9.81);
    feet_msg_.mutable_header()->set_frame_id("base_link");
    const double weight = robot_.total_mass() * 9.81 / 4;
    for (const auto& leg : robot_.legs()) {
      auto* f = feet_msg_.add_feet();
      f->set_name(robot_.contacts().at(static_cast<std::size_t>(leg.foot)).name);
      f->set_normal_force(weight);
    }
  }
  ~Player() { stop(); }

  bool wait_for_service(std::chrono::milliseconds timeout) {
    return imu_.wait_for_subscribers(1, timeout) && feet_.wait_for_subscribers(1, timeout) &&
           joints_.wait_for_subscribers(1, timeout) && topology_.wait_for_subscribers(1, timeout);
  }
  void start() {
    thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
  }
  void stop() {
    if (thread_.joinable()) {
      thread_.request_stop();
      thread_.join();
    }
  }
  void set_truth(const Eigen::Isometry3d& t) {
    std::lock_guard lock(m_);
    truth_ = t;
  }
  void publish_topology(const std::string& frame) {
    std::lock_guard lock(m_);
    if (truth_) send_topology(*truth_, frame);
  }
  void publish_joint_state(v1::JointState& m) { joints_.publish(m); }
  std::size_t scene_size() const { return scene_.size(); }

 private:
  void run(std::stop_token stop) {
    auto next = std::chrono::steady_clock::now();
    for (std::uint64_t tick = 0; !stop.stop_requested(); ++tick) {
      const std::int64_t stamp = now_ns();
      imu_msg_.mutable_header()->set_stamp_ns(stamp);
      imu_.publish(imu_msg_);
      feet_msg_.mutable_header()->set_stamp_ns(stamp);
      feet_.publish(feet_msg_);
      joint_msg_.mutable_header()->set_stamp_ns(stamp);
      joints_.publish(joint_msg_);
      if (tick % 10 == 5) {
        std::lock_guard lock(m_);
        if (truth_) send_topology(*truth_, "base_link");
      }
      next += 5ms;
      std::this_thread::sleep_until(next);
    }
  }

  void send_topology(const Eigen::Isometry3d& truth, const std::string& frame) {
    v1::TopologyGraph m;
    m.mutable_header()->set_frame_id(frame);
    m.mutable_header()->set_stamp_ns(now_ns());
    const Eigen::Isometry3d inv = truth.inverse();
    for (std::size_t i = 0; i < scene_.size(); ++i) {
      auto* n = m.add_nodes();
      n->set_id(static_cast<std::uint32_t>(i));
      const Eigen::Vector3d p = inv * scene_[i].p, nn = inv.linear() * scene_[i].n;
      n->mutable_position()->set_x(p.x());
      n->mutable_position()->set_y(p.y());
      n->mutable_position()->set_z(p.z());
      n->mutable_normal()->set_x(nn.x());
      n->mutable_normal()->set_y(nn.y());
      n->mutable_normal()->set_z(nn.z());
      n->set_strength(1.0);
      n->set_label(scene_[i].label);
    }
    topology_.publish(m);
  }

  robot::RobotDescription robot_;
  ipc::Publisher<v1::Imu> imu_;
  ipc::Publisher<v1::FootContacts> feet_;
  ipc::Publisher<v1::JointState> joints_;
  ipc::Publisher<v1::TopologyGraph> topology_;
  std::vector<Surfel> scene_;
  v1::Imu imu_msg_;
  v1::FootContacts feet_msg_;
  v1::JointState joint_msg_;
  std::mutex m_;
  std::optional<Eigen::Isometry3d> truth_;
  std::jthread thread_;
};

class Watcher {
 public:
  explicit Watcher(ipc::Participant& p)
      : odometry_(p, registry::require_topic(topic::kOdometry),
                  [this](const v1::Odometry& m, const ipc::SampleMeta&) {
                    std::lock_guard lock(m_);
                    odometry_list_.push_back(m);
                  }),
        poses_(p, registry::require_topic(topic::kPose),
               [this](const v1::PoseWithCovariance& m, const ipc::SampleMeta&) {
                 std::lock_guard lock(m_);
                 pose_list_.push_back(m);
               }),
        maps_(p, registry::require_topic(topic::kTopologicalMap),
              [this](const v1::TopologicalMap& m, const ipc::SampleMeta&) {
                std::lock_guard lock(m_);
                map_list_.push_back(m);
              }),
        heartbeats_(p, registry::require_topic(topic::kHeartbeat), [this](const v1::Heartbeat& h, const ipc::SampleMeta&) {
          std::lock_guard lock(m_);
          if (h.node() == kName) health_ = h.health_message();
        }) {}
  std::vector<v1::Odometry> odometry() {
    std::lock_guard lock(m_);
    return odometry_list_;
  }
  std::vector<v1::PoseWithCovariance> poses() {
    std::lock_guard lock(m_);
    return pose_list_;
  }
  std::vector<v1::TopologicalMap> maps() {
    std::lock_guard lock(m_);
    return map_list_;
  }
  std::string health() {
    std::lock_guard lock(m_);
    return health_;
  }
  void clear() {
    std::lock_guard lock(m_);
    odometry_list_.clear();
    pose_list_.clear();
    map_list_.clear();
    health_.clear();
  }

 private:
  ipc::Subscriber<v1::Odometry> odometry_;
  ipc::Subscriber<v1::PoseWithCovariance> poses_;
  ipc::Subscriber<v1::TopologicalMap> maps_;
  ipc::Subscriber<v1::Heartbeat> heartbeats_;
  std::mutex m_;
  std::vector<v1::Odometry> odometry_list_;
  std::vector<v1::PoseWithCovariance> pose_list_;
  std::vector<v1::TopologicalMap> map_list_;
  std::string health_;
};

const std::string kConfig = "map_period: 0.3\nfull_map_every: 4\nmatcher:\n  stable_frames: 3\n";

}  // namespace

TEST(LocalizationService, CorrectsTheOdometryFromTheTopologyPublishesTheMapRefusesBadInputAndSurvivesKill9) {
  ipc::Participant participant("localization_test");
  Watcher watch(participant);
  Player player(participant);
  auto service = std::make_unique<Service>(kConfig);
  ASSERT_TRUE(player.wait_for_service(20000ms)) << service->output();
  std::this_thread::sleep_for(500ms);  // the service's publishers match the watcher too
  player.start();

  // (c) Odometry of the standing robot: odom -> base_link, at the registry's 50 Hz.
  ASSERT_TRUE(eventually([&] { return watch.odometry().size() >= 10; }, 10000ms)) << service->output();
  const auto t_count = std::chrono::steady_clock::now();
  const std::size_t n0 = watch.odometry().size();
  std::this_thread::sleep_for(1000ms);
  const double odometry_rate = static_cast<double>(watch.odometry().size() - n0) /
                               std::chrono::duration<double>(std::chrono::steady_clock::now() - t_count).count();
  EXPECT_GT(odometry_rate, 35.0);
  EXPECT_LT(odometry_rate, 65.0);
  const v1::Odometry odo = watch.odometry().back();
  EXPECT_EQ(odo.header().frame_id(), "odom");
  EXPECT_EQ(odo.child_frame_id(), "base_link");
  EXPECT_EQ(odo.pose_covariance_size(), 36);
  EXPECT_EQ(odo.twist_covariance_size(), 36);
  const Eigen::Isometry3d start = pose_of(odo.pose());
  EXPECT_NEAR(start.translation().head<2>().norm(), 0.0, 1e-6) << "odom's origin is under base_link at the start";
  EXPECT_GT(start.translation().z(), 0.2) << "base_link above the feet";
  EXPECT_NEAR(odo.twist().linear().x(), 0.0, 1e-6);

  // Before any topology frame, the pose is the odometry (map = odom).
  ASSERT_TRUE(eventually([&] { return !watch.poses().empty(); }, 5000ms)) << service->output();
  EXPECT_EQ(watch.poses().back().header().frame_id(), "map");
  EXPECT_EQ(watch.poses().back().child_frame_id(), "base_link");
  EXPECT_LT((pose_of(watch.poses().back().pose()).translation() - start.translation()).norm(), 1e-6);

  // (a) The scene seen from the start pose seeds the map, then the base moves by (8, -5) cm and
  // 2 deg of yaw over 2 s while the odometry says it stands still.
  player.set_truth(start);
  std::this_thread::sleep_for(1000ms);
  const Eigen::Vector3d offset(0.08, -0.05, 0.0);
  const double yaw = 2.0 * M_PI / 180;
  Eigen::Isometry3d truth = start;
  for (int k = 1; k <= 40; ++k) {
    const double s = k / 40.0;
    truth = start;
    truth.translation() += s * offset;
    truth.linear() = Eigen::AngleAxisd(s * yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * start.linear();
    player.set_truth(truth);
    std::this_thread::sleep_for(50ms);
  }
  const auto converged = [&] {
    const auto poses = watch.poses();
    if (poses.empty()) return false;
    const Eigen::Isometry3d p = pose_of(poses.back().pose());
    return (p.translation() - truth.translation()).norm() < 0.01 &&
           std::abs(std::remainder(yaw_of(p) - yaw_of(truth), 2 * M_PI)) < 0.2 * M_PI / 180;
  };
  ASSERT_TRUE(eventually(converged, 5000ms))
      << "pose " << pose_of(watch.poses().back().pose()).translation().transpose() << ", yaw "
      << yaw_of(pose_of(watch.poses().back().pose())) << "; truth " << truth.translation().transpose() << ", yaw "
      << yaw_of(truth) << "\n"
      << watch.health() << "\n"
      << service->output();
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(converged()) << "the pose stays on the truth";
  const auto last_pose = watch.poses().back();
  ASSERT_EQ(last_pose.covariance_size(), 36);
  for (int k = 0; k < 6; ++k) EXPECT_GT(last_pose.covariance(7 * k), 0.0) << "variance " << k;
  const auto poses = watch.poses();
  for (std::size_t i = 1; i < poses.size(); ++i)
    ASSERT_GE(poses[i].header().stamp_ns(), poses[i - 1].header().stamp_ns()) << "pose " << i << " went back in time";
  // The odometry itself did not move: the correction is in map -> odom.
  EXPECT_LT((pose_of(watch.odometry().back().pose()).translation() - start.translation()).norm(), 1e-6);

  // (b) The map: full first, then incremental, in map, with increasing revisions.
  ASSERT_TRUE(eventually(
      [&] {
        const auto maps = watch.maps();
        return maps.size() >= 3 && std::any_of(maps.begin(), maps.end(), [](const auto& m) { return m.incremental(); });
      },
      5000ms))
      << service->output();
  const auto maps = watch.maps();
  EXPECT_FALSE(maps.front().incremental());
  EXPECT_GT(maps.front().nodes_size(), 100);
  EXPECT_EQ(maps.front().header().frame_id(), "map");
  for (std::size_t i = 1; i < maps.size(); ++i) EXPECT_GT(maps[i].revision(), maps[i - 1].revision());
  std::size_t largest_full = 0;
  for (const auto& m : maps) {
    if (m.incremental()) {
      EXPECT_LE(static_cast<std::size_t>(m.nodes_size()), player.scene_size());
    } else {
      largest_full = std::max(largest_full, static_cast<std::size_t>(m.nodes_size()));
    }
    for (const auto& n : m.nodes()) {
      ASSERT_GE(n.confidence(), 0.0);
      ASSERT_LE(n.confidence(), 1.0);
    }
  }
  EXPECT_GE(largest_full, player.scene_size() * 9 / 10) << "the scene's nodes are in the map";
  EXPECT_LE(largest_full, player.scene_size() * 11 / 10) << "seen again, nodes merge rather than multiply";

  // Health reports the match quality.
  ASSERT_TRUE(eventually([&] { return watch.health().find("ms per frame p50") != std::string::npos; }, 3000ms))
      << watch.health();
  EXPECT_NE(watch.health().find("matched"), std::string::npos) << watch.health();
  EXPECT_NE(watch.health().find("constrained [x y z roll pitch yaw]"), std::string::npos) << watch.health();

  // (d) Bad input: a topology frame in odom, a joint state naming an unknown joint. Refused, the
  // service stays up and keeps localizing.
  player.publish_topology("odom");
  v1::JointState bad;
  auto* tail = bad.add_joints();
  tail->set_name("tail_yaw");
  bad.mutable_header()->set_stamp_ns(now_ns());
  player.publish_joint_state(bad);
  ASSERT_TRUE(eventually(
      [&] {
        const auto out = service->output();
        return out.find("frame 'odom' is refused") != std::string::npos &&
               out.find("unknown joint 'tail_yaw'") != std::string::npos;
      },
      3000ms))
      << service->output();
  EXPECT_FALSE(service->wait_exit(0ms).has_value()) << service->output();
  const std::size_t poses_before = watch.poses().size();
  ASSERT_TRUE(eventually([&] { return watch.poses().size() > poses_before + 5; }, 3000ms)) << service->output();
  EXPECT_TRUE(converged());

  // (e) kill -9 and start again: the new process publishes odometry, poses and a map again.
  service->kill(SIGKILL);
  ASSERT_TRUE(service->wait_exit(5000ms).has_value());
  service.reset();
  watch.clear();
  service = std::make_unique<Service>(kConfig);
  ASSERT_TRUE(eventually([&] { return watch.odometry().size() >= 10 && watch.poses().size() >= 5; }, 20000ms))
      << service->output();
  ASSERT_TRUE(eventually(
      [&] {
        const auto m = watch.maps();
        return !m.empty() && !m.front().incremental() && m.front().nodes_size() > 100;
      },
      10000ms))
      << service->output();
  EXPECT_EQ(watch.odometry().back().header().frame_id(), "odom");
  EXPECT_FALSE(service->wait_exit(0ms).has_value()) << service->output();
  player.stop();
}

TEST(LocalizationService, RefusesABadParameterWithItsFileAndLine) {
  {
    Service service("map_period: 0.5\nmatcher:\n  match_radius: 0.1\n  merge_distance: 0.2\n");
    const auto code = service.wait_exit(20s);
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 78);
    eventually([&] { return service.output().find("merge_distance") != std::string::npos; }, 2000ms);
    EXPECT_NE(service.output().find(":4: matcher.merge_distance: "), std::string::npos) << service.output();
  }
  Service service("odometry:\n  stance_force: -3\n");
  const auto code = service.wait_exit(20s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 78);
  eventually([&] { return service.output().find("stance_force") != std::string::npos; }, 2000ms);
  EXPECT_NE(service.output().find(":2: odometry.stance_force"), std::string::npos) << service.output();
}

TEST(LocalizationService, StartsOnTheSimStackConfig) {
  std::ifstream in(FELIS_SIM_CONFIG);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty()) << FELIS_SIM_CONFIG;
  Service service(text);
  ASSERT_TRUE(eventually([&] { return service.output().find("inactive -> active") != std::string::npos; }, 20000ms))
      << service.output();
  EXPECT_FALSE(service.wait_exit(0ms).has_value()) << service.output();
}
