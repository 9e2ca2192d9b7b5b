// AutoSolver: the closed form's solution nearest the start within the limits, else LM.
#include "closed_form.hpp"
#include "lm_internal.hpp"

namespace dhik {

AutoSolver::AutoSolver(AutoOptions options) : options_(options), lm_(options.lm) {}

namespace {

/// The fallback where the closed form gave no solution within the limits (or does not apply). It
/// holds what the caller asked to hold on a 7-DoF arm: a joint at a given value stays there (LM
/// with that joint's bounds collapsed); an arm angle, which LM cannot hold, has no solution within
/// the limits once the closed form, which gives every one, has none: unreachable, q the start.
/// Out of line, so that the closed form's path stays as it was.
[[gnu::noinline]] void fallback(const Robot& robot, const IkRequest& request, IkWorkspace& ws,
                                const AutoOptions& options, const LmSolver& lm, detail::Clock::time_point start_time,
                                IkResult& result) {
  const detail::ClosedFormModel& model = detail::closed_form_model(robot);
  if (model.kind == KinematicClass::spherical_shoulder_wrist) {
    JointVector& start = ws.mid;  // workspace buffers: no allocation
    detail::request_start(robot, request, start);
    if (std::isfinite(options.arm_angle) && model.arm.ok && detail::closed_form_applies(model, request.weights)) {
      result.status = IkStatus::unreachable;
      result.q = start;
      result.attempts = 1;
      detail::finish_result(robot, request, result, start_time);
      return;
    }
    const int j = options.locked_joint;
    if (!std::isfinite(options.arm_angle) && std::isfinite(options.locked_value) && j >= 0 &&
        j < static_cast<int>(robot.dof())) {
      double value = options.locked_value;  // a revolute joint's copy nearest the start within its limits
      detail::nearest_copy_general(robot.joints()[static_cast<std::size_t>(j)], options.locked_value, start[j], value);
      result = detail::lm_solve_held(robot, request, ws, options.lm, j, value);  // overwrites ws.mid
      if (result.ok() && !result.within_limits) result.status = IkStatus::unreachable;
      result.time_us = detail::elapsed_us(start_time);
      return;
    }
  }
  result = lm.solve(robot, request, ws);
  result.time_us = detail::elapsed_us(start_time);
}

}  // namespace

IkResult AutoSolver::solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const {
  const auto start_time = detail::Clock::now();
  IkResult result;
  if (!detail::accept_request(robot, request, ws, result, start_time)) return result;
  const detail::ClosedFormModel& model = detail::closed_form_model(robot);
  if (detail::closed_form_applies(model, request.weights)) {
    JointVector& start = ws.mid;  // workspace buffers: no allocation
    detail::request_start(robot, request, start);
    PoseError errors;
    const detail::HeldRedundancy held =
        detail::held_redundancy(options_.locked_joint, options_.locked_value, options_.arm_angle);
    if (detail::closed_form_nearest(robot, model, request, start, held.locked_joint, held.locked_value, ws.q_best,
                                    errors)) {
      result.status = IkStatus::converged;
      result.q = ws.q_best;
      result.iterations = 0;
      result.attempts = 1;
      result.position_error = errors.position;
      result.orientation_error = errors.orientation;
      result.within_limits = true;  // within detail::kLimitTolerance
      result.time_us = detail::elapsed_us(start_time);
      return result;
    }
  }
  fallback(robot, request, ws, options_, lm_, start_time, result);
  return result;
}

}  // namespace dhik
