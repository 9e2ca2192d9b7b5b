#pragma once
// The kinematics without the argument checks, for the solvers, which validate a request once.

#include <array>

#include "dhik/kinematics.hpp"

namespace dhik::detail {

/// The task Jacobian's smallest singular value over its largest at q: its rows scaled by the square
/// roots of `weights` (a masked row left out), joint `held_joint`'s column zeroed (-1: none held).
/// 0 where the Jacobian is 0. From the eigenvalues of the rows' Gram matrix: resolved down to
/// ratios of about 1e-8. No allocation (fixed-size storage).
double task_singular_value_ratio(const Robot& robot, const Vector6& weights, const JointVector& q,
                                 int held_joint = -1) noexcept;
/// task_singular_value_ratio(...) < bound (or the Jacobian is 0), mostly decided by a Cholesky
/// factorisation: the eigenvalues only where it cannot tell.
bool task_singular_value_ratio_below(const Robot& robot, const Vector6& weights, const JointVector& q, double bound,
                                     int held_joint = -1) noexcept;

/// fk without the size check: q must have robot.dof() entries.
Transform fk_unchecked(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
/// fk from each row's cos(theta_i), sin(theta_i) and d_i, offsets included (the closed forms have
/// the cosines and sines of their angles already: no sincos). It keeps the chain of its last call
/// over the rows before the last three (at most kRows) and starts again at the first row that
/// differs: the closed forms' solutions come in runs that share all but their wrist joints (a
/// spherical wrist's two flips).
class FkCosSin {
 public:
  static constexpr std::size_t kRows = 4;
  Transform operator()(const Robot& robot, const double* ct, const double* st, const double* d) noexcept;

 private:
  std::size_t valid_ = 0;
  std::array<double, kRows> ct_, st_, d_;
  std::array<Eigen::Matrix3d, kRows> r_;
  std::array<Eigen::Vector3d, kRows> p_;
};
/// fk_jacobian without the size check.
Transform fk_jacobian_unchecked(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q,
                                Jacobian& jacobian) noexcept;
/// paper_jacobian without the size check.
Vector6 paper_jacobian_unchecked(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, const Units& units,
                                 double step, Jacobian& jacobian) noexcept;

}  // namespace dhik::detail
