// systemd units for the robot PC (Th. App. A.3: a NUC), generated from a stack file.
//
// Supervisor mode (default): one unit runs `felis launch <stack>`, which orders, restarts and
// health-checks the services itself. Per-service mode: one unit per service, ordered by
// After=/Requires= from depends_on, restarted by systemd. Both set RemoveIPC=no, so that Fast DDS
// shared memory of a service user survives its last login session ending.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "felis/launch/stack.h"

namespace felis::deploy {

struct DeployOptions {
  std::filesystem::path felis_executable;     // absolute path of `felis`
  std::filesystem::path build_dir;            // ${build_dir} of the stack file
  std::string user = "felis";                 // service account (create it: README)
  std::filesystem::path state_dir = "/var/lib/felis";  // runs and recordings go below it
  std::optional<std::filesystem::path> transport_config;  // FELIS_TRANSPORT_CONFIG
  bool per_service = false;
};

struct UnitFile {
  std::string name;     // e.g. "felis-minimal.service"
  std::string content;
};

std::vector<UnitFile> systemd_units(const launch::Stack& stack, const DeployOptions& options);

}  // namespace felis::deploy
