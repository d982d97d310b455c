#include <fstream>
#include <iostream>

#include "commands.h"
#include "felis/deploy/systemd.h"

namespace felis::cli {

int deploy(const DeployCommandOptions& o, const std::filesystem::path& felis_exe, const std::filesystem::path& build_dir) {
  launch::Stack stack;
  std::vector<deploy::UnitFile> units;
  deploy::DeployOptions d;
  d.felis_executable = felis_exe;
  d.build_dir = build_dir;
  d.user = o.user;
  d.state_dir = o.state_dir;
  d.transport_config = o.transport_config;
  d.per_service = o.per_service;
  try {
    stack = launch::load_stack(o.stack_file, {build_dir, o.state_dir / "runs"});
    units = deploy::systemd_units(stack, d);
  } catch (const launch::StackError& e) {
    std::cerr << "felis: deploy: " << e.what() << "\n";
    return kExitUsage;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.output, ec);
  if (ec) {
    std::cerr << "felis: deploy: cannot create " << o.output << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  for (const auto& u : units) {
    std::ofstream(o.output / u.name) << u.content;
    std::cout << "wrote " << (o.output / u.name).string() << "\n";
  }
  const auto main_unit = o.per_service ? "felis-" + stack.name + ".target" : units.front().name;
  std::cout << "\nInstall on the robot PC (as root):\n"
            << "  useradd --system --home " << o.state_dir.string() << " --create-home " << o.user << "\n"
            << "  usermod -aG dialout " << o.user << "   # serial ports of the HAL\n"
            << "  cp " << (o.output / "felis-*").string() << " /etc/systemd/system/\n"
            << "  systemctl daemon-reload && systemctl enable --now " << main_unit << "\n"
            << "  journalctl -fu " << main_unit << "\n";
  return kExitOk;
}

}  // namespace felis::cli
