// The inline sincos and atan2 of the kinematics and the closed forms against libm.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "fast_atan2.hpp"
#include "fast_sincos.hpp"
#include "parse_number.hpp"

namespace {

double ulps_of_one(double a, double b) { return std::abs(a - b) / std::numeric_limits<double>::epsilon(); }

void expect_close_to_libm(double x, double& worst) {
  double s = 0, c = 0;
  dhik::detail::sincos(x, s, c);
  const double es = ulps_of_one(s, std::sin(x)), ec = ulps_of_one(c, std::cos(x));
  worst = std::max({worst, es, ec});
  ASSERT_LE(es, 2.0) << "sin(" << x << ")";
  ASSERT_LE(ec, 2.0) << "cos(" << x << ")";
}

}  // namespace

TEST(FastSincos, MatchesLibmOverJointAngles) {
  std::mt19937_64 gen(5);
  double worst = 0;
  for (const double range : {std::numbers::pi / 4, 4.0, 50.0, 1e5}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int i = 0; i < 200000; ++i) expect_close_to_libm(u(gen), worst);
  }
  EXPECT_LT(worst, 2.0);
  ::testing::Test::RecordProperty("worst_ulps", std::to_string(worst));
}

TEST(FastSincos, QuadrantEdgesAndSpecialValues) {
  double worst = 0;
  for (int k = -400; k <= 400; ++k) {
    const double edge = k * std::numbers::pi / 4;
    for (const double x : {std::nextafter(edge, -1e9), edge, std::nextafter(edge, 1e9)}) expect_close_to_libm(x, worst);
  }
  for (const double x : {0.0, -0.0, 1e-300, -1e-300, 5e-324, 1e5, -1e5}) expect_close_to_libm(x, worst);
  double s = 0, c = 0;
  dhik::detail::sincos(-0.0, s, c);  // the sign of a zero sine is not kept (no use to kinematics)
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  // Outside the fast range libm answers, bit for bit.
  for (const double x : {1e5 + 1, -3e7, 1e300}) {
    dhik::detail::sincos(x, s, c);
    EXPECT_EQ(s, std::sin(x));
    EXPECT_EQ(c, std::cos(x));
  }
  dhik::detail::sincos(std::numeric_limits<double>::infinity(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  dhik::detail::sincos(std::numeric_limits<double>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

// The closed forms' inline atan2: within 2 ulp of libm's (relative to the result) over every
// quadrant, the split points of its argument reduction, tiny and huge ratios, signed zeros and
// non-finite arguments.
TEST(FastAtan2, WithinTwoUlpOfLibm) {
  auto ulps = [](double a, double b) {
    if (a == b) return 0.0;
    return std::abs(a - b) / (std::numeric_limits<double>::epsilon() * std::max(std::abs(b), 1e-300));
  };
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-30.0, 30.0);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double y = u(rng) * std::pow(10.0, e(rng)), x = u(rng) * std::pow(10.0, e(rng));
    const double d = ulps(dhik::detail::atan2(y, x), std::atan2(y, x));
    worst = std::max(worst, d);
    ASSERT_LE(d, 2.0) << "atan2(" << y << ", " << x << ")";
  }
  for (const double r : {0.4375, 0.6875, 1.1875, 2.4375, 1.0, 0.5, 1.5})
    for (const double s : {-1.0, 1.0})
      for (const double t : {1.0, -1.0, std::nextafter(1.0, 2.0), std::nextafter(1.0, 0.0)}) {
        const double y = s * r * t, x = s > 0 ? 1.0 : -1.0;
        EXPECT_LE(ulps(dhik::detail::atan2(y, x), std::atan2(y, x)), 2.0) << y << " " << x;
      }
  const double inf = std::numeric_limits<double>::infinity();
  for (const double y : {0.0, -0.0, 1.0, -1.0, inf, -inf})
    for (const double x : {0.0, -0.0, 1.0, -1.0, inf, -inf}) {
      const double a = dhik::detail::atan2(y, x), b = std::atan2(y, x);
      EXPECT_TRUE(a == b && std::signbit(a) == std::signbit(b)) << y << " " << x << ": " << a << " vs " << b;
    }
  EXPECT_TRUE(std::isnan(dhik::detail::atan2(std::nan(""), 1.0)));
  EXPECT_GT(worst, 0.0);  // the polynomial is not libm itself
}

// Every reader's number: a '+' once, underflow to the nearest double (it was "not a number"),
// overflow told apart.
TEST(ParseDouble, SignsUnderflowAndOverflow) {
  using dhik::detail::parse_double;
  double v = -1;
  EXPECT_EQ(parse_double("+5", v), std::errc());
  EXPECT_EQ(v, 5.0);
  EXPECT_EQ(parse_double("-2.5e3", v), std::errc());
  EXPECT_EQ(v, -2500.0);
  for (const char* bad : {"+-533", "++1", "+", "", "1e5x", "0x1p3", " 1", "--1"})
    EXPECT_EQ(parse_double(bad, v), std::errc::invalid_argument) << bad;
  EXPECT_EQ(parse_double("1e-400", v), std::errc());
  EXPECT_EQ(v, 0.0);
  EXPECT_EQ(parse_double("-4e-320", v), std::errc());  // a subnormal
  EXPECT_EQ(v, -4e-320);
  EXPECT_LT(v, 0.0);
  EXPECT_EQ(parse_double("1e400", v), std::errc::result_out_of_range);
  EXPECT_EQ(parse_double("-1e400", v), std::errc::result_out_of_range);
  EXPECT_EQ(parse_double(std::string(400, '9'), v), std::errc::result_out_of_range);
  EXPECT_EQ(parse_double(std::string(400, '9') + "x", v), std::errc::invalid_argument);  // not a number at all
}
