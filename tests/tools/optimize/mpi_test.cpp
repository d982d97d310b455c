// felis_optimize_mpi on two ranks (loopback only, inside the test's network namespace) gives the
// same result file as the threaded `felis optimize` for the same seed.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "felis/process/child_process.h"

namespace {

std::filesystem::path temp_dir() {
  const auto d = std::filesystem::temp_directory_path() / ("felis_mpi_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d;
}

// The result file without its provenance comments (command line, host, date differ).
std::string body_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line, body;
  while (std::getline(in, line)) {
    if (line.rfind('#', 0) != 0) body += line + "\n";
  }
  return body;
}

int run(std::vector<std::string> argv, std::string* output) {
  felis::process::ChildProcess p(std::move(argv), felis::process::ChildProcess::Stderr::kMerge);
  *output = p.read_all(std::chrono::seconds(90));
  return p.wait_exit(std::chrono::seconds(30)).value_or(-1);
}

std::vector<std::string> mpirun(std::vector<std::string> args) {
  std::vector<std::string> argv = {FELIS_MPIRUN, "-np", "2", "--oversubscribe", "--allow-run-as-root",
                                   "--mca", "btl", "self,vader", "--mca", "oob_tcp_if_include", "lo",
                                   "--mca", "btl_tcp_if_include", "lo", FELIS_OPTIMIZE_MPI};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

void expect_same_result(const std::vector<std::string>& problem_args, const std::string& tag) {
  const auto dir = temp_dir();
  const auto threaded = dir / (tag + "_threads.yaml"), mpi = dir / (tag + "_mpi.yaml");
  std::vector<std::string> a = {FELIS_CLI, "optimize"};
  a.insert(a.end(), problem_args.begin(), problem_args.end());
  a.insert(a.end(), {"--threads", "2", "--out", threaded.string()});
  std::string out;
  ASSERT_EQ(run(a, &out), 0) << out;
  std::vector<std::string> m = problem_args;
  m.insert(m.end(), {"--threads", "1", "--out", mpi.string()});
  ASSERT_EQ(run(mpirun(m), &out), 0) << out;
  EXPECT_NE(out.find("\"result\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"generations\":3"), std::string::npos) << out;
  const std::string body = body_of(threaded);
  EXPECT_FALSE(body.empty());
  EXPECT_EQ(body_of(mpi), body);
  std::ifstream in(mpi);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# workers: 2"), std::string::npos) << text.str();
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(OptimizeMpi, TwoRanksGiveTheThreadedResultOnTheSphereWithSsga) {
  expect_same_result({"sphere", "--population", "10", "--generations", "3", "--seed", "3", "--quiet"}, "ssga");
}

TEST(OptimizeMpi, TwoRanksGiveTheThreadedResultOnTheSphereWithSoea) {
  expect_same_result({"sphere", "--algorithm", "soea", "--population", "9", "--generations", "3", "--seed", "4"},
                     "soea");
}

TEST(OptimizeMpi, TwoRanksGiveTheThreadedResultOnATinyGaitProblem) {
  expect_same_result({"gait", "--population", "3", "--generations", "3", "--seed", "5", "--episode-seconds",
                      "0.2", "--speeds", "0.8", "1.2", "--quiet"},
                     "gait");
}
