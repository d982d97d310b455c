// The robot description: the contract between the simulation, the HAL, the controllers and the
// tools about what the robot is (Th. App. A). One YAML file (interfaces/robot/felis_cat.yaml)
// holds named links with mass properties, named joints with origin, axis, limits, servo type and
// Dynamixel bus mapping, the servo models, the contact spheres and the sensor poses.
//
// Nobody indexes joints by number: look them up by name once (joint_index("lf_knee")) and keep
// the index, or use legs() for the per-leg view. Indices follow the order of the file.
//
// Frames (REP-103): the base link `torso` has x forward, y left, z up, origin at the centre of the
// torso box. Every link frame is parallel to the torso frame when all joint angles are zero;
// joint origins are given in the parent link frame, joint axes in the joint (= child link) frame.
// Units SI: m, kg, kg m^2, rad, rad/s, N m, s.
//
// This header is C++17 (it is included by the Simbody plant, which must be C++17).
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace felis::robot {

// Raised by the loader: what() is "<file>:<line>: <key>: <problem>".
struct DescriptionError : std::runtime_error {
  DescriptionError(std::string file, int line, std::string key, std::string problem);

  std::string file;     // as given to the loader
  int line = 0;         // 1-based; 0 when not applicable (e.g. a cross-reference check)
  std::string key;      // dotted path of the offending entry, e.g. "joints.lf_knee.servo"
  std::string problem;  // what is wrong with it
};

// Mass properties of one link, in the link frame.
struct Inertial {
  double mass = 0;                                          // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();            // m, centre of mass
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();        // kg m^2, about the COM
};

struct Link {
  std::string name;
  Inertial inertial;
  std::optional<Eigen::Vector3d> box;  // m, full extents of the link's box shape (torso), if any
  int parent_joint = -1;               // index of the joint that moves this link; -1: base link
};

// An actuator type (Dynamixel MX series, protocol 2.0 firmware), figures at 12 V.
struct ServoModel {
  std::string name;             // "MX-106"
  double stall_torque = 0;      // N m at the output shaft, 12 V
  double stall_current = 0;     // A, 12 V
  double no_load_speed = 0;     // rad/s at the output shaft, 12 V
  double voltage = 12.0;        // V, the supply the figures above are for
  double gear_ratio = 0;        // motor turns per output turn
  double rotor_inertia = 0;     // kg m^2, rotor inertia reflected to the output (N^2 J_rotor)
  double viscous_friction = 0;  // N m s/rad, gear train, present also with torque off
  double coulomb_friction = 0;  // N m, gear train, present also with torque off
  double mass = 0;              // kg, informative (already counted in the link masses)
  int resolution = 4096;        // encoder pulses per output revolution
  int pwm_limit = 885;          // PWM units meaning 100 % duty (control table "PWM Limit")
  int position_p_gain = 0;      // control-table defaults of the position controller
  int position_i_gain = 0;
  int position_d_gain = 0;
  std::string reference;        // where the figures come from
};

struct JointLimits {
  double lower = 0;  // rad
  double upper = 0;  // rad
};

// How the joint appears on the Dynamixel bus (used by the HAL): raw position =
// zero_raw + direction * (q - offset) * resolution / (2 pi), zero_raw = resolution / 2.
struct DynamixelMapping {
  int id = 0;          // bus id, unique, 1..252
  int direction = 1;   // +1 or -1
  double offset = 0;   // rad, joint angle at which the servo reads its centre position
};

enum class JointGroup { kLeg, kClaw, kNeck, kLrfTilt };

// A revolute joint moved by one servo.
struct Joint {
  std::string name;                   // "lf_hip_y"
  std::string parent;                 // parent link name
  std::string child;                  // child link name (the link this joint moves)
  int parent_link = -1;               // index into links()
  int child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // joint frame in the parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in the joint frame
  JointLimits limits;
  std::string servo;                  // servo model name
  int servo_model = -1;               // index into servo_models()
  DynamixelMapping dynamixel;
  JointGroup group = JointGroup::kLeg;
};

// A contact sphere fixed to a link (feet, hooks, claw tips, body bumpers).
enum class ContactRole { kFoot, kHook, kClaw, kBody };
struct ContactSphere {
  std::string name;
  std::string link;
  int link_index = -1;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m, link frame
  double radius = 0;                                 // m
  ContactRole role = ContactRole::kBody;
};

// Compliant contact material of the robot's contact spheres (the ground's friction coefficients
// come from the world). Normal force Hunt-Crossley: fn = k d^e (1 + 1.5 c d'), d penetration.
struct ContactMaterial {
  double stiffness = 0;             // k, N / m^exponent
  double exponent = 1.5;            // e
  double dissipation = 0;           // c, s/m
  double tangential_stiffness = 0;  // N/m, stiction spring of the friction model
  double tangential_damping = 0;    // N s/m
};

// A fixed frame (sensor mount) on a link or on another fixed frame.
struct Frame {
  std::string name;
  std::string parent;  // link or frame name
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // in the parent
};

struct ImuSensor {
  std::string name;
  std::string parent;  // link or frame
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double rate = 0;  // Hz
  std::string model;
};

// One time-of-flight camera. Its optical frame: x along the optical axis, y to the image's
// left (width direction), z up (height direction). fov_width spans y, fov_height spans z.
struct TofSensor {
  std::string name;
  std::string parent;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  int width = 0, height = 0;      // pixels
  double fov_width = 0;           // rad, full angle along the image width
  double fov_height = 0;          // rad
  double range_min = 0, range_max = 0;  // m
  double max_rate = 0;            // Hz
  std::string model;
};

// One laser range finder. Scan plane: its frame's xy plane, angle 0 along x, counter-clockwise
// about z; the scan covers [-fov/2, fov/2].
struct LrfSensor {
  std::string name;
  std::string parent;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double fov = 0;                       // rad
  int steps = 0;                        // readings per scan over fov
  double range_min = 0, range_max = 0;  // m
  double scan_period = 0;               // s
  std::string tilt_joint;               // the joint sweeping it
  std::string model;
};

// A foot's force sensor (FSR between the paw halves, measuring along `axis`) and the touch switch
// in the hook cavity (closed when a rung overlaps the touch sphere).
struct FootSensor {
  std::string name;
  std::string contact;  // name of the foot contact sphere whose force it measures
  int contact_index = -1;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, link frame of the contact's link
  Eigen::Vector3d touch_center = Eigen::Vector3d::Zero();  // m, link frame
  double touch_radius = 0;                                 // m
};

// The per-leg view, resolved from the naming convention <leg>_<role> at load time.
struct Leg {
  std::string name;  // "lf", "rf", "lh", "rh"
  int hip_y = -1, hip_x = -1, hip_z = -1, knee = -1, claw = -1;  // joint indices
  int foot = -1;         // contact sphere index of the foot
  int foot_sensor = -1;  // index into foot_sensors
  bool left = false, fore = false;
};

// A named joint posture (e.g. "stand"); joints not listed are 0.
struct Posture {
  std::string name;
  std::vector<double> positions;  // rad, one per joint, in joint order
};

class RobotDescription {
 public:
  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }  // the file it was loaded from
  const std::string& base_link() const { return links_.at(0).name; }

  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const std::vector<ServoModel>& servo_models() const { return servos_; }
  const std::vector<ContactSphere>& contacts() const { return contacts_; }
  const ContactMaterial& contact_material() const { return material_; }
  const std::vector<Frame>& frames() const { return frames_; }
  const ImuSensor& imu() const { return imu_; }
  const std::vector<TofSensor>& tof_sensors() const { return tofs_; }
  const std::vector<LrfSensor>& lrf_sensors() const { return lrfs_; }
  const std::vector<FootSensor>& foot_sensors() const { return feet_; }
  const std::vector<Leg>& legs() const { return legs_; }  // lf, rf, lh, rh
  const std::vector<Posture>& postures() const { return postures_; }

  // Lookups by name: the find_ forms return nullopt, the others throw std::out_of_range naming
  // what was not found.
  std::optional<int> find_joint(const std::string& name) const;
  int joint_index(const std::string& name) const;
  const Joint& joint(const std::string& name) const { return joints_[joint_index(name)]; }
  std::optional<int> find_link(const std::string& name) const;
  int link_index(const std::string& name) const;
  int contact_index(const std::string& name) const;
  const ServoModel& servo_of(int joint) const { return servos_[joints_.at(joint).servo_model]; }
  const Leg& leg(const std::string& name) const;
  const Posture& posture(const std::string& name) const;

  // The pose of a link or fixed frame in the frame of the link it is rigidly attached to, and
  // that link's index (sensor mounts).
  std::pair<int, Eigen::Isometry3d> resolve_frame(const std::string& link_or_frame) const;

  double total_mass() const;  // kg

 private:
  friend class DescriptionParser;
  std::string name_, source_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<ServoModel> servos_;
  std::vector<ContactSphere> contacts_;
  ContactMaterial material_;
  std::vector<Frame> frames_;
  ImuSensor imu_;
  std::vector<TofSensor> tofs_;
  std::vector<LrfSensor> lrfs_;
  std::vector<FootSensor> feet_;
  std::vector<Leg> legs_;
  std::vector<Posture> postures_;
  std::map<std::string, int> joint_by_name_, link_by_name_, contact_by_name_;
};

// Loads and validates a description file. Throws DescriptionError ("file:line: key: problem")
// for syntax errors, unknown or missing keys, bad values (NaN, out of range, non-unit axes,
// non-physical inertias) and broken cross references (unknown parent link, servo, duplicate
// Dynamixel id, a leg missing a joint, ...).
RobotDescription load_robot_description(const std::string& path);
// The same from text; `source_name` stands for the file name in messages.
RobotDescription parse_robot_description(const std::string& yaml_text,
                                         const std::string& source_name);

// The path of the robot's own description: $FELIS_ROBOT_DESCRIPTION if set, else the
// felis_cat.yaml of the source tree this library was built from.
std::string default_robot_description_path();
// load_robot_description(default_robot_description_path()).
RobotDescription load_default_robot_description();

const char* to_string(JointGroup group);
const char* to_string(ContactRole role);

}  // namespace felis::robot
