// `felis deploy` writes systemd units that systemd itself accepts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "felis/process/child_process.h"

using namespace std::chrono_literals;
using felis::process::ChildProcess;
namespace fs = std::filesystem;

namespace {

struct Run {
  int status;
  std::string out;
};

Run run(std::vector<std::string> argv) {
  ChildProcess p(std::move(argv), ChildProcess::Stderr::kMerge);
  auto out = p.read_all(60s);
  return {p.wait_exit(10s).value_or(-1), out};
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path out_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("felis_deploy_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

}  // namespace

TEST(Deploy, SupervisorUnitPassesSystemdAnalyzeVerify) {
  const auto dir = out_dir("supervisor");
  const auto r = run({FELIS_CLI, "deploy", FELIS_MINIMAL_STACK, "-o", dir.string()});
  ASSERT_EQ(r.status, 0) << r.out;
  const auto unit = dir / "felis-minimal.service";
  ASSERT_TRUE(fs::exists(unit)) << r.out;
  const auto text = read(unit);
  EXPECT_NE(text.find("RemoveIPC=no"), std::string::npos);
  EXPECT_NE(text.find(" launch " + std::string(FELIS_MINIMAL_STACK)), std::string::npos) << text;
  EXPECT_NE(text.find("KillSignal=SIGINT"), std::string::npos);
  const auto v = run({FELIS_SYSTEMD_ANALYZE, "verify", unit.string()});
  EXPECT_EQ(v.status, 0) << v.out;
  fs::remove_all(dir);
}

TEST(Deploy, PerServiceUnitsFollowDependenciesAndPassSystemdAnalyzeVerify) {
  const auto dir = out_dir("per_service");
  const auto r = run({FELIS_CLI, "deploy", FELIS_MINIMAL_STACK, "-o", dir.string(), "--per-service"});
  ASSERT_EQ(r.status, 0) << r.out;
  const auto listener = read(dir / "felis-minimal-provision_listener.service");
  EXPECT_NE(listener.find("Requires=felis-minimal-provision_talker.service"), std::string::npos) << listener;
  EXPECT_NE(listener.find("RestartPreventExitStatus=78"), std::string::npos);
  const auto talker = read(dir / "felis-minimal-provision_talker.service");
  EXPECT_NE(talker.find("Requires=felis-minimal-recorder.service"), std::string::npos) << talker;
  std::vector<std::string> verify = {FELIS_SYSTEMD_ANALYZE, "verify"};
  for (const auto& e : fs::directory_iterator(dir)) verify.push_back(e.path().string());
  EXPECT_EQ(verify.size(), 2u + 4u);  // three services and their target
  const auto v = run(verify);
  EXPECT_EQ(v.status, 0) << v.out;
  fs::remove_all(dir);
}

TEST(Deploy, BadStackFileIsRefusedWithFileLine) {
  const auto dir = out_dir("bad");
  fs::create_directories(dir);
  std::ofstream(dir / "s.yaml") << "services:\n  - {name: A, executable: x}\n";
  const auto r = run({FELIS_CLI, "deploy", (dir / "s.yaml").string(), "-o", (dir / "out").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find((dir / "s.yaml").string() + ":2: services[0].name: \"A\" is not a node name"), std::string::npos)
      << r.out;
  fs::remove_all(dir);
}
