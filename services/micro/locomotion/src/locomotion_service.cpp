// felis_locomotion: the locomotion service (SPEC §6.4), a thin shell over step_locomotion. One
// control tick per /sensors/joint_states message, with the latest foot contacts, IMU and
// nociceptors; the command carries the joint state's stamp (the simulation's lock-step waits for
// it). No walking provision in effect (expired after the topic's deadline, S_STIM 0, gait hint
// STAND) or stale sensors: the rhythm stops and the legs hold the stand posture.
// In lock-step (/clock says so) a tick at t waits for the IMU and feet stamped t and reads the
// provision as it stood at t - lockstep.provision_delay (stamped_stream.h), so that two runs
// give the same commands.
#include <algorithm>
#include <array>
#include <chrono>
#include <cctype>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "felis/locomotion/config.h"
#include "felis/locomotion/controller.h"
#include "felis/node/node.h"
#include "felis/node/stamped_stream.h"
#include "felis/robot/robot_description.h"
#include "felis/v1/actuation.pb.h"
#include "felis/v1/locomotion.pb.h"
#include "felis/v1/sensors.pb.h"

namespace felis::locomotion {
namespace {

namespace topic = registry::topic;
using std::chrono::duration_cast;
using std::chrono::nanoseconds;

nanoseconds seconds(double s) {
  return duration_cast<nanoseconds>(std::chrono::duration<double>(s));
}

}  // namespace

class LocomotionService : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    using node::Range;
    node::ParamSchema s(std::move(name));
    declare_locomotion_params(s);
    s.add_bool("default_walking_provision.enabled", false,
               "Walk without a behaviour node: use this provision while none is in effect");
    s.add_double("default_walking_provision.speed_stimulus", kTunedWalkStimulus, Range::closed(0, 10), "",
                 "S_STIM of the default provision (2: the tuned walk, 1: the slow walk, README)");
    s.add_double("default_walking_provision.turning_rate", 0.0, Range::closed(-5, 5), "rad/s",
                 "Turning rate of the default provision");
    s.add_double("max_turning_rate", 0.5, Range::closed(0.01, 10), "rad/s",
                 "Turning rate that maps to direction 1 (hip_z turn_gain)");
    s.add_double("max_coronal_speed", 0.05, Range::closed(0.001, 10), "m/s",
                 "Coronal speed that maps to lateral 1 (hip_x coronal_gain)");
    s.add_double("sensor_timeout", 0.05, Range::closed(0.005, 10), "s",
                 "No joint state for this long: command the stand posture");
    s.add_double("command_valid_for", 0.1, Range::closed(0.005, 10), "s",
                 "JointCommand.valid_for_ns of every command");
    s.add_int("state_every", 1, Range::closed(0, 1000), "ticks",
              "Publish /micro/locomotion/state every N ticks (0: never)");
    s.add_string("robot_description", "", "Robot description file; empty: the default");
    s.add_double("lockstep.provision_delay", 0.1, Range::closed(0.001, 10), "s",
                 "In lock-step: a tick at t uses the provision stamped at or before t minus this (at least "
                 "the behaviour's period)");
    s.add_double("lockstep.timeout", 1.0, Range::closed(0.01, 60), "s",
                 "In lock-step: wall time a joint state waits for its IMU, feet and provision");
    s.add_bool("lockstep.provision", true,
               "In lock-step: wait for the walking provision (false: a stack without a behaviour node, on the "
               "default provision)");
    return s;
  }

  explicit LocomotionService(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}

 protected:
  node::CallbackResult on_configure() override {
    const auto& p = params();
    try {
      const std::string& file = p.get_string("robot_description");
      robot_ = file.empty() ? robot::load_default_robot_description()
                            : robot::load_robot_description(file);
      model_ = make_locomotion_model(*robot_, checked_locomotion_params(p, p.source_file("rhythm.tau")));
    } catch (const std::exception& e) {
      log().error("configure: {}", e.what());
      return node::CallbackResult::kFailure;
    }
    state_ = make_locomotion_state(*model_);
    in_ = make_locomotion_inputs(*model_);
    const auto& joints = robot_->joints();
    joint_index_.clear();
    for (std::size_t j = 0; j < joints.size(); ++j) joint_index_[joints[j].name] = j;
    for (std::size_t i = 0; i < kLegs; ++i) {
      const auto& leg = robot_->leg(kLegNames[i]);
      foot_names_[i] = robot_->contacts().at(static_cast<std::size_t>(leg.foot)).name;
    }
    default_enabled_ = p.get_bool("default_walking_provision.enabled");
    default_provision_.set_speed_stimulus(p.get_double("default_walking_provision.speed_stimulus"));
    default_provision_.set_turning_rate(p.get_double("default_walking_provision.turning_rate"));
    max_turning_rate_ = p.get_double("max_turning_rate");
    max_coronal_speed_ = p.get_double("max_coronal_speed");
    sensor_timeout_ = seconds(p.get_double("sensor_timeout"));
    state_every_ = p.get_int("state_every");
    provision_deadline_ = registry::require_topic(topic::kWalkingProvision).deadline;
    imu_stream_ = node::StampedStream<v1::Imu>(0, 64);
    feet_stream_ = node::StampedStream<v1::FootContacts>(0, 64);
    provision_stream_ = node::StampedStream<v1::WalkingProvision>(seconds(p.get_double("lockstep.provision_delay")).count(), 256);
    lockstep_timeout_ = duration_cast<std::chrono::steady_clock::duration>(seconds(p.get_double("lockstep.timeout")));
    wait_for_provision_ = p.get_bool("lockstep.provision");
    pending_.clear();

    command_.set_source("locomotion");
    command_.set_valid_for_ns(seconds(p.get_double("command_valid_for")).count());
    command_.clear_joints();
    commanded_.clear();
    for (const auto& l : model_->legs) {
      for (int j : {l.hip_y, l.hip_x, l.hip_z, l.knee}) {
        auto* c = command_.add_joints();
        c->set_name(joints[static_cast<std::size_t>(j)].name);
        c->set_mode(v1::JOINT_CONTROL_MODE_POSITION);
        commanded_.push_back(static_cast<std::size_t>(j));
      }
    }
    build_state_message();

    command_pub_ = create_publisher<v1::JointCommand>(topic::kJointCommands);
    state_pub_ = create_publisher<v1::LocomotionState>(topic::kLocomotionState);
    joint_sub_ = create_subscription<v1::JointState>(topic::kJointStates, [this](const v1::JointState& m) {
      if (!lockstep()) return on_joint_state(m);
      pending_.push(m, std::chrono::steady_clock::now());
      answer_pending();
    });
    foot_sub_ = create_subscription<v1::FootContacts>(topic::kFootContacts, [this](const v1::FootContacts& m) {
      if (!lockstep()) return on_feet(m);
      check_feet(m);
      feet_stream_.push(m.header().stamp_ns(), m);
      answer_pending();
    });
    imu_sub_ = create_subscription<v1::Imu>(topic::kImu, [this](const v1::Imu& m) {
      if (!lockstep()) return on_imu(m);
      check_imu(m);
      imu_stream_.push(m.header().stamp_ns(), m);
      answer_pending();
    });
    injury_sub_ = create_subscription<v1::LegInjury>(
        topic::kLegInjury, [this](const v1::LegInjury& m) { on_injury(m); });
    provision_sub_ = create_subscription<v1::WalkingProvision>(
        topic::kWalkingProvision, [this](const v1::WalkingProvision& m) {
          if (!std::isfinite(m.speed_stimulus()) || m.speed_stimulus() < 0 ||
              !std::isfinite(m.turning_rate()) || !std::isfinite(m.coronal_speed())) {
            throw std::invalid_argument("speed_stimulus " + std::to_string(m.speed_stimulus()) +
                                        ", turning_rate " + std::to_string(m.turning_rate()) +
                                        ", coronal_speed " + std::to_string(m.coronal_speed()) +
                                        " (expected finite, S_STIM >= 0)");
          }
          if (lockstep()) {
            provision_stream_.push(m.header().stamp_ns(), m);
            answer_pending();
            return;
          }
          provision_ = m;
          provision_received_ = now();
        });
    const auto period = std::max(nanoseconds(std::chrono::milliseconds(5)), sensor_timeout_ / 2);
    watchdog_ = create_timer("sensor_watchdog", duration_cast<node::Duration>(period),
                             [this](const node::TimerTick&) { check_sensors(); });
    log().info("configured: {} joints commanded, servo reference {}, default provision {}",
               commanded_.size(),
               model_->params.servo_reference == ServoReference::kPosture ? "posture" : "measured",
               default_enabled_ ? "on" : "off");
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_activate() override {
    last_joint_state_ = now();
    stale_ = false;
    walking_ = false;
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_deactivate() override {
    publish_stand(now().count());
    walking_ = false;
    return node::CallbackResult::kSuccess;
  }

  node::CallbackResult on_cleanup() override {
    cancel_timer(watchdog_);
    joint_sub_.reset();
    foot_sub_.reset();
    imu_sub_.reset();
    injury_sub_.reset();
    provision_sub_.reset();
    command_pub_.reset();
    state_pub_.reset();
    return node::CallbackResult::kSuccess;
  }

 private:
  // The provision in effect: the last received one within the topic's deadline, else the
  // configured default (if enabled). In lock-step: the one stamped at or before t - delay,
  // within the deadline of its stamp.
  const v1::WalkingProvision* provision(std::int64_t t_ns) {
    if (lockstep()) {
      const v1::WalkingProvision* wp = provision_stream_.at(t_ns);
      if (wp && t_ns - provision_stream_.stamp_at_front() <= provision_stream_.delay_ns() + nanoseconds(provision_deadline_).count())
        return wp;
    } else if (provision_received_ && now() - *provision_received_ <= provision_deadline_) {
      return &provision_;
    }
    return default_enabled_ ? &default_provision_ : nullptr;
  }

  // Lock-step: the joint states whose IMU, feet and provision are all in, in order.
  void answer_pending() {
    pending_.drain(
        [this](const v1::JointState& js) {
          const std::int64_t t = js.header().stamp_ns();
          return imu_stream_.complete(t) && feet_stream_.complete(t) &&
                 (!wait_for_provision_ || provision_stream_.complete(t));
        },
        [this](const v1::JointState& js) {
          const std::int64_t t = js.header().stamp_ns();
          if (const v1::Imu* imu = imu_stream_.at(t)) on_imu(*imu);
          if (const v1::FootContacts* feet = feet_stream_.at(t)) on_feet(*feet);
          on_joint_state(js);
        },
        std::chrono::steady_clock::now(), lockstep_timeout_);
    if (const auto n = pending_.timeouts_to_report())
      log().warn("lock-step: a joint state waited {:.0f} ms for its IMU, feet or provision ({} so far); answered with "
                 "what there was (without a behaviour node, set lockstep.provision: false)",
                 std::chrono::duration<double, std::milli>(lockstep_timeout_).count(), *n);
  }

  void on_joint_state(const v1::JointState& m) {
    if (state() != node::State::kActive) return;
    std::size_t seen = 0;
    for (const auto& j : m.joints()) {
      const auto it = joint_index_.find(j.name());
      if (it == joint_index_.end()) continue;
      in_.joint_position[it->second] = j.position();
      in_.joint_velocity[it->second] = j.velocity();
      ++seen;
    }
    if (seen != joint_index_.size()) {
      throw std::invalid_argument("joint state has " + std::to_string(seen) + " of the " +
                                  std::to_string(joint_index_.size()) +
                                  " joints of the robot description");
    }
    last_joint_state_ = now();
    if (stale_) log().info("joint states resumed");
    stale_ = false;

    const v1::WalkingProvision* wp = provision(m.header().stamp_ns());
    const bool walk = wp != nullptr && wp->speed_stimulus() > 0 &&
                      wp->gait_hint() != v1::GAIT_HINT_STAND;
    if (walk && !walking_) reset_locomotion(*model_, state_, in_.joint_position);
    walking_ = walk;
    if (!walk) {
      publish_stand(m.header().stamp_ns());
      return;
    }
    in_.speed_stimulus = wp->speed_stimulus();
    in_.direction = std::clamp(wp->turning_rate() / max_turning_rate_, -1.0, 1.0);
    in_.turning_rate = wp->turning_rate();
    in_.lateral = std::clamp(wp->coronal_speed() / max_coronal_speed_, -1.0, 1.0);
    const InputCheck check = check_inputs(*model_, in_);
    if (!check.ok()) {
      publish_stand(m.header().stamp_ns());
      throw std::invalid_argument(std::string("input ") + check.field +
                                  (check.index >= 0 ? "[" + std::to_string(check.index) + "]" : "") +
                                  " rejected by the controller");
    }
    const LocomotionOutputs& out = step_locomotion(*model_, state_, in_);
    for (std::size_t k = 0; k < commanded_.size(); ++k) {
      command_.mutable_joints(static_cast<int>(k))->set_position(out.joint_target[commanded_[k]]);
    }
    command_.mutable_header()->set_stamp_ns(m.header().stamp_ns());
    command_pub_->publish(command_, ipc::Stamp::kKeep);
    if (state_every_ > 0 && state_.ticks % static_cast<std::uint64_t>(state_every_) == 0) {
      publish_state(m.header().stamp_ns());
    }
  }

  static void check_feet(const v1::FootContacts& m) {
    for (const auto& f : m.feet())
      if (!std::isfinite(f.normal_force())) throw std::invalid_argument(f.name() + ": normal force not finite");
  }

  static void check_imu(const v1::Imu& m) {
    const auto& q = m.orientation();
    const auto& g = m.angular_velocity();
    for (double v : {q.w(), q.x(), q.y(), q.z()})
      if (!std::isfinite(v)) throw std::invalid_argument("orientation not finite");
    for (double v : {g.x(), g.y(), g.z()})
      if (!std::isfinite(v)) throw std::invalid_argument("angular velocity not finite");
  }

  void on_feet(const v1::FootContacts& m) {
    for (const auto& f : m.feet()) {
      for (std::size_t i = 0; i < kLegs; ++i) {
        if (f.name() != foot_names_[i]) continue;
        if (!std::isfinite(f.normal_force())) {
          throw std::invalid_argument(f.name() + ": normal force not finite");
        }
        in_.foot_force[i] = f.normal_force();
        in_.foot_contact[i] = f.touch();
      }
    }
  }

  void on_imu(const v1::Imu& m) {
    const auto& q = m.orientation();
    const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
    const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
    const double pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
    if (!std::isfinite(roll) || !std::isfinite(pitch)) {
      throw std::invalid_argument("orientation not finite");
    }
    in_.roll = roll;
    in_.pitch = pitch;
    // Yaw rate about the vertical: the gyro's rate turned into the gravity-aligned frame.
    const Eigen::Quaterniond orientation(w, x, y, z);
    const auto& g = m.angular_velocity();
    const double yaw_rate = (orientation * Eigen::Vector3d(g.x(), g.y(), g.z())).z();
    if (!std::isfinite(yaw_rate)) throw std::invalid_argument("angular velocity not finite");
    in_.yaw_rate = yaw_rate;
  }

  void on_injury(const v1::LegInjury& m) {
    for (const auto& l : m.legs()) {
      std::size_t i = 0;
      while (i < kLegs && l.name() != kLegNames[i]) ++i;
      if (i == kLegs) throw std::invalid_argument("unknown leg '" + l.name() + "'");
      if (!(l.nociceptor() >= 0 && l.nociceptor() <= 1)) {
        throw std::invalid_argument(l.name() + ": nociceptor " + std::to_string(l.nociceptor()) +
                                    " (expected 0..1)");
      }
      in_.nociceptor[i] = l.nociceptor();
    }
    log().info("nociceptors lf {} rf {} lh {} rh {} ({})", in_.nociceptor[0], in_.nociceptor[1],
               in_.nociceptor[2], in_.nociceptor[3], m.reason());
  }

  void check_sensors() {
    if (now() - last_joint_state_ < sensor_timeout_) return;
    if (!stale_) log().warn("no joint states for {} s: standing", sensor_timeout_.count() * 1e-9);
    stale_ = true;
    walking_ = false;
    publish_stand(now().count());
  }

  void publish_stand(std::int64_t stamp_ns) {
    for (std::size_t k = 0; k < commanded_.size(); ++k) {
      const std::size_t j = commanded_[k];
      command_.mutable_joints(static_cast<int>(k))
          ->set_position(std::clamp(model_->q_ref[j], model_->lower[j], model_->upper[j]));
    }
    command_.mutable_header()->set_stamp_ns(stamp_ns);
    command_pub_->publish(command_, ipc::Stamp::kKeep);
  }

  void build_state_message() {
    state_msg_.Clear();
    for (std::size_t i = 0; i < kLegs; ++i) {
      auto* leg = state_msg_.add_legs();
      leg->set_name(kLegNames[i]);
      for (int k = 0; k < 4; ++k) leg->add_pf_activation(0);
      const bool fore = is_fore(i);
      for (std::size_t k = 0; k < muscle_count(fore); ++k) {
        std::string name = muscle_name(fore, k);  // the proto spells the thesis's "IP", "SF"
        std::transform(name.begin(), name.end(), name.begin(),
                       [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
        leg->add_muscles()->set_name(name);
      }
    }
  }

  void publish_state(std::int64_t stamp_ns) {
    state_msg_.mutable_header()->set_stamp_ns(stamp_ns);
    state_msg_.set_speed_stimulus(in_.speed_stimulus);
    state_msg_.set_tick(state_.ticks);
    for (std::size_t i = 0; i < kLegs; ++i) {
      auto* leg = state_msg_.mutable_legs(static_cast<int>(i));
      const LegSnapshot& snap = state_.legs[i];
      leg->set_rg_state(state_.rhythm.x[i]);
      leg->set_rg_adaptation(state_.rhythm.v[i]);
      leg->set_rg_output(state_.rhythm.y[i]);
      leg->set_refractory(state_.rhythm.h_ref[i]);
      leg->set_firing(state_.rhythm.p[i]);
      for (int k = 0; k < 4; ++k) {
        leg->set_pf_activation(k, state_.pattern.activation[i][static_cast<std::size_t>(k)]);
      }
      leg->set_phase(snap.swing ? v1::LEG_PHASE_SWING : v1::LEG_PHASE_STANCE);
      leg->set_ground_force(in_.foot_force[i]);
      leg->set_nociceptor(in_.nociceptor[i]);
      for (std::size_t k = 0; k < snap.muscle_count; ++k) {
        auto* mu = leg->mutable_muscles(static_cast<int>(k));
        mu->set_stimulation(snap.muscles[k].stimulation);
        mu->set_activation(snap.muscles[k].activation);
        mu->set_length(snap.muscles[k].l_ce);
        mu->set_force(snap.muscles[k].force);
      }
    }
    state_pub_->publish(state_msg_, ipc::Stamp::kKeep);
  }

  std::optional<robot::RobotDescription> robot_;
  std::optional<LocomotionModel> model_;
  LocomotionState state_;
  LocomotionInputs in_;
  std::unordered_map<std::string, std::size_t> joint_index_;
  std::array<std::string, kLegs> foot_names_;
  std::vector<std::size_t> commanded_;  // robot joint index of each command entry
  v1::JointCommand command_;
  v1::LocomotionState state_msg_;
  v1::WalkingProvision provision_, default_provision_;
  std::optional<node::Time> provision_received_;
  std::chrono::milliseconds provision_deadline_{0};
  bool default_enabled_ = false;
  double max_turning_rate_ = 0.5;
  double max_coronal_speed_ = 0.05;
  nanoseconds sensor_timeout_{0};
  std::int64_t state_every_ = 1;
  node::Time last_joint_state_{0};  // node clock: sim time under --use-sim-time
  bool stale_ = false;
  bool walking_ = false;
  node::TimerId watchdog_{};
  std::unique_ptr<Publisher<v1::JointCommand>> command_pub_;
  std::unique_ptr<Publisher<v1::LocomotionState>> state_pub_;
  std::unique_ptr<ipc::Subscriber<v1::JointState>> joint_sub_;
  std::unique_ptr<ipc::Subscriber<v1::FootContacts>> foot_sub_;
  std::unique_ptr<ipc::Subscriber<v1::Imu>> imu_sub_;
  std::unique_ptr<ipc::Subscriber<v1::LegInjury>> injury_sub_;
  std::unique_ptr<ipc::Subscriber<v1::WalkingProvision>> provision_sub_;
  node::StampedStream<v1::Imu> imu_stream_;
  node::StampedStream<v1::FootContacts> feet_stream_;
  node::StampedStream<v1::WalkingProvision> provision_stream_;
  node::PendingTriggers<v1::JointState> pending_;
  std::chrono::steady_clock::duration lockstep_timeout_{};
  bool wait_for_provision_ = true;
};

}  // namespace felis::locomotion

int main(int argc, char** argv) {
  return felis::node::run_node<felis::locomotion::LocomotionService>(
      argc, argv, "locomotion",
      "CPG with sensorimotor coordination (Th. 3.2, 3.3.4, App. B): one control tick per "
      "/sensors/joint_states message, commands on /actuators/joint_commands (source locomotion)");
}
