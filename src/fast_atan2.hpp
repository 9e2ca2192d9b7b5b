#pragma once
/// atan2 inline, for the closed-form solvers, which take one per joint of every solution: libm's
/// call was a sixth of solve_all's instructions. The argument is reduced to |t| < 7/16 around
/// atan(0), atan(1/2), atan(1), atan(3/2) or atan(inf) and the odd minimax polynomial evaluated as
/// in fdlibm's s_atan.c; the coefficients and the split constants are those published there (Sun
/// Microsystems, 1993), the quadrant handling is e_atan2.c's. Error: within 2 ulp of libm
/// (tests/test_math.cpp). Non-finite arguments, (0, 0) and extreme magnitudes go to libm.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace dhik::detail {

/// atan(y / x) for y, x >= 0 (not both zero, neither huge): fdlibm's reduction to |t| < 7/16 with
/// t's quotient taken from y and x directly (atan(x) reduces x = y / x by (2x - 1) / (2 + x) and
/// the like; the same t is (2y - x) / (2x + y)): one division instead of two. Without branches: the
/// interval is a count of comparisons and indexes tables of each interval's factors, so that t =
/// (A y - B x) / (A x + B y) is fdlibm's quotient to the bit (A, B = 1, 0 / 2, 1 / 1, 1 / 1, 1.5 /
/// 0, 1), and the first interval's atan(0) = 0 turns its formula into the others'. Angles from
/// random configurations fall in random intervals: a chain of branches there mispredicts.
inline double atan_ratio(double y, double x) noexcept {
  static constexpr double kHi[5] = {0.0, 4.63647609000806093515e-01, 7.85398163397448278999e-01,
                                    9.82793723247329054082e-01, 1.57079632679489655800e+00};
  static constexpr double kLo[5] = {0.0, 2.26987774529616870924e-17, 3.06161699786838301793e-17,
                                    1.39033110312309984516e-17, 6.12323399573676603587e-17};
  static constexpr double kA[5] = {1.0, 2.0, 1.0, 1.0, 0.0}, kB[5] = {0.0, 1.0, 1.0, 1.5, 1.0};
  static constexpr double kT[11] = {
      3.33333333333329318027e-01, -1.99999999998764832476e-01, 1.42857142725034663711e-01, -1.11111104054623557880e-01,
      9.09088713343650656196e-02, -7.69187620504482999495e-02, 6.66107313738753120669e-02, -5.83357013379057348645e-02,
      4.97687799461593236017e-02, -3.65315727442169155270e-02, 1.62858201153657823623e-02};
  const int k = static_cast<int>(y >= 0.4375 * x) + static_cast<int>(y >= 0.6875 * x) +
                static_cast<int>(y >= 1.1875 * x) + static_cast<int>(y >= 2.4375 * x);
  const auto i = static_cast<std::size_t>(k);
  const double t = (y * kA[i] - x * kB[i]) / (x * kA[i] + y * kB[i]);
  const double z = t * t, w = z * z;
  const double s1 = z * (kT[0] + w * (kT[2] + w * (kT[4] + w * (kT[6] + w * (kT[8] + w * kT[10])))));
  const double s2 = w * (kT[1] + w * (kT[3] + w * (kT[5] + w * (kT[7] + w * kT[9]))));
  return kHi[i] - ((t * (s1 + s2) - kLo[i]) - t);
}

inline double atan2(double y, double x) noexcept {
  const double ax = std::abs(x), ay = std::abs(y);
  // Non-finite arguments, (0, 0), and magnitudes where the reduction's products could overflow or
  // lose digits to underflow: libm (the solvers' arguments are components of unit vectors).
  if (!(ax < 1e300 && ay < 1e300) || (ax < 1e-290 && ay < 1e-290)) return std::atan2(y, x);
  constexpr double kPi = 3.1415926535897931160e+00, kPiLo = 1.2246467991473531772e-16;
  const double a = atan_ratio(ay, ax);
  const double flipped = kPi - (a - kPiLo);
  // x < 0 selects flipped by a bit mask: the compiler's select of doubles is a branch.
  const std::uint64_t left = std::uint64_t{0} - static_cast<std::uint64_t>(x < 0);
  std::uint64_t ab, fb;
  std::memcpy(&ab, &a, sizeof ab);
  std::memcpy(&fb, &flipped, sizeof fb);
  const std::uint64_t rb = (ab & ~left) | (fb & left);
  double r;
  std::memcpy(&r, &rb, sizeof r);
  return std::copysign(r, y);
}

}  // namespace dhik::detail
