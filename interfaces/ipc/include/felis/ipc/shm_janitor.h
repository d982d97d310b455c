#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace felis::ipc {

// Fast DDS 2.9 leaves its shared-memory files behind when a process dies without cleanup
// (kill -9, crash): SHM transport segments and ports (`fastrtps_*`, `sem.fastrtps_*`) and
// data-sharing pools (`fast_datasharing_*`), about 40 MB per crashed process. A file is stale when
// no process on this host has it open or mapped and it is older than `min_age` (so that a file
// being created right now is never taken).
struct ShmSweepResult {
  std::vector<std::string> removed;     // file names
  std::vector<std::string> in_use;      // kept: some process maps or holds them
  std::uint64_t bytes_freed = 0;
};

ShmSweepResult sweep_stale_shm(const std::filesystem::path& dir = "/dev/shm",
                               std::chrono::seconds min_age = std::chrono::seconds(2));

// sweep_stale_shm() on /dev/shm the first time it is called in this process; later calls do
// nothing. Participants call it before creating their own segments.
void sweep_stale_shm_once();

// Names of the files in `dir` that this process has open or mapped (what the sweep keeps for it).
std::set<std::string> shm_files_of_this_process(const std::filesystem::path& dir = "/dev/shm");

// Name of the file mapped at `address` in this process ("" if anonymous or unmapped);
// lets tests prove that a received frame lives in a writer's data-sharing segment.
std::string mapping_of(const void* address);

}  // namespace felis::ipc
