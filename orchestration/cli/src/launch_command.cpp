#include <csignal>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "felis/launch/supervisor.h"

namespace felis::cli {

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int launch(const LaunchCommandOptions& o, const std::filesystem::path& build_dir) {
  std::error_code ec;
  std::filesystem::create_directories(o.run_dir, ec);
  launch::Stack stack;
  try {
    stack = launch::load_stack(o.stack_file, {build_dir, std::filesystem::absolute(o.run_dir)});
    for (const auto& s : stack.services) launch::resolve_executable(stack, s);
    launch::override_params(stack, o.params);
  } catch (const launch::StackError& e) {
    std::cerr << "felis: launch: " << e.what() << "\n";
    return kExitUsage;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ipc::Participant participant("felis_launch");
  launch::LaunchOptions lo;
  lo.run_dir = o.run_dir;
  lo.duration_s = o.duration_s;
  lo.on_event = [](const launch::LaunchEvent& e) {
    std::printf("[launch %8.3f] %s%s%s: %s\n", e.t_s, e.service.c_str(), e.service.empty() ? "" : " ", e.kind.c_str(),
                e.text.c_str());
    std::fflush(stdout);
  };
  launch::Supervisor supervisor(std::move(stack), participant, lo);
  return supervisor.run(g_stop);
}

}  // namespace felis::cli
