#pragma once
/// Forward kinematics and Jacobians. No function allocates; fk_frames writes into a Workspace (one
/// per thread).

#include <cstdint>
#include <vector>

#include "dhik/random.hpp"
#include "dhik/robot.hpp"

namespace dhik {

/// Geometric Jacobian, 6 x n, rows (v_x, v_y, v_z, w_x, w_y, w_z), base frame; no heap storage.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, static_cast<int>(kMaxJoints)>;
/// A joint vector with inline storage for up to kMaxJoints.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, static_cast<int>(kMaxJoints), 1>;

/// A configuration drawn uniformly within the limits ([-pi, pi) for continuous joints) into q,
/// which is resized to the robot's DoF. Allocation-free for a JointVector.
template <class Vector>
void random_configuration(const Robot& robot, Rng& rng, Vector& q) {
  q.resize(static_cast<Eigen::Index>(robot.dof()));
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const auto& lim = robot.joints()[i].limits;
    q[static_cast<Eigen::Index>(i)] =
        lim ? rng.uniform(lim->lower, lim->upper) : rng.uniform(-std::numbers::pi, std::numbers::pi);
  }
}

/// Buffers for fk_frames, for one robot and one thread. It remembers the robot it was made for:
/// passing it with another robot throws dhik::Error.
class Workspace {
 public:
  explicit Workspace(const Robot& robot);
  /// frames()[i] = base_T_frame_i for i = 0..n, as the last fk_frames left them: frame 0 is the
  /// base frame after the base transform, frame n the flange before the tool transform.
  [[nodiscard]] const std::vector<Transform>& frames() const noexcept { return frames_; }
  [[nodiscard]] std::size_t dof() const noexcept { return dof_; }
  /// True when this workspace was made for `robot` (or an identical one: see Robot::fingerprint).
  [[nodiscard]] bool fits(const Robot& robot) const noexcept {
    return robot.fingerprint() == fingerprint_ && robot.dof() == dof_;
  }

 private:
  friend Transform fk_frames(const Robot&, const Eigen::Ref<const Eigen::VectorXd>&, Workspace&);
  std::vector<Transform> frames_;
  std::size_t dof_;
  std::uint64_t fingerprint_;
};

// Every function below checks its arguments and throws dhik::Error, naming the argument, the
// expected and the given size, when q does not have one entry per joint or the workspace was made
// for another robot. None allocates; q is in SI (rad for revolute joints, m for prismatic ones).

/// base_T_tool at q.
Transform fk(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q);
/// base_T_tool, and every joint frame into ws.frames().
Transform fk_frames(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, Workspace& ws);
/// base_T_tool and the geometric Jacobian at the tool point (base frame) in one pass.
Transform fk_jacobian(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& jacobian);

/// The paper's pose vector X = (x, y, z, A, B, C), in the given units (the paper uses mm and deg).
Vector6 pose_vector(const Transform& pose, const Units& units);
/// Transform from the paper's pose vector in the given units.
Transform transform_from_pose_vector(const Vector6& x, const Units& units);

/// The paper's forward-difference Jacobian (eq. 5) of the pose vector X = (x, y, z, A, B, C) in
/// `units`, with a step of `step` in the joint's unit of `units` (default 0.01, as in the paper).
/// Euler-angle differences are wrapped to (-180, 180] deg. Column c = (f(q + step e_c) - f(q)) / step,
/// i.e. dX per joint unit. Returns X at q.
Vector6 paper_jacobian(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, const Units& units, double step,
                       Jacobian& jacobian);

}  // namespace dhik
