// felis_hal_dynamixel as a process: real backend against the pty emulator (faults, unplug/replug,
// watchdog, clamping, shutdown state) and sim backend against a fake simulation participant.
#include <cmath>

#include "hal_fixture.h"

using namespace felis;
using namespace felis::test;

namespace {

const std::vector<int> kLegIds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};

struct RealRig {
  explicit RealRig(const std::string& name, const std::string& extra = "") {
    link = temp_path("dxl_" + name + "_link");
    // Behaviour tests, not timing: replies at once, and a reply timeout that a loaded test
    // machine does not hit (the timing test is hal_rate_test).
    emulator = make_emulator(link, kLegIds, 3'000'000, false);
    cfg = write_config("dxl_" + name,
                                  "device: " + link + "\nbaud: 3000000\nids: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]\n"
                                  "timeout_margin: 0.01\nabsent_after: 10\nreconnect_interval: 0.2\n" + extra);
    hal = std::make_unique<process::ChildProcess>(std::vector<std::string>{FELIS_HAL_DYNAMIXEL, "--config", cfg.string()},
                                                  process::ChildProcess::Stderr::kMerge);
    drain = std::make_unique<LogDrain>(*hal);
    EXPECT_TRUE(peer.wait_for_hal(20s));
    EXPECT_TRUE(eventually([&] { return peer.states() > 10; }, 20s));
  }
  ~RealRig() {
    hal->kill(SIGTERM);
    hal->wait_exit(20s);
    drain->stop();
    std::filesystem::remove(cfg);
    if (::testing::Test::HasFailure()) {
      const auto log = drain->text();
      std::printf("--- felis_hal_dynamixel log (tail) ---\n%s\n", log.substr(log.size() > 6000 ? log.size() - 6000 : 0).c_str());
    }
  }
  // Publishing goes on: `n` more joint states arrive.
  bool still_publishing(std::uint64_t n = 50) {
    const auto before = peer.states();
    return eventually([&] { return peer.states() >= before + n; }, 10s);
  }
  std::string link;
  std::filesystem::path cfg;
  std::unique_ptr<dxl::BusEmulator> emulator;
  Peer peer;
  std::unique_ptr<process::ChildProcess> hal;
  std::unique_ptr<LogDrain> drain;  // declared after hal: stops reading before hal goes
};

}  // namespace

TEST(DynamixelHal, TorqueIsEnabledOnActivationHoldingThePresentPosition) {
  RealRig rig("activate");
  EXPECT_TRUE(eventually([&] { return rig.emulator->torque_enabled(1) && rig.emulator->torque_enabled(16); }, 10s));
  EXPECT_NEAR(rig.emulator->goal_position(4), 2048, 2);  // held where it was, no jump
  auto s = rig.peer.last_state();
  ASSERT_TRUE(s);
  ASSERT_EQ(s->joints_size(), 16);
  EXPECT_EQ(s->joints(0).name(), "lf_hip_y");
  EXPECT_TRUE(s->joints(0).torque_enabled());
}

TEST(DynamixelHal, EachInjectedFaultGivesAHealthWarningNamingTheDeviceWhilePublishingContinues) {
  RealRig rig("faults");
  rig.emulator->corrupt_next_replies(7, 400);
  EXPECT_TRUE(rig.peer.health_mentions("dynamixel id 7 (rf_hip_z): CRC mismatch", 15s));
  EXPECT_TRUE(rig.still_publishing());

  rig.emulator->drop_next_replies(3, 400);
  EXPECT_TRUE(rig.peer.health_mentions("dynamixel id 3 (lf_hip_z): no status packet", 15s));
  EXPECT_TRUE(rig.still_publishing());

  rig.emulator->set_present(12, false);
  EXPECT_TRUE(rig.peer.health_mentions("dynamixel id 12 (lh_knee): no status packet", 15s));
  EXPECT_TRUE(eventually([&] { return rig.peer.error_bits("lh_knee") & v1::JOINT_ERROR_BIT_NO_RESPONSE; }, 10s));
  EXPECT_TRUE(rig.still_publishing());
  rig.emulator->set_present(12, true);
  EXPECT_TRUE(eventually([&] { return !(rig.peer.error_bits("lh_knee") & v1::JOINT_ERROR_BIT_NO_RESPONSE); }, 15s));

  rig.emulator->set_hardware_error(9, dxl::hardware_error::kOverheating);
  EXPECT_TRUE(rig.peer.health_mentions("dynamixel id 9 (lh_hip_y): hardware error: overheating (torque off)", 15s));
  EXPECT_TRUE(eventually([&] { return rig.peer.error_bits("lh_hip_y") & v1::JOINT_ERROR_BIT_OVERHEATING; }, 10s));
  EXPECT_TRUE(rig.still_publishing());
  const auto hb = rig.peer.heartbeat();
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->health(), v1::HEALTH_LEVEL_WARN);
}

TEST(DynamixelHal, UnplugReplugReconnectsByItself) {
  RealRig rig("unplug");
  rig.emulator->unplug();
  EXPECT_TRUE(rig.peer.health_mentions("dynamixel bus " + rig.link, 15s));
  EXPECT_TRUE(eventually([&] { auto hb = rig.peer.heartbeat(); return hb && hb->health() == v1::HEALTH_LEVEL_ERROR; }, 10s));
  EXPECT_TRUE(eventually([&] { return rig.peer.error_bits("lf_knee") & v1::JOINT_ERROR_BIT_NO_RESPONSE; }, 10s));
  EXPECT_TRUE(rig.still_publishing());  // states go on, flagged
  rig.emulator->replug();
  EXPECT_TRUE(eventually([&] { auto hb = rig.peer.heartbeat(); return hb && hb->health() != v1::HEALTH_LEVEL_ERROR; }, 15s));
  EXPECT_TRUE(eventually([&] { return !(rig.peer.error_bits("lf_knee") & v1::JOINT_ERROR_BIT_NO_RESPONSE); }, 10s));
  EXPECT_TRUE(eventually([&] { return rig.emulator->torque_enabled(4); }, 10s));
}

TEST(DynamixelHal, CommandWatchdogHoldsTheJointAndSaysSo) {
  RealRig rig("watchdog");
  auto c = position_command("locomotion", {{"lf_knee", 0.6}});
  const auto target = dxl::position_to_raw(0.6, {1, 0.0});
  EXPECT_TRUE(eventually([&] {
    rig.peer.command(c);
    return std::abs(rig.emulator->goal_position(4) - target) <= 1;
  }, 10s));
  EXPECT_TRUE(rig.peer.health_mentions("watchdog: no command for lf_knee", 10s));
  EXPECT_TRUE(eventually([&] { return rig.peer.error_bits("lf_knee") & v1::JOINT_ERROR_BIT_COMMAND_EXPIRED; }, 5s));
  EXPECT_TRUE(rig.emulator->torque_enabled(4));  // hold: torque stays on
  EXPECT_FALSE(rig.peer.error_bits("rf_knee") & v1::JOINT_ERROR_BIT_COMMAND_EXPIRED);
}

TEST(DynamixelHal, CommandWatchdogTurnsTorqueOffWhenConfigured) {
  RealRig rig("watchdog_off", "watchdog_action: torque_off\n");
  auto c = position_command("locomotion", {{"rf_knee", 0.4}});
  rig.peer.command(c);
  EXPECT_TRUE(rig.peer.health_mentions("watchdog: no command for rf_knee", 10s));
  EXPECT_TRUE(eventually([&] { return !rig.emulator->torque_enabled(8); }, 5s));
  EXPECT_TRUE(rig.emulator->torque_enabled(4));  // never commanded: held
}

TEST(DynamixelHal, CommandsOutsideTheLimitsAreClampedAndReported) {
  RealRig rig("clamp");
  auto c = position_command("locomotion", {{"lf_knee", 3.0}});
  const auto limit = dxl::position_to_raw(2.5, {1, 0.0});
  // Commanding all along (a stopped writer would let the watchdog take over).
  EXPECT_TRUE(eventually([&] {
    rig.peer.command(c);
    return std::abs(rig.emulator->goal_position(4) - limit) <= 1;
  }, 10s));
  EXPECT_TRUE(rig.peer.health_mentions("command clamped: lf_knee: position 3 rad outside [-0.3, 2.5], clamped to 2.5", 10s));
}

TEST(DynamixelHal, ShutdownLeavesTheServosInTheConfiguredState) {
  RealRig rig("shutdown", "on_deactivate: torque_off\n");
  EXPECT_TRUE(eventually([&] { return rig.emulator->torque_enabled(1); }, 10s));
  rig.hal->kill(SIGTERM);
  EXPECT_EQ(rig.hal->wait_exit(20s), 0);
  for (int id : kLegIds) EXPECT_FALSE(rig.emulator->torque_enabled(static_cast<std::uint8_t>(id))) << "id " << id;
}

TEST(DynamixelHal, SimBackendForwardsEachWritersOwnGoalsWithTheIncomingStampAndSource) {
  const auto cfg = write_config("dxl_sim", "backend: sim\n");
  Peer peer;
  // The fake simulation: publishes the plant's joint states, records the goals it receives.
  std::mutex m;
  std::vector<v1::JointCommand> goals;
  ipc::Publisher<v1::JointState> sim_states(peer.participant(), registry::require_topic(registry::topic::kSimJointStates));
  ipc::Subscriber<v1::JointCommand> sim_goals(peer.participant(), registry::require_topic(registry::topic::kSimJointCommands),
                                              [&](const v1::JointCommand& c, const ipc::SampleMeta&) {
                                                std::lock_guard lock(m);
                                                goals.push_back(c);
                                              });
  process::ChildProcess hal({FELIS_HAL_DYNAMIXEL, "--config", cfg.string()}, process::ChildProcess::Stderr::kMerge);
  LogDrain drain(hal);
  ASSERT_TRUE(peer.wait_for_hal(20s));
  ASSERT_TRUE(sim_states.wait_for_subscribers(1, 20s));
  ASSERT_TRUE(sim_goals.wait_for_publishers(1, 20s));
  std::this_thread::sleep_for(500ms);  // the HAL activates after its endpoints exist

  const auto description = robot::load_default_robot_description();
  auto plant_state = [&](std::int64_t stamp) {
    v1::JointState s;
    s.mutable_header()->set_stamp_ns(stamp);
    for (const auto& j : description.joints()) {
      auto* o = s.add_joints();
      o->set_name(j.name);
      o->set_position(0.1);
    }
    return s;
  };
  std::uint64_t sent = 0;
  for (int k = 0; k < 20; ++k) {
    auto s = plant_state(1'000'000'000 + k * 5'000'000);
    sim_states.publish(s);
    ++sent;
    std::this_thread::sleep_for(5ms);
  }
  auto loco = position_command("locomotion", {{"lf_knee", 1.0}, {"rf_knee", 3.0}});
  loco.mutable_header()->set_stamp_ns(1'100'000'000);
  peer.command(loco);
  ASSERT_TRUE(eventually([&] { std::lock_guard lock(m); return !goals.empty(); }, 10s));
  auto att = position_command("attention", {{"neck_pitch", -0.3}});
  att.mutable_header()->set_stamp_ns(1'105'000'000);
  peer.command(att);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(m);
    for (const auto& g : goals)
      if (g.source() == "attention") return true;
    return false;
  }, 10s));
  std::lock_guard lock(m);
  const v1::JointCommand* first = nullptr;
  const v1::JointCommand* second = nullptr;
  for (const auto& g : goals) {
    if (g.source() == "locomotion" && !first) first = &g;
    if (g.source() == "attention") second = &g;
  }
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->header().stamp_ns(), 1'100'000'000);
  EXPECT_EQ(second->header().stamp_ns(), 1'105'000'000);
  // Only the joints each writer named: the simulation applies each lock-step writer's goals at
  // a period of its own, so one writer's message must not carry another's.
  std::map<std::string, v1::JointCommand::Joint> legs, neck;
  for (const auto& j : first->joints()) legs[j.name()] = j;
  for (const auto& j : second->joints()) neck[j.name()] = j;
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_DOUBLE_EQ(legs["lf_knee"].position(), 1.0);
  EXPECT_DOUBLE_EQ(legs["rf_knee"].position(), 2.5);  // clamped to the description's limit
  ASSERT_EQ(neck.size(), 1u);
  EXPECT_DOUBLE_EQ(neck["neck_pitch"].position(), -0.3);
  EXPECT_GE(peer.states(), sent - 2);  // one /sensors/joint_states per /sim/hw/joint_states
  const auto st = peer.last_state();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->header().stamp_ns(), 1'000'000'000 + 19 * 5'000'000);  // the plant's stamp
  std::filesystem::remove(cfg);
}
