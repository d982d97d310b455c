// felis_hal_dynamixel (real backend) against the pty emulator at 1 Mbit/s bus timing: the 16 leg
// joints get one sync write and one sync read per 5 ms period, sustained for 30 s. The rate is
// judged from counts (bus cycles, missed periods, messages received), not from single timings.
#include <cmath>

#include "hal_fixture.h"

using namespace felis;
using namespace felis::test;

TEST(DynamixelHalRate, SixteenJointsSyncWriteAndSyncReadAt200HzFor30sAt1Mbps) {
  const auto link = temp_path("dxl_rate_link");
  auto emulator = make_emulator(link, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}, 1'000'000);
  const auto cfg = write_config("dxl_rate", "device: " + link +
                                                "\nbaud: 1000000\nids: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]\n"
                                                "timeout_margin: 0.002\nstats_period: 1.0\n");
  Peer peer;
  process::ChildProcess hal({FELIS_HAL_DYNAMIXEL, "--config", cfg.string()}, process::ChildProcess::Stderr::kMerge);
  LogDrain drain(hal);
  ASSERT_TRUE(peer.wait_for_hal(20s));
  ASSERT_TRUE(eventually([&] { return peer.states() > 10; }, 20s));

  // A walking-like command stream from "locomotion" at 200 Hz.
  std::atomic<bool> stop{false};
  std::atomic<double> last_knee{0};
  std::thread writer([&] {
    auto next = std::chrono::steady_clock::now();
    for (int k = 0; !stop; ++k) {
      std::vector<std::pair<std::string, double>> joints;
      for (const auto& name : kLegJoints) joints.emplace_back(name, 0.2 * std::sin(0.02 * k));
      const double knee = 1.0 + 0.5 * std::sin(0.02 * k);
      joints[3].second = knee;
      auto c = position_command("locomotion", joints);
      peer.command(c);
      last_knee = knee;
      next += std::chrono::milliseconds(5);
      std::this_thread::sleep_until(next);
    }
  });
  const auto stats_before = emulator->stats();
  const auto states_before = peer.states();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(30s);
  const double window = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto states_in_window = peer.states() - states_before;
  const auto stats_after = emulator->stats();
  stop = true;
  writer.join();
  // The servo follows the last command (goal register written by the sync write).
  const auto goal = emulator->goal_position(4);
  hal.kill(SIGTERM);
  ASSERT_EQ(hal.wait_exit(20s), 0);
  std::this_thread::sleep_for(300ms);
  drain.stop();
  const auto log = drain.text();
  std::filesystem::remove(cfg);

  const auto final_stats = stats_fields(log, "bus stopped:");
  ASSERT_TRUE(final_stats.count("cycles")) << log.substr(log.size() > 4000 ? log.size() - 4000 : 0);
  const double cycles = final_stats.at("cycles"), missed = final_stats.at("missed");
  const double periods = cycles + missed;
  // Every period had exactly one sync write and one sync read on the wire.
  const double sync_reads = static_cast<double>(stats_after.sync_reads - stats_before.sync_reads);
  const double sync_writes = static_cast<double>(stats_after.sync_writes - stats_before.sync_writes);
  const double expected = window / 0.005;
  RecordProperty("cycles", std::to_string(cycles));
  RecordProperty("missed", std::to_string(missed));
  RecordProperty("states_in_window", std::to_string(states_in_window));
  std::printf("window %.1f s: %.0f sync reads, %.0f sync writes, %llu joint states (expected %.0f); service total %.0f "
              "cycles, %.0f missed periods, cycle p50 %.0f us p99 %.0f us\n",
              window, sync_reads, sync_writes, static_cast<unsigned long long>(states_in_window), expected, cycles,
              missed, final_stats.at("cycle_p50_us"), final_stats.at("cycle_p99_us"));
  // Tolerances from counting: at 1 Mbit/s the 16 joints' bytes fill 4.6 ms of the 5 ms period,
  // so on a 2-core test machine some periods are lost to scheduling: at most 15 % of the periods
  // without a cycle (measured 4-12 %; ctest runs it alone, RUN_SERIAL), and every cycle that ran
  // carried one sync read and one sync write and gave one joint state.
  EXPECT_LE(missed, 0.15 * periods);
  EXPECT_GE(sync_reads, 0.85 * expected);
  EXPECT_NEAR(sync_writes, sync_reads, 0.01 * sync_reads + 2);
  EXPECT_GE(static_cast<double>(states_in_window), 0.95 * sync_reads);
  EXPECT_NEAR(dxl::position_from_raw(goal, {1, 0.0}), last_knee.load(), 0.05);
}
