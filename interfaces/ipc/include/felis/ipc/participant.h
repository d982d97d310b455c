#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "felis/ipc/endpoint.h"
#include "felis/ipc/transport.h"

namespace felis::ipc {

// Untyped endpoints. Fast DDS stays inside participant.cpp; the typed wrappers of channel.h and
// frame_channel.h sit on top of these.

class RawPublisher {
 public:
  virtual ~RawPublisher() = default;
  // Protobuf-encoded bytes of one message.
  virtual PublishResult publish(std::span<const std::uint8_t> bytes) = 0;
  virtual std::size_t matched_subscribers() const = 0;
  // Waits until at least `n` subscribers matched; false on timeout.
  virtual bool wait_for_subscribers(std::size_t n, std::chrono::milliseconds timeout) const = 0;
  // Waits until every reliable subscriber acknowledged everything published; false on timeout.
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
  virtual const std::string& topic() const = 0;
};

// Called on a middleware thread; bytes are valid only during the call.
using RawCallback = std::function<void(std::span<const std::uint8_t> bytes, const SampleMeta&)>;

class RawSubscriber {
 public:
  virtual ~RawSubscriber() = default;
  virtual std::size_t matched_publishers() const = 0;
  virtual bool wait_for_publishers(std::size_t n, std::chrono::milliseconds timeout) const = 0;
  virtual const std::string& topic() const = 0;
  // Envelope problems and DDS losses are counted here; the typed layer adds its own counts.
  virtual SubscriberStats stats() const = 0;
  virtual void count_rejected(bool malformed) = 0;
};

// Layout of a plain (fixed-size, pointer-free) frame type.
struct PlainType {
  std::string name;  // DDS type name, e.g. "felis::ipc::PointCloudFrame"
  std::size_t size;
  std::size_t align;
};

enum class FrameDelivery {
  kZeroCopy,  // data-sharing: readers map the writer's memory, loaned samples, no copy
  kCopy,      // serialized through the transports (SHM segment or UDP)
};

class RawFrameWriter {
 public:
  virtual ~RawFrameWriter() = default;
  // A sample in middleware memory to fill in place (uninitialised). nullptr when none is free.
  virtual void* loan() = 0;
  // Publishes a sample obtained from loan(); ownership returns to the middleware.
  virtual PublishResult write_loaned(void* sample) = 0;
  virtual void discard_loan(void* sample) = 0;
  // Publishes a copy of a sample in caller memory.
  virtual PublishResult write_copy(const void* sample) = 0;
  virtual std::size_t matched_subscribers() const = 0;
  virtual bool wait_for_subscribers(std::size_t n, std::chrono::milliseconds timeout) const = 0;
  virtual std::uint64_t loans_written() const = 0;
};

using RawFrameCallback = std::function<void(const void* sample, const SampleMeta&)>;

class RawFrameReader {
 public:
  virtual ~RawFrameReader() = default;
  virtual std::size_t matched_publishers() const = 0;
  virtual bool wait_for_publishers(std::size_t n, std::chrono::milliseconds timeout) const = 0;
  virtual SubscriberStats stats() const = 0;
};

// Which thread runs a frame reader's callback.
enum class FrameDispatch {
  kListener,  // the middleware's listener thread (on_data_available)
  kWaitSet,   // a thread of the reader's own, blocked on a WaitSet
};

struct FrameOptions {
  EndpointOptions endpoint{QosClass::kSensorData};
  FrameDelivery delivery = FrameDelivery::kZeroCopy;
  FrameDispatch dispatch = FrameDispatch::kListener;
};

// One DDS domain participant with the felis transport profile. Thread-safe. Endpoints must be
// destroyed before their participant.
class Participant {
 public:
  // Throws std::runtime_error with the reason when the participant cannot be created.
  explicit Participant(std::string name, TransportConfig config = TransportConfig::from_environment());
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const std::string& name() const;
  const TransportConfig& config() const;

  std::unique_ptr<RawPublisher> create_publisher(const std::string& topic, const std::string& type_name,
                                                 const EndpointOptions& options);
  std::unique_ptr<RawSubscriber> create_subscriber(const std::string& topic, const std::string& type_name,
                                                   const EndpointOptions& options, RawCallback callback);
  std::unique_ptr<RawFrameWriter> create_frame_writer(const std::string& topic, const PlainType& type,
                                                      const FrameOptions& options);
  std::unique_ptr<RawFrameReader> create_frame_reader(const std::string& topic, const PlainType& type,
                                                      const FrameOptions& options, RawFrameCallback callback);

  // Names of the participants currently discovered (their `name` argument), self excluded.
  std::vector<std::string> discovered_participants() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::ipc
