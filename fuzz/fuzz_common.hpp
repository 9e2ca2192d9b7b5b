#pragma once
// Shared by the libFuzzer targets: a byte reader with a simple, documented layout (so that seeds can
// be written by fuzz/make_corpus.py), the robot decoder, and the check that aborts on a finding.
//
// Layout of a number (num()): one tag byte, then
//   tag % 8 = 0, 1, 2: int16 little-endian * 1e-3     (+-32.767)
//             3:       int16 * 1e-1                   (+-3276.7)
//             4:       int16 * 1e-6
//             5:       raw IEEE-754 double, 8 bytes little-endian (any bit pattern: NaN, inf, denormals)
//             6:       special[u8 % 12] (0, -0, 1, -1, pi, -pi, 1e300, -1e300, inf, -inf, NaN, 5e-324)
//             7:       int16 * 1                      (+-32767)
// Past the end of the input every byte reads as 0.
//
// Layout of a robot (decode_robot()):
//   u8 n % 34 joints (0 and 33 are rejected by the builder, which is part of what is tested)
//   u8 flags: bit0 modified convention, bit1 mm, bit2 deg, bit3 base follows, bit4 tool follows
//   [base: 6 num: x y z A B C] [tool: 6 num]
//   per joint: u8 jf (bit0 prismatic, bit1 limits follow), num a, alpha, d, theta, [num lower, upper]
// The numbers go to RobotBuilder as they are (SI); units only change how the paper's methods read them.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>

#include "dhik/dhik.hpp"

namespace dhik::fuzz {

/// Aborts with a message: libFuzzer records the input as a crash.
[[noreturn]] inline void finding(const char* what, const char* file, int line) {
  std::fprintf(stderr, "\n*** dhik fuzz finding at %s:%d: %s\n", file, line, what);
  std::fflush(stderr);
  std::abort();
}
#define DHIK_FUZZ_CHECK(...)                                                     \
  do {                                                                           \
    if (!(__VA_ARGS__)) ::dhik::fuzz::finding(#__VA_ARGS__, __FILE__, __LINE__); \
  } while (0)

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() {
    const auto lo = static_cast<std::uint16_t>(u8());
    const auto hi = static_cast<std::uint16_t>(u8());
    return static_cast<std::uint16_t>(lo | (hi << 8));
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
  double i16(double scale) { return static_cast<double>(static_cast<std::int16_t>(u16())) * scale; }

  double num() {
    static constexpr double special[12] = {0.0,
                                           -0.0,
                                           1.0,
                                           -1.0,
                                           std::numbers::pi,
                                           -std::numbers::pi,
                                           1e300,
                                           -1e300,
                                           std::numeric_limits<double>::infinity(),
                                           -std::numeric_limits<double>::infinity(),
                                           std::numeric_limits<double>::quiet_NaN(),
                                           std::numeric_limits<double>::denorm_min()};
    const std::uint8_t tag = u8();
    switch (tag % 8) {
      case 0:
      case 1:
      case 2:
        return i16(1e-3);
      case 3:
        return i16(1e-1);
      case 4:
        return i16(1e-6);
      case 5: {
        const std::uint64_t bits = u64();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
      case 6:
        return special[u8() % 12];
      default:
        return i16(1.0);
    }
  }

  [[nodiscard]] bool empty() const { return pos_ >= size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

inline Transform decode_xyz_abc(Reader& in) {
  const double x = in.num(), y = in.num(), z = in.num();
  const double a = in.num(), b = in.num(), c = in.num();
  return transform_from_xyz_abc({x, y, z}, {a, b, c});
}

/// A robot from the bytes, or nothing when RobotBuilder refuses it (with dhik::Error: anything else
/// thrown escapes and is a finding).
inline std::optional<Robot> decode_robot(Reader& in) {
  const int n = in.u8() % 34;
  const std::uint8_t flags = in.u8();
  RobotBuilder b;
  b.convention((flags & 1) ? DhConvention::modified : DhConvention::standard);
  b.units(Units{(flags & 2) ? LengthUnit::mm : LengthUnit::m, (flags & 4) ? AngleUnit::deg : AngleUnit::rad});
  if (flags & 8) b.base(decode_xyz_abc(in));
  if (flags & 16) b.tool(decode_xyz_abc(in));
  for (int i = 0; i < n; ++i) {
    const std::uint8_t jf = in.u8();
    DhRow dh;
    dh.a = in.num();
    dh.alpha = in.num();
    dh.d = in.num();
    dh.theta = in.num();
    std::optional<JointLimits> limits;
    if ((jf & 2) || (jf & 1)) {  // a prismatic joint always reads limits (it needs them)
      const double lo = in.num();
      const double hi = in.num();
      if (jf & 2) limits = JointLimits{lo, hi};
    }
    Joint j;
    j.type = (jf & 1) ? JointType::prismatic : JointType::revolute;
    j.dh = dh;
    j.limits = limits;
    b.add_joint(j);
  }
  try {
    Robot r = b.build();
    // What the builder promises.
    DHIK_FUZZ_CHECK(r.dof() >= 1 && r.dof() <= kMaxJoints);
    DHIK_FUZZ_CHECK(std::isfinite(r.reach_bound()) && r.reach_bound() >= 0);
    for (const Joint& j : r.joints()) {
      DHIK_FUZZ_CHECK(std::isfinite(j.dh.a) && std::isfinite(j.dh.alpha) && std::isfinite(j.dh.d) &&
                      std::isfinite(j.dh.theta));
      if (j.type == JointType::prismatic) DHIK_FUZZ_CHECK(j.limits.has_value());
      if (j.limits)
        DHIK_FUZZ_CHECK(std::isfinite(j.limits->lower) && std::isfinite(j.limits->upper) &&
                        j.limits->lower <= j.limits->upper);
    }
    return r;
  } catch (const Error&) {
    return std::nullopt;
  }
}

/// n numbers as a joint vector.
inline Eigen::VectorXd decode_q(Reader& in, std::size_t n) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = in.num();
  return q;
}

/// True when every entry of a transform's top 3 x 4 is finite.
inline bool finite(const Transform& t) { return t.matrix().topRows<3>().allFinite(); }

/// |R^T R - I|, the rotation's distance from orthonormality.
inline double orthonormality_error(const Transform& t) {
  return (t.linear().transpose() * t.linear() - Eigen::Matrix3d::Identity()).norm();
}

}  // namespace dhik::fuzz
