// felis_planner as a real process inside a private network namespace: the test plays meso
// localization (a topological map over synthetic terrain with a wall across the straight line,
// the pose), the operator (goals) and attention (an obstacle in base_link), and checks the paths
// and the cognitive map the service publishes, and that it plans on events only.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "felis/ipc/channel.h"
#include "felis/process/child_process.h"
#include "felis/record/mcap.h"
#include "felis/registry/topic_registry.h"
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

struct Service : felis::testing::ServiceProcess {
  Service(const std::string& name, const std::string& config) : ServiceProcess(FELIS_PLANNER, name, config) {}
};

// A 21 x 21 grid, 0.2 m apart, over x 0..4 m, y -2..2 m of gentle terrain, with a wall of raised
// WALL nodes along x = 2 m for y >= -1 m: the way round is south of y = -1.2 m.
constexpr int kN = 21;
constexpr double kSpacing = 0.2, kY0 = -2.0;
constexpr double kWallX = 2.0, kWallYMin = -1.0;

bool is_wall(int i, int j) { return i == 10 && kY0 + j * kSpacing >= kWallYMin - 1e-9; }

double terrain(double x, double y) { return 0.02 * std::sin(1.3 * x) * std::cos(0.9 * y); }

v1::TopologicalMap grid_map() {
  v1::TopologicalMap m;
  m.mutable_header()->set_frame_id("map");
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const double x = i * kSpacing, y = kY0 + j * kSpacing;
      auto* n = m.add_nodes();
      n->set_id(static_cast<std::uint32_t>(j * kN + i));
      n->mutable_position()->set_x(x);
      n->mutable_position()->set_y(y);
      n->mutable_position()->set_z(terrain(x, y) + (is_wall(i, j) ? 0.4 : 0.0));
      n->mutable_normal()->set_z(1.0);
      n->set_label(is_wall(i, j) ? v1::SURFACE_LABEL_WALL : v1::SURFACE_LABEL_SAFE_GROUND);
      n->set_confidence(1.0);
    }
  m.set_revision(1);
  m.set_incremental(false);
  return m;
}

std::string node_file_text() {
  std::string text = "# id x y z label\n";
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const double x = i * kSpacing, y = kY0 + j * kSpacing;
      text += std::to_string(j * kN + i) + " " + std::to_string(x) + ", " + std::to_string(y) + " " +
              std::to_string(terrain(x, y) + (is_wall(i, j) ? 0.4 : 0.0)) + (is_wall(i, j) ? " wall\n" : "\n");
    }
  return text;
}

v1::PoseWithCovariance pose(double x, double y, double yaw) {
  v1::PoseWithCovariance p;
  p.mutable_header()->set_frame_id("map");
  p.set_child_frame_id("base_link");
  p.mutable_pose()->mutable_position()->set_x(x);
  p.mutable_pose()->mutable_position()->set_y(y);
  p.mutable_pose()->mutable_position()->set_z(0.2);
  p.mutable_pose()->mutable_orientation()->set_z(std::sin(yaw / 2));
  p.mutable_pose()->mutable_orientation()->set_w(std::cos(yaw / 2));
  return p;
}

v1::Goal goal(double x, double y, const std::string& frame = "map") {
  v1::Goal g;
  g.mutable_header()->set_frame_id(frame);
  g.mutable_target()->mutable_position()->set_x(x);
  g.mutable_target()->mutable_position()->set_y(y);
  g.mutable_target()->mutable_orientation()->set_w(1.0);
  g.set_position_tolerance(0.3);
  return g;
}

Eigen::Vector2d xy(const v1::Pose& p) { return {p.position().x(), p.position().y()}; }

// y where the segment a-b crosses x = kWallX, if it does.
std::optional<double> wall_crossing(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  if ((a.x() - kWallX) * (b.x() - kWallX) > 0 || a.x() == b.x()) return std::nullopt;
  const double t = (kWallX - a.x()) / (b.x() - a.x());
  return a.y() + t * (b.y() - a.y());
}

bool segment_hits_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                      const Eigen::Vector2d& hi) {
  // Dense sampling is exact enough at the 1 mm scale of this check.
  for (int k = 0; k <= 1000; ++k) {
    const Eigen::Vector2d p = a + (b - a) * (k / 1000.0);
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) return true;
  }
  return false;
}

// The point at arc length s along the path's poses.
Eigen::Vector2d along(const v1::Path& path, double s) {
  for (int i = 1; i < path.poses_size(); ++i) {
    const Eigen::Vector2d a = xy(path.poses(i - 1)), b = xy(path.poses(i));
    const double l = (b - a).norm();
    if (s <= l) return a + (b - a) * (s / l);
    s -= l;
  }
  return xy(path.poses(path.poses_size() - 1));
}

class Watcher {
 public:
  Watcher()
      : p_("planner_test_watcher"),
        paths_(p_, registry::require_topic(topic::kPath),
               [this](const v1::Path& m, const ipc::SampleMeta&) {
                 std::lock_guard lock(m_);
                 path_list_.push_back(m);
               }),
        maps_(p_, registry::require_topic(topic::kCognitiveMap),
              [this](const v1::CognitiveMap& m, const ipc::SampleMeta&) {
                std::lock_guard lock(m_);
                map_list_.push_back(m);
              }) {}
  ipc::Participant& participant() { return p_; }
  std::vector<v1::Path> paths() {
    std::lock_guard lock(m_);
    return path_list_;
  }
  std::size_t path_count() {
    std::lock_guard lock(m_);
    return path_list_.size();
  }
  std::vector<v1::CognitiveMap> maps() {
    std::lock_guard lock(m_);
    return map_list_;
  }

 private:
  ipc::Participant p_;
  ipc::Subscriber<v1::Path> paths_;
  ipc::Subscriber<v1::CognitiveMap> maps_;
  std::mutex m_;
  std::vector<v1::Path> path_list_;
  std::vector<v1::CognitiveMap> map_list_;
};

// The path goes from near `from` to near `to` and crosses the wall's line only through the gap.
void expect_valid_path_around_the_wall(const v1::Path& path, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  ASSERT_EQ(path.status(), v1::PLANNER_STATUS_EXACT_SOLUTION) << path.DebugString();
  ASSERT_GE(path.poses_size(), 2);
  EXPECT_EQ(path.header().frame_id(), "map");
  EXPECT_EQ(path.vertex_ids_size(), path.poses_size());
  EXPECT_GT(path.neurons_on_path(), 1u);
  EXPECT_LE(path.neurons_on_path(), static_cast<std::uint32_t>(path.poses_size()));
  EXPECT_GT(path.cost(), 0.0);
  EXPECT_GT(path.planning_time_ns(), 0);
  EXPECT_LT((xy(path.poses(0)) - from).norm(), 0.2);
  EXPECT_LT((xy(path.poses(path.poses_size() - 1)) - to).norm(), 0.2);
  int crossings = 0;
  for (int i = 1; i < path.poses_size(); ++i) {
    const Eigen::Vector2d a = xy(path.poses(i - 1)), b = xy(path.poses(i));
    if (const auto y = wall_crossing(a, b)) {
      ++crossings;
      EXPECT_LT(*y, kWallYMin - 0.1) << "segment " << i << " crosses the wall at y " << *y;
    }
    // Orientation along the path: the yaw of the segment leaving each pose.
    const auto& q = path.poses(i - 1).orientation();
    const double yaw = 2 * std::atan2(q.z(), q.w());
    const double expected = std::atan2(b.y() - a.y(), b.x() - a.x());
    EXPECT_NEAR(std::remainder(yaw - expected, 2 * M_PI), 0.0, 1e-6) << "pose " << i - 1;
  }
  EXPECT_GE(crossings, 1);
}

}  // namespace

TEST(PlannerService, PlansAroundTheWallReplansOnEventsOnlyAndRefusesBadInput) {
  Watcher watch;
  auto& p = watch.participant();
  ipc::Publisher<v1::TopologicalMap> map_pub(p, registry::require_topic(topic::kTopologicalMap));
  ipc::Publisher<v1::PoseWithCovariance> pose_pub(p, registry::require_topic(topic::kPose));
  ipc::Publisher<v1::Goal> goal_pub(p, registry::require_topic(topic::kGoal));
  ipc::Publisher<v1::Affordances> aff_pub(p, registry::require_topic(topic::kAffordances));
  Service service("planner_it", "planner: neural\n");
  for (const bool matched : {map_pub.wait_for_subscribers(1, 20000ms), pose_pub.wait_for_subscribers(1, 20000ms),
                             goal_pub.wait_for_subscribers(1, 20000ms), aff_pub.wait_for_subscribers(1, 20000ms)})
    ASSERT_TRUE(matched) << service.output();
  std::this_thread::sleep_for(500ms);  // the service's publishers match the watcher too

  auto map = grid_map();
  map_pub.publish(map);
  const Eigen::Vector2d start(0.4, 0.0), target(3.6, 0.0);
  auto start_pose = pose(start.x(), start.y(), 0.0);
  pose_pub.publish(start_pose);
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(watch.path_count(), 0u) << "no goal yet: nothing to plan";
  auto g = goal(target.x(), target.y());
  goal_pub.publish(g);

  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 1; }, 10000ms)) << service.output();
  const v1::Path first = watch.paths().front();
  EXPECT_EQ(first.goal_seq(), g.header().seq());
  EXPECT_FALSE(first.replanned());
  EXPECT_EQ(first.planner(), "neural");
  expect_valid_path_around_the_wall(first, start, target);

  // The cognitive map of the nodes, with its mesh edges.
  ASSERT_TRUE(eventually([&] { return !watch.maps().empty(); }, 5000ms)) << service.output();
  const v1::CognitiveMap cmap = watch.maps().back();
  EXPECT_EQ(cmap.header().frame_id(), "map");
  EXPECT_EQ(cmap.vertices_size(), kN * kN);
  EXPECT_GT(cmap.edges_size(), 2 * kN * kN);
  EXPECT_EQ(cmap.triangles_size() % 3, 0);
  EXPECT_GT(cmap.triangles_size(), 0);
  int blocked = 0;
  for (const auto& e : cmap.edges()) {
    ASSERT_LT(e.a(), static_cast<std::uint32_t>(cmap.vertices_size()));
    ASSERT_LT(e.b(), static_cast<std::uint32_t>(cmap.vertices_size()));
    blocked += !e.traversable();
  }
  EXPECT_GT(blocked, 0) << "the wall's edges are not traversable";

  // The robot where the path starts, turned by 0.3 rad: on the path, so no replan.
  const double yaw = 0.3;
  const Eigen::Vector2d at = xy(first.poses(0));
  auto on_path = pose(at.x(), at.y(), yaw);
  pose_pub.publish(on_path);
  std::this_thread::sleep_for(700ms);
  ASSERT_EQ(watch.path_count(), 1u) << "a pose on the path is no event";

  // An obstacle 1 m along the path, reported in base_link by attention (best effort: sent three
  // times; the same track in the same place is one report).
  const Eigen::Vector2d obstacle = along(first, 1.0);
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  const Eigen::Vector2d in_base = r.transpose() * (obstacle - at);
  v1::Affordances aff;
  aff.mutable_header()->set_frame_id("base_link");
  auto* ob = aff.add_obstacles();
  ob->set_id(7);
  ob->mutable_position()->set_x(in_base.x());
  ob->mutable_position()->set_y(in_base.y());
  ob->mutable_position()->set_z(-0.1);
  ob->mutable_size()->set_x(0.3);
  ob->mutable_size()->set_y(0.3);
  ob->mutable_size()->set_z(0.2);
  ob->set_height(0.2);
  for (int k = 0; k < 3; ++k) {
    aff_pub.publish(aff);
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 2; }, 5000ms)) << service.output();
  std::this_thread::sleep_for(1000ms);
  auto paths = watch.paths();
  ASSERT_EQ(paths.size(), 2u) << "one replan for one obstacle";
  const v1::Path& around = paths[1];
  EXPECT_TRUE(around.replanned());
  EXPECT_EQ(around.goal_seq(), g.header().seq());
  expect_valid_path_around_the_wall(around, at, target);
  // The footprint in map: the base_link square turned by the heading, its x-y bounding box.
  const Eigen::Vector2d half = r.cwiseAbs() * Eigen::Vector2d(0.15, 0.15);
  for (int i = 1; i < around.poses_size(); ++i)
    EXPECT_FALSE(segment_hits_box(xy(around.poses(i - 1)), xy(around.poses(i)), obstacle - half, obstacle + half))
        << "segment " << i << " crosses the obstacle at (" << obstacle.transpose() << ")";
  bool first_crossed = false;
  for (int i = 1; i < first.poses_size(); ++i)
    first_crossed |= segment_hits_box(xy(first.poses(i - 1)), xy(first.poses(i)), obstacle - half, obstacle + half);
  EXPECT_TRUE(first_crossed) << "the obstacle was placed on the first path";

  // Silence: no event, no path.
  std::this_thread::sleep_for(2000ms);
  ASSERT_EQ(watch.path_count(), 2u) << "a path without an event";

  // Bad goals: NaN (refused by ipc), odom, an unknown frame. The service stays up and silent.
  auto nan_goal = goal(std::numeric_limits<double>::quiet_NaN(), 0.0);
  goal_pub.publish(nan_goal);
  std::this_thread::sleep_for(300ms);
  auto odom_goal = goal(3.6, 0.5, "odom");
  goal_pub.publish(odom_goal);
  std::this_thread::sleep_for(300ms);
  auto unknown_goal = goal(3.6, 0.5, "nowhere");
  goal_pub.publish(unknown_goal);
  std::this_thread::sleep_for(1000ms);
  EXPECT_EQ(watch.path_count(), 2u);
  EXPECT_FALSE(service.wait_exit(0ms).has_value()) << service.output();
  EXPECT_NE(service.output().find("frame 'odom' is refused"), std::string::npos) << service.output();
  EXPECT_NE(service.output().find("unknown frame 'nowhere'"), std::string::npos) << service.output();
  EXPECT_NE(service.output().find("is not finite"), std::string::npos) << service.output();

  // ... and answers the next valid goal.
  auto next = goal(3.6, 0.8);
  goal_pub.publish(next);
  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 3; }, 5000ms)) << service.output();
  const v1::Path third = watch.paths()[2];
  EXPECT_EQ(third.goal_seq(), next.header().seq());
  EXPECT_FALSE(third.replanned());
  expect_valid_path_around_the_wall(third, at, Eigen::Vector2d(3.6, 0.8));

  // The robot 1.2 m off that path: a replan from where it is.
  const Eigen::Vector2d off(0.4, 1.6);
  auto off_pose = pose(off.x(), off.y(), 0.0);
  pose_pub.publish(off_pose);
  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 4; }, 5000ms)) << service.output();
  const v1::Path fourth = watch.paths()[3];
  EXPECT_TRUE(fourth.replanned());
  EXPECT_EQ(fourth.goal_seq(), next.header().seq());
  expect_valid_path_around_the_wall(fourth, off, Eigen::Vector2d(3.6, 0.8));
  std::this_thread::sleep_for(2000ms);
  EXPECT_EQ(watch.path_count(), 4u) << "a path without an event";
}

TEST(PlannerService, ReadsItsMapFromANodeFile) {
  const std::string file = felis::testing::temp_path("planner_nodes") + ".txt";
  std::ofstream(file) << node_file_text();
  Watcher watch;
  ipc::Publisher<v1::PoseWithCovariance> pose_pub(watch.participant(), registry::require_topic(topic::kPose));
  ipc::Publisher<v1::Goal> goal_pub(watch.participant(), registry::require_topic(topic::kGoal));
  Service service("planner_file", "planner: astar\nmap_source: height_field_file\nmap_file: " + file + "\n");
  ASSERT_TRUE(pose_pub.wait_for_subscribers(1, 20000ms)) << service.output();
  ASSERT_TRUE(goal_pub.wait_for_subscribers(1, 20000ms)) << service.output();
  std::this_thread::sleep_for(500ms);
  auto g = goal(3.6, 0.0);
  goal_pub.publish(g);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(watch.path_count(), 0u) << "no pose yet";
  auto start = pose(0.4, 0.0, 0.0);
  pose_pub.publish(start);
  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 1; }, 10000ms)) << service.output();
  const v1::Path path = watch.paths().front();
  EXPECT_EQ(path.planner(), "astar");
  EXPECT_EQ(path.goal_seq(), g.header().seq());
  expect_valid_path_around_the_wall(path, Eigen::Vector2d(0.4, 0.0), Eigen::Vector2d(3.6, 0.0));
  ASSERT_TRUE(eventually([&] { return !watch.maps().empty(); }, 5000ms)) << service.output();
  EXPECT_EQ(watch.maps().back().vertices_size(), kN * kN);
  std::filesystem::remove(file);
}

// progress.window: a robot that stays put with a path to follow is stuck against something
// attention does not report; a contact obstacle goes ahead of its body, never forgotten, and the
// planner plans round it. Walking along, it is not stuck.
TEST(PlannerService, NoProgressPlacesAContactObstacleAheadAndReplans) {
  const std::string file = felis::testing::temp_path("planner_stuck") + ".txt";
  std::ofstream(file) << node_file_text();
  Watcher watch;
  ipc::Publisher<v1::PoseWithCovariance> pose_pub(watch.participant(), registry::require_topic(topic::kPose));
  ipc::Publisher<v1::Goal> goal_pub(watch.participant(), registry::require_topic(topic::kGoal));
  Service service("planner_stuck", "planner: astar\nmap_source: height_field_file\nmap_file: " + file +
                                       "\nprogress.window: 1.0\nobstacle_forget_time: 0.5\n");
  ASSERT_TRUE(pose_pub.wait_for_subscribers(1, 20000ms)) << service.output();
  ASSERT_TRUE(goal_pub.wait_for_subscribers(1, 20000ms)) << service.output();
  std::this_thread::sleep_for(500ms);
  auto g = goal(3.6, 0.0);
  goal_pub.publish(g);
  // Walking along at 0.3 m/s for 1.5 s: progress.
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < 1500ms) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto p = pose(0.4, -0.3 * t, -std::numbers::pi / 2);
    pose_pub.publish(p);
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 1; }, 10000ms)) << service.output();
  EXPECT_EQ(service.output().find("no progress"), std::string::npos) << service.output();
  // Standing at (0.4, -0.45) facing -y for 2 s: stuck once the window is spanned.
  const std::size_t before = watch.path_count();
  const auto t1 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t1 < 2000ms) {
    auto p = pose(0.4, -0.45, -std::numbers::pi / 2);
    pose_pub.publish(p);
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(eventually([&] { return service.output().find("contact obstacle 3221225472 at (0.40, -0.80)") !=
                                      std::string::npos; },
                         5000ms))
      << service.output();
  ASSERT_TRUE(eventually([&] { return watch.path_count() > before; }, 5000ms)) << service.output();
  EXPECT_NE(service.output().find("(no progress for 1.0 s: contact obstacle 3221225472 ahead)"), std::string::npos)
      << service.output();
  std::this_thread::sleep_for(1000ms);
  EXPECT_EQ(service.output().find("obstacle 3221225472: forgotten"), std::string::npos) << service.output();
  std::filesystem::remove(file);
}

TEST(PlannerService, RefusesAMissingOrBadNodeFileWithItsLine) {
  {
    Service service("planner_nofile", "map_source: height_field_file\n");
    const auto code = service.wait_exit(20s);
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 78);
    eventually([&] { return service.output().find("map_file") != std::string::npos; }, 2000ms);
    EXPECT_NE(service.output().find(":1: map_file: required"), std::string::npos) << service.output();
  }
  const std::string file = felis::testing::temp_path("planner_bad_nodes") + ".txt";
  std::ofstream(file) << "0 0 0 0\n1 1 0 0\n2 0 1 0 lava\n";
  Service service("planner_badfile", "map_source: height_field_file\nmap_file: " + file + "\n");
  const auto code = service.wait_exit(20s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 78);
  eventually([&] { return service.output().find(file + ":3:") != std::string::npos; }, 2000ms);
  EXPECT_NE(service.output().find(file + ":3: unknown label 'lava'"), std::string::npos) << service.output();
  std::filesystem::remove(file);
}

TEST(PlannerService, RefusesAnOutOfRangeParameterAtItsLine) {
  Service service("planner_range", "planner: neural\nneural:\n  theta: 1.5\n");
  const auto code = service.wait_exit(20s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 78);
  eventually([&] { return service.output().find("neural.theta") != std::string::npos; }, 2000ms);
  EXPECT_NE(service.output().find(":3: neural.theta"), std::string::npos) << service.output();
}

TEST(PlannerService, AddsLrfSweepsToTheMapCountsAFallAndItsMapAndPathAreRecorded) {
  const std::string file = felis::testing::temp_path("planner_lrf_nodes") + ".txt";
  const std::string log = felis::testing::temp_path("planner_rec") + ".mcap";
  std::ofstream(file) << node_file_text();
  Watcher watch;
  auto& p = watch.participant();
  ipc::Publisher<v1::PoseWithCovariance> pose_pub(p, registry::require_topic(topic::kPose));
  ipc::Publisher<v1::Goal> goal_pub(p, registry::require_topic(topic::kGoal));
  ipc::Publisher<v1::LaserSweep> sweep_pub(p, registry::require_topic(topic::kLrfSweep));
  std::mutex hb_mutex;
  std::string health;
  ipc::Subscriber<v1::Heartbeat> hb(p, registry::require_topic(topic::kHeartbeat),
                                    [&](const v1::Heartbeat& h, const ipc::SampleMeta&) {
                                      std::lock_guard lock(hb_mutex);
                                      if (h.node() == "planner_lrf") health = h.health_message();
                                    });
  process::ChildProcess recorder({FELIS_CLI, "record", "-o", log, "--topics", std::string(topic::kCognitiveMap),
                                  std::string(topic::kPath)},
                                 process::ChildProcess::Stderr::kMerge);
  Service service("planner_lrf", "map_source: height_field_file\nmap_file: " + file + "\n");
  ASSERT_TRUE(sweep_pub.wait_for_subscribers(1, 20000ms)) << service.output();
  ASSERT_TRUE(goal_pub.wait_for_subscribers(1, 20000ms)) << service.output();
  // The recorder discovers the service's writers meanwhile; state QoS hands it the latest of each.
  std::this_thread::sleep_for(1500ms);
  auto start = pose(0.4, 0.0, 0.0);
  pose_pub.publish(start);
  auto g = goal(3.6, 0.0);
  goal_pub.publish(g);
  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 1; }, 10000ms)) << service.output();

  // A sweep of ground beyond the map's east edge (x 4.2..5 m in map, base_link 0.4 m behind): flat,
  // but for a 19 deg ramp along its north edge (0.07 m of rise across a 0.2 m cell: a slope, no
  // step) and a 0.1 m step inside the cell x 4.2..4.4, y -0.4..-0.2 of base_link.
  const auto ground = [](double x, double y) {
    if (y >= 0.4) return -0.2 + 0.35 * (x - 3.8);
    if (x >= 4.2 && x < 4.4 && y >= -0.4 && y < -0.2 && x >= 4.3) return -0.1;
    return -0.2;  // the pose is 0.2 m above the ground
  };
  v1::LaserSweep sweep;
  sweep.mutable_header()->set_frame_id("base_link");
  for (double x = 3.81; x <= 4.6; x += 0.04)
    for (double y = -0.49; y <= 0.5; y += 0.04) {
      sweep.add_points(static_cast<float>(x));
      sweep.add_points(static_cast<float>(y));
      sweep.add_points(static_cast<float>(ground(x, y)));
    }
  sweep_pub.publish(sweep);
  ASSERT_TRUE(eventually([&] { return !watch.maps().empty() && watch.maps().back().vertices_size() > kN * kN; }, 5000ms))
      << service.output();
  int ramp_cells = 0, step_cells = 0;
  const v1::CognitiveMap swept = watch.maps().back();
  for (const auto& v : swept.vertices()) {
    if (v.id() < 0x80000000u) continue;  // the node file's
    const double x = v.position().x() - start.pose().position().x(), y = v.position().y();
    if (y >= 0.4) {
      ++ramp_cells;
      EXPECT_EQ(v.label(), v1::SURFACE_LABEL_SAFE_GROUND) << "ramp cell at base_link (" << x << ", " << y << ")";
    } else if (x >= 4.2 && x < 4.4 && y >= -0.4 && y < -0.2) {
      ++step_cells;
      EXPECT_EQ(v.label(), v1::SURFACE_LABEL_OBSTACLE) << "step cell at base_link (" << x << ", " << y << ")";
    } else {
      EXPECT_EQ(v.label(), v1::SURFACE_LABEL_SAFE_GROUND) << "flat cell at base_link (" << x << ", " << y << ")";
    }
  }
  EXPECT_GE(ramp_cells, 3);
  EXPECT_EQ(step_cells, 1);
  // A goal on the swept ground is reachable.
  auto far = goal(4.5, 0.0);
  goal_pub.publish(far);
  ASSERT_TRUE(eventually([&] { return watch.path_count() >= 2; }, 10000ms)) << service.output();
  EXPECT_EQ(watch.paths().back().status(), v1::PLANNER_STATUS_EXACT_SOLUTION) << service.output();

  // Walking 0.6 m, then a pose tilted by 80 deg: one fall.
  for (double x = 0.5; x <= 1.0; x += 0.1) {
    auto walk = pose(x, -1.4, 0.0);
    pose_pub.publish(walk);
    std::this_thread::sleep_for(50ms);
  }
  auto fallen = pose(1.05, -1.4, 0.0);
  fallen.mutable_pose()->mutable_orientation()->set_x(std::sin(0.7));
  fallen.mutable_pose()->mutable_orientation()->set_z(0.0);
  fallen.mutable_pose()->mutable_orientation()->set_w(std::cos(0.7));
  pose_pub.publish(fallen);
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(hb_mutex);
        return health.find("falls 1") != std::string::npos;
      },
      5000ms))
      << health << "\n" << service.output();
  EXPECT_NE(health.find("LRF sweeps 1"), std::string::npos) << health;

  recorder.kill(SIGINT);
  ASSERT_EQ(recorder.wait_exit(10000ms), 0);
  const auto contents = record::read_mcap(log);
  std::map<std::string, int> per_topic;
  for (const auto& m : contents.messages) ++per_topic[contents.channels.at(m.channel_id).topic];
  EXPECT_GE(per_topic[std::string(topic::kPath)], 2);
  EXPECT_GE(per_topic[std::string(topic::kCognitiveMap)], 1);
  std::filesystem::remove(file);
  std::filesystem::remove(log);
}

// obstacle_forget_time: a track attention stops reporting leaves the map after that long, behind
// the robot too, and so does one only a fragment overlapping it keeps being reported; a track
// still reported stays, and so does a track under the head (obstacle_memory_distance), out of
// attention's view.
TEST(PlannerService, ForgetsAnObstacleTrackNoLongerReportedUnlessUnderTheHead) {
  Watcher watch;
  auto& p = watch.participant();
  ipc::Publisher<v1::TopologicalMap> map_pub(p, registry::require_topic(topic::kTopologicalMap));
  ipc::Publisher<v1::PoseWithCovariance> pose_pub(p, registry::require_topic(topic::kPose));
  ipc::Publisher<v1::Affordances> aff_pub(p, registry::require_topic(topic::kAffordances));
  Service service("planner_forget_it", "obstacle_forget_time: 1.0\nobstacle_memory_distance: 0.6\n");
  for (const bool matched : {map_pub.wait_for_subscribers(1, 20000ms), pose_pub.wait_for_subscribers(1, 20000ms),
                             aff_pub.wait_for_subscribers(1, 20000ms)})
    ASSERT_TRUE(matched) << service.output();
  auto map = grid_map();
  map_pub.publish(map);
  auto start_pose = pose(0.4, 0.0, 0.0);
  pose_pub.publish(start_pose);
  std::this_thread::sleep_for(300ms);
  const auto add = [](v1::Affordances& aff, std::uint32_t id, double x, double y) {
    auto* ob = aff.add_obstacles();
    ob->set_id(id);
    ob->mutable_position()->set_x(x);
    ob->mutable_position()->set_y(y);
    ob->mutable_size()->set_x(0.2);
    ob->mutable_size()->set_y(0.2);
    ob->mutable_size()->set_z(0.1);
    ob->set_height(0.1);
  };
  // Tracks 3 (1 m ahead), 5 (1 m behind), 6 (0.3 m ahead, under the head) and 7 (1 m ahead, 1 m
  // to the left) reported for 0.5 s, then silent; track 4 reported all along, and track 8, a
  // fragment overlapping 7.
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < 3500ms) {
    v1::Affordances aff;
    aff.mutable_header()->set_frame_id("base_link");
    if (std::chrono::steady_clock::now() - t0 < 500ms) {
      add(aff, 3, 1.0, 0.0);
      add(aff, 5, -1.0, 0.0);
      add(aff, 6, 0.3, 0.0);
      add(aff, 7, 1.0, 1.0);
    }
    add(aff, 4, 2.0, 0.0);
    add(aff, 8, 1.1, 1.1);
    aff_pub.publish(aff);
    std::this_thread::sleep_for(50ms);
    if (std::chrono::steady_clock::now() - t0 < 1200ms) {
      ASSERT_EQ(service.output().find("obstacle 3: forgotten"), std::string::npos) << "forgotten too early";
    }
  }
  const std::string out = service.output();
  for (const char* gone : {"obstacle 3: forgotten (not reported for 1.0 s)", "obstacle 5: forgotten",
                           "obstacle 7: forgotten"})
    EXPECT_NE(out.find(gone), std::string::npos) << gone << "\n" << out;
  for (const char* kept : {"obstacle 4: forgotten", "obstacle 6: forgotten", "obstacle 8: forgotten"})
    EXPECT_EQ(out.find(kept), std::string::npos) << kept << "\n" << out;
}
