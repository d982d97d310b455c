// The only translation unit that sees Fast DDS: participants, QoS classes, the protobuf envelope
// type, plain frame types with data-sharing, and the endpoints behind the Raw* interfaces.
#include "felis/ipc/participant.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>

#include "felis/ipc/shm_janitor.h"

namespace felis::ipc {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

EndpointOptions options_for(const registry::TopicSpec& spec) {
  EndpointOptions o;
  o.qos = spec.qos;
  o.deadline = spec.deadline;
  return o;
}

const char* to_string(PublishResult r) {
  switch (r) {
    case PublishResult::kOk: return "ok";
    case PublishResult::kTooLarge: return "message too large";
    case PublishResult::kSerializeFailed: return "serialization failed";
    case PublishResult::kLoanFailed: return "no sample to loan";
    case PublishResult::kWriteFailed: return "write failed";
  }
  return "unknown";
}

namespace {

constexpr std::uint32_t kEnvelopeHeader = 8;  // CDR_LE encapsulation (4) + octet count (4)

// The QoS classes of the registry, in one place.
template <class Qos>
void apply_common(const EndpointOptions& o, Qos& q) {
  switch (o.qos) {
    case QosClass::kSensorData:
      q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = o.depth > 0 ? o.depth : 4;
      break;
    case QosClass::kCommand:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = o.depth > 0 ? o.depth : 16;
      break;
    case QosClass::kState:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = o.depth > 0 ? o.depth : 1;
      break;
    case QosClass::kSystem:
      // Events and logs: nothing may be lost; a slow reader makes the writer wait (bounded).
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      if (o.depth > 0) {
        q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
        q.history().depth = o.depth;
      } else {
        q.history().kind = dds::KEEP_ALL_HISTORY_QOS;
        q.resource_limits().max_samples = 5000;
        q.resource_limits().max_instances = 1;
        q.resource_limits().max_samples_per_instance = 5000;
      }
      break;
  }
  if (o.qos == QosClass::kSensorData || o.qos == QosClass::kCommand) {
    q.resource_limits().max_samples = std::max(q.history().depth, 1);
    q.resource_limits().max_instances = 1;
    q.resource_limits().max_samples_per_instance = q.resource_limits().max_samples;
  }
  if (o.deadline.count() > 0) {
    q.deadline().period = eprosima::fastrtps::Duration_t(static_cast<double>(o.deadline.count()) / 1000.0);
  }
}

dds::DataWriterQos writer_qos(const EndpointOptions& o) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  apply_common(o, q);
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1.0);
  // Default heartbeats every 3 s would make a full keep-all history wait that long for acks.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0.05);
  q.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  return q;
}

dds::DataReaderQos reader_qos(const EndpointOptions& o) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  apply_common(o, q);
  // A reader that only needs best effort matches any writer.
  return q;
}

std::int64_t to_ns(const rtps::Time_t& t) {
  return static_cast<std::int64_t>(t.seconds()) * 1'000'000'000LL + t.nanosec();
}

std::uint64_t hash_guid(const rtps::GUID_t& g) {
  std::uint64_t h = 1469598103934665603ull;
  for (auto b : g.guidPrefix.value) h = (h ^ b) * 1099511628211ull;
  for (auto b : g.entityId.value) h = (h ^ b) * 1099511628211ull;
  return h;
}

SampleMeta meta_of(const dds::SampleInfo& info, bool loaned) {
  SampleMeta m;
  m.source_stamp_ns = to_ns(info.source_timestamp);
  m.sequence = info.sample_identity.sequence_number().to64long();
  m.publisher_hash = hash_guid(info.sample_identity.writer_guid());
  m.loaned = loaned;
  return m;
}

// The sample type of protobuf topics: an opaque octet sequence, encoded as CDR
// `sequence<octet>` so that any DDS tool sees a valid payload.
struct Envelope {
  std::span<const std::uint8_t> outgoing;  // set by the publisher, not owned
  std::vector<std::uint8_t> incoming;      // filled by deserialize, reused
  bool malformed = false;
  std::size_t declared = 0;
};

class EnvelopeType : public dds::TopicDataType {
 public:
  EnvelopeType(const std::string& name, std::size_t max_bytes) : max_bytes_(max_bytes) {
    setName(name.c_str());
    m_typeSize = static_cast<std::uint32_t>(max_bytes + kEnvelopeHeader);
    m_isGetKeyDefined = false;
  }

  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto& bytes = static_cast<Envelope*>(data)->outgoing;
    if (payload->max_size < bytes.size() + kEnvelopeHeader) return false;
    std::uint8_t* out = payload->data;
    out[0] = 0x00;
    out[1] = 0x01;  // CDR little endian
    out[2] = out[3] = 0;
    const auto n = static_cast<std::uint32_t>(bytes.size());
    std::memcpy(out + 4, &n, 4);
    if (n) std::memcpy(out + kEnvelopeHeader, bytes.data(), n);
    payload->length = n + kEnvelopeHeader;
    payload->encapsulation = CDR_LE;
    return true;
  }

  // Never fails: a bad envelope is flagged so that the subscriber counts and reports it.
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    auto* e = static_cast<Envelope*>(data);
    e->incoming.clear();
    e->malformed = true;
    e->declared = 0;
    if (payload->length < kEnvelopeHeader || payload->data[0] != 0x00 || payload->data[1] != 0x01) return true;
    std::uint32_t n = 0;
    std::memcpy(&n, payload->data + 4, 4);
    e->declared = n;
    if (n > payload->length - kEnvelopeHeader || n > max_bytes_) return true;
    e->incoming.assign(payload->data + kEnvelopeHeader, payload->data + kEnvelopeHeader + n);
    e->malformed = false;
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<Envelope*>(data)->outgoing.size();
    return [n] { return static_cast<std::uint32_t>(n + kEnvelopeHeader); };
  }
  void* createData() override { return new Envelope(); }
  void deleteData(void* data) override { delete static_cast<Envelope*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }

 private:
  std::size_t max_bytes_;
};

// A plain frame type: bounded and plain, so that data-sharing and loans apply.
class PlainFrameType : public dds::TopicDataType {
 public:
  explicit PlainFrameType(const PlainType& t) : size_(t.size), align_(t.align) {
    setName(t.name.c_str());
    m_typeSize = static_cast<std::uint32_t>(t.size + 4);
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    if (payload->max_size < size_ + 4) return false;
    payload->data[0] = 0x00;
    payload->data[1] = 0x01;
    payload->data[2] = payload->data[3] = 0;
    std::memcpy(payload->data + 4, data, size_);
    payload->length = static_cast<std::uint32_t>(size_ + 4);
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length != size_ + 4) return false;
    std::memcpy(data, payload->data + 4, size_);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    const auto n = static_cast<std::uint32_t>(size_ + 4);
    return [n] { return n; };
  }
  void* createData() override { return ::operator new(size_, std::align_val_t(std::max<std::size_t>(align_, 8))); }
  void deleteData(void* data) override {
    ::operator delete(data, std::align_val_t(std::max<std::size_t>(align_, 8)));
  }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
  bool is_bounded() const override { return true; }
  bool is_plain() const override { return true; }
  // Loaned samples stay uninitialised: the publisher fills every byte it uses.
  bool construct_sample(void*) const override { return true; }

 private:
  std::size_t size_;
  std::size_t align_;
};

// Counts matches so that callers can wait for their peers.
class MatchCounter {
 public:
  void set(int count) {
    {
      std::lock_guard lock(mutex_);
      count_ = count;
    }
    cv_.notify_all();
  }
  std::size_t get() const {
    std::lock_guard lock(mutex_);
    return static_cast<std::size_t>(std::max(count_, 0));
  }
  bool wait_for(std::size_t n, std::chrono::milliseconds timeout) const {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return count_ >= static_cast<int>(n); });
  }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  int count_ = 0;
};

class WriterListener : public dds::DataWriterListener {
 public:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matches.set(s.current_count);
  }
  MatchCounter matches;
};

// Base for readers: match counting, loss counting, and a guard so that no callback runs once the
// owner started to go away.
class ReaderListenerBase : public dds::DataReaderListener {
 public:
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    matches.set(s.current_count);
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override {
    lost.fetch_add(static_cast<std::uint64_t>(std::max(s.total_count_change, 0)));
  }
  void on_data_available(dds::DataReader* reader) override {
    std::lock_guard lock(callback_mutex_);
    if (closed_) return;
    drain(reader);
  }
  // Status mask for the reader: without data_available when a WaitSet thread drains instead.
  static dds::StatusMask mask(bool listener_drains) {
    dds::StatusMask m = dds::StatusMask::subscription_matched() << dds::StatusMask::sample_lost();
    return listener_drains ? m << dds::StatusMask::data_available() : m;
  }
  void close() {
    std::lock_guard lock(callback_mutex_);
    closed_ = true;
  }
  virtual void drain(dds::DataReader* reader) = 0;

  MatchCounter matches;
  std::atomic<std::uint64_t> lost{0};
  std::atomic<std::uint64_t> malformed{0};
  std::atomic<std::uint64_t> received{0};

 private:
  std::mutex callback_mutex_;
  bool closed_ = false;
};

}  // namespace

struct Participant::Impl : public dds::DomainParticipantListener {
  std::string name;
  TransportConfig config;
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::mutex mutex;
  std::map<std::string, dds::Topic*> topics;  // by topic name
  std::map<std::string, dds::TypeSupport> types;
  mutable std::mutex peers_mutex;
  std::map<rtps::GuidPrefix_t, std::string> peers;

  void on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard lock(peers_mutex);
    using S = rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == S::DISCOVERED_PARTICIPANT || info.status == S::CHANGED_QOS_PARTICIPANT) {
      peers[info.info.m_guid.guidPrefix] = info.info.m_participantName.to_string();
    } else {
      peers.erase(info.info.m_guid.guidPrefix);
    }
  }

  dds::Topic* topic_for(const std::string& topic_name, const std::string& type_name,
                        const std::function<dds::TopicDataType*()>& make_type) {
    std::lock_guard lock(mutex);
    if (auto it = topics.find(topic_name); it != topics.end()) {
      if (it->second->get_type_name() != type_name)
        throw std::invalid_argument("topic " + topic_name + " already used with type " +
                                    it->second->get_type_name() + ", not " + type_name);
      return it->second;
    }
    if (!types.count(type_name)) {
      dds::TypeSupport ts(make_type());
      if (ts.register_type(participant) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("cannot register type " + type_name);
      types.emplace(type_name, ts);
    }
    dds::Topic* t = participant->create_topic(topic_name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("cannot create topic " + topic_name);
    topics.emplace(topic_name, t);
    return t;
  }
};

namespace {

constexpr std::uint32_t kUdpSocketBufferBytes = 4u * 1024u * 1024u;

rtps::Locator_t udp_locator(const std::string& address) {
  rtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  loc.port = 0;  // 0: the well-known port of this participant id (or each id, for peers)
  if (!rtps::IPLocator::setIPv4(loc, address))
    throw std::invalid_argument("transport: '" + address + "' is not an IPv4 address");
  return loc;
}

dds::DomainParticipantQos participant_qos(const std::string& name, const TransportConfig& c) {
  if (!c.shared_memory && !c.udp) throw std::invalid_argument("transport: both shared_memory and udp are off");
  if (!c.udp && c.peers.size() > 0 && c.peers != std::vector<std::string>{"127.0.0.1"})
    throw std::invalid_argument("transport: peers need udp");
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  auto& t = q.transport();
  t.use_builtin_transports = false;
  if (c.shared_memory) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(c.shm_segment_bytes);
    shm->max_message_size(c.shm_segment_bytes);
    shm->port_queue_capacity(4096);
    t.user_transports.push_back(shm);
  }
  auto& b = q.wire_protocol().builtin;
  if (c.udp) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList = c.udp_interfaces;
    udp->maxInitialPeersRange = c.max_participants_per_host;
    // A copied 1.8 MB frame leaves as ~29 datagrams of 64 KB back to back; the default 208 KiB
    // socket buffers drop most of them (measured: best effort lost ~65 % of 1.8 MB frames at
    // 100 Hz, reliable repaired them in ~40 ms). 4 MiB holds two frames. The kernel silently caps
    // the request at net.core.rmem_max / wmem_max (Debian default 208 KiB), so hosts that move
    // large frames over UDP raise those; the memory is used only while datagrams queue.
    udp->sendBufferSize = kUdpSocketBufferBytes;
    udp->receiveBufferSize = kUdpSocketBufferBytes;
    t.user_transports.push_back(udp);
    // Explicit unicast metatraffic locators suppress the default multicast ones: discovery is
    // unicast to the initial peers only, so no multicast ever leaves this participant.
    for (const auto& a : c.udp_interfaces) b.metatrafficUnicastLocatorList.push_back(udp_locator(a));
    for (const auto& p : c.peers) b.initialPeersList.push_back(udp_locator(p));
  } else {
    // SHM-only: discovery over the SHM transport's well-known ports.
    rtps::Locator_t shm_loc;
    shm_loc.kind = LOCATOR_KIND_SHM;
    shm_loc.port = 0;
    b.metatrafficUnicastLocatorList.push_back(shm_loc);
    b.initialPeersList.push_back(shm_loc);
  }
  b.avoid_builtin_multicast = true;
  b.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(c.lease_duration_s);
  b.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(c.announcement_period_s);
  b.discovery_config.initial_announcements.count = 5;
  b.discovery_config.initial_announcements.period = eprosima::fastrtps::Duration_t(0.05);
  return q;
}

class RawPublisherImpl final : public RawPublisher {
 public:
  RawPublisherImpl(Participant::Impl& p, dds::Topic* topic, const EndpointOptions& o) : p_(p), topic_name_(topic->get_name()) {
    auto q = writer_qos(o);
    q.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    q.data_sharing().off();
    writer_ = p.publisher->create_datawriter(topic, q, &listener_);
    if (!writer_) throw std::runtime_error("cannot create writer on " + topic_name_);
  }
  ~RawPublisherImpl() override { p_.publisher->delete_datawriter(writer_); }

  PublishResult publish(std::span<const std::uint8_t> bytes) override {
    std::lock_guard lock(mutex_);
    envelope_.outgoing = bytes;
    const bool ok = writer_->write(&envelope_);
    envelope_.outgoing = {};
    return ok ? PublishResult::kOk : PublishResult::kWriteFailed;
  }
  std::size_t matched_subscribers() const override { return listener_.matches.get(); }
  bool wait_for_subscribers(std::size_t n, std::chrono::milliseconds timeout) const override {
    return listener_.matches.wait_for(n, timeout);
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    return writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<double>(timeout.count()) / 1000.0)) == ReturnCode_t::RETCODE_OK;
  }
  const std::string& topic() const override { return topic_name_; }

 private:
  Participant::Impl& p_;
  std::string topic_name_;
  WriterListener listener_;
  dds::DataWriter* writer_ = nullptr;
  std::mutex mutex_;
  Envelope envelope_;
};

class EnvelopeListener final : public ReaderListenerBase {
 public:
  EnvelopeListener(std::string topic, RawCallback cb) : topic_(std::move(topic)), callback_(std::move(cb)) {}
  void drain(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&envelope_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (envelope_.malformed) {
        const auto n = ++malformed;
        if (n == 1 || n % 100 == 0)
          spdlog::warn("{}: rejected malformed envelope (declares {} bytes; {} rejections so far)", topic_,
                       envelope_.declared, n);
        continue;
      }
      ++received;
      callback_(envelope_.incoming, meta_of(info, false));
    }
  }

 private:
  std::string topic_;
  RawCallback callback_;
  Envelope envelope_;
};

class RawSubscriberImpl final : public RawSubscriber {
 public:
  RawSubscriberImpl(Participant::Impl& p, dds::Topic* topic, const EndpointOptions& o, RawCallback cb)
      : p_(p), topic_name_(topic->get_name()), listener_(topic_name_, std::move(cb)) {
    auto q = reader_qos(o);
    q.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
    q.data_sharing().off();
    reader_ = p.subscriber->create_datareader(topic, q, &listener_);
    if (!reader_) throw std::runtime_error("cannot create reader on " + topic_name_);
  }
  ~RawSubscriberImpl() override {
    listener_.close();
    p_.subscriber->delete_datareader(reader_);
  }
  std::size_t matched_publishers() const override { return listener_.matches.get(); }
  bool wait_for_publishers(std::size_t n, std::chrono::milliseconds timeout) const override {
    return listener_.matches.wait_for(n, timeout);
  }
  const std::string& topic() const override { return topic_name_; }
  SubscriberStats stats() const override {
    SubscriberStats s;
    s.received = listener_.received.load();
    s.malformed = listener_.malformed.load();
    s.lost = listener_.lost.load();
    return s;
  }
  void count_rejected(bool is_malformed) override {
    if (is_malformed) ++listener_.malformed;
  }

 private:
  Participant::Impl& p_;
  std::string topic_name_;
  EnvelopeListener listener_;
  dds::DataReader* reader_ = nullptr;
};

void configure_frame_qos(const FrameOptions& o, dds::DataWriterQos& q) {
  if (o.delivery == FrameDelivery::kZeroCopy) {
    q.data_sharing().on("");
  } else {
    q.data_sharing().off();
  }
  q.endpoint().history_memory_policy = rtps::PREALLOCATED_MEMORY_MODE;
}

class RawFrameWriterImpl final : public RawFrameWriter {
 public:
  RawFrameWriterImpl(Participant::Impl& p, dds::Topic* topic, const FrameOptions& o) : p_(p) {
    auto q = writer_qos(o.endpoint);
    configure_frame_qos(o, q);
    writer_ = p.publisher->create_datawriter(topic, q, &listener_);
    if (!writer_) throw std::runtime_error("cannot create frame writer on " + topic->get_name());
  }
  ~RawFrameWriterImpl() override { p_.publisher->delete_datawriter(writer_); }

  void* loan() override {
    void* sample = nullptr;
    if (writer_->loan_sample(sample) != ReturnCode_t::RETCODE_OK) return nullptr;
    return sample;
  }
  PublishResult write_loaned(void* sample) override {
    if (!writer_->write(sample)) {
      writer_->discard_loan(sample);
      return PublishResult::kWriteFailed;
    }
    ++loans_written_;
    return PublishResult::kOk;
  }
  void discard_loan(void* sample) override { writer_->discard_loan(sample); }
  PublishResult write_copy(const void* sample) override {
    return writer_->write(const_cast<void*>(sample)) ? PublishResult::kOk : PublishResult::kWriteFailed;
  }
  std::size_t matched_subscribers() const override { return listener_.matches.get(); }
  bool wait_for_subscribers(std::size_t n, std::chrono::milliseconds timeout) const override {
    return listener_.matches.wait_for(n, timeout);
  }
  std::uint64_t loans_written() const override { return loans_written_.load(); }

 private:
  Participant::Impl& p_;
  WriterListener listener_;
  dds::DataWriter* writer_ = nullptr;
  std::atomic<std::uint64_t> loans_written_{0};
};

struct OpaqueFrame {};

class FrameListener final : public ReaderListenerBase {
 public:
  explicit FrameListener(RawFrameCallback cb) : callback_(std::move(cb)) {}
  void drain(dds::DataReader* reader) override {
    while (true) {
      dds::LoanableSequence<OpaqueFrame> data;
      dds::SampleInfoSeq infos;
      if (reader->take(data, infos, 1) != ReturnCode_t::RETCODE_OK) return;
      const bool loaned = !data.has_ownership();
      for (dds::LoanableCollection::size_type i = 0; i < infos.length(); ++i) {
        if (!infos[i].valid_data) continue;
        const void* sample = data.buffer()[i];
        callback_(sample, meta_of(infos[i], loaned));
        // With data-sharing the writer may have reused the slot while we read it.
        if (reader->is_sample_valid(sample, &infos[i])) {
          ++received;
        } else {
          ++lost;
        }
      }
      reader->return_loan(data, infos);
    }
  }

 private:
  RawFrameCallback callback_;
};

class RawFrameReaderImpl final : public RawFrameReader {
 public:
  RawFrameReaderImpl(Participant::Impl& p, dds::Topic* topic, const FrameOptions& o, RawFrameCallback cb)
      : p_(p), listener_(std::move(cb)) {
    auto q = reader_qos(o.endpoint);
    if (o.delivery == FrameDelivery::kZeroCopy) {
      q.data_sharing().on("");
    } else {
      q.data_sharing().off();
    }
    q.endpoint().history_memory_policy = rtps::PREALLOCATED_MEMORY_MODE;
    const bool use_waitset = o.dispatch == FrameDispatch::kWaitSet;
    reader_ = p.subscriber->create_datareader(topic, q, &listener_, ReaderListenerBase::mask(!use_waitset));
    if (!reader_) throw std::runtime_error("cannot create frame reader on " + topic->get_name());
    if (use_waitset) {
      reader_->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available());
      waitset_.attach_condition(reader_->get_statuscondition());
      waitset_.attach_condition(stop_);
      thread_ = std::thread([this] { wait_loop(); });
    }
  }
  ~RawFrameReaderImpl() override {
    if (thread_.joinable()) {
      stop_.set_trigger_value(true);
      thread_.join();
    }
    listener_.close();
    p_.subscriber->delete_datareader(reader_);
  }
  std::size_t matched_publishers() const override { return listener_.matches.get(); }
  bool wait_for_publishers(std::size_t n, std::chrono::milliseconds timeout) const override {
    return listener_.matches.wait_for(n, timeout);
  }
  SubscriberStats stats() const override {
    SubscriberStats s;
    s.received = listener_.received.load();
    s.lost = listener_.lost.load();
    return s;
  }

 private:
  void wait_loop() {
    dds::ConditionSeq active;
    while (!stop_.get_trigger_value()) {
      if (waitset_.wait(active, eprosima::fastrtps::Duration_t(1.0)) != ReturnCode_t::RETCODE_OK) continue;
      listener_.on_data_available(reader_);
    }
  }

  Participant::Impl& p_;
  FrameListener listener_;
  dds::DataReader* reader_ = nullptr;
  dds::WaitSet waitset_;
  dds::GuardCondition stop_;
  std::thread thread_;
};

}  // namespace

Participant::Participant(std::string name, TransportConfig config) : impl_(std::make_unique<Impl>()) {
  enforce_network_confinement();
  // Segments left by crashed processes are reclaimed before new ones are made.
  sweep_stale_shm_once();
  impl_->name = std::move(name);
  impl_->config = std::move(config);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  impl_->participant = factory->create_participant(impl_->config.domain_id,
                                                   participant_qos(impl_->name, impl_->config), impl_.get(),
                                                   dds::StatusMask::none());
  if (!impl_->participant)
    throw std::runtime_error("cannot create DDS participant '" + impl_->name + "' on domain " +
                             std::to_string(impl_->config.domain_id));
  // Only discovery callbacks at participant level; endpoint events go to endpoint listeners.
  impl_->participant->set_listener(impl_.get(), dds::StatusMask::none());
  impl_->publisher = impl_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!impl_->publisher || !impl_->subscriber) throw std::runtime_error("cannot create DDS publisher/subscriber");
}

Participant::~Participant() {
  if (!impl_->participant) return;
  impl_->participant->set_listener(nullptr);
  impl_->participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

const std::string& Participant::name() const { return impl_->name; }
const TransportConfig& Participant::config() const { return impl_->config; }

std::unique_ptr<RawPublisher> Participant::create_publisher(const std::string& topic, const std::string& type_name,
                                                            const EndpointOptions& options) {
  auto* t = impl_->topic_for(topic, type_name, [&] { return new EnvelopeType(type_name, options.max_message_bytes); });
  return std::make_unique<RawPublisherImpl>(*impl_, t, options);
}

std::unique_ptr<RawSubscriber> Participant::create_subscriber(const std::string& topic, const std::string& type_name,
                                                              const EndpointOptions& options, RawCallback callback) {
  auto* t = impl_->topic_for(topic, type_name, [&] { return new EnvelopeType(type_name, options.max_message_bytes); });
  return std::make_unique<RawSubscriberImpl>(*impl_, t, options, std::move(callback));
}

std::unique_ptr<RawFrameWriter> Participant::create_frame_writer(const std::string& topic, const PlainType& type,
                                                                 const FrameOptions& options) {
  auto* t = impl_->topic_for(topic, type.name, [&] { return new PlainFrameType(type); });
  return std::make_unique<RawFrameWriterImpl>(*impl_, t, options);
}

std::unique_ptr<RawFrameReader> Participant::create_frame_reader(const std::string& topic, const PlainType& type,
                                                                 const FrameOptions& options,
                                                                 RawFrameCallback callback) {
  auto* t = impl_->topic_for(topic, type.name, [&] { return new PlainFrameType(type); });
  return std::make_unique<RawFrameReaderImpl>(*impl_, t, options, std::move(callback));
}

std::vector<std::string> Participant::discovered_participants() const {
  std::lock_guard lock(impl_->peers_mutex);
  std::vector<std::string> out;
  for (const auto& [guid, n] : impl_->peers) out.push_back(n);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace felis::ipc
