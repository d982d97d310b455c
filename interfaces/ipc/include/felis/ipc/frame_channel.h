#pragma once

#include <memory>
#include <string>
#include <utility>

#include "felis/ipc/frames.h"
#include "felis/ipc/participant.h"
#include "felis/registry/topic_registry.h"

namespace felis::ipc {

template <PlainFrame T>
PlainType plain_type_of() {
  return PlainType{T::kTypeName, sizeof(T), alignof(T)};
}

template <PlainFrame T>
const registry::TopicSpec& checked_frame_spec(const registry::TopicSpec& spec) {
  if (spec.encoding != registry::Encoding::kPlainFrame || spec.type != T::kTypeName)
    throw std::invalid_argument("topic " + std::string(spec.name) + " carries " + std::string(spec.type) + ", not " +
                                T::kTypeName);
  return spec;
}

// Publishes plain frames. With FrameDelivery::kZeroCopy a frame is written in place into memory
// that subscribers on this host map directly: loan(), fill, publish().
template <PlainFrame T>
class FramePublisher {
 public:
  // A sample owned by the middleware until published or dropped (then it is discarded).
  class Loan {
   public:
    Loan(Loan&& other) noexcept : writer_(std::exchange(other.writer_, nullptr)), sample_(other.sample_) {}
    Loan& operator=(Loan&&) = delete;
    ~Loan() {
      if (writer_) writer_->discard_loan(sample_);
    }
    T* get() const { return sample_; }
    T* operator->() const { return sample_; }
    T& operator*() const { return *sample_; }

   private:
    friend class FramePublisher;
    Loan(RawFrameWriter* writer, T* sample) : writer_(writer), sample_(sample) {}
    RawFrameWriter* writer_;
    T* sample_;
  };

  FramePublisher(Participant& participant, const std::string& topic, const FrameOptions& options)
      : raw_(participant.create_frame_writer(topic, plain_type_of<T>(), options)) {}
  FramePublisher(Participant& participant, const registry::TopicSpec& spec,
                 FrameDelivery delivery = FrameDelivery::kZeroCopy)
      : FramePublisher(participant, std::string(checked_frame_spec<T>(spec).name),
                       FrameOptions{options_for(spec), delivery}) {}

  // nullopt when every sample of the history is still in use.
  std::optional<Loan> loan() {
    void* sample = raw_->loan();
    if (!sample) return std::nullopt;
    return Loan(raw_.get(), static_cast<T*>(sample));
  }
  PublishResult publish(Loan&& loan) {
    RawFrameWriter* writer = std::exchange(loan.writer_, nullptr);
    return writer->write_loaned(loan.sample_);
  }
  PublishResult publish_copy(const T& frame) { return raw_->write_copy(&frame); }

  std::size_t matched_subscribers() const { return raw_->matched_subscribers(); }
  bool wait_for_subscribers(std::size_t n, std::chrono::milliseconds timeout) const {
    return raw_->wait_for_subscribers(n, timeout);
  }
  std::uint64_t loans_written() const { return raw_->loans_written(); }

 private:
  std::unique_ptr<RawFrameWriter> raw_;
};

// Receives plain frames; the callback sees the frame in middleware memory (SampleMeta::loaned),
// valid only during the call. A frame overwritten by the writer while the callback ran is
// counted as lost.
template <PlainFrame T>
class FrameSubscriber {
 public:
  using Callback = std::function<void(const T&, const SampleMeta&)>;

  FrameSubscriber(Participant& participant, const std::string& topic, const FrameOptions& options,
                  Callback callback)
      : raw_(participant.create_frame_reader(topic, plain_type_of<T>(), options,
                                             [cb = std::move(callback)](const void* sample, const SampleMeta& meta) {
                                               cb(*static_cast<const T*>(sample), meta);
                                             })) {}
  FrameSubscriber(Participant& participant, const registry::TopicSpec& spec, Callback callback,
                  FrameDelivery delivery = FrameDelivery::kZeroCopy)
      : FrameSubscriber(participant, std::string(checked_frame_spec<T>(spec).name),
                        FrameOptions{options_for(spec), delivery}, std::move(callback)) {}

  SubscriberStats stats() const { return raw_->stats(); }
  std::size_t matched_publishers() const { return raw_->matched_publishers(); }
  bool wait_for_publishers(std::size_t n, std::chrono::milliseconds timeout) const {
    return raw_->wait_for_publishers(n, timeout);
  }

 private:
  std::unique_ptr<RawFrameReader> raw_;
};

}  // namespace felis::ipc
