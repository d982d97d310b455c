// felis_bench_planner prints one JSON line per (map, planner, query) with the documented fields;
// the neural planner and Dijkstra solve the thesis grid's three queries exactly.
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "json_lines.h"

namespace {

using felis::testing::field;
using felis::testing::record_of;

using felis::testing::run_command;

void check_thesis_grid(const std::string& out) {
  const auto lines = felis::testing::parse_json_lines(out);
  std::map<std::string, int> queries, summaries;
  int maps = 0;
  for (const auto& s : lines) {
    const std::string rec = record_of(s);
    if (rec == "map") {
      ++maps;
      EXPECT_EQ(field(s, "nodes").number_value(), 400);
    }
    if (rec == "summary") ++summaries[field(s, "planner").string_value()];
    if (rec != "query") continue;
    const std::string planner = field(s, "planner").string_value();
    ++queries[planner];
    for (const char* key : {"map", "nodes", "connections", "gamma_inf", "query", "status", "cost", "ratio_to_optimum",
                            "neurons_before", "neurons_after", "expanded", "time_ms", "setup_ms", "success"})
      field(s, key);
    EXPECT_EQ(field(s, "map").string_value(), "thesis_grid");
    const std::string status = field(s, "status").string_value();
    if (planner == "neural" || planner == "dijkstra" || planner == "astar") {
      EXPECT_EQ(status, "exact_solution") << planner << " " << field(s, "query").string_value();
      EXPECT_GT(field(s, "neurons_before").number_value(), 0);
      EXPECT_GE(field(s, "neurons_before").number_value(), field(s, "neurons_after").number_value());
      EXPECT_TRUE(field(s, "time_ms").struct_value().fields().contains("p99"));
      EXPECT_TRUE(field(s, "replan_ms").struct_value().fields().contains("p50"));
      field(s, "replan_avoids");
      if (planner != "neural") {
        EXPECT_NEAR(field(s, "ratio_to_optimum").number_value(), 1.0, 1e-9);
      }
    } else {
      field(s, "time_to_within_5pct_s");
      field(s, "best_cost");
    }
  }
  EXPECT_EQ(maps, 1);
  for (const char* p : {"neural", "dijkstra", "astar", "rrtstar", "prmstar", "bitstar"}) {
    EXPECT_EQ(queries[p], 3) << p;
    EXPECT_EQ(summaries[p], 1) << p;
  }
}

TEST(BenchPlannerCli, ThesisGridPrintsEveryPlannerAndQuery) {
  std::string out;
  ASSERT_EQ(run_command(std::string(FELIS_BENCH_PLANNER) + " --maps thesis_grid --repeats 2 --ompl-seconds 0.2", &out), 0);
  check_thesis_grid(out);
}

TEST(BenchPlannerCli, FelisBenchPlannerExecsTheBenchmark) {
  std::string out;
  ASSERT_EQ(run_command(std::string(FELIS_CLI) + " bench planner --maps thesis_grid --repeats 1 --no-ompl --planners neural", &out), 0);
  const auto lines = felis::testing::parse_json_lines(out);
  int neural = 0;
  for (const auto& s : lines)
    if (record_of(s) == "query" && field(s, "planner").string_value() == "neural") ++neural;
  EXPECT_EQ(neural, 3);
}

TEST(BenchPlannerCli, RejectsAnUnknownMapWithUsageExit) {
  std::string out;
  EXPECT_EQ(run_command(std::string(FELIS_BENCH_PLANNER) + " --maps moon", &out), 2);
}

}  // namespace
