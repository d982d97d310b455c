// Serialization contract of the felis.v1 schemas: a fully populated message survives
// SerializeToString -> ParseFromString unchanged, and a truncated payload never parses into the
// original message.
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/util/message_differencer.h>

#include "felis/registry/topic_registry.h"
#include "felis/v1/locomotion.pb.h"
#include "felis/v1/navigation.pb.h"
#include "felis/v1/perception.pb.h"
#include "felis/v1/sensors.pb.h"
#include "felis/v1/system.pb.h"

namespace felis::v1 {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::util::MessageDifferencer;

// Schema paths of every field reachable from `d` ("poses.position.x"), to a bounded depth.
void collect_paths(const Descriptor* d, const std::string& prefix, int depth,
                   std::set<std::string>& out) {
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const std::string path = prefix + f->name();
    out.insert(path);
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && depth < 4) {
      collect_paths(f->message_type(), path + ".", depth + 1, out);
    }
  }
}

// Schema paths that hold a non-default value somewhere in `m` (any element of a repeated field).
void collect_set(const Message& m, const std::string& prefix, std::set<std::string>& out) {
  const Descriptor* d = m.GetDescriptor();
  const Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const std::string path = prefix + f->name();
    const bool message = f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE;
    if (f->is_repeated()) {
      const int n = r->FieldSize(m, f);
      if (n > 0) out.insert(path);
      for (int k = 0; message && k < n; ++k) {
        collect_set(r->GetRepeatedMessage(m, f, k), path + ".", out);
      }
    } else if (r->HasField(m, f)) {
      out.insert(path);
      if (message) collect_set(r->GetMessage(m, f), path + ".", out);
    }
  }
}

// Fields of the schema that `m` never sets to a non-default value (minus `allowed`). A message
// a test fills "completely" has none, so a field added to a schema later makes the round-trip
// tests fail until they cover it.
std::vector<std::string> unset_fields(const Message& m, const std::set<std::string>& allowed) {
  std::set<std::string> all;
  std::set<std::string> set;
  collect_paths(m.GetDescriptor(), "", 0, all);
  collect_set(m, "", set);
  std::vector<std::string> missing;
  for (const std::string& path : all) {
    if (set.count(path) == 0 && allowed.count(path) == 0) missing.push_back(path);
  }
  return missing;
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& item : items) s += (s.empty() ? "" : ", ") + item;
  return s;
}

// Round trip through the wire format; returns the parsed copy.
template <class Msg>
Msg round_trip(const Msg& original) {
  std::string wire;
  EXPECT_TRUE(original.SerializeToString(&wire));
  Msg parsed;
  EXPECT_TRUE(parsed.ParseFromString(wire)) << original.GetTypeName();
  return parsed;
}

// header.frame_id stays empty in messages whose values are in per-joint frames or frameless.
template <class Msg>
void expect_complete_round_trip(const Msg& original, const std::set<std::string>& allowed = {}) {
  const std::vector<std::string> unset = unset_fields(original, allowed);
  EXPECT_TRUE(unset.empty()) << original.GetTypeName()
                             << ": the test leaves these fields unset: " << join(unset);
  const Msg parsed = round_trip(original);
  std::string diff;
  MessageDifferencer differencer;
  differencer.ReportDifferencesToString(&diff);
  EXPECT_TRUE(differencer.Compare(original, parsed)) << diff;
  EXPECT_TRUE(MessageDifferencer::Equals(original, parsed));
}

void fill_header(Header* h, const std::string& frame, std::uint64_t seq) {
  h->set_stamp_ns(1'700'000'000'123'456'789);
  h->set_frame_id(frame);
  h->set_seq(seq);
}

void set_vec(Vector3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

void set_quat(Quaternion* q, double x, double y, double z, double w) {
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  q->set_x(x / n);
  q->set_y(y / n);
  q->set_z(z / n);
  q->set_w(w / n);
}

void fill_covariance(google::protobuf::RepeatedField<double>* cov, int n) {
  for (int i = 0; i < n * n; ++i) cov->Add(i % (n + 1) == 0 ? 0.01 * (i + 1) : 1e-4 * i);
}

JointState make_joint_state() {
  JointState js;
  fill_header(js.mutable_header(), "", 42);
  const char* legs[] = {"lf", "rf", "lh", "rh"};
  const char* joints[] = {"hip_y", "hip_x", "hip_z", "knee"};
  int k = 0;
  for (const char* leg : legs) {
    for (const char* joint : joints) {
      JointState::Joint* j = js.add_joints();
      j->set_name(std::string(leg) + "_" + joint);
      j->set_position(-0.7 + 0.1 * k);
      j->set_velocity(0.25 * (k + 1));
      j->set_effort(-1.5 + 0.2 * k);
      j->set_current(0.05 * (k + 1));
      j->set_temperature(31.5 + k);
      j->set_voltage(12.1);
      j->set_error_bits(JOINT_ERROR_BIT_OVERHEATING | JOINT_ERROR_BIT_BAD_PACKET);
      j->set_torque_enabled(true);
      ++k;
    }
  }
  return js;
}

Heartbeat make_heartbeat() {
  Heartbeat hb;
  fill_header(hb.mutable_header(), "", 7);
  hb.set_node("micro_locomotion");
  hb.set_pid(4242);
  hb.set_host("nuc-felis");
  hb.set_state(LIFECYCLE_STATE_ACTIVE);
  hb.set_uptime_ns(12'000'000'000);
  hb.set_period_ns(1'000'000'000);
  hb.set_health(HEALTH_LEVEL_WARN);
  hb.set_health_message("2 deadline misses on /actuators/joint_commands");
  hb.set_cpu_percent(17.25);
  hb.set_rss_bytes(48ull << 20);
  LoopStats* loop = hb.add_loops();
  loop->set_name("control");
  loop->set_period_ns(5'000'000);
  loop->set_mean_period_ns(5'000'120);
  loop->set_jitter_p99_ns(41'000);
  loop->set_jitter_max_ns(130'000);
  loop->set_exec_mean_ns(310'000);
  loop->set_exec_max_ns(900'000);
  loop->set_overruns(1);
  loop->set_iterations(2400);
  for (const char* name : {"/sensors/joint_states", "/actuators/joint_commands"}) {
    TopicStats* t = hb.add_topics();
    t->set_topic(name);
    t->set_published(2400);
    t->set_received(2399);
    t->set_rejected(3);
    t->set_deadline_missed(2);
    t->set_rate_hz(199.8);
    t->set_latency_mean_ns(85'000);
    t->set_latency_max_ns(410'000);
  }
  return hb;
}

TEST(SchemaRoundTrip, JointStateWithSixteenJointsSurvivesSerialization) {
  const JointState js = make_joint_state();
  ASSERT_EQ(js.joints_size(), 16);
  expect_complete_round_trip(js, {"header.frame_id"});
}

TEST(SchemaRoundTrip, ImuSurvivesSerialization) {
  Imu imu;
  fill_header(imu.mutable_header(), "imu_link", 9);
  set_quat(imu.mutable_orientation(), 0.01, -0.02, 0.3, 0.95);
  fill_covariance(imu.mutable_orientation_covariance(), 3);
  set_vec(imu.mutable_angular_velocity(), 0.01, -0.2, 1.5);
  fill_covariance(imu.mutable_angular_velocity_covariance(), 3);
  set_vec(imu.mutable_linear_acceleration(), 0.3, -0.1, 9.81);
  fill_covariance(imu.mutable_linear_acceleration_covariance(), 3);
  ASSERT_EQ(imu.orientation_covariance_size(), 9);
  expect_complete_round_trip(imu);
}

TEST(SchemaRoundTrip, TopologyGraphWithNodesAndEdgesSurvivesSerialization) {
  TopologyGraph g;
  fill_header(g.mutable_header(), "base_link", 3);
  for (int i = 0; i < 20; ++i) {
    TopologyGraph::Node* n = g.add_nodes();
    n->set_id(100 + i);
    set_vec(n->mutable_position(), 0.5 + 0.01 * i, -0.2 + 0.02 * i, -0.28);
    const double tilt = 0.02 * i;  // rad; the ground tilts a little under each node
    set_vec(n->mutable_normal(), std::sin(tilt) * 0.6, std::sin(tilt) * 0.8, std::cos(tilt));
    n->set_strength(i % 3 == 0 ? 1.0 : 0.125);
    n->set_label(i % 2 == 0 ? SURFACE_LABEL_SAFE_GROUND : SURFACE_LABEL_OBSTACLE);
    n->set_error(1e-4 * (i + 1));
    n->set_utility(2e-4 * (i + 1));
  }
  for (int i = 0; i + 1 < 20; ++i) {
    TopologyGraph::Edge* e = g.add_edges();
    e->set_a(i);
    e->set_b(i + 1);
    e->set_age(i % 7 + 1);
  }
  AttentionSphere* a = g.add_attention();
  set_vec(a->mutable_center(), 0.6, 0.05, -0.25);
  a->set_radius(0.15);
  a->set_density(0.0125);
  g.set_iterations(300);
  g.set_compute_ns(2'900'000);
  expect_complete_round_trip(g);
}

TEST(SchemaRoundTrip, LocomotionStateWithFourLegsSurvivesSerialization) {
  LocomotionState s;
  fill_header(s.mutable_header(), "", 11);
  const char* legs[] = {"lf", "rf", "lh", "rh"};
  const std::vector<std::string> forelimb = {"SF", "SE", "EE", "EF", "WE", "WF"};
  const std::vector<std::string> hindlimb = {"IP", "BFA", "BFP", "VA"};
  for (int i = 0; i < 4; ++i) {
    LocomotionState::Leg* leg = s.add_legs();
    leg->set_name(legs[i]);
    leg->set_rg_state(0.4 - 0.1 * i);
    leg->set_rg_adaptation(0.2 + 0.05 * i);
    leg->set_rg_output(0.3 + 0.01 * i);
    leg->set_sensory_feedback(-0.5 + 0.1 * i);
    leg->set_refractory(-0.75);
    leg->set_firing(true);
    for (int k = 0; k < 4; ++k) leg->add_pf_activation(0.1 * (k + 1) + 0.01 * i);
    leg->set_phase(i % 2 == 0 ? LEG_PHASE_STANCE : LEG_PHASE_SWING);
    leg->set_ground_force(14.5 + i);
    leg->set_nociceptor(i == 2 ? 1.0 : 0.05);
    leg->set_ct_active(true);
    leg->set_rt_active(true);
    for (const std::string& name : i < 2 ? forelimb : hindlimb) {
      LocomotionState::Muscle* m = leg->add_muscles();
      m->set_name(name);
      m->set_stimulation(0.35);
      m->set_activation(0.3);
      m->set_length(0.042);
      m->set_force(55.0);
    }
  }
  s.set_speed_stimulus(1.25);
  s.set_tick(123456);
  expect_complete_round_trip(s, {"header.frame_id"});
}

TEST(SchemaRoundTrip, HeartbeatSurvivesSerialization) {
  expect_complete_round_trip(make_heartbeat(), {"header.frame_id"});
}

TEST(SchemaRoundTrip, PathSurvivesSerialization) {
  Path p;
  fill_header(p.mutable_header(), "map", 5);
  for (int i = 0; i < 13; ++i) {
    Pose* pose = p.add_poses();
    set_vec(pose->mutable_position(), 0.25 * i, 0.1 * i, 0.01 * i);
    // Heading changes along the path; roll and pitch follow the rough terrain.
    set_quat(pose->mutable_orientation(), 0.01 * std::sin(i), 0.02 * std::cos(i),
             std::sin(0.05 * i), std::cos(0.05 * i));
    p.add_vertex_ids(1000 + i);
  }
  p.set_cost(17.5);
  p.set_planner("neural");
  p.set_neurons_on_path(13);
  p.set_planning_time_ns(4'500'000);
  p.set_goal_seq(2);
  p.set_replanned(true);
  p.set_status(PLANNER_STATUS_EXACT_SOLUTION);
  expect_complete_round_trip(p);
}

// Deterministic non-default values for every field, through reflection.
void fill_every_field(Message& m, int depth, int& counter) {
  const Descriptor* d = m.GetDescriptor();
  const Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const int count = f->is_repeated() ? 3 : 1;
    for (int k = 0; k < count; ++k) {
      const int v = ++counter;
      const bool rep = f->is_repeated();
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_INT32:
          rep ? r->AddInt32(&m, f, -v) : r->SetInt32(&m, f, -v);
          break;
        case FieldDescriptor::CPPTYPE_INT64:
          rep ? r->AddInt64(&m, f, -1'000'000'000'000LL * v) : r->SetInt64(&m, f, -1'000'000'000'000LL * v);
          break;
        case FieldDescriptor::CPPTYPE_UINT32:
          rep ? r->AddUInt32(&m, f, 7u * v) : r->SetUInt32(&m, f, 7u * v);
          break;
        case FieldDescriptor::CPPTYPE_UINT64:
          rep ? r->AddUInt64(&m, f, 1ull << (v % 60)) : r->SetUInt64(&m, f, 1ull << (v % 60));
          break;
        case FieldDescriptor::CPPTYPE_DOUBLE:
          rep ? r->AddDouble(&m, f, 0.1 * v - 3.05) : r->SetDouble(&m, f, 0.1 * v - 3.05);
          break;
        case FieldDescriptor::CPPTYPE_FLOAT:
          rep ? r->AddFloat(&m, f, 0.5f * static_cast<float>(v))
              : r->SetFloat(&m, f, 0.5f * static_cast<float>(v));
          break;
        case FieldDescriptor::CPPTYPE_BOOL:
          rep ? r->AddBool(&m, f, true) : r->SetBool(&m, f, true);
          break;
        case FieldDescriptor::CPPTYPE_ENUM: {
          const auto* e = f->enum_type();
          const auto* value = e->value(e->value_count() - 1);
          rep ? r->AddEnum(&m, f, value) : r->SetEnum(&m, f, value);
          break;
        }
        case FieldDescriptor::CPPTYPE_STRING: {
          const std::string s = f->name() + "_" + std::to_string(v);
          rep ? r->AddString(&m, f, s) : r->SetString(&m, f, s);
          break;
        }
        case FieldDescriptor::CPPTYPE_MESSAGE:
          if (depth < 4) {
            Message* sub = rep ? r->AddMessage(&m, f) : r->MutableMessage(&m, f);
            fill_every_field(*sub, depth + 1, counter);
          }
          break;
      }
    }
  }
}

TEST(SchemaRoundTrip, EveryTopicTypeFilledThroughReflectionSurvivesSerialization) {
  int checked = 0;
  for (const registry::TopicSpec& spec : registry::topics()) {
    const Descriptor* d = registry::message_descriptor(spec);
    if (d == nullptr) continue;
    const Message* prototype =
        google::protobuf::MessageFactory::generated_factory()->GetPrototype(d);
    ASSERT_NE(prototype, nullptr) << spec.type;
    std::unique_ptr<Message> original(prototype->New());
    int counter = 0;
    fill_every_field(*original, 0, counter);
    const std::vector<std::string> unset = unset_fields(*original, {});
    EXPECT_TRUE(unset.empty()) << spec.type << ": " << join(unset);

    std::string wire;
    ASSERT_TRUE(original->SerializeToString(&wire)) << spec.type;
    std::unique_ptr<Message> parsed(prototype->New());
    ASSERT_TRUE(parsed->ParseFromString(wire)) << spec.type;
    EXPECT_TRUE(MessageDifferencer::Equals(*original, *parsed)) << spec.type;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

// Every strict prefix of a payload must fail to parse or parse into a different message
// (proto3 writes no default values, so every byte carries information).
template <class Msg>
void expect_every_truncation_detected(const Msg& original) {
  std::string wire;
  ASSERT_TRUE(original.SerializeToString(&wire));
  ASSERT_GT(wire.size(), 16u);
  int parsed_but_different = 0;
  int failed = 0;
  for (std::size_t len = 0; len < wire.size(); ++len) {
    Msg parsed;
    if (!parsed.ParseFromString(wire.substr(0, len))) {
      ++failed;
      continue;
    }
    EXPECT_FALSE(MessageDifferencer::Equals(original, parsed))
        << original.GetTypeName() << " truncated to " << len << " of " << wire.size()
        << " bytes parsed into the original message";
    ++parsed_but_different;
  }
  EXPECT_GT(failed, 0) << "truncating inside a field must fail to parse";
  EXPECT_EQ(failed + parsed_but_different, static_cast<int>(wire.size()));
}

TEST(SchemaRoundTrip, TruncatedHeartbeatFailsToParseOrDiffers) {
  expect_every_truncation_detected(make_heartbeat());
}

TEST(SchemaRoundTrip, TruncatedJointStateFailsToParseOrDiffers) {
  expect_every_truncation_detected(make_joint_state());
}

TEST(SchemaRoundTrip, PayloadCutInsideAPackedArrayFailsToParse) {
  // A scan's ranges are one length-delimited packed field: cutting inside it must fail.
  LaserScan scan;
  fill_header(scan.mutable_header(), "lrf_left_link", 1);
  for (int i = 0; i < 682; ++i) scan.add_ranges(0.5f + 0.001f * static_cast<float>(i));
  std::string wire;
  ASSERT_TRUE(scan.SerializeToString(&wire));
  LaserScan parsed;
  EXPECT_FALSE(parsed.ParseFromString(wire.substr(0, wire.size() - 5)));
}

}  // namespace
}  // namespace felis::v1
