#pragma once
/// Forward kinematics and Jacobians. Every function takes a Workspace that holds all buffers, so a
/// call allocates nothing once the workspace exists. One workspace per thread.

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

/// Buffers for one robot, one thread.
class Workspace {
 public:
  explicit Workspace(const Robot& robot);
  /// frames[i] = base_T_frame_i for i = 0..n (frame 0 is the base frame after the base transform,
  /// frame n the flange before the tool transform); filled by fk_frames and jacobian.
  std::vector<Transform> frames;
  std::size_t dof;
};

/// base_T_tool at q (q in SI: rad for revolute joints, m for prismatic ones). Allocation-free.
Transform fk(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q);
/// The same; the workspace is not used (FK needs none), the overload matches fk_frames and fk_jacobian.
Transform fk(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, Workspace& ws);
/// base_T_tool, and every joint frame into ws.frames.
Transform fk_frames(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, Workspace& ws);
/// base_T_tool and the geometric Jacobian at the tool point in one pass.
Transform fk_jacobian(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, Workspace& ws,
                      Jacobian& jacobian);

/// The paper's pose vector X = (x, y, z, A, B, C), in the given units (the paper uses mm and deg).
Vector6 pose_vector(const Transform& pose, const Units& units);
/// Transform from the paper's pose vector in the given units.
Transform transform_from_pose_vector(const Vector6& x, const Units& units);

/// The paper's forward-difference Jacobian (eq. 5) of the pose vector X = (x, y, z, A, B, C) in
/// `units`, with a step of `step` in the joint's unit of `units` (default 0.01, as in the paper).
/// Euler-angle differences are wrapped to (-180, 180] deg. Column c = (f(q + step e_c) - f(q)) / step,
/// i.e. dX per joint unit. Returns X at q.
Vector6 paper_jacobian(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, const Units& units, double step,
                       Workspace& ws, Jacobian& jacobian);

}  // namespace dhik
