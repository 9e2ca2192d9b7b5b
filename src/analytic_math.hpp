#pragma once
// The closed-form solvers' mathematics: real roots of polynomials up to degree 4, roots of
// trigonometric polynomials of degree 1 and 2 in one angle, rotations about an axis, the
// subproblems (Paden-Kahan's: rotate a vector onto another, SP1, in 3-D or in a plane's
// coordinates; a dot product equation, SP4, as its A cos t + B sin t = C core) and rigid motions.
// Everything is inline, fixed-size and allocation-free.
//
// Angles are carried as (cos, sin) pairs wherever possible: a subproblem's answer is the pair, the
// next rotation uses it directly, and atan2 is taken once, for the output.

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "dhik/pose.hpp"
#include "fast_atan2.hpp"
#include "fast_sincos.hpp"

namespace dhik::detail {

// ---------------------------------------------------------------------------------------------
// Polynomials

/// Relative imaginary part below which a complex root counts as a (near-double) real one.
inline constexpr double kNearRealTolerance = 1e-5;
/// Relative imaginary part below which a complex pair is a near miss of a double root, tested on
/// the exact equation (RealRoots::miss): a root of higher multiplicity is known only to a higher
/// root of the rounding (a quadruple one of a 6R arm's joint 3 came out as pairs 6e-4 and 1.1e-5
/// off the real axis).
inline constexpr double kNearMissImag = 1e-2;

/// Real roots, and the real parts of complex pairs whose imaginary part is below the tolerance:
/// a near-double real root that rounding has pushed off the real axis must not be lost. The caller
/// polishes and verifies every candidate, so a spurious one costs time, not correctness.
struct RealRoots {
  int count = 0;
  std::array<double, 4> x{};
  std::array<bool, 4> near_double{};  ///< from a (near-)double root: a singular configuration
  /// The real parts of complex pairs nearly real (imaginary part within kNearMissImag, beyond
  /// kNearRealTolerance): where a double root may lie that the rounding moved off the real axis,
  /// for the caller to test on the exact equation.
  int misses = 0;
  std::array<double, 2> miss{};
  void push(double v, bool near) {
    if (count < 4) {
      x[static_cast<std::size_t>(count)] = v;
      near_double[static_cast<std::size_t>(count)] = near;
      ++count;
    }
  }
  void push_miss(double re, double im) {
    if (misses < 2 && im <= kNearMissImag * (1 + std::abs(re))) miss[static_cast<std::size_t>(misses++)] = re;
  }
};

/// sqrt(a^2 + b^2) without libm's hypot: the closed forms' values are far from overflow.
inline double norm2(double a, double b) { return std::sqrt(a * a + b * b); }

/// Two real roots of a joint's equation closer than this (rad) are one near-double root (a
/// quadratic's discriminant below 1e-12 of its scale flags roots about as close).
inline constexpr double kNearDoubleRoots = 1e-6;
/// A value's rounding, relative to the magnitude of what it is computed from: 16 ulps. Tangency
/// tests relative to a small variation take it as a floor (trig1_roots, the wrist's SP4).
inline constexpr double kRoundingUlps = 16 * std::numeric_limits<double>::epsilon();
/// Two roots of a joint's equation closer than this (the sine between them) are checked for a
/// double root that the rounding split: E vanishing between them within its rounding.
inline constexpr double kSplitRootSine = 1e-3;

/// a x^2 + b x + c = 0 with a != 0.
inline void quadratic_roots(double a, double b, double c, RealRoots& out) {
  const double disc = b * b - 4 * a * c;
  const double scale = b * b + std::abs(4 * a * c);
  if (disc < 0) {
    const double re = -b / (2 * a), im = std::sqrt(-disc) / (2 * std::abs(a));
    if (im <= kNearRealTolerance * (1 + std::abs(re)))
      out.push(re, true);
    else
      out.push_miss(re, im);
    return;
  }
  const double sq = std::sqrt(disc);
  const bool near = disc <= 1e-12 * scale;
  const double q = -0.5 * (b + std::copysign(sq, b));
  if (q == 0) {  // b = 0 and disc = 0: a double root at 0
    out.push(0.0, true);
    return;
  }
  out.push(q / a, near);
  out.push(c / q, near);
}

inline double cubic_value(double b, double c, double d, double x) { return ((x + b) * x + c) * x + d; }

/// The largest real root of x^3 + b x^2 + c x + d (Cardano or the trigonometric form, then Newton).
inline double cubic_largest_root(double b, double c, double d) {
  const double b3 = b / 3.0;
  const double p = c - b * b3;                         // depressed: z^3 + p z + q, x = z - b/3
  const double q = (2.0 * b3 * b3 - c) * b3 + d;       // 2b^3/27 - bc/3 + d
  const double delta = 0.25 * q * q + p * p * p / 27;  // (q/2)^2 + (p/3)^3
  double z;
  if (delta > 0) {
    const double t = -(0.5 * q + std::copysign(std::sqrt(delta), q));
    const double u = std::cbrt(t);
    z = u != 0 ? u - p / (3 * u) : 0.0;
  } else if (p < 0) {
    const double r = std::sqrt(-p / 3);
    const double arg = std::clamp(-0.5 * q / (r * r * r), -1.0, 1.0);
    z = 2 * r * std::cos(std::acos(arg) / 3);
  } else {
    z = 0;  // p = q = 0: a triple root
  }
  double x = z - b3;
  for (int i = 0; i < 2; ++i) {  // Newton, only while it improves
    const double f = cubic_value(b, c, d, x);
    const double df = (3 * x + 2 * b) * x + c;
    if (df == 0) break;
    const double nx = x - f / df;
    if (!(std::abs(cubic_value(b, c, d, nx)) < std::abs(f))) break;
    x = nx;
  }
  return x;
}

inline double poly_value(const std::array<double, 5>& c, int degree, double x, double& derivative) {
  double v = c[static_cast<std::size_t>(degree)], dv = 0;
  for (int k = degree - 1; k >= 0; --k) {
    dv = dv * x + v;
    v = v * x + c[static_cast<std::size_t>(k)];
  }
  derivative = dv;
  return v;
}

/// Newton steps on the polynomial, kept only while they lower |p(x)|.
inline double polish_root(const std::array<double, 5>& c, int degree, double x) {
  for (int i = 0; i < 3; ++i) {
    double df;
    const double f = poly_value(c, degree, x, df);
    if (f == 0 || df == 0) break;
    const double nx = x - f / df;
    double dummy;
    if (!(std::abs(poly_value(c, degree, nx, dummy)) < std::abs(f))) break;
    x = nx;
  }
  return x;
}

/// Real (and near-real) roots of a quartic from the eigenvalues of its companion matrix (Eigen's
/// real Schur form, fixed size: no allocation), each polished by Newton. Slower than Ferrari's, and
/// robust where the roots differ by orders of magnitude.
inline void quartic_roots_companion(const std::array<double, 5>& c, RealRoots& out) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 4; ++i) m(0, i) = -c[static_cast<std::size_t>(3 - i)] / c[4];
  m(1, 0) = m(2, 1) = m(3, 2) = 1;
  const Eigen::EigenSolver<Eigen::Matrix4d> es(m, false);
  if (es.info() != Eigen::Success) return;
  for (int i = 0; i < 4; ++i) {
    const std::complex<double> z = es.eigenvalues()[i];
    if (std::abs(z.imag()) <= kNearRealTolerance * (1 + std::abs(z.real()))) {
      // A near-real pair gives the same real part twice: keep one.
      bool seen = false;
      for (int k = 0; k < out.count; ++k)
        seen = seen || (out.near_double[static_cast<std::size_t>(k)] && z.imag() != 0 &&
                        std::abs(out.x[static_cast<std::size_t>(k)] - polish_root(c, 4, z.real())) <=
                            1e-12 * (1 + std::abs(z.real())));
      if (!seen) out.push(polish_root(c, 4, z.real()), z.imag() != 0);
    } else if (z.imag() > 0) {
      out.push_miss(z.real(), z.imag());
    }
  }
}

/// Real (and near-real) roots of c[4] x^4 + c[3] x^3 + c[2] x^2 + c[1] x + c[0], c[4] != 0, by
/// Ferrari's factorisation into two quadratics (the resolvent cubic's largest root), each root
/// polished by Newton on the quartic. Where the coefficients span more than three orders of
/// magnitude against the leading one (roots of very different sizes, which Ferrari's cancellations
/// lose), by the companion matrix instead.
inline void quartic_roots(const std::array<double, 5>& c, RealRoots& out) {
  double spread = 0;
  for (int k = 0; k < 4; ++k) spread = std::max(spread, std::abs(c[static_cast<std::size_t>(k)]));
  if (spread > 1e3 * std::abs(c[4])) {
    quartic_roots_companion(c, out);
    return;
  }
  const double inv = 1.0 / c[4];
  const double a = c[3] * inv, b = c[2] * inv, cc = c[1] * inv, d = c[0] * inv;
  // Depressed: x = y - a/4, y^4 + p y^2 + q y + r.
  const double a2 = a * a;
  const double p = b - 0.375 * a2;
  const double q = cc - 0.5 * a * b + 0.125 * a2 * a;
  const double r = d - 0.25 * a * cc + 0.0625 * a2 * b - 3.0 / 256.0 * a2 * a2;
  RealRoots ys;
  const double scale = std::abs(p) + std::sqrt(std::abs(r)) + std::cbrt(std::abs(q)) + 1e-300;
  if (std::abs(q) <= 1e-14 * scale * scale * scale) {
    // Biquadratic: y^2 = w for the roots w of w^2 + p w + r.
    RealRoots ws;
    const double disc = p * p - 4 * r;
    if (disc < 0) {
      // Complex w: y = +-sqrt(w) are complex too, near-real only when w is near the positive axis.
      const double re = -0.5 * p, im = 0.5 * std::sqrt(-disc);
      const double mod = norm2(re, im);
      const double yr = std::sqrt(0.5 * (mod + re)), yi = std::sqrt(0.5 * (mod - re));
      if (yi <= kNearRealTolerance * (1 + yr)) {
        ys.push(yr, true);
        ys.push(-yr, true);
      } else {
        ys.push_miss(yr, yi);
        ys.push_miss(-yr, yi);
      }
    } else {
      quadratic_roots(1.0, p, r, ws);
      for (int i = 0; i < ws.count; ++i) {
        const double w = ws.x[static_cast<std::size_t>(i)];
        const bool nd = ws.near_double[static_cast<std::size_t>(i)];
        if (w >= 0) {
          const double s = std::sqrt(w);
          ys.push(s, nd || s <= 1e-7 * scale);
          ys.push(-s, nd || s <= 1e-7 * scale);
        } else if (std::sqrt(-w) <= kNearRealTolerance) {
          ys.push(0.0, true);
        } else {
          ys.push_miss(0.0, std::sqrt(-w));
        }
      }
    }
  } else {
    // y^4 + p y^2 + q y + r = (y^2 + m + p/2)^2 - (2m y^2 - q y + m^2 + m p + p^2/4 - r), a perfect
    // square on the right for the resolvent's root m > 0: m^3 + p m^2 + (p^2/4 - r) m - q^2/8 = 0.
    const double m = std::max(cubic_largest_root(p, 0.25 * p * p - r, -0.125 * q * q), 0.0);
    const double s = std::sqrt(2 * m);
    const double t = 0.5 * p + m;
    // w = q / (2 s); w^2 = t^2 - r at the root, the better form when s is small.
    const double w = s > 1e-4 * std::sqrt(scale) ? q / (2 * s) : std::copysign(std::sqrt(std::max(0.0, t * t - r)), q);
    quadratic_roots(1.0, -s, t + w, ys);
    quadratic_roots(1.0, s, t - w, ys);
  }
  for (int i = 0; i < ys.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.push(polish_root(c, 4, ys.x[k] - 0.25 * a), ys.near_double[k]);
  }
  for (int i = 0; i < ys.misses; ++i) out.push_miss(ys.miss[static_cast<std::size_t>(i)] - 0.25 * a, 0.0);
}

/// Real roots of a polynomial of degree <= 4 (c[0] the constant term); degree is the highest
/// power whose coefficient is not negligible against the others, nor below `noise` (the rounding
/// of the values it was fitted to). No roots when all vanish.
inline void poly_roots(const std::array<double, 5>& c, RealRoots& out, double noise = 0) {
  double big = 0;
  for (const double v : c) big = std::max(big, std::abs(v));
  int degree = 4;
  while (degree > 0 && std::abs(c[static_cast<std::size_t>(degree)]) <= std::max(1e-13 * big, noise)) --degree;
  if (degree == 0) return;
  if (degree == 1) {
    out.push(-c[0] / c[1], false);
  } else if (degree == 2) {
    quadratic_roots(c[2], c[1], c[0], out);
  } else if (degree == 3) {
    // One real root for sure; deflate to a quadratic for the other two.
    const double inv = 1.0 / c[3];
    const double b = c[2] * inv, cc = c[1] * inv, d = c[0] * inv;
    const double x0 = polish_root(c, 3, cubic_largest_root(b, cc, d));
    out.push(x0, false);
    // x^3 + b x^2 + cc x + d = (x - x0)(x^2 + (b + x0) x + e), e = cc + x0 (b + x0)
    RealRoots rest;
    quadratic_roots(1.0, b + x0, cc + x0 * (b + x0), rest);
    for (int i = 0; i < rest.count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      out.push(polish_root(c, 3, rest.x[k]), rest.near_double[k]);
    }
  } else {
    quartic_roots(c, out);
  }
}

/// Real roots in [lo, hi] of a polynomial of degree <= 4 (c[0] the constant term), robust to roots
/// of very different sizes: the roots of its derivative (found the same way, recursively) cut the
/// interval into pieces where it is monotone; each piece whose ends differ in sign holds one root,
/// found by Newton's method kept inside the bracket (bisection where it strays). A turning point
/// where |p| <= noise counts as a (near-)double root. The roots come out sorted.
inline void roots_in(const std::array<double, 5>& c, int degree, double lo, double hi, double noise, RealRoots& out) {
  while (degree > 0 && c[static_cast<std::size_t>(degree)] == 0) --degree;
  if (degree <= 0) return;
  double dummy;
  auto p = [&](double x) { return poly_value(c, degree, x, dummy); };
  if (degree == 1) {
    const double x = -c[0] / c[1];
    if (x >= lo && x <= hi) out.push(x, false);
    return;
  }
  std::array<double, 5> d{};
  for (int k = 1; k <= degree; ++k) d[static_cast<std::size_t>(k - 1)] = k * c[static_cast<std::size_t>(k)];
  RealRoots turns;
  roots_in(d, degree - 1, lo, hi, -1.0, turns);
  std::array<double, 6> at{};
  int m = 0;
  at[static_cast<std::size_t>(m++)] = lo;
  for (int i = 0; i < turns.count; ++i) at[static_cast<std::size_t>(m++)] = turns.x[static_cast<std::size_t>(i)];
  at[static_cast<std::size_t>(m++)] = hi;
  double fa = p(at[0]);
  if (fa == 0) out.push(at[0], false);
  for (int i = 0; i + 1 < m; ++i) {
    double a = at[static_cast<std::size_t>(i)], b = at[static_cast<std::size_t>(i + 1)];
    const double fb = p(b);
    if (fb == 0) {
      out.push(b, i + 1 < m - 1);
    } else if ((fa < 0) != (fb < 0) && fa != 0) {
      // One root in (a, b): Newton from the middle, bisecting when a step leaves the bracket.
      double fl = fa;
      // A piece reaching to an end of the interval (lo and hi lie far beyond the joint's range, the
      // turning points near it): the root is bracketed first by steps doubling out from the near
      // end (from 0 when neither end is near), so that Newton starts close to it rather than
      // crawling in from half way to the far end. A probe landing on the root exactly is the root
      // (the bracket needs a sign at each end: fuzz/reproducers/analytic_root_on_probe.bin).
      bool far_a = i == 0, far_b = i + 1 == m - 1, exact = false;
      double x = 0;
      if (far_a && far_b && a < 0 && 0 < b) {
        const double f0 = p(0.0);
        if (f0 == 0) {
          exact = true;
        } else if ((f0 < 0) == (fl < 0)) {
          a = 0;
          fl = f0;
          far_a = false;
        } else {
          b = 0;
          far_b = false;
        }
      }
      if (!exact && far_a != far_b) {
        const double near = far_a ? b : a;
        const bool near_negative = (far_a ? p(b) : fl) < 0;
        for (double step = 1.0;; step *= 2) {
          const double xs = far_a ? near - step : near + step;
          if (far_a ? !(xs > a) : !(xs < b)) break;
          const double fs = p(xs);
          if (fs == 0) {
            exact = true;
            x = xs;
            break;
          }
          const bool same = (fs < 0) == near_negative;
          if (same == far_a) {  // xs becomes the new b
            b = xs;
          } else {
            a = xs;
            fl = fs;
          }
          if (!same) break;
        }
      }
      if (!exact) x = 0.5 * (a + b);
      for (int it = 0; it < 100 && !exact; ++it) {
        double dfx;
        const double fx = poly_value(c, degree, x, dfx);
        if (fx == 0) break;
        if ((fx < 0) == (fl < 0)) {
          a = x;
          fl = fx;
        } else {
          b = x;
        }
        // Converged once Newton's step is within a few ulp (judged before the bracket's test:
        // rounding can put that last step just outside the bracket, and bisecting from there
        // would halve the bracket down to the ulp, 20 steps and more).
        constexpr double kUlps = 4 * std::numeric_limits<double>::epsilon();
        double nx = dfx != 0 ? x - fx / dfx : 0.5 * (a + b);
        if (std::abs(nx - x) <= kUlps * std::abs(x)) break;
        if (!(nx > a && nx < b)) nx = 0.5 * (a + b);
        if (nx == x || b - a <= kUlps * std::max(std::abs(a), std::abs(b))) break;
        x = nx;
      }
      out.push(x, false);
    } else if (noise >= 0 && i + 1 < m - 1 && std::abs(fb) <= noise) {
      out.push(b, true);  // a turning point that touches zero: a double root
    }
    fa = fb;
  }
}

// ---------------------------------------------------------------------------------------------
// Equations in one joint variable, sampled

/// One evaluation of an equation E(t) = 0: its value and the size of the terms that made it, the
/// scale against which "zero" is judged.
struct Sample {
  double value;
  double magnitude;
};

/// Solutions t of E(t) = 0 for a revolute joint, as (cos t, sin t).
struct AngleRoots {
  int count = 0;
  std::array<double, 4> c{}, s{};
  std::array<bool, 4> near_double{};
  bool identically_zero = false;  ///< E vanishes for every t: the joint is free
  void push(double cv, double sv, bool near) {
    if (count < 4) {
      const auto k = static_cast<std::size_t>(count++);
      c[k] = cv;
      s[k] = sv;
      near_double[k] = near;
    }
  }
};

/// Below this (relative to the terms' magnitude) a sampled equation is identically zero.
inline constexpr double kIdenticallyZero = 1e-11;

/// A cos t + B sin t = C: up to two solutions (SP4's core). `tolerance` is the relative amount by
/// which |C| may exceed sqrt(A^2 + B^2) and still count as the double root (rounding); beyond it
/// there is none. `c_rounding`: how far C is known (absolute); two roots whose |C| is within it of
/// sqrt(A^2 + B^2) are both near-double, since the rounding alone may have split a double root in
/// two, by the square root of the rounding (a planar arm with a 1 um first link, stretched: its
/// elbow's double root came out as +-1.8e-5 rad, neither flagged). Returns false when A = B = 0 (no
/// equation in t).
inline bool solve_cos_sin(double a, double b, double c, double tolerance, AngleRoots& out, double c_rounding = 0) {
  const double rho = norm2(a, b);
  if (!(rho > 0)) return false;
  const double inv = 1.0 / rho;  // one division, not three: they are the latency of this call
  double k = c * inv;
  if (std::abs(k) > 1 + tolerance || !std::isfinite(k)) return true;
  k = std::clamp(k, -1.0, 1.0);
  const double ca = a * inv, sa = b * inv;  // t = phi +- delta, phi = atan2(b, a), cos delta = k
  const double sd = std::sqrt(std::max(0.0, 1 - k * k));
  const bool near = sd <= 1e-7;
  const bool split = 1 - std::abs(k) <= c_rounding * inv;
  out.push(ca * k - sa * sd, sa * k + ca * sd, near || split);
  if (!near) out.push(ca * k + sa * sd, sa * k - ca * sd, split);
  return true;
}

namespace trig {
// Five equally spaced sample angles 2 pi k / 5, and their doubles.
inline constexpr std::array<double, 5> kC = {1.0, 0.30901699437494745, -0.80901699437494734, -0.80901699437494756,
                                             0.30901699437494723};
inline constexpr std::array<double, 5> kS = {0.0, 0.95105651629515353, 0.58778525229247325, -0.58778525229247303,
                                             -0.95105651629515364};
// Three sample angles 0, 2 pi / 3, 4 pi / 3.
inline constexpr std::array<double, 3> kC3 = {1.0, -0.5, -0.5};
inline constexpr std::array<double, 3> kS3 = {0.0, 0.86602540378443865, -0.86602540378443865};
}  // namespace trig

/// N samples of an equation: the values, the largest terms' magnitude and the sample of largest |value|.
template <std::size_t N>
struct Samples {
  std::array<double, N> v{};
  double mag = 0, big = 0;
  std::size_t largest = 0;
  /// The samples vanish against their terms: the equation holds for every value of the joint.
  [[nodiscard]] bool vanish() const { return !(big > kIdenticallyZero * mag); }
};
template <std::size_t N, class F>
Samples<N> take_samples(F&& sample_k) {
  Samples<N> s;
  for (std::size_t k = 0; k < N; ++k) {
    const Sample smp = sample_k(k);
    s.v[k] = smp.value;
    s.mag = std::max(s.mag, smp.magnitude);
    if (std::abs(smp.value) > s.big) {
      s.big = std::abs(smp.value);
      s.largest = k;
    }
  }
  return s;
}

/// Roots of E(t) = e0 + e1 cos t + f1 sin t (a trigonometric polynomial of degree 1), from three
/// samples of the callable E(cos t, sin t) -> Sample. `slack`: how far E itself may be off (an
/// equation that approximates another); a miss of the tangent by no more than that, or than the
/// samples' rounding (16 ulps of their terms' magnitude), is taken as the double root there. The
/// rounding counts where E's variation is small against its terms: a spherical-wrist arm 17 m
/// long with a 0.6 mm and 20 mm positioner at a stretched elbow missed by 1.1e-13 against terms of
/// about 300 (|e0| / rho - 1 = 4.7e-9, beyond the relative 1e-9): no root, and an empty set
/// called complete.
template <class F>
AngleRoots trig1_roots(F&& e, double slack = 0) {
  AngleRoots out;
  const Samples<3> smp = take_samples<3>([&](std::size_t k) { return e(trig::kC3[k], trig::kS3[k]); });
  // Within the slack everywhere, E may vanish for every t: a UR-type arm whose axes 5 and 6 are
  // 1.2e-5 rad apart, its invariant equations read as rank one, had joint 0's equation -3.7e-8 at
  // every angle (terms of 25), which the reading's slack covers, and found no root: an empty set
  // called complete (fuzz/reproducers/analytic_rank_one_free_joint0.bin).
  if (smp.vanish() || (slack > 0 && smp.big <= slack + kRoundingUlps * smp.mag)) {
    out.identically_zero = std::isfinite(smp.big);
    return out;
  }
  const std::array<double, 3>& v = smp.v;
  const double e0 = (v[0] + v[1] + v[2]) / 3;
  const double e1 = (2.0 / 3.0) * (v[0] * trig::kC3[0] + v[1] * trig::kC3[1] + v[2] * trig::kC3[2]);
  const double f1 = (2.0 / 3.0) * (v[0] * trig::kS3[0] + v[1] * trig::kS3[1] + v[2] * trig::kS3[2]);
  const double rho = norm2(e1, f1);
  const double miss = slack + kRoundingUlps * smp.mag;
  solve_cos_sin(e1, f1, -e0, std::max(1e-9, rho > 0 ? miss / rho : 0.0), out, miss);
  return out;
}

/// Roots of E(t) = a0 + a1 cos t + b1 sin t + a2 cos 2t + b2 sin 2t (degree <= 2), from five
/// samples of the callable E(cos t, sin t) -> Sample. With x = tan((t - t_ref) / 2) it is a quartic
/// in x; t_ref is put half a turn from the sample of largest |E|, so that the quartic's leading
/// coefficient is that sample and no root hides at infinity. Each root is polished by a Newton step
/// on the sampled E itself.
template <class F>
AngleRoots trig2_roots(F&& e) {
  using trig::kC;
  using trig::kS;
  AngleRoots out;
  const Samples<5> smp = take_samples<5>([&](std::size_t k) { return e(kC[k], kS[k]); });
  if (smp.vanish()) {
    out.identically_zero = std::isfinite(smp.big);
    return out;
  }
  const std::array<double, 5>& v = smp.v;
  const std::size_t kmax = smp.largest;
  double a0 = 0, a1 = 0, b1 = 0, a2 = 0, b2 = 0;
  for (std::size_t k = 0; k < 5; ++k) {
    const std::size_t k2 = (2 * k) % 5;  // the double angle of sample k is sample 2k mod 5
    a0 += v[k];
    a1 += v[k] * kC[k];
    b1 += v[k] * kS[k];
    a2 += v[k] * kC[k2];
    b2 += v[k] * kS[k2];
  }
  a0 *= 0.2;
  a1 *= 0.4;
  b1 *= 0.4;
  a2 *= 0.4;
  b2 *= 0.4;
  // t = t_ref + phi with t_ref = t_kmax + pi: cos t_ref = -cos t_kmax, sin t_ref = -sin t_kmax.
  const double cr = -kC[kmax], sr = -kS[kmax];
  const double c2r = cr * cr - sr * sr, s2r = 2 * cr * sr;
  const double a1p = a1 * cr + b1 * sr, b1p = b1 * cr - a1 * sr;
  const double a2p = a2 * c2r + b2 * s2r, b2p = b2 * c2r - a2 * s2r;
  // (1 + x^2)^2 E with cos phi = (1 - x^2) / (1 + x^2), sin phi = 2x / (1 + x^2).
  const std::array<double, 5> poly = {a0 + a1p + a2p, 2 * b1p + 4 * b2p, 2 * a0 - 6 * a2p, 2 * b1p - 4 * b2p,
                                      a0 - a1p + a2p};
  RealRoots xs;
  poly_roots(poly, xs);
  for (int i = 0; i < xs.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double x = xs.x[k];
    const double den = 1.0 / (1 + x * x);
    const double cp = (1 - x * x) * den, sp = 2 * x * den;
    double c = cp * cr - sp * sr, s = sp * cr + cp * sr;
    // A Newton step on the exact E; its derivative from the fitted coefficients.
    const double f = e(c, s).value;
    const double df = -a1 * s + b1 * c - 4 * a2 * s * c + 2 * b2 * (c * c - s * s);
    const double step = df != 0 ? -f / df : 0.0;
    if (std::abs(step) < 1e-3 && !xs.near_double[k]) {
      const double cd = 1 - 0.5 * step * step, sd = step - step * step * step / 6;
      const double nc = c * cd - s * sd, ns = s * cd + c * sd;
      const double norm = 1.0 / norm2(nc, ns);
      c = nc * norm;
      s = ns * norm;
    }
    out.push(c, s, xs.near_double[k]);
  }
  // A complex pair nearly real where E vanishes within the samples' rounding: a double (or higher)
  // root that the rounding moved off the real axis (a 6R arm with its wrist centre on axis 1 at a
  // second singularity: joint 3's quartic had a quadruple root, found as two pairs 6e-4 and
  // 1.1e-5 off the axis, no real root, and an empty set called complete).
  for (int i = 0; i < xs.misses; ++i) {
    const double x = xs.miss[static_cast<std::size_t>(i)];
    const double den = 1.0 / (1 + x * x);
    const double cp = (1 - x * x) * den, sp = 2 * x * den;
    const double c = cp * cr - sp * sr, s = sp * cr + cp * sr;
    if (!(std::abs(e(c, s).value) > kRoundingUlps * smp.mag)) out.push(c, s, true);
  }
  // Two roots within kNearDoubleRoots of each other are a near-double root that the rounding split
  // in two, one from each of Ferrari's quadratics, say, neither of which saw it (a UR-type arm's
  // joint 0 with its wrist in line: roots 7.5e-8 apart, unflagged, and joint 5 from noise): both
  // near-double. After the Newton steps, which are the same either way. So too two roots further
  // apart whose midpoint E vanishes within the samples' rounding: the rounding split them by its
  // square root (the same wrist, axis 1 0.001 rad from the others: roots 2.6e-5 apart, E between
  // them 1e-18 of its terms).
  // The midpoint of such a pair, the double root's best estimate, is a root too (while there is
  // room), as poly4_roots'.
  const int found = out.count;
  for (int i = 0; i < found; ++i)
    for (int j = i + 1; j < found; ++j) {
      const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      if (!(out.c[a] * out.c[b] + out.s[a] * out.s[b] > 0)) continue;
      const double sine = std::abs(out.c[a] * out.s[b] - out.s[a] * out.c[b]);
      if (sine < kNearDoubleRoots) {
        out.near_double[a] = out.near_double[b] = true;
      } else if (sine < kSplitRootSine) {
        const double mc = out.c[a] + out.c[b], ms = out.s[a] + out.s[b], inv = 1.0 / norm2(mc, ms);
        if (std::abs(e(mc * inv, ms * inv).value) > kRoundingUlps * smp.mag) continue;
        out.near_double[a] = out.near_double[b] = true;
        out.push(mc * inv, ms * inv, true);
      }
    }
  return out;
}

/// Solutions t of E(t) = 0 for a prismatic joint.
struct LinearRoots {
  int count = 0;
  std::array<double, 4> t{};
  std::array<bool, 4> near_double{};
  /// How far each root may be off from the samples' rounding alone: 16 ulps of their terms, times
  /// the fit's amplification of them (kFitAmplification), over |E'| there (infinite where E'
  /// vanishes).
  std::array<double, 4> error{};
  bool identically_zero = false;
};

/// How much the five-point fit of poly4_roots may amplify its samples' rounding in a root: its
/// estimate with 1 fell short by 1.7 times on a Stanford-type arm (a root 1.5e-10 off against
/// 8.9e-11, and joint 2's SP4 missed by 1e-7 beyond it: no position).
inline constexpr double kFitAmplification = 10;

/// Roots of a polynomial E(t) of degree <= 4, from five samples of the callable E(t) -> Sample at
/// Chebyshev points of [center - half, center + half] (the joint's range: the fit is best
/// conditioned there; roots outside it are found too), each polished by Newton on the sampled E.
template <class F>
LinearRoots poly4_roots(F&& e, double center, double half) {
  // Chebyshev extrema cos(k pi / 4) and the inverse of their Vandermonde matrix.
  static constexpr double r = 0.70710678118654752;
  static constexpr std::array<double, 5> u = {1.0, r, 0.0, -r, -1.0};
  LinearRoots out;
  const Samples<5> smp = take_samples<5>([&](std::size_t k) { return e(center + half * u[k]); });
  if (smp.vanish()) {
    out.identically_zero = std::isfinite(smp.big);
    return out;
  }
  const double mag = smp.mag;
  // Interpolation at u = 1, r, 0, -r, -1 (Newton's divided differences, then the monomial form).
  std::array<double, 5> dd = smp.v;
  for (std::size_t j = 1; j < 5; ++j)
    for (std::size_t i = 4; i >= j; --i) dd[i] = (dd[i] - dd[i - 1]) / (u[i] - u[i - j]);
  std::array<double, 5> poly{};  // monomial coefficients in u, from the Newton form
  for (std::size_t i = 5; i-- > 0;) {
    // poly = poly * (u - u[i]) + dd[i]
    for (std::size_t k = 4; k > 0; --k) poly[k] = poly[k - 1] - u[i] * poly[k];
    poly[0] = -u[i] * poly[0] + dd[i];
  }
  // The samples are exact to rounding of their terms' magnitude; the fitted coefficients no better.
  // Roots further than `reach` half-ranges away are no joint value (lengths stop at 1e4 m).
  RealRoots us;
  const double reach = std::max(1e3, 2e4 / half);
  roots_in(poly, 4, -reach, reach, 1e-12 * mag, us);

  for (int i = 0; i < us.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    double x = center + half * us.x[k];
    double dp;
    poly_value(poly, 4, us.x[k], dp);
    const double f = e(x).value;
    if (dp != 0 && !us.near_double[k]) {
      const double step = -f / dp * half;
      if (std::abs(step) < 1e-3 * half) x += step;
    }
    const auto n = static_cast<std::size_t>(out.count++);
    out.t[n] = x;
    out.near_double[n] = us.near_double[k];
    out.error[n] = kFitAmplification * kRoundingUlps * mag * half / std::abs(dp);
  }
  // Two roots whose midpoint E is within the samples' rounding: a double root that the rounding
  // split by its square root, as trig2_roots' (a Stanford-type arm with the wrist centre on axis 2
  // at t = 0: roots at +-7.4e-6 m, each with an error estimate of 1e-2 m, unflagged, and neither
  // near enough to the axis for joint 2 to count as free). Both are near-double, and the midpoint,
  // the double root's best estimate, is a third (while there is room).
  const int found = out.count;
  for (int i = 0; i + 1 < found; ++i) {
    const auto a = static_cast<std::size_t>(i), b = a + 1;  // roots_in gives them in order
    const double mid = 0.5 * (out.t[a] + out.t[b]);
    if (!(std::abs(out.t[b] - out.t[a]) < kSplitRootSine * half) || std::abs(e(mid).value) > kRoundingUlps * mag)
      continue;
    out.near_double[a] = out.near_double[b] = true;
    if (out.count < 4) {
      const auto n = static_cast<std::size_t>(out.count++);
      out.t[n] = mid;
      out.near_double[n] = true;
      out.error[n] = out.error[a];
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Rotations and subproblems

/// R(h, t) v for a unit axis h, t given as (cos t, sin t): Rodrigues' formula.
inline Eigen::Vector3d rotate(const Eigen::Vector3d& h, double c, double s, const Eigen::Vector3d& v) {
  return c * v + s * h.cross(v) + ((1 - c) * h.dot(v)) * h;
}

inline Eigen::Matrix3d rotation(const Eigen::Vector3d& h, double c, double s) {
  Eigen::Matrix3d k;
  k << 0, -h.z(), h.y(), h.z(), 0, -h.x(), -h.y(), h.x(), 0;
  return Eigen::Matrix3d::Identity() * c + s * k + (1 - c) * h * h.transpose();
}

/// Below this (relative) a vector's component normal to an axis counts as zero: the subproblem's
/// angle is free (a singular configuration).
inline constexpr double kFreeTolerance = 1e-9;

/// Below this sine of the angle between them, two axes whose alignment is a singularity (a wrist's
/// first and last: q5 = 0 on a spherical wrist or a UR arm) count as near it: the solution is solved
/// as usual and flagged singular, as the task Jacobian's test flags LM's solutions whose smallest
/// singular value is below 1e-5 of the largest (1e-6 rad from puma560's wrist singularity, its
/// closed form flagged nothing, and LM's top-ups flagged theirs).
inline constexpr double kNearSingularSine = 1e-5;
/// Below this (relative, as kFreeTolerance) a vector's component normal to an axis is not known
/// to be other than zero where it comes from a near-double root (known to about 1e-8): the
/// subproblem's angle may be free, and solutions may be missing.
inline constexpr double kNearFreeSine = 1e-6;

/// (c, s) = (cc, ss) / |(cc, ss)|; false when both are zero.
inline bool unit_pair(double cc, double ss, double& c, double& s) {
  const double n2 = cc * cc + ss * ss;
  if (!(n2 > 0)) return false;
  const double inv = 1.0 / std::sqrt(n2);
  c = cc * inv;
  s = ss * inv;
  return true;
}

/// SP1: the angle t about the unit axis h with R(h, t) p = q, from the components normal to h
/// (the components along h must agree; the caller's equations see to that). Returns false, and
/// leaves (c, s) alone, when either normal component is zero: any t does.
inline bool sp1(const Eigen::Vector3d& h, const Eigen::Vector3d& p, const Eigen::Vector3d& q, double& c, double& s) {
  const double hp = h.dot(p), hq = h.dot(q);
  const Eigen::Vector3d pp = p - hp * h, qp = q - hq * h;
  const double cc = pp.dot(qp), ss = h.dot(pp.cross(qp));
  // |pp|^2 = |p|^2 - (h.p)^2: compared squared, without square roots.
  constexpr double kTol2 = kFreeTolerance * kFreeTolerance;
  const double p2 = p.squaredNorm(), q2 = q.squaredNorm();
  if (!(pp.squaredNorm() > kTol2 * p2) || !(qp.squaredNorm() > kTol2 * q2)) return false;
  return unit_pair(cc, ss, c, s);
}

/// SP1 in 2-D coordinates of the plane normal to h (basis a, b = h x a) of p and q, given their
/// squared lengths in 3-D (1 for unit vectors): the same answer as sp1 from their components
/// there, without the 3-D products.
inline bool sp1_plane(double pa, double pb, double qa, double qb, double& c, double& s, double p2 = 1.0,
                      double q2 = 1.0) {
  constexpr double kTol2 = kFreeTolerance * kFreeTolerance;
  if (!(pa * pa + pb * pb > kTol2 * p2) || !(qa * qa + qb * qb > kTol2 * q2)) return false;
  return unit_pair(pa * qa + pb * qb, pa * qb - pb * qa, c, s);
}

/// The angle (as cos, sin) of the twist of r about the unit axis h = ea x eb: r = R(h, t) S with
/// S a rotation about an axis normal to h (swing-twist). For r = R(h, t) it is t. Zero when r turns
/// h half a turn (the twist is then undefined): cos = 1, sin = 0.
inline void twist_about(const Eigen::Matrix3d& r, const Eigen::Vector3d& ea, const Eigen::Vector3d& eb, double& c,
                        double& s) {
  const Eigen::Vector3d rea = r * ea, reb = r * eb;
  const double cc = ea.dot(rea) + eb.dot(reb), ss = eb.dot(rea) - ea.dot(reb);
  const double n = norm2(cc, ss);
  if (n > 0) {
    c = cc / n;
    s = ss / n;
  } else {
    c = 1;
    s = 0;
  }
}

/// A rigid motion x -> r x + p.
struct Rigid {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  [[nodiscard]] Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return r * x + p; }
  [[nodiscard]] Rigid operator*(const Rigid& o) const { return {r * o.r, r * o.p + p}; }
  [[nodiscard]] Rigid inverse() const { return {r.transpose(), -(r.transpose() * p)}; }
};

inline Rigid rigid(const Transform& t) { return {t.linear(), t.translation()}; }

/// Rotation by (c, s) about the line through o along h.
inline Rigid revolute_motion(const Eigen::Vector3d& h, const Eigen::Vector3d& o, double c, double s) {
  Rigid m;
  m.r = rotation(h, c, s);
  m.p = o - m.r * o;
  return m;
}

/// Translation by t along h.
inline Rigid prismatic_motion(const Eigen::Vector3d& h, double t) {
  Rigid m;
  m.p = t * h;
  return m;
}

/// An angle from its (cos, sin) pair.
inline double angle_of(double c, double s) { return detail::atan2(s, c); }

/// t in (-3 pi, 3 pi] taken into (-pi, pi] by whole turns.
inline double wrap_half_turns(double t) {
  constexpr double kPi = std::numbers::pi, kTwoPi = 2 * std::numbers::pi;
  if (t > kPi) t -= kTwoPi;
  if (t > kPi) t -= kTwoPi;
  if (t <= -kPi) t += kTwoPi;
  if (t <= -kPi) t += kTwoPi;
  return t;
}

/// x rounded to the nearest integer (ties to even), |x| < 2^51, without a libm call.
inline double round_nearest(double x) {
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  return std::abs(x) < 0x1p51 ? (x + kShift) - kShift : x;
}

inline double floor_fast(double x) {
  const double r = round_nearest(x);
  return r > x ? r - 1 : r;
}

}  // namespace dhik::detail
