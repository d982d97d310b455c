// The simulation service as a real process in a private network namespace: the simulated devices
// at their rates, lock-step with a controller over topics (bit-identical when repeated), events,
// ground truth and the outcome, and clear refusal of a bad scenario.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "felis/ipc/channel.h"
#include "felis/ipc/frame_channel.h"
#include "felis/process/child_process.h"
#include "felis/registry/topic_registry.h"
#include "felis/robot/robot_description.h"
#include "felis/v1/actuation.pb.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/simulation.pb.h"
#include "felis/v1/system.pb.h"

using namespace felis;
using namespace std::chrono_literals;
using process::ChildProcess;
namespace topic = registry::topic;

namespace {

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  std::ofstream(path) << text;
  return path;
}

// A 1.5 s scenario on rough ground with a sudden obstacle and a weakened leg.
std::filesystem::path scenario_file() {
  return write_file("sim_service_scenario.yaml", R"(name: service_test
seed: 7
duration: 1.5
world: {kind: rough, amplitude: 0.02}
goal: {x: 2.5, y: -0.5, tolerance: 0.4}
events:
  - {at: 0.5, kind: obstacle_appears, box: cuboid_200x100x50, pose: {x: 0.8, y: 0}}
  - {at: 1.0, kind: leg_injured, leg: rh, mode: weak, factor: 0.5}
success:
  no_fall: true
)");
}

struct Recorded {
  std::vector<std::vector<double>> joint_positions;  // per /sim/hw/joint_states message
  std::vector<std::int64_t> joint_stamps;
  std::size_t imu = 0, feet = 0, scans_left = 0, scans_right = 0, tof = 0, truth = 0, clock = 0;
  std::vector<std::string> events;
  std::optional<v1::ScenarioResult> result;
  std::uint32_t tof_mask = 0;
  std::vector<v1::Goal> goals;
};

// Listens to everything the service publishes; when `controller` is set it answers each joint
// state with goals for the same period (source "test_controller"): a slow sway of the hips plus
// a feedback term on the measured knees, so any lost or reordered message would change the run.
class Harness {
 public:
  explicit Harness(bool controller)
      : p_("sim_service_test"),
        commands_(p_, registry::require_topic(topic::kSimJointCommands)),
        joints_(p_, registry::require_topic(topic::kSimJointStates),
                [this, controller](const v1::JointState& m, const ipc::SampleMeta&) { on_joints(m, controller); }),
        imu_(p_, registry::require_topic(topic::kSimImu), [this](const v1::Imu&, const ipc::SampleMeta&) { count(rec_.imu); }),
        feet_(p_, registry::require_topic(topic::kSimFootContacts),
              [this](const v1::FootContacts&, const ipc::SampleMeta&) { count(rec_.feet); }),
        left_(p_, registry::require_topic(topic::kSimLrfLeftScan), [this](const v1::LaserScan& s, const ipc::SampleMeta&) {
          EXPECT_EQ(s.ranges_size(), 683);
          count(rec_.scans_left);
        }),
        right_(p_, registry::require_topic(topic::kSimLrfRightScan),
               [this](const v1::LaserScan&, const ipc::SampleMeta&) { count(rec_.scans_right); }),
        truth_(p_, registry::require_topic(topic::kGroundTruth), [this](const v1::GroundTruth& g, const ipc::SampleMeta&) {
          EXPECT_EQ(g.feet_size(), 4);
          EXPECT_EQ(g.obstacles_size(), 1);
          count(rec_.truth);
        }),
        clock_(p_, registry::require_topic(topic::kClock), [this](const v1::Clock&, const ipc::SampleMeta&) { count(rec_.clock); }),
        events_(p_, registry::require_topic(topic::kEvents), [this](const v1::SystemEvent& e, const ipc::SampleMeta&) {
          std::lock_guard lock(m_);
          if (e.source() == "sim") rec_.events.push_back(e.kind());
        }),
        result_(p_, registry::require_topic(topic::kScenarioResult),
                [this](const v1::ScenarioResult& r, const ipc::SampleMeta&) {
                  std::lock_guard lock(m_);
                  rec_.result = r;
                }),
        goal_(p_, registry::require_topic(topic::kGoal),
              [this](const v1::Goal& g, const ipc::SampleMeta&) {
                std::lock_guard lock(m_);
                rec_.goals.push_back(g);
              }),
        tof_(p_, registry::require_topic(topic::kSimTofFrames),
             [this](const ipc::PointCloudFrame& f, const ipc::SampleMeta&) {
               std::lock_guard lock(m_);
               ++rec_.tof;
               rec_.tof_mask |= f.sensor_mask;
             }) {}

  Recorded take() {
    std::lock_guard lock(m_);
    return rec_;
  }
  bool has_result() {
    std::lock_guard lock(m_);
    return rec_.result.has_value();
  }

 private:
  void count(std::size_t& n) {
    std::lock_guard lock(m_);
    ++n;
  }

  void on_joints(const v1::JointState& m, bool controller) {
    std::vector<double> q;
    for (const auto& j : m.joints()) q.push_back(j.position());
    if (controller) {
      const double t = m.header().stamp_ns() * 1e-9;
      v1::JointCommand c;
      c.mutable_header()->set_stamp_ns(m.header().stamp_ns());
      c.set_source("test_controller");
      for (const auto& j : m.joints()) {
        const auto& spec = robot_.joint(j.name());
        if (spec.group != robot::JointGroup::kLeg) continue;
        const double stand = robot_.posture("stand").positions[robot_.joint_index(j.name())];
        double goal = stand;
        if (j.name().ends_with("hip_y")) goal += 0.15 * std::sin(6.0 * t);
        if (j.name().ends_with("knee")) goal += 0.3 * (stand - j.position());
        auto* g = c.add_joints();
        g->set_name(j.name());
        g->set_mode(v1::JOINT_CONTROL_MODE_POSITION);
        g->set_position(goal);
      }
      commands_.publish(c, ipc::Stamp::kKeep);
    }
    std::lock_guard lock(m_);
    rec_.joint_positions.push_back(std::move(q));
    rec_.joint_stamps.push_back(m.header().stamp_ns());
  }

  robot::RobotDescription robot_ = robot::load_default_robot_description();
  ipc::Participant p_;
  ipc::Publisher<v1::JointCommand> commands_;
  ipc::Subscriber<v1::JointState> joints_;
  ipc::Subscriber<v1::Imu> imu_;
  ipc::Subscriber<v1::FootContacts> feet_;
  ipc::Subscriber<v1::LaserScan> left_, right_;
  ipc::Subscriber<v1::GroundTruth> truth_;
  ipc::Subscriber<v1::Clock> clock_;
  ipc::Subscriber<v1::SystemEvent> events_;
  ipc::Subscriber<v1::ScenarioResult> result_;
  ipc::Subscriber<v1::Goal> goal_;
  ipc::FrameSubscriber<ipc::PointCloudFrame> tof_;
  std::mutex m_;
  Recorded rec_;
};

Recorded run_service(const std::string& mode, bool controller, const std::string& extra = "") {
  Harness harness(controller);
  const auto config = write_file("sim_service_" + mode + ".yaml",
                                 "scenario: " + scenario_file().string() + "\nmode: " + mode +
                                     "\nlockstep.sources: test_controller\nlockstep.timeout: 2.0\nstart_delay: 1.0\n" + extra);
  ChildProcess sim({FELIS_SIM, "--config", config.string()}, ChildProcess::Stderr::kMerge);
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!harness.has_result() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  const auto rc = sim.wait_exit(10s);
  EXPECT_EQ(rc, 0) << sim.read_all(1s);
  std::this_thread::sleep_for(100ms);
  return harness.take();
}

TEST(SimService, LockStepRunsRepeatBitIdenticallyThroughTheService) {
  const Recorded a = run_service("lockstep", true);
  const Recorded b = run_service("lockstep", true);
  // 1.5 s at 5 ms: periods 0..300 each publish their joint states once.
  ASSERT_EQ(a.joint_positions.size(), 301u);
  ASSERT_EQ(b.joint_positions.size(), 301u);
  EXPECT_EQ(a.joint_stamps, b.joint_stamps);
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.joint_positions.size(); ++k) differing += a.joint_positions[k] != b.joint_positions[k];
  EXPECT_EQ(differing, 0u) << "periods whose recorded joint states differ between the two runs";
  ASSERT_TRUE(a.result && b.result);
  for (const auto& kv : a.result->metrics()) {
    if (kv.key() == "lockstep_timeouts") {
      EXPECT_EQ(kv.value(), "0");
    }
  }
  // The controller's sway moved the joints: the runs are not trivially identical standing still.
  double spread = 0;
  for (const auto& q : a.joint_positions) spread = std::max(spread, std::abs(q[0] - a.joint_positions[0][0]));
  EXPECT_GT(spread, 0.05);
}

TEST(SimService, HeadlessPublishesEveryDeviceAtItsRateWithEventsAndOutcome) {
  const Recorded r = run_service("headless", false);
  EXPECT_EQ(r.joint_positions.size(), 301u);
  EXPECT_EQ(r.feet, 301u);
  EXPECT_EQ(r.imu, 601u);             // 400 Hz: the power-on sample, then two per period
  EXPECT_EQ(r.truth, 301u);
  EXPECT_EQ(r.clock, 301u);
  EXPECT_EQ(r.scans_left, 15u);       // 10 Hz, reported when each 100 ms scan completes
  EXPECT_EQ(r.scans_right, 15u);
  EXPECT_GE(r.tof, 15u);              // 15 Hz, best effort: a frame may be overwritten, rarely
  EXPECT_LE(r.tof, 23u);
  EXPECT_EQ(r.tof_mask, 0xFu);
  EXPECT_EQ(r.events, (std::vector<std::string>{"obstacle_appears", "leg_injured"}));
  ASSERT_TRUE(r.result);
  EXPECT_EQ(r.result->scenario(), "service_test");
  EXPECT_EQ(r.result->seed(), 7u);
  EXPECT_EQ(r.result->sim_duration_ns(), 1'500'000'000);
  ASSERT_EQ(r.result->criteria_size(), 1);
  EXPECT_EQ(r.result->criteria(0).name(), "no_fall");
  EXPECT_EQ(r.result->events_size(), 2);
  // The scenario's goal for the planner, once, in map.
  ASSERT_EQ(r.goals.size(), 1u);
  EXPECT_EQ(r.goals[0].header().frame_id(), "map");
  EXPECT_DOUBLE_EQ(r.goals[0].target().position().x(), 2.5);
  EXPECT_DOUBLE_EQ(r.goals[0].target().position().y(), -0.5);
  EXPECT_DOUBLE_EQ(r.goals[0].position_tolerance(), 0.4);
}

TEST(SimService, ABadScenarioIsRefusedWithItsFileAndLine) {
  const auto bad = write_file("sim_bad_scenario.yaml", "seed: 1\nduration: 5\nworld: {kind: flat}\nwheels: 4\n");
  const auto config = write_file("sim_bad.yaml", "scenario: " + bad.string() + "\n");
  ChildProcess sim({FELIS_SIM, "--config", config.string()}, ChildProcess::Stderr::kMerge);
  const std::string out = sim.read_all(20s);
  EXPECT_EQ(sim.wait_exit(5s), 78);
  EXPECT_NE(out.find(bad.string() + ":4: wheels: unknown key"), std::string::npos) << out;
}

}  // namespace
