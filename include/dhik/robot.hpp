#pragma once
/// The robot model: an immutable serial chain described by a Denavit-Hartenberg table.
/// Built once through RobotBuilder, which validates every field; shared read-only by every thread.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dhik/pose.hpp"

namespace dhik {

namespace detail {
struct RobotAccess;      // the library's own access to a Robot's precomputed constants (src/robot_access.hpp)
struct ClosedFormModel;  // the closed forms' model of the robot (src/analytic_model.hpp)
}  // namespace detail

enum class KinematicClass : std::uint8_t;  // dhik/analytic.hpp

enum class JointType { revolute, prismatic };
const char* to_string(JointType type) noexcept;

/// The order of the four elementary transforms of one D-H row.
enum class DhConvention {
  standard,  ///< distal, the paper's: RotZ(theta) TransZ(d) TransX(a) RotX(alpha)
  modified,  ///< Craig's proximal: RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
};
const char* to_string(DhConvention convention) noexcept;

/// One D-H row, SI units. The revolute variable adds to theta, the prismatic one to d.
struct DhRow {
  double a = 0.0;      ///< link length, m
  double alpha = 0.0;  ///< link twist, rad
  double d = 0.0;      ///< link offset, m
  double theta = 0.0;  ///< joint angle offset, rad
};

/// Joint limits in the joint's SI unit (rad or m); lower <= upper.
struct JointLimits {
  double lower = 0.0;
  double upper = 0.0;
};

struct Joint {
  std::string name;
  JointType type = JointType::revolute;
  DhRow dh;
  /// Absent means unbounded: a continuous revolute joint. A prismatic joint always has limits.
  std::optional<JointLimits> limits;

  [[nodiscard]] bool is_continuous() const noexcept { return !limits.has_value(); }
};

/// The units a robot's description was written in. The library is SI inside; these say how to
/// read and print values at the boundary (robot files, the CLI).
enum class LengthUnit { m, mm };
enum class AngleUnit { rad, deg };
struct Units {
  LengthUnit length = LengthUnit::m;
  AngleUnit angle = AngleUnit::rad;

  /// Multiply a value in these units by this to get SI.
  [[nodiscard]] double length_to_si() const noexcept { return length == LengthUnit::mm ? 1e-3 : 1.0; }
  [[nodiscard]] double angle_to_si() const noexcept;
  /// The factor for joint j's variable (angle for revolute, length for prismatic).
  [[nodiscard]] double joint_to_si(JointType type) const noexcept {
    return type == JointType::revolute ? angle_to_si() : length_to_si();
  }
};
const char* to_string(LengthUnit unit) noexcept;
const char* to_string(AngleUnit unit) noexcept;

/// Upper bound on the number of joints. Solver workspaces use fixed-capacity storage up to it.
inline constexpr std::size_t kMaxJoints = 32;
/// A robot's lengths (a, d, prismatic limits, base and tool offsets) are at most this in absolute
/// value, in m, and its angles (alpha, theta, revolute limits) at most kMaxRobotAngle, in rad (about
/// 160 turns): beyond, a number is taken for a typing error. RobotBuilder::build refuses them.
inline constexpr double kMaxRobotLength = 1e4;
inline constexpr double kMaxRobotAngle = 1e3;

/// An immutable serial manipulator. Cheap to copy; safe to share between threads.
class Robot {
 public:
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] std::size_t dof() const noexcept { return joints_.size(); }
  [[nodiscard]] const std::vector<Joint>& joints() const noexcept { return joints_; }
  [[nodiscard]] const Joint& joint(std::size_t i) const { return joints_.at(i); }
  [[nodiscard]] DhConvention convention() const noexcept { return convention_; }
  [[nodiscard]] const Transform& base() const noexcept { return base_; }
  [[nodiscard]] const Transform& tool() const noexcept { return tool_; }
  [[nodiscard]] const Units& units() const noexcept { return units_; }
  /// Where the description came from (a citation), free text.
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  /// Sum of |a| + |d| over the chain plus base and tool offsets: an upper bound on the reach, m.
  [[nodiscard]] double reach_bound() const noexcept { return reach_bound_; }

  /// True when q's entries are finite and within the limits (tolerance in SI units). Throws
  /// dhik::Error when q does not have dof() entries.
  [[nodiscard]] bool within_limits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance = 0.0) const;
  /// The middle of the limits (0 for continuous joints).
  [[nodiscard]] Eigen::VectorXd mid_configuration() const;
  [[nodiscard]] bool base_is_identity() const noexcept { return base_identity_; }
  [[nodiscard]] bool tool_is_identity() const noexcept { return tool_identity_; }
  /// A hash of everything the kinematics depend on (convention, joint types, D-H rows, limits, base,
  /// tool): equal for two loads of the same robot, different for different robots. Workspaces
  /// remember it, so that one made for another robot is refused.
  [[nodiscard]] std::uint64_t fingerprint() const noexcept { return fingerprint_; }
  /// The kinematic class recognised from the D-H table when the robot was built (dhik/analytic.hpp).
  [[nodiscard]] KinematicClass kinematic_class() const noexcept;

 private:
  friend class RobotBuilder;
  friend struct detail::RobotAccess;
  Robot() = default;

  // Per-joint constants for the kinematics (cos/sin of alpha), read through detail::RobotAccess.
  struct Precomputed {
    double ca, sa, a, d, theta;
    bool revolute;
    /// alpha within 1e-15 of 0, pi/2, -pi/2 or pi (1..4; 0: another twist), for the closed forms'
    /// verifying FK, whose row products then need no multiplications by cos and sin of alpha.
    std::uint8_t twist;
  };

  std::string name_;
  std::string source_;
  std::vector<Joint> joints_;
  DhConvention convention_ = DhConvention::standard;
  Transform base_ = Transform::Identity();
  Transform tool_ = Transform::Identity();
  Units units_;
  std::vector<Precomputed> pre_;
  double reach_bound_ = 0.0;
  bool base_identity_ = true;
  bool tool_identity_ = true;
  std::uint64_t fingerprint_ = 0;
  std::shared_ptr<const detail::ClosedFormModel> closed_form_;
};

/// The middle of the limits (0 for continuous joints) into q, resized to the robot's DoF.
/// Allocation-free for a fixed-capacity vector such as JointVector.
template <class Vector>
void mid_configuration(const Robot& robot, Vector& q) {
  q.resize(static_cast<Eigen::Index>(robot.dof()));
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const auto& lim = robot.joints()[i].limits;
    q[static_cast<Eigen::Index>(i)] = lim ? 0.5 * (lim->lower + lim->upper) : 0.0;
  }
}

/// Collects a robot's description in SI units and validates it in build(). Throws dhik::Error
/// naming the joint (1-based), the field and the value on the first problem found.
class RobotBuilder {
 public:
  RobotBuilder& name(std::string name);
  RobotBuilder& source(std::string source);
  RobotBuilder& convention(DhConvention convention);
  RobotBuilder& units(Units units);
  RobotBuilder& base(const Transform& base);
  RobotBuilder& tool(const Transform& tool);
  /// Appends a joint. Limits are optional for revolute joints (absent = continuous).
  RobotBuilder& add_joint(Joint joint);
  RobotBuilder& add_revolute(const DhRow& dh, std::optional<JointLimits> limits = std::nullopt, std::string name = {});
  RobotBuilder& add_prismatic(const DhRow& dh, JointLimits limits, std::string name = {});

  [[nodiscard]] Robot build() const;

 private:
  Robot robot_;
};

}  // namespace dhik
