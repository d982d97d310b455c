#include "felis/robot/kinematics.h"

#include <stdexcept>
#include <string>

namespace felis::robot {

Eigen::Isometry3d joint_transform(const Joint& joint, double q) {
  Eigen::Isometry3d t = joint.origin;
  t.rotate(Eigen::AngleAxisd(q, joint.axis));
  return t;
}

void link_poses(const RobotDescription& robot, const std::vector<double>& q,
                std::vector<Eigen::Isometry3d>& poses) {
  const auto& joints = robot.joints();
  if (q.size() != joints.size()) {
    throw std::invalid_argument("link_poses: expected " + std::to_string(joints.size()) +
                                " joint angles, got " + std::to_string(q.size()));
  }
  poses.resize(robot.links().size());
  poses[0].setIdentity();
  // Joints are listed parent before child (the loader checks it): one pass suffices.
  for (std::size_t j = 0; j < joints.size(); ++j) {
    poses[joints[j].child_link] = poses[joints[j].parent_link] * joint_transform(joints[j], q[j]);
  }
}

Eigen::Vector3d contact_position(const RobotDescription& robot, const std::vector<double>& q,
                                 int contact) {
  std::vector<Eigen::Isometry3d> poses;
  link_poses(robot, q, poses);
  const ContactSphere& c = robot.contacts().at(contact);
  return poses[c.link_index] * c.center;
}

}  // namespace felis::robot
