#include <algorithm>
#include <array>
#include <limits>
#include <numbers>

#include "dhik/random.hpp"
#include "ik_common.hpp"
#include "kinematics_detail.hpp"
#include "lm_internal.hpp"
#include "restart_policy.hpp"

namespace dhik {

LmSolver::LmSolver(LmOptions options) : options_(options) {}

namespace {

using detail::AttemptEnd;
using detail::AttemptResult;
using detail::Clock;

/// What an attempt needs besides the workspace; shared by serial and racing solves.
struct LmProblem {
  const Robot& robot;
  const IkRequest& request;
  const LmOptions& options;
  Vector6 sqrt_w;
  bool weighted;   ///< some weight differs from 1
  bool redundant;  ///< more joints than task components with a weight (the held one not counted)
  int held = -1;   ///< the joint held at held_value (its bounds collapse there), or -1
  double held_value = 0;
};

inline Vector6 weighted_error(const LmProblem& p, const Transform& pose) {
  return p.sqrt_w.cwiseProduct(twist_error(p.request.target, pose));
}

inline bool converged(const LmProblem& p, const Vector6& ew) {
  // Undo the weights for the tolerance check: tolerances are on the true components.
  Vector6 e;
  for (int i = 0; i < 6; ++i) e[i] = p.sqrt_w[i] > 0 ? ew[i] / p.sqrt_w[i] : 0.0;
  const auto m = detail::masked_error(e, p.request.weights);
  return m.position <= p.request.position_tolerance && m.orientation <= p.request.orientation_tolerance;
}

/// Cholesky factor of a symmetric positive definite 6 x 6 matrix, in place (lower triangle read
/// and written), with the inverses of the diagonal kept so that solves multiply, not divide.
/// Hand-written because Eigen's general LLT took a quarter of a solve's time at this size.
/// Returns false when A is not numerically positive definite.
inline bool cholesky_factor6(Eigen::Matrix<double, 6, 6>& a, Vector6& inv_diag) {
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double d = a(j, j);
    for (int k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > 0)) return false;
    const double inv = 1.0 / std::sqrt(d);
    inv_diag[j] = inv;
    for (int i = j + 1; i < 6; ++i) {
      double v = a(i, j);
      for (int k = 0; k < j; ++k) v -= a(i, k) * a(j, k);
      a(i, j) = v * inv;
    }
  }
  return true;
}

/// Solves L L^T x = b with the factor of cholesky_factor6; x holds b on entry.
inline void cholesky_solve6(const Eigen::Matrix<double, 6, 6>& l, const Vector6& inv_diag, Vector6& x) {
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {  // L y = b
    double v = x[i];
    for (int k = 0; k < i; ++k) v -= l(i, k) * x[k];
    x[i] = v * inv_diag[i];
  }
#pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {  // L^T x = y
    double v = x[i];
    for (int k = i + 1; k < 6; ++k) v -= l(k, i) * x[k];
    x[i] = v * inv_diag[i];
  }
}

/// One damped step: dq = Jw^T (Jw Jw^T + lambda I)^-1 ew. Joints resting on a bound whose step would
/// push them further out are frozen (their column dropped) and the step is solved once more without
/// them; what is still outward after that is clamped by the projection that follows.
/// Jw Jw^T is accumulated column by column in fixed-size 6 x 6 arithmetic, which vectorises.
///
/// With centring > 0 (a redundant task) the step also moves in the (damped) null space of Jw towards
/// the middle of the limits: dq += z - Jw^T (Jw Jw^T + lambda I)^-1 Jw z, z_k = -centring * (q_k -
/// mid_k) * scale_k. That is the minimiser of |Jw dq - ew|^2 + lambda |dq - z|^2.
///
/// A held joint (`held` >= 0) is frozen from the start.
inline void damped_step(const Jacobian& jac, const Vector6& sqrt_w, bool weighted, const Vector6& ew, double lambda,
                        const IkWorkspace& ws, double centring, int held, JointVector& dq) {
  const Eigen::Index n = jac.cols();
  const JointVector &q = ws.q, &lower = ws.lower, &upper = ws.upper;
  std::array<bool, kMaxJoints> frozen{};
  if (held >= 0) frozen[static_cast<std::size_t>(held)] = true;
  dq.resize(n);
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Identity() * lambda;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (frozen[static_cast<std::size_t>(k)]) continue;
      const Vector6 c = weighted ? Vector6(sqrt_w.cwiseProduct(jac.col(k))) : Vector6(jac.col(k));
      a.noalias() += c * c.transpose();
    }
    Vector6 inv_diag;
    if (!cholesky_factor6(a, inv_diag)) {
      dq.setZero();
      return;
    }
    Vector6 y = ew;
    cholesky_solve6(a, inv_diag, y);
    if (weighted) y = y.cwiseProduct(sqrt_w);
    bool more = false;
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      dq[k] = frozen[kk] ? 0.0 : jac.col(k).dot(y);
      const bool outward = (q[k] <= lower[k] && dq[k] < 0) || (q[k] >= upper[k] && dq[k] > 0);
      if (outward && !frozen[kk]) {
        frozen[kk] = true;
        more = true;
      }
    }
    if (more) continue;
    if (centring > 0) {
      JointVector z(n);  // fixed capacity: no allocation
      Vector6 u = Vector6::Zero();
      for (Eigen::Index k = 0; k < n; ++k) {
        z[k] = frozen[static_cast<std::size_t>(k)] ? 0.0 : -centring * (q[k] - ws.mid[k]) * ws.centring_scale[k];
        u += jac.col(k) * z[k];
      }
      if (weighted) u = u.cwiseProduct(sqrt_w);
      cholesky_solve6(a, inv_diag, u);
      if (weighted) u = u.cwiseProduct(sqrt_w);
      for (Eigen::Index k = 0; k < n; ++k)
        if (!frozen[static_cast<std::size_t>(k)]) dq[k] += z[k] - jac.col(k).dot(u);
    }
    return;
  }
}

/// Runs Levenberg-Marquardt from ws.q; leaves the final configuration in ws.q.
AttemptResult run_attempt(const LmProblem& p, IkWorkspace& ws, int max_iterations, std::vector<TraceRow>* trace,
                          int trace_offset, int attempt, const detail::StopSignal& stop) {
  const LmOptions& o = p.options;
  Jacobian& jac_trial = ws.jacobian_trial;
  detail::project(ws.q, ws.lower, ws.upper);
  Transform pose = detail::fk_jacobian_unchecked(p.robot, ws.q, ws.jacobian);
  Vector6 ew = weighted_error(p, pose);
  double e2 = ew.squaredNorm();
  if (!std::isfinite(e2)) return {AttemptEnd::non_finite, 0, e2};
  double c = o.damping_initial;  // damping multiplier: lambda = c * |e|^2 + bias
  // Progress is judged on the position and the rotation apart: one stuck at a large value (an
  // unreachable orientation) must not hide that the other still converges.
  double p2_ref = ew.head<3>().squaredNorm(), r2_ref = ew.tail<3>().squaredNorm();
  int since_progress = 0;
  int it = 0;
  for (; it < max_iterations; ++it) {
    if (converged(p, ew)) return {AttemptEnd::converged, it, e2};
    if ((it & 3) == 3 && stop.should_stop(attempt)) return {AttemptEnd::out_of_budget, it, e2};
    const double lambda = c * e2 + o.damping_bias;
    // Centring: only in the first attempt (later starts are spread on purpose), scaled down with the
    // error (it must not hold the last digits back) and with the damping (rejected steps shrink it).
    const double centring = attempt == 0 && p.redundant
                                ? o.centring * std::min(1.0, std::sqrt(e2)) * std::min(1.0, o.damping_initial / c)
                                : 0.0;
    damped_step(ws.jacobian, p.sqrt_w, p.weighted, ew, lambda, ws, centring, p.held, ws.step);
    ws.q_trial = ws.q + ws.step;
    detail::project(ws.q_trial, ws.lower, ws.upper);
    const Transform pose_trial = detail::fk_jacobian_unchecked(p.robot, ws.q_trial, jac_trial);
    const Vector6 ew_trial = weighted_error(p, pose_trial);
    const double e2_trial = ew_trial.squaredNorm();
    if (std::isfinite(e2_trial) && e2_trial < e2) {
      ws.q = ws.q_trial;
      std::swap(ws.jacobian, jac_trial);
      ew = ew_trial;
      e2 = e2_trial;
      c = std::max(c * o.damping_decrease, o.damping_min);
    } else {
      c = std::min(c * o.damping_increase, 1e12);
    }
    if (trace)
      trace->push_back({trace_offset + it + 1, ew.head<3>().norm(), ew.tail<3>().norm(), c * e2 + o.damping_bias});
    const double p2 = ew.head<3>().squaredNorm(), r2 = ew.tail<3>().squaredNorm();
    // A component already within its tolerance makes no progress that counts (its last digits
    // wander); the tolerances stand in for the weighted ones here.
    const double pt2 = p.request.position_tolerance * p.request.position_tolerance;
    const double rt2 = p.request.orientation_tolerance * p.request.orientation_tolerance;
    if ((p2_ref > pt2 && p2 < o.progress_ratio * p2_ref) || (r2_ref > rt2 && r2 < o.progress_ratio * r2_ref)) {
      p2_ref = std::min(p2_ref, p2);
      r2_ref = std::min(r2_ref, r2);
      since_progress = 0;
    } else if (++since_progress >= o.stall_iterations) {
      return {AttemptEnd::stalled, it + 1, e2};
    }
  }
  if (converged(p, ew)) return {AttemptEnd::converged, it, e2};
  return {AttemptEnd::iteration_cap, it, e2};
}

/// The start of attempt k: the seed (or the middle of the limits) first, then uniform draws; with
/// restart_near_start and a start given, draws around the start instead.
void attempt_start(const Robot& robot, const IkRequest& request, const LmOptions& options, int k, IkWorkspace& ws) {
  const auto n = static_cast<Eigen::Index>(robot.dof());
  const bool has_start = request.start.size() == n;
  if (options.restart_near_start && has_start && k > 0) {
    // Normal steps around the start, growing with k: 5 % of the half-range (pi for a continuous
    // joint) at attempt 1, the whole half-range from attempt 20 on. run_attempt projects into the limits.
    Rng rng(derive_seed(request.random_seed, static_cast<std::uint64_t>(k)));
    const double spread = std::min(1.0, 0.05 * k);
    ws.q = request.start;
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& lim = robot.joints()[static_cast<std::size_t>(i)].limits;
      const double half = lim ? 0.5 * (lim->upper - lim->lower) : std::numbers::pi;
      ws.q[i] += spread * half * rng.normal();
    }
    return;
  }
  // With a seed given, attempt 1 starts from the middle of the limits: a better generic start than
  // a random draw (it is what TRAC-IK's benchmark seeds with).
  if (k == 0 || (k == 1 && has_start)) {
    if (k == 0 && has_start) {
      ws.q = request.start;
    } else {
      mid_configuration(robot, ws.q);  // no allocation: ws.q has fixed capacity
    }
    return;
  }
  Rng rng(derive_seed(request.random_seed, static_cast<std::uint64_t>(k)));
  random_configuration(robot, rng, ws.q);
}

/// The joint bounds, and the middle and scale the centring pulls with; a held joint's bounds
/// collapse to its value (every start is projected there).
void prepare_bounds(const Robot& robot, int held, double held_value, IkWorkspace& ws) {
  detail::joint_bounds(robot, ws.lower, ws.upper);
  mid_configuration(robot, ws.mid);
  if (held >= 0) ws.lower[held] = ws.upper[held] = ws.mid[held] = held_value;
  const auto n = ws.lower.size();
  ws.centring_scale.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const bool continuous = std::isinf(ws.lower[k]);
    const bool prismatic = robot.joints()[static_cast<std::size_t>(k)].type == JointType::prismatic;
    const double half = 0.5 * (ws.upper[k] - ws.lower[k]);
    ws.centring_scale[k] = continuous || !(half > 0) ? 0.0 : prismatic ? 1.0 / std::numbers::pi : 1.0 / half;
  }
}

/// The held joint, or -1 where the robot lacks it or its value is not finite.
int valid_held(const Robot& robot, int held, double held_value) {
  return held >= 0 && held < static_cast<int>(robot.dof()) && std::isfinite(held_value) ? held : -1;
}

/// The problem; a held joint the robot lacks, or one with a value that is not finite, holds nothing.
LmProblem make_problem(const Robot& robot, const IkRequest& request, const LmOptions& options, int held = -1,
                       double held_value = 0) {
  held = valid_held(robot, held, held_value);
  const std::size_t moving = robot.dof() - (held >= 0 ? 1 : 0);
  return {robot,
          request,
          options,
          request.weights.cwiseSqrt(),
          (request.weights.array() != 1.0).any(),
          moving > static_cast<std::size_t>((request.weights.array() > 0.0).count()),
          held,
          held_value};
}

/// LM's calculator for the restart policy (src/restart_policy.hpp).
struct LmAttempts {
  const LmProblem& p;
  void prepare(IkWorkspace& ws) const { prepare_bounds(p.robot, p.held, p.held_value, ws); }
  void start(int k, IkWorkspace& ws) const { attempt_start(p.robot, p.request, p.options, k, ws); }
  AttemptResult run(int k, int cap, IkWorkspace& ws, std::vector<TraceRow>* trace, int trace_offset,
                    const detail::StopSignal& stop) const {
    return run_attempt(p, ws, cap, trace, trace_offset, k, stop);
  }
};

detail::RestartLimits restart_limits(const LmOptions& options, bool beyond, int max_attempts) {
  // Beyond the reach bound, four attempts are evidence enough.
  return {options.max_iterations_per_attempt, beyond ? std::min(4, max_attempts) : max_attempts};
}

}  // namespace

IkResult LmSolver::solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const {
  return detail::lm_solve_held(robot, request, ws, options_, -1, 0.0);
}

namespace detail {

IkResult lm_solve_held(const Robot& robot, const IkRequest& request, IkWorkspace& ws, const LmOptions& options,
                       int held, double held_value) {
  const auto start = Clock::now();
  IkResult result;
  // The options once per solve (a few comparisons), then the request.
  if (!accept_options(robot, request, options, result, start) || !accept_request(robot, request, ws, result, start))
    return result;
  const LmProblem p = make_problem(robot, request, options, held, held_value);
  const LmAttempts attempts{p};
  const bool beyond = beyond_reach(robot, request);
  const RestartLimits limits = restart_limits(options, beyond, std::numeric_limits<int>::max());
  const Deadline deadline = Deadline::after(start, request.time_budget_s);
  const int helpers = request.record_trace ? 0 : allowed_helpers(options.threads - 1, ws);
  if (helpers > 0)
    run_racing(robot, attempts, request, ws, limits, deadline, beyond, helpers,
               std::chrono::duration<double, std::micro>(options.race_after_us), options.deterministic, start, result);
  else
    run_serial(attempts, request, ws, limits, StopSignal{deadline}, beyond, result);
  finish_result(robot, request, result, start);
  return result;
}

IkResult lm_restarts(const Robot& robot, const IkRequest& request, IkWorkspace& ws, const LmOptions& options,
                     int max_attempts, ConvergedCallback on_converged, void* context, int held, double held_value) {
  const auto start = Clock::now();
  IkResult result;
  if (!accept_options(robot, request, options, result, start) || !accept_request(robot, request, ws, result, start))
    return result;
  const LmProblem p = make_problem(robot, request, options, held, held_value);
  const bool beyond = beyond_reach(robot, request);
  run_serial(LmAttempts{p}, request, ws, restart_limits(options, beyond, max_attempts),
             StopSignal{Deadline::after(start, request.time_budget_s)}, beyond, result,
             [&](int k, const IkWorkspace& w) { return on_converged(context, k, w); });
  finish_result(robot, request, result, start);
  return result;
}

}  // namespace detail
}  // namespace dhik
