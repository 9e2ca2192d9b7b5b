// What every solver shares: statuses, request validation, workspaces, invalid results.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <limits>

#include "ik_common.hpp"

namespace dhik {

const char* to_string(IkStatus status) noexcept {
  switch (status) {
    case IkStatus::converged:
      return "converged";
    case IkStatus::iteration_limit:
      return "iteration_limit";
    case IkStatus::time_limit:
      return "time_limit";
    case IkStatus::unreachable:
      return "unreachable";
    case IkStatus::non_finite:
      return "non_finite";
    case IkStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

const char* to_string(InputError error) noexcept {
  switch (error) {
    case InputError::none:
      return "none";
    case InputError::workspace:
      return "workspace";
    case InputError::start_size:
      return "start_size";
    case InputError::start_not_finite:
      return "start_not_finite";
    case InputError::target_not_finite:
      return "target_not_finite";
    case InputError::target_not_rotation:
      return "target_not_rotation";
    case InputError::target_too_far:
      return "target_too_far";
    case InputError::tolerance:
      return "tolerance";
    case InputError::weights:
      return "weights";
    case InputError::budget:
      return "budget";
    case InputError::held_joint:
      return "held_joint";
    case InputError::options:
      return "options";
  }
  return "unknown";
}

void IkResult::set_invalid(InputError error, std::string_view text) noexcept {
  status = IkStatus::invalid_input;
  input_error = error;
  const std::size_t n = std::min(text.size(), message_.size() - 1);
  std::memcpy(message_.data(), text.data(), n);
  message_[n] = '\0';
}

IkWorkspace::IkWorkspace(const Robot& robot) : dof_(robot.dof()), fingerprint_(robot.fingerprint()) {
  const auto n = static_cast<Eigen::Index>(robot.dof());
  jacobian.resize(6, n);
  jacobian_trial.resize(6, n);
  for (JointVector* v : {&q, &q_trial, &q_best, &step, &lower, &upper, &mid, &centring_scale}) v->setZero(n);
}

IkResult Solver::solve(const Robot& robot, const IkRequest& request) const {
  IkWorkspace ws(robot);
  return solve(robot, request, ws);
}

namespace detail {

InputError validate_request(const Robot& robot, const IkRequest& r, const IkWorkspace& ws, char* message,
                            std::size_t size) noexcept {
  auto fail = [&](InputError e, const char* text) {
    std::snprintf(message, size, "%s", text);
    return e;
  };
  if (!ws.fits(robot)) {
    std::snprintf(message, size,
                  "the workspace was made for another robot (%zu joints) than the one given (%zu joints)", ws.dof(),
                  robot.dof());
    return InputError::workspace;
  }
  const auto n = static_cast<Eigen::Index>(robot.dof());
  if (r.start.size() != 0 && r.start.size() != n) {
    std::snprintf(message, size, "start has %td entries, the robot has %td joints (give one per joint, or none)",
                  r.start.size(), n);
    return InputError::start_size;
  }
  if (!r.start.allFinite()) return fail(InputError::start_not_finite, "start holds a NaN or an infinity");
  const auto& m = r.target.matrix();
  if (!m.allFinite()) return fail(InputError::target_not_finite, "the target holds a NaN or an infinity");
  if (r.target.translation().cwiseAbs().maxCoeff() > kFarthestTarget)
    return fail(InputError::target_too_far, "the target is more than 1e9 m away");
  const double orth = (r.target.linear().transpose() * r.target.linear() - Eigen::Matrix3d::Identity()).norm();
  if (!(orth < 1e-6) || !(r.target.linear().determinant() > 0)) {
    std::snprintf(message, size,
                  "the target's rotation is not a rotation (|R^T R - I| = %.3g, det = %.3g; need < 1e-6 and > 0)", orth,
                  r.target.linear().determinant());
    return InputError::target_not_rotation;
  }
  if (!valid_tolerances(r.position_tolerance, r.orientation_tolerance)) {
    std::snprintf(message, size, "tolerances must be finite and > 0 (position %.3g m, orientation %.3g rad)",
                  r.position_tolerance, r.orientation_tolerance);
    return InputError::tolerance;
  }
  // Weights whose squares overflow are typing errors too.
  if (!valid_weights(r.weights))
    return fail(InputError::weights, "weights must be finite, in [0, 1e12], and at least one > 0");
  if (r.max_iterations < 0) {
    std::snprintf(message, size, "max_iterations must be >= 0, got %d", r.max_iterations);
    return InputError::budget;
  }
  if (std::isnan(r.time_budget_s)) return fail(InputError::budget, "the time budget must be a number, not NaN");
  return InputError::none;
}

namespace {

/// A real option: finite, above lo (or at it, where lo is allowed) and at most hi.
bool in_range(double v, double lo, bool lo_allowed, double hi) noexcept {
  return std::isfinite(v) && (lo_allowed ? v >= lo : v > lo) && v <= hi;
}

InputError bad_real(char* message, std::size_t size, const char* prefix, const char* name, double value,
                    const char* rule) noexcept {
  std::snprintf(message, size, "%s%s must be %s, got %g", prefix, name, rule, value);
  return InputError::options;
}

InputError bad_int(char* message, std::size_t size, const char* prefix, const char* name, int value,
                   const char* rule) noexcept {
  std::snprintf(message, size, "%s%s must be %s, got %d", prefix, name, rule, value);
  return InputError::options;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// Each option in its order in the struct; the first one out of range is named.
InputError validate_options(const LmOptions& o, char* message, std::size_t size, const char* prefix) noexcept {
  if (o.max_iterations_per_attempt < 1)
    return bad_int(message, size, prefix, "max_iterations_per_attempt", o.max_iterations_per_attempt, ">= 1");
  if (!in_range(o.damping_initial, 0, false, kInf))
    return bad_real(message, size, prefix, "damping_initial", o.damping_initial, "finite and > 0");
  if (!in_range(o.damping_min, 0, false, kInf))
    return bad_real(message, size, prefix, "damping_min", o.damping_min, "finite and > 0");
  if (!in_range(o.damping_decrease, 0, false, 1))
    return bad_real(message, size, prefix, "damping_decrease", o.damping_decrease, "in (0, 1]");
  if (!in_range(o.damping_increase, 1, true, kInf))
    return bad_real(message, size, prefix, "damping_increase", o.damping_increase, "finite and >= 1");
  if (!in_range(o.damping_bias, 0, true, kInf))
    return bad_real(message, size, prefix, "damping_bias", o.damping_bias, "finite and >= 0");
  if (o.stall_iterations < 1) return bad_int(message, size, prefix, "stall_iterations", o.stall_iterations, ">= 1");
  if (!in_range(o.progress_ratio, 0, false, 1))
    return bad_real(message, size, prefix, "progress_ratio", o.progress_ratio, "in (0, 1]");
  if (!in_range(o.centring, 0, true, kInf))
    return bad_real(message, size, prefix, "centring", o.centring, "finite and >= 0");
  if (o.threads < 1) return bad_int(message, size, prefix, "threads", o.threads, ">= 1");
  if (!in_range(o.race_after_us, 0, true, kInf))
    return bad_real(message, size, prefix, "race_after_us", o.race_after_us, "finite and >= 0");
  return InputError::none;
}

InputError validate_options(const PaperOptions& o, char* message, std::size_t size, const char* prefix) noexcept {
  if (!in_range(o.fd_step, 0, false, kInf))
    return bad_real(message, size, prefix, "fd_step", o.fd_step, "finite and > 0");
  if (o.attenuation != Attenuation::constant && o.attenuation != Attenuation::exponential &&
      o.attenuation != Attenuation::error_ratio)
    return bad_int(message, size, prefix, "attenuation", static_cast<int>(o.attenuation),
                   "an Attenuation (0 constant, 1 exponential, 2 error_ratio)");
  if (!in_range(o.alpha_min, 0, false, 1))
    return bad_real(message, size, prefix, "alpha_min", o.alpha_min, "in (0, 1]");
  if (!in_range(o.decay, 0, false, 1)) return bad_real(message, size, prefix, "decay", o.decay, "in (0, 1]");
  if (!in_range(o.pose_vector_tolerance, 0, true, kInf))
    return bad_real(message, size, prefix, "pose_vector_tolerance", o.pose_vector_tolerance, "finite and >= 0");
  if (o.stall_iterations < 1) return bad_int(message, size, prefix, "stall_iterations", o.stall_iterations, ">= 1");
  return InputError::none;
}

InputError validate_options(const ParallelOptions& o, char* message, std::size_t size, const char* prefix) noexcept {
  if (o.candidates < 1) return bad_int(message, size, prefix, "candidates", o.candidates, ">= 1");
  if (!in_range(o.sigma, 0, true, kInf)) return bad_real(message, size, prefix, "sigma", o.sigma, "finite and >= 0");
  if (o.threads < 1) return bad_int(message, size, prefix, "threads", o.threads, ">= 1");
  char paper_prefix[64];
  std::snprintf(paper_prefix, sizeof paper_prefix, "%spaper.", prefix);
  return validate_options(o.paper, message, size, paper_prefix);
}

InputError validate_value_or_none(double value, char* message, std::size_t size, const char* prefix,
                                  const char* name) noexcept {
  if (std::isnan(value) || std::isfinite(value)) return InputError::none;
  return bad_real(message, size, prefix, name, value, "finite, or NaN for none");
}

IkResult invalid_result(const Robot& robot, const IkRequest& request, InputError error, const char* message,
                        Clock::time_point start) noexcept {
  IkResult r;
  const auto n = static_cast<Eigen::Index>(robot.dof());
  if (request.start.size() == n && request.start.allFinite())
    r.q = request.start;
  else
    mid_configuration(robot, r.q);
  if (error != InputError::workspace) finish_result(robot, request, r, start);
  r.time_us = elapsed_us(start);
  r.set_invalid(error, message);
  return r;
}

}  // namespace detail
}  // namespace dhik
