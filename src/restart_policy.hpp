#pragma once
// The restart policy: how a solver's attempts (one start each) are sequenced, raced on helper
// threads, stopped, and turned into one IkResult. Kept apart from the calculators that run an
// attempt (as Ruckig keeps its calculators apart from the policy), so that any solver can use it:
// LmSolver for its restarts, solve_all for collecting the distinct solutions of many attempts.
//
// An Attempts type provides:
//   void prepare(IkWorkspace& ws) const;                 // per-workspace set-up (bounds, ...)
//   void start(int k, IkWorkspace& ws) const;            // attempt k's start into ws.q
//   AttemptResult run(int k, int cap, IkWorkspace& ws,   // runs attempt k from ws.q for at most
//                     std::vector<TraceRow>* trace,      //   cap iterations, leaving its final q in
//                     int trace_offset,                  //   ws.q; stops early when stop says so
//                     const StopSignal& stop) const;

#include <atomic>
#include <chrono>
#include <limits>
#include <mutex>
#include <vector>

#include "helper_pool.hpp"
#include "ik_common.hpp"

namespace dhik::detail {

/// How one attempt (one start) ended.
enum class AttemptEnd { converged, stalled, iteration_cap, out_of_budget, non_finite };

struct AttemptResult {
  AttemptEnd end;
  int iterations;
  double error2;  ///< weighted squared error of the final q
};

/// What an attempt checks every few iterations: the deadline, and in a race whether it can still
/// win. Racing: `winner` is the number of the winning attempt so far (INT_MAX: none); an attempt
/// stops when a lower-numbered one has won, or, when any_winner_stops, when any has.
struct StopSignal {
  Deadline deadline;
  const std::atomic<int>* winner = nullptr;
  bool any_winner_stops = false;

  /// Racing: whether attempt k can no longer win.
  [[nodiscard]] bool beaten(int k) const {
    if (!winner) return false;
    const int w = winner->load(std::memory_order_relaxed);
    return any_winner_stops ? w != std::numeric_limits<int>::max() : w < k;
  }
  [[nodiscard]] bool should_stop(int k) const { return deadline.passed() || beaten(k); }
};

/// Limits of a restart policy.
struct RestartLimits {
  int iterations_per_attempt = 30;
  int max_attempts = std::numeric_limits<int>::max();
};

/// Attempts that must stall (and none still be making progress) before a search the budget ended
/// calls the target unreachable. Two were taken as evidence: reachable panda targets whose 5 ms ran
/// out after 3 to 23 stalled attempts (a loaded machine) were called unreachable, 110 to 115 of
/// 200,000; with 32, 4 to 5 (some panda targets near the limits need hundreds of attempts: it is
/// evidence, not proof). An unreachable target's attempts stall within a few iterations each:
/// hundreds run in 5 ms.
inline constexpr int kStallEvidence = 32;

/// Unreachable needs evidence: the target is beyond reach, or no attempt was still making progress
/// and kStallEvidence attempts stalled at a local minimum (or every attempt allowed, at least two,
/// did: solve_all's restarts). Otherwise the budget that ended the search says so.
inline IkStatus final_status(bool all_stalled, int stalled, bool beyond, bool time_out, bool attempts_exhausted) {
  if (beyond || (all_stalled && (stalled >= kStallEvidence || (attempts_exhausted && stalled >= 2))))
    return IkStatus::unreachable;
  return time_out ? IkStatus::time_limit : IkStatus::iteration_limit;
}

/// Called with each converged attempt's number (its q in ws.q): return true to stop there (one
/// solution wanted), false to go on with the next attempt (collecting solutions).
struct StopAtFirst {
  constexpr bool operator()(int /*k*/, const IkWorkspace& /*ws*/) const noexcept { return true; }
};

/// Attempts 0, 1, 2, ... in the caller's thread until one converges (and on_converged says stop),
/// the attempts or the iteration budget run out, or the deadline passes. result.q is the converged
/// q, else the attempt with the lowest error; status, iterations and attempts are set, not the
/// errors or the time (finish_result does those).
/// Where no attempt ran (max_iterations 0, or no time): whether the start itself meets the
/// tolerances, by an attempt of 0 iterations from it (ws.q: the start, within the bounds). It was
/// `iteration_limit` even with the start on the target.
template <class Attempts>
bool start_converges(const Attempts& at, IkWorkspace& ws, const StopSignal& stop) {
  at.start(0, ws);
  return at.run(0, 0, ws, nullptr, 0, stop).end == AttemptEnd::converged;
}

template <class Attempts, class OnConverged = StopAtFirst>
void run_serial(const Attempts& at, const IkRequest& request, IkWorkspace& ws, const RestartLimits& limits,
                const StopSignal& stop, bool beyond, IkResult& result, OnConverged&& on_converged = {}) {
  std::vector<TraceRow>* trace = request.record_trace ? &result.trace : nullptr;
  at.prepare(ws);
  double best_e2 = INFINITY;
  bool all_stalled = true, time_out = false, done = false, any_converged = false;
  int iterations = 0, attempts = 0, stalled = 0, non_finite_in_a_row = 0;
  at.start(0, ws);  // the answer when no attempt runs (max_iterations = 0)
  ws.q_best = ws.q;
  while (!done && attempts < limits.max_attempts && iterations < request.max_iterations) {
    at.start(attempts, ws);
    const int cap = std::min(limits.iterations_per_attempt, request.max_iterations - iterations);
    const AttemptResult a = at.run(attempts, cap, ws, trace, iterations, stop);
    const int k = attempts++;
    // An attempt that fails at once still uses budget, so a request that is non-finite everywhere ends.
    iterations += std::max(a.iterations, 1);
    non_finite_in_a_row = a.end == AttemptEnd::non_finite ? non_finite_in_a_row + 1 : 0;
    if (non_finite_in_a_row >= 8) break;
    if (!any_converged && a.end != AttemptEnd::non_finite && a.error2 < best_e2) {
      best_e2 = a.error2;
      ws.q_best = ws.q;
    }
    // An attempt cut short by the overall budget says nothing about the target.
    if (a.end == AttemptEnd::iteration_cap && cap == limits.iterations_per_attempt) all_stalled = false;
    if (a.end == AttemptEnd::stalled) ++stalled;
    if (a.end == AttemptEnd::converged) {
      if (!any_converged) ws.q_best = ws.q;
      any_converged = true;
      result.status = IkStatus::converged;
      done = on_converged(k, static_cast<const IkWorkspace&>(ws));
    } else if (a.end == AttemptEnd::out_of_budget || stop.deadline.passed()) {
      time_out = true;
      break;
    }
    if (!done && any_converged && stop.deadline.passed()) break;
  }
  if (!any_converged && attempts == 0 && start_converges(at, ws, stop)) {
    result.status = IkStatus::converged;
    ws.q_best = ws.q;
    on_converged(0, static_cast<const IkWorkspace&>(ws));
  } else if (!any_converged) {
    if (attempts == 0)
      result.status = request.max_iterations == 0 ? IkStatus::iteration_limit : IkStatus::time_limit;
    else if (std::isinf(best_e2))
      result.status = IkStatus::non_finite;  // q_best: the start, finite
    else
      result.status = final_status(all_stalled, stalled, beyond, time_out, attempts >= limits.max_attempts);
  }
  result.q = ws.q_best;
  result.iterations = iterations;
  result.attempts = attempts;
}

/// Attempts raced on the caller's thread and `helpers` helper threads of the workspace's pool. The
/// caller runs alone for `race_after`, then offers the loop to the helpers; each thread takes the
/// next attempt number. Deterministic: the lowest-numbered converged attempt wins (attempts above it
/// stop, lower ones finish), so q depends on the seed only; otherwise the first to converge wins.
/// Sets result's status, q, iterations and attempts (begun, including those stopped by a winner).
template <class Attempts>
void run_racing(const Robot& robot, const Attempts& at, const IkRequest& request, IkWorkspace& ws,
                const RestartLimits& limits, Deadline deadline, bool beyond, int helpers,
                std::chrono::duration<double, std::micro> race_after, bool deterministic, Clock::time_point start,
                IkResult& result) {
  HelperPool& pool = helper_pool(robot, ws, helpers);
  std::atomic<int> next{0};
  std::atomic<int> winner{std::numeric_limits<int>::max()};
  std::atomic<int> iterations{0}, attempts_run{0};
  const StopSignal stop{deadline, &winner, !deterministic};
  std::mutex mutex;
  double best_e2 = INFINITY;
  int best_k = -1;
  bool all_stalled = true, time_out = false;
  int stalled = 0;
  JointVector best_q;
  mid_configuration(robot, best_q);

  // The caller and the helpers run the same loop. The caller hands it to the helpers once
  // race_after has passed, at the start of an attempt.
  void* self = nullptr;
  HelperPool::Job helper_job = nullptr;
  bool helpers_started = false;
  auto worker = [&](IkWorkspace& w, bool caller) {
    at.prepare(w);
    while (true) {
      if (caller && !helpers_started && Clock::now() - start >= race_after) {
        pool.offer(helper_job, self, helpers);
        helpers_started = true;
      }
      const int k = next.fetch_add(1);
      if (k >= limits.max_attempts || stop.beaten(k) || iterations.load() >= request.max_iterations) return;
      at.start(k, w);
      attempts_run.fetch_add(1);
      const int cap = std::min(limits.iterations_per_attempt, std::max(0, request.max_iterations - iterations.load()));
      const AttemptResult a = at.run(k, cap, w, nullptr, 0, stop);
      iterations.fetch_add(std::max(a.iterations, 1));  // an attempt that fails at once still uses budget
      std::lock_guard lock(mutex);
      if (a.end == AttemptEnd::converged) {
        if (k < winner.load()) {
          winner.store(k);
          best_q = w.q;
          best_k = k;
        }
      } else if (!stop.beaten(k)) {  // an attempt stopped because another won says nothing
        if (a.end == AttemptEnd::iteration_cap && cap == limits.iterations_per_attempt) all_stalled = false;
        if (a.end == AttemptEnd::stalled) ++stalled;
        if (a.end == AttemptEnd::out_of_budget) time_out = true;
        if (winner.load() == std::numeric_limits<int>::max() && a.end != AttemptEnd::non_finite &&
            (a.error2 < best_e2 || (a.error2 == best_e2 && k < best_k))) {
          best_e2 = a.error2;
          best_q = w.q;
          best_k = k;
        }
      }
      if (deadline.passed()) {
        time_out = true;
        return;
      }
    }
  };
  using Worker = decltype(worker);
  self = &worker;
  helper_job = [](void* context, IkWorkspace& hw) { (*static_cast<Worker*>(context))(hw, false); };
  worker(ws, true);
  if (helpers_started) pool.finish();

  const bool ok = winner.load() != std::numeric_limits<int>::max();
  if (attempts_run.load() == 0) {  // no budget for any attempt: the start is the answer, as in a serial solve
    const bool converged = start_converges(at, ws, stop);
    best_q = ws.q;
    result.status = converged                     ? IkStatus::converged
                    : request.max_iterations == 0 ? IkStatus::iteration_limit
                                                  : IkStatus::time_limit;
  } else {
    result.status = ok ? IkStatus::converged
                       : (best_k < 0 ? IkStatus::non_finite
                                     : final_status(all_stalled, stalled, beyond, time_out,
                                                    attempts_run.load() >= limits.max_attempts));
  }
  result.q = best_q;
  result.iterations = iterations.load();
  result.attempts = attempts_run.load();
}

}  // namespace dhik::detail
