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
    JointVector& start = ws.mid;  // a workspace buffer: no allocation
    detail::request_start(robot, request, start);
    detail::BaseSolutions bases;
    if (detail::closed_form_solutions(robot, model, request, start, options_.locked_joint, options_.locked_value,
                                      bases)) {
      // The nearest copy of each solution within the limits; the distance is a sum over joints,
      // so each joint's nearest copy makes the nearest combination.
      const auto n = static_cast<Eigen::Index>(robot.dof());
      double best = INFINITY;
      int best_b = -1;
      for (int b = 0; b < bases.count; ++b) {
        const detail::BaseSolution& s = bases.items[static_cast<std::size_t>(b)];
        if (s.position_error > request.position_tolerance || s.orientation_error > request.orientation_tolerance)
          continue;
        bool within = true;
        ws.q_trial.resize(n);
        for (Eigen::Index i = 0; i < n && within; ++i) {
          const detail::JointCopies c =
              detail::joint_copies(robot.joints()[static_cast<std::size_t>(i)], s.q[i], start[i]);
          within = c.within;
          ws.q_trial[i] = c.first + 2 * std::numbers::pi * c.nearest;
        }
        if (!within) continue;
        double d = 0;
        for (Eigen::Index i = 0; i < n; ++i) d += detail::distance_term(ws.q_trial[i], start[i]);
        if (d < best) {
          best = d;
          best_b = b;
          ws.q_best = ws.q_trial;
        }
      }
      if (best_b >= 0) {
        const detail::BaseSolution& s = bases.items[static_cast<std::size_t>(best_b)];
        result.status = IkStatus::converged;
        result.q = ws.q_best;  // a 2-pi copy of s.q: the same pose
        result.iterations = 0;
        result.attempts = 1;
        result.position_error = s.position_error;
        result.orientation_error = s.orientation_error;
        result.within_limits = true;  // within detail::kLimitTolerance
        result.time_us = detail::elapsed_us(start_time);
        return result;
      }
    }
  }
  result = lm_.solve(robot, request, ws);
  result.time_us = detail::elapsed_us(start_time);
  return result;
}

}  // namespace dhik
