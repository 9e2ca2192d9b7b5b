#pragma once
/// Pieces shared by every solver: request checks, joint bounds, results, time.

#include <chrono>
#include <cmath>

#include "dhik/ik.hpp"

namespace dhik::detail {

using Clock = std::chrono::steady_clock;

inline double elapsed_us(Clock::time_point since) {
  return std::chrono::duration<double, std::micro>(Clock::now() - since).count();
}

/// A deadline that costs nothing when there is none.
struct Deadline {
  Clock::time_point at;
  bool active = false;
  static Deadline after(Clock::time_point start, double seconds) {
    Deadline d;
    d.active = seconds > 0;
    if (d.active) d.at = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    return d;
  }
  [[nodiscard]] bool passed() const { return active && Clock::now() >= at; }
};

/// Checks a request against a robot. Returns false when it cannot be solved as given.
inline bool request_is_valid(const Robot& robot, const IkRequest& r) {
  const auto& m = r.target.matrix();
  if (!m.allFinite()) return false;
  if (!(r.position_tolerance > 0) || !(r.orientation_tolerance > 0)) return false;
  if (!std::isfinite(r.position_tolerance) || !std::isfinite(r.orientation_tolerance)) return false;
  if (!r.weights.allFinite() || (r.weights.array() < 0).any() || r.weights.maxCoeff() <= 0) return false;
  if (r.seed.size() != 0 && (static_cast<std::size_t>(r.seed.size()) != robot.dof() || !r.seed.allFinite()))
    return false;
  // Weights whose squares overflow, and targets farther than any robot file allows (1e4 m per
  // field), are typing errors, not requests.
  if (r.weights.maxCoeff() > 1e12) return false;
  if (r.target.translation().cwiseAbs().maxCoeff() > 1e9) return false;
  if (r.max_iterations < 0 || std::isnan(r.time_budget_s)) return false;
  const double orth = (r.target.linear().transpose() * r.target.linear() - Eigen::Matrix3d::Identity()).norm();
  return orth < 1e-6 && r.target.linear().determinant() > 0;  // a rotation, not a reflection
}

/// Joint bounds for the solvers: the limits, or +-infinity for continuous joints.
inline void joint_bounds(const Robot& robot, JointVector& lower, JointVector& upper) {
  const auto n = static_cast<Eigen::Index>(robot.dof());
  lower.resize(n);
  upper.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& lim = robot.joints()[static_cast<std::size_t>(i)].limits;
    lower[i] = lim ? lim->lower : -INFINITY;
    upper[i] = lim ? lim->upper : INFINITY;
  }
}

/// Puts q back into the joint space: clamped into the limits, continuous joints wrapped.
inline void project(JointVector& q, const JointVector& lower, const JointVector& upper) {
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (std::isinf(lower[i]))
      q[i] = wrap_angle(q[i]);
    else
      q[i] = std::clamp(q[i], lower[i], upper[i]);
  }
}

/// Fills the errors and the time of a result from its q.
inline void finish_result(const Robot& robot, const IkRequest& request, IkResult& result, Clock::time_point start) {
  if (result.q.size() == static_cast<Eigen::Index>(robot.dof()) && result.q.allFinite()) {
    const PoseError e = pose_error(request.target, fk(robot, result.q));
    result.position_error = e.position;
    result.orientation_error = e.orientation;
    result.within_limits = robot.within_limits(result.q, 1e-12);
  }
  result.time_us = elapsed_us(start);
}

inline IkResult invalid_result(const Robot& robot, const IkRequest& request, Clock::time_point start) {
  IkResult r;
  r.status = IkStatus::invalid_input;
  r.q = request.seed.size() == static_cast<Eigen::Index>(robot.dof()) && request.seed.allFinite()
            ? request.seed
            : Eigen::VectorXd(robot.mid_configuration());
  finish_result(robot, request, r, start);
  return r;
}

/// Position and orientation errors of a twist error on the components that the weights select.
struct MaskedError {
  double position;
  double orientation;
};
inline MaskedError masked_error(const Vector6& e, const Vector6& weights) {
  double p = 0, o = 0;
  for (int i = 0; i < 3; ++i) {
    if (weights[i] > 0) p += e[i] * e[i];
    if (weights[i + 3] > 0) o += e[i + 3] * e[i + 3];
  }
  return {std::sqrt(p), std::sqrt(o)};
}

/// The target is farther from the base than the chain can reach.
/// Only the position components the weights select count: a masked axis may be anywhere.
inline bool beyond_reach(const Robot& robot, const IkRequest& request) {
  if (request.weights.head<3>().maxCoeff() <= 0) return false;
  const Eigen::Vector3d mask = (request.weights.head<3>().array() > 0).cast<double>();
  const double dist = (request.target.translation() - robot.base().translation()).cwiseProduct(mask).norm();
  return dist > robot.reach_bound() + request.position_tolerance;
}

}  // namespace dhik::detail
