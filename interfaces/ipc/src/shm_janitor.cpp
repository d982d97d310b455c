#include "felis/ipc/shm_janitor.h"

#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

#include <spdlog/spdlog.h>

namespace felis::ipc {

namespace fs = std::filesystem;

namespace {

bool is_fastdds_file(const std::string& name) {
  return name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0 ||
         name.rfind("fast_datasharing_", 0) == 0;
}

// Adds the paths under `prefix` that the process of /proc/<pid> (`proc`) has mapped or open.
void add_paths_of_process(const fs::path& proc, const std::string& prefix, std::set<std::string>& used) {
  std::ifstream maps(proc / "maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find(prefix);
    if (at == std::string::npos) continue;
    std::string path = line.substr(at);
    if (const auto del = path.find(" (deleted)"); del != std::string::npos) path.resize(del);
    used.insert(path);
  }
  std::error_code fd_ec;
  for (const auto& fd : fs::directory_iterator(proc / "fd", fd_ec)) {
    std::error_code link_ec;
    const auto target = fs::read_symlink(fd.path(), link_ec);
    if (!link_ec && target.string().rfind(prefix, 0) == 0) used.insert(target.string());
  }
}

// Every /dev/shm path some process of this host has mapped or open, as far as /proc lets us see.
std::set<std::string> paths_in_use(const fs::path& dir) {
  std::set<std::string> used;
  const std::string prefix = dir.string() + "/";
  std::error_code ec;
  for (const auto& proc : fs::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    add_paths_of_process(proc.path(), prefix, used);
  }
  return used;
}

}  // namespace

ShmSweepResult sweep_stale_shm(const fs::path& dir, std::chrono::seconds min_age) {
  ShmSweepResult result;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return result;
  const auto used = paths_in_use(dir);
  const auto now = fs::file_time_type::clock::now();
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename();
    if (!is_fastdds_file(name)) continue;
    if (used.count(entry.path().string())) {
      result.in_use.push_back(name);
      continue;
    }
    std::error_code e2;
    const auto mtime = fs::last_write_time(entry.path(), e2);
    if (e2 || now - mtime < min_age) continue;
    const auto size = fs::file_size(entry.path(), e2);
    if (fs::remove(entry.path(), e2)) {
      result.removed.push_back(name);
      result.bytes_freed += e2 ? 0 : size;
    }
  }
  return result;
}

void sweep_stale_shm_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    const auto r = sweep_stale_shm();
    if (!r.removed.empty())
      spdlog::info("ipc: removed {} unused Fast DDS shared-memory files ({:.1f} MB) of exited processes",
                   r.removed.size(), static_cast<double>(r.bytes_freed) / 1e6);
  });
}

std::set<std::string> shm_files_of_this_process(const fs::path& dir) {
  std::set<std::string> paths, names;
  add_paths_of_process("/proc/self", dir.string() + "/", paths);
  for (const auto& p : paths) names.insert(fs::path(p).filename());
  return names;
}

std::string mapping_of(const void* address) {
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    unsigned long lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx", &lo, &hi) != 2) continue;
    if (a < lo || a >= hi) continue;
    const auto slash = line.find('/');
    return slash == std::string::npos ? std::string() : line.substr(slash);
  }
  return {};
}

}  // namespace felis::ipc
