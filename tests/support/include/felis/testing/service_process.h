// A service under test as a child process: its config written from text to a temporary file,
// started with --name and --config, its merged stdout/stderr drained on a thread (a full pipe
// would block the node's logging) and kept for failure messages; stopped with SIGTERM (SIGKILL
// after 10 s) and the config removed on destruction.
#pragma once

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "felis/process/child_process.h"

namespace felis::testing {

// <tmp>/<name>_<pid>: unique per test process.
inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()))).string();
}

class ServiceProcess {
 public:
  ServiceProcess(const std::string& executable, const std::string& name, const std::string& config_text)
      : config_(temp_path(name) + ".yaml") {
    std::ofstream(config_) << config_text;
    child_ = std::make_unique<process::ChildProcess>(
        std::vector<std::string>{executable, "--name", name, "--config", config_}, process::ChildProcess::Stderr::kMerge);
    drain_ = std::jthread([this] {
      using namespace std::chrono_literals;
      while (auto line = child_->read_line(60s)) {
        std::lock_guard lock(m_);
        output_ += *line + "\n";
      }
    });
  }
  ~ServiceProcess() {
    using namespace std::chrono_literals;
    child_->kill(SIGTERM);
    if (!child_->wait_exit(10s)) child_->kill(SIGKILL);
    child_->wait_exit(5s);
    if (drain_.joinable()) drain_.join();
    std::filesystem::remove(config_);
  }
  ServiceProcess(const ServiceProcess&) = delete;
  ServiceProcess& operator=(const ServiceProcess&) = delete;

  void kill(int sig) { child_->kill(sig); }
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) { return child_->wait_exit(timeout); }
  const std::string& config() const { return config_; }
  std::string output() {
    std::lock_guard lock(m_);
    return output_;
  }

 private:
  std::string config_;
  std::unique_ptr<process::ChildProcess> child_;
  std::jthread drain_;
  std::mutex m_;
  std::string output_;
};

}  // namespace felis::testing
