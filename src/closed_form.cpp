// Running a class's closed form: candidates, the Newton polish, verification by FK, de-duplication.
#include "closed_form.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <bit>
#include <numbers>
#include <optional>

namespace dhik::detail {

namespace {

bool all_weighted(const Vector6& w) { return (w.array() > 0).all(); }

/// pose_error without its stable norm and libm's atan2 (the same formulas otherwise).
PoseError quick_pose_error(const Transform& target, const Transform& reached) {
  const Eigen::Matrix3d r = target.linear().transpose() * reached.linear();
  const double sx = r(2, 1) - r(1, 2), sy = r(0, 2) - r(2, 0), sz = r(1, 0) - r(0, 1);
  const double s = std::sqrt(sx * sx + sy * sy + sz * sz), c = r.trace() - 1.0;
  // atan2(s, c) = t (1 - t^2 / 3 + ...) for t = s / c small: exact to rounding below 1e-6.
  const double t = s / c;
  const double angle = c > 0 && t < 1e-6 ? t * (1 - t * t / 3) : detail::atan2(s, c);
  return {(reached.translation() - target.translation()).norm(), angle};
}

/// Position and rotation errors on the weighted components.
MaskedError weighted_error(const IkRequest& request, const Transform& pose, bool full, PoseError& errors) {
  errors = quick_pose_error(request.target, pose);
  if (full) return {errors.position, errors.orientation};
  return masked_error(twist_error(request.target, pose), request.weights);
}

}  // namespace

bool closed_form_applies(const ClosedFormModel& model, const Vector6& weights) noexcept {
  switch (model.kind) {
    case KinematicClass::general:
      return false;
    case KinematicClass::spherical_wrist:
    case KinematicClass::three_parallel:
    case KinematicClass::spherical_shoulder_wrist:
      return all_weighted(weights);
    case KinematicClass::planar:
    case KinematicClass::scara: {
      if (all_weighted(weights)) return true;
      // Masks make sense only along base axes: the common direction must be one.
      const PlanarSetup& s = model.planar;
      int axis = -1;
      for (int k = 0; k < 3; ++k)
        if (std::abs(s.h[k]) >= 1 - 1e-12) axis = k;
      if (axis < 0) return false;
      for (int k = 0; k < 3; ++k)
        if (k != axis && !(weights[k] > 0)) return false;                             // the plane's position
      if (model.kind == KinematicClass::scara && !(weights[axis] > 0)) return false;  // the height
      if (s.revolute_count == 3 && !(weights[3 + axis] > 0)) return false;            // the turn
      return true;
    }
  }
  return false;
}

namespace {

/// dq = J^T (J J^T + lambda I)^-1 e on J's rows (the weighted pose's six, and an arm angle's):
/// Newton's step where J is regular, lambda a relative 1e-14 of its trace. `exact`: Newton's own
/// minimum-norm step, J^+ e, by a complete orthogonal decomposition of J (not of J J^T, which
/// squares J's conditioning), for a polish the damping stalled.
template <int Rows>
using StepRows = Eigen::Matrix<double, Rows, Eigen::Dynamic, 0, Rows, static_cast<int>(kMaxJoints)>;
template <int Rows>
JointVector damped_step(const StepRows<Rows>& j, const Eigen::Matrix<double, Rows, 1>& e, bool exact) noexcept {
  if (exact) return Eigen::CompleteOrthogonalDecomposition<StepRows<Rows>>(j).solve(e);
  Eigen::Matrix<double, Rows, Rows> a = j * j.transpose();
  const double lambda = 1e-14 * (a.trace() + 1e-300);
  a.diagonal().array() += lambda;
  const Eigen::Matrix<double, Rows, 1> y = a.ldlt().solve(e);
  return j.transpose() * y;
}

/// The weighted task: the error's and the Jacobian's rows the weights leave out, and the columns
/// of the joints in `fixed`, zeroed.
void mask_task(const IkRequest& request, std::uint32_t fixed, Vector6& e, Jacobian& jac) noexcept {
  for (int r = 0; r < 6; ++r)
    if (!(request.weights[r] > 0)) {
      e[r] = 0;
      jac.row(r).setZero();
    }
  for (Eigen::Index c = 0; c < jac.cols(); ++c)
    if (fixed & (1u << c)) jac.col(c).setZero();
}

/// How far q's arm angle is from the held one (rad, in (-pi, pi]); NaN where it has none.
double arm_angle_residual(const ArmAngleHold& hold, const JointVector& q) noexcept {
  return std::remainder(hold.psi - arm_angle_of(hold.chain, hold.setup, q.data()), 2 * std::numbers::pi);
}

}  // namespace

bool polish_and_verify(const Robot& robot, const IkRequest& request, JointVector& q, PoseError& errors, bool& near,
                       std::uint32_t fixed, const ArmAngleHold* hold) noexcept {
  near = false;
  const bool full = all_weighted(request.weights);
  // The arm angle held only where q has one (not at a stretched elbow): else the fixed joints.
  if (hold && (q.size() != 7 || !std::isfinite(arm_angle_residual(*hold, q)))) hold = nullptr;
  if (hold) fixed &= ~(1u << 2);  // joint 3, which the closed form's candidates hold for the arm angle
  Jacobian jac;
  MaskedError m{};
  double residual = 0;
  // The step from q, whose pose is `pose`, on the weighted rows.
  auto step_from = [&](const Transform& pose, bool exact) -> JointVector {
    fk_jacobian_unchecked(robot, q, jac);
    Vector6 e = twist_error(request.target, pose);
    mask_task(request, fixed, e, jac);
    if (!hold) return damped_step<6>(jac, e, exact);
    // The arm angle's row: its gradient by central differences (a rare path: candidates the
    // closed form left more than kPolish* off).
    StepRows<7> a7(7, 7);
    a7.topRows<6>() = jac;
    constexpr double kStep = 1e-6;
    JointVector x = q;
    for (Eigen::Index c = 0; c < 7; ++c) {
      a7(6, c) = 0;
      if (fixed & (1u << c)) continue;
      x[c] = q[c] + kStep;
      const double up = arm_angle_residual(*hold, x);
      x[c] = q[c] - kStep;
      a7(6, c) = std::remainder(up - arm_angle_residual(*hold, x), 2 * std::numbers::pi) / (-2 * kStep);
      x[c] = q[c];
    }
    Eigen::Matrix<double, 7, 1> e7;
    e7 << e, residual;
    return damped_step<7>(a7, e7, exact);
  };
  auto converged = [&] {
    return m.position <= kPolishPosition && m.orientation <= kPolishOrientation &&
           std::abs(residual) <= kPolishOrientation;
  };
  JointVector previous = q;
  double previous_error = INFINITY, error = INFINITY;
  for (int step = 0;; ++step) {
    const Transform pose = fk_unchecked(robot, q);
    m = weighted_error(request, pose, full, errors);
    if (hold) residual = arm_angle_residual(*hold, q);
    if (!std::isfinite(m.position) || !std::isfinite(m.orientation) || !std::isfinite(residual)) return false;
    error = m.position + m.orientation + std::abs(residual);
    if (error > 0.5 * previous_error) {  // no longer converging: keep the better one
      if (error > previous_error) {
        q = previous;
        error = previous_error;
        m = weighted_error(request, fk_unchecked(robot, q), full, errors);
        if (hold) residual = arm_angle_residual(*hold, q);
      }
      break;
    }
    if (converged() || step == 4) break;
    previous = q;
    previous_error = error;
    // dq = J^T (J J^T + lambda I)^-1 e on the weighted rows: Newton's step where J is regular.
    const JointVector dq = step_from(pose, false);
    if (!dq.allFinite()) return false;
    q += dq;
  }
  // The damping holds back a direction whose singular value is below 1e-7 of J's largest, and the
  // polish stalls there short of the rounding (finding 41: 7.6e-11 rad left and 3.5e-5 rad from
  // the solution, at a conditioning of 2.9e-8). A stall within kVerify* but above kPolishStalled
  // goes on with up to four of Newton's own steps, each within kNewtonFinishReach of where they
  // started, and keeps the best q: the error is no guide to the distance there (from 6e-11 rad
  // and 2e-4 rad away, one step came within 3e-8 rad of the solution at an error of 2e-9 m, and the
  // next to the rounding). Further off, Newton's step is a search: from 6e-7 m on finding 40's arm
  // (J's smallest singular value 6e-7), it found another solution 3 rad away.
  if (m.position <= kVerifyPosition && m.orientation <= kVerifyOrientation &&
      (m.position > kPolishStalled * (1 + robot.reach_bound()) || m.orientation > kPolishStalled ||
       std::abs(residual) > kPolishStalled)) {
    const JointVector start = q;
    // The best so far, with its errors: where the polish stalled until a step does better.
    JointVector best = q;
    MaskedError best_m = m;
    PoseError best_errors = errors;
    double best_residual = residual, best_error = error;
    Transform pose = fk_unchecked(robot, q);
    for (int step = 0; step < 4; ++step) {
      const JointVector dq = step_from(pose, true);
      if (!dq.allFinite()) break;
      q += dq;
      if (!((q - start).lpNorm<Eigen::Infinity>() <= kNewtonFinishReach)) break;
      pose = fk_unchecked(robot, q);
      m = weighted_error(request, pose, full, errors);
      if (hold) residual = arm_angle_residual(*hold, q);
      error = m.position + m.orientation + std::abs(residual);
      if (!(error < best_error)) continue;  // NaN too; the next step may still come back
      best = q;
      best_m = m;
      best_errors = errors;
      best_residual = residual;
      best_error = error;
      if (converged()) break;
    }
    q = best;
    m = best_m;
    errors = best_errors;
    residual = best_residual;
  }
  const bool ok = m.position <= kVerifyPosition && m.orientation <= kVerifyOrientation;
  near = !ok && m.position <= 1e-6 && m.orientation <= 1e-6;
  return ok;
}

bool refine_and_verify(const Robot& robot, const IkRequest& request, JointVector& q, PoseError& errors,
                       std::uint32_t fixed) noexcept {
  const bool full = all_weighted(request.weights);
  auto cost = [](const MaskedError& e) { return e.position * e.position + e.orientation * e.orientation; };
  Transform pose = fk_unchecked(robot, q);
  MaskedError m = weighted_error(request, pose, full, errors);
  double c = cost(m);
  double mu = kRefineStartDamping;
  Jacobian jac;
  JointVector trial;
  PoseError trial_errors;
  for (int iteration = 0; iteration < kRefineIterations && std::isfinite(c); ++iteration) {
    if (m.position <= kPolishPosition && m.orientation <= kPolishOrientation) break;
    pose = fk_jacobian_unchecked(robot, q, jac);
    Vector6 e = twist_error(request.target, pose);
    mask_task(request, fixed, e, jac);
    const Eigen::Matrix<double, 6, 6> a = jac * jac.transpose();
    const double scale = a.diagonal().maxCoeff() + 1e-300;
    bool accepted = false;
    for (; mu <= kRefineMaxDamping; mu *= 10) {
      Eigen::Matrix<double, 6, 6> b = a;
      b.diagonal().array() += mu * scale;
      trial = q + jac.transpose() * b.ldlt().solve(e);
      const MaskedError t = weighted_error(request, fk_unchecked(robot, trial), full, trial_errors);
      const double ct = cost(t);
      if (ct < c) {
        q = trial;
        m = t;
        c = ct;
        errors = trial_errors;
        mu = std::max(0.1 * mu, kRefineMinDamping);
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
  }
  return m.position <= kVerifyPosition && m.orientation <= kVerifyOrientation;
}

bool same_solution(const Robot& robot, const JointVector& a, const JointVector& b, double tolerance) noexcept {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  const double* pa = a.data();
  const double* pb = b.data();
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double d = std::abs(pa[i] - pb[i]);
    if (d <= tolerance) continue;
    // Mostly decided here: distinct solutions differ by more than tolerance and less than pi.
    if (!(d > std::numbers::pi) || robot.joints()[static_cast<std::size_t>(i)].type != JointType::revolute)
      return false;
    d -= kTwoPi * round_nearest(d / kTwoPi);
    if (!(std::abs(d) <= tolerance)) return false;
  }
  return true;
}

void request_start(const Robot& robot, const IkRequest& request, JointVector& start) noexcept {
  if (request.start.size() == static_cast<Eigen::Index>(robot.dof()))
    start = request.start;
  else
    mid_configuration(robot, start);
}

void held_joint_message(std::size_t dof, int locked_joint, double locked_value, char* out, std::size_t size) noexcept {
  if (size == 0) return;
  const std::size_t n =
      locked_joint >= -1 && locked_joint < static_cast<int>(dof)
          ? fmt::format_to_n(out, size - 1,
                             "locked_value {} without locked_joint: only a 7-joint arm with a spherical shoulder and "
                             "wrist holds a joint by default (joint 2, 0-based)",
                             locked_value)
                .size
          : fmt::format_to_n(out, size - 1, "locked_joint {} is not a joint of the robot (0 to {}, or -1)",
                             locked_joint, static_cast<int>(dof) - 1)
                .size;
  out[std::min(n, size - 1)] = '\0';
}

namespace {

/// A class's candidates for one request, in the robot's joint order once read through `joint`.
struct Generated {
  Candidates cands;
  int lock = -1;  ///< the held joint (7-DoF arms), else -1
  double lock_value = 0, lock_c = 1, lock_s = 0;
  std::optional<ArmAngleHold> arm_angle;  ///< at an arm angle: what the polish holds
};

/// The values free joints take: the start's, prismatic ones within their limits, revolute ones
/// wrapped when the start is absurdly far (their copies go near it later).
void preferred_values(const Robot& robot, const JointVector& start,
                      std::array<double, kMaxClosedFormJoints>& preferred) noexcept {
  for (Eigen::Index i = 0; i < start.size(); ++i) {
    const Joint& j = robot.joints()[static_cast<std::size_t>(i)];
    double v = start[i];
    if (j.type == JointType::prismatic) {
      v = std::clamp(v, j.limits->lower, j.limits->upper);
    } else {
      if (std::abs(v) > kFarStart) v = wrap_angle(v);
      // A start outside the limits gives a free joint (a singular target's continuum) its copy within
      // them, else the nearest limit: iiwa7's joint 1 left at a start of 3.0 rad, past its 2.967, made
      // the only solution of a singular target lie outside the limits ("unreachable", complete).
      if (j.limits && (v < j.limits->lower || v > j.limits->upper)) {
        double placed = v;
        v = nearest_copy_general(j, v, v, placed) ? placed : std::clamp(v, j.limits->lower, j.limits->upper);
      }
    }
    preferred[static_cast<std::size_t>(i)] = v;
  }
}

/// A 7-DoF arm's held chain (spherical_shoulder_wrist): joint `locked_joint` at `locked_value` (NaN:
/// its preferred value), g's lock fields set, the chain's spherical setup, and the preferred values
/// in the chain's order. False where the closed form cannot hold that joint (not lockable, or the
/// held chain degenerate at that value).
bool hold_joint(const ClosedFormModel& model, const std::array<double, kMaxClosedFormJoints>& preferred, int n,
                int locked_joint, double locked_value, Generated& g, PoeChain& chain, SphericalSetup& setup,
                std::array<double, kMaxClosedFormJoints>& held_preferred) noexcept {
  if (locked_joint < 0 || locked_joint > 2 || !(model.lockable & (1u << locked_joint))) return false;
  g.lock = locked_joint;
  g.lock_value = held_joint_value(locked_value, preferred[static_cast<std::size_t>(g.lock)]);
  sincos(g.lock_value, g.lock_s, g.lock_c);
  chain = lock_joint(model.chain, g.lock, g.lock_value, g.lock_c, g.lock_s);
  if (g.lock == 2 ? !locked_spherical(model, chain, g.lock_c, g.lock_s, g.cands.labels, setup) &&
                        !prepare_spherical(chain, setup)
                  : !prepare_spherical(chain, setup))
    return false;
  for (int i = 0, k = 0; i < n; ++i)
    if (i != g.lock) held_preferred[static_cast<std::size_t>(k++)] = preferred[static_cast<std::size_t>(i)];
  return true;
}

/// Runs the class's solver. False when the closed form cannot run (the lock is not allowed).
bool generate(const Robot& robot, const ClosedFormModel& model, const IkRequest& request, const JointVector& start,
              int locked_joint, double locked_value, bool labels, Generated& g) noexcept {
  const auto n = static_cast<int>(robot.dof());
  g.cands.labels = labels;
  std::array<double, kMaxClosedFormJoints> preferred{};
  preferred_values(robot, start, preferred);
  switch (model.kind) {
    case KinematicClass::spherical_wrist:
      solve_spherical(model.chain, model.spherical, request.target, preferred.data(), g.cands);
      return true;
    case KinematicClass::three_parallel:
      solve_parallel(model.chain, model.parallel, request.target, preferred.data(), g.cands);
      return true;
    case KinematicClass::planar:
    case KinematicClass::scara:
      solve_planar(model.chain, model.planar, request.target, preferred.data(), g.cands);
      return true;
    case KinematicClass::spherical_shoulder_wrist: {
      if (locked_joint == kArmAngle) {  // the robot's order: no joint is held
        if (!model.arm.ok || !std::isfinite(locked_value)) return false;
        solve_arm_angle(model.chain, model.arm, request.target, locked_value, preferred.data(), g.cands);
        g.arm_angle.emplace(ArmAngleHold{model.chain, model.arm, locked_value});
        return true;
      }
      PoeChain chain;
      SphericalSetup setup;
      std::array<double, kMaxClosedFormJoints> held_preferred{};
      if (!hold_joint(model, preferred, n, locked_joint, locked_value, g, chain, setup, held_preferred)) return false;
      solve_spherical(chain, setup, request.target, held_preferred.data(), g.cands);
      return true;
    }
    case KinematicClass::general:
      return false;
  }
  return false;
}

/// Candidate c in the robot's order, with the verifying FK's inputs (each row's cos and sin of theta
/// and its d, offsets included) and its free and preset joints.
struct Unpacked {
  JointVector q;
  std::array<double, kMaxClosedFormJoints> ct, st, dv;
  std::uint32_t free, preset;
  /// At an arm angle: the polished solution is further than kVerifyOrientation from it (where the
  /// arm angle is a poor handle on the configuration), so it is flagged singular.
  bool off_arm_angle;
};

/// Row i's inputs to the verifying FK: cos and sin of theta (its offset added) and d.
inline void fk_input(const ClosedFormModel& model, std::size_t i, double cq, double sq, double q,
                     Unpacked& u) noexcept {
  if (!(model.prismatic & (1u << i))) {
    u.ct[i] = cq * model.cos_theta[i] - sq * model.sin_theta[i];
    u.st[i] = sq * model.cos_theta[i] + cq * model.sin_theta[i];
    u.dv[i] = model.d[i];
  } else {
    u.ct[i] = model.cos_theta[i];
    u.st[i] = model.sin_theta[i];
    u.dv[i] = model.d[i] + q;
  }
}

void unpack(const Robot& robot, const ClosedFormModel& model, const Generated& g, const Candidate& cand,
            Unpacked& u) noexcept {
  const auto n = static_cast<int>(robot.dof());
  u.q.resize(n);
  if (g.lock < 0) {  // the chain's order is the robot's
    u.free = cand.free;
    u.preset = cand.preset;
    for (int i = 0; i < n; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      u.q[i] = cand.q[ii];
      fk_input(model, ii, cand.c[ii], cand.s[ii], u.q[i], u);
    }
    return;
  }
  // With a lock, the chain's bits move to the robot's order.
  u.free = 0;
  u.preset = 1u << g.lock;
  for (int i = 0, k = 0; i < n; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    double cq, sq;
    if (i == g.lock) {
      u.q[i] = g.lock_value;
      cq = g.lock_c;
      sq = g.lock_s;
    } else {
      const auto kk = static_cast<std::size_t>(k);
      u.q[i] = cand.q[kk];
      cq = cand.c[kk];
      sq = cand.s[kk];
      if (cand.free & (1u << k)) u.free |= 1u << i;
      if (cand.preset & (1u << k)) u.preset |= 1u << i;
      ++k;
    }
    fk_input(model, ii, cq, sq, u.q[i], u);
  }
}

/// Verifies u by FK (polishing it first where it is near but not within kPolish*): true when it
/// is a solution; u.q is then the (polished, wrapped) solution and `errors` its full-pose errors.
bool verify(const Robot& robot, const IkRequest& request, const Generated& g, FkCosSin& fk_cs, Unpacked& u,
            PoseError& errors, bool& doubtful) noexcept {
  const int lock = g.lock;
  u.off_arm_angle = false;
  // A candidate's values are finite where its FK inputs are (angles come from finite cos-sin
  // pairs, prismatic values enter d): a NaN fails the error tests below.
  const MaskedError m = weighted_error(request, fk_cs(robot, u.ct.data(), u.st.data(), u.dv.data()),
                                       all_weighted(request.weights), errors);
  if (m.position <= kPolishPosition && m.orientation <= kPolishOrientation) return true;
  if (!u.q.allFinite()) return false;
  // A polish, not a search: a candidate far off (another branch's position with the wrong
  // orientation, say) is no solution.
  if (!(m.position <= kPolishReach * (1 + robot.reach_bound()) && m.orientation <= kPolishReach)) return false;
  bool near = false;
  const JointVector candidate = u.q;
  if (!polish_and_verify(robot, request, u.q, errors, near, u.preset)) {
    // Newton's step from the candidate overshoots where the Jacobian is ill-conditioned and the
    // candidate off by about its inverse: Levenberg-Marquardt's steps from it (not at an arm
    // angle, which they would not hold), then the polish again. A spherical positioner at a
    // conditioning of 1.9e-5, its joint 3 root 8e-4 rad off (1e-6 m): the polish's first step
    // raised the error, and the generating configuration was missing from a set called complete
    // (FUZZING.md, finding 43).
    u.q = candidate;
    if (g.arm_angle || !refine_and_verify(robot, request, u.q, errors, u.preset) ||
        !polish_and_verify(robot, request, u.q, errors, near, u.preset)) {
      doubtful = doubtful || near;
      return false;
    }
  }
  if (g.arm_angle) {
    // The polish held joint 3 (cheap, and enough almost always); where that moved the arm angle,
    // it is polished again holding the arm angle itself.
    double residual = arm_angle_residual(*g.arm_angle, u.q);
    if (std::isfinite(residual) && !(std::abs(residual) <= kArmAngleRepolish)) {  // NaN: no arm angle to hold
      JointVector q = u.q;
      PoseError e;
      if (polish_and_verify(robot, request, q, e, near, u.preset, &*g.arm_angle)) {
        const double r = arm_angle_residual(*g.arm_angle, q);
        if (std::abs(r) < std::abs(residual)) {
          u.q = q;
          errors = e;
          residual = r;
        }
      }
    }
    u.off_arm_angle = !(std::abs(residual) <= kVerifyOrientation);
  }
  for (Eigen::Index i = 0; i < u.q.size(); ++i)
    if (robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute && i != lock)
      u.q[i] = wrap_angle(u.q[i]);
  return true;
}

}  // namespace

bool copies_within(const Robot& robot, const JointVector& q) noexcept {
  for (Eigen::Index i = 0; i < q.size(); ++i)
    if (!joint_copies(robot.joints()[static_cast<std::size_t>(i)], q[i], q[i]).within) return false;
  return true;
}

bool closed_form_solutions(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                           const JointVector& start, int locked_joint, double locked_value,
                           BaseSolutions& out) noexcept {
  out.count = 0;
  out.doubtful = false;
  Generated g;
  if (!generate(robot, model, request, start, locked_joint, locked_value, true, g)) return false;
  out.doubtful = g.cands.incomplete;
  const std::uint32_t held = g.lock >= 0 ? 1u << g.lock : 0u;  // held, not free
  FkCosSin fk_cs;
  Unpacked u;
  for (int c = 0; c < g.cands.count; ++c) {
    const Candidate& cand = g.cands.items[static_cast<std::size_t>(c)];
    unpack(robot, model, g, cand, u);
    PoseError errors;
    if (!verify(robot, request, g, fk_cs, u, errors, out.doubtful)) {
      // A singular candidate (a near-double root, a free joint) that fails: where the setup is ill-
      // conditioned its solution may lie further off than the polish reaches, so the set is not
      // known to be complete (fuzz/reproducers/analytic_ill_conditioned_double_root.bin).
      out.doubtful = out.doubtful || cand.singular;
      continue;
    }
    // A free joint's value came from the start: where it leaves a joint outside the limits, another
    // member of the continuum may lie within them (stanford's q4 + q6 at q5 = 0).
    if ((u.preset & u.free & ~held) != 0 && !copies_within(robot, u.q)) out.doubtful = true;
    bool duplicate = false, near_pair = false;
    for (int b = 0; b < out.count && !duplicate; ++b) {
      BaseSolution& other = out.items[static_cast<std::size_t>(b)];
      if (!same_solution(robot, other.q, u.q, kNearPair)) continue;  // distinct solutions, most often at joint 1
      if (!same_solution(robot, other.q, u.q)) {
        // Two distinct solutions within kNearPair: a near-double root the geometric tests did not
        // see (a three-parallel arm whose axes 5 and 6 do not meet, at a crossing of its singular
        // set): both singular.
        near_pair = true;
        other.singular = true;
      } else {
        // Two branches within kSameSolution: the same root twice, or two roots nearly double (kuka
        // 3e-7 from its stretched elbow, where the root finder's own test had not flagged them).
        duplicate = true;
        other.singular = true;
        other.free |= u.free;
        if (errors.position + errors.orientation < other.position_error + other.orientation_error) {
          other.q = u.q;  // keep the more accurate of the two
          other.position_error = errors.position;
          other.orientation_error = errors.orientation;
        }
      }
    }
    if (duplicate || out.count == BaseSolutions::kCapacity) continue;
    BaseSolution& s = out.items[static_cast<std::size_t>(out.count++)];
    s.q = u.q;
    s.position_error = errors.position;
    s.orientation_error = errors.orientation;
    s.singular = cand.singular || u.free != 0 || near_pair || u.off_arm_angle;
    s.free = u.free;
    s.branch = cand.branch;
  }
  return true;
}

namespace {

/// The squared distances from the start of each joint's copy nearest it within the limits, for
/// one request: distance(v, mask) sums them over the joints in `mask` of values v (robot order),
/// +inf when one has no copy within its limits or is not finite (nearest_copy).
class NearestCopies {
 public:
  NearestCopies(const Robot& robot, const ClosedFormModel& model, const JointVector& start) noexcept
      : robot_(robot), model_(model), start_(start), n_(static_cast<int>(start.size())) {}

  double distance(const double* v, std::uint32_t mask) const noexcept {
    double d = 0;
    if (n_ < 32) mask &= (1u << n_) - 1;
    for (; mask != 0; mask &= mask - 1) {  // the joints in mask, lowest first
      const int i = std::countr_zero(mask);
      d += term(i, v[i]);
    }
    return d;
  }

  /// Joint i's squared distance at value v (its copy nearest the start within the limits).
  double term(int i, double v) const noexcept {
    double x;
    return nearest_copy(robot_, model_, static_cast<std::size_t>(i), v, start_[i], x) ? distance_term(x, start_[i])
                                                                                      : INFINITY;
  }

 private:
  const Robot& robot_;
  const ClosedFormModel& model_;
  const JointVector& start_;
  int n_ = 0;
};

constexpr std::uint32_t kAllJoints = ~0u;

/// Verifies candidate c of g as the nearest solution: within the request's tolerances, and with
/// its copies nearest the start within the limits, into q.
bool accept_nearest(const Robot& robot, const ClosedFormModel& model, const IkRequest& request, const Generated& g,
                    int c, const JointVector& start, FkCosSin& fk_cs, Unpacked& u, JointVector& q,
                    PoseError& errors) noexcept {
  bool doubtful = false;
  unpack(robot, model, g, g.cands.items[static_cast<std::size_t>(c)], u);
  if (!verify(robot, request, g, fk_cs, u, errors, doubtful)) return false;
  if (errors.position > request.position_tolerance || errors.orientation > request.orientation_tolerance) return false;
  for (Eigen::Index i = 0; i < u.q.size(); ++i) {
    double x;
    if (!nearest_copy(robot, model, static_cast<std::size_t>(i), u.q[i], start[i], x)) return false;
    u.q[i] = x;
  }
  q = u.q;
  return true;
}

/// The search for the nearest solution, best first: partial solutions (a class's stages: a root,
/// a position, a wrist's start...) and candidates, each with a lower bound on the distance of
/// every candidate it leads to (the distance over the joints it fixes, to which each later stage
/// adds its joints' terms). The nearest is taken next: a partial solution is solved one stage
/// further, a candidate is verified. The first candidate verified is the nearest solution: the
/// same answer as verifying every candidate nearest first, with most stages solved for the
/// nearest partial solutions only.
class NearestSearch {
 public:
  static constexpr int kCandidate = 3;  ///< the stage of a candidate (g.cands' index)
  struct Node {
    double bound;
    int stage, index;
  };

  /// Adds a node; one that leads nowhere within the limits (+inf) is dropped.
  void push(double bound, int stage, int index) noexcept {
    if (bound < INFINITY && count_ < kCapacity) nodes_[static_cast<std::size_t>(count_++)] = {bound, stage, index};
  }

  /// Takes the nearest node (at equal bounds, the later stage); false when none is left.
  bool pop(Node& out) noexcept {
    if (count_ == 0) return false;
    int best = 0;
    // A branch, not a select: a select makes each step wait for the last one's load (measured slower).
    for (int k = 1; k < count_; ++k) {
      const Node& a = nodes_[static_cast<std::size_t>(k)];
      const Node& b = nodes_[static_cast<std::size_t>(best)];
      if (a.bound < b.bound || (a.bound == b.bound && a.stage > b.stage)) best = k;
    }
    out = nodes_[static_cast<std::size_t>(best)];
    nodes_[static_cast<std::size_t>(best)] = nodes_[static_cast<std::size_t>(--count_)];
    return true;
  }

  /// Runs the search: refine(node) solves a partial solution's next stage (pushing what it
  /// leads to); candidates are verified by accept_nearest. True when one is accepted.
  template <class Refine>
  bool run(const Robot& robot, const ClosedFormModel& model, const IkRequest& request, const JointVector& start,
           const Generated& g, Refine&& refine, JointVector& q, PoseError& errors) noexcept {
    FkCosSin fk_cs;
    Unpacked u;
    Node node{};
    while (pop(node)) {
      if (node.stage != kCandidate)
        refine(node);
      else if (accept_nearest(robot, model, request, g, node.index, start, fk_cs, u, q, errors))
        return true;
    }
    return false;
  }

 private:
  // Every root, position and family with its candidates: 4 + 16 + 32 is the most at once.
  static constexpr int kCapacity = 64;
  std::array<Node, kCapacity> nodes_;
  int count_ = 0;
};

/// The classes' staged searches for the nearest solution (NearestSearch), sharing the request's
/// start, copies and candidates; kHeld: on a 7-DoF arm's held chain, whose joints past the held
/// one are the robot's next.
template <bool kHeld>
class StagedSearch {
 public:
  StagedSearch(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
               const JointVector& start) noexcept
      : robot_(robot), model_(model), request_(request), start_(start), near_(robot, model, start) {
    g_.cands.labels = false;
  }

  Generated& generated() noexcept { return g_; }

  /// A spherical wrist's chain (or a 7-DoF arm's held chain, g's lock set). Stages: the roots (0:
  /// joint 2, or joint 0 where PositionerSetup::shoulder_first), positions (1: the other two of
  /// joints 0-2), wrist starts (2: joint 4), candidates. A held joint's term is the same for every
  /// candidate: it is left out.
  bool spherical(const PoeChain& chain, const SphericalSetup& setup, const double* pref, JointVector& q,
                 PoseError& errors) noexcept {
    const int rj = setup.pos.root_joint, other1 = rj == 0 ? 1 : 0, other2 = rj == 0 ? 2 : 1;
    SphericalStage stage;
    spherical_stage(chain, setup, request_.target, stage);
    PositionRoots roots;
    spherical_roots(setup, stage, pref, roots);
    for (int r = 0; r < roots.count; ++r)
      search_.push(term(rj, roots.items[static_cast<std::size_t>(r)].j[static_cast<std::size_t>(rj)].t), 0, r);
    PositionSolutions positions;
    std::array<double, PositionSolutions::kCapacity> position_bound;  // [0, positions.count) set
    std::array<WristStart, PositionSolutions::kCapacity> wrists;      // set at stage 1
    return search_.run(
        robot_, model_, request_, start_, g_,
        [&](const NearestSearch::Node& node) {
          const auto k = static_cast<std::size_t>(node.index);
          if (node.stage == 0) {
            const int first = positions.count;
            spherical_back(chain, setup, stage, roots.items[k], pref, positions);
            for (int p = first; p < positions.count; ++p) {
              const auto& j = positions.items[static_cast<std::size_t>(p)].j;
              const double b = node.bound + term(other1, j[static_cast<std::size_t>(other1)].t) +
                               term(other2, j[static_cast<std::size_t>(other2)].t);
              position_bound[static_cast<std::size_t>(p)] = b;
              search_.push(b, 1, p);
            }
          } else if (node.stage == 1) {
            WristStart& w = wrists[k];
            spherical_wrist_start(chain, setup, stage, positions.items[k], w);
            push_started(node, 4, w.t4, w.r4.count);
          } else {
            const int first = g_.cands.count;
            spherical_wrist_finish(chain, setup, stage, positions.items[k], wrists[k], pref, g_.cands);
            push_candidates(first, position_bound[k], {4, 3, 5});
          }
        },
        q, errors);
  }

  /// Three parallel axes. Stages: families (1: joints 0, 4 and 5), elbow starts (2: joint 2), candidates.
  bool parallel(const double* pref, JointVector& q, PoseError& errors) noexcept {
    const PoeChain& chain = model_.chain;
    const ParallelSetup& setup = model_.parallel;
    ParallelStage stage;
    parallel_stage(chain, setup, request_.target, pref, stage);
    ParallelWrists families;
    parallel_wrists(chain, setup, stage, pref, false, families);
    std::array<double, ParallelWrists::kCapacity> family_bound;  // [0, families.count) set
    std::array<ElbowStart, ParallelWrists::kCapacity> elbows;    // set at stage 1
    for (int f = 0; f < families.count; ++f) {
      const auto& j = families.items[static_cast<std::size_t>(f)].j;  // joints 0, 4 and 5
      const double b = term(0, j[0].t) + term(4, j[1].t) + term(5, j[2].t);
      family_bound[static_cast<std::size_t>(f)] = b;
      search_.push(b, 1, f);
    }
    return search_.run(
        robot_, model_, request_, start_, g_,
        [&](const NearestSearch::Node& node) {
          const auto k = static_cast<std::size_t>(node.index);
          if (node.stage == 1) {
            ElbowStart& e = elbows[k];
            parallel_elbow(chain, setup, stage, families.items[k], e);
            push_started(node, 2, e.t2, e.planar.rb.count);
          } else {
            const int first = g_.cands.count;
            parallel_finish(chain, setup, stage, families.items[k], elbows[k], pref, g_.cands);
            push_candidates(first, family_bound[k], {2, 1, 3});
          }
        },
        q, errors);
  }

 private:
  /// Joint k of the chain's term at value v: the robot's joint k, or k + 1 past a held one.
  double term(int k, double v) const noexcept {
    if constexpr (kHeld) return near_.term(k >= g_.lock ? k + 1 : k, v);
    return near_.term(k, v);
  }

  /// A stage's candidates: `bound` (their partial solution's) plus their other joints' terms.
  void push_candidates(int first, double bound, std::array<int, 3> joints) noexcept {
    for (int c = first; c < g_.cands.count; ++c) {
      const auto& v = g_.cands.items[static_cast<std::size_t>(c)].q;  // in the chain's order
      double d = bound;
      for (const int j : joints) d += term(j, v[static_cast<std::size_t>(j)]);
      search_.push(d, NearestSearch::kCandidate, c);
    }
  }

  /// A partial solution whose next stage gave one joint's values t[0, count): stage 2, its bound
  /// the nearest of them added.
  void push_started(const NearestSearch::Node& node, int joint, const std::array<double, 2>& t, int count) noexcept {
    double nearest = INFINITY;
    for (int i = 0; i < count; ++i) nearest = std::min(nearest, term(joint, t[static_cast<std::size_t>(i)]));
    search_.push(node.bound + nearest, 2, node.index);
  }

  const Robot& robot_;
  const ClosedFormModel& model_;
  const IkRequest& request_;
  const JointVector& start_;
  const NearestCopies near_;
  NearestSearch search_;
  Generated g_;
};

/// A 7-DoF arm's staged search on its held chain (built here only); false when the closed form
/// cannot hold the joint.
bool held_nearest(StagedSearch<true>& s, const ClosedFormModel& model,
                  const std::array<double, kMaxClosedFormJoints>& preferred, int n, int locked_joint,
                  double locked_value, JointVector& q, PoseError& errors) noexcept {
  PoeChain chain;
  SphericalSetup setup;
  std::array<double, kMaxClosedFormJoints> held_preferred{};
  if (!hold_joint(model, preferred, n, locked_joint, locked_value, s.generated(), chain, setup, held_preferred))
    return false;
  return s.spherical(chain, setup, held_preferred.data(), q, errors);
}

/// The classes with a staged solver (spherical wrist, three parallel axes, 7-DoF arms with a held
/// joint): the nearest solution best first. False when the class has none (the caller generates
/// every candidate).
bool staged_nearest(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                    const JointVector& start, int locked_joint, double locked_value, bool& found, JointVector& q,
                    PoseError& errors) noexcept {
  const KinematicClass kind = model.kind;
  if (kind != KinematicClass::spherical_wrist && kind != KinematicClass::three_parallel &&
      (kind != KinematicClass::spherical_shoulder_wrist || locked_joint == kArmAngle))
    return false;
  std::array<double, kMaxClosedFormJoints> preferred{};
  preferred_values(robot, start, preferred);
  if (kind == KinematicClass::spherical_shoulder_wrist) {
    StagedSearch<true> s(robot, model, request, start);
    found = held_nearest(s, model, preferred, static_cast<int>(robot.dof()), locked_joint, locked_value, q, errors);
    return true;
  }
  StagedSearch<false> s(robot, model, request, start);
  found = kind == KinematicClass::spherical_wrist
              ? s.spherical(model.chain, model.spherical, preferred.data(), q, errors)
              : s.parallel(preferred.data(), q, errors);
  return true;
}

}  // namespace

bool closed_form_nearest(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                         const JointVector& start, int locked_joint, double locked_value, JointVector& q,
                         PoseError& errors) noexcept {
  if (bool found = false; staged_nearest(robot, model, request, start, locked_joint, locked_value, found, q, errors))
    return found;
  // The other classes (planar, SCARA, a 7-DoF arm at an arm angle): one stage, every candidate.
  Generated g;
  bool ran = false;
  const NearestCopies near(robot, model, start);
  NearestSearch search;
  search.push(0.0, 0, 0);
  const bool found = search.run(
      robot, model, request, start, g,
      [&](const NearestSearch::Node&) {
        ran = generate(robot, model, request, start, locked_joint, locked_value, false, g);
        if (!ran) return;
        for (int c = 0; c < g.cands.count; ++c)  // no held joint here (those arms are staged): the robot's order
          search.push(near.distance(g.cands.items[static_cast<std::size_t>(c)].q.data(), kAllJoints),
                      NearestSearch::kCandidate, c);
      },
      q, errors);
  return ran && found;
}

}  // namespace dhik::detail
