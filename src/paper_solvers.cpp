// The seed paper's two methods (section III): Algorithm 1 (one finite-difference inverse Jacobian
// per step) and Algorithm 2 (m noisy Jacobians per step on worker threads, the closest kept).

#include <atomic>
#include <cstdio>
#include <exception>
#include <new>

#include "dhik/random.hpp"
#include "helper_pool.hpp"
#include "ik_common.hpp"
#include "kinematics_detail.hpp"

namespace dhik {

const char* to_string(Attenuation schedule) noexcept {
  switch (schedule) {
    case Attenuation::constant:
      return "constant";
    case Attenuation::exponential:
      return "exponential";
    case Attenuation::error_ratio:
      return "error_ratio";
  }
  return "unknown";
}

double select_closest(const Candidate& candidate, const IkRequest& /*request*/) { return candidate.pose_vector_error; }

JacobianSolver::JacobianSolver(PaperOptions options) : options_(options) {}
ParallelSolver::ParallelSolver(ParallelOptions options) : options_(std::move(options)) {}

namespace {

using detail::Clock;
using SquareMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, static_cast<int>(kMaxJoints),
                                   static_cast<int>(kMaxJoints)>;

/// X_final - X with the Euler-angle differences wrapped to a half-turn, in the pose vector's units.
Vector6 pose_vector_difference(const Vector6& target, const Vector6& x, const Units& units) {
  Vector6 d = target - x;
  const double to_si = units.angle_to_si();
  for (int k = 3; k < 6; ++k) d[k] = wrap_angle(d[k] * to_si) / to_si;
  return d;
}

/// dQ = J^-1 * v (n = 6), the left pseudo-inverse (n < 6) or the right one (n > 6): eq. 6. Where
/// the matrix is exactly singular, the minimum-norm least-squares solution is used instead.
void paper_inverse_step(const Jacobian& jac, const Vector6& v, JointVector& dq) {
  const auto n = jac.cols();
  if (n == 6) {
    const Eigen::Matrix<double, 6, 6> j6 = jac;
    const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(j6);
    dq = lu.solve(v);
  } else if (n < 6) {
    const SquareMatrix jtj = jac.transpose() * jac;
    dq = jtj.ldlt().solve(jac.transpose() * v);
  } else {
    const Eigen::Matrix<double, 6, 6> jjt = jac * jac.transpose();
    dq = jac.transpose() * jjt.ldlt().solve(v);
  }
  if (!dq.allFinite() || dq.squaredNorm() > 1e30) {
    const Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, static_cast<int>(kMaxJoints)> j = jac;
    dq = j.completeOrthogonalDecomposition().solve(v);
  }
}

/// State of one solve by either method.
struct PaperRun {
  const Robot& robot;
  const IkRequest& request;
  const PaperOptions& options;
  Units units;
  Vector6 x_final;
  double alpha = 1.0;
  double last_error = INFINITY;
  std::vector<TraceRow>* trace_rows = nullptr;  ///< the result's trace, when the request asks for one
  /// Set by a step that cannot go on (ParallelOptions::selection threw, or the candidates' buffers
  /// could not be allocated): the solve answers invalid_input with this message. `aborted_before`:
  /// the step moved nothing (the iteration is not counted).
  const char* abort_message = nullptr;
  bool aborted_before = false;

  PaperRun(const Robot& r, const IkRequest& q, const PaperOptions& o)
      : robot(r), request(q), options(o), units(o.units.value_or(r.units())), x_final(pose_vector(q.target, units)) {}

  /// alpha_t for iteration t, given the current pose-vector error.
  double attenuation(int t, double error) {
    switch (options.attenuation) {
      case Attenuation::constant:
        alpha = 1.0;
        break;
      case Attenuation::exponential:
        alpha = std::max(options.alpha_min, std::pow(options.decay, t));
        break;
      case Attenuation::error_ratio:
        if (error > last_error) alpha = std::max(options.alpha_min, alpha * 0.5);
        break;
    }
    last_error = error;
    return alpha;
  }

  /// The paper's stop test (|X - X_final| < eps_r) or, when eps_r is 0, the true errors.
  [[nodiscard]] bool done(const Transform& pose, double pose_vector_error) const {
    if (options.pose_vector_tolerance > 0) return pose_vector_error < options.pose_vector_tolerance;
    const PoseError e = pose_error(request.target, pose);
    return e.position <= request.position_tolerance && e.orientation <= request.orientation_tolerance;
  }

  /// Q_{t+1} = Q_t + dQ (dQ in the joint units of the pose vector), then back into the joint space.
  void apply(const JointVector& q, const JointVector& dq, const JointVector& lower, const JointVector& upper,
             JointVector& out) const {
    out = q;
    for (Eigen::Index i = 0; i < q.size(); ++i)
      out[i] += dq[i] * units.joint_to_si(robot.joints()[static_cast<std::size_t>(i)].type);
    detail::project(out, lower, upper);
  }

  void trace(int t, const Transform& pose) const {
    if (!trace_rows) return;
    const PoseError e = pose_error(request.target, pose);
    trace_rows->push_back({t, e.position, e.orientation, alpha});
  }
};

/// The loop both methods share: `step` moves ws.q one iteration and returns the new tool pose.
template <class Step>
IkResult paper_loop(const Robot& robot, const IkRequest& request, const PaperOptions& options, IkWorkspace& ws,
                    Step&& step) {
  const auto start = Clock::now();
  IkResult result;
  if (!detail::accept_options(robot, request, options, result, start) ||
      !detail::accept_request(robot, request, ws, result, start))
    return result;
  const auto n = static_cast<Eigen::Index>(robot.dof());
  PaperRun run(robot, request, options);
  if (request.record_trace) run.trace_rows = &result.trace;
  detail::joint_bounds(robot, ws.lower, ws.upper);
  if (!options.respect_limits) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (robot.joints()[static_cast<std::size_t>(i)].type != JointType::revolute) continue;
      ws.lower[i] = -INFINITY;  // wrapped, not clamped
      ws.upper[i] = INFINITY;
    }
  }
  if (request.start.size() == n)
    ws.q = request.start;
  else
    ws.q.setZero(n);  // the paper's "home", never printed: q = 0
  detail::project(ws.q, ws.lower, ws.upper);
  const auto deadline = detail::Deadline::after(start, request.time_budget_s);

  Transform pose = detail::fk_unchecked(robot, ws.q);
  Vector6 diff = pose_vector_difference(run.x_final, pose_vector(pose, run.units), run.units);
  double best = diff.norm();
  ws.q_best = ws.q;
  int since_best = 0, t = 0;
  result.status = IkStatus::iteration_limit;
  run.trace(0, pose);
  while (true) {
    const double err = diff.norm();
    if (!std::isfinite(err)) {
      result.status = IkStatus::non_finite;
      break;
    }
    if (run.done(pose, err)) {
      result.status = IkStatus::converged;
      ws.q_best = ws.q;
      break;
    }
    if (err < best * (1.0 - 1e-9)) {
      best = err;
      ws.q_best = ws.q;
      since_best = 0;
    } else if (++since_best >= options.stall_iterations) {
      result.status = IkStatus::unreachable;
      break;
    }
    if (t >= request.max_iterations) break;
    if (deadline.passed()) {
      result.status = IkStatus::time_limit;
      break;
    }
    const double alpha = run.attenuation(t, err);
    pose = step(run, diff * alpha, t);
    ++t;
    if (run.abort_message) {
      std::vector<TraceRow> trace = std::move(result.trace);
      result = detail::invalid_result(robot, request, InputError::options, run.abort_message, start);
      result.iterations = run.aborted_before ? t - 1 : t;
      result.attempts = 1;
      result.trace = std::move(trace);
      return result;
    }
    diff = pose_vector_difference(run.x_final, pose_vector(pose, run.units), run.units);
    run.trace(t, pose);
  }
  result.q = ws.q_best;  // converged: the final q; otherwise the closest one seen
  result.iterations = t;
  result.attempts = 1;
  detail::finish_result(robot, request, result, start);
  return result;
}

}  // namespace

IkResult JacobianSolver::solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const {
  return paper_loop(robot, request, options_, ws, [&](PaperRun& run, const Vector6& v, int) {
    detail::paper_jacobian_unchecked(robot, ws.q, run.units, options_.fd_step, ws.jacobian);  // eq. 5
    paper_inverse_step(ws.jacobian, v, ws.step);                                              // eq. 6
    run.apply(ws.q, ws.step, ws.lower, ws.upper, ws.q_trial);
    ws.q = ws.q_trial;
    return detail::fk_unchecked(robot, ws.q);
  });
}

IkResult ParallelSolver::solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const {
  {
    // Its own options first (paper_loop checks the paper's and the request), before any thread starts.
    char message[160];
    if (const InputError e = detail::validate_options(options_, message, sizeof message); e != InputError::none)
      return detail::invalid_result(robot, request, e, message, Clock::now());
  }
  const int m = options_.candidates;
  const int helpers = detail::allowed_helpers(std::min(options_.threads, m) - 1, ws);
  auto& slots = ws.candidates;
  detail::HelperPool* pool = nullptr;  // started at the first step: not for a refused request

  // Shared state of the current iteration, written by the caller's thread before the helpers are
  // offered the candidates and read by them until finish().
  const PaperRun* current = nullptr;
  Vector6 v = Vector6::Zero();
  int iteration = 0;
  std::atomic<int> next{0};
  const SelectionRule& select = options_.selection;

  // A selection rule that throws (on any thread) stops the solve: the first exception's message is
  // kept, the candidate scores infinity, and the iteration's end answers invalid_input. Nothing
  // escapes into a helper thread or to the caller.
  std::atomic<bool> selection_threw{false};
  char abort_text[160] = {};
  auto selection_failed = [&](int k, const char* what) noexcept {
    if (selection_threw.exchange(true, std::memory_order_acq_rel)) return;
    std::snprintf(abort_text, sizeof abort_text, "ParallelOptions::selection threw at iteration %d, candidate %d: %s",
                  iteration, k, what);
  };
  auto score = [&](const Candidate& cand) noexcept {
    if (!select) return select_closest(cand, request);
    try {
      return select(cand, request);
    } catch (const std::exception& e) {
      selection_failed(cand.index, e.what());
    } catch (...) {
      selection_failed(cand.index, "an exception that is no std::exception");
    }
    return static_cast<double>(INFINITY);
  };

  // Candidate k: J + N_k(0, Sigma_J) (eq. 7), its step (eq. 8), FK (eq. 9). The noise comes from
  // (seed, iteration, k) alone, so the result does not depend on the threads or on who takes k.
  auto evaluate = [&](int k) {
    const PaperRun& run = *current;
    Rng rng(derive_seed(derive_seed(request.random_seed, static_cast<std::uint64_t>(iteration)),
                        static_cast<std::uint64_t>(k)));
    const double rms = std::sqrt(ws.jacobian.squaredNorm() / static_cast<double>(ws.jacobian.size()));
    Jacobian jk = ws.jacobian;
    if (!(k == 0 && options_.keep_unperturbed))
      for (Eigen::Index c = 0; c < jk.cols(); ++c)
        for (Eigen::Index r = 0; r < 6; ++r) jk(r, c) += options_.sigma * rms * rng.normal();
    JointVector dq;
    paper_inverse_step(jk, v, dq);
    detail::CandidateSlot& s = slots[static_cast<std::size_t>(k)];
    run.apply(ws.q, dq, ws.lower, ws.upper, s.q);
    s.pose = detail::fk_unchecked(robot, s.q);
    s.pose_vector_error = pose_vector_difference(run.x_final, pose_vector(s.pose, run.units), run.units).norm();
    const Candidate cand{k, &s.pose, &s.q, s.pose_vector_error};
    s.score = std::isfinite(s.pose_vector_error) ? score(cand) : INFINITY;
  };
  auto take_candidates = [&] {
    for (int k = next.fetch_add(1, std::memory_order_relaxed); k < m; k = next.fetch_add(1, std::memory_order_relaxed))
      evaluate(k);
  };
  using Take = decltype(take_candidates);
  const detail::HelperPool::Job job = [](void* context, IkWorkspace&) { (*static_cast<Take*>(context))(); };

  return paper_loop(robot, request, options_.paper, ws, [&](PaperRun& run, const Vector6& step_v, int t) {
    if (t == 0) {  // the first step: the slots and the helpers (allocated on a workspace's first solve only)
      if (slots.size() < static_cast<std::size_t>(m)) {
        try {
          slots.resize(static_cast<std::size_t>(m));
        } catch (const std::bad_alloc&) {  // a solver never throws: candidates too many for the memory
          std::snprintf(abort_text, sizeof abort_text,
                        "ParallelOptions::candidates = %d: their buffers (%zu bytes) could not be allocated", m,
                        static_cast<std::size_t>(m) * sizeof(detail::CandidateSlot));
          run.abort_message = abort_text;
          run.aborted_before = true;
          return detail::fk_unchecked(robot, ws.q);
        }
      }
      if (helpers > 0) pool = &detail::helper_pool(robot, ws, helpers);
    }
    detail::paper_jacobian_unchecked(robot, ws.q, run.units, options_.paper.fd_step, ws.jacobian);
    current = &run;
    v = step_v;
    iteration = t;
    next.store(0, std::memory_order_relaxed);
    if (pool) pool->offer(job, &take_candidates, helpers);
    take_candidates();
    if (pool) pool->finish();
    if (selection_threw.load(std::memory_order_acquire)) {
      run.abort_message = abort_text;
      return detail::fk_unchecked(robot, ws.q);
    }
    int best = 0;  // eq. 10: the lowest score, ties to the lowest k
    for (int k = 1; k < m; ++k)
      if (slots[static_cast<std::size_t>(k)].score < slots[static_cast<std::size_t>(best)].score) best = k;
    ws.q = slots[static_cast<std::size_t>(best)].q;
    return slots[static_cast<std::size_t>(best)].pose;
  });
}

}  // namespace dhik
