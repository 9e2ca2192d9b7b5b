// Running a class's closed form: candidates, the Newton polish, verification by FK, de-duplication.
#include "closed_form.hpp"

#include <Eigen/Cholesky>
#include <bit>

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
  const double* pa = a.data();
  const double* pb = b.data();
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double d = std::abs(pa[i] - pb[i]);
    if (d <= kSameSolution) continue;
    // Mostly decided here: distinct solutions differ by more than kSameSolution and less than pi.
    if (!(d > std::numbers::pi) || robot.joints()[static_cast<std::size_t>(i)].type != JointType::revolute)
      return false;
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

namespace {

/// A class's candidates for one request, in the robot's joint order once read through `joint`.
struct Generated {
  Candidates cands;
  int lock = -1;  ///< the held joint (7-DoF arms), else -1
  double lock_value = 0, lock_c = 1, lock_s = 0;
};

/// The values free joints take: the start's, prismatic ones within their limits, revolute ones
/// wrapped when the start is absurdly far (their copies go near it later).
void preferred_values(const Robot& robot, const JointVector& start,
                      std::array<double, kMaxClosedFormJoints>& preferred) noexcept {
  for (Eigen::Index i = 0; i < start.size(); ++i) {
    const Joint& j = robot.joints()[static_cast<std::size_t>(i)];
    double v = start[i];
    if (j.type == JointType::prismatic)
      v = std::clamp(v, j.limits->lower, j.limits->upper);
    else if (std::abs(v) > kFarStart)
      v = wrap_angle(v);
    preferred[static_cast<std::size_t>(i)] = v;
  }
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
      if (locked_joint < 0 || locked_joint > 2 || !(model.lockable & (1u << locked_joint))) return false;
      g.lock = locked_joint;
      g.lock_value = std::isfinite(locked_value) ? locked_value : preferred[static_cast<std::size_t>(g.lock)];
      if (std::abs(g.lock_value) > kFarStart) g.lock_value = wrap_angle(g.lock_value);
      sincos(g.lock_value, g.lock_s, g.lock_c);
      const PoeChain chain = lock_joint(model.chain, g.lock, g.lock_value, g.lock_c, g.lock_s);
      SphericalSetup setup;
      if (!prepare_spherical(chain, setup)) return false;
      std::array<double, kMaxClosedFormJoints> pref6{};
      for (int i = 0, k = 0; i < n; ++i)
        if (i != g.lock) pref6[static_cast<std::size_t>(k++)] = preferred[static_cast<std::size_t>(i)];
      solve_spherical(chain, setup, request.target, pref6.data(), g.cands);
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
};

/// Row i's inputs to the verifying FK: cos and sin of theta (its offset added) and d.
inline void fk_input(const Robot& robot, const ClosedFormModel& model, std::size_t i, double cq, double sq, double q,
                     Unpacked& u) noexcept {
  if (robot.joints()[i].type == JointType::revolute) {
    u.ct[i] = cq * model.cos_theta[i] - sq * model.sin_theta[i];
    u.st[i] = sq * model.cos_theta[i] + cq * model.sin_theta[i];
    u.dv[i] = model.d[i];
  } else {
    u.ct[i] = model.cos_theta[i];
    u.st[i] = model.sin_theta[i];
    u.dv[i] = model.d[i] + q;
  }
}

void unpack(const Robot& robot, const ClosedFormModel& model, const Generated& g, const Candidate& cand, Unpacked& u,
            bool fk_inputs = true) noexcept {
  const auto n = static_cast<int>(robot.dof());
  u.q.resize(n);
  if (g.lock < 0) {  // the chain's order is the robot's
    u.free = cand.free;
    u.preset = cand.preset;
    for (int i = 0; i < n; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      u.q[i] = cand.q[ii];
      if (fk_inputs) fk_input(robot, model, ii, cand.c[ii], cand.s[ii], u.q[i], u);
    }
    return;
  }
  // With a lock, the chain's bits move to the robot's order.
  u.free = g.lock >= 0 ? 0u : cand.free;
  u.preset = g.lock >= 0 ? 1u << g.lock : cand.preset;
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
      if (g.lock >= 0 && (cand.free & (1u << k))) u.free |= 1u << i;
      if (g.lock >= 0 && (cand.preset & (1u << k))) u.preset |= 1u << i;
      ++k;
    }
    if (fk_inputs) fk_input(robot, model, ii, cq, sq, u.q[i], u);
  }
}

/// Verifies u by FK (polishing it first where it is near but not within kPolish*): true when it
/// is a solution; u.q is then the (polished, wrapped) solution and `errors` its full-pose errors.
bool verify(const Robot& robot, const IkRequest& request, int lock, FkCosSin& fk_cs, Unpacked& u, PoseError& errors,
            bool& doubtful) noexcept {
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
  if (!polish_and_verify(robot, request, u.q, errors, near, u.preset)) {
    doubtful = doubtful || near;
    return false;
  }
  for (Eigen::Index i = 0; i < u.q.size(); ++i)
    if (robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute && i != lock)
      u.q[i] = wrap_angle(u.q[i]);
  return true;
}

}  // namespace

bool closed_form_solutions(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                           const JointVector& start, int locked_joint, double locked_value,
                           BaseSolutions& out) noexcept {
  out.count = 0;
  out.doubtful = false;
  Generated g;
  if (!generate(robot, model, request, start, locked_joint, locked_value, true, g)) return false;
  FkCosSin fk_cs;
  Unpacked u;
  for (int c = 0; c < g.cands.count; ++c) {
    const Candidate& cand = g.cands.items[static_cast<std::size_t>(c)];
    unpack(robot, model, g, cand, u);
    PoseError errors;
    if (!verify(robot, request, g.lock, fk_cs, u, errors, out.doubtful)) continue;
    bool duplicate = false;
    for (int b = 0; b < out.count && !duplicate; ++b) {
      BaseSolution& other = out.items[static_cast<std::size_t>(b)];
      if (same_solution(robot, other.q, u.q)) {
        duplicate = true;
        other.singular = other.singular || cand.singular;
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
    s.singular = cand.singular || u.free != 0;
    s.free = u.free;
    s.branch = cand.branch;
  }
  return true;
}

namespace {

/// The squared distances from the start of each joint's copy nearest it within the limits, for
/// one request: distance(v, mask) sums them over the joints in `mask` of values v (robot order),
/// +inf when one has no copy within its limits or is not finite. The start's side is set once:
/// a revolute joint's nearest copy is then one rounding, and joint_copies runs only where that copy
/// falls outside the limits.
class NearestCopies {
 public:
  NearestCopies(const Robot& robot, const JointVector& start) noexcept : robot_(robot), start_(start) {
    n_ = static_cast<int>(start.size());
    for (int i = 0; i < n_ && i < kMaxClosedFormJoints; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const Joint& j = robot.joints()[k];
      kind_[k] = j.type == JointType::prismatic ? Kind::prismatic
                 : std::abs(start[i]) <= kFarStart ? Kind::rounded
                                                   : Kind::general;
      lo_[k] = j.limits ? j.limits->lower - kLimitTolerance : -INFINITY;
      hi_[k] = j.limits ? j.limits->upper + kLimitTolerance : INFINITY;
    }
  }

  double distance(const double* v, std::uint32_t mask) const noexcept {
    double d = 0;
    if (n_ < 32) mask &= (1u << n_) - 1;
    for (; mask != 0; mask &= mask - 1) {  // the joints in mask, lowest first
      const int i = std::countr_zero(mask);
      d += term(i, v[i]);
    }
    return d;
  }

 private:
  enum class Kind : std::uint8_t { prismatic, rounded, general };

  double term(int i, double v) const noexcept {
    const auto k = static_cast<std::size_t>(i);
    const double s = start_[i];
    if (i < kMaxClosedFormJoints) {
      if (kind_[k] == Kind::prismatic)  // a NaN fails the comparisons
        return v >= lo_[k] && v <= hi_[k] ? distance_term(v, s) : INFINITY;
      if (kind_[k] == Kind::rounded) {
        constexpr double kTwoPi = 2 * std::numbers::pi, kInverse = 1 / kTwoPi;
        const double x = v + kTwoPi * round_nearest((s - v) * kInverse);  // the copy nearest the start
        if (x >= lo_[k] && x <= hi_[k]) return distance_term(x, s);
      }
    }
    // The nearest copy is outside the limits (or v is not finite): the one nearest within, if any.
    if (!std::isfinite(v)) return INFINITY;
    const JointCopies jc = joint_copies(robot_.joints()[k], v, s);
    if (!jc.within) return INFINITY;
    return distance_term(jc.first + 2 * std::numbers::pi * jc.nearest, s);
  }

  const Robot& robot_;
  const JointVector& start_;
  int n_ = 0;
  std::array<Kind, kMaxClosedFormJoints> kind_{};
  std::array<double, kMaxClosedFormJoints> lo_{}, hi_{};
};

constexpr std::uint32_t kAllJoints = ~0u;

/// Verifies candidate c of g as the nearest solution: within the request's tolerances, and with
/// its copies nearest the start within the limits, into q.
bool accept_nearest(const Robot& robot, const ClosedFormModel& model, const IkRequest& request, const Generated& g,
                    int c, const JointVector& start, FkCosSin& fk_cs, Unpacked& u, JointVector& q,
                    PoseError& errors) noexcept {
  bool doubtful = false;
  unpack(robot, model, g, g.cands.items[static_cast<std::size_t>(c)], u);
  if (!verify(robot, request, g.lock, fk_cs, u, errors, doubtful)) return false;
  if (errors.position > request.position_tolerance || errors.orientation > request.orientation_tolerance) return false;
  for (Eigen::Index i = 0; i < u.q.size(); ++i) {
    const JointCopies jc = joint_copies(robot.joints()[static_cast<std::size_t>(i)], u.q[i], start[i]);
    if (!jc.within) return false;
    u.q[i] = jc.first + 2 * std::numbers::pi * jc.nearest;
  }
  q = u.q;
  return true;
}

/// The nearest solution, best first, over groups of candidates (the positions of a spherical
/// wrist, the families of three parallel axes; or one group of every candidate): bound[k] is the
/// distance of group k's candidates over the joints in `counted`, whose values they share (+inf:
/// none within the limits), so a lower bound on their distance; expand(k, cands) appends them to
/// g's candidates. Groups are expanded nearest bound first and the candidates verified nearest
/// first, while no unexpanded group could hold a nearer one: the same answer as verifying every
/// candidate in order, with usually one group expanded.
template <std::size_t kGroups, class Expand>
bool best_first(const Robot& robot, const ClosedFormModel& model, const IkRequest& request, const JointVector& start,
                const NearestCopies& near, int groups, const std::array<double, kGroups>& bound, std::uint32_t counted, Generated& g,
                Expand&& expand, JointVector& q, PoseError& errors) noexcept {
  std::array<int, kGroups> order{};
  int m = 0;
  for (int k = 0; k < groups; ++k)
    if (bound[static_cast<std::size_t>(k)] < INFINITY) order[static_cast<std::size_t>(m++)] = k;
  for (int k = 1; k < m; ++k)  // insertion sort: a handful of groups
    for (int j = k; j > 0 && bound[static_cast<std::size_t>(order[static_cast<std::size_t>(j)])] <
                                 bound[static_cast<std::size_t>(order[static_cast<std::size_t>(j - 1)])];
         --j)
      std::swap(order[static_cast<std::size_t>(j)], order[static_cast<std::size_t>(j - 1)]);
  g.cands.labels = false;
  std::array<double, Candidates::kCapacity> distance{};
  std::array<bool, Candidates::kCapacity> pending{};
  FkCosSin fk_cs;
  Unpacked u;
  int next = 0;
  while (true) {
    int best = -1;
    for (int c = 0; c < g.cands.count; ++c)
      if (pending[static_cast<std::size_t>(c)] &&
          (best < 0 || distance[static_cast<std::size_t>(c)] < distance[static_cast<std::size_t>(best)]))
        best = c;
    const double next_bound =
        next < m ? bound[static_cast<std::size_t>(order[static_cast<std::size_t>(next)])] : INFINITY;
    if (best >= 0 && distance[static_cast<std::size_t>(best)] <= next_bound) {
      pending[static_cast<std::size_t>(best)] = false;
      if (accept_nearest(robot, model, request, g, best, start, fk_cs, u, q, errors)) return true;
      continue;
    }
    if (next == m) return false;
    const int first = g.cands.count;
    const int group = order[static_cast<std::size_t>(next++)];
    expand(group, g.cands);
    for (int c = first; c < g.cands.count; ++c) {
      const Candidate& cand = g.cands.items[static_cast<std::size_t>(c)];
      const double* values = cand.q.data();  // in the robot's order without a lock
      if (g.lock >= 0) {
        unpack(robot, model, g, cand, u, false);
        values = u.q.data();
      }
      const double d = near.distance(values, kAllJoints & ~counted);
      pending[static_cast<std::size_t>(c)] = d < INFINITY;
      distance[static_cast<std::size_t>(c)] = d + bound[static_cast<std::size_t>(group)];
    }
  }
}

/// The classes with a staged solver (spherical wrist, three parallel axes): the nearest solution
/// best first. False when the class has none (the caller generates every candidate).
bool staged_nearest(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                    const JointVector& start, bool& found, JointVector& q, PoseError& errors) noexcept {
  std::array<double, kMaxClosedFormJoints> preferred{};
  preferred_values(robot, start, preferred);
  // Each group's bound: the distance over the joints it fixes (values in robot order).
  auto search = [&]<std::size_t kGroups>(int groups, const std::array<std::array<double, 6>, kGroups>& values,
                                         std::uint32_t counted, auto&& expand) {
    const NearestCopies near(robot, start);
    std::array<double, kGroups> bound{};
    for (int k = 0; k < groups; ++k)
      bound[static_cast<std::size_t>(k)] = near.distance(values[static_cast<std::size_t>(k)].data(), counted);
    Generated g;
    found = best_first(robot, model, request, start, near, groups, bound, counted, g, expand, q, errors);
    return true;
  };
  if (model.kind == KinematicClass::spherical_wrist) {
    SphericalStage stage;
    spherical_stage(model.chain, model.spherical, request.target, stage);
    PositionSolutions positions;
    spherical_positions(model.chain, model.spherical, stage, preferred.data(), positions);
    std::array<std::array<double, 6>, PositionSolutions::kCapacity> values;  // [0, count) set
    for (int p = 0; p < positions.count; ++p) {
      const auto& j = positions.items[static_cast<std::size_t>(p)].j;
      values[static_cast<std::size_t>(p)] = {j[0].t, j[1].t, j[2].t, 0, 0, 0};
    }
    return search(positions.count, values, 0b000111u, [&](int p, Candidates& out) {
      spherical_wrists(model.chain, model.spherical, stage, positions.items[static_cast<std::size_t>(p)],
                       preferred.data(), out);
    });
  }
  if (model.kind == KinematicClass::three_parallel) {
    ParallelStage stage;
    parallel_stage(model.chain, model.parallel, request.target, preferred.data(), stage);
    ParallelWrists wrists;
    parallel_wrists(model.chain, model.parallel, stage, preferred.data(), false, wrists);
    std::array<std::array<double, 6>, ParallelWrists::kCapacity> values;  // [0, count) set
    for (int f = 0; f < wrists.count; ++f) {
      const auto& j = wrists.items[static_cast<std::size_t>(f)].j;  // joints 0, 4 and 5
      values[static_cast<std::size_t>(f)] = {j[0].t, 0, 0, 0, j[1].t, j[2].t};
    }
    return search(wrists.count, values, 0b110001u, [&](int f, Candidates& out) {
      parallel_finish(model.chain, model.parallel, stage, wrists.items[static_cast<std::size_t>(f)], preferred.data(),
                      out);
    });
  }
  return false;
}

}  // namespace

bool closed_form_nearest(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                         const JointVector& start, int locked_joint, double locked_value, JointVector& q,
                         PoseError& errors) noexcept {
  if (bool found = false; staged_nearest(robot, model, request, start, found, q, errors)) return found;
  // The other classes: one group, every candidate.
  Generated g;
  bool ran = false;
  const std::array<double, 1> whole{0.0};
  const NearestCopies near(robot, start);
  const bool found = best_first(
      robot, model, request, start, near, 1, whole, 0u, g,
      [&](int, Candidates&) { ran = generate(robot, model, request, start, locked_joint, locked_value, false, g); }, q,
      errors);
  return ran && found;
}

}  // namespace dhik::detail
