// `felis bench attention` runs the attention benchmark and prints its JSON lines.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "json_lines.h"

namespace {

int run(const std::string& args, std::string* out) {
  const std::string cmd = std::string(FELIS_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(BenchAttentionCli, PrintsTheChosenPipelinesAsJsonLines) {
  std::string out;
  ASSERT_EQ(run("bench attention --frames 1 --warmup 20 --variants 1 --pipelines dd_gng,gng_u --no-extras", &out), 0);
  const auto lines = felis::testing::parse_json_lines(out);
  std::vector<std::string> pipelines;
  bool summary = false;
  for (const auto& s : lines) {
    const std::string rec = felis::testing::record_of(s);
    if (rec == "pipeline") pipelines.push_back(felis::testing::field(s, "pipeline").string_value());
    summary |= rec == "summary";
  }
  EXPECT_EQ(pipelines, (std::vector<std::string>{"dd_gng", "gng_u"}));
  EXPECT_TRUE(summary);
}

TEST(BenchAttentionCli, RejectsAnUnknownPipelineWithUsageExit) {
  std::string out;
  EXPECT_EQ(run("bench attention --pipelines dd_gng,voxblox --frames 1", &out), 2);
}

}  // namespace
