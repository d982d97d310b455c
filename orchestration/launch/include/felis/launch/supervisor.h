// Runs a stack: starts services in dependency order, brings managed nodes to active over the
// lifecycle topics, restarts what crashes or goes silent (with backoff), reports every event on
// /system/events and to the caller, and stops everything in reverse order.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "felis/ipc/participant.h"
#include "felis/launch/stack.h"

namespace felis::launch {

struct LaunchEvent {
  std::string service;  // empty for the launcher itself
  std::string kind;     // started, active, exited, restart_scheduled, silent, failed, stopping, stopped, ...
  std::string text;
  double t_s = 0;       // since launch start
};

struct LaunchOptions {
  std::filesystem::path run_dir = ".";
  double start_timeout_s = 20;          // a service not active by then counts as a failed start
  std::optional<double> duration_s;     // stop after this long; otherwise when `stop` is set
  std::function<void(const LaunchEvent&)> on_event;
};

class Supervisor {
 public:
  Supervisor(Stack stack, ipc::Participant& participant, LaunchOptions options);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Blocks until `stop` becomes true, the duration ends, or every service ended. Returns 0 when
  // no service failed.
  int run(const std::atomic<bool>& stop);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::launch
