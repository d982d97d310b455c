#include "felis/bench/attention_bench.h"

#include <cmath>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "json_lines.h"

namespace {

using felis::testing::field;
using felis::testing::parse_json_lines;
using felis::testing::record_of;
using google::protobuf::Struct;

// Every stage's and the total's p50 / p90 / mean are finite, non-negative times.
void expect_times(const Struct& line, const std::string& key, const std::vector<std::string>& stages) {
  SCOPED_TRACE(key);
  const Struct& by_stage = field(line, key).struct_value();
  for (const std::string& stage : stages) {
    const Struct& t = field(by_stage, stage).struct_value();
    for (const char* q : {"p50", "p90", "mean"}) {
      const double v = field(t, q).number_value();
      EXPECT_TRUE(std::isfinite(v) && v >= 0) << stage << "." << q << " = " << v;
    }
  }
  const Struct& total = field(line, "total_" + key).struct_value();
  EXPECT_GT(field(total, "p50").number_value(), 0);
  EXPECT_GE(field(total, "p90").number_value(), field(total, "p50").number_value());
}

// Runs every pipeline once on a few frames (the GNG pipelines after a short warm-up).
const std::map<std::string, Struct>& bench_records() {
  static const std::map<std::string, Struct> records = [] {
    felis::bench::AttentionBenchOptions o;
    o.pipelines = {"dd_gng", "gng_u", "pcl"};
    o.frames = 2;
    o.warmup = 80;
    o.variants = 2;
    o.sudden_obstacle = false;
    o.rungs = false;
    std::ostringstream out, err;
    EXPECT_EQ(felis::bench::run_attention_bench(o, out, err), 0) << err.str();
    std::map<std::string, Struct> r;
    for (const Struct& s : parse_json_lines(out.str())) {
      const std::string rec = record_of(s);
      r[rec == "pipeline" ? field(s, "pipeline").string_value() : rec] = s;
    }
    return r;
  }();
  return records;
}

TEST(AttentionBench, PrintsARunLineOneLinePerPipelineAndASummary) {
  const auto& r = bench_records();
  for (const char* name : {"run", "dd_gng", "gng_u", "pcl_integral", "pcl_omp", "summary"}) {
    EXPECT_EQ(r.count(name), 1u) << name;
  }
  EXPECT_EQ(r.size(), 6u);
  EXPECT_EQ(field(r.at("run"), "points_per_frame").number_value(), 4 * 224 * 171);
}

TEST(AttentionBench, GngPipelinesReportFiniteStageTimesAccuracyAndDensity) {
  const auto& r = bench_records();
  for (const char* name : {"dd_gng", "gng_u"}) {
    SCOPED_TRACE(name);
    const Struct& p = r.at(name);
    expect_times(p, "cpu_ms", {"gng", "segmentation", "affordance"});
    expect_times(p, "wall_ms", {"gng", "segmentation", "affordance"});
    const double acc = field(p, "label_accuracy").number_value();
    EXPECT_GE(acc, 0.0);
    EXPECT_LE(acc, 1.0);
    EXPECT_GT(acc, 0.8);  // a sane floor: floor, wall and box are mostly told apart
    EXPECT_GT(field(p, "evaluated_points").number_value(), 1000);
    EXPECT_GT(field(p, "nodes").number_value(), 2);
    const double ratio = field(p, "density_ratio").number_value();
    EXPECT_TRUE(std::isfinite(ratio) && ratio > 0) << ratio;
  }
}

TEST(AttentionBench, PclPipelinesLabelTheBoxAsObstacleAndTheWallAsWall) {
  const auto& r = bench_records();
  for (const char* name : {"pcl_integral", "pcl_omp"}) {
    SCOPED_TRACE(name);
    const Struct& p = r.at(name);
    expect_times(p, "cpu_ms", {"normals", "regions", "labels"});
    expect_times(p, "wall_ms", {"normals", "regions", "labels"});
    const double acc = field(p, "label_accuracy").number_value();
    EXPECT_GE(acc, 0.0);
    EXPECT_LE(acc, 1.0);
    EXPECT_GT(acc, 0.8);
    const Struct& recall = field(p, "recall").struct_value();
    for (const auto& [label, value] : recall.fields()) {
      EXPECT_GE(value.number_value(), 0.0) << label;
      EXPECT_LE(value.number_value(), 1.0) << label;
    }
    EXPECT_GT(field(recall, "obstacle").number_value(), 0.8);
    EXPECT_GT(field(recall, "wall").number_value(), 0.8);
    EXPECT_GT(field(recall, "safe_ground").number_value(), 0.8);
    EXPECT_GE(field(p, "obstacles").number_value(), 1);
    EXPECT_GT(field(p, "points").number_value(), 100000);  // the whole frame, not a sample
  }
}

TEST(AttentionBench, SummaryComparesDdGngWithEachPeer) {
  const Struct& s = bench_records().at("summary");
  EXPECT_GT(field(s, "dd_gng_total_cpu_ms_p50").number_value(), 0);
  for (const char* peer : {"pcl_integral", "pcl_omp", "gng_u"}) {
    const Struct& p = field(s, peer).struct_value();
    const double speedup = field(p, "speedup_p50").number_value();
    EXPECT_TRUE(std::isfinite(speedup) && speedup > 0) << peer << " " << speedup;
  }
  EXPECT_TRUE(field(field(s, "pcl_omp").struct_value(), "meets_speedup_goal").has_bool_value());
}

TEST(AttentionBench, RejectsUnknownPipelinesAndBadCounts) {
  felis::bench::AttentionBenchOptions o;
  o.pipelines = {"dd_gng", "octomap"};
  std::ostringstream out, err;
  EXPECT_EQ(felis::bench::run_attention_bench(o, out, err), 2);
  EXPECT_NE(err.str().find("unknown pipeline 'octomap'"), std::string::npos) << err.str();
  EXPECT_TRUE(out.str().empty());
  o.pipelines = {"gng_u"};
  o.frames = 0;
  err.str("");
  EXPECT_EQ(felis::bench::run_attention_bench(o, out, err), 2);
  EXPECT_NE(err.str().find("frames >= 1"), std::string::npos) << err.str();
}

TEST(AttentionBench, PclExpandsToBothPclVariantsOnce) {
  std::vector<std::string> p = {"pcl", "dd_gng", "pcl_omp"};
  EXPECT_EQ(felis::bench::normalize_pipelines(p), "");
  EXPECT_EQ(p, (std::vector<std::string>{"pcl_integral", "pcl_omp", "dd_gng"}));
}

}  // namespace
