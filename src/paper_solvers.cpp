// The seed paper's two methods (section III): Algorithm 1 (one finite-difference inverse Jacobian
// per step) and Algorithm 2 (m noisy Jacobians per step on worker threads, the closest kept).

#include <atomic>
#include <thread>

#include "dhik/random.hpp"
#include "ik_common.hpp"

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
    if (!request.trace) return;
    const PoseError e = pose_error(request.target, pose);
    request.trace->push_back({t, e.position, e.orientation, alpha});
  }
};

/// The loop both methods share: `step` moves ws.q one iteration and returns the new tool pose.
template <class Step>
IkResult paper_loop(const Robot& robot, const IkRequest& request, const PaperOptions& options, IkWorkspace& ws,
                    Step&& step) {
  const auto start = Clock::now();
  if (!detail::request_is_valid(robot, request)) return detail::invalid_result(robot, request, start);
  const auto n = static_cast<Eigen::Index>(robot.dof());
  PaperRun run(robot, request, options);
  detail::joint_bounds(robot, ws.lower, ws.upper);
  if (!options.respect_limits) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (robot.joints()[static_cast<std::size_t>(i)].type != JointType::revolute) continue;
      ws.lower[i] = -INFINITY;  // wrapped, not clamped
      ws.upper[i] = INFINITY;
    }
  }
  if (request.seed.size() == n)
    ws.q = request.seed;
  else
    ws.q.setZero(n);  // the paper's "home", never printed: q = 0
  detail::project(ws.q, ws.lower, ws.upper);
  const auto deadline = detail::Deadline::after(start, request.time_budget_s);

  Transform pose = fk(robot, ws.q, ws.kin);
  Vector6 diff = pose_vector_difference(run.x_final, pose_vector(pose, run.units), run.units);
  double best = diff.norm();
  ws.q_best = ws.q;
  int since_best = 0, t = 0;
  IkResult result;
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
    paper_jacobian(robot, ws.q, run.units, options_.fd_step, ws.kin, ws.jacobian);  // eq. 5
    paper_inverse_step(ws.jacobian, v, ws.step);                                    // eq. 6
    run.apply(ws.q, ws.step, ws.lower, ws.upper, ws.q_trial);
    ws.q = ws.q_trial;
    return fk(robot, ws.q, ws.kin);
  });
}

namespace {

/// A reusable barrier that spins briefly, then sleeps: an iteration of Algorithm 2 lasts a few
/// microseconds, less than a futex sleep and wake-up (std::barrier), but on a loaded machine
/// spinning alone would burn the time slice that the other threads need.
class SpinThenWaitBarrier {
 public:
  explicit SpinThenWaitBarrier(int count) : count_(count), waiting_(count) {}
  void arrive_and_wait() {
    const unsigned gen = generation_.load(std::memory_order_acquire);
    if (waiting_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      waiting_.store(count_, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_acq_rel);
      generation_.notify_all();
      return;
    }
    for (int spins = 0; spins < 2000; ++spins)
      if (generation_.load(std::memory_order_acquire) != gen) return;
    while (generation_.load(std::memory_order_acquire) == gen) generation_.wait(gen, std::memory_order_acquire);
  }

 private:
  const int count_;
  std::atomic<int> waiting_;
  std::atomic<unsigned> generation_{0};
};

/// Everything one candidate of Algorithm 2 produces.
struct CandidateSlot {
  JointVector q;
  Transform pose;
  double score = INFINITY;
  double pose_vector_error = INFINITY;
};

}  // namespace

IkResult ParallelSolver::solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const {
  const int m = std::max(1, options_.candidates);
  const int threads = std::clamp(options_.threads, 1, m);
  std::vector<CandidateSlot> slots(static_cast<std::size_t>(m));
  std::vector<std::unique_ptr<Workspace>> spaces;
  for (int i = 0; i < threads; ++i) spaces.push_back(std::make_unique<Workspace>(robot));

  // Shared state of the current iteration, written by the caller's thread between barriers.
  const PaperRun* current = nullptr;
  Vector6 v = Vector6::Zero();
  int iteration = 0;
  bool stop = false;
  const SelectionRule& select = options_.selection ? options_.selection : SelectionRule(select_closest);

  // Candidate k: J + N_k(0, Sigma_J) (eq. 7), its step (eq. 8), FK (eq. 9). The noise comes from
  // (seed, iteration, k) alone, so the result does not depend on the number of threads.
  auto evaluate = [&](int k, Workspace& kin) {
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
    CandidateSlot& s = slots[static_cast<std::size_t>(k)];
    run.apply(ws.q, dq, ws.lower, ws.upper, s.q);
    s.pose = fk(robot, s.q, kin);
    s.pose_vector_error = pose_vector_difference(run.x_final, pose_vector(s.pose, run.units), run.units).norm();
    const Candidate cand{k, &s.pose, &s.q, s.pose_vector_error};
    s.score = std::isfinite(s.pose_vector_error) ? select(cand, request) : INFINITY;
  };

  SpinThenWaitBarrier sync(threads);
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) {
    workers.emplace_back([&, t] {
      while (true) {
        sync.arrive_and_wait();  // an iteration's inputs are ready (or stop)
        if (stop) return;
        for (int k = t; k < m; k += threads) evaluate(k, *spaces[static_cast<std::size_t>(t)]);
        sync.arrive_and_wait();  // candidates done
      }
    });
  }

  IkResult result = paper_loop(robot, request, options_.paper, ws, [&](PaperRun& run, const Vector6& step_v, int t) {
    paper_jacobian(robot, ws.q, run.units, options_.paper.fd_step, ws.kin, ws.jacobian);
    current = &run;
    v = step_v;
    iteration = t;
    if (threads > 1) sync.arrive_and_wait();
    for (int k = 0; k < m; k += threads) evaluate(k, *spaces[0]);
    if (threads > 1) sync.arrive_and_wait();
    int best = 0;  // eq. 10: the lowest score, ties to the lowest k
    for (int k = 1; k < m; ++k)
      if (slots[static_cast<std::size_t>(k)].score < slots[static_cast<std::size_t>(best)].score) best = k;
    ws.q = slots[static_cast<std::size_t>(best)].q;
    return slots[static_cast<std::size_t>(best)].pose;
  });

  stop = true;
  if (threads > 1) sync.arrive_and_wait();
  for (auto& w : workers) w.join();
  return result;
}

}  // namespace dhik
