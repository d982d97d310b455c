#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace felis::ipc {

// How a participant reaches others. The default confines all traffic to this host: shared memory
// plus UDPv4 bound to 127.0.0.1, discovery by unicast to the initial peers (no multicast at all).
// Multi-host deployments list the other hosts' addresses in `udp_interfaces` and `peers`
// (README, "Going multi-host").
struct TransportConfig {
  int domain_id = 0;
  bool shared_memory = true;
  // One SHM segment per participant carries every copied (non zero-copy) sample to local
  // readers; it must hold a few of the largest frames (1.8 MB ToF cloud).
  std::uint32_t shm_segment_bytes = 16u * 1024u * 1024u;
  bool udp = true;
  // Interfaces UDP may bind to; anything else is never used.
  std::vector<std::string> udp_interfaces = {"127.0.0.1"};
  // Unicast discovery targets (IPv4 addresses). Each is probed on the ports of participant ids
  // 0..max_participants_per_host-1.
  std::vector<std::string> peers = {"127.0.0.1"};
  std::uint32_t max_participants_per_host = 32;
  // Liveliness: a participant silent for this long is dropped (a crashed process is forgotten).
  double lease_duration_s = 3.0;
  double announcement_period_s = 1.0;

  // The default, with FELIS_DOMAIN_ID and FELIS_TRANSPORT_CONFIG (a YAML file) applied.
  static TransportConfig from_environment();
};

// Reads a transport YAML file (keys as the fields above, e.g. `udp_interfaces: [127.0.0.1]`).
// Throws std::runtime_error("<file>:<line>: <key>: <problem>") for bad content.
TransportConfig load_transport_config(const std::filesystem::path& file, TransportConfig base = {});

// Refuses (throws std::runtime_error naming the interfaces) to run on a network with anything
// but loopback when FELIS_REQUIRE_NETNS=1 is set: tests set it so that a test started outside its
// private network namespace fails fast instead of talking to the host network.
void enforce_network_confinement();

}  // namespace felis::ipc
