// Forward kinematics over the robot description's joint tree, in the base (torso) frame.
// Independent of the simulation: controllers use it for foot positions, tests cross-check the
// Simbody plant and the DH table of Th. A.1 against it. C++17.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "felis/robot/robot_description.h"

namespace felis::robot {

// The transform of a joint's child link frame in its parent link frame at angle q (rad).
Eigen::Isometry3d joint_transform(const Joint& joint, double q);

// Poses of every link in the base frame for joint angles `q` (one per joint, joint order).
// `poses` is resized to links().size(); no allocation when it already has that size.
void link_poses(const RobotDescription& robot, const std::vector<double>& q,
                std::vector<Eigen::Isometry3d>& poses);

// The centre of contact sphere `contact` in the base frame.
Eigen::Vector3d contact_position(const RobotDescription& robot, const std::vector<double>& q,
                                 int contact);

}  // namespace felis::robot
