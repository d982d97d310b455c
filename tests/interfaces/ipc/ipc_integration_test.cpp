// Separate processes, real Fast DDS, private network namespace (tests/support/netns-run).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "felis/testing/eventually.h"
#include "felis/ipc/channel.h"
#include "felis/ipc/frame_channel.h"
#include "felis/ipc/shm_janitor.h"
#include "felis/process/child_process.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/system.pb.h"

using namespace felis;
using namespace std::chrono_literals;
using felis::process::ChildProcess;

namespace {

ipc::EndpointOptions reliable() {
  ipc::EndpointOptions o;
  o.qos = ipc::QosClass::kSystem;
  return o;
}

using felis::testing::eventually;

std::set<std::string> shm_files() {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) out.insert(e.path().filename());
  return out;
}

}  // namespace

TEST(IpcIntegration, ReliableStreamOfTenThousandMessagesArrivesInOrderWithNoneLost) {
  ipc::Participant p("test_stream_sub");
  std::mutex m;
  std::vector<std::uint64_t> seqs;
  ipc::Subscriber<v1::SystemEvent> sub(p, "/test/stream", reliable(), [&](const v1::SystemEvent& e, const ipc::SampleMeta&) {
    std::lock_guard lock(m);
    seqs.push_back(e.header().seq());
  });
  ChildProcess peer({FELIS_IPC_TEST_PEER, "stream", "/test/stream", "10000"});
  ASSERT_EQ(peer.expect_line("done", 90s).value_or("timeout"), "done 10000");
  ASSERT_TRUE(eventually([&] { std::lock_guard lock(m); return seqs.size() >= 10000; }, 10s));
  std::lock_guard lock(m);
  ASSERT_EQ(seqs.size(), 10000u);
  for (std::size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], i) << "at " << i;
  EXPECT_EQ(sub.stats().malformed, 0u);
  EXPECT_EQ(sub.stats().lost, 0u);
  EXPECT_EQ(peer.wait_exit(5s), 0);
}

TEST(IpcIntegration, ZeroCopyFrameStreamAt45HzFor10sArrivesIntactFromTheWritersSharedMemory) {
  ipc::Participant p("test_frames_sub");
  std::atomic<int> frames{0}, intact{0}, loaned{0}, in_writer_segment{0};
  std::atomic<std::uint64_t> next_seq{0}, gaps{0};
  ipc::FrameSubscriber<ipc::PointCloudFrame> sub(
      p, "/test/cloud", ipc::FrameOptions{}, [&](const ipc::PointCloudFrame& f, const ipc::SampleMeta& meta) {
        ++frames;
        if (f.header.seq != next_seq.load()) ++gaps;
        next_seq = f.header.seq + 1;
        const auto sum = ipc::frame_checksum(std::as_bytes(std::span(f.points, f.point_count())));
        if (sum == f.header.checksum && f.point_count() == ipc::PointCloudFrame::kMaxPoints) ++intact;
        if (meta.loaned) ++loaned;
        // The frame is read where the writer put it: in its data-sharing segment.
        if (ipc::mapping_of(&f).find("fast_datasharing") != std::string::npos) ++in_writer_segment;
      });
  ChildProcess peer({FELIS_IPC_TEST_PEER, "frames", "/test/cloud", "450", "45"});
  ASSERT_EQ(peer.expect_line("done", 60s).value_or("timeout"), "done loans=450");
  ASSERT_TRUE(eventually([&] { return frames.load() >= 450; }, 5s));
  EXPECT_EQ(frames.load(), 450);
  EXPECT_EQ(intact.load(), 450);
  EXPECT_EQ(loaned.load(), 450);
  EXPECT_EQ(in_writer_segment.load(), 450);
  EXPECT_EQ(gaps.load(), 0u);
  EXPECT_EQ(sub.stats().lost, 0u);
  EXPECT_EQ(peer.wait_exit(5s), 0);
}

TEST(IpcIntegration, MalformedAndNonFinitePayloadsAreRejectedAndCountedWhileValidTrafficContinues) {
  ipc::Participant p("test_mixed_sub");
  std::atomic<int> valid{0};
  ipc::Subscriber<v1::Imu> sub(p, "/test/mixed", reliable(), [&](const v1::Imu& imu, const ipc::SampleMeta&) {
    if (imu.angular_velocity().x() == 0.5) ++valid;
  });
  ChildProcess peer({FELIS_IPC_TEST_PEER, "mixed", "/test/mixed", "300", "100", "50"});
  ASSERT_EQ(peer.expect_line("done", 60s).value_or("timeout"), "done");
  ASSERT_TRUE(eventually([&] { return valid.load() >= 300; }, 10s));
  EXPECT_EQ(valid.load(), 300);
  const auto s = sub.stats();
  EXPECT_EQ(s.received, 300u);
  EXPECT_EQ(s.malformed, 100u);
  EXPECT_EQ(s.invalid, 50u);
}

TEST(IpcIntegration, CrashedPublisherRestartedAtOnceIsRediscoveredAndDeliveryResumes) {
  ipc::Participant p("test_rediscovery_sub");
  std::mutex m;
  std::map<std::string, int> by_source;
  ipc::Subscriber<v1::SystemEvent> sub(p, "/test/ticks", reliable(), [&](const v1::SystemEvent& e, const ipc::SampleMeta&) {
    std::lock_guard lock(m);
    ++by_source[e.source()];
  });
  auto count_of = [&](const std::string& src) {
    std::lock_guard lock(m);
    return by_source[src];
  };
  auto first = std::make_unique<ChildProcess>(std::vector<std::string>{FELIS_IPC_TEST_PEER, "ticker", "/test/ticks", "100"});
  ASSERT_TRUE(first->expect_line("started", 20s));
  const std::string first_pid = std::to_string(first->pid());
  ASSERT_TRUE(eventually([&] { return count_of(first_pid) >= 20; }, 20s));
  first->kill(SIGKILL);
  first->wait_exit(5s);
  ChildProcess second({FELIS_IPC_TEST_PEER, "ticker", "/test/ticks", "100"});
  ASSERT_TRUE(second.expect_line("started", 20s));
  const std::string second_pid = std::to_string(second.pid());
  EXPECT_TRUE(eventually([&] { return count_of(second_pid) >= 50; }, 20s))
      << "received " << count_of(second_pid) << " from the restarted publisher";
}

TEST(IpcIntegration, SharedMemoryLeftByAKilledProcessIsReclaimedAndLiveSegmentsAreKept) {
  ipc::Participant p("test_janitor");
  ipc::FramePublisher<ipc::PointCloudFrame> own(p, "/test/own_cloud", ipc::FrameOptions{});
  const auto before = shm_files();
  {
    ChildProcess peer({FELIS_IPC_TEST_PEER, "hold-frames", "/test/held_cloud"});
    ASSERT_TRUE(peer.expect_line("ready", 20s));
    peer.kill(SIGKILL);
    peer.wait_exit(5s);
  }
  std::set<std::string> left;
  // Fast DDS may open the live participant's port files in the background after the snapshot.
  const auto ours = ipc::shm_files_of_this_process();
  for (const auto& f : shm_files())
    if (!before.count(f) && !ours.count(f)) left.insert(f);
  ASSERT_FALSE(left.empty()) << "the killed process left no files: nothing to test";
  const auto r = ipc::sweep_stale_shm("/dev/shm", std::chrono::seconds(0));
  const auto after = shm_files();
  for (const auto& f : left) EXPECT_FALSE(after.count(f)) << f << " survived the sweep";
  EXPECT_GT(r.bytes_freed, 1'000'000u);
  for (const auto& f : before) {
    if (f.rfind("fast_datasharing_", 0) == 0) {
      EXPECT_TRUE(after.count(f)) << "live segment " << f << " was removed";
    }
  }
  // The live writer still works after the sweep.
  auto loan = own.loan();
  ASSERT_TRUE(loan.has_value());
}
