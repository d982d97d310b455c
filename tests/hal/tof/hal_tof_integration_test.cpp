// felis_hal_tof as a real process inside a private network namespace: the replay backend on
// recorded PCD files, and the sim backend against a fake simulation publishing /sim/hw/tof/frames.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "felis/ipc/channel.h"
#include "felis/ipc/frame_channel.h"
#include "felis/process/child_process.h"
#include "felis/testing/eventually.h"
#include "felis/testing/service_process.h"
#include "felis/registry/topic_registry.h"
#include "felis/robot/robot_description.h"
#include "felis/tof/head_model.h"
#include "felis/tof/pcd.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/system.pb.h"

using namespace felis;
using namespace std::chrono_literals;
namespace topic = registry::topic;
using ipc::PointCloudFrame;
using ipc::PointXyz;
using tof::kHeight;
using tof::kSensorPoints;
using tof::kSensors;
using tof::kWidth;

namespace {

using felis::testing::temp_path;

using felis::testing::eventually;

// The service process with its output drained (tests/support/include/felis/testing).
struct Service : felis::testing::ServiceProcess {
  Service(const std::string& name, const std::string& config) : ServiceProcess(FELIS_HAL_TOF, name, config) {}
};

// What the test keeps of one received cloud.
struct Cloud {
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint32_t width = 0, height = 0, mask = 0;
  bool checksum_ok = false;
  std::string frame_id;
  std::array<PointXyz, kSensors> pixel0{}, pixel1{};  // pixels (0, 0) and (1, 0) of each sensor
  float neck_angle = 0;                               // the angle it was fused with
  bool rows_nan[kSensors] = {};                       // every point of the sensor's rows NaN
};

class Watcher {
 public:
  Watcher()
      : p_("tof_test_watcher"),
        cloud_(p_, registry::require_topic(topic::kTofCloud),
               [this](const PointCloudFrame& f, const ipc::SampleMeta&) { on_cloud(f); }),
        preview_(p_, registry::require_topic(topic::kTofCloudPreview),
                 [this](const v1::PointCloud& m, const ipc::SampleMeta&) {
                   std::lock_guard lock(m_);
                   previews_.push_back(m);
                 }),
        hb_(p_, registry::require_topic(topic::kHeartbeat), [this](const v1::Heartbeat& h, const ipc::SampleMeta&) {
          std::lock_guard lock(m_);
          heartbeats_.push_back(h);
        }) {}

  std::vector<Cloud> clouds() {
    std::lock_guard lock(m_);
    return clouds_;
  }
  std::size_t count() {
    std::lock_guard lock(m_);
    return clouds_.size();
  }
  std::vector<v1::PointCloud> previews() {
    std::lock_guard lock(m_);
    return previews_;
  }
  std::optional<v1::Heartbeat> wait_heartbeat(const std::string& node, const std::function<bool(const v1::Heartbeat&)>& pred,
                                              std::chrono::milliseconds timeout) {
    std::optional<v1::Heartbeat> found;
    eventually(
        [&] {
          std::lock_guard lock(m_);
          for (const auto& h : heartbeats_)
            if (h.node() == node && pred(h)) found = h;
          return found.has_value();
        },
        timeout);
    return found;
  }

 private:
  void on_cloud(const PointCloudFrame& f) {
    Cloud c;
    c.stamp_ns = f.header.stamp_ns;
    c.seq = f.header.seq;
    c.width = f.width;
    c.height = f.height;
    c.mask = f.sensor_mask;
    c.neck_angle = f.neck_angle;
    c.frame_id = f.header.frame_id;
    c.checksum_ok = f.header.checksum != 0 &&
                    f.header.checksum == ipc::frame_checksum(std::as_bytes(std::span(f.points, f.point_count())));
    for (int s = 0; s < kSensors; ++s) {
      const PointXyz* rows = f.points + static_cast<std::size_t>(s) * kSensorPoints;
      c.pixel0[s] = rows[0];
      c.pixel1[s] = rows[1];
      bool all = true;
      for (int k = 0; k < kSensorPoints && all; ++k) all = std::isnan(rows[k].x) && std::isnan(rows[k].y) && std::isnan(rows[k].z);
      c.rows_nan[s] = all;
    }
    std::lock_guard lock(m_);
    clouds_.push_back(c);
  }

  ipc::Participant p_;
  ipc::FrameSubscriber<PointCloudFrame> cloud_;
  ipc::Subscriber<v1::PointCloud> preview_;
  ipc::Subscriber<v1::Heartbeat> hb_;
  std::mutex m_;
  std::vector<Cloud> clouds_;
  std::vector<v1::PointCloud> previews_;
  std::vector<v1::Heartbeat> heartbeats_;
};

// The expected base_link position of point p of sensor s at a neck angle (robot description).
Eigen::Vector3d expected_in_base(int s, const Eigen::Vector3d& p, double neck = 0.0) {
  static const robot::RobotDescription robot = robot::load_default_robot_description();
  static const tof::TofHeadModel head = tof::head_model_from_description(robot);
  std::vector<Eigen::Isometry3d> scratch;
  return tof::head_in_base(robot, head, neck, scratch) * head.sensor_in_head[s] * p;
}

Eigen::Vector3d vec(const PointXyz& p) { return {p.x, p.y, p.z}; }

// The recorded point of frame n, sensor s (every pixel but pixel 0, a dropout).
Eigen::Vector3d recorded_point(int n, int s) { return {1.0 + 0.25 * n, 0.1, -0.05 * s}; }

}  // namespace

TEST(HalTof, ReplayPublishesIntactFusedFramesAtTheConfiguredRate) {
  const std::filesystem::path dir = temp_path("tof_replay");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  constexpr int kFrames = 4;
  for (int n = 0; n < kFrames; ++n)
    for (int s = 0; s < kSensors; ++s) {
      if (n == 2 && s == 3) continue;  // sensor 3 dropped out in frame 2
      const Eigen::Vector3f p = recorded_point(n, s).cast<float>();
      std::vector<PointXyz> pts(kSensorPoints, PointXyz{p.x(), p.y(), p.z()});
      pts[0] = {NAN, NAN, NAN};
      char name[32];
      std::snprintf(name, sizeof name, "%06d_%d.pcd", n, s);
      tof::write_pcd(dir / name, kWidth, kHeight, pts, s == 1 ? tof::PcdEncoding::kAscii : tof::PcdEncoding::kBinary);
    }
  Watcher watch;
  Service service("hal_tof_replay", "backend: replay\nreplay:\n  directory: \"" + dir.string() +
                                        "\"\n  rate_hz: 20\n  loop: true\nchecksum: true\npreview:\n  rate_hz: 5\n");
  ASSERT_TRUE(eventually([&] { return watch.count() >= 16; }, 30s)) << service.output();
  const auto clouds = watch.clouds();

  std::map<int, int> frames_seen;
  for (const auto& c : clouds) {
    ASSERT_TRUE(c.checksum_ok) << "seq " << c.seq;
    ASSERT_EQ(c.width, 224u);
    ASSERT_EQ(c.height, 684u);
    ASSERT_EQ(c.frame_id, "base_link");
    // Which recorded frame this is, from sensor 0's point.
    int n = -1;
    for (int k = 0; k < kFrames; ++k)
      if ((vec(c.pixel1[0]) - expected_in_base(0, recorded_point(k, 0))).norm() < 1e-4) n = k;
    ASSERT_GE(n, 0) << "seq " << c.seq << " matches no recorded frame";
    ++frames_seen[n];
    EXPECT_EQ(c.mask, n == 2 ? 0x7u : 0xFu) << "frame " << n;
    for (int s = 0; s < kSensors; ++s) {
      EXPECT_TRUE(std::isnan(c.pixel0[s].x)) << "dropout of sensor " << s;
      if (n == 2 && s == 3) {
        EXPECT_TRUE(c.rows_nan[s]);
        continue;
      }
      EXPECT_LT((vec(c.pixel1[s]) - expected_in_base(s, recorded_point(n, s))).norm(), 1e-4) << "frame " << n << " sensor " << s;
    }
  }
  EXPECT_EQ(frames_seen.size(), static_cast<std::size_t>(kFrames));  // all frames, looped
  // In order: the recorded frames follow each other cyclically.
  for (std::size_t k = 1; k < clouds.size(); ++k) EXPECT_GT(clouds[k].seq, clouds[k - 1].seq);
  // At the configured 20 Hz, by the service's own stamps.
  const double mean_period =
      1e-9 * static_cast<double>(clouds.back().stamp_ns - clouds.front().stamp_ns) / static_cast<double>(clouds.back().seq - clouds.front().seq);
  EXPECT_NEAR(mean_period, 0.05, 0.0075);

  ASSERT_TRUE(eventually([&] { return !watch.previews().empty(); }, 10s));
  const auto previews = watch.previews();
  EXPECT_EQ(previews[0].width(), 56u);
  EXPECT_EQ(previews[0].height(), 171u);
  EXPECT_EQ(previews[0].xyz_size(), 3 * 56 * 171);
  EXPECT_EQ(previews[0].header().frame_id(), "base_link");

  const auto hb = watch.wait_heartbeat("hal_tof_replay", [](const v1::Heartbeat& h) {
    for (const auto& l : h.loops())
      if (l.name() == "fusion" && l.iterations() > 0) return true;
    return false;
  }, 5s);
  ASSERT_TRUE(hb) << service.output();
  for (const auto& l : hb->loops())
    if (l.name() == "fusion") {
      EXPECT_GT(l.exec_mean_ns(), 0);
      EXPECT_EQ(l.period_ns(), 50'000'000);
    }
  std::filesystem::remove_all(dir);
}

TEST(HalTof, SimBackendFusesTheSimulatedSensorFramesAndRefusesMalformedOnes) {
  Watcher watch;
  ipc::Participant sim("fake_simulation");
  ipc::FramePublisher<PointCloudFrame> pub(sim, registry::require_topic(topic::kSimTofFrames));
  Service service("hal_tof_sim", "backend: sim\nframe_timeout: 5\n");
  ASSERT_TRUE(pub.wait_for_subscribers(1, 20000ms)) << service.output();
  auto send = [&](std::int64_t stamp, std::uint32_t height) {
    auto loan = pub.loan();
    ASSERT_TRUE(loan);
    PointCloudFrame& f = **loan;
    f.width = 224;
    f.height = height;
    f.sensor_mask = 0b0101;
    f.neck_angle = NAN;  // not carried: the head pose from the joint states (none: neck.angle 0)
    f.header.stamp_ns = stamp;
    for (int s = 0; s < kSensors; ++s)
      for (int k = 0; k < kSensorPoints; ++k)
        f.points[static_cast<std::size_t>(s) * kSensorPoints + k] =
            s % 2 == 0 ? PointXyz{2.0f, 0.0f, 0.1f * static_cast<float>(s)} : PointXyz{NAN, NAN, NAN};
    pub.publish(std::move(*loan));
  };
  std::int64_t stamp = 5'000'000'000;
  ASSERT_TRUE(eventually([&] {
    send(stamp += 66'000'000, 684);
    std::this_thread::sleep_for(20ms);
    return watch.count() > 0;
  }, 20s)) << service.output();
  for (int k = 0; k < 10; ++k) {
    send(stamp += 66'000'000, 684);
    std::this_thread::sleep_for(30ms);
  }
  send(stamp += 66'000'000, 100);  // malformed: 100 rows
  ASSERT_TRUE(eventually([&] { return watch.count() >= 8; }, 10s));
  for (const auto& c : watch.clouds()) {
    EXPECT_EQ(c.mask, 0b0101u);
    EXPECT_GE(c.stamp_ns, 5'000'000'000);  // the simulation's stamps
    EXPECT_LT((vec(c.pixel0[0]) - expected_in_base(0, {2, 0, 0})).norm(), 1e-4);
    EXPECT_LT((vec(c.pixel0[2]) - expected_in_base(2, {2, 0, 0.2})).norm(), 1e-4);
    EXPECT_TRUE(c.rows_nan[1]);
    EXPECT_TRUE(c.rows_nan[3]);
  }
  const auto warn = watch.wait_heartbeat("hal_tof_sim", [](const v1::Heartbeat& h) {
    return h.health() == v1::HEALTH_LEVEL_WARN && h.health_message().find("224 x 100") != std::string::npos;
  }, 5s);
  ASSERT_TRUE(warn) << service.output();
  EXPECT_NE(warn->health_message().find(std::string(topic::kSimTofFrames)), std::string::npos);
}

TEST(HalTof, NeckAngleFromJointStatesOrCarriedByTheFrameMovesTheHeadsExtrinsics) {
  Watcher watch;
  ipc::Participant sim("fake_simulation");
  ipc::FramePublisher<PointCloudFrame> pub(sim, registry::require_topic(topic::kSimTofFrames));
  ipc::Publisher<v1::JointState> joints(sim, registry::require_topic(topic::kJointStates));
  Service service("hal_tof_neck", "backend: sim\n");
  ASSERT_TRUE(pub.wait_for_subscribers(1, 20000ms)) << service.output();
  v1::JointState js;
  auto* neck = js.add_joints();
  neck->set_name("neck_pitch");
  neck->set_position(0.4);
  const Eigen::Vector3d target = expected_in_base(1, {1.5, 0, 0}, 0.4);
  ASSERT_GT((target - expected_in_base(1, {1.5, 0, 0}, 0.0)).norm(), 0.3);
  auto send = [&](float carried) {
    auto loan = pub.loan();
    if (!loan) return false;
    PointCloudFrame& f = **loan;
    f.width = 224;
    f.height = 684;
    f.sensor_mask = 0xF;
    f.neck_angle = carried;
    f.header.stamp_ns = 1;
    std::fill(f.points, f.points + PointCloudFrame::kMaxPoints, PointXyz{1.5f, 0, 0});
    pub.publish(std::move(*loan));
    std::this_thread::sleep_for(30ms);
    return true;
  };
  bool moved = eventually([&] {
    joints.publish(js);
    if (!send(NAN)) return false;
    const auto clouds = watch.clouds();
    return !clouds.empty() && (vec(clouds.back().pixel0[1]) - target).norm() < 1e-4 && clouds.back().neck_angle == 0.4f;
  }, 20s);
  EXPECT_TRUE(moved) << service.output();
  // A frame that carries the neck's reading at its capture (the simulation's do) is fused with
  // that one, whatever the last joint state said, and says so.
  const Eigen::Vector3d carried_target = expected_in_base(1, {1.5, 0, 0}, -0.2);
  bool carried = eventually([&] {
    joints.publish(js);
    if (!send(-0.2f)) return false;
    const auto clouds = watch.clouds();
    return !clouds.empty() && (vec(clouds.back().pixel0[1]) - carried_target).norm() < 1e-4 &&
           clouds.back().neck_angle == -0.2f;
  }, 20s);
  EXPECT_TRUE(carried) << service.output();
}

TEST(HalTof, ReplayOfAMissingDirectoryFailsConfigurationWithTheReason) {
  const std::string config = temp_path("hal_tof_bad") + ".yaml";
  std::ofstream(config) << "backend: replay\nreplay:\n  directory: /nonexistent/felis_tof\n  rate_hz: 10\n";
  process::ChildProcess child({FELIS_HAL_TOF, "--name", "hal_tof_bad", "--config", config}, process::ChildProcess::Stderr::kMerge);
  const std::string out = child.read_all(20s);
  EXPECT_EQ(child.wait_exit(10s), 78) << out;
  EXPECT_NE(out.find("replay: /nonexistent/felis_tof is not a directory"), std::string::npos) << out;
  std::filesystem::remove(config);
}
