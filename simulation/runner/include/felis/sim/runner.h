// One simulation run of a scenario: the plant, its sensor models and the scenario's timed events,
// advanced one control period at a time. A pure core (no IPC, no clocks, no threads): the sim
// service publishes what it produces, `felis sim run` and the tests drive it in-process.
//
//   Runner run(robot, scenario, RunnerParams{});
//   while (!run.finished()) {
//     const PeriodMeasurements& m = run.measurements();   // what the devices report at time()
//     run.set_commands(controller(m));                     // goals for the coming period
//     run.step();                                          // events due, then one period
//   }
//   const ScenarioOutcome& o = run.outcome();
//
// Timing, period k (t_k = k * control_period): measurements() holds the joint encoders, foot
// board and ground truth at t_k, the IMU samples of (t_{k-1}, t_k] (imu_rate, 400 Hz: two per
// 5 ms period), an LRF scan when one completes at t_k and a ToF frame when one is due at t_k.
// step() fires the events with time in (t_{k-1}, t_k] that the plant needs told about (leg
// injuries; obstacles are timed boxes of the world and appear by themselves), then advances the
// plant to t_{k+1} with the commands held. Sensor dropouts blank their sensor's output over their
// window. Deterministic: same robot, scenario, params and commands give bit-identical output.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "felis/ipc/frames.h"
#include "felis/robot/robot_description.h"
#include "felis/sim/foot_sensor.h"
#include "felis/sim/imu_noise.h"
#include "felis/sim/lrf.h"
#include "felis/sim/plant.h"
#include "felis/sim/scenario.h"
#include "felis/sim/tof.h"

namespace felis::sim {

struct RunnerParams {
  PlantParams plant;          // posture, start pose and seed are overridden from the scenario
  double imu_rate = 400;      // Hz; a multiple of 1 / control_period (Table A.2: 400 Hz)
  double tof_rate = 15;       // Hz, 0: off (Table A.3: up to 45 fps)
  bool lrf = true;            // the two URG-04LX, one scan each per 100 ms
  QuadTofParams tof;          // extrinsics are taken from the robot description
  LrfParams lrf_params;
  ImuNoiseParams imu;
  FootSensorParams foot;
  bool quantize_encoders = true;  // positions in whole encoder pulses, as the servos report them
};

// One joint as its servo reports it.
struct EncoderReading {
  double position = 0;  // rad
  double velocity = 0;  // rad/s
  double effort = 0;    // N m (motor output torque)
  double current = 0;   // A, effort scaled by the servo's stall current / stall torque
  bool torque_enabled = true;
};

struct ImuReading {
  double t = 0;  // s
  ImuSample sample;
};

struct LrfReading {
  double t = 0;             // s, time of the first ray
  double tilt = 0;          // rad, tilt servo angle at the first ray
  double tilt_velocity = 0; // rad/s
  std::vector<float> ranges;  // m (REP-117 encoding, lrf.h)
};

struct FiredEvent {
  double t = 0;       // s, the event's time
  std::string kind;   // "obstacle_appears", "leg_injured", "sensor_dropout", "sensor_restored"
  std::string text;   // human-readable
  std::vector<std::pair<std::string, std::string>> fields;
  bool warning = false;  // something the scenario's author should see (a box appearing inside the robot)
};

struct PeriodMeasurements {
  double t = 0;
  std::uint64_t period = 0;
  bool encoders_valid = true;
  std::vector<EncoderReading> joints;       // robot joint order
  bool foot_valid = true;
  std::vector<FootReading> feet;            // robot leg order
  std::vector<ImuReading> imu;              // this period's samples, oldest first (empty in a dropout)
  std::optional<LrfReading> lrf[2];         // left, right: set in the period a scan completes
  bool tof_due = false;                     // a ToF frame is due now: call render_tof()
  std::vector<FiredEvent> events;           // fired during the last step()
};

class Runner {
 public:
  // Throws std::invalid_argument (bad parameters, a control period that the IMU rate does not
  // divide, a description without the sensors the models need).
  Runner(const robot::RobotDescription& robot, const Scenario& scenario, const RunnerParams& params = {});
  ~Runner();
  Runner(Runner&&) noexcept;
  Runner& operator=(Runner&&) noexcept;

  const Scenario& scenario() const;
  const RunnerParams& params() const;
  const robot::RobotDescription& robot() const;
  const World& world() const;
  const Plant& plant() const;
  double control_period() const;
  double time() const;
  std::uint64_t period() const;
  bool finished() const;  // time() has reached the scenario's duration, or the plant diverged
  bool diverged() const;
  bool fallen() const;    // the scenario's no_fall limits (defaults if it has none) were crossed

  const PeriodMeasurements& measurements() const;
  const PlantState& truth() const;

  // Goals for the coming period, robot joint order; returns the plant's verdict.
  CommandResult set_commands(const std::vector<JointCommand>& commands);
  const std::vector<JointCommand>& commands() const;
  void step();

  // The due ToF frame (measurements().tof_due), unfused: sensor s fills rows [s*171, (s+1)*171)
  // with points in its own optical frame (`sensor_frames`), or the whole frame in base_link.
  // header.frame_id is "tof_optical" or "base_link"; stamp, seq and checksum are the caller's.
  // Returns the mask of sensors that delivered (0 in a ToF dropout).
  std::uint32_t render_tof(ipc::PointCloudFrame& frame, bool sensor_frames);
  // Optical frame of ToF sensor s in base_link (from the robot description and the neck angle).
  Eigen::Isometry3d tof_in_base(int s) const;

  // Scoring of the trajectory so far against the scenario's criteria (evaluate()).
  ScenarioOutcome outcome() const;
  const std::vector<BaseSample>& trajectory() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::sim
