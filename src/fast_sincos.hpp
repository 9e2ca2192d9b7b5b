#pragma once
/// sin and cos of one angle together, inline, for the kinematics' inner loop.
///
/// The chain's sincos was a fifth of an IK iteration's instructions through libm's call (which
/// also handles arguments up to 1e308). Joint angles are small, so this reduces by pi/2 in two
/// parts (Cody-Waite) and evaluates the classic minimax polynomials on [-pi/4, pi/4]; the
/// coefficients are those published with fdlibm's k_sin.c and k_cos.c (Sun Microsystems, 1993).
/// Error: within 2 ulp of 1 against libm for |x| <= 1e5 (tests/test_math.cpp); anything larger,
/// inf and NaN go to libm.

#include <cmath>
#include <cstdint>
#include <cstring>

namespace dhik::detail {

inline void sincos(double x, double& s, double& c) noexcept {
  constexpr double kLimit = 1e5;  // |k| < 2^17: k * kPio2Hi is exact (33 + 17 bits)
  if (!(std::abs(x) <= kLimit)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // the first 33 bits of pi/2
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // pi/2 - kPio2Hi
  constexpr double kShift = 6755399441055744.0;           // 1.5 * 2^52: rounds to an integer
  const double shifted = x * kTwoOverPi + kShift;
  const double k = shifted - kShift;
  std::uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  const auto quadrant = static_cast<unsigned>(bits & 3u);
  const double r = (x - k * kPio2Hi) - k * kPio2Lo;
  const double z = r * r;
  const double sin_r = r + r * z *
                               (-1.66666666666666324348e-01 +
                                z * (8.33333333332248946124e-03 +
                                     z * (-1.98412698298579493134e-04 +
                                          z * (2.75573137070700676789e-06 +
                                               z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const double cos_tail = z * z *
                          (4.16666666666666019037e-02 +
                           z * (-1.38888888888741095749e-03 +
                                z * (2.48015872894767294178e-05 +
                                     z * (-2.75573143513906633035e-07 +
                                          z * (2.08757232129817482790e-09 - z * 1.13596475577881948265e-11)))));
  // 1 - z/2 + tail, with 1 - z/2 split so that its rounding error is not lost (fdlibm's trick).
  const double h = 0.5 * z;
  const double w = 1.0 - h;
  const double cos_r = w + (((1.0 - w) - h) + cos_tail);
  // Quadrant q: (sin, cos) = (sin r, cos r), (cos r, -sin r), (-sin r, -cos r), (-cos r, sin r).
  // Selected with bit masks: the quadrant changes from joint to joint, so branches would mispredict.
  const std::uint64_t swap = std::uint64_t{0} - (quadrant & 1u);
  std::uint64_t sb, cb;
  std::memcpy(&sb, &sin_r, sizeof sb);
  std::memcpy(&cb, &cos_r, sizeof cb);
  std::uint64_t out_s = (sb & ~swap) | (cb & swap);
  std::uint64_t out_c = (cb & ~swap) | (sb & swap);
  out_s ^= static_cast<std::uint64_t>(quadrant & 2u) << 62;  // bit 1 of the quadrant -> the sign bit
  out_c ^= static_cast<std::uint64_t>((quadrant + 1u) & 2u) << 62;
  std::memcpy(&s, &out_s, sizeof s);
  std::memcpy(&c, &out_c, sizeof c);
}

}  // namespace dhik::detail
