// `felis optimize` and `felis bench locomotion` as a user runs them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "felis/locomotion/config.h"
#include "felis/process/child_process.h"

namespace {

struct Outcome {
  int status = -1;
  std::string output;
};

Outcome run_felis(std::vector<std::string> args) {
  args.insert(args.begin(), FELIS_CLI);
  felis::process::ChildProcess p(std::move(args), felis::process::ChildProcess::Stderr::kMerge);
  Outcome r;
  r.output = p.read_all(std::chrono::seconds(120));
  r.status = p.wait_exit(std::chrono::seconds(30)).value_or(-1);
  return r;
}

class Dir {
 public:
  Dir() : path_(std::filesystem::temp_directory_path() / ("felis_cli_optimize_" + std::to_string(getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~Dir() { std::filesystem::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

std::string read(const std::string& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string body_of(const std::string& file) {
  std::istringstream in(read(file));
  std::string line, body;
  while (std::getline(in, line)) {
    if (line.rfind('#', 0) != 0) body += line + "\n";
  }
  return body;
}

std::vector<std::string> lines_with(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.find(what) != std::string::npos) out.push_back(line);
  }
  return out;
}

}  // namespace

TEST(CliOptimize, TinyGaitRunWritesAParameterFileTheLoaderReadsWithItsProvenance) {
  Dir dir;
  const Outcome r = run_felis({"optimize", "gait", "--population", "2", "--generations", "2", "--episode-seconds", "0.2",
                       "--seed", "9", "--threads", "2", "--out", dir / "gait.yaml"});
  ASSERT_EQ(r.status, 0) << r.output;
  const auto progress = lines_with(r.output, "{\"generation\":");
  ASSERT_EQ(progress.size(), 2u) << r.output;
  EXPECT_NE(progress[1].find("\"generation\":2,\"evaluations\":4,"), std::string::npos) << progress[1];
  EXPECT_NE(progress[1].find("\"evals_per_s\":"), std::string::npos);
  const felis::locomotion::LocomotionParams p = felis::locomotion::load_locomotion_params(dir / "gait.yaml");
  EXPECT_GT(p.goal_stiffness, 0.0);
  const std::string text = read(dir / "gait.yaml");
  EXPECT_NE(text.find("# command: " FELIS_CLI " optimize gait --population 2"), std::string::npos) << text;
  EXPECT_NE(text.find("# seed: 9\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# generations: 2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# evaluations: 4\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# best_fitness: "), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(dir / "gait.yaml.checkpoint"));

  // The injury problem on top of it (--base-params): its w_NS go into the same file's values.
  const Outcome i = run_felis({"optimize", "injury", "--population", "2", "--generations", "1", "--episode-seconds", "0.2",
                       "--injury-time", "0.1", "--base-params", dir / "gait.yaml", "--out", dir / "injury.yaml",
                       "--quiet"});
  ASSERT_EQ(i.status, 0) << i.output;
  const auto q = felis::locomotion::load_locomotion_params(dir / "injury.yaml");
  EXPECT_EQ(q.rhythm.w_rg, p.rhythm.w_rg);
  EXPECT_NE(read(dir / "injury.yaml").find("# base_params: " + (dir / "gait.yaml")), std::string::npos);
}

TEST(CliOptimize, ResumeContinuesFromTheCheckpointGenerationToTheUninterruptedResult) {
  Dir dir;
  const std::vector<std::string> common = {"optimize", "sphere", "--population", "8", "--seed", "11"};
  auto args = [&](std::vector<std::string> more) {
    auto a = common;
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  const Outcome full = run_felis(args({"--generations", "6", "--out", dir / "full.yaml"}));
  ASSERT_EQ(full.status, 0) << full.output;
  const Outcome first = run_felis(args({"--generations", "3", "--out", dir / "part.yaml"}));
  ASSERT_EQ(first.status, 0) << first.output;
  const Outcome resumed = run_felis(args({"--generations", "6", "--out", dir / "part.yaml", "--resume"}));
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  const auto progress = lines_with(resumed.output, "{\"generation\":");
  ASSERT_EQ(progress.size(), 3u) << resumed.output;
  EXPECT_EQ(progress[0].rfind("{\"generation\":4,\"evaluations\":32,", 0), 0u) << progress[0];
  EXPECT_EQ(body_of(dir / "part.yaml"), body_of(dir / "full.yaml"));
  EXPECT_NE(read(dir / "part.yaml").find("# evaluations: 48\n"), std::string::npos);
}

TEST(CliOptimize, UnknownProblemAndMissingCheckpointAreRefused) {
  Dir dir;
  EXPECT_EQ(run_felis({"optimize", "walking"}).status, 2);
  const Outcome r = run_felis({"optimize", "sphere", "--resume", "--checkpoint", dir / "none.ckpt", "--out", dir / "x.yaml"});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("none.ckpt"), std::string::npos) << r.output;
}

TEST(CliBench, LocomotionBenchPrintsTickClosedLoopAndOptimizerLines) {
  const Outcome r = run_felis({"bench", "locomotion", "--ticks", "200", "--seconds", "0.2", "--episode-seconds", "0.05",
                       "--threads", "2", "--evaluations", "2"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(lines_with(r.output, "\"bench\":\"locomotion_tick\"").size(), 4u) << r.output;
  EXPECT_EQ(lines_with(r.output, "\"bench\":\"locomotion_closed_loop\"").size(), 2u) << r.output;
  const auto opt = lines_with(r.output, "\"bench\":\"optimize_gait\"");
  ASSERT_EQ(opt.size(), 2u) << r.output;
  EXPECT_NE(opt[0].find("\"threads\":1,"), std::string::npos);
  EXPECT_NE(opt[1].find("\"threads\":2,"), std::string::npos);
}
