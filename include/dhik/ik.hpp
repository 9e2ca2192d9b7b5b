#pragma once
/// Inverse kinematics: a request in, a result out. Solvers are const objects made from an options
/// struct; they keep no state between calls, never throw and never allocate inside a solve (unless a
/// trace is asked for). Everything a call needs is in the request and the IkWorkspace.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>
#include <vector>

#include "dhik/kinematics.hpp"

namespace dhik {

/// A result's or a solution's within_limits means each joint within its limits to this (rad or m):
/// Robot::within_limits(q, kWithinLimitsTolerance) agrees with it. A closed form's solution at a
/// limit may lie a few 1e-13 beyond it.
inline constexpr double kWithinLimitsTolerance = 1e-10;

/// A target farther than this from the origin (any coordinate, m) is a typing error, not a request:
/// robot files allow 1e4 m per field. IK refuses it (InputError::target_too_far), and paths too.
inline constexpr double kFarthestTarget = 1e9;

enum class IkStatus {
  converged,        ///< within both tolerances (on the task components the weights select)
  iteration_limit,  ///< the iteration budget ran out before convergence
  time_limit,       ///< the time budget ran out before convergence
  unreachable,      ///< the target lies beyond the robot's reach, or (evidence, not proof) no attempt was
                    ///< still making progress and 32 stalled at a local minimum of the error above
                    ///< tolerance (every attempt allowed, at least two, for solve_all's restarts); q is
                    ///< the closest pose found. Otherwise a search the budget ended is iteration_limit
                    ///< or time_limit. AutoSolver
                    ///< at a given arm angle: no solution within the limits has it (q the start); and
                    ///< where the closed form's set is known complete with none within the limits
                    ///< and none singular (q the start, no LM iteration)
  non_finite,       ///< a NaN or infinity appeared (degenerate robot or target); q is the last finite one
  invalid_input,    ///< the request or the workspace was malformed: IkResult::input_error says why
};
const char* to_string(IkStatus status) noexcept;

/// Why a solve answered invalid_input. Solvers never throw: a malformed request or a workspace made
/// for another robot comes back as a result with this reason and a message naming the sizes.
enum class InputError {
  none,
  workspace,            ///< the IkWorkspace was made for another robot
  start_size,           ///< IkRequest::start has neither 0 nor one entry per joint
  start_not_finite,     ///< IkRequest::start holds a NaN or an infinity
  target_not_finite,    ///< the target holds a NaN or an infinity
  target_not_rotation,  ///< the target's rotation is not orthonormal with determinant +1
  target_too_far,       ///< the target is more than 1e9 m away: a typing error, not a request
  tolerance,            ///< a tolerance is not a finite number > 0
  weights,              ///< a weight is negative, not finite, above 1e12, or all are 0
  budget,               ///< max_iterations < 0 or time_budget_s is NaN
  held_joint,           ///< solve_all's or AutoSolver's locked_joint names no joint of the robot (see SolveAllOptions)
  /// A solver's options are out of range (LmOptions, PaperOptions, ParallelOptions, SolveAllOptions,
  /// AutoOptions: the message names the field and its value), or ParallelOptions::selection threw
  /// (the message has its what()).
  options,
};
const char* to_string(InputError error) noexcept;

/// One row of a solve's trace: the error after each iteration (the paper's Figs. 2 and 3).
struct TraceRow {
  int iteration = 0;
  double position_error = 0.0;     ///< m
  double orientation_error = 0.0;  ///< rad
  double alpha = 0.0;              ///< attenuation used (paper solvers), or damping (LM)
};

struct IkRequest {
  Transform target = Transform::Identity();  ///< base_T_tool wanted
  /// Start configuration (SI), one entry per joint. Empty: the solver's default (the middle of the
  /// limits for the default solver, q = 0 for the paper's methods, whose "home" the paper never
  /// prints). Not to be confused with random_seed.
  Eigen::VectorXd start;
  double position_tolerance = 1e-6;     ///< m
  double orientation_tolerance = 1e-6;  ///< rad
  int max_iterations = 100000;          ///< over all attempts
  double time_budget_s =
      5e-3;  ///< wall time; <= 0, or above 1e9 (31 years, inf too), means no time limit (iterations only)
  /// Weights of the twist-error components (v_x, v_y, v_z, w_x, w_y, w_z); 0 masks a component.
  /// Position only: (1,1,1,0,0,0). A SCARA (x, y, z, A): (1,1,1,0,0,1).
  Vector6 weights = Vector6::Ones();
  std::uint64_t random_seed = 0;  ///< every random draw comes from this
  /// Record one TraceRow per iteration into IkResult::trace (this allocates). A traced LM solve
  /// runs its attempts in order on the caller's thread.
  bool record_trace = false;
};

struct IkResult {
  IkStatus status = IkStatus::invalid_input;
  JointVector q;                   ///< solution (SI), or the closest configuration found; inline storage
  int iterations = 0;              ///< over all attempts
  int attempts = 0;                ///< starts tried (1 + restarts)
  double position_error = 0.0;     ///< m, of q, on the full pose
  double orientation_error = 0.0;  ///< rad, rotation angle of R_target^T R(q)
  double time_us = 0.0;            ///< wall time of the solve
  bool within_limits =
      false;  ///< q lies within the joint limits, to kWithinLimitsTolerance (the paper's methods may leave them)
  InputError input_error = InputError::none;  ///< why the status is invalid_input
  std::vector<TraceRow> trace;                ///< with IkRequest::record_trace: one row per iteration

  [[nodiscard]] bool ok() const noexcept { return status == IkStatus::converged; }
  /// With invalid_input: what was wrong, with the sizes (e.g. "start has 3 entries, the robot 7
  /// joints"); empty otherwise.
  [[nodiscard]] std::string_view message() const noexcept { return {message_.data()}; }
  /// Sets the status to invalid_input with a reason and a message (truncated to 159 characters).
  void set_invalid(InputError error, std::string_view text) noexcept;

 private:
  std::array<char, 160> message_{};
};

namespace detail {
class HelperPool;
/// A workspace's helper threads, none until a solve first asks for them. Threads are not shared: a
/// copy starts with none, and assigning one drops the helpers held.
class HelperSlot {
 public:
  HelperSlot() noexcept;
  HelperSlot(const HelperSlot&) noexcept;
  HelperSlot& operator=(const HelperSlot&);
  HelperSlot(HelperSlot&&) noexcept;
  HelperSlot& operator=(HelperSlot&&) noexcept;
  ~HelperSlot();
  std::unique_ptr<HelperPool> pool;
};

/// One candidate of Algorithm 2 (ParallelSolver), kept in the workspace between iterations.
struct CandidateSlot {
  JointVector q;
  Transform pose = Transform::Identity();
  double score = 0.0;
  double pose_vector_error = 0.0;
};
}  // namespace detail

/// Buffers for one solver call at a time, for one robot. Make one per thread and reuse it: after
/// the first solve of a kind on it, solves allocate nothing. A solve given a workspace made for
/// another robot answers invalid_input (InputError::workspace).
class IkWorkspace {
 public:
  explicit IkWorkspace(const Robot& robot);
  /// True when this workspace was made for `robot` (or an identical one: see Robot::fingerprint).
  [[nodiscard]] bool fits(const Robot& robot) const noexcept {
    return robot.fingerprint() == fingerprint_ && robot.dof() == dof_;
  }
  [[nodiscard]] std::size_t dof() const noexcept { return dof_; }

  /// The most helper threads a solve on this workspace may use (LM's racing restarts, the parallel
  /// method's candidates), beyond the caller's own: -1 leaves it to the solver's options, 0 allows
  /// none. solve_batch sets 0 on its workers' workspaces, so threads never multiply; deterministic
  /// solvers give the same q either way.
  int max_helper_threads = -1;

  // Solver buffers: each solver uses what it needs.
  Jacobian jacobian, jacobian_trial;
  JointVector q, q_trial, q_best, step, lower, upper;
  JointVector mid, centring_scale;                ///< the middle of the limits, and 1 / half-range (0: continuous)
  std::vector<detail::CandidateSlot> candidates;  ///< ParallelSolver's, sized on its first solve
  detail::HelperSlot helpers;                     ///< helper threads, started on the first solve that uses them

 private:
  std::size_t dof_;
  std::uint64_t fingerprint_;
};

class Solver {
 public:
  virtual ~Solver() = default;
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
  /// Solves one request. Thread-safe: many threads may call one solver with their own workspaces.
  virtual IkResult solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const = 0;
  /// Convenience: makes a workspace (allocates, and starts helper threads anew if the solver uses any).
  IkResult solve(const Robot& robot, const IkRequest& request) const;
};

// ---------------------------------------------------------------------------------------------
// The default solver: damped least squares (Levenberg-Marquardt) on the SE(3) twist error with the
// analytic Jacobian, joint limits as box constraints, continuous joints wrapped, random restarts.

/// Checked once per solve (LmSolver, and as AutoOptions::lm and SolveAllOptions::lm): a value out
/// of range answers invalid_input, InputError::options, naming the field and the value. The counts
/// and threads are >= 1; damping_initial and damping_min finite and > 0; damping_decrease and
/// progress_ratio in (0, 1]; damping_increase finite and >= 1; damping_bias, centring and
/// race_after_us finite and >= 0.
struct LmOptions {
  int max_iterations_per_attempt = 30;  ///< iterations before a restart
  double damping_initial = 0.1;         ///< c at the start of an attempt: lambda = c * |e|^2 + bias
  double damping_min = 1e-10;           ///< the lowest c
  double damping_decrease = 0.6;        ///< c is multiplied by this after an accepted step
  double damping_increase = 4.0;        ///< and by this after a rejected one
  double damping_bias = 1e-9;           ///< keeps the damped system regular at singular poses
  int stall_iterations = 3;             ///< restart after this many iterations without progress
  double progress_ratio = 0.9;          ///< "progress" means error^2 fell below this ratio
  /// Redundant tasks (more joints than weighted task components): in the first attempt, a
  /// null-space motion pulls the joints towards the middle of their limits, z_k = -centring *
  /// (q_k - mid_k) / half-range_k (prismatic: / pi instead, in metres), scaled by min(1, |error|)
  /// and by the damping, so it fades out as the attempt converges. 0 switches it off.
  double centring = 2.0;
  /// Restarts race on this many threads (1 = serial in the caller), fewer where the workspace's
  /// max_helper_threads says so. The helper threads live in the IkWorkspace and are reused, so only
  /// the first racing solve on a workspace allocates.
  int threads = 1;
  /// With threads > 1: the caller alone runs the attempts for this long, then the helpers join.
  /// Most solves end within a few microseconds, sooner than a sleeping thread wakes up; the helpers
  /// are for the hard ones. 0: they join at once.
  double race_after_us = 20.0;
  /// With threads > 1: wait for lower-numbered attempts so that the result depends only on the
  /// seed, not on scheduling (slower). Serial solves are always deterministic.
  bool deterministic = true;
  /// Path following: with a start given, later attempts restart near it (the start plus a normal
  /// step of 5 % of the joint's half-range at attempt 1, growing by 5 % per attempt to the whole
  /// half-range; pi for a continuous joint) instead of at the middle of the limits and at uniform
  /// draws, so that the solution found tends to be one near the start. Off by default.
  bool restart_near_start = false;
};

class LmSolver final : public Solver {
 public:
  explicit LmSolver(LmOptions options = {});
  [[nodiscard]] std::string_view name() const noexcept override { return "lm"; }
  using Solver::solve;
  IkResult solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const override;
  [[nodiscard]] const LmOptions& options() const noexcept { return options_; }

 private:
  LmOptions options_;
};

// ---------------------------------------------------------------------------------------------
// The paper's methods (section III). They work on the pose vector X = (x, y, z, A, B, C) in the
// robot's own units (the paper's: mm and degrees), with the forward-difference Jacobian of eq. 5.

/// The attenuation alpha_t of eq. 6. The paper says only "1 at the start, slowly decreasing".
enum class Attenuation {
  constant,     ///< alpha_t = 1 throughout (the baseline the paper warns overshoots)
  exponential,  ///< alpha_t = max(alpha_min, decay^t)
  error_ratio,  ///< alpha_t = 1 while the error falls; halved (down to alpha_min) when it grows
};
const char* to_string(Attenuation schedule) noexcept;

/// Checked once per solve as LmOptions are: fd_step finite and > 0, attenuation one of the three,
/// alpha_min and decay in (0, 1], pose_vector_tolerance finite and >= 0, stall_iterations >= 1.
struct PaperOptions {
  double fd_step = 0.01;  ///< forward-difference step, in the joint's unit (the paper's 0.01)
  Attenuation attenuation = Attenuation::exponential;
  double alpha_min = 0.2;
  double decay = 0.995;
  /// Stop when |X - X_final| (the 6-vector in the robot's units, Euler differences wrapped) is
  /// below this, the paper's eps_r. 0 = stop on the request's true position and rotation tolerances.
  double pose_vector_tolerance = 0.0;
  int stall_iterations = 200;  ///< unreachable: no improvement of the best error for this long
  /// The paper ignores joint limits. true: every step is clamped into them (the result is always
  /// within limits); false: only revolute joints are wrapped, as the paper's method would move.
  bool respect_limits = false;
  /// Joint units to interpret fd_step and the pose vector in; defaults to the robot's.
  std::optional<Units> units;
};

/// Algorithm 1: one finite-difference Jacobian per step, its inverse or pseudo-inverse (eq. 6).
class JacobianSolver final : public Solver {
 public:
  explicit JacobianSolver(PaperOptions options = {});
  [[nodiscard]] std::string_view name() const noexcept override { return "jacobian"; }
  using Solver::solve;
  IkResult solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const override;

 private:
  PaperOptions options_;
};

/// A candidate of Algorithm 2, for selection rules.
struct Candidate {
  int index = 0;             ///< k in 0..m-1
  const Transform* pose;     ///< f(Q_t + dQ_t^k), eq. 9
  const JointVector* q;      ///< Q_t + dQ_t^k
  double pose_vector_error;  ///< |X_final - X_t^k| in the robot's units (eq. 10's distance)
};
/// Lower is better; the candidate with the lowest score is kept (ties: lowest index). It is called
/// from the worker threads, concurrently: it must be thread-safe. One that throws ends the solve at
/// that iteration: invalid_input, InputError::options, the message naming the iteration, the
/// candidate and what() (nothing escapes the solve or a helper thread).
using SelectionRule = std::function<double(const Candidate&, const IkRequest&)>;
/// Eq. 10: the candidate closest to the target.
double select_closest(const Candidate& candidate, const IkRequest& request);

/// Checked once per solve as LmOptions are: candidates and threads >= 1, sigma finite and >= 0, and
/// paper as PaperOptions. More candidates than the memory holds (their buffers, about 400 bytes each
/// on a workspace's first solve) answer invalid_input too, InputError::options, at the first step.
struct ParallelOptions {
  PaperOptions paper;
  int candidates = 16;  ///< m
  /// Sigma_J: each noise entry is N(0, (sigma * rms(J))^2), rms(J) the root mean square entry.
  double sigma = 0.01;
  /// Threads for the candidates, the caller's included (1 = serial), fewer where the workspace's
  /// max_helper_threads says so; results do not depend on it. The helpers live in the IkWorkspace
  /// and are reused, as LM's racing ones.
  int threads = 16;
  /// Not in the paper: candidate 0 takes the Jacobian without noise, so a step is never worse than
  /// Algorithm 1's. Off by default (faithful); measured in bench_paper.
  bool keep_unperturbed = false;
  SelectionRule selection = select_closest;
};

/// Algorithm 2: m noisy Jacobians per step (eq. 7), one step each (eq. 8), evaluated on threads
/// (eq. 9), the closest kept (eq. 10).
class ParallelSolver final : public Solver {
 public:
  explicit ParallelSolver(ParallelOptions options = {});
  [[nodiscard]] std::string_view name() const noexcept override { return "parallel"; }
  using Solver::solve;
  IkResult solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const override;

 private:
  ParallelOptions options_;
};

}  // namespace dhik
