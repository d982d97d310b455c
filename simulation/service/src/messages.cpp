#include "felis/sim/messages.h"

#include <cmath>
#include <stdexcept>

#include <google/protobuf/util/json_util.h>

namespace felis::sim {
namespace {

void set(v1::Vector3& out, const Eigen::Vector3d& v) {
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
}

void set(v1::Quaternion& out, const Eigen::Quaterniond& q) {
  out.set_x(q.x());
  out.set_y(q.y());
  out.set_z(q.z());
  out.set_w(q.w());
}

void header(v1::Header& h, double t, const char* frame) {
  h.set_stamp_ns(to_ns(t));
  h.set_frame_id(frame);
}

void add_field(google::protobuf::RepeatedPtrField<v1::KeyValue>& fields, std::string key, std::string value) {
  auto* kv = fields.Add();
  kv->set_key(std::move(key));
  kv->set_value(std::move(value));
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::int64_t to_ns(double t) { return std::llround(t * 1e9); }

void fill_joint_states(const Runner& run, v1::JointState& out) {
  const PeriodMeasurements& m = run.measurements();
  const auto& joints = run.robot().joints();
  header(*out.mutable_header(), m.t, "");
  if (out.joints_size() != static_cast<int>(joints.size())) {
    out.clear_joints();
    for (const auto& j : joints) out.add_joints()->set_name(j.name);
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    v1::JointState::Joint& j = *out.mutable_joints(static_cast<int>(i));
    const EncoderReading& e = m.joints[i];
    j.set_position(e.position);
    j.set_velocity(e.velocity);
    j.set_effort(e.effort);
    j.set_current(e.current);
    j.set_temperature(35.0);
    j.set_voltage(12.0);
    j.set_torque_enabled(e.torque_enabled);
    j.set_error_bits(m.encoders_valid ? 0 : v1::JOINT_ERROR_BIT_NO_RESPONSE);
  }
}

void fill_imu(const Runner& run, const ImuReading& reading, v1::Imu& out) {
  header(*out.mutable_header(), reading.t, "imu_link");
  set(*out.mutable_orientation(), reading.sample.orientation);
  set(*out.mutable_angular_velocity(), reading.sample.angular_velocity);
  set(*out.mutable_linear_acceleration(), reading.sample.linear_acceleration);
  if (out.orientation_covariance_size() == 0) {
    // Diagonal covariances of the noise model; row-major 3 x 3.
    const ImuVariances v = imu_variances(run.params().imu, 1.0 / run.params().imu_rate);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        out.add_orientation_covariance(r == c ? v.orientation[r] : 0.0);
        out.add_angular_velocity_covariance(r == c ? v.angular_velocity : 0.0);
        out.add_linear_acceleration_covariance(r == c ? v.linear_acceleration : 0.0);
      }
    }
  }
}

void fill_foot_contacts(const Runner& run, v1::FootContacts& out) {
  const PeriodMeasurements& m = run.measurements();
  const auto& legs = run.robot().legs();
  header(*out.mutable_header(), m.t, "base_link");
  if (out.feet_size() != static_cast<int>(legs.size())) {
    out.clear_feet();
    for (const auto& l : legs) out.add_feet()->set_name(l.name + "_foot");
  }
  for (std::size_t i = 0; i < legs.size(); ++i) {
    auto& f = *out.mutable_feet(static_cast<int>(i));
    f.set_normal_force(m.feet[i].normal_force);
    f.set_touch(m.feet[i].touch);
  }
}

void fill_lrf_scan(const Runner& run, int side, const LrfReading& reading, v1::LaserScan& out) {
  const LrfParams& p = run.params().lrf_params;
  const auto& sensor = run.robot().lrf_sensors().at(side);
  header(*out.mutable_header(), reading.t, side == 0 ? "lrf_left_link" : "lrf_right_link");
  const double half = 0.5 * (sensor.steps - 1) * p.angular_resolution;
  out.set_angle_min(-half);
  out.set_angle_max(half);
  out.set_angle_increment(p.angular_resolution);
  out.set_scan_time(sensor.scan_period);
  out.set_time_increment(sensor.scan_period / 1024.0);
  out.set_range_min(sensor.range_min);
  out.set_range_max(sensor.range_max);
  out.mutable_ranges()->Assign(reading.ranges.begin(), reading.ranges.end());
  out.set_tilt(reading.tilt);
  out.set_tilt_velocity(reading.tilt_velocity);
}

void fill_ground_truth(const Runner& run, v1::GroundTruth& out) {
  const PlantState& s = run.truth();
  header(*out.mutable_header(), s.time, "map");
  v1::Odometry& base = *out.mutable_base();
  header(*base.mutable_header(), s.time, "map");
  base.set_child_frame_id("base_link");
  set(*base.mutable_pose()->mutable_position(), s.base.position);
  set(*base.mutable_pose()->mutable_orientation(), s.base.orientation);
  const Eigen::Matrix3d to_base = s.base.orientation.toRotationMatrix().transpose();
  set(*base.mutable_twist()->mutable_linear(), to_base * s.base.linear_velocity);
  set(*base.mutable_twist()->mutable_angular(), to_base * s.base.angular_velocity);
  const auto& legs = run.robot().legs();
  if (out.feet_size() != static_cast<int>(legs.size())) {
    out.clear_feet();
    for (const auto& l : legs) out.add_feet()->set_name(l.name + "_foot");
  }
  for (std::size_t i = 0; i < legs.size(); ++i) {
    auto& f = *out.mutable_feet(static_cast<int>(i));
    set(*f.mutable_position(), s.feet[i].position);
    set(*f.mutable_force(), s.feet[i].force);
    f.set_contact(s.feet[i].in_contact);
    f.set_penetration(s.feet[i].penetration);
  }
  const auto& boxes = run.world().boxes;
  if (out.obstacles_size() != static_cast<int>(boxes.size())) {
    out.clear_obstacles();
    for (const auto& b : boxes) {
      auto* o = out.add_obstacles();
      o->set_name(b.name);
      set(*o->mutable_size(), b.size);
    }
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    auto& o = *out.mutable_obstacles(static_cast<int>(i));
    set(*o.mutable_pose()->mutable_position(), boxes[i].pose.translation());  // relative obstacles move when they appear
    set(*o.mutable_pose()->mutable_orientation(), Eigen::Quaterniond(boxes[i].pose.linear()));
    o.set_present(boxes[i].is_present(s.time));
  }
  out.clear_leg_weakness();
  for (const auto& l : legs) out.add_leg_weakness(1.0 - s.joints[l.knee].limit_scale);
  out.set_fallen(run.fallen());
}

void fill_event(const FiredEvent& event, v1::SystemEvent& out) {
  out.Clear();
  header(*out.mutable_header(), event.t, "");
  out.set_kind(event.kind);
  out.set_source("sim");
  const bool warn = event.warning || event.kind == "leg_injured" || event.kind == "sensor_dropout";
  out.set_severity(warn ? v1::LOG_LEVEL_WARN : v1::LOG_LEVEL_INFO);
  out.set_text(event.text);
  for (const auto& [k, v] : event.fields) add_field(*out.mutable_fields(), k, v);
}

void apply_joint_command(const robot::RobotDescription& robot, const v1::JointCommand& message,
                         std::vector<JointCommand>& commands) {
  // Two passes, so that a refused message changes nothing and nothing is allocated per message.
  for (const auto& j : message.joints()) {
    if (!robot.find_joint(j.name())) throw std::invalid_argument("joint command: unknown joint '" + j.name() + "'");
    switch (j.mode()) {
      case v1::JOINT_CONTROL_MODE_POSITION:
        if (!std::isfinite(j.position())) throw std::invalid_argument("joint command: " + j.name() + ": position not finite");
        break;
      case v1::JOINT_CONTROL_MODE_CURRENT:
        if (!std::isfinite(j.effort())) throw std::invalid_argument("joint command: " + j.name() + ": effort not finite");
        break;
      case v1::JOINT_CONTROL_MODE_TORQUE_OFF:
        break;
      default:
        throw std::invalid_argument("joint command: " + j.name() + ": mode " + v1::JointControlMode_Name(j.mode()) +
                                    " is not supported by the simulated servos");
    }
  }
  for (const auto& j : message.joints()) {
    JointCommand& c = commands.at(*robot.find_joint(j.name()));
    switch (j.mode()) {
      case v1::JOINT_CONTROL_MODE_POSITION:
        c.mode = ServoMode::kPosition;
        c.position = j.position();
        break;
      case v1::JOINT_CONTROL_MODE_CURRENT:
        c.mode = ServoMode::kCurrent;
        c.torque = j.effort();
        break;
      default:
        c.mode = ServoMode::kOff;
        break;
    }
  }
}

v1::ScenarioResult make_result(const Runner& run, const std::vector<v1::SystemEvent>& events,
                               const std::vector<v1::Annotation>& annotations, double wall_seconds) {
  const Scenario& sc = run.scenario();
  const ScenarioOutcome o = run.outcome();
  v1::ScenarioResult r;
  header(*r.mutable_header(), run.time(), "map");
  r.set_scenario(sc.name);
  r.set_seed(sc.seed);
  r.set_success(o.success && !run.diverged());
  r.set_sim_duration_ns(to_ns(run.time()));
  r.set_wall_duration_ns(std::llround(wall_seconds * 1e9));
  const SuccessCriteria& c = sc.success;
  auto criterion = [&](const char* name, bool passed, double value, double threshold, const char* unit, std::string text) {
    auto* k = r.add_criteria();
    k->set_name(name);
    k->set_passed(passed);
    k->set_value(value);
    k->set_threshold(threshold);
    k->set_unit(unit);
    k->set_text(std::move(text));
  };
  constexpr double kDeg = 3.14159265358979323846 / 180;
  if (c.reach_goal) {
    criterion("reach_goal", o.reached_goal, o.final_goal_distance, sc.goal ? sc.goal->tolerance : 0, "m",
              o.reached_goal ? "reached" : "final distance to the goal");
  }
  if (c.max_time_to_goal) {
    const bool ok = o.time_to_goal && *o.time_to_goal <= *c.max_time_to_goal;
    criterion("max_time_to_goal", ok, o.time_to_goal.value_or(-1), *c.max_time_to_goal, "s", ok ? "in time" : "not reached in time");
  }
  if (c.no_fall) {
    criterion("no_fall", !o.fell, o.min_base_height, c.no_fall->min_base_height, "m",
              o.fell ? "fell at " + number(o.fall_time.value_or(0)) + " s" : "lowest base height over the run");
  }
  if (c.min_distance) {
    criterion("min_distance", o.distance >= *c.min_distance, o.distance, *c.min_distance, "m", "net displacement");
  }
  if (c.max_heading_drift) {
    criterion("max_heading_drift", o.max_heading_drift <= *c.max_heading_drift, o.max_heading_drift / kDeg,
              *c.max_heading_drift / kDeg, "deg", "largest heading change");
  }
  if (run.diverged()) criterion("plant_stable", false, run.time(), sc.duration, "s", "the plant diverged");
  add_field(*r.mutable_metrics(), "distance_m", number(o.distance));
  add_field(*r.mutable_metrics(), "path_length_m", number(o.path_length));
  add_field(*r.mutable_metrics(), "falls", o.fell ? "1" : "0");
  if (o.fall_time) add_field(*r.mutable_metrics(), "fall_time_s", number(*o.fall_time));
  add_field(*r.mutable_metrics(), "max_heading_drift_deg", number(o.max_heading_drift / kDeg));
  add_field(*r.mutable_metrics(), "heading_change_deg", number(o.heading_change / kDeg));
  add_field(*r.mutable_metrics(), "max_tilt_deg", number(o.max_tilt / kDeg));
  add_field(*r.mutable_metrics(), "min_base_height_m", number(o.min_base_height));
  if (sc.goal) add_field(*r.mutable_metrics(), "final_goal_distance_m", number(o.final_goal_distance));
  if (o.time_to_goal) add_field(*r.mutable_metrics(), "time_to_goal_s", number(*o.time_to_goal));
  if (wall_seconds > 0) add_field(*r.mutable_metrics(), "real_time_factor", number(run.time() / wall_seconds));
  for (const auto& e : events) *r.add_events() = e;
  for (const auto& a : annotations) *r.add_annotations() = a;
  return r;
}

std::string to_json(const v1::ScenarioResult& result) {
  google::protobuf::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  o.always_print_primitive_fields = true;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(result, &out, o);
  if (!status.ok()) throw std::runtime_error("scenario result to JSON: " + status.ToString());
  return out;
}

}  // namespace felis::sim
