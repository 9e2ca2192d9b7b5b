#pragma once
// LM's restarts for other parts of the library: solve_all collects the distinct solutions that
// many seeded attempts converge to.

#include "dhik/ik.hpp"

namespace dhik::detail {

/// LmSolver::solve with joint `held` (0-based; -1, or one the robot lacks: none) held at
/// `held_value` (finite): its bounds collapse to the value, so that every attempt starts there and
/// no step moves it. The result's within_limits says whether the value is within the joint's limits.
IkResult lm_solve_held(const Robot& robot, const IkRequest& request, IkWorkspace& ws, const LmOptions& options,
                       int held, double held_value);

/// Called with each converged attempt (its number and its workspace, q in ws.q); true stops the solve.
using ConvergedCallback = bool (*)(void* context, int attempt, const IkWorkspace& ws);

/// LmSolver's serial restarts (attempt 0 at the start, 1 at the middle of the limits, then seeded
/// draws) for at most max_attempts attempts within the request's budget, calling on_converged for
/// every converged attempt instead of stopping at the first. The result is the first converged q
/// (or the closest found), with the iterations and attempts of the whole run.
/// Joint `held` (-1: none) is held at `held_value` as in lm_solve_held.
IkResult lm_restarts(const Robot& robot, const IkRequest& request, IkWorkspace& ws, const LmOptions& options,
                     int max_attempts, ConvergedCallback on_converged, void* context, int held = -1,
                     double held_value = 0);

}  // namespace dhik::detail
