// Running a class's closed form: candidates, the Newton polish, verification by FK, de-duplication.
#include "closed_form.hpp"

#include <Eigen/Cholesky>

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

bool polish_and_verify(const Robot& robot, const IkRequest& request, JointVector& q, PoseError& errors, bool& near,
                       std::uint32_t fixed) noexcept {
  near = false;
  const bool full = all_weighted(request.weights);
  Jacobian jac;
  MaskedError m{};
  JointVector previous = q;
  double previous_error = INFINITY;
  for (int step = 0;; ++step) {
    const Transform pose = fk_unchecked(robot, q);
    m = weighted_error(request, pose, full, errors);
    if (!std::isfinite(m.position) || !std::isfinite(m.orientation)) return false;
    const double error = m.position + m.orientation;
    if (error > 0.5 * previous_error) {  // no longer converging: keep the better one
      if (error > previous_error) {
        q = previous;
        m = weighted_error(request, fk_unchecked(robot, q), full, errors);
      }
      break;
    }
    if ((m.position <= kPolishPosition && m.orientation <= kPolishOrientation) || step == 4) break;
    previous = q;
    previous_error = error;
    // dq = J^T (J J^T + lambda I)^-1 e on the weighted rows: Newton's step where J is regular.
    fk_jacobian_unchecked(robot, q, jac);
    Vector6 e = twist_error(request.target, pose);
    for (int r = 0; r < 6; ++r)
      if (!(request.weights[r] > 0)) {
        e[r] = 0;
        jac.row(r).setZero();
      }
    for (Eigen::Index c = 0; c < jac.cols(); ++c)
      if (fixed & (1u << c)) jac.col(c).setZero();
    Eigen::Matrix<double, 6, 6> a = jac * jac.transpose();
    const double lambda = 1e-14 * (a.trace() + 1e-300);
    a.diagonal().array() += lambda;
    const Vector6 y = a.ldlt().solve(e);
    const JointVector dq = jac.transpose() * y;
    if (!dq.allFinite()) return false;
    q += dq;
  }
  const bool ok = m.position <= kVerifyPosition && m.orientation <= kVerifyOrientation;
  near = !ok && m.position <= 1e-6 && m.orientation <= 1e-6;
  return ok;
}

bool same_solution(const Robot& robot, const JointVector& a, const JointVector& b) noexcept {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double d = a[i] - b[i];
    if (robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute && std::abs(d) > std::numbers::pi)
      d -= kTwoPi * round_nearest(d / kTwoPi);
    if (!(std::abs(d) <= kSameSolution)) return false;
  }
  return true;
}

void request_start(const Robot& robot, const IkRequest& request, JointVector& start) noexcept {
  if (request.start.size() == static_cast<Eigen::Index>(robot.dof()))
    start = request.start;
  else
    mid_configuration(robot, start);
}

bool closed_form_solutions(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                           const JointVector& start, int locked_joint, double locked_value,
                           BaseSolutions& out) noexcept {
  out.count = 0;
  out.doubtful = false;
  const auto n = static_cast<int>(robot.dof());
  Candidates cands;
  // Free joints take the start's values: prismatic ones within their limits, revolute ones wrapped
  // when the start is absurdly far (their copies go near it later).
  std::array<double, kMaxClosedFormJoints> preferred{};
  for (int i = 0; i < n; ++i) {
    const Joint& j = robot.joints()[static_cast<std::size_t>(i)];
    double v = start[i];
    if (j.type == JointType::prismatic)
      v = std::clamp(v, j.limits->lower, j.limits->upper);
    else if (std::abs(v) > kFarStart)
      v = wrap_angle(v);
    preferred[static_cast<std::size_t>(i)] = v;
  }
  int lock = -1;
  double lock_value = 0;
  switch (model.kind) {
    case KinematicClass::spherical_wrist:
      solve_spherical(model.chain, model.spherical, request.target, preferred.data(), cands);
      break;
    case KinematicClass::three_parallel:
      solve_parallel(model.chain, model.parallel, request.target, preferred.data(), cands);
      break;
    case KinematicClass::planar:
    case KinematicClass::scara:
      solve_planar(model.chain, model.planar, request.target, preferred.data(), cands);
      break;
    case KinematicClass::spherical_shoulder_wrist: {
      if (locked_joint < 0 || locked_joint > 2 || !(model.lockable & (1u << locked_joint))) return false;
      lock = locked_joint;
      lock_value = std::isfinite(locked_value) ? locked_value : preferred[static_cast<std::size_t>(lock)];
      if (std::abs(lock_value) > kFarStart) lock_value = wrap_angle(lock_value);
      const PoeChain chain = lock_joint(model.chain, lock, lock_value);
      SphericalSetup setup;
      if (!prepare_spherical(chain, setup)) return false;
      std::array<double, kMaxClosedFormJoints> pref6{};
      for (int i = 0, k = 0; i < n; ++i)
        if (i != lock) pref6[static_cast<std::size_t>(k++)] = preferred[static_cast<std::size_t>(i)];
      solve_spherical(chain, setup, request.target, pref6.data(), cands);
      break;
    }
    case KinematicClass::general:
      return false;
  }
  // The locked joint's cos and sin, once.
  double lock_c = 1, lock_s = 0;
  if (lock >= 0) sincos(lock_value, lock_s, lock_c);
  const bool full = all_weighted(request.weights);
  FkCosSin fk_cs;
  for (int c = 0; c < cands.count; ++c) {
    const Candidate& cand = cands.items[static_cast<std::size_t>(c)];
    JointVector q(n);
    // With a lock, the chain's bits move to the robot's order.
    std::uint32_t free = lock >= 0 ? 0u : cand.free, preset = lock >= 0 ? 1u << lock : cand.preset;
    // The verifying FK's inputs: each row's cos and sin of theta and its d, offsets included.
    std::array<double, kMaxClosedFormJoints> ct{}, st{}, dv{};
    for (int i = 0, k = 0; i < n; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      double cq, sq;
      if (i == lock) {
        q[i] = lock_value;
        cq = lock_c;
        sq = lock_s;
      } else {
        const auto kk = static_cast<std::size_t>(k);
        q[i] = cand.q[kk];
        cq = cand.c[kk];
        sq = cand.s[kk];
        if (lock >= 0 && (cand.free & (1u << k))) free |= 1u << i;
        if (lock >= 0 && (cand.preset & (1u << k))) preset |= 1u << i;
        ++k;
      }
      if (robot.joints()[ii].type == JointType::revolute) {
        ct[ii] = cq * model.cos_theta[ii] - sq * model.sin_theta[ii];
        st[ii] = sq * model.cos_theta[ii] + cq * model.sin_theta[ii];
        dv[ii] = model.d[ii];
      } else {
        ct[ii] = model.cos_theta[ii];
        st[ii] = model.sin_theta[ii];
        dv[ii] = model.d[ii] + q[i];
      }
    }
    if (!q.allFinite()) continue;
    PoseError errors;
    MaskedError m{};
    const Transform pose = fk_cs(robot, ct.data(), st.data(), dv.data());
    m = weighted_error(request, pose, full, errors);
    bool polished = false;
    if (!(m.position <= kPolishPosition && m.orientation <= kPolishOrientation)) {
      // A polish, not a search: a candidate far off (another branch's position with the wrong
      // orientation, say) is no solution.
      if (!(m.position <= kPolishReach * (1 + robot.reach_bound()) && m.orientation <= kPolishReach)) continue;
      bool near = false;
      if (!polish_and_verify(robot, request, q, errors, near, preset)) {
        out.doubtful = out.doubtful || near;
        continue;
      }
      polished = true;
    }
    if (polished)
      for (int i = 0; i < n; ++i)
        if (robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute && i != lock)
          q[i] = wrap_angle(q[i]);
    bool duplicate = false;
    for (int b = 0; b < out.count && !duplicate; ++b) {
      BaseSolution& other = out.items[static_cast<std::size_t>(b)];
      if (same_solution(robot, other.q, q)) {
        duplicate = true;
        other.singular = other.singular || cand.singular;
        other.free |= free;
        if (errors.position + errors.orientation < other.position_error + other.orientation_error) {
          other.q = q;  // keep the more accurate of the two
          other.position_error = errors.position;
          other.orientation_error = errors.orientation;
        }
      }
    }
    if (duplicate || out.count == BaseSolutions::kCapacity) continue;
    BaseSolution& s = out.items[static_cast<std::size_t>(out.count++)];
    s.q = q;
    s.position_error = errors.position;
    s.orientation_error = errors.orientation;
    s.singular = cand.singular || free != 0;
    s.free = free;
    s.branch = cand.branch;
  }
  return true;
}

}  // namespace dhik::detail
