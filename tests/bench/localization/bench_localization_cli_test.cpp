// felis_bench_localization on the first 0.6 m of both worlds prints a run record, a world record
// per world and one method record per (world, method) with finite, documented fields; bad
// options are refused.
#include <cmath>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "json_lines.h"

namespace {

using felis::testing::field;
using felis::testing::record_of;

using felis::testing::run_command;

}  // namespace

TEST(BenchLocalizationCli, ShortRunPrintsEveryMethodOnBothWorlds) {
  std::string out;
  ASSERT_EQ(run_command(std::string(FELIS_BENCH_LOCALIZATION) + " --length 0.6 --warmup 0.2 --gng-substeps 2", &out), 0) << out;
  const auto lines = felis::testing::parse_json_lines(out);
  int runs = 0;
  std::set<std::string> worlds;
  std::map<std::string, std::set<std::string>> methods;
  for (const auto& s : lines) {
    EXPECT_EQ(field(s, "bench").string_value(), "localization");
    const std::string rec = record_of(s);
    if (rec == "run") {
      ++runs;
      EXPECT_TRUE(field(s, "odometry").struct_value().fields().at("synthetic").bool_value());
    } else if (rec == "world") {
      worlds.insert(field(s, "world").string_value());
      EXPECT_GT(field(s, "frames").number_value(), 10);
      EXPECT_GT(field(s, "nodes_mean").number_value(), 50);
      EXPECT_FALSE(field(s, "closed_loop").bool_value());
    } else if (rec == "method") {
      methods[field(s, "world").string_value()].insert(field(s, "method").string_value());
      for (const char* key : {"drift_pct", "yaw_drift_deg_per_m", "final_error_m", "final_error_pct", "p50_ms", "p99_ms",
                              "cpu_p50_ms", "distance_m"}) {
        const double v = field(s, key).number_value();
        EXPECT_TRUE(std::isfinite(v) && v >= 0) << key << " " << v;
      }
      EXPECT_NEAR(field(s, "distance_m").number_value(), 0.6, 0.1);
      field(s, "reference");
      field(s, "final_yaw_error_deg");
    }
  }
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(worlds, (std::set<std::string>{"rooms", "planning"}));
  const std::set<std::string> all = {"odometry", "topology", "pcl_icp_p2plane", "pcl_gicp", "pcl_ndt", "pcl_icp_p2plane_voxel"};
  for (const auto& w : worlds) EXPECT_EQ(methods[w], all) << w;
  // The synthetic odometry's drift is of the order of its 1 % scale error over 0.6 m.
  for (const auto& s : lines)
    if (record_of(s) == "method" && field(s, "method").string_value() == "odometry") {
      EXPECT_LT(field(s, "drift_pct").number_value(), 5.0);
    }
}

// The topology matcher on the first 3 m of both loops (tuning seed 1): within the 2 % and
// 2 ms, and better than the odometry it starts from (measured 1.00 / 0.92 % against 1.24 %, 1.1 ms
// CPU). Before the fusion with the prior and the lag weights it drifted 25-60 %.
TEST(BenchLocalizationCli, TopologyDriftsLessThanTwoPercentInUnderTwoMilliseconds) {
  std::string out;
  ASSERT_EQ(run_command(std::string(FELIS_BENCH_LOCALIZATION) + " --length 3 --methods odometry,topology --seed 1", &out), 0)
      << out;
  std::map<std::string, std::map<std::string, double>> drift, cpu;
  for (const auto& s : felis::testing::parse_json_lines(out))
    if (record_of(s) == "method") {
      drift[field(s, "world").string_value()][field(s, "method").string_value()] = field(s, "drift_pct").number_value();
      cpu[field(s, "world").string_value()][field(s, "method").string_value()] = field(s, "cpu_p50_ms").number_value();
    }
  ASSERT_EQ(drift.size(), 2u);
  for (const auto& [world, d] : drift) {
    EXPECT_LT(d.at("topology"), 1.5) << world;
    EXPECT_LT(d.at("topology"), d.at("odometry")) << world;
    EXPECT_LT(cpu[world].at("topology"), 2.0) << world;
  }
}

TEST(BenchLocalizationCli, RefusesUnknownWorldsAndMethods) {
  std::string out;
  EXPECT_EQ(run_command(std::string(FELIS_BENCH_LOCALIZATION) + " --worlds moon", &out), 2);
  EXPECT_EQ(run_command(std::string(FELIS_BENCH_LOCALIZATION) + " --methods teleport", &out), 2);
}

TEST(BenchLocalizationCli, FelisBenchLocalizationRunsTheBenchmarksBinary) {
  std::string out;
  ASSERT_EQ(run_command(std::string(FELIS_CLI) + " bench localization --help", &out), 0);
  EXPECT_NE(out.find("--methods"), std::string::npos) << out;
  EXPECT_EQ(run_command(std::string(FELIS_CLI) + " bench localization --worlds moon", &out), 2);
}
