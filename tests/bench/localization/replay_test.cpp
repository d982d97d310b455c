// felis_bench_localization_replay on a synthetic recorded run (a straight walk past two walls,
// the recorded odometry 4 % long and turning off by 2 deg): the replayed matcher is judged
// against the ground truth beside the odometry, the walls take out most of the odometry's error;
// bad overrides and files that are no recorded run are refused with the reason.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "felis/record/mcap.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/simulation.pb.h"
#include "json_lines.h"

namespace {

namespace fs = std::filesystem;
using felis::testing::field;
using felis::testing::record_of;
using felis::testing::run_command;

void set_pose(felis::v1::Pose* p, double x, double y, double yaw) {
  p->mutable_position()->set_x(x);
  p->mutable_position()->set_y(y);
  p->mutable_orientation()->set_z(std::sin(yaw / 2));
  p->mutable_orientation()->set_w(std::cos(yaw / 2));
}

template <class M>
void put(felis::record::McapWriter& w, std::uint16_t channel, std::uint32_t seq, std::int64_t t, const M& m) {
  const std::string bytes = m.SerializeAsString();
  w.write(channel, seq, static_cast<std::uint64_t>(t), static_cast<std::uint64_t>(t),
          std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

// 8 s at 0.25 m/s along x; floor, a wall 3 m ahead and one 1.2 m to the left, as GNG nodes.
fs::path write_run(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path path = dir / "run.mcap";
  felis::record::McapWriter w(path);
  const auto schema = w.add_schema("felis.v1.Any", "protobuf", {});
  const auto odom_ch = w.add_channel(schema, "/meso/localization/odometry", "protobuf");
  const auto truth_ch = w.add_channel(schema, "/sim/ground_truth", "protobuf");
  const auto topo_ch = w.add_channel(schema, "/micro/attention/topology", "protobuf");
  struct Surfel {
    double x, y, z, nx, ny, nz;
    felis::v1::SurfaceLabel label;
  };
  std::vector<Surfel> world;
  for (double x = -0.5; x < 3.0; x += 0.1)
    for (double y = -1.0; y < 1.2; y += 0.1) world.push_back({x, y, 0, 0, 0, 1, felis::v1::SURFACE_LABEL_SAFE_GROUND});
  for (double y = -1.0; y < 1.2; y += 0.1)
    for (double z = 0.05; z < 0.5; z += 0.1) world.push_back({3.0, y, z, -1, 0, 0, felis::v1::SURFACE_LABEL_WALL});
  for (double x = -0.5; x < 3.0; x += 0.1)
    for (double z = 0.05; z < 0.5; z += 0.1) world.push_back({x, 1.2, z, 0, -1, 0, felis::v1::SURFACE_LABEL_WALL});
  const double speed = 0.25;
  std::uint32_t seq = 0;
  for (std::int64_t t = 0; t <= 8'000'000'000; t += 20'000'000) {
    const double s = 1e-9 * static_cast<double>(t), x = speed * s;
    felis::v1::GroundTruth g;
    g.mutable_header()->set_stamp_ns(t);
    set_pose(g.mutable_base()->mutable_pose(), x, 0, 0);
    put(w, truth_ch, seq, t, g);
    felis::v1::Odometry o;
    o.mutable_header()->set_stamp_ns(t);
    const double yaw = 2.0 * M_PI / 180 * s / 8;
    set_pose(o.mutable_pose(), 1.04 * x, 0.5 * 1.04 * x * yaw, yaw);
    for (int k = 0; k < 36; ++k) o.add_pose_covariance(k % 7 == 0 ? 1e-6 + 4e-4 * x : 0.0);
    put(w, odom_ch, seq, t, o);
    if (t % 60'000'000 == 0) {  // a frame every 60 ms
      felis::v1::TopologyGraph f;
      f.mutable_header()->set_stamp_ns(t);
      f.mutable_header()->set_frame_id("base_link");
      for (std::size_t i = 0; i < world.size(); ++i) {
        const auto& p = world[i];
        if (std::hypot(p.x - x, p.y) > 3.5) continue;
        auto* n = f.add_nodes();
        n->set_id(static_cast<std::uint32_t>(i));
        n->mutable_position()->set_x(p.x - x);
        n->mutable_position()->set_y(p.y);
        n->mutable_position()->set_z(p.z);
        n->mutable_normal()->set_x(p.nx);
        n->mutable_normal()->set_y(p.ny);
        n->mutable_normal()->set_z(p.nz);
        n->set_label(p.label);
      }
      put(w, topo_ch, seq, t, f);
    }
    ++seq;
  }
  w.close();
  return path;
}

class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("felis_replay_" + std::to_string(getpid()));
    run_ = write_run(dir_ / "walk");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, run_;
};

TEST_F(Replay, WallsTakeOutMostOfTheRecordedOdometrysErrorAndBothAreReported) {
  std::string out;
  ASSERT_EQ(run_command(std::string(FELIS_BENCH_LOCALIZATION_REPLAY) + " " + (dir_ / "walk").string() +
                            " --set gng_lag=0 --at 4,7.5 --label walls",
                        &out),
            0)
      << out;
  int marks = 0, runs = 0;
  for (const auto& s : felis::testing::parse_json_lines(out)) {
    EXPECT_EQ(field(s, "label").string_value(), "walls");
    EXPECT_EQ(field(s, "run").string_value(), "walk");
    if (record_of(s) == "mark") ++marks;
    if (record_of(s) != "run") continue;
    ++runs;
    EXPECT_EQ(field(s, "frames").number_value(), 134);
    EXPECT_GT(field(s, "corrected").number_value(), 120);
    // The odometry is 4 % long over 2 m: 8 cm off at the end.
    EXPECT_NEAR(field(s, "final_odometry_error_m").number_value(), 0.08, 0.01);
    EXPECT_LT(field(s, "final_replayed_error_m").number_value(), 0.02);
    EXPECT_LT(field(s, "max_replayed_error_m").number_value(), field(s, "max_odometry_error_m").number_value());
  }
  EXPECT_EQ(marks, 2);
  EXPECT_EQ(runs, 1);
}

TEST_F(Replay, BadOverridesAndFilesThatAreNoRecordedRunAreRefusedWithTheReason) {
  // Exit code and everything the command printed, stderr included.
  const auto run = [](const std::string& args, std::string* out) {
    out->clear();
    return run_command("(" + std::string(FELIS_BENCH_LOCALIZATION_REPLAY) + " " + args + " 2>&1)", out);
  };
  std::string out;
  EXPECT_EQ(run(run_.string() + " --set no_such_key=1", &out), 2);
  EXPECT_NE(out.find("matcher.no_such_key: no such matcher parameter"), std::string::npos) << out;
  EXPECT_EQ(run(run_.string() + " --set match_radius=abc", &out), 2);
  EXPECT_NE(out.find("'abc' is not a number"), std::string::npos) << out;
  EXPECT_EQ(run(run_.string() + " --set merge_distance=1", &out), 2);
  EXPECT_NE(out.find("merge_distance"), std::string::npos) << out;
  const fs::path text = dir_ / "notes.txt";
  std::ofstream(text) << "not an mcap\n";
  EXPECT_EQ(run(text.string(), &out), 1);
  EXPECT_NE(out.find("notes.txt"), std::string::npos) << out;
  felis::record::McapWriter(dir_ / "empty.mcap").close();
  EXPECT_EQ(run((dir_ / "empty.mcap").string(), &out), 1);
  EXPECT_NE(out.find("needs /meso/localization/odometry"), std::string::npos) << out;
  EXPECT_EQ(run("--help", &out), 0);
  EXPECT_NE(out.find("--set"), std::string::npos) << out;
}

}  // namespace
