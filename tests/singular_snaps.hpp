#pragma once
// Singular configurations that random ones seldom reach, made from a given configuration: the
// wrist centre moved onto axis 1, a joint moved to a minimum of the Jacobian's smallest singular
// value, two axes brought as near in line as the joint between them takes them. Shared by the
// property test of singular configurations (tests/test_analytic.cpp) and the analytic fuzzer
// (fuzz/fuzz_analytic.cpp), which make their targets there.

#include <Eigen/QR>
#include <algorithm>
#include <initializer_list>

#include "test_support.hpp"

namespace dhik::test {

/// x minimising f on [lo, hi] (golden section: a local minimum).
template <class F>
double golden_minimum(F&& f, double lo, double hi) {
  for (int i = 0; i < 120; ++i) {
    const double m1 = lo + 0.381966 * (hi - lo), m2 = lo + 0.618034 * (hi - lo);
    if (f(m1) < f(m2))
      hi = m2;
    else
      lo = m1;
  }
  return 0.5 * (lo + hi);
}

/// The wrist centre of any arm whose last three axes meet, at q (for any table, base and tool):
/// the point on those axes, from their Jacobian columns at the tool point (v_k + h_k x (w - p) = 0,
/// least squares).
inline Eigen::Vector3d wrist_point(const Robot& robot, const Eigen::VectorXd& q) {
  Jacobian j;
  const Transform t = fk_jacobian(robot, q, j);
  const Eigen::Index first = j.cols() - 3;
  Eigen::Matrix<double, 9, 3> a;
  Eigen::Matrix<double, 9, 1> b;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d h = j.block<3, 1>(3, first + k);
    a.block<3, 3>(3 * k, 0) << 0, -h.z(), h.y(), h.z(), 0, -h.x(), -h.y(), h.x(), 0;  // h x
    b.segment<3>(3 * k) = -j.block<3, 1>(0, first + k);
  }
  return t.translation() + a.colPivHouseholderQr().solve(b);
}

/// How far the wrist centre is from joint 0's axis (revolute): |h0 x (w - o0)|, from its Jacobian
/// column (the velocity joint 0 gives the wrist centre).
inline Eigen::Vector3d off_axis_0(const Robot& robot, const Eigen::VectorXd& q) {
  Jacobian j;
  const Transform t = fk_jacobian(robot, q, j);
  const Eigen::Vector3d w = wrist_point(robot, q);
  return j.block<3, 1>(0, 0) + j.block<3, 1>(3, 0).cross(w - t.translation());
}

/// Moves the joints `moved` of q (Gauss-Newton, steps clamped to 0.3) until the wrist centre lies
/// on axis 1 (joint 0 revolute); true where it came within 1e-12 of it, else q is left as it was
/// (an offset shoulder, say, keeps the wrist centre off axis 1).
inline bool snap_wrist_centre_onto_axis_0(const Robot& robot, std::initializer_list<Eigen::Index> moved,
                                          Eigen::VectorXd& q) {
  const Eigen::VectorXd given = q;
  const auto m = static_cast<Eigen::Index>(moved.size());
  for (int it = 0; it < 60; ++it) {
    const Eigen::Vector3d r = off_axis_0(robot, q);
    if (!r.allFinite()) break;
    if (r.norm() < 1e-15) break;
    Eigen::MatrixXd d(3, m);
    Eigen::Index c = 0;
    for (const Eigen::Index k : moved) {
      Eigen::VectorXd x = q;
      x[k] += 1e-7;
      d.col(c++) = (off_axis_0(robot, x) - r) / 1e-7;
    }
    const Eigen::VectorXd step = d.colPivHouseholderQr().solve(-r);
    c = 0;
    for (const Eigen::Index k : moved) q[k] += std::clamp(step[c++], -0.3, 0.3);
  }
  if (off_axis_0(robot, q).norm() < 1e-12) return true;
  q = given;
  return false;
}

/// Joint k of q moved within `span` of its value to a minimum of the Jacobian's smallest singular
/// value (the columns other than `held`): a crossing of the singular set (elbows, shoulders, wrists).
inline void snap_smallest_singular_value(const Robot& robot, Eigen::Index k, Eigen::VectorXd& q, int held = -1,
                                         double span = 1.0) {
  const Eigen::VectorXd base = q;
  q[k] = golden_minimum(
      [&](double v) {
        Eigen::VectorXd x = base;
        x[k] = v;
        return jacobian_singular_values(robot, x, held).smallest;
      },
      base[k] - span, base[k] + span);
}

/// Joint `middle` of q moved (within 1.6 of its value) to where the axes of joints middle - 1 and
/// middle + 1 come nearest in line: a wrist's axes 4 and 6 at joint 5, a spherical shoulder's 1
/// and 3 at joint 2.
inline void snap_axes_in_line(const Robot& robot, Eigen::Index middle, Eigen::VectorXd& q) {
  const Eigen::VectorXd base = q;
  q[middle] = golden_minimum(
      [&](double v) {
        Eigen::VectorXd x = base;
        x[middle] = v;
        Jacobian j;
        fk_jacobian(robot, x, j);
        return Eigen::Vector3d(j.block<3, 1>(3, middle - 1))
            .cross(Eigen::Vector3d(j.block<3, 1>(3, middle + 1)))
            .norm();
      },
      base[middle] - 1.6, base[middle] + 1.6);
}

}  // namespace dhik::test
