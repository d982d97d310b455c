// The felis topic registry: the one table of topic names, message types, QoS classes, nominal
// rates and units that every service, the `felis` CLI, the recorder and the dashboard read.
//
//   const TopicSpec& imu = require_topic(topic::kImu);
//   const google::protobuf::Descriptor* d = message_descriptor(imu);   // felis.v1.Imu
//
// Schemas live in interfaces/proto/felis/v1/*.proto (package felis.v1). Every protobuf topic
// type starts with `Header header = 1;` (checked by tests/interfaces/registry).
#pragma once

#include <chrono>
#include <optional>
#include <span>
#include <string_view>

namespace google::protobuf {
class Descriptor;
class FileDescriptor;
}  // namespace google::protobuf

namespace felis::registry {

// QoS profile family of a topic. The IPC layer (felis_ipc) maps each class onto one Fast DDS
// profile and owns the history depths:
//   kSensorData  best-effort, volatile, keep-last: periodic streams where the newest sample
//                wins; a lost sample is never resent, so event-driven topics never use it
//   kCommand     reliable, volatile, keep-last, deadline = TopicSpec::deadline: every writer
//                must publish more often than the deadline; a miss is reported
//   kState       reliable, transient-local, keep-last: late joiners get the latest value
//   kSystem      reliable, volatile: events, logs, lifecycle, clock and health, none lost
enum class QosClass { kSensorData, kCommand, kState, kSystem };

// How samples are encoded on the wire.
enum class Encoding {
  kProtobuf,    // a felis.v1 protobuf message, serialized
  kPlainFrame,  // a fixed-layout plain struct sent zero-copy (loaned samples, data sharing)
};

// Declaration of one topic.
struct TopicSpec {
  std::string_view name;                // absolute topic name, e.g. "/sensors/imu"
  std::string_view type;                // "felis.v1.Imu", or the plain frame's C++ type name
  Encoding encoding;                    // how samples are encoded
  QosClass qos;                         // QoS profile family
  double nominal_rate_hz;               // Hz; 0 for event-driven topics
  std::chrono::milliseconds deadline;   // kCommand: max gap between messages; 0 otherwise
  std::string_view units;               // units and frames of the payload
  std::string_view description;         // who publishes it, what it carries
};

// Topic names, for code that refers to a topic (avoid spelling the string twice).
namespace topic {
inline constexpr std::string_view kClock = "/clock";
inline constexpr std::string_view kJointStates = "/sensors/joint_states";
inline constexpr std::string_view kImu = "/sensors/imu";
inline constexpr std::string_view kFootContacts = "/sensors/foot_contacts";
inline constexpr std::string_view kLrfLeftScan = "/sensors/lrf/left/scan";
inline constexpr std::string_view kLrfRightScan = "/sensors/lrf/right/scan";
inline constexpr std::string_view kLrfSweep = "/sensors/lrf/sweep";
inline constexpr std::string_view kTofCloud = "/sensors/tof/cloud";
inline constexpr std::string_view kTofCloudPreview = "/sensors/tof/cloud_preview";
inline constexpr std::string_view kJointCommands = "/actuators/joint_commands";
inline constexpr std::string_view kTopology = "/micro/attention/topology";
inline constexpr std::string_view kSurfaces = "/micro/attention/surfaces";
inline constexpr std::string_view kAffordances = "/micro/attention/affordances";
inline constexpr std::string_view kLocomotionState = "/micro/locomotion/state";
inline constexpr std::string_view kLegInjury = "/micro/locomotion/injury";
inline constexpr std::string_view kPose = "/meso/localization/pose";
inline constexpr std::string_view kOdometry = "/meso/localization/odometry";
inline constexpr std::string_view kTopologicalMap = "/meso/localization/map";
inline constexpr std::string_view kWalkingProvision = "/meso/behavior/walking_provision";
inline constexpr std::string_view kCognitiveMap = "/macro/cognitive_map";
inline constexpr std::string_view kPath = "/macro/planner/path";
inline constexpr std::string_view kGoal = "/macro/planner/goal";
inline constexpr std::string_view kHeartbeat = "/system/heartbeat";
inline constexpr std::string_view kLifecycleEvent = "/system/lifecycle/event";
inline constexpr std::string_view kLifecycleRequest = "/system/lifecycle/request";
inline constexpr std::string_view kLog = "/system/log";
inline constexpr std::string_view kEvents = "/system/events";
inline constexpr std::string_view kGroundTruth = "/sim/ground_truth";
inline constexpr std::string_view kScenarioResult = "/sim/scenario_result";
inline constexpr std::string_view kAnnotations = "/sim/annotations";
// The simulated devices: the contract between the simulation service and the HAL sim backends
// (SPEC §1: the HAL reaches the plant over topics). Nothing above the HAL uses these.
inline constexpr std::string_view kSimJointStates = "/sim/hw/joint_states";
inline constexpr std::string_view kSimJointCommands = "/sim/hw/joint_commands";
inline constexpr std::string_view kSimImu = "/sim/hw/imu";
inline constexpr std::string_view kSimFootContacts = "/sim/hw/foot_contacts";
inline constexpr std::string_view kSimLrfLeftScan = "/sim/hw/lrf/left/scan";
inline constexpr std::string_view kSimLrfRightScan = "/sim/hw/lrf/right/scan";
inline constexpr std::string_view kSimTofFrames = "/sim/hw/tof/frames";
}  // namespace topic

// All topics, sorted by name.
std::span<const TopicSpec> topics();

// The topic called `name`, or nullptr.
const TopicSpec* find_topic(std::string_view name);

// The topic called `name`; throws std::out_of_range("unknown topic '/x'; known: /a, /b, ...").
const TopicSpec& require_topic(std::string_view name);

// "sensor_data", "command", "state", "system".
std::string_view to_string(QosClass qos);
std::string_view to_string(Encoding encoding);  // "protobuf", "plain_frame"

// Inverse of to_string(QosClass); nullopt for anything else.
std::optional<QosClass> qos_class_from_string(std::string_view text);

// The protobuf descriptor of a topic's type from the generated pool; nullptr for plain frames
// and for types that are not felis schemas. Calling it (or schema_files()) guarantees that all
// felis.v1 schemas are linked in and registered in DescriptorPool::generated_pool(), which the
// CLI (topic echo), the recorder (MCAP schemas) and the tests rely on.
const google::protobuf::Descriptor* message_descriptor(const TopicSpec& spec);

// Every felis.v1 .proto file compiled into felis_msgs ("felis/v1/header.proto", ...).
std::span<const google::protobuf::FileDescriptor* const> schema_files();

}  // namespace felis::registry
