#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include <google/protobuf/util/json_util.h>

#include "commands.h"
#include "felis/ipc/channel.h"
#include "felis/registry/topic_registry.h"
#include "felis/v1/system.pb.h"

namespace felis::cli {

namespace {

// "LIFECYCLE_STATE_ACTIVE" -> "active".
std::string short_name(std::string n, const std::string& prefix) {
  if (n.rfind(prefix, 0) == 0) n = n.substr(prefix.size());
  for (auto& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return n;
}

}  // namespace

int node_list(const NodeListOptions& o) {
  ipc::Participant p("felis_node_list");
  std::mutex m;
  std::map<std::string, v1::Heartbeat> latest;
  ipc::Subscriber<v1::Heartbeat> sub(p, registry::require_topic(registry::topic::kHeartbeat),
                                     [&](const v1::Heartbeat& hb, const ipc::SampleMeta&) {
                                       std::lock_guard lock(m);
                                       latest[hb.node()] = hb;
                                     });
  std::this_thread::sleep_for(std::chrono::duration<double>(o.listen_s));
  std::lock_guard lock(m);
  if (o.json) {
    google::protobuf::util::JsonPrintOptions jopt;
    jopt.preserve_proto_field_names = true;
    for (const auto& [name, hb] : latest) {
      std::string s;
      (void)google::protobuf::util::MessageToJsonString(hb, &s, jopt);
      std::cout << s << "\n";
    }
    return kExitOk;
  }
  std::printf("%-28s %-13s %8s %-16s %10s %8s  %s\n", "NODE", "STATE", "PID", "HOST", "UPTIME_S", "CPU_%", "HEALTH");
  for (const auto& [name, hb] : latest) {
    std::string health = short_name(v1::HealthLevel_Name(hb.health()), "HEALTH_LEVEL_");
    if (!hb.health_message().empty()) health += ": " + hb.health_message();
    std::printf("%-28s %-13s %8u %-16s %10.1f %8.1f  %s\n", name.c_str(), short_name(v1::LifecycleState_Name(hb.state()), "LIFECYCLE_STATE_").c_str(), hb.pid(),
                hb.host().c_str(), static_cast<double>(hb.uptime_ns()) / 1e9, hb.cpu_percent(), health.c_str());
  }
  // Participants that answer discovery but send no heartbeat (tools, foreign programs).
  for (const auto& name : p.discovered_participants()) {
    if (!latest.count(name) && name.rfind("felis_", 0) != 0)
      std::printf("%-28s %-13s %8s %-16s %10s %8s  %s\n", name.c_str(), "-", "-", "-", "-", "-", "no heartbeat");
  }
  return kExitOk;
}

}  // namespace felis::cli
