#pragma once

#include <atomic>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <google/protobuf/message.h>
#include <spdlog/spdlog.h>

#include "felis/ipc/participant.h"
#include "felis/ipc/validation.h"
#include "felis/registry/topic_registry.h"

namespace felis::ipc {

template <class Msg>
concept ProtobufMessage = std::derived_from<Msg, google::protobuf::Message>;

template <class Msg>
concept HasHeader = requires(Msg m) {
  m.mutable_header()->set_seq(std::uint64_t{});
  m.mutable_header()->set_stamp_ns(std::int64_t{});
};

// The registry entry, after checking that it carries Msg.
template <ProtobufMessage Msg>
const registry::TopicSpec& checked_spec(const registry::TopicSpec& spec) {
  if (spec.encoding != registry::Encoding::kProtobuf || spec.type != Msg::descriptor()->full_name())
    throw std::invalid_argument("topic " + std::string(spec.name) + " carries " + std::string(spec.type) + ", not " +
                                Msg::descriptor()->full_name());
  return spec;
}

// What publish() does with header.stamp_ns.
enum class Stamp {
  kNow,   // set it from the publisher's clock (when it has one)
  kKeep,  // leave the caller's stamp: the time of the measurement, not of sending
};

// Typed publisher of one protobuf message type on one topic.
template <ProtobufMessage Msg>
class Publisher {
 public:
  using StampFn = std::function<std::int64_t()>;

  Publisher(Participant& participant, const std::string& topic, const EndpointOptions& options, StampFn stamp = {})
      : raw_(participant.create_publisher(topic, Msg::descriptor()->full_name(), options)),
        max_bytes_(options.max_message_bytes),
        stamp_(std::move(stamp)) {}

  // A topic of the registry; its type must be Msg.
  Publisher(Participant& participant, const registry::TopicSpec& spec, StampFn stamp = {})
      : Publisher(participant, std::string(checked_spec<Msg>(spec).name), options_for(spec), std::move(stamp)) {}

  // Fills header.seq (per publisher, from 0) and header.stamp_ns as `stamp` says.
  PublishResult publish(Msg& message, Stamp stamp = Stamp::kNow) {
    if constexpr (HasHeader<Msg>) {
      message.mutable_header()->set_seq(next_seq_++);
      if (stamp == Stamp::kNow && stamp_) message.mutable_header()->set_stamp_ns(stamp_());
    }
    const std::size_t size = message.ByteSizeLong();
    if (size > max_bytes_) return PublishResult::kTooLarge;
    std::lock_guard lock(buffer_mutex_);
    buffer_.resize(size);
    if (!message.SerializeToArray(buffer_.data(), static_cast<int>(size))) return PublishResult::kSerializeFailed;
    return raw_->publish(buffer_);
  }

  std::size_t matched_subscribers() const { return raw_->matched_subscribers(); }
  bool wait_for_subscribers(std::size_t n, std::chrono::milliseconds timeout) const {
    return raw_->wait_for_subscribers(n, timeout);
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) { return raw_->wait_for_acknowledgments(timeout); }
  const std::string& topic() const { return raw_->topic(); }
  // The untyped publisher underneath (tests use it to inject raw payloads).
  RawPublisher& raw() { return *raw_; }

 private:
  std::unique_ptr<RawPublisher> raw_;
  std::size_t max_bytes_;
  StampFn stamp_;
  std::atomic<std::uint64_t> next_seq_{0};
  std::mutex buffer_mutex_;
  std::vector<std::uint8_t> buffer_;
};

struct SubscriberOptions {
  // Refuse messages with NaN/Inf in any float or double field.
  bool reject_non_finite = true;
  // Called (on the middleware thread) for every message that does not parse or is refused.
  std::function<void()> on_reject;
};

// Typed subscriber. The callback runs on a middleware thread with a message that is valid only
// during the call; malformed or invalid payloads never reach it: they are counted and logged.
template <ProtobufMessage Msg>
class Subscriber {
 public:
  using Callback = std::function<void(const Msg&, const SampleMeta&)>;

  Subscriber(Participant& participant, const std::string& topic, const EndpointOptions& options, Callback callback,
             SubscriberOptions sub_options = {})
      : callback_(std::move(callback)), sub_options_(sub_options), topic_(topic) {
    raw_ = participant.create_subscriber(topic, Msg::descriptor()->full_name(), options,
                                         [this](std::span<const std::uint8_t> bytes, const SampleMeta& meta) {
                                           on_bytes(bytes, meta);
                                         });
  }

  Subscriber(Participant& participant, const registry::TopicSpec& spec, Callback callback,
             SubscriberOptions sub_options = {})
      : Subscriber(participant, std::string(checked_spec<Msg>(spec).name), options_for(spec), std::move(callback),
                   sub_options) {}

  ~Subscriber() { raw_.reset(); }

  SubscriberStats stats() const {
    SubscriberStats s = raw_->stats();
    s.received = received_.load();
    s.invalid = invalid_.load();
    return s;
  }
  std::size_t matched_publishers() const { return raw_->matched_publishers(); }
  bool wait_for_publishers(std::size_t n, std::chrono::milliseconds timeout) const {
    return raw_->wait_for_publishers(n, timeout);
  }

 private:
  void on_bytes(std::span<const std::uint8_t> bytes, const SampleMeta& meta) {
    message_.Clear();
    if (!message_.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
      raw_->count_rejected(true);
      if (sub_options_.on_reject) sub_options_.on_reject();
      report("malformed", "payload of " + std::to_string(bytes.size()) + " bytes is not a valid " +
                              Msg::descriptor()->full_name());
      return;
    }
    if (sub_options_.reject_non_finite) {
      if (auto field = find_non_finite(message_)) {
        ++invalid_;
        if (sub_options_.on_reject) sub_options_.on_reject();
        report("invalid", "field " + *field + " is not finite");
        return;
      }
    }
    ++received_;
    callback_(message_, meta);
  }

  // Logs the first rejection and then every 100th, so a flood cannot drown the log.
  void report(const char* what, const std::string& detail) {
    const auto n = ++reports_;
    if (n == 1 || n % 100 == 0)
      spdlog::warn("{}: rejected {} message ({}; {} rejections so far)", topic_, what, detail, n);
  }

  Callback callback_;
  SubscriberOptions sub_options_;
  std::string topic_;
  Msg message_;  // reused: no allocation per sample once warmed up
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> invalid_{0};
  std::atomic<std::uint64_t> reports_{0};
  std::unique_ptr<RawSubscriber> raw_;
};

}  // namespace felis::ipc
