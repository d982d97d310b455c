#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "felis/registry/topic_registry.h"

namespace felis::ipc {

using registry::QosClass;

// How an endpoint behaves on the wire. Built from the registry entry of its topic
// (`options_for(spec)`); tests and benchmarks may build their own.
struct EndpointOptions {
  QosClass qos = QosClass::kState;
  std::chrono::milliseconds deadline{0};  // 0: no deadline
  // History depth; 0 takes the QoS class default (sensor 4, command 16, state 1, system keep-all).
  int depth = 0;
  // Serialized messages above this are refused at publish and dropped at receive.
  std::size_t max_message_bytes = 8u * 1024u * 1024u;
};

EndpointOptions options_for(const registry::TopicSpec& spec);

enum class PublishResult { kOk, kTooLarge, kSerializeFailed, kLoanFailed, kWriteFailed };
const char* to_string(PublishResult r);

struct SubscriberStats {
  std::uint64_t received = 0;   // samples handed to the callback
  std::uint64_t malformed = 0;  // payloads that did not parse (bad envelope, bad protobuf, too big)
  std::uint64_t invalid = 0;    // parsed but refused by validation (NaN, Inf)
  std::uint64_t lost = 0;       // gaps reported by DDS (sample lost)
};

// What arrived besides the payload.
struct SampleMeta {
  std::int64_t source_stamp_ns = 0;    // writer's DDS source timestamp
  std::uint64_t sequence = 0;          // DDS sequence number of the writer
  std::uint64_t publisher_hash = 0;    // identifies the writer (hash of its GUID)
  bool loaned = false;                 // sample was read in place from middleware memory
};

}  // namespace felis::ipc
