#include "felis/ipc/transport.h"

#include <ifaddrs.h>
#include <net/if.h>

#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

namespace felis::ipc {

namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const YAML::Node& node, const std::string& key,
                       const std::string& problem) {
  const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 1;
  throw std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + key + ": " + problem);
}

template <class T>
T scalar(const std::filesystem::path& file, const YAML::Node& node, const std::string& key, const char* type) {
  if (!node.IsScalar()) fail(file, node, key, std::string("expected ") + type);
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(file, node, key, std::string("expected ") + type + ", got \"" + node.Scalar() + "\"");
  }
}

std::vector<std::string> string_list(const std::filesystem::path& file, const YAML::Node& node,
                                     const std::string& key) {
  if (!node.IsSequence()) fail(file, node, key, "expected a list of IPv4 addresses");
  std::vector<std::string> out;
  for (const auto& item : node) out.push_back(scalar<std::string>(file, item, key, "string"));
  return out;
}

}  // namespace

TransportConfig load_transport_config(const std::filesystem::path& file, TransportConfig c) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(file.string() + ": cannot open");
  } catch (const YAML::ParserException& e) {
    throw std::runtime_error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) return c;
  if (!root.IsMap()) fail(file, root, "(root)", "expected a map of transport settings");
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "domain_id") {
      c.domain_id = scalar<int>(file, v, key, "integer");
      if (c.domain_id < 0 || c.domain_id > 232) fail(file, v, key, std::to_string(c.domain_id) + " out of range [0, 232]");
    } else if (key == "shared_memory") {
      c.shared_memory = scalar<bool>(file, v, key, "bool");
    } else if (key == "shm_segment_bytes") {
      c.shm_segment_bytes = scalar<std::uint32_t>(file, v, key, "unsigned integer");
      if (c.shm_segment_bytes < 1u << 20) fail(file, v, key, "must be at least 1048576");
    } else if (key == "udp") {
      c.udp = scalar<bool>(file, v, key, "bool");
    } else if (key == "udp_interfaces") {
      c.udp_interfaces = string_list(file, v, key);
    } else if (key == "peers") {
      c.peers = string_list(file, v, key);
    } else if (key == "max_participants_per_host") {
      c.max_participants_per_host = scalar<std::uint32_t>(file, v, key, "unsigned integer");
      if (c.max_participants_per_host < 1 || c.max_participants_per_host > 120)
        fail(file, v, key, std::to_string(c.max_participants_per_host) + " out of range [1, 120]");
    } else if (key == "lease_duration_s") {
      c.lease_duration_s = scalar<double>(file, v, key, "double");
      if (!(c.lease_duration_s > 0.1)) fail(file, v, key, "must be > 0.1");
    } else if (key == "announcement_period_s") {
      c.announcement_period_s = scalar<double>(file, v, key, "double");
      if (!(c.announcement_period_s > 0.01)) fail(file, v, key, "must be > 0.01");
    } else {
      fail(file, kv.first, key, "unknown key");
    }
  }
  if (c.udp && c.udp_interfaces.empty()) fail(file, root, "udp_interfaces", "empty while udp is on");
  return c;
}

TransportConfig TransportConfig::from_environment() {
  TransportConfig c;
  if (const char* file = std::getenv("FELIS_TRANSPORT_CONFIG"); file && *file) c = load_transport_config(file, c);
  if (const char* d = std::getenv("FELIS_DOMAIN_ID"); d && *d) {
    char* end = nullptr;
    const long v = std::strtol(d, &end, 10);
    if (*end != '\0' || v < 0 || v > 232)
      throw std::runtime_error(std::string("FELIS_DOMAIN_ID: expected an integer in [0, 232], got \"") + d + "\"");
    c.domain_id = static_cast<int>(v);
  }
  return c;
}

void enforce_network_confinement() {
  const char* required = std::getenv("FELIS_REQUIRE_NETNS");
  if (!required || std::string(required) != "1") return;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) throw std::runtime_error("network confinement: getifaddrs failed");
  std::set<std::string> others;
  for (auto* a = list; a; a = a->ifa_next) {
    if (!(a->ifa_flags & IFF_LOOPBACK)) others.insert(a->ifa_name);
  }
  freeifaddrs(list);
  if (!others.empty()) {
    std::string names;
    for (const auto& n : others) names += (names.empty() ? "" : ", ") + n;
    throw std::runtime_error("network confinement: FELIS_REQUIRE_NETNS=1 but non-loopback interfaces are visible (" +
                             names + "); run inside tests/support/netns-run");
  }
}

}  // namespace felis::ipc
