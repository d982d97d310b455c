#include "felis/registry/topic_registry.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include <google/protobuf/descriptor.h>

#include "felis/v1/actuation.pb.h"
#include "felis/v1/geometry.pb.h"
#include "felis/v1/header.pb.h"
#include "felis/v1/locomotion.pb.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/simulation.pb.h"
#include "felis/v1/system.pb.h"

namespace felis::registry {
namespace {

using std::chrono::milliseconds;

constexpr milliseconds kNoDeadline{0};

// The table, grouped by layer as SPEC §3-9 describes them; kTopics below is sorted by name.
constexpr std::array kTopicsByLayer = {
    TopicSpec{topic::kClock, "felis.v1.Clock", Encoding::kProtobuf, QosClass::kSystem, 200.0,
              kNoDeadline, "header.stamp_ns = simulation time ns; period_ns ns",
              "Simulation time from the simulation; nodes in sim-time mode use it as now; "
              "lockstep=true when the simulation waits for every participant"},
    TopicSpec{topic::kJointStates, "felis.v1.JointState", Encoding::kProtobuf,
              QosClass::kSensorData, 200.0, kNoDeadline,
              "position rad, velocity rad/s, effort N*m, current A, temperature degC, voltage V",
              "Measured joint states of all servos (hal/dynamixel)"},
    TopicSpec{topic::kImu, "felis.v1.Imu", Encoding::kProtobuf, QosClass::kSensorData, 400.0,
              kNoDeadline,
              "orientation quaternion, angular velocity rad/s, specific force m/s^2; imu_link",
              "Inertial measurements (hal/imu, NG-IMU)"},
    TopicSpec{topic::kFootContacts, "felis.v1.FootContacts", Encoding::kProtobuf,
              QosClass::kSensorData, 200.0, kNoDeadline,
              "normal force N; force vector N in base_link; touch bool",
              "Foot force sensors and touch switches (hal/foot)"},
    TopicSpec{topic::kLrfLeftScan, "felis.v1.LaserScan", Encoding::kProtobuf,
              QosClass::kSensorData, 10.0, kNoDeadline,
              "angles rad, ranges m, times s in lrf_left_link; tilt rad",
              "2D scans of the left URG-04LX with its tilt angle (hal/lrf)"},
    TopicSpec{topic::kLrfRightScan, "felis.v1.LaserScan", Encoding::kProtobuf,
              QosClass::kSensorData, 10.0, kNoDeadline,
              "angles rad, ranges m, times s in lrf_right_link; tilt rad",
              "2D scans of the right URG-04LX with its tilt angle (hal/lrf)"},
    TopicSpec{topic::kLrfSweep, "felis.v1.LaserSweep", Encoding::kProtobuf, QosClass::kState,
              0.5, kNoDeadline, "points m in base_link",
              "3D sweep assembled from both counter-rotating LRFs (rate depends on the sweep "
              "amplitude)"},
    TopicSpec{topic::kTofCloud, "felis::ipc::PointCloudFrame", Encoding::kPlainFrame,
              QosClass::kSensorData, 45.0, kNoDeadline, "points m in base_link",
              "Fused point cloud of the quad ToF head (4 x 224 x 171), zero-copy"},
    TopicSpec{topic::kTofCloudPreview, "felis.v1.PointCloud", Encoding::kProtobuf,
              QosClass::kSensorData, 5.0, kNoDeadline, "points m in base_link",
              "Decimated copy of /sensors/tof/cloud for recording and the dashboard"},
    TopicSpec{topic::kJointCommands, "felis.v1.JointCommand", Encoding::kProtobuf,
              QosClass::kCommand, 200.0, milliseconds{100},
              "position rad, velocity rad/s, effort N*m, current A; each joint's own frame",
              "Joint targets for the Dynamixel bus; several writers (locomotion: legs and claws, "
              "attention: neck, LRF: tilt servos), each at >= 20 Hz, merged by joint name in "
              "hal/dynamixel"},
    TopicSpec{topic::kTopology, "felis.v1.TopologyGraph", Encoding::kProtobuf,
              QosClass::kSensorData, 45.0, kNoDeadline,
              "node positions m and unit normals in base_link; strength dimensionless",
              "DD-GNG topological structure (nodes, edges, attention spheres); one per ToF "
              "frame"},
    TopicSpec{topic::kSurfaces, "felis.v1.Surfaces", Encoding::kProtobuf, QosClass::kSensorData,
              45.0, kNoDeadline, "centroid/extent m, normals unit, area m^2, slope rad; base_link",
              "Labelled surfaces from region growing over the triangulated topology "
              "(Eq. 3.1-3.4); one per topology frame"},
    TopicSpec{topic::kAffordances, "felis.v1.Affordances", Encoding::kProtobuf,
              QosClass::kSensorData, 45.0, kNoDeadline,
              "positions and sizes m in base_link; first_seen_ns ns",
              "Affordances: attention C_a/R_a/alpha fed back to DD-GNG, obstacles in the path, "
              "grasp and rung candidates; one per topology frame"},
    TopicSpec{topic::kLocomotionState, "felis.v1.LocomotionState", Encoding::kProtobuf,
              QosClass::kSensorData, 200.0, kNoDeadline,
              "neuron states dimensionless; muscle length m, force N; ground force N",
              "CPG state per control tick: RG neurons, PF activations, firing p_i, leg phase, "
              "muscle stimulation and activation (monitoring and recording)"},
    TopicSpec{topic::kLegInjury, "felis.v1.LegInjury", Encoding::kProtobuf, QosClass::kState,
              0.0, kNoDeadline, "nociceptor N_i dimensionless 0..1 per leg",
              "Nociceptor signals per leg (Eq. 3.17, Th. 3.2.3.2), published on change"},
    TopicSpec{topic::kPose, "felis.v1.PoseWithCovariance", Encoding::kProtobuf,
              QosClass::kState, 10.0, kNoDeadline, "map -> base_link, m and quaternion; 6x6 "
              "covariance m^2/rad^2",
              "Pose estimate from topology-based localization (Th. 5.1)"},
    TopicSpec{topic::kOdometry, "felis.v1.Odometry", Encoding::kProtobuf, QosClass::kSensorData,
              50.0, kNoDeadline, "odom -> base_link pose m/quaternion; twist m/s, rad/s in base_link",
              "Odometry of base_link from leg kinematics and the IMU (meso localization), continuous "
              "but drifting; /meso/localization/pose corrects it"},
    TopicSpec{topic::kTopologicalMap, "felis.v1.TopologicalMap", Encoding::kProtobuf,
              QosClass::kState, 0.0, kNoDeadline,
              "node positions m and unit normals in map; confidence 0..1",
              "Topological map from meso localization (Th. 5.1): nodes in map frame, incremental "
              "updates; read by the macro planner. No publisher in the stack yet (the localization "
              "service is a later issue): felis_planner reads a map file instead"},
    TopicSpec{topic::kWalkingProvision, "felis.v1.WalkingProvision", Encoding::kProtobuf,
              QosClass::kCommand, 20.0, milliseconds{250},
              "sagittal/coronal m/s and turning rad/s in base_link; S_STIM dimensionless",
              "Walking provision (Th. 5.2) from meso behaviour coordination to locomotion; "
              "locomotion stops the rhythm when it expires"},
    TopicSpec{topic::kCognitiveMap, "felis.v1.CognitiveMap", Encoding::kProtobuf,
              QosClass::kState, 1.0, kNoDeadline,
              "positions m in map; edge cost dimensionless, success 0..1, slope rad, step m",
              "Cognitive map (Th. 4.1): mesh over localized map nodes with per-edge traversal "
              "cost and success estimate for this embodiment"},
    TopicSpec{topic::kPath, "felis.v1.Path", Encoding::kProtobuf, QosClass::kState, 0.0,
              kNoDeadline, "poses m/quaternion in map; cost in the planner's objective",
              "Planned path from the macro planner (neural FT/SP-BT or a peer), published on "
              "each (re)plan"},
    TopicSpec{topic::kGoal, "felis.v1.Goal", Encoding::kProtobuf, QosClass::kState, 0.0,
              kNoDeadline, "target pose m/quaternion in map; tolerances m, rad",
              "Navigation goal for the macro planner (from the scenario or an operator)"},
    TopicSpec{topic::kHeartbeat, "felis.v1.Heartbeat", Encoding::kProtobuf, QosClass::kSystem,
              1.0, kNoDeadline, "durations ns, cpu percent of one core, memory bytes",
              "Health of every node: lifecycle state, loop timing, message counters"},
    TopicSpec{topic::kLifecycleEvent, "felis.v1.LifecycleEvent", Encoding::kProtobuf,
              QosClass::kSystem, 0.0, kNoDeadline, "states and transitions (enums)",
              "Lifecycle transitions that happened or were refused, from every node"},
    TopicSpec{topic::kLifecycleRequest, "felis.v1.LifecycleRequest", Encoding::kProtobuf,
              QosClass::kSystem, 0.0, kNoDeadline, "transition (enum)",
              "Lifecycle transition requests to a named node (from the launcher or CLI)"},
    TopicSpec{topic::kLog, "felis.v1.LogRecord", Encoding::kProtobuf, QosClass::kSystem, 0.0,
              kNoDeadline, "level (enum), free-form key/values",
              "Structured log records from every node"},
    TopicSpec{topic::kEvents, "felis.v1.SystemEvent", Encoding::kProtobuf, QosClass::kSystem,
              0.0, kNoDeadline, "free-form key/values",
              "System events from the launcher and the simulation (process exit, restart, "
              "injected scenario events)"},
    TopicSpec{topic::kGroundTruth, "felis.v1.GroundTruth", Encoding::kProtobuf,
              QosClass::kSensorData, 200.0, kNoDeadline,
              "map -> base_link pose m/quaternion; twist m/s, rad/s in base_link; feet and "
              "obstacles m, N in map",
              "Simulation ground truth (base, feet and contacts, obstacles, leg weakness, fall), "
              "for scoring, tests and the dashboard; never an input of a controller"},
    TopicSpec{topic::kAnnotations, "felis.v1.Annotation", Encoding::kProtobuf, QosClass::kSystem,
              0.0, kNoDeadline, "stamps ns; fields in their stated units",
              "Labels that controllers and analysers attach to stretches of time (e.g. gait "
              "labels); listed by `felis sim run --json`"},
    TopicSpec{topic::kSimJointStates, "felis.v1.JointState", Encoding::kProtobuf,
              QosClass::kCommand, 200.0, milliseconds{100},
              "position rad, velocity rad/s, effort N*m, current A, temperature degC",
              "Simulated servo states, one message per control period, published before /clock "
              "(simulation -> hal/dynamixel sim backend)"},
    TopicSpec{topic::kSimJointCommands, "felis.v1.JointCommand", Encoding::kProtobuf,
              QosClass::kCommand, 200.0, milliseconds{100},
              "position rad, velocity rad/s, current A; header.stamp_ns = the period it answers",
              "Servo goals for the simulated bus (hal/dynamixel sim backend -> simulation); in "
              "lock-step the simulation advances once the goals stamped with the current period "
              "have arrived"},
    TopicSpec{topic::kSimImu, "felis.v1.Imu", Encoding::kProtobuf, QosClass::kCommand, 400.0,
              milliseconds{100}, "as /sensors/imu, in imu_link",
              "Simulated NG-IMU samples (simulation -> hal/imu sim backend)"},
    TopicSpec{topic::kSimFootContacts, "felis.v1.FootContacts", Encoding::kProtobuf,
              QosClass::kCommand, 200.0, milliseconds{100}, "normal force N; touch bool",
              "Simulated foot board readings (simulation -> hal/foot sim backend)"},
    TopicSpec{topic::kSimLrfLeftScan, "felis.v1.LaserScan", Encoding::kProtobuf,
              QosClass::kCommand, 10.0, milliseconds{250}, "as /sensors/lrf/left/scan",
              "Simulated left URG-04LX scans (simulation -> hal/lrf sim backend)"},
    TopicSpec{topic::kSimLrfRightScan, "felis.v1.LaserScan", Encoding::kProtobuf,
              QosClass::kCommand, 10.0, milliseconds{250}, "as /sensors/lrf/right/scan",
              "Simulated right URG-04LX scans (simulation -> hal/lrf sim backend)"},
    TopicSpec{topic::kSimTofFrames, "felis::ipc::PointCloudFrame", Encoding::kPlainFrame,
              QosClass::kSensorData, 15.0, kNoDeadline,
              "points m, each sensor's rows in its own optical frame (tof_<s>_optical)",
              "Simulated quad ToF head, unfused: sensor s fills rows [s*171, (s+1)*171) in its "
              "own frame; hal/tof applies the extrinsics and publishes /sensors/tof/cloud"},
    TopicSpec{topic::kScenarioResult, "felis.v1.ScenarioResult", Encoding::kProtobuf,
              QosClass::kState, 0.0, kNoDeadline, "criterion values in their stated units",
              "Outcome of a scenario run with its success criteria, published once at the end"},
};

constexpr auto sorted_by_name(std::array<TopicSpec, kTopicsByLayer.size()> table) {
  std::sort(table.begin(), table.end(),
            [](const TopicSpec& a, const TopicSpec& b) { return a.name < b.name; });
  return table;
}

constexpr auto kTopics = sorted_by_name(kTopicsByLayer);

constexpr bool sorted_and_unique() {
  for (std::size_t i = 1; i < kTopics.size(); ++i) {
    if (!(kTopics[i - 1].name < kTopics[i].name)) return false;
  }
  return true;
}
static_assert(sorted_and_unique(), "topic names must be unique");

std::string known_topic_list() {
  std::string out;
  for (const TopicSpec& spec : kTopics) {
    if (!out.empty()) out += ", ";
    out += spec.name;
  }
  return out;
}

}  // namespace

std::span<const TopicSpec> topics() { return kTopics; }

const TopicSpec* find_topic(std::string_view name) {
  const auto it = std::lower_bound(
      kTopics.begin(), kTopics.end(), name,
      [](const TopicSpec& spec, std::string_view key) { return spec.name < key; });
  if (it == kTopics.end() || it->name != name) return nullptr;
  return &*it;
}

const TopicSpec& require_topic(std::string_view name) {
  if (const TopicSpec* spec = find_topic(name)) return *spec;
  throw std::out_of_range("unknown topic '" + std::string(name) + "'; known: " +
                          known_topic_list());
}

std::string_view to_string(QosClass qos) {
  switch (qos) {
    case QosClass::kSensorData: return "sensor_data";
    case QosClass::kCommand: return "command";
    case QosClass::kState: return "state";
    case QosClass::kSystem: return "system";
  }
  return "unknown";
}

std::string_view to_string(Encoding encoding) {
  switch (encoding) {
    case Encoding::kProtobuf: return "protobuf";
    case Encoding::kPlainFrame: return "plain_frame";
  }
  return "unknown";
}

std::optional<QosClass> qos_class_from_string(std::string_view text) {
  for (QosClass qos : {QosClass::kSensorData, QosClass::kCommand, QosClass::kState,
                       QosClass::kSystem}) {
    if (text == to_string(qos)) return qos;
  }
  return std::nullopt;
}

std::span<const google::protobuf::FileDescriptor* const> schema_files() {
  // Referencing one message of each generated file links that file's object into the binary
  // and registers it in the generated pool. A new .proto file must be added here (a test
  // compares this list with the files in interfaces/proto/felis/v1).
  static const std::array<const google::protobuf::FileDescriptor*, 9> files = {
      felis::v1::Header::descriptor()->file(),
      felis::v1::Vector3::descriptor()->file(),
      felis::v1::JointState::descriptor()->file(),
      felis::v1::JointCommand::descriptor()->file(),
      felis::v1::TopologyGraph::descriptor()->file(),
      felis::v1::LocomotionState::descriptor()->file(),
      felis::v1::Path::descriptor()->file(),
      felis::v1::Heartbeat::descriptor()->file(),
      felis::v1::GroundTruth::descriptor()->file(),
  };
  return files;
}

const google::protobuf::Descriptor* message_descriptor(const TopicSpec& spec) {
  if (spec.encoding != Encoding::kProtobuf) return nullptr;
  (void)schema_files();
  return google::protobuf::DescriptorPool::generated_pool()->FindMessageTypeByName(
      std::string(spec.type));
}

}  // namespace felis::registry
