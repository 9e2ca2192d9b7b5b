// The closed forms, one per class, on the robot's screws (src/analytic_model.hpp). Each returns
// every candidate; the caller polishes, verifies by FK, and drops what fails.
//
//  - Spherical wrist (Pieper): the wrist centre depends on joints 1-3 only. Joint 1's invariants
//    (for a revolute joint: the distance from its axis and the height along it; for a prismatic
//    one: the two components normal to it) give two equations in joints 2 and 3; joint 2's angle
//    is eliminated (a revolute joint 2 rotates a vector of known length, |U| = |Y_perp|), leaving
//    one equation in joint 3: a trigonometric polynomial of degree 2 (a quartic in tan(t/2)), or a
//    polynomial of degree 4 for a prismatic joint 3. Then joints 2 and 1 by back-substitution, and
//    the wrist's three angles by subproblems 4 and 1.
//  - Three parallel axes (UR): joints 2-4 leave the component along their direction unchanged,
//    which gives two equations in joints 1 and 5 alone (IK-Geo's subproblem 6): eliminating joint
//    5 leaves one trigonometric polynomial of degree 2 in joint 1 (of degree 1 when axes 5 and 6
//    meet, as in UR arms). Then joint 6 by subproblem 1 and joints 2-4 as a planar 2R arm.
//  - Planar and SCARA: a planar 2R arm, the prismatic joint from the height, the last revolute
//    joint from the rotation about the common direction.
#include <cmath>

#include "analytic_model.hpp"

namespace dhik::detail {

namespace {

using Eigen::Vector3d;

/// The planar 2R problem: angles (phi_a, phi_b) about the common direction that take the point c
/// (rotating first about b, then about a) to target; 2D coordinates. The start finds phi_b (the
/// elbow); the finish calls emit(root, ca, sa, cb, sb, free_a, singular, elbow) for each, root the
/// index of phi_b's root in the start. `tolerance`: solve_cos_sin's, on the elbow's equation.
void planar_2r_start(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c,
                     const std::array<double, 2>& target, PlanarStart& out, double tolerance = kBackTolerance) {
  out.ux = c[0] - b[0];  // second link
  out.uy = c[1] - b[1];
  out.vx = b[0] - a[0];  // first link
  out.vy = b[1] - a[1];
  out.ex = target[0] - a[0];
  out.ey = target[1] - a[1];
  const double ux = out.ux, uy = out.uy, vx = out.vx, vy = out.vy;
  const double e2 = out.ex * out.ex + out.ey * out.ey, v2 = vx * vx + vy * vy, u2 = ux * ux + uy * uy;
  const double k = 0.5 * (e2 - v2 - u2);
  // v . R(phi_b) u = k: cos (v . u) + sin (v . J u) = k, J u = (-uy, ux). k carries the rounding of
  // its squares, which matters where one link is short against the other (|v| |u| small against k).
  AngleRoots rb;
  solve_cos_sin(vx * ux + vy * uy, -vx * uy + vy * ux, k, tolerance, rb, kRoundingUlps * 0.5 * (e2 + v2 + u2));
  out.rb.take(rb);
  out.near_line2 = kNearSingularSine * kNearSingularSine * (vx * vx + vy * vy) * (ux * ux + uy * uy);
}

/// near_flags: flag a root whose links are near in line (PlanarStart::near_line2) singular; the
/// nearest search, which never reads the flags, goes without.
template <class Emit>
void planar_2r_finish(const PlanarStart& p, Emit&& emit, bool near_flags = true) {
  const double ux = p.ux, uy = p.uy, vx = p.vx, vy = p.vy, ex = p.ex, ey = p.ey;
  for (int i = 0; i < p.rb.count; ++i) {
    const auto n = static_cast<std::size_t>(i);
    const double cb = p.rb.c[n], sb = p.rb.s[n];
    const double dx = vx + cb * ux - sb * uy, dy = vy + sb * ux + cb * uy;  // a -> the placed point
    const double ca = dx * ex + dy * ey, sa = dx * ey - dy * ex;
    const double norm = norm2(ca, sa);
    const double elbow = vx * (sb * ux + cb * uy) - vy * (cb * ux - sb * uy);
    // The links within kNearSingularSine of in line (elbow is |v| |u| times the sine between them).
    const bool near_line = near_flags && !(elbow * elbow >= p.near_line2);
    if (!(norm > kFreeTolerance * (dx * dx + dy * dy + ex * ex + ey * ey)))
      emit(i, 1.0, 0.0, cb, sb, true, true, elbow);
    else
      emit(i, ca / norm, sa / norm, cb, sb, false, p.rb.near_double[n] || near_line, elbow);
  }
}

/// Every (t0, t1, t2) that takes ps.w0 to wt, in two steps: joint 2's roots, then joints 1 and 0
/// for one root (back), so that a search for the nearest solution back-substitutes the nearest
/// roots only. The target's side (PositionerTarget) is worked out once per target.
class Positioner {
 public:
  Positioner(const PositionerSetup& ps, const PositionerTarget& pt, const double* preferred)
      : ps_(ps), pt_(pt), preferred_(preferred) {}

  /// Joint 2's values (revolute ones with their angles set), each with its free and singular
  /// flags: the equation's roots, or the start's value where it vanishes for every value.
  void roots(PositionRoots& out) const {
    out.count = 0;
    PositionSolution root;
    if (ps_.shoulder_first) {
      shoulder_roots(root, out);
      return;
    }
    auto add = [&](bool singular) {
      root.singular = singular;
      if (ps_.rev[2]) set_angle(root.j[2]);
      out.items[static_cast<std::size_t>(out.count++)] = root;
    };
    if (ps_.rev[2]) {
      auto e = [&](double c, double s) { return equation(ps_.centre + c * ps_.a + s * ps_.b); };
      const bool linear_in_cs = ps_.rev[1] ? ps_.rank == Rank::one : !(ps_.rev[0] && ps_.linear);
      // A rank-one reading's equation is a difference of k1's and k2's terms, which may cancel to
      // far below them: known to the rounding of wt, which carries the target's and the home
      // pose's sizes (w_scale), times their slopes in it (2 |wt - o0| + 1 <= |wt - o0|^2 + 2 with
      // joint 0 revolute), not only to its own terms'. A 7-DoF arm's 11.6 m tool, joint 4 at a
      // tangent root: the equation 87 ulps of its terms off against a tolerance of 16, no root,
      // and an empty set called complete (FUZZING.md, finding 39).
      const double k_rounding = kRoundingUlps * (ps_.rev[0] ? pt_.wq2 + 2 : 2.0) * pt_.w_scale;
      const AngleRoots r =
          linear_in_cs ? trig1_roots(e, ps_.rank_slack + k_rounding * (1 + std::abs(ps_.kappa))) : trig2_roots(e);
      if (r.identically_zero) {
        root.j[2] = from_angle(preferred_[2]);
        root.free = 4u;
        add(true);
        return;
      }
      for (int i = 0; i < r.count; ++i) {
        const auto k = static_cast<std::size_t>(i);
        root.j[2].c = r.c[k];
        root.j[2].s = r.s[k];
        bool rough = false;
        root.spread = ps_.rank_slack > 0 || ps_.root_spreads ? root_spread(e, r.c[k], r.s[k], rough) : 0.0;
        add(r.near_double[k] || rough);
      }
      return;
    }
    const LinearRoots r =
        poly4_roots([&](double t) { return equation(ps_.w0 + t * ps_.h[2]); }, ps_.t_centre, ps_.t_half);
    if (r.identically_zero) {
      root.j[2].t = preferred_[2];
      root.free = 4u;
      add(true);
      return;
    }
    for (int i = 0; i < r.count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      root.j[2].t = r.t[k];
      root.spread = r.error[k];
      add(r.near_double[k]);
    }
  }

  /// How far joint 2's equation may be off (a rank-one reading's rank_slack, and the samples'
  /// rounding) moves a root by that over the equation's slope there: the point joint 2 places
  /// moves by that times |a|. A spherical wrist whose joint 2 offset is 1e-6 m on a 37 m arm: the
  /// rank-one root 6.3e-6 rad off, and with wrist twists of 0.0087 rad its SP4 then missed by
  /// 2.6e-5 of its coefficients; a 7-DoF arm's wrist of twists 1e-6 and 0.0087 rad (SP4
  /// coefficients of 8.7e-9): the root's rounding, 1.3e-10 rad, missed it by 8e-5. Each an empty
  /// set called complete. At most kMaxRankOneTurn: a root that may have moved further is known
  /// only roughly (`rough`), and flagged singular: axes 1 and 2 1e-6 m apart and 2.5e-4 rad from
  /// parallel (a rank-one reading whose slack, 3.5e-5, over the slope is 0.072 rad) had its roots
  /// 7e-3 rad off, no position from either, and an empty set called complete for 29 % of random
  /// targets (FUZZING.md, finding 37).
  template <class Equation>
  double root_spread(const Equation& e, double c, double s, bool& rough) const {
    constexpr double kStep = 1e-4, kCos = 0.99999999500000004, kSin = 9.9999999833333335e-05;  // cos, sin kStep
    const Sample up = e(c * kCos - s * kSin, s * kCos + c * kSin), down = e(c * kCos + s * kSin, s * kCos - c * kSin);
    const double slope = std::abs(up.value - down.value) / (2 * kStep);
    const double off = ps_.rank_slack + kRoundingUlps * std::max(up.magnitude, down.magnitude);
    rough = !(off <= kMaxRankOneTurn * slope);
    return std::min(off / slope, kMaxRankOneTurn) * ps_.a.norm();
  }

  /// Joints 1 and 0 once joint 2 is at root's value: emit(PositionSolution) for each.
  template <class Emit>
  void back(const PositionSolution& root, Emit&& emit) const {
    if (ps_.shoulder_first) {
      shoulder_back(root, emit);
      return;
    }
    const Vector3d v = ps_.rev[2] ? Vector3d(ps_.centre + root.j[2].c * ps_.a + root.j[2].s * ps_.b)
                                  : Vector3d(ps_.w0 + root.j[2].t * ps_.h[2]);
    const Vector3d &h0 = ps_.h[0], &h1 = ps_.h[1], &o0 = ps_.o[0], &o1 = ps_.o[1];
    const Vector3d& wt = pt_.wt;
    PositionSolution sol = root;
    if (ps_.rev[1]) {
      const Parts p = parts(v);
      auto with = [&](double c1, double s1) {
        PositionSolution out = sol;
        out.j[1].c = c1;
        out.j[1].s = s1;
        const Vector3d z = o1 + p.yh * h1 + (c1 * p.ya - s1 * p.yb) * ps_.ea + (s1 * p.ya + c1 * p.yb) * ps_.eb;
        finish(z, out, emit);
      };
      // The point on axis 2 (compared squared: no square roots): joint 2 is free. Within
      // kNearFreeSine of it, joint 2's root is near-double (the point on the axis is a tangency of
      // its equation), known to about the square root of the rounding, and the point's small
      // normal part, whose direction gives joint 2, is that root's error: a 45 deg wrist, its
      // centre on axis 2, got joint 2 at +-90 deg and no wrist solution (or, with U vanishing
      // too, no position), and the set was empty and called complete. There joint 2 is taken as
      // free too, the regular solutions are kept, all flagged, and the set is what was found.
      const double y2 = p.ya * p.ya + p.yb * p.yb, scale2 = free_floor_scale((v - o1).squaredNorm());
      // The spread turns joint 1 by up to rel, joint 0 by about as much, and a revolute joint 2
      // by spread / |a|: the wrist's axes by their sum.
      const double rel = sol.spread > 0 ? sol.spread / std::sqrt(y2) : 0.0;
      if (sol.spread > 0) sol.turn_spread = 2 * rel + (ps_.rev[2] ? sol.spread / ps_.a.norm() : 0.0);
      const bool is_free = !(y2 > kFreeTolerance * kFreeTolerance * scale2);
      if (is_free || !(y2 > kNearFreeSine * kNearFreeSine * scale2)) {
        const JointValue f = from_angle(preferred_[1]);
        const std::uint32_t free = sol.free;
        sol.free |= 2u;
        sol.singular = true;
        sol.doubt = !is_free;
        with(f.c, f.s);
        if (is_free) return;
        sol.free = free;
      }
      if (ps_.rank != Rank::one) {  // U = adj(mu) sigma / det, the rotated normal part
        // Only U's direction counts (joint 1's angle turns Y onto it): det's sign, not a division.
        const double sign = ps_.det > 0 ? 1.0 : -1.0;
        const double u0 = sign * (ps_.mu[1][1] * p.s0 - ps_.mu[0][1] * p.s1);
        const double u1 = sign * (-ps_.mu[1][0] * p.s0 + ps_.mu[0][0] * p.s1);
        double c1, s1;
        if (unit_pair(p.ya * u0 + p.yb * u1, p.ya * u1 - p.yb * u0, c1, s1)) with(c1, s1);
      }
      if (ps_.rank != Rank::two) {  // subproblem 4 on the dominant equation
        const auto& m = ps_.mu[static_cast<std::size_t>(ps_.dominant)];
        const double sd = ps_.dominant == 0 ? p.s0 : p.s1;
        // The coefficients scale with |Y|, which joint 2's root may have moved by its spread: a
        // Stanford-type arm, its prismatic joint 3 at 1e-6, has the wrist centre 1e-6 from axis 2,
        // and the root's rounding (2e-12) missed this SP4's tangent by 2e-6, beyond kBackTolerance:
        // no position, and an empty set called complete. Within that, the tangent is near-double.
        AngleRoots r;
        solve_cos_sin(m[0] * p.ya + m[1] * p.yb, m[1] * p.ya - m[0] * p.yb, sd, kBackTolerance + rel, r,
                      rel * std::abs(sd));
        for (int i = 0; i < r.count; ++i) {
          const auto k = static_cast<std::size_t>(i);
          if (r.near_double[k]) sol.singular = true;
          with(r.c[k], r.s[k]);
        }
      }
      return;
    }
    auto with_t = [&](double t1) {
      PositionSolution out = sol;
      out.j[1].t = t1;
      finish(v + t1 * h1, out, emit);
    };
    if (ps_.rev[0]) {
      const Vector3d x = v - o0;
      if (ps_.linear) {
        with_t((pt_.zeta - h0.dot(x)) / ps_.hh);
        return;
      }
      // |x + t1 h1|^2 = rho: t1^2 + 2 (x . h1) t1 + |x|^2 - rho = 0
      const double b = x.dot(h1), c = x.squaredNorm() - pt_.rho;
      double disc = b * b - c;
      if (disc < 0) {
        if (disc < -kBackTolerance * (b * b + std::abs(c) + pt_.rho)) return;
        disc = 0;
      }
      const double sq = std::sqrt(disc);
      if (sq <= 1e-7 * (std::abs(b) + std::sqrt(std::abs(c) + pt_.rho))) {
        sol.singular = true;
        with_t(-b);
      } else {
        with_t(-b + sq);
        with_t(-b - sq);
      }
      return;
    }
    const double r0 = ps_.u0.dot(wt - v), r1 = ps_.v0.dot(wt - v);
    with_t((ps_.k0 * r0 + ps_.k1 * r1) / (ps_.k0 * ps_.k0 + ps_.k1 * ps_.k1));
  }

 private:
  using Rank = PositionerSetup::Rank;

  /// Joint 0's roots where axes 1 and 2 are parallel (PositionerSetup::shoulder_first).
  void shoulder_roots(PositionSolution& root, PositionRoots& out) const {
    const Vector3d v = pt_.wt - ps_.o[0];
    const double a = ps_.p01.dot(v), b = ps_.q01.dot(v), c = ps_.g01 - ps_.hh01 * ps_.h[0].dot(v);
    auto add = [&](bool singular) {
      root.singular = singular;
      set_angle(root.j[0]);
      out.items[static_cast<std::size_t>(out.count++)] = root;
    };
    if (!(a * a + b * b > free_floor(v.squaredNorm()))) {
      // The point on axis 0 (h1's component no longer depends on joint 0): joint 0 is free. Where
      // the target cannot be reached so, the candidates fail their verification.
      root.j[0] = from_angle(preferred_[0]);
      root.free = 1u;
      add(true);
      return;
    }
    AngleRoots r;
    solve_cos_sin(a, b, c, kBackTolerance, r);
    for (int i = 0; i < r.count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      root.j[0].c = r.c[k];
      root.j[0].s = r.s[k];
      add(r.near_double[k]);
    }
  }

  /// Joints 1 and 2 once joint 0 is at root's value: a planar 2R arm placing the point at wt
  /// turned back by joint 0.
  template <class Emit>
  void shoulder_back(const PositionSolution& root, Emit& emit) const {
    const JointValue& v0 = root.j[0];
    const Vector3d w = ps_.o[0] + rotate(ps_.h[0], v0.c, -v0.s, Vector3d(pt_.wt - ps_.o[0]));
    PlanarStart arm;
    planar_2r_start(ps_.arm_a, ps_.arm_b, ps_.arm_c, {ps_.ea.dot(w), ps_.eb.dot(w)}, arm);
    planar_2r_finish(arm, [&](int, double ca, double sa, double cb, double sb, bool free_a, bool singular, double) {
      PositionSolution out = root;
      if (free_a) {  // the point on axis 1
        out.j[1] = from_angle(preferred_[1]);
        out.free |= 2u;
      } else {
        out.j[1].c = ca;
        out.j[1].s = sa;
      }
      out.j[2].c = cb;
      out.j[2].s = ps_.sign2 * sb;
      out.singular = out.singular || singular;
      emit(out);
    });
  }

  struct Parts {
    double s0, s1, ya, yb, yh, mag;
  };

  /// A vector's component normal to an axis counts as zero (its angle free) below kFreeTolerance
  /// of the vector's length and the positioner's size together (their squares summed): a point at
  /// an axis's reference point (the wrist centre at o0, say) has components of rounding size,
  /// whose direction is noise (the shoulder's equation then had no root, and the set was empty and
  /// called complete).
  double free_floor_scale(double squared_length) const { return squared_length + ps_.length * ps_.length; }
  double free_floor(double squared_length) const {
    return kFreeTolerance * kFreeTolerance * free_floor_scale(squared_length);
  }

  /// Joint 0 last: rotate (or slide) z, where joints 1 and 2 put the point, onto wt; SP1 in the
  /// plane normal to h0 (basis u0, v0).
  template <class Emit>
  void finish(const Vector3d& z, PositionSolution sol, Emit& emit) const {
    if (ps_.rev[0]) {
      JointValue& v = sol.j[0];
      const Vector3d zq = z - ps_.o[0];
      const double za = ps_.u0.dot(zq), zb = ps_.v0.dot(zq);
      const double z_scale = free_floor_scale(zq.squaredNorm()), w_scale = free_floor_scale(pt_.wq2);
      if (!sp1_plane(za, zb, pt_.wqa, pt_.wqb, v.c, v.s, z_scale, w_scale)) {
        // the point on axis 1: joint 1 is free
        v = from_angle(preferred_[0]);
        sol.free |= 1u;
        sol.singular = true;
      } else if (constexpr double kNear2 = kNearFreeSine * kNearFreeSine;
                 !(za * za + zb * zb > kNear2 * z_scale) ||
                 !(pt_.wqa * pt_.wqa + pt_.wqb * pt_.wqb > kNear2 * w_scale)) {
        // Within kNearFreeSine of axis 1, as joint 2's band in back: the normal parts' directions,
        // which give joint 1, carry the errors of the joints before (a 7-DoF arm with joint 1
        // held, the wrist centre 1.8e-5 from axis 2 on a 17.5 m arm: joint 2 3.6e-5 rad off, and a
        // wrist of twists 0.0087 and 1.28 rad at its tangency missed by 2.5e-3 of its SP4's
        // coefficients: no wrist, and an empty set called complete; FUZZING.md, finding 36). So
        // joint 1 is taken as free too (the start's value), the regular solution is kept, both
        // are flagged, and the set is what was found.
        PositionSolution f = sol;
        f.j[0] = from_angle(preferred_[0]);
        f.free |= 1u;
        f.singular = f.doubt = sol.singular = sol.doubt = true;
        emit(f);
      }
    } else {
      sol.j[0].t = ps_.h[0].dot(pt_.wt - z);
    }
    emit(sol);
  }

  /// The two invariant equations of joint 0, as functions of the point v that joint 2 places.
  Parts parts(const Vector3d& v) const {
    const Vector3d y = v - ps_.o[1];
    Parts p;
    p.yh = ps_.h[1].dot(y);
    p.ya = ps_.ea.dot(y);
    p.yb = ps_.eb.dot(y);
    const double y2 = y.squaredNorm();
    p.s0 = (ps_.rev[0] ? pt_.k1 - y2 : pt_.k1) - ps_.mh[0] * p.yh;
    p.s1 = pt_.k2 - ps_.mh[1] * p.yh;
    p.mag = std::abs(pt_.k1) + y2 + std::abs(pt_.k2) + (std::abs(ps_.mh[0]) + std::abs(ps_.mh[1])) * std::abs(p.yh);
    return p;
  }

  Sample equation(const Vector3d& v) const {
    const Vector3d& h0 = ps_.h[0];
    if (ps_.rev[1]) {
      const Parts p = parts(v);
      if (ps_.rank == Rank::one) {
        const double sd = ps_.dominant == 0 ? p.s0 : p.s1, so = ps_.dominant == 0 ? p.s1 : p.s0;
        return {so - ps_.kappa * sd, p.mag * (1 + std::abs(ps_.kappa))};
      }
      const double ad0 = ps_.mu[1][1] * p.s0 - ps_.mu[0][1] * p.s1, ad1 = -ps_.mu[1][0] * p.s0 + ps_.mu[0][0] * p.s1;
      const double lhs = ad0 * ad0 + ad1 * ad1, rhs = ps_.det * ps_.det * (p.ya * p.ya + p.yb * p.yb);
      // The magnitude that rounding scales with: lhs's error is 2 |adj(mu) sigma| times adj(mu)
      // sigma's, which is about mu's size times sigma's terms. (The square of the latter, the bound
      // before, made an equation whose terms cancel, as with nearly parallel axes 1 and 2, look
      // identically zero: fuzz/reproducers/analytic_parallel_axes_vanish.bin.)
      return {lhs - rhs, lhs + rhs + 2 * std::sqrt(lhs) * (ps_.mu_size * p.mag)};
    }
    if (ps_.rev[0]) {
      const Vector3d x = v - ps_.o[0];
      if (ps_.linear) {
        // Joint 1's travel is known to the rounding of zeta - h0 . x over hh, which the square
        // magnifies by 2 |w . h1|: with the prismatic axis 3e-7 rad from normal to axis 1, that
        // rounding put a tangent root 2.2e-7 (1.2e-10 of the terms |w|^2 and rho) beyond the
        // samples' estimate, and the set was empty and called complete
        // (fuzz/reproducers/analytic_prismatic_normal_to_axis1.bin).
        const Vector3d w = x + ((pt_.zeta - h0.dot(x)) / ps_.hh) * ps_.h[1];
        const double w2 = w.squaredNorm();
        return {w2 - pt_.rho,
                w2 + pt_.rho + 2 * std::abs(w.dot(ps_.h[1])) * (std::abs(pt_.zeta) + x.norm()) / std::abs(ps_.hh)};
      }
      return {h0.dot(x) - pt_.zeta, std::abs(h0.dot(x)) + std::abs(pt_.zeta) + x.norm()};
    }
    const double r0 = ps_.u0.dot(pt_.wt - v), r1 = ps_.v0.dot(pt_.wt - v);
    return {ps_.k0 * r1 - ps_.k1 * r0, (std::abs(ps_.k0) + std::abs(ps_.k1)) * (std::abs(r0) + std::abs(r1))};
  }

  const PositionerSetup& ps_;
  const PositionerTarget& pt_;
  const double* preferred_;
};

/// x moved by joint j at value v: o + R (x - o), or x + t h.
Vector3d move(const PoeJoint& j, const JointValue& v, const Vector3d& x) {
  return j.revolute ? Vector3d(j.o + rotate(j.h, v.c, v.s, x - j.o)) : Vector3d(x + v.t * j.h);
}
/// A direction turned by joint j at value v.
Vector3d turn(const PoeJoint& j, const JointValue& v, const Vector3d& x) {
  return j.revolute ? rotate(j.h, v.c, v.s, x) : x;
}
Vector3d unturn(const PoeJoint& j, const JointValue& v, const Vector3d& x) {
  return j.revolute ? rotate(j.h, v.c, -v.s, x) : x;
}
/// x moved back by joint j at value v: move's inverse.
Vector3d unmove(const PoeJoint& j, const JointValue& v, const Vector3d& x) {
  return j.revolute ? Vector3d(j.o + rotate(j.h, v.c, -v.s, x - j.o)) : Vector3d(x - v.t * j.h);
}

/// The target as the rigid motion T_target M^-1 = e^(S1 q1) ... e^(Sn qn).
Rigid chain_motion(const PoeChain& chain, const Transform& target) {
  return rigid(target) * rigid(chain.home).inverse();
}

/// w_scale: the size of what wt was computed from (the scale of its rounding).
PositionerTarget positioner_target(const PositionerSetup& ps, const Vector3d& wt, double w_scale) {
  PositionerTarget pt;
  const Vector3d &h0 = ps.h[0], &o0 = ps.o[0], &o1 = ps.o[1];
  pt.wt = wt;
  pt.w_scale = w_scale;
  const Vector3d wq = wt - o0;
  pt.wqa = ps.u0.dot(wq);
  pt.wqb = ps.v0.dot(wq);
  pt.wq2 = wq.squaredNorm();
  pt.k1 = pt.k2 = pt.zeta = pt.rho = 0;
  if (ps.rev[1]) {
    if (ps.rev[0]) {
      pt.k1 = (wt - o0).squaredNorm() - ps.o10;
      pt.k2 = h0.dot(wt - o1);
    } else {
      pt.k1 = ps.u0.dot(wt - o1);
      pt.k2 = ps.v0.dot(wt - o1);
    }
  } else if (ps.rev[0]) {
    pt.zeta = h0.dot(wt - o0);
    pt.rho = (wt - o0).squaredNorm();
  }
  return pt;
}

}  // namespace

/// Appends a candidate; revolute joints' angles must be set (set_angle).
void store(const PoeChain& chain, const JointValue* v, std::uint32_t free, std::uint32_t preset, bool singular,
           Branch branch, Candidates& out) {
  Candidate* c = out.add();
  if (!c) return;
  for (int i = 0; i < chain.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    c->q[k] = v[k].t;
    if (chain.joints[k].revolute) {  // unit pairs already (subproblems and roots normalise)
      c->c[k] = v[k].c;
      c->s[k] = v[k].s;
    } else {
      c->c[k] = 1;
      c->s[k] = 0;
    }
  }
  c->free = free;
  c->preset = preset;
  c->singular = singular;
  c->branch = branch;
}

void spherical_stage(const PoeChain& chain, const SphericalSetup& setup, const Transform& target,
                     SphericalStage& stage) {
  stage.tm = chain_motion(chain, target);
  stage.wt = stage.tm(setup.pos.w0);
  stage.th5 = stage.tm.r * setup.h5;
  stage.tx5 = stage.tm.r * setup.x5;
  stage.tx5b = stage.tm.r * setup.e5b;
  // wt = T M^-1 w0: its rounding scales with the target's, the home pose's and w0's sizes (1-norms:
  // a scale, no square roots).
  const double w_scale =
      target.translation().cwiseAbs().sum() + chain.home.translation().cwiseAbs().sum() + setup.pos.w0.cwiseAbs().sum();
  stage.pt = positioner_target(setup.pos, stage.wt, w_scale);
}

void spherical_roots(const SphericalSetup& setup, const SphericalStage& stage, const double* preferred,
                     PositionRoots& out) {
  Positioner(setup.pos, stage.pt, preferred).roots(out);
}

void spherical_back(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                    const PositionSolution& root, const double* preferred, PositionSolutions& out) {
  Positioner(setup.pos, stage.pt, preferred).back(root, [&](const PositionSolution& pos) {
    if (out.count == PositionSolutions::kCapacity) {
      out.dropped = true;
      return;
    }
    PositionSolution& p = out.items[static_cast<std::size_t>(out.count++)];
    p = pos;
    for (std::size_t k = 0; k < 3; ++k)  // the root's joint's angle comes with it
      if (chain.joints[k].revolute && static_cast<int>(k) != setup.pos.root_joint) set_angle(p.j[k]);
  });
}

namespace {

/// The wrist centre's motion under joint 0 within kNearSingularSine of the plane that joints 1 and 2
/// move it in, relative to the positioner's size: a shoulder singularity (the wrist centre on axis
/// 1, or, with an offset shoulder, on the plane of axes 1 and 2). Joint k moves the wrist centre w
/// along h_k x (w - o_k) (revolute) or h_k (prismatic): c2, joint 2's, is the caller's; where these
/// three are dependent, the Jacobian is singular (an elbow whose two columns are parallel is the
/// elbow test's). Taken in joint 0's frame before it moves (w1: the wrist centre moved back by
/// joint 0; axis 2 moved by joint 1), which leaves the products alone. 1e-6 rad from a shoulder
/// singularity, the complete sets of puma560 and the kuka flagged nothing. Also near: the wrist
/// centre within the scale of axis 2 or 3 (joint 1's or 2's motion of it vanishing), and those
/// two motions in line (a prismatic joint 2 at the end of its reach, say, which the elbow test,
/// for revolute elbows, does not see).
/// scale: kNearSingularSine times the positioner's size (PositionerSetup::length), the caller's.
bool near_shoulder_singularity(const std::array<PoeJoint, kMaxClosedFormJoints>& js, const Vector3d& w1,
                               const Vector3d& c2, double scale) {
  const Vector3d c1 = js[1].revolute ? Vector3d(js[1].h.cross(w1 - js[1].o)) : js[1].h;
  // Joint 1 or 2 no longer moving the wrist centre (the centre on its axis), or the two moving it
  // along one line (within kNearSingularSine), which the product below cannot tell: n vanishes.
  const double c12 = c1.squaredNorm(), c22 = c2.squaredNorm();
  if (c12 < scale * scale || c22 < scale * scale) return true;
  const Vector3d n = c1.cross(c2);
  if (n.squaredNorm() < kNearSingularSine * kNearSingularSine * c12 * c22) return true;
  const double along = (js[0].revolute ? Vector3d(js[0].h.cross(w1 - js[0].o)) : js[0].h).dot(n);
  if (!js[0].revolute) scale = kNearSingularSine;  // joint 0's motion is its unit axis: no length
  return along * along < scale * scale * n.squaredNorm();
}

/// A position's shoulder and elbow labels into `branch` (the wrist's come with each solution), and
/// whether it lies near a shoulder or elbow singularity. Each taken in joint 0's frame before it
/// moves (joint 0's motion leaves the triple products alone): wt moved back by joint 0 is where
/// joints 1 and 2 put the wrist centre. Out of line: solve_all asks for it, the nearest search
/// (without labels) never does, and inline it made solve_all's wrists slower than its
/// instructions say (BENCHMARKS.md, the seventeenth section).
[[gnu::noinline]] bool position_labels(const std::array<PoeJoint, kMaxClosedFormJoints>& js, const PositionerSetup& ps,
                                       const PositionSolution& pos, const Vector3d& wt, Branch& branch) {
  const Vector3d w1 = unmove(js[0], pos.j[0], wt);
  const double shoulder = (w1 - ps.o[0]).dot(js[1].h.cross(js[0].h));
  if (js[0].revolute) branch.shoulder = sign_label(shoulder);
  const Vector3d h2 = turn(js[1], pos.j[1], js[2].h);
  Vector3d c2 = h2;  // how joint 2 moves the wrist centre
  bool near_elbow = false;
  if (js[2].revolute) {
    const Vector3d p2 = move(js[1], pos.j[1], ps.centre);  // on axis 2
    const Vector3d fore = w1 - p2;
    if (!ps.parallel12) c2 = h2.cross(fore);
    if (js[1].revolute) {
      const Vector3d upper = p2 - ps.elbow_base;
      const double turn_sign = h2.dot(upper.cross(fore));
      branch.elbow = sign_label(turn_sign);
      // The upper arm and the forearm within kNearSingularSine of in line about joint 3's axis
      // (the label's own product, over their lengths): a stretched or folded elbow (puma560 1e-6
      // from its stretched elbow flagged nothing).
      near_elbow =
          turn_sign * turn_sign < kNearSingularSine * kNearSingularSine * upper.squaredNorm() * fore.squaredNorm();
    }
  }
  // With axes 1 and 2 parallel, joints 1 and 2 move the wrist centre in the plane normal to them:
  // joint 0's motion along their normal is the shoulder label's product.
  const double s = kNearSingularSine * ps.length;
  const bool near_shoulder =
      ps.parallel12 && js[0].revolute ? shoulder * shoulder < s * s : near_shoulder_singularity(js, w1, c2, s);
  return near_elbow || near_shoulder;
}

}  // namespace

void spherical_wrist_start(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                           const PositionSolution& pos, WristStart& out) {
  // Rd = R03^T Tr = R(h3, q3) R(h4, q4) R(h5, q5), used on vectors only: Rd h5 = R03^T Tr h5.
  Vector3d rd_h5 = stage.th5;  // R03^T th5
  for (std::size_t k = 0; k < 3; ++k) rd_h5 = unturn(chain.joints[k], pos.j[k], rd_h5);
  out.rd_h5 = rd_h5;
  // q4 from h3 . R(h4, q4) h5 = h3 . Rd h5 (subproblem 4).
  AngleRoots r4;
  // The position's joints may have turned h5 by turn_spread: the right side is known to that.
  const double spread = pos.turn_spread > 0 ? pos.turn_spread / norm2(setup.sp4_a, setup.sp4_b) : 0.0;
  solve_cos_sin(setup.sp4_a, setup.sp4_b, setup.h3.dot(rd_h5) - setup.sp4_c, setup.sp4_tolerance + spread, r4,
                pos.turn_spread);
  out.r4.take(r4);
  // A generic orthogonal wrist's second solution is its first flipped (SphericalSetup::orthogonal).
  out.flips = setup.orthogonal && r4.count == 2 && !r4.near_double[0] && !r4.near_double[1];
  const TwoRoots& w = out.r4;
  if (w.count > 0) out.t4[0] = angle_of(w.c[0], w.s[0]);
  if (w.count > 1) out.t4[1] = out.flips ? wrap_half_turns(-out.t4[0] - setup.two_beta) : angle_of(w.c[1], w.s[1]);
}

void spherical_wrist_finish(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                            const PositionSolution& pos, const WristStart& start, const double* preferred,
                            Candidates& out) {
  const PositionerSetup& ps = setup.pos;
  const Vector3d& wt = stage.wt;
  const auto& js = chain.joints;
  const Vector3d &h3 = setup.h3, &h4 = setup.h4, &h5 = setup.h5;
  // Rd^T h3 = Tr^T R03 h3, only through its coordinates in h5's plane.
  Vector3d r03h3 = h3;  // R03 h3
  for (std::size_t k = 3; k-- > 0;) r03h3 = turn(js[k], pos.j[k], r03h3);
  const double qa3 = setup.e3a.dot(start.rd_h5), qb3 = setup.e3b.dot(start.rd_h5);
  // Axis 6's component normal to axis 4 (a unit vector's): the sine between them, near 0 near the
  // wrist singularity. A flag for the caller only (the nearest search, without labels, never reads it).
  const bool near_wrist = out.labels && !(qa3 * qa3 + qb3 * qb3 >= kNearSingularSine * kNearSingularSine);
  const double qa5 = stage.tx5.dot(r03h3), qb5 = stage.tx5b.dot(r03h3);
  // Branch labels shared by the wrist's two solutions, and the position's near-singular flag.
  Branch branch;
  bool near_position = false;
  if (out.labels) near_position = position_labels(js, ps, pos, wt, branch);
  bool flip_next = false;
  std::array<JointValue, 3> w;  // joints 3, 4, 5
  for (int i = 0; i < start.r4.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    std::uint32_t free = pos.free, preset = pos.free;
    const double c4 = start.r4.c[k], s4 = start.r4.s[k];
    // det[h3, h4, h5] at the solution (the wrist label's product) within kNearSingularSine of 0:
    // the wrist's axes coplanar, its singularity for any twists (for right-angle twists the same
    // as near_wrist; with others axes 4 and 6 need not come in line).
    const double wrist_det = c4 * setup.flip_c + s4 * setup.flip_s;
    const bool coplanar = out.labels && !(std::abs(wrist_det) >= kNearSingularSine);
    bool singular = pos.singular || start.r4.near_double[k] || near_wrist || near_position || coplanar;
    if (flip_next) {  // w holds the first solution, a generic one
      w[0] = flip_half_turn(w[0]);
      w[1] = {c4, s4, start.t4[k]};
      w[2] = flip_half_turn(w[2]);
    } else {
      bool generic = true;
      w[1] = {c4, s4, start.t4[k]};
      // q3: R(h3, q3) R(h4, q4) h5 = Rd h5, in h3's plane.
      const std::array<double, 2> p3 = setup.r45.at(c4, s4), p5 = setup.r43.at(c4, -s4);
      if (sp1_plane(p3[0], p3[1], qa3, qb3, w[0].c, w[0].s)) {
        // q5: R(h5, -q5) R(h4, -q4) h3 = Rd^T h3, in h5's plane.
        double c, s;
        if (sp1_plane(p5[0], p5[1], qa5, qb5, c, s)) {
          w[2].c = c;
          w[2].s = -s;
        } else {
          w[2] = from_angle(preferred[5]);
          free |= 32u;
          preset |= 32u;
          singular = true;
          generic = false;
        }
      } else {
        // Axes 4 and 6 in line: q4 + q6 (or their difference) is fixed, q4 is taken from the start;
        // q6 from R(h5, q6) x5 = R(h4, q4)^T R(h3, q3)^T Rd x5.
        w[0] = from_angle(preferred[3]);
        Vector3d rd_x5 = stage.tx5;
        for (std::size_t j = 0; j < 3; ++j) rd_x5 = unturn(js[j], pos.j[j], rd_x5);
        const Vector3d target_x5 = rotate(h4, c4, -s4, rotate(h3, w[0].c, -w[0].s, rd_x5));
        if (!sp1(h5, setup.x5, target_x5, w[2].c, w[2].s)) w[2] = from_angle(preferred[5]);
        free |= 8u | 32u;
        preset |= 8u;
        singular = true;
        generic = false;
      }
      flip_next = start.flips && generic;  // else (a singular first solution) the second is solved in full
      // Two roots merged, yet the wrist is not in line: the flipped wrist is a distinct solution.
      out.incomplete = out.incomplete || (generic && start.r4.near_double[k]);
      set_angle(w[0]);  // joint 4's angle comes with the start
      set_angle(w[2]);
    }
    Branch b = branch;
    b.wrist = sign_label(wrist_det);
    const std::array<JointValue, 6> x = {pos.j[0], pos.j[1], pos.j[2], w[0], w[1], w[2]};
    store(chain, x.data(), free, preset, singular, b, out);
  }
}

void spherical_wrists(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                      const PositionSolution& pos, const double* preferred, Candidates& out) {
  WristStart start;
  spherical_wrist_start(chain, setup, stage, pos, start);
  spherical_wrist_finish(chain, setup, stage, pos, start, preferred, out);
}

void solve_spherical(const PoeChain& chain, const SphericalSetup& setup, const Transform& target,
                     const double* preferred, Candidates& out) {
  SphericalStage stage;
  spherical_stage(chain, setup, target, stage);
  PositionRoots roots;
  spherical_roots(setup, stage, preferred, roots);
  PositionSolutions positions;
  positions.count = 0;
  for (int r = 0; r < roots.count; ++r) {
    const auto& root = roots.items[static_cast<std::size_t>(r)];
    const int first = positions.count, before_root = out.count;
    spherical_back(chain, setup, stage, root, preferred, positions);
    for (int i = first; i < positions.count; ++i) {
      const PositionSolution& pos = positions.items[static_cast<std::size_t>(i)];
      const int before = out.count;
      spherical_wrists(chain, setup, stage, pos, preferred, out);
      // So too a singular position (a shoulder singularity: a 7-DoF arm with joint 1 held and
      // joint 2 at 0, axes 1 and 3 in line, placed joint 2 1.3e-6 rad off), whose error turns the
      // wrist: with wrist twists of 0.26 and -0.13 rad near its tangent, the wrist's SP4 missed
      // by 4.8e-6 of its coefficients, and the set was empty and called complete
      // (fuzz/reproducers/analytic_singular_position_no_wrist.bin).
      if (((pos.free != 0 || pos.singular) && out.count == before) || pos.doubt) out.incomplete = true;
    }
    // A free joint (its value the start's) whose partial solution led to no candidate: at other
    // values of that joint there may be solutions. A wrist whose twists are not right angles
    // reaches only some orientations, so with the wrist centre on axis 0 (joint 0 free) the
    // start's joint 0 may leave it none while others give a continuum: the set was empty and
    // called complete, and AutoSolver said unreachable for a reachable target. So too a
    // near-double root (known to about the square root of the rounding) that led to none: its
    // back-substitution may miss a tangency by more than kBackTolerance (a stretched elbow whose
    // shoulder axes are 0.0115 rad from parallel: 1.3e-6 beyond, no position, an empty set
    // called complete).
    if ((root.free != 0 || root.singular) && out.count == before_root) out.incomplete = true;
  }
  if (positions.dropped) out.incomplete = true;
  // An ill-conditioned positioner (PositionerSetup::ill) that gives no candidate at all: its roots
  // and positions may be lost to the rounding rather than absent (FUZZING.md, finding 38). Axes 1
  // and 2 1e-6 m apart and 1e-6 rad from parallel (read as rank one, rows of 1e-6): joint 3's root
  // 1.4e-4 rad off, within its spread, moved joint 1's SP4 by 1.7 times its coefficients, and 71 %
  // of random targets had no position. Every axis within about 1e-6 m of one point: joint 3's
  // equation a near-tangency whose terms cancel to 1e-35, no root for 1.8 % of them. Each an empty
  // set called complete, and AutoSolver, from the generating configuration too, unreachable.
  if (out.count == 0 && setup.pos.ill) out.incomplete = true;
  // So too positions none of which gives a candidate, one of them near a shoulder or elbow
  // singularity by the labels' tests (which the wrists run only where labels are asked for): it
  // is known less well than its flags say, and its wrist's SP4 near a tangency may miss. Axes 1 to 3
  // within 1e-6 rad of parallel (every position near-singular), at q5 = 1e-6 with wrist twists
  // of 0.3 rad: no wrist for either position, an empty set called complete (5 of 345,000 targets
  // of near-degenerate tables; FUZZING.md, finding 42).
  if (out.count == 0 && !out.incomplete)
    for (int i = 0; i < positions.count; ++i) {
      Branch unused;
      if (position_labels(chain.joints, setup.pos, positions.items[static_cast<std::size_t>(i)], stage.wt, unused)) {
        out.incomplete = true;
        break;
      }
    }
}

namespace {

/// sigma_i(q0) = alpha_i(q0) - b0_i - delta_i: the two invariant equations' values at joint 0's angle.
double parallel_sigma(const ParallelStage& st, const ParallelSetup& s, double c0, double s0, std::size_t i) {
  const double delta = i == 0 ? s.delta1 : 0.0;
  return st.al[i][0] + st.al[i][1] * c0 + st.al[i][2] * s0 - s.b0[i] - delta;
}

}  // namespace

void parallel_stage(const PoeChain& chain, const ParallelSetup& s, const Transform& target, const double* preferred,
                    ParallelStage& st) {
  const auto& js = chain.joints;
  st.tm = chain_motion(chain, target);
  const Vector3d &h = s.h, &h0 = js[0].h, &h5 = js[5].h, &o0 = js[0].o;
  st.p6 = st.tm(s.o5);
  st.tx5 = st.tm.r * s.x5;
  st.ty5 = st.tm.r * s.y5;
  // alpha_i(q0) = h . R(h0, -q0) a_i = A0 + Ac cos q0 + As sin q0
  const std::array<Vector3d, 2> a = {st.p6 - o0, st.tm.r * h5};
  const double hh0 = h.dot(h0);
  for (std::size_t i = 0; i < 2; ++i) {
    const double h0a = h0.dot(a[i]);
    st.al[i] = {h0a * hh0, h.dot(a[i]) - h0a * hh0, -h.dot(h0.cross(a[i]))};
  }
  using Rank = PositionerSetup::Rank;
  const double mag = std::abs(st.al[0][0]) + std::abs(st.al[0][1]) + std::abs(st.al[0][2]) + std::abs(s.b0[0]) +
                     std::abs(s.delta1) + std::abs(st.al[1][0]) + std::abs(st.al[1][1]) + std::abs(st.al[1][2]) +
                     std::abs(s.b0[1]);
  auto equation = [&](double c0, double s0) -> Sample {
    const double s0v = parallel_sigma(st, s, c0, s0, 0), s1v = parallel_sigma(st, s, c0, s0, 1);
    if (s.rank == Rank::one) {
      const double sd = s.dominant == 0 ? s0v : s1v, so = s.dominant == 0 ? s1v : s0v;
      return {so - s.kappa * sd, mag * (1 + std::abs(s.kappa))};
    }
    const double ad0 = s.mu[1][1] * s0v - s.mu[0][1] * s1v, ad1 = -s.mu[1][0] * s0v + s.mu[0][0] * s1v;
    const double lhs = ad0 * ad0 + ad1 * ad1, rhs = s.det * s.det;
    return {lhs - rhs, lhs + rhs + (s.mu_size * mag) * (s.mu_size * mag)};
  };
  st.r0 = s.rank == Rank::one ? trig1_roots(equation, s.rank_slack) : trig2_roots(equation);
  st.free0 = 0;
  if (st.r0.identically_zero) {  // the wrist point on axis 1
    const JointValue f = from_angle(preferred[0]);
    st.r0.push(f.c, f.s, true);
    st.free0 = 1u;
  }
  for (int i0 = 0; i0 < st.r0.count; ++i0) {
    const auto k0 = static_cast<std::size_t>(i0);
    st.q0[k0] = angle_of(st.r0.c[k0], st.r0.s[k0]);
  }
}

void parallel_wrists(const PoeChain& chain, const ParallelSetup& s, const ParallelStage& stage, const double* preferred,
                     bool labels, ParallelWrists& out) {
  const auto& js = chain.joints;
  const Vector3d &h = s.h, &h0 = js[0].h, &o0 = js[0].o;
  const AngleRoots& r0 = stage.r0;
  using Rank = PositionerSetup::Rank;
  out.count = 0;
  for (int i0 = 0; i0 < r0.count; ++i0) {
    const auto k0 = static_cast<std::size_t>(i0);
    JointValue v0;
    v0.c = r0.c[k0];
    v0.s = r0.s[k0];
    v0.t = stage.q0[k0];
    const double s0v = parallel_sigma(stage, s, v0.c, v0.s, 0), s1v = parallel_sigma(stage, s, v0.c, v0.s, 1);
    // q4: (cos, sin) = adj(mu) sigma / det, and/or subproblem 4 on the dominant equation.
    AngleRoots r4;
    if (s.rank != Rank::one) {
      const double sign = s.det > 0 ? 1.0 : -1.0;  // normalised below: det's sign, not a division
      double c4, s4;
      if (unit_pair(sign * (s.mu[1][1] * s0v - s.mu[0][1] * s1v), sign * (-s.mu[1][0] * s0v + s.mu[0][0] * s1v), c4,
                    s4))
        r4.push(c4, s4, false);
    }
    if (s.rank != Rank::two) {
      const auto& m = s.mu[static_cast<std::size_t>(s.dominant)];
      solve_cos_sin(m[0], m[1], s.dominant == 0 ? s0v : s1v, kBackTolerance, r4);
    }
    const Vector3d r0h = rotate(h0, v0.c, v0.s, h);
    // Joint 0's two roots within kNearSingularSine of merging: a shoulder singularity (the wrist
    // point on the plane of axes 1 and 2). The label's product is the derivative of joint 0's
    // equation, h . R0^T v = delta1, at the root: rho sin(delta) for the roots phi +- delta, rho =
    // |h x h0| |v normal to h0| (1e-6 rad from it, ur5's complete set flagged nothing). For the
    // caller only, as the wrist's test below.
    std::int8_t shoulder = 0;
    bool near_shoulder = false;
    if (labels) {
      const Vector3d v = stage.p6 - o0;
      const double turn_sign = v.dot(r0h.cross(h0)), hv = h0.dot(v);
      shoulder = sign_label(turn_sign);
      near_shoulder =
          turn_sign * turn_sign < kNearSingularSine * kNearSingularSine * s.normal_h0 * (v.squaredNorm() - hv * hv);
    }
    // Rd^T R0 h = tm.r^T R0 h in h5's plane: its coordinates along tm.r x5 and tm.r y5.
    const double ta = stage.tx5.dot(r0h), tb = stage.ty5.dot(r0h);
    // The sine between axis 6 and the parallel axes (joint 4's): near 0 near the wrist singularity.
    // A flag for the caller only (the nearest search, without labels, never reads it).
    const bool near_wrist = labels && !(ta * ta + tb * tb >= kNearSingularSine * kNearSingularSine);
    for (int i4 = 0; i4 < r4.count && out.count < ParallelWrists::kCapacity; ++i4) {
      const auto k4 = static_cast<std::size_t>(i4);
      ParallelWrist& pw = out.items[static_cast<std::size_t>(out.count++)];
      pw.j[0] = v0;
      pw.free = stage.free0;
      pw.double_root = r0.near_double[k0] || r4.near_double[k4];
      pw.singular = pw.double_root || near_wrist || near_shoulder;
      pw.shoulder = shoulder;
      JointValue& v4 = pw.j[1];
      JointValue& v5 = pw.j[2];
      v4.c = r4.c[k4];
      v4.s = r4.s[k4];
      set_angle(v4);
      // q5: R(h5, -q5) R(h4, q4)^T h = Rd^T R0 h, in h5's plane
      double c, sn;
      const std::array<double, 2> p4 = s.r4h.at(v4.c, -v4.s);
      if (sp1_plane(p4[0], p4[1], ta, tb, c, sn)) {
        v5.c = c;
        v5.s = -sn;
        set_angle(v5);
        pw.incomplete = r4.near_double[k4];  // merged, not in line: the flipped wrist is distinct
      } else {
        v5 = from_angle(preferred[5]);
        pw.free |= 32u;
        pw.singular = true;
        pw.incomplete = true;
      }
      // The wrist label's product is det[h, h4, h5] at the solution: the three axes within
      // kNearSingularSine of coplanar is the wrist singularity of any twists (for right-angle ones
      // the same as the sine test above).
      const double wrist_det = v4.c * s.flip_c + v4.s * s.flip_s;
      pw.wrist = labels ? sign_label(wrist_det) : std::int8_t{0};
      if (labels && !(std::abs(wrist_det) >= kNearSingularSine)) pw.singular = true;
      // Axis 6 within kNearFreeSine of the parallel axes with joint 0's root near-double (known to
      // about the square root of the rounding): ta and tb, whose direction gives joint 5, are then
      // of that root's error's size. A wrist of 1 rad twists in line got joint 5 at 0.28 instead of
      // -1, the elbow no root, and the set was empty and called complete. There joint 5 is also
      // taken as free (the start's value), both are flagged, and the set is what was found. (With
      // joint 0's root regular, as ur5's 1e-6 from in line, joint 5 is known to 1e-10.)
      if (r0.near_double[k0] && !(pw.free & 32u) && !(ta * ta + tb * tb >= kNearFreeSine * kNearFreeSine) &&
          out.count < ParallelWrists::kCapacity) {
        pw.singular = true;
        pw.incomplete = true;
        ParallelWrist& twin = out.items[static_cast<std::size_t>(out.count++)];
        twin = pw;
        twin.j[2] = from_angle(preferred[5]);
        twin.free |= 32u;
      }
    }
  }
}

void parallel_elbow(const PoeChain& chain, const ParallelSetup& s, const ParallelStage& stage, const ParallelWrist& pw,
                    ElbowStart& out) {
  const auto& js = chain.joints;
  const JointValue &v0 = pw.j[0], &v4 = pw.j[1], &v5 = pw.j[2];
  // G o3 = e0^-1 (T M^-1) e5^-1 e4^-1 o3, the planar arm's target, through the motions one by one.
  const Vector3d p3 = unmove(js[0], v0, stage.tm(unmove(js[5], v5, unmove(js[4], v4, js[3].o))));
  // A family flagged singular is known less well than the rounding: its elbow's tangency may be
  // missed by more (kElbowTangentTolerance).
  planar_2r_start(s.a2, s.b2, s.c2, {s.ea.dot(p3), s.eb.dot(p3)}, out.planar,
                  pw.singular || pw.double_root ? kElbowTangentTolerance : kBackTolerance);
  const TwoRoots& rb = out.planar.rb;
  for (int i = 0; i < rb.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.t2[k] = angle_of(rb.c[k], s.sign[1] * rb.s[k]);
  }
}

void parallel_finish(const PoeChain& chain, const ParallelSetup& s, const ParallelStage& stage, const ParallelWrist& pw,
                     const ElbowStart& elbow_start, const double* preferred, Candidates& out) {
  const auto& js = chain.joints;
  const JointValue &v0 = pw.j[0], &v4 = pw.j[1], &v5 = pw.j[2];
  // G = e1 e2 e3 = e0^-1 (T M^-1) e5^-1 e4^-1: a rotation about h by theta = sum sign_k q_k. Its
  // twist is G ea's angle in the plane (ea, eb): with eb = h x ea, G eb = h x G ea, so that
  // twist_about's two terms are each twice this one. G ea is taken through the motions one by one
  // rather than as products of 3 x 3 matrices.
  const Vector3d gea = unturn(js[0], v0, stage.tm.r * unturn(js[5], v5, unturn(js[4], v4, s.ea)));
  double ct = 1, st = 0;
  unit_pair(s.ea.dot(gea), s.eb.dot(gea), ct, st);
  out.incomplete = out.incomplete || pw.incomplete;
  planar_2r_finish(
      elbow_start.planar,
      [&](int root, double ca, double sa, double cb, double sb, bool free_a, bool sing, double elbow) {
        std::uint32_t fr = pw.free;
        if (free_a) {
          const double pa = s.sign[0] * preferred[1];
          sincos(pa, sa, ca);
          fr |= 2u;
        }
        // phi3 = theta - phi1 - phi2
        const double c12 = ca * cb - sa * sb, s12 = sa * cb + ca * sb;
        const double c3 = ct * c12 + st * s12, s3 = st * c12 - ct * s12;
        std::array<JointValue, 6> x = {v0,
                                       JointValue{ca, s.sign[0] * sa, 0},
                                       JointValue{cb, s.sign[1] * sb, elbow_start.t2[static_cast<std::size_t>(root)]},
                                       JointValue{c3, s.sign[2] * s3, 0},
                                       v4,
                                       v5};
        set_angle(x[1]);  // the elbow's angle comes with its start
        set_angle(x[3]);
        store(chain, x.data(), fr, fr, pw.singular || sing || free_a, {pw.shoulder, sign_label(elbow), pw.wrist}, out);
      },
      out.labels);
}

void solve_parallel(const PoeChain& chain, const ParallelSetup& s, const Transform& target, const double* preferred,
                    Candidates& out) {
  ParallelStage stage;
  parallel_stage(chain, s, target, preferred, stage);
  ParallelWrists wrists;
  parallel_wrists(chain, s, stage, preferred, out.labels, wrists);
  // Joint 0 free with no wrist at the start's value: with the invariant equations of rank one
  // (axes 5 and 6 tilted 0.11 and 0.09 rad from the parallel axes and from each other) joint 4
  // has roots only where joint 0's sigma is small enough, not at every value of joint 0. The set
  // was empty and called complete, while solutions lay 0.3 rad from the start
  // (fuzz/reproducers/analytic_free_joint0_no_wrist.bin).
  // So too a near-double root of joint 0 (known to about the square root of the rounding): a
  // rank-one reading's double root came out as two at +-9.8e-4 rad, and joint 4 had no root at
  // either (fuzz/reproducers/analytic_rank_one_split_root_no_wrist.bin).
  bool doubtful0 = stage.free0 != 0;
  for (int i = 0; i < stage.r0.count; ++i) doubtful0 = doubtful0 || stage.r0.near_double[static_cast<std::size_t>(i)];
  if (doubtful0 && wrists.count == 0) out.incomplete = true;
  for (int k = 0; k < wrists.count; ++k) {
    const ParallelWrist& pw = wrists.items[static_cast<std::size_t>(k)];
    ElbowStart elbow;
    parallel_elbow(chain, s, stage, pw, elbow);
    const int before = out.count;
    parallel_finish(chain, s, stage, pw, elbow, preferred, out);
    // A free joint (its value the start's) whose family led to no candidate: the set is what was
    // found. Joint 0 taken as free (its equation vanished within its bound: the wrist point on axis
    // 1) and no elbow root at the start's value: on the axis itself every value is the same and
    // there is no solution; but where the equation was only small (axis 1 2e-4 rad from the arm's
    // parallel axes, a 29 m arm), the solutions lie at other values of joint 0: the set was empty
    // and called complete (fuzz/reproducers/analytic_free_joint0_no_elbow.bin).
    // So too a family of a near-double root (as solve_spherical's).
    if ((pw.free != 0 || pw.double_root) && out.count == before) out.incomplete = true;
  }
  // As solve_spherical's ill-conditioned positioner: joint 0's equations ill-conditioned (axes 4
  // and 5 1e-6 and 0.0087 rad from the arm's parallel axes) and no candidate at all: for 52 % of
  // random targets an empty set called complete (FUZZING.md, finding 40).
  if (out.count == 0 && s.ill) out.incomplete = true;
}

void solve_planar(const PoeChain& chain, const PlanarSetup& s, const Transform& target, const double* preferred,
                  Candidates& out) {
  const Rigid tm = chain_motion(chain, target);
  // The turn about h: the twist of the target's rotation (its swing about an axis normal to h is
  // what a masked request ignores): atan2(s . h, tr R - h^T R h) with s the skew part of R.
  double ct, st;
  twist_about(tm.r, s.ea, s.eb, ct, st);
  // The tool point's height gives the prismatic joint; its place in the plane, less the last
  // revolute joint's turn, the point the 2R part must reach.
  const Vector3d tool = target.translation(), home_tool = chain.home.translation();
  std::array<JointValue, kMaxClosedFormJoints> v{};
  double t = 0;
  if (s.prismatic >= 0) {
    const auto p = static_cast<std::size_t>(s.prismatic);
    t = s.sign[p] * s.h.dot(tool - home_tool);
    v[p].t = t;
  }
  Vector3d placed = tool - t * (s.prismatic >= 0 ? s.sign[static_cast<std::size_t>(s.prismatic)] : 0.0) * s.h;
  if (s.revolute_count == 3) placed -= rotate(s.h, ct, st, home_tool - s.point);
  const auto ra = static_cast<std::size_t>(s.rev[0]), rb = static_cast<std::size_t>(s.rev[1]);
  PlanarStart arm;
  planar_2r_start(s.a2, s.b2, {s.ea.dot(s.point), s.eb.dot(s.point)}, {s.ea.dot(placed), s.eb.dot(placed)}, arm);
  planar_2r_finish(arm, [&](int, double ca, double sa, double cb, double sb, bool free_a, bool sing, double elbow) {
    std::array<JointValue, kMaxClosedFormJoints> x = v;
    std::uint32_t free = 0;
    if (free_a) {
      const double pa = s.sign[ra] * preferred[ra];
      ca = std::cos(pa);
      sa = std::sin(pa);
      free |= 1u << ra;
    }
    x[ra] = {ca, s.sign[ra] * sa, 0};
    x[rb] = {cb, s.sign[rb] * sb, 0};
    if (s.revolute_count == 3) {
      const auto rc = static_cast<std::size_t>(s.rev[2]);
      const double c12 = ca * cb - sa * sb, s12 = sa * cb + ca * sb;
      x[rc] = {ct * c12 + st * s12, s.sign[rc] * (st * c12 - ct * s12), 0};
    }
    for (int j = 0; j < chain.n; ++j)
      if (chain.joints[static_cast<std::size_t>(j)].revolute) set_angle(x[static_cast<std::size_t>(j)]);
    Branch b;
    b.elbow = sign_label(elbow);
    store(chain, x.data(), free, free, sing || free_a, b, out);
  });
}

}  // namespace dhik::detail
