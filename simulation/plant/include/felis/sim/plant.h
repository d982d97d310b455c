// The Simbody plant of the cat robot (SPEC §5, Th. App. A): the multibody model built from the
// robot description, standing in a felis::sim::World, driven by servo commands. A pure core: no
// IPC, no clocks, no threads, no logging; the sim service and the offline tools wrap it.
//
//   const auto robot = robot::load_default_robot_description();
//   sim::Plant plant = sim::Plant::create(robot, world, sim::PlantParams{});
//   const int knee = robot.joint_index("lf_knee");             // resolve names once
//   std::vector<sim::JointCommand> cmd = plant.commands();      // one per joint, robot order
//   cmd[knee].position = 1.3;
//   plant.set_commands(cmd);
//   plant.advance(0.005);                                       // one control period
//   const sim::PlantState& s = plant.state();                   // ground truth + raw signals
//
// Model. The torso is a free body; every joint of the description is a Simbody pin moved by a
// servo model (servo_model.h) whose reflected rotor inertia is added to the joint's diagonal of
// the mass matrix (Simbody 3.7 has no armature; without it the light claw and sensor links would
// make the equations stiff). Contact spheres of the description touch the world's ground,
// boxes (from their appearance time on) and rungs with the compliant law of contact_model.h.
// Joint limits are one-sided spring-damper stops.
//
// Evaluation of the dynamics, per integrator stage: Simbody realizes Stage::Position only (body
// poses, N(q)); from the poses the plant propagates the body velocities, runs a recursive
// Newton-Euler pass for the bias forces (Coriolis, gyroscopic, gravity, contacts), assembles the
// mass matrix by composite rigid bodies plus the rotor inertias and solves it with the tree's
// sparse L^T L factorization. Tests hold these against Simbody's own calcM, inverse dynamics
// (calcResidualForceIgnoringConstraints) and articulated-body forward dynamics. Simbody's
// Velocity stage and force subsystem are not used: they cost more than the whole rest, and its
// inverse-dynamics operator allocates. The integrators advance (q, u, z), z the contacts'
// tangential deflections. Commands are held constant over each step (advance() is meant to be
// called once per control period). No allocation after create().
//
// Determinism: same description, world, params, seed and command sequence give bit-identical
// states (single-threaded, no hidden randomness, no allocation-dependent order).
//
// This header is Simbody-free and C++17.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "felis/robot/robot_description.h"
#include "felis/sim/contact_model.h"
#include "felis/sim/servo_model.h"
#include "felis/sim/world.h"

namespace felis::sim {

// Measured on a 10 s open-loop trot against kDormandPrince45 at 1e-8 (bench/sim, README of
// simulation/plant): at 1 ms Heun and RK4 both stay within ~1.5 mm of the reference over 4.5 m
// (the contact events, not the order, bound the error), Euler drifts ~10x more; Heun costs half
// of RK4. Hence the default: Heun at 1 ms.
enum class Integrator : std::uint8_t {
  kSemiImplicitEuler,  // 1 evaluation per step: u += h udot, then q += h N(q) u (first order)
  kHeun,               // 2 evaluations per step, explicit trapezoid (second order); the default
  kRungeKutta4,        // 4 evaluations per step, classical RK4 (fourth order)
  kDormandPrince45,    // error-controlled 5(4) pair with step rejection: the accuracy reference
};
const char* to_string(Integrator integrator);
bool parse_integrator(const std::string& name, Integrator* out);  // "rk4", "heun", "euler", "dopri45"

struct PlantParams {
  Integrator integrator = Integrator::kHeun;
  double step = 1e-3;          // s: fixed step; kDormandPrince45: initial and largest step
  double tolerance = 1e-7;     // kDormandPrince45: local error tolerance (relative, and absolute
                               // in m, rad, m/s, rad/s)
  double gravity = 9.81;       // m/s^2, along -z of the world
  bool rotor_inertia = true;   // add the servos' reflected rotor inertias to the mass matrix

  // Initial state, restored by reset().
  std::string posture = "stand";                   // a posture of the robot description
  Eigen::Vector2d base_xy = Eigen::Vector2d::Zero();  // m, world position of the torso origin
  double base_yaw = 0;                             // rad, about world z
  double base_clearance = 0.001;                   // m, gap between the lowest sphere and the ground
  double initial_joint_jitter = 0;                 // rad, uniform noise on the posture from the seed

  // Joint limit stops (one-sided spring-damper beyond the description's limits).
  double limit_stiffness = 200;  // N m/rad
  double limit_damping = 1.0;    // N m s/rad

  // Friction model details (contact_model.h) and gear Coulomb smoothing (servo_model.h).
  double stribeck_velocity = 0.01;        // m/s
  double friction_relaxation_time = 5e-3; // s
  double gear_coulomb_velocity = 0.1;     // rad/s
};

// How a leg's actuators are hurt (Th. 3.2.3.2).
enum class InjuryMode : std::uint8_t {
  kHealthy,  // torque limit restored
  kLimp,     // torque off: the leg's servos ignore commands, only gear friction remains
  kWeak,     // torque limit scaled by the factor (0, 1)
};

struct BaseState {  // ground truth of the torso frame (base_link)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();             // m, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // torso to world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();      // m/s, world, of the origin
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // rad/s, world
};

struct JointState {
  double position = 0;  // rad
  double velocity = 0;  // rad/s
  double effort = 0;    // N m, the servo motor's output torque (what its current sensor reports)
  double friction = 0;  // N m, gear friction torque (in every mode)
  double limit_scale = 1;  // 1 healthy, 0 torque off, in between weakened
};

struct ContactState {  // one contact sphere of the description
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N, world, sum over the geometries touched
  double normal_force = 0;                           // N, sum of the normal components
  double penetration = 0;                            // m, deepest overlap (0: no contact)
  bool in_contact = false;
  bool sliding = false;
};

struct FootState {  // per leg, in robot().legs() order
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world, foot sphere centre
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     // N, world, ground reaction on the foot
  double normal_force = 0;                             // N
  double sensor_force = 0;  // N, compression of the FSR along its axis (>= 0), noise-free
  double penetration = 0;   // m
  bool in_contact = false;
  bool touch = false;       // hook-cavity switch: something overlaps the touch sphere
};

struct ImuSignals {  // noise-free; the sensor model adds noise and bias
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();    // m/s^2, IMU frame (a - g)
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, IMU frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // IMU to world, ground truth
};

struct PlantState {
  double time = 0;          // s
  std::uint64_t steps = 0;  // integrator steps since reset
  BaseState base;
  std::vector<JointState> joints;      // robot().joints() order
  std::vector<ContactState> contacts;  // robot().contacts() order
  std::vector<FootState> feet;         // robot().legs() order
  ImuSignals imu;
  // World pose of every link (robot().links() order): where the sensor models cast their rays
  // from (head for the ToF array, the LRF tilt links) and what a visualiser draws.
  std::vector<Eigen::Isometry3d> links;
};

enum class StepStatus : std::uint8_t {
  kOk,
  kDiverged,  // NaN/Inf or a runaway state: the plant keeps its last good state; reset() it
};

enum class CommandStatus : std::uint8_t {
  kAccepted,
  kWrongSize,  // not one command per joint: nothing applied
  kNotFinite,  // a NaN/Inf position or torque: nothing applied (see rejected_joint)
};
struct CommandResult {
  CommandStatus status = CommandStatus::kAccepted;
  int rejected_joint = -1;  // the first offending joint for kNotFinite
  bool ok() const { return status == CommandStatus::kAccepted; }
};

// Counters and extremes since reset, over every evaluation of the dynamics.
struct PlantStats {
  std::uint64_t evaluations = 0;         // right-hand-side evaluations
  std::uint64_t rejected_steps = 0;      // kDormandPrince45 only
  double max_effort_ratio = 0;           // max |motor torque| / (stall torque), any joint
  int max_effort_joint = -1;
  double max_penetration = 0;            // m, any contact sphere
};

// Everything that changes, by value: save it, restore it, replay from it.
struct PlantSnapshot {
  double time = 0;
  std::uint64_t steps = 0;
  std::vector<double> x;  // q, u, z of the integrator
  double next_step = 0;   // kDormandPrince45's step size
  std::vector<JointCommand> commands;
  std::vector<double> limit_scale;  // per joint
  std::uint64_t seed = 0;
};

class Plant {
 public:
  // Builds the model. Throws std::invalid_argument naming what is wrong (unknown posture,
  // non-positive step, an invalid height field, ...).
  static Plant create(const robot::RobotDescription& robot, const World& world,
                      const PlantParams& params = {});

  Plant(Plant&&) noexcept;
  Plant& operator=(Plant&&) noexcept;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;
  ~Plant();

  const robot::RobotDescription& robot() const;
  const World& world() const;
  const PlantParams& params() const;

  // One command per joint in robot().joints() order. Position goals are clamped to the limits.
  CommandResult set_commands(const std::vector<JointCommand>& commands);
  const std::vector<JointCommand>& commands() const;

  // advance(dt): to time() + dt. Fixed-step integrators take n = ceil(dt / step) equal steps;
  // the reference integrator ends exactly at time() + dt. step(): one step of params().step.
  StepStatus advance(double dt);
  StepStatus step();
  double time() const;

  // The state at time(), computed when first asked for after a step (one extra evaluation of
  // the dynamics per call after a step, none otherwise). Not thread-safe.
  const PlantState& state() const;
  const PlantStats& stats() const;

  // Leg by name ("lf", ...) or index into robot().legs(); acts on its hip_y, hip_x, hip_z, knee
  // and claw servos from now on. kWeak takes factor in (0, 1).
  void injure(const std::string& leg, InjuryMode mode, double factor = 0);
  void injure(int leg, InjuryMode mode, double factor = 0);

  // Puts world().boxes[index] at `pose` (world) from now on: a scenario's obstacle placed relative
  // to the robot when it appears. Throws std::out_of_range for a box the world does not have.
  // reset() and restore() leave the boxes where they are.
  void move_box(std::size_t index, const Eigen::Isometry3d& pose);

  // Back to the initial state of params(): posture, base placed on the ground, commands holding
  // the posture in position mode, healthy servos, time 0. `seed` drives initial_joint_jitter.
  void reset(std::uint64_t seed = 0);

  PlantSnapshot snapshot() const;
  void restore(const PlantSnapshot& snapshot);  // throws std::invalid_argument on a size mismatch

  // Internals for tests: the number of generalized speeds and the mass matrix (with armature) at
  // the current state, and Simbody's own mass matrix (without armature) for cross-checks.
  int dof() const;
  Eigen::MatrixXd mass_matrix() const;
  Eigen::MatrixXd simbody_mass_matrix() const;
  // Total energy: kinetic (with rotor inertias) + gravitational potential + elastic energy in
  // the contact springs and limit stops, J.
  double mechanical_energy() const;
  // max |udot - udot of Simbody's articulated-body forward dynamics| at the current state under
  // the same forces; meaningful with rotor_inertia = false (Simbody knows no rotor inertia).
  double forward_dynamics_discrepancy() const;
  // max |generalized force of our recursive Newton-Euler pass - Simbody's inverse dynamics
  // (calcResidualForceIgnoringConstraints)| for some accelerations, under the same forces.
  double inverse_dynamics_discrepancy() const;

  class Impl;

 private:
  explicit Plant(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::sim
