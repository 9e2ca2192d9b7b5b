#pragma once
// The serial chain that src/io_urdf.cpp reads out of a URDF tree, and its conversion into a D-H robot
// (src/urdf_to_dh.cpp). Internal: the public face is dhik/urdf.hpp.

#include <optional>
#include <string>
#include <vector>

#include "dhik/robot.hpp"
#include "dhik/urdf.hpp"

namespace dhik::detail {

/// One movable joint of the chain, as URDF describes it.
struct ChainJoint {
  std::string name;
  JointType type = JointType::revolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit, in the joint's frame
  std::optional<JointLimits> limits;                ///< none: continuous
  /// From the previous joint's moving frame (the base link for the first) to this joint's frame:
  /// the fixed joints in between folded in, then this joint's <origin>.
  Transform before = Transform::Identity();
  int line = 0;  ///< the <joint> element's line
};

/// base_T_tip(q) = before_1 M_1(q_1) before_2 M_2(q_2) ... M_n(q_n) after, with M_i the rotation about
/// (or translation along) axis_i.
struct SerialChain {
  std::string file;
  std::string name;    ///< the robot's name
  std::string source;  ///< for Robot::source
  std::vector<ChainJoint> joints;
  /// The frame D-H frame 0 is anchored to, in the base link's frame: the link that carries joint 1
  /// when the chain reaches it downwards through fixed joints (a mount), else the base link.
  Transform anchor = Transform::Identity();
  Transform after = Transform::Identity();  ///< last joint's moving frame to the tip link
};

/// FK of the chain, the plain way (4 x 4 products with Eigen's AngleAxis), base link frame, SI.
Transform chain_fk(const SerialChain& chain, const Eigen::VectorXd& q);

/// Converts the chain into a D-H robot (see dhik/urdf.hpp); fills everything in UrdfImport but
/// file, base and tip. Throws dhik::Error naming the file, the joints and their lines.
io::UrdfImport chain_to_dh(const SerialChain& chain, const io::UrdfOptions& options);

}  // namespace dhik::detail
