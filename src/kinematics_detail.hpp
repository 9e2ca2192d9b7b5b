#pragma once
// The kinematics without the argument checks, for the solvers, which validate a request once.

#include "dhik/kinematics.hpp"

namespace dhik::detail {

/// fk without the size check: q must have robot.dof() entries.
Transform fk_unchecked(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
/// fk_jacobian without the size check.
Transform fk_jacobian_unchecked(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q,
                                Jacobian& jacobian) noexcept;
/// paper_jacobian without the size check.
Vector6 paper_jacobian_unchecked(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, const Units& units,
                                 double step, Jacobian& jacobian) noexcept;

}  // namespace dhik::detail
