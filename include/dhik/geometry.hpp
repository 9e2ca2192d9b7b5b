#pragma once
/// The joint axes of a robot as lines in space, and how two of them relate: the facts that the
/// closed-form solvers, `dhik show` and the URDF converter read off a chain.

#include <vector>

#include "dhik/robot.hpp"

namespace dhik {

/// A line through `point` along the unit vector `direction`, base frame, metres.
struct Line {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

/// Joint i's axis (0-based) at configuration q (default: all zeros), in the base frame: the line a
/// revolute joint turns about, or a prismatic joint slides along, its direction the sense of
/// positive motion. Throws dhik::Error when q is given with the wrong size.
std::vector<Line> joint_axes(const Robot& robot);
std::vector<Line> joint_axes(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Two axes closer than these to parallel or to meeting count as parallel or meeting. They are far
/// below what a rounded D-H value or URDF number gives (1e-6), so that nothing is forced into a
/// class: an arm 1e-9 away from one is not in it.
inline constexpr double kAxisAngleTolerance = 1e-10;   ///< rad
inline constexpr double kAxisLengthTolerance = 1e-10;  ///< m

enum class AxisRelation {
  coincident,    ///< the same line (direction up to sign)
  parallel,      ///< parallel, apart
  intersecting,  ///< not parallel, meeting in one point
  skew,          ///< neither
};
const char* to_string(AxisRelation relation) noexcept;

struct AxisPair {
  AxisRelation relation = AxisRelation::skew;
  double angle = 0.0;     ///< between the directions, rad, in [0, pi]
  double distance = 0.0;  ///< length of the common normal, m
  /// The closest points on a and on b (for parallel lines: b's point nearest a.point).
  Eigen::Vector3d on_a = Eigen::Vector3d::Zero(), on_b = Eigen::Vector3d::Zero();
};

/// How two lines relate, within the tolerances.
AxisPair relate(const Line& a, const Line& b, double angle_tolerance = kAxisAngleTolerance,
                double length_tolerance = kAxisLengthTolerance);

}  // namespace dhik
