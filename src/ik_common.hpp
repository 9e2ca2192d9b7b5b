#pragma once
/// Pieces shared by every solver: request checks, joint bounds, results, time.

#include <chrono>
#include <cmath>

#include "dhik/ik.hpp"
#include "kinematics_detail.hpp"

namespace dhik::detail {

using Clock = std::chrono::steady_clock;

/// Tolerances a request (or a path) may take: finite and > 0.
inline bool valid_tolerances(double position, double orientation) noexcept {
  return position > 0 && orientation > 0 && std::isfinite(position) && std::isfinite(orientation);
}

/// Task weights a request (or a path) may take: finite, in [0, 1e12] (larger squares overflow), at
/// least one > 0.
inline bool valid_weights(const Vector6& w) noexcept {
  return w.allFinite() && !(w.array() < 0).any() && w.maxCoeff() > 0 && w.maxCoeff() <= 1e12;
}

inline double elapsed_us(Clock::time_point since) {
  return std::chrono::duration<double, std::micro>(Clock::now() - since).count();
}

/// A budget beyond this (about 31 years) is none: the clock's ticks (int64 nanoseconds) hold
/// about 292 years, and an infinite or 1e300 s budget overflowed them into a deadline long past.
inline constexpr double kLongestBudget = 1e9;

/// A deadline that costs nothing when there is none.
struct Deadline {
  Clock::time_point at;
  bool active = false;
  static Deadline after(Clock::time_point start, double seconds) {
    Deadline d;
    d.active = seconds > 0 && seconds <= kLongestBudget;
    if (d.active) d.at = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    return d;
  }
  [[nodiscard]] bool passed() const { return active && Clock::now() >= at; }
};

/// What is wrong with a request (or its workspace) for this robot, with a message naming the sizes
/// in `message` (at least 160 characters); InputError::none when it can be solved as given.
InputError validate_request(const Robot& robot, const IkRequest& request, const IkWorkspace& ws, char* message,
                            std::size_t size) noexcept;

/// What is wrong with a solver's options, with a message naming the field (after `prefix`) and its
/// value, as validate_request's: InputError::options, or InputError::none. A few comparisons: solves
/// call them once each. ParallelOptions' include its PaperOptions (as "<prefix>paper.").
InputError validate_options(const LmOptions& options, char* message, std::size_t size,
                            const char* prefix = "LmOptions::") noexcept;
InputError validate_options(const PaperOptions& options, char* message, std::size_t size,
                            const char* prefix = "PaperOptions::") noexcept;
InputError validate_options(const ParallelOptions& options, char* message, std::size_t size,
                            const char* prefix = "ParallelOptions::") noexcept;
/// An optional value (a held joint's, an arm angle): finite, or NaN for none; infinity is refused.
InputError validate_value_or_none(double value, char* message, std::size_t size, const char* prefix,
                                  const char* name) noexcept;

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
    const PoseError e = pose_error(request.target, fk_unchecked(robot, result.q));
    result.position_error = e.position;
    result.orientation_error = e.orientation;
    result.within_limits = robot.within_limits(result.q, kWithinLimitsTolerance);
  }
  result.time_us = elapsed_us(start);
}

/// The answer to a malformed request: invalid_input with the reason, and q the start (when it is
/// usable) or the middle of the limits.
IkResult invalid_result(const Robot& robot, const IkRequest& request, InputError error, const char* message,
                        Clock::time_point start) noexcept;

/// Validates the request; on failure fills `out` with invalid_result and returns false.
[[gnu::always_inline]] inline bool accept_request(const Robot& robot, const IkRequest& request, const IkWorkspace& ws,
                                                  IkResult& out, Clock::time_point start) noexcept {
  char message[160];
  const InputError e = validate_request(robot, request, ws, message, sizeof message);
  if (e == InputError::none) return true;
  out = invalid_result(robot, request, e, message, start);
  return false;
}

/// Validates a solver's options (validate_options); on failure fills `out` with invalid_result and
/// returns false.
template <class Options>
bool accept_options(const Robot& robot, const IkRequest& request, const Options& options, IkResult& out,
                    Clock::time_point start) noexcept {
  char message[160];
  const InputError e = validate_options(options, message, sizeof message);
  if (e == InputError::none) [[likely]]
    return true;
  out = invalid_result(robot, request, e, message, start);
  return false;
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
