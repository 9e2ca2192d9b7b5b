// AutoSolver: the closed form's solution nearest the start within the limits, else LM.
#include "closed_form.hpp"

namespace dhik {

AutoSolver::AutoSolver(AutoOptions options) : options_(options), lm_(options.lm) {}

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
  result = lm_.solve(robot, request, ws);
  result.time_us = detail::elapsed_us(start_time);
  return result;
}

}  // namespace dhik
