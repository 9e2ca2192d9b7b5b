// Recognising a robot's kinematic class from its joint axes, and the constants of each class's
// closed form.
#include "analytic_model.hpp"

#include <Eigen/SVD>

#include "dhik/geometry.hpp"
#include "dhik/kinematics.hpp"
#include "robot_access.hpp"

namespace dhik {

const char* to_string(KinematicClass kind) noexcept {
  switch (kind) {
    case KinematicClass::general:
      return "general";
    case KinematicClass::spherical_wrist:
      return "spherical_wrist";
    case KinematicClass::three_parallel:
      return "three_parallel";
    case KinematicClass::planar:
      return "planar";
    case KinematicClass::scara:
      return "scara";
    case KinematicClass::spherical_shoulder_wrist:
      return "spherical_shoulder_wrist";
  }
  return "unknown";
}

const char* describe(KinematicClass kind) noexcept {
  switch (kind) {
    case KinematicClass::general:
      return "no closed form: solved numerically";
    case KinematicClass::spherical_wrist:
      return "axes 4, 5, 6 meet in a point: closed form (Pieper), up to 8 solutions";
    case KinematicClass::three_parallel:
      return "axes 2, 3, 4 parallel: closed form, up to 8 solutions";
    case KinematicClass::planar:
      return "all axes parallel: closed form, up to 2 solutions";
    case KinematicClass::scara:
      return "parallel revolute axes and a prismatic joint along them: closed form, up to 2 solutions";
    case KinematicClass::spherical_shoulder_wrist:
      return "axes 1-3 and 5-7 meet in points: closed form for a fixed joint 1, 2 or 3 or a fixed arm angle, up to 8 "
             "solutions";
  }
  return "unknown";
}

KinematicClass classify(const Robot& robot) noexcept { return detail::closed_form_model(robot).kind; }
KinematicClass Robot::kinematic_class() const noexcept { return classify(*this); }

const char* to_string(SolveMethod method) noexcept {
  return method == SolveMethod::closed_form ? "closed_form" : "numerical";
}

namespace detail {

namespace {

/// Below this (relative) a row of a 2 x 2 system, or its determinant, counts as zero: the
/// geometry is treated as its special case (intersecting or parallel axes) and the Newton polish
/// takes up the difference. Between it and kIllConditioned both readings are tried.
constexpr double kRankOne = 1e-7;
constexpr double kIllConditioned = 1e-3;
/// Wrist axes closer than this to parallel make no usable wrist.
constexpr double kWristAngle = 1e-6;

Line line(const PoeJoint& j) { return {j.o, j.h}; }

/// A unit vector normal to h.
Eigen::Vector3d normal_to(const Eigen::Vector3d& h) {
  const Eigen::Vector3d seed = std::abs(h.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (seed - seed.dot(h) * h).normalized();
}

/// R(h, t) v's parts in the plane with basis (a, b): k = (h.v) h, c = v - k, s = h x c.
PlaneTurn turn_in_plane(const Eigen::Vector3d& h, const Eigen::Vector3d& v, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  const double kv = h.dot(v);
  const Eigen::Vector3d c = v - kv * h, s = h.cross(c);
  auto plane = [&](const Eigen::Vector3d& x) { return std::array<double, 2>{a.dot(x), b.dot(x)}; };
  return {plane(kv * h), plane(c), plane(s)};
}

/// A wrist label x . (h x R(h, t) v) = cos t fc + sin t fs.
void label_turn(const Eigen::Vector3d& h, const Eigen::Vector3d& v, const Eigen::Vector3d& x, double& fc, double& fs) {
  const Eigen::Vector3d c = v - h.dot(v) * h, s = h.cross(c);
  fc = x.dot(h.cross(c));
  fs = x.dot(h.cross(s));
}

PoeChain make_chain(const Robot& robot) {
  PoeChain c;
  c.n = static_cast<int>(robot.dof());
  const std::vector<Line> axes = joint_axes(robot);
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    PoeJoint& j = c.joints[i];
    j.h = axes[i].direction;
    j.o = axes[i].point;
    j.revolute = robot.joints()[i].type == JointType::revolute;
    if (const auto& lim = robot.joints()[i].limits) {
      j.lower = lim->lower;
      j.upper = lim->upper;
    }
  }
  c.home = fk(robot, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.dof())));
  return c;
}

/// The 2 x 2 system's rank from its rows' sizes (each against its own scale) and their angle; its size
/// (Frobenius norm) too. `ill`: ill-conditioned (Rank::two_ill), or read as rank one though it is
/// not to the rounding (exactly rank one, as where axes 1 and 2 meet on puma560 and stanford, is not).
void choose_rank(const std::array<std::array<double, 2>, 2>& mu, const std::array<double, 2>& scale,
                 PositionerSetup::Rank& rank, int& dominant, double& kappa, double& det, double& size, bool& ill) {
  const double n0 = norm2(mu[0][0], mu[0][1]), n1 = norm2(mu[1][0], mu[1][1]);
  size = norm2(n0, n1);
  const double r0 = n0 / scale[0], r1 = n1 / scale[1];
  det = mu[0][0] * mu[1][1] - mu[0][1] * mu[1][0];
  dominant = r0 >= r1 ? 0 : 1;
  const double sine = n0 > 0 && n1 > 0 ? std::abs(det) / (n0 * n1) : 0.0;
  const double weakest = std::min({r0, r1, sine});
  rank = weakest <= kRankOne          ? PositionerSetup::Rank::one
         : weakest <= kIllConditioned ? PositionerSetup::Rank::two_ill
                                      : PositionerSetup::Rank::two;
  const auto& d = mu[static_cast<std::size_t>(dominant)];
  const auto& o = mu[static_cast<std::size_t>(1 - dominant)];
  const double dd = d[0] * d[0] + d[1] * d[1];
  kappa = dd > 0 ? (o[0] * d[0] + o[1] * d[1]) / dd : 0.0;
  ill = rank == PositionerSetup::Rank::two_ill || (rank == PositionerSetup::Rank::one && weakest > kRoundingUlps);
}

/// The positioner's forward map: where joints 0-2 at (t0, t1, t2) take w0, and its Jacobian.
Eigen::Matrix3d positioner_jacobian(const std::array<PoeJoint, 3>& j, const Eigen::Vector3d& w0,
                                    const std::array<double, 3>& t) {
  Rigid g;
  std::array<Eigen::Vector3d, 3> h, o;
  for (std::size_t k = 0; k < 3; ++k) {
    h[k] = g.r * j[k].h;
    o[k] = g(j[k].o);
    double c = 1, sn = 0;
    if (j[k].revolute) sincos(t[k], sn, c);
    const Rigid m = j[k].revolute ? revolute_motion(j[k].h, j[k].o, c, sn) : prismatic_motion(j[k].h, t[k]);
    g = g * m;
  }
  const Eigen::Vector3d w = g(w0);
  Eigen::Matrix3d jac;
  for (std::size_t k = 0; k < 3; ++k)
    jac.col(static_cast<Eigen::Index>(k)) = j[k].revolute ? Eigen::Vector3d(h[k].cross(w - o[k])) : h[k];
  return jac;
}

/// The three joints can move the point in every direction somewhere (a full-rank Jacobian at one
/// of a few seeded configurations): otherwise the positioner is degenerate.
bool positioner_has_full_rank(const std::array<PoeJoint, 3>& j, const Eigen::Vector3d& w0, double length) {
  Rng rng(0x5eed);
  for (int trial = 0; trial < 6; ++trial) {
    std::array<double, 3> t{};
    for (std::size_t k = 0; k < 3; ++k) {
      const bool bounded = std::isfinite(j[k].lower) && std::isfinite(j[k].upper);
      t[k] = j[k].revolute ? rng.uniform(-3.0, 3.0)
                           : (bounded ? rng.uniform(j[k].lower, j[k].upper) : rng.uniform(-length, length));
    }
    Eigen::Matrix3d jac = positioner_jacobian(j, w0, t);
    for (Eigen::Index c = 0; c < 3; ++c) {  // revolute columns in m, prismatic unitless: scale alike
      const double n = jac.col(c).norm();
      if (n > 0) jac.col(c) /= n;
    }
    // Unit columns: sigma_max <= sqrt(3), so |det| = sigma_1 sigma_2 sigma_3 > 1e-7 makes sigma_3 >
    // 1e-7 / 3, above 1e-8 sigma_max. A solve with a held joint runs this every time: the SVD only
    // where the determinant is small.
    if (std::abs(jac.determinant()) > 1e-7) return true;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(jac);
    const auto& sv = svd.singularValues();
    if (sv[2] > 1e-8 * sv[0]) return true;
  }
  return false;
}

/// PositionerSetup::shoulder_first: three revolute joints, axes 1 and 2 parallel (p12, their
/// relation, as the UR class tests it), links of some length, and a rank-two system (rank one needs
/// no quartic).
void prepare_shoulder_first(const AxisPair& p12, PositionerSetup& ps) {
  if (!ps.rev[0] || !ps.rev[1] || !ps.rev[2] || ps.rank == PositionerSetup::Rank::one) return;
  if (p12.relation != AxisRelation::parallel) return;
  const Eigen::Vector3d &h0 = ps.h[0], &h1 = ps.h[1], &o0 = ps.o[0];
  if (!(h0.cross(h1).norm() > kAxisAngleTolerance)) return;
  auto plane = [&](const Eigen::Vector3d& p) { return std::array<double, 2>{ps.ea.dot(p), ps.eb.dot(p)}; };
  ps.arm_a = plane(ps.o[1]);
  ps.arm_b = plane(ps.o[2]);
  ps.arm_c = plane(ps.w0);
  if (!(norm2(ps.arm_b[0] - ps.arm_a[0], ps.arm_b[1] - ps.arm_a[1]) > kAxisLengthTolerance) ||
      !(norm2(ps.arm_c[0] - ps.arm_b[0], ps.arm_c[1] - ps.arm_b[1]) > kAxisLengthTolerance))
    return;
  ps.hh01 = h0.dot(h1);
  ps.p01 = h1 - ps.hh01 * h0;
  ps.q01 = h0.cross(h1);
  ps.g01 = h1.dot(ps.w0 - o0);
  ps.sign2 = ps.h[2].dot(h1) > 0 ? 1.0 : -1.0;
  ps.shoulder_first = true;
  ps.root_joint = 0;
}

/// Joints 1 and 2 revolute about parallel axes (PositionerSetup::parallel12), from ps.rev and ps.h.
bool revolute_parallel12(const PositionerSetup& ps) {
  return ps.rev[1] && ps.rev[2] && !(ps.h[1].cross(ps.h[2]).norm() > kAxisAngleTolerance);
}

bool prepare_positioner(const std::array<PoeJoint, 3>& j, const Eigen::Vector3d& w0, PositionerSetup& ps) {
  for (std::size_t k = 0; k < 3; ++k) {
    ps.rev[k] = j[k].revolute;
    ps.h[k] = j[k].h;
    ps.o[k] = j[k].o;
  }
  ps.w0 = w0;
  double length = 0;  // the positioner's size, for relative tests
  for (std::size_t k = 0; k < 3; ++k) length = std::max(length, (w0 - j[k].o).norm());
  for (std::size_t k = 0; k < 3; ++k)
    if (!j[k].revolute && std::isfinite(j[k].lower))
      length = std::max({length, std::abs(j[k].lower), std::abs(j[k].upper)});
  length = std::max(length, 1e-6);
  ps.length = length;
  ps.parallel12 = revolute_parallel12(ps);
  if (!positioner_has_full_rank(j, w0, length)) return false;

  const Eigen::Vector3d &h0 = ps.h[0], &h1 = ps.h[1], &h2 = ps.h[2];
  if (ps.rev[0] && ps.rev[1]) {  // the common normal's feet: the equations are best conditioned there
    const AxisPair ap = relate(line(j[0]), line(j[1]));
    ps.o[0] = ap.on_a;
    ps.o[1] = ap.on_b;
  }
  ps.u0 = normal_to(h0);  // joint 0 revolute: the plane its SP1 turns in
  ps.v0 = h0.cross(ps.u0);
  if (ps.rev[1]) {
    ps.ea = normal_to(h1);
    ps.eb = h1.cross(ps.ea);
    std::array<Eigen::Vector3d, 2> m;
    std::array<double, 2> scale{};
    if (ps.rev[0]) {
      m = {2.0 * (ps.o[1] - ps.o[0]), h0};
      scale = {2.0 * length, 1.0};
    } else {
      m = {ps.u0, ps.v0};
      scale = {1.0, 1.0};
    }
    for (std::size_t i = 0; i < 2; ++i) {
      ps.mu[i] = {m[i].dot(ps.ea), m[i].dot(ps.eb)};
      ps.mh[i] = m[i].dot(h1);
    }
    ps.o10 = (ps.o[1] - ps.o[0]).squaredNorm();
    choose_rank(ps.mu, scale, ps.rank, ps.dominant, ps.kappa, ps.det, ps.mu_size, ps.ill);
    const auto& d = ps.mu[static_cast<std::size_t>(ps.dominant)];
    if (!(norm2(d[0], d[1]) > kRankOne * scale[static_cast<std::size_t>(ps.dominant)])) return false;
  } else if (ps.rev[0]) {
    ps.hh = h0.dot(h1);
    ps.linear = std::abs(ps.hh) > kRankOne;
  } else {
    ps.k0 = ps.u0.dot(h1);
    ps.k1 = ps.v0.dot(h1);
    if (!(norm2(ps.k0, ps.k1) > kRankOne)) return false;  // two prismatic joints along one line
  }
  if (ps.rev[2]) {
    ps.centre = ps.o[2] + h2.dot(w0 - ps.o[2]) * h2;
    ps.a = w0 - ps.centre;
    ps.b = h2.cross(ps.a);
    if (!(ps.a.norm() > kAxisLengthTolerance)) return false;  // the point on axis 3: it cannot move it
    if (ps.rev[1] && ps.rank == PositionerSetup::Rank::one) {
      const auto& d = ps.mu[static_cast<std::size_t>(ps.dominant)];
      const auto& o = ps.mu[static_cast<std::size_t>(1 - ps.dominant)];
      ps.rank_slack =
          norm2(o[0] - ps.kappa * d[0], o[1] - ps.kappa * d[1]) * ((ps.centre - ps.o[1]).norm() + ps.a.norm());
    }
  } else {
    const double lo = j[2].lower, hi = j[2].upper;
    ps.t_centre = 0.5 * (lo + hi);
    ps.t_half = std::max({0.5 * (hi - lo), 0.1 * length, 1e-3});
  }
  const AxisPair p12 = relate(line(j[1]), line(j[2]));
  ps.elbow_base = p12.on_a;
  prepare_shoulder_first(p12, ps);
  return true;
}

}  // namespace

namespace {

/// The wrist's constants (SphericalSetup's comment): R(h, t) v = (h.v) h + cos t v_perp + sin t (h x v_perp).
void prepare_wrist(SphericalSetup& w) {
  const Eigen::Vector3d &h3 = w.h3, &h4 = w.h4, &h5 = w.h5;
  const double k45 = h4.dot(h5), k43 = h4.dot(h3);
  const Eigen::Vector3d p45 = h5 - k45 * h4, q45 = h4.cross(p45);
  w.sp4_a = h3.dot(p45);
  w.sp4_b = h3.dot(q45);
  w.sp4_c = k45 * k43;
  const double rho = std::hypot(w.sp4_a, w.sp4_b);
  w.sp4_tolerance = kBackTolerance + (rho > 0 ? kRoundingUlps / rho : 0.0);
  w.e3a = normal_to(h3);
  w.e3b = h3.cross(w.e3a);
  w.e5b = h5.cross(w.x5);
  w.r45 = turn_in_plane(h4, h5, w.e3a, w.e3b);
  w.r43 = turn_in_plane(h4, h3, w.x5, w.e5b);
  label_turn(h4, h5, h3, w.flip_c, w.flip_s);
  // Within this of exact, the flip is exact to a few ulp (D-H twists of +-pi/2 give 1e-16).
  constexpr double kOrthogonal = 1e-14;
  w.orthogonal = std::abs(k43) <= kOrthogonal && std::abs(k45) <= kOrthogonal;
  w.two_beta = 2 * std::atan2(h4.dot(h3.cross(h5)), h3.dot(h5));
}

/// Where two intersecting axes meet: the middle of their closest points.
Eigen::Vector3d meeting_point(const AxisPair& p) { return 0.5 * (p.on_a + p.on_b); }

/// Where three axes meet, from the pair of (a, b) and (b, c) further from parallel: two axes at an
/// angle t meet at a point known to the rounding over sin t. Axes 4 and 5 3e-6 apart on a 27 m arm
/// put a wrist centre 2e-9 m off; near a singular configuration that took joint 3's root 1.7e-6
/// rad away, and no solution was found (fuzz/reproducers/analytic_wrist_centre_from_parallel_axes.bin).
/// (a, b) unless (b, c) is clearly better, so that right-angle wrists keep (a, b) whatever the rounding
/// of their angles.
Eigen::Vector3d better_meeting_point(const AxisPair& ab, const AxisPair& bc) {
  return meeting_point(std::sin(bc.angle) > 2 * std::sin(ab.angle) ? bc : ab);
}

}  // namespace

bool prepare_spherical(const PoeChain& chain, SphericalSetup& setup) {
  if (chain.n != 6) return false;
  const auto& js = chain.joints;
  if (!js[3].revolute || !js[4].revolute || !js[5].revolute) return false;
  const AxisPair p34 = relate(line(js[3]), line(js[4]));
  const AxisPair p45 = relate(line(js[4]), line(js[5]));
  if (p34.relation != AxisRelation::intersecting || p45.relation != AxisRelation::intersecting) return false;
  if (std::min(p34.angle, M_PI - p34.angle) < kWristAngle || std::min(p45.angle, M_PI - p45.angle) < kWristAngle)
    return false;
  if (!((meeting_point(p34) - meeting_point(p45)).norm() <= kAxisLengthTolerance)) return false;
  if (!prepare_positioner({js[0], js[1], js[2]}, better_meeting_point(p34, p45), setup.pos)) return false;
  setup.h3 = js[3].h;
  setup.h4 = js[4].h;
  setup.h5 = js[5].h;
  setup.x5 = normal_to(js[5].h);
  prepare_wrist(setup);
  setup.pos.root_spreads = !(std::hypot(setup.sp4_a, setup.sp4_b) >= kSmallWristSp4);
  return true;
}

bool locked_spherical(const ClosedFormModel& model, const PoeChain& chain, double c, double s, bool labels,
                      SphericalSetup& setup) {
  if (!model.lock_template_ok) return false;
  // The turn from the template's value to (c, s) about joint 2's axis.
  const double ct = model.lock_template_c, st = model.lock_template_s;
  const PoeJoint& l = model.chain.joints[2];
  const Rigid d = revolute_motion(l.h, l.o, c * ct + s * st, s * ct - c * st);
  setup = model.lock_template;
  PositionerSetup& ps = setup.pos;
  ps.h[2] = d.r * ps.h[2];
  ps.o[2] = d(ps.o[2]);
  ps.w0 = d(ps.w0);
  ps.centre = d(ps.centre);
  ps.a = d.r * ps.a;
  ps.b = d.r * ps.b;
  if (labels) {  // only the labels' block reads these (position_labels)
    ps.elbow_base = relate(line(chain.joints[1]), line(chain.joints[2])).on_a;
    ps.parallel12 = revolute_parallel12(ps);
  }
  for (Eigen::Vector3d* v : {&setup.h3, &setup.h4, &setup.h5, &setup.x5, &setup.e3a, &setup.e3b, &setup.e5b})
    *v = d.r * *v;
  return true;
}

PoeChain lock_joint(const PoeChain& chain, int locked, double value) {
  double c, s;
  sincos(value, s, c);
  return lock_joint(chain, locked, value, c, s);
}

PoeChain lock_joint(const PoeChain& chain, int locked, double value, double c, double s) {
  PoeChain out;
  out.n = chain.n - 1;
  const PoeJoint& l = chain.joints[static_cast<std::size_t>(locked)];
  const Rigid g = l.revolute ? revolute_motion(l.h, l.o, c, s) : prismatic_motion(l.h, value);
  int k = 0;
  for (int i = 0; i < chain.n; ++i) {
    if (i == locked) continue;
    PoeJoint j = chain.joints[static_cast<std::size_t>(i)];
    if (i > locked) {
      j.h = g.r * j.h;
      j.o = g(j.o);
    }
    out.joints[static_cast<std::size_t>(k++)] = j;
  }
  const Rigid home = g * rigid(chain.home);
  out.home.linear() = home.r;
  out.home.translation() = home.p;
  return out;
}

namespace {

bool prepare_parallel(const PoeChain& chain, ParallelSetup& s) {
  if (chain.n != 6) return false;
  const auto& js = chain.joints;
  for (int i = 0; i < 6; ++i)
    if (!js[static_cast<std::size_t>(i)].revolute) return false;
  if (relate(line(js[1]), line(js[2])).relation != AxisRelation::parallel ||
      relate(line(js[2]), line(js[3])).relation != AxisRelation::parallel)
    return false;
  s.h = js[1].h;
  // A fourth parallel axis (0 or 4) makes the position problem degenerate.
  if (s.h.cross(js[0].h).norm() <= kAxisAngleTolerance || s.h.cross(js[4].h).norm() <= kAxisAngleTolerance)
    return false;
  for (std::size_t k = 0; k < 3; ++k) s.sign[k] = js[k + 1].h.dot(s.h) > 0 ? 1.0 : -1.0;
  s.ea = normal_to(s.h);
  s.eb = s.h.cross(s.ea);
  const AxisPair p45 = relate(line(js[4]), line(js[5]));
  s.o4 = p45.on_a;
  s.o5 = p45.on_b;
  double length = 0;
  for (std::size_t k = 0; k < 6; ++k) length = std::max(length, (js[k].o - js[0].o).norm());
  length = std::max({length, (s.o5 - js[0].o).norm(), 1e-6});
  const Eigen::Vector3d& h4 = js[4].h;
  const std::array<Eigen::Vector3d, 2> b = {s.o5 - s.o4, js[5].h};
  for (std::size_t i = 0; i < 2; ++i) {
    const Eigen::Vector3d perp = b[i] - h4.dot(b[i]) * h4;
    s.mu[i] = {s.h.dot(perp), s.h.dot(h4.cross(b[i]))};
    s.b0[i] = s.h.dot(h4) * h4.dot(b[i]);
  }
  choose_rank(s.mu, {length, 1.0}, s.rank, s.dominant, s.kappa, s.det, s.mu_size, s.ill);
  const auto& d = s.mu[static_cast<std::size_t>(s.dominant)];
  if (!(norm2(d[0], d[1]) > kRankOne * (s.dominant == 0 ? length : 1.0))) return false;
  if (s.rank == PositionerSetup::Rank::one) {  // the unit (cos q4, sin q4) against what the reading drops
    const auto& o = s.mu[static_cast<std::size_t>(1 - s.dominant)];
    s.rank_slack = norm2(o[0] - s.kappa * d[0], o[1] - s.kappa * d[1]);
  }
  s.delta1 = s.h.dot(s.o4 - js[0].o);
  s.normal_h0 = 1 - s.h.dot(js[0].h) * s.h.dot(js[0].h);
  auto plane = [&](const Eigen::Vector3d& p) { return std::array<double, 2>{s.ea.dot(p), s.eb.dot(p)}; };
  s.a2 = plane(js[1].o);
  s.b2 = plane(js[2].o);
  s.c2 = plane(js[3].o);
  const Eigen::Vector3d& h5 = js[5].h;
  s.x5 = normal_to(h5);
  s.y5 = h5.cross(s.x5);
  s.r4h = turn_in_plane(h4, s.h, s.x5, s.y5);
  label_turn(h4, h5, s.h, s.flip_c, s.flip_s);
  return true;
}

bool prepare_planar(const PoeChain& chain, PlanarSetup& s) {
  if (chain.n < 2 || chain.n > 4) return false;
  s.revolute_count = 0;
  s.prismatic = -1;
  for (int i = 0; i < chain.n; ++i) {
    if (chain.joints[static_cast<std::size_t>(i)].revolute) {
      if (s.revolute_count == 3) return false;
      s.rev[static_cast<std::size_t>(s.revolute_count++)] = i;
    } else {
      if (s.prismatic >= 0) return false;
      s.prismatic = i;
    }
  }
  if (s.revolute_count < 2) return false;
  if (chain.n == 4 && (s.revolute_count != 3 || s.prismatic < 0)) return false;
  s.h = chain.joints[static_cast<std::size_t>(s.rev[0])].h;
  for (int i = 0; i < chain.n; ++i) {
    const Eigen::Vector3d& hi = chain.joints[static_cast<std::size_t>(i)].h;
    if (s.h.cross(hi).norm() > kAxisAngleTolerance) return false;
    s.sign[static_cast<std::size_t>(i)] = hi.dot(s.h) > 0 ? 1.0 : -1.0;
  }
  s.ea = normal_to(s.h);
  s.eb = s.h.cross(s.ea);
  s.point = s.revolute_count == 3 ? chain.joints[static_cast<std::size_t>(s.rev[2])].o
                                  : Eigen::Vector3d(chain.home.translation());
  auto plane = [&](const Eigen::Vector3d& p) { return std::array<double, 2>{s.ea.dot(p), s.eb.dot(p)}; };
  s.a2 = plane(chain.joints[static_cast<std::size_t>(s.rev[0])].o);
  s.b2 = plane(chain.joints[static_cast<std::size_t>(s.rev[1])].o);
  const auto c2 = plane(s.point);
  // The two links of the 2R part must have lengths.
  return norm2(s.b2[0] - s.a2[0], s.b2[1] - s.a2[1]) > kAxisLengthTolerance &&
         norm2(c2[0] - s.b2[0], c2[1] - s.b2[1]) > kAxisLengthTolerance;
}

/// Axes a, b, c meet in one point.
bool meet(const PoeChain& chain, int a, int b, int c) {
  const auto& js = chain.joints;
  const AxisPair ab = relate(line(js[static_cast<std::size_t>(a)]), line(js[static_cast<std::size_t>(b)]));
  const AxisPair bc = relate(line(js[static_cast<std::size_t>(b)]), line(js[static_cast<std::size_t>(c)]));
  if (ab.relation != AxisRelation::intersecting || bc.relation != AxisRelation::intersecting) return false;
  return (meeting_point(ab) - meeting_point(bc)).norm() <= kAxisLengthTolerance;
}

/// R(b, t) c's constants for three_axes, and the flip where b is normal to a and c.
ThreeAxesSetup three_axes_setup(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  ThreeAxesSetup t;
  t.a = a;
  t.b = b;
  t.c = c;
  t.xc = c.unitOrthogonal();
  // R(b, t) c = cos t (c - (b.c) b) + sin t (b x c) + (b.c) b
  const double bc = b.dot(c);
  t.sp_a = a.dot(c - bc * b);
  t.sp_b = a.dot(b.cross(c));
  t.sp_off = bc * a.dot(b);
  double cb = 1, sb = 0;
  t.flips = std::abs(a.dot(b)) <= kAxisAngleTolerance && std::abs(bc) <= kAxisAngleTolerance && sp1(b, c, a, cb, sb);
  t.two_beta = t.flips ? 2 * std::atan2(sb, cb) : 0.0;
  t.cos_beta = cb;
  t.sin_beta = sb;
  return t;
}

/// The whole chain has a full-rank Jacobian somewhere (rank = min(6, n)): no coincident axes that
/// would make every configuration singular.
bool chain_has_full_rank(const Robot& robot) {
  Rng rng(0xc1a55);
  const auto n = static_cast<Eigen::Index>(robot.dof());
  const Eigen::Index rank = std::min<Eigen::Index>(6, n);
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    Jacobian jac;
    fk_jacobian(robot, q, jac);
    Eigen::MatrixXd j = jac;
    for (Eigen::Index c = 0; c < n; ++c) {
      const double norm = j.col(c).norm();
      if (norm > 0) j.col(c) /= norm;
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j);
    const auto& sv = svd.singularValues();
    if (sv[rank - 1] > 1e-8 * sv[0]) return true;
  }
  return false;
}

}  // namespace

bool prepare_arm_angle(const PoeChain& chain, ArmAngleSetup& s) {
  s = ArmAngleSetup{};
  if (chain.n != 7) return false;
  const auto& js = chain.joints;
  for (int i = 0; i < 7; ++i)
    if (!js[static_cast<std::size_t>(i)].revolute) return false;
  s.s = better_meeting_point(relate(line(js[0]), line(js[1])), relate(line(js[1]), line(js[2])));
  s.w0 = better_meeting_point(relate(line(js[4]), line(js[5])), relate(line(js[5]), line(js[6])));
  s.h4 = js[3].h;
  s.e0 = js[3].o + s.h4 * s.h4.dot(s.s - js[3].o);
  s.x = s.w0 - s.e0;
  const Eigen::Vector3d e = s.e0 - s.s;
  const double scale = 1 + e.norm() + s.x.norm();
  const Eigen::Vector3d x_normal = s.x - s.h4.dot(s.x) * s.h4;
  if (!(e.norm() > kAxisLengthTolerance * scale) || !(x_normal.norm() > kAxisLengthTolerance * scale)) return false;
  // |e + R(h4, q4) x|^2 = |e|^2 + |x|^2 + 2 e . R(h4, q4) x, with e normal to h4.
  s.q4_a = 2 * e.dot(s.x);
  s.q4_b = 2 * e.dot(s.h4.cross(s.x));
  s.q4_c = e.squaredNorm() + s.x.squaredNorm();
  s.ref = js[0].h;
  s.ref2 = js[1].h - js[1].h.dot(s.ref) * s.ref;
  if (!(s.ref2.norm() > kAxisAngleTolerance)) s.ref2 = s.ref.unitOrthogonal();
  s.ref2.normalize();
  s.shoulder = three_axes_setup(js[0].h, js[1].h, js[2].h);
  s.wrist = three_axes_setup(js[4].h, js[5].h, js[6].h);
  // The middle joints' equations must depend on their angles (axes 1 and 3, or 5 and 7, not
  // both along the middle axis).
  if (!(norm2(s.shoulder.sp_a, s.shoulder.sp_b) > kAxisAngleTolerance) ||
      !(norm2(s.wrist.sp_a, s.wrist.sp_b) > kAxisAngleTolerance))
    return false;
  s.ok = true;
  return true;
}

std::shared_ptr<const ClosedFormModel> analyse(const Robot& robot) {
  auto model = std::make_shared<ClosedFormModel>();
  if (robot.dof() > static_cast<std::size_t>(kMaxClosedFormJoints)) return model;
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const DhRow& dh = robot.joints()[i].dh;
    model->cos_theta[i] = std::cos(dh.theta);
    model->sin_theta[i] = std::sin(dh.theta);
    model->d[i] = dh.d;
    const Joint& j = robot.joints()[i];
    model->copy_lower[i] = j.limits ? j.limits->lower - kLimitTolerance : -INFINITY;
    model->copy_upper[i] = j.limits ? j.limits->upper + kLimitTolerance : INFINITY;
    if (j.type == JointType::prismatic)
      model->prismatic |= 1u << i;
    else if (model->copy_upper[i] - model->copy_lower[i] < 2 * std::numbers::pi)
      model->narrow |= 1u << i;
    else if (j.limits)
      model->wide |= 1u << i;
  }
  if (robot.dof() < 2) return model;
  model->chain = make_chain(robot);
  const PoeChain& chain = model->chain;
  if (!chain.home.matrix().allFinite() || !chain_has_full_rank(robot)) return model;
  if (chain.n == 6) {
    if (prepare_spherical(chain, model->spherical))
      model->kind = KinematicClass::spherical_wrist;
    else if (prepare_parallel(chain, model->parallel))
      model->kind = KinematicClass::three_parallel;
  } else if (chain.n == 7) {
    bool all_revolute = true;
    for (int i = 0; i < 7; ++i) all_revolute = all_revolute && chain.joints[static_cast<std::size_t>(i)].revolute;
    if (all_revolute && meet(chain, 0, 1, 2) && meet(chain, 4, 5, 6)) {
      SphericalSetup probe;
      // Probed at a generic value: at some values (joint 2 at 0 lines axes 1 and 3 up) the held
      // chain degenerates, and a solve there goes to the numerical method.
      for (int l = 0; l < 3; ++l)
        if (prepare_spherical(lock_joint(chain, l, kLockTemplate), probe)) model->lockable |= 1u << l;
      if (model->lockable & 4u) {
        model->kind = KinematicClass::spherical_shoulder_wrist;
        // The positioner's first two joints meet joint 2's axis at the shoulder point (rank one:
        // no shoulder-first solve), which the template's turn relies on.
        model->lock_template_ok = prepare_spherical(lock_joint(chain, 2, kLockTemplate), model->lock_template) &&
                                  model->lock_template.pos.rank == PositionerSetup::Rank::one &&
                                  !model->lock_template.pos.shoulder_first;
        sincos(kLockTemplate, model->lock_template_s, model->lock_template_c);
        prepare_arm_angle(chain, model->arm);
      }
    }
  }
  if (model->kind == KinematicClass::general && prepare_planar(chain, model->planar))
    model->kind = model->planar.prismatic >= 0 ? KinematicClass::scara : KinematicClass::planar;
  return model;
}

const ClosedFormModel& closed_form_model(const Robot& robot) noexcept {
  static const ClosedFormModel none;
  const auto& p = RobotAccess::closed_form(robot);
  return p ? *p : none;
}

}  // namespace detail
}  // namespace dhik
