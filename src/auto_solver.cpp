// AutoSolver: the closed form's solution nearest the start within the limits, else LM.
#include <cstdio>

#include "closed_form.hpp"
#include "lm_internal.hpp"

namespace dhik {

namespace {
InputError validate_auto_options(const AutoOptions& o, char* message, std::size_t size) noexcept;
}  // namespace

// The options are the solver's for good: checked here once (about 180 instructions, 2 % of a
// closed-form solve), and again in solve only to word the refusal.
AutoSolver::AutoSolver(AutoOptions options) : options_(options), lm_(options.lm) {
  char message[160];
  options_valid_ = validate_auto_options(options_, message, sizeof message) == InputError::none;
}

namespace {

/// The fallback where the closed form gave no solution within the limits (or does not apply, or
/// cannot hold the held joint). It holds what the caller asked to hold: a held joint stays at its
/// value (LM with that joint's bounds collapsed, at the value's copy nearest the start within its
/// limits); an arm angle, which LM cannot hold, has no solution within the limits once the closed
/// form, which gives every one, has none: unreachable, q the start. Out of line, so that the
/// closed form's path stays as it was.
[[gnu::noinline]] void fallback(const Robot& robot, const IkRequest& request, IkWorkspace& ws,
                                const detail::HeldRedundancy& held, const LmOptions& options, const LmSolver& lm,
                                bool closed_form_ran, detail::Clock::time_point start_time, IkResult& result) {
  const detail::ClosedFormModel& model = detail::closed_form_model(robot);
  if (closed_form_ran && held.locked_joint == -1) {  // nothing held (an arm angle answers below)
    // The nearest search found none: where the whole set is known complete and none of it is
    // within the limits, that is proof, and the answer is unreachable at once (LM spent its budget
    // on it, 5 ms by default, and said time_limit or unreachable). q: the start. Not where a joint
    // is held (a 7-DoF arm's joint 3 at the start's value by default): the set is then the held
    // value's, and LM, free to move that joint, may still reach the target.
    JointVector& start = ws.mid;
    detail::request_start(robot, request, start);
    detail::BaseSolutions bases;
    if (detail::closed_form_solutions(robot, model, request, start, held.locked_joint, held.locked_value, bases) &&
        !bases.doubtful) {
      // Not where a solution is singular: near it a continuum may hold solutions within the
      // limits that the set's one point misses (a Stanford-type arm, its wrist centre 1e-6 m from
      // axis 2, the target's joint 2 on its lower limit, 0.011: the set's joint 2 at 0).
      bool within = false, singular = false;
      for (int b = 0; b < bases.count && !within; ++b) {
        const detail::BaseSolution& base = bases.items[static_cast<std::size_t>(b)];
        within = detail::copies_within(robot, base.q);
        singular = singular || base.singular;
      }
      if (!within && !singular) {
        result.status = IkStatus::unreachable;
        result.q = start;
        result.attempts = 1;
        detail::finish_result(robot, request, result, start_time);
        return;
      }
    }
  }
  if (held.locked_joint == detail::kArmAngle || held.numerical_joint >= 0) {
    JointVector& start = ws.mid;  // workspace buffers: no allocation
    detail::request_start(robot, request, start);
    if (held.locked_joint == detail::kArmAngle) {
      if (model.arm.ok && detail::closed_form_applies(model, request.weights)) {
        result.status = IkStatus::unreachable;
        result.q = start;
        result.attempts = 1;
        detail::finish_result(robot, request, result, start_time);
        return;
      }
    } else {
      const int j = held.numerical_joint;
      const double value = detail::lm_held_value(robot, j, held.locked_value, start[j]);
      result = detail::lm_solve_held(robot, request, ws, options, j, value);  // overwrites ws.mid
      if (result.ok() && !result.within_limits) result.status = IkStatus::unreachable;
      result.time_us = detail::elapsed_us(start_time);
      return;
    }
  }
  result = lm.solve(robot, request, ws);
  result.time_us = detail::elapsed_us(start_time);
}

/// What is wrong with AutoSolver's options (as detail::validate_options'): InputError::options, or none.
InputError validate_auto_options(const AutoOptions& o, char* message, std::size_t size) noexcept {
  return detail::validate_redundancy_options(o, "AutoOptions::", "AutoOptions::lm.", message, size);
}

}  // namespace

IkResult AutoSolver::solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const {
  const auto start_time = detail::Clock::now();
  char message[160];
  // Every refusal is LM's: invalid_result, q the start (where usable) or the middle of the limits.
  if (!options_valid_) [[unlikely]] {
    const InputError e = validate_auto_options(options_, message, sizeof message);
    return detail::invalid_result(robot, request, e, message, start_time);
  }
  IkResult result;
  if (!detail::accept_request(robot, request, ws, result, start_time)) return result;
  const detail::ClosedFormModel& model = detail::closed_form_model(robot);
  const detail::HeldRedundancy held = detail::held_redundancy(robot, model.kind, options_, message, sizeof message);
  if (!held.valid) return detail::invalid_result(robot, request, InputError::held_joint, message, start_time);
  const bool closed_form =
      detail::closed_form_holds(model.kind, held) && detail::closed_form_applies(model, request.weights);
  if (closed_form) {
    JointVector& start = ws.mid;  // workspace buffers: no allocation
    detail::request_start(robot, request, start);
    PoseError errors;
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
  fallback(robot, request, ws, held, options_.lm, lm_, closed_form, start_time, result);
  return result;
}

}  // namespace dhik
