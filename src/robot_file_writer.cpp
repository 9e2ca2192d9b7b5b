// The robot file writer: the schema robot_file.cpp reads, in the robot's units, so that a written
// robot reads back to the same one (the numbers chosen so that the reader's unit conversion gives
// back the very doubles where it can).

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <sstream>

#include "dhik/io.hpp"

namespace dhik::io {
namespace {

/// A double-quoted YAML scalar.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\')
      out += std::string("\\") + c;
    else if (u < 0x20 || u == 0x7f)
      out += fmt::format("\\x{:02x}", u);
    else
      out += c;
  }
  return out + "\"";
}

std::string number(double v, double to_si) { return fmt::format("{}", as_written(v, to_si)); }

std::string transform(const Transform& t, const Units& u) {
  const Eigen::Vector3d p = t.translation(), abc = angles_as_written(t.linear(), u);
  const double l = u.length_to_si();
  return fmt::format("{{xyz: [{}, {}, {}], abc: [{}, {}, {}]}}", number(p[0], l), number(p[1], l), number(p[2], l),
                     abc[0], abc[1], abc[2]);
}

}  // namespace

double as_written(double si, double to_si) {
  const double plain = si / to_si;
  if (!std::isfinite(plain) || plain == 0.0) return plain == 0.0 ? 0.0 : plain;  // no -0
  // Of the doubles within 4 ulps of the quotient whose product with to_si is si, the one printed
  // shortest (fmt prints a double's shortest round-trip form), the quotient's nearest first.
  double best = plain;
  std::size_t best_length = plain * to_si == si ? fmt::formatted_size("{}", plain) : SIZE_MAX;
  double up = plain, down = plain;
  for (int i = 0; i < 4; ++i) {
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
    for (const double c : {up, down}) {
      if (c * to_si != si) continue;
      const std::size_t length = fmt::formatted_size("{}", c);
      if (length < best_length) {
        best = c;
        best_length = length;
      }
    }
  }
  return best;
}

double nearly_as_written(double v, double tolerance) {
  if (!std::isfinite(v)) return v;
  if (!(std::abs(v) > tolerance)) return 0.0;  // 0 itself, and no -0
  // The fewest significant digits that land within the tolerance (17 always do: v itself).
  for (int digits = 1; digits < 17; ++digits) {
    const double c = std::strtod(fmt::format("{:.{}g}", v, digits).c_str(), nullptr);
    if (std::abs(c - v) <= tolerance) return c;
  }
  return v;
}

Eigen::Vector3d angles_as_written(const Eigen::Matrix3d& rotation, const Units& units) {
  // The angles come from the matrix, a little off those a file gave (a base at abc [15, 30, 45]
  // deg read back 44.99999999999999, 1 ulp below 45, whose product with the unit is not the
  // matrix's angle, so as_written kept it; [0, 0, 360] read back -1.4e-14, and [-152.7, -176.14,
  // -162.869] its equivalent [27.3, -3.86000000000002, 17.131]). Each is said as the shortest
  // decimal within 1e-15 rad, about what the matrix's rounding already moves them, and stable away
  // from B = +-90 deg (read back and said again, it says the same; near it, B itself is known to
  // only about 1e-8 from the matrix).
  const double tolerance = 1e-15 / units.angle_to_si();
  Eigen::Vector3d abc = abc_from_rotation(rotation) / units.angle_to_si();
  for (int i = 0; i < 3; ++i) abc[i] = nearly_as_written(abc[i], tolerance);
  return abc;
}

std::string robot_yaml(const Robot& robot, const std::string& comment) {
  const Units& u = robot.units();
  const double l = u.length_to_si(), a = u.angle_to_si();
  std::string out;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out += line.empty() ? "#\n" : "# " + line + "\n";
  out += fmt::format("name: {}\n", quoted(robot.name()));
  if (!robot.source().empty()) out += fmt::format("source: {}\n", quoted(robot.source()));
  out += fmt::format("convention: {}\n", to_string(robot.convention()));
  out += fmt::format("units: {{length: {}, angle: {}}}\n", to_string(u.length), to_string(u.angle));
  if (!robot.base_is_identity()) out += fmt::format("base: {}\n", transform(robot.base(), u));
  if (!robot.tool_is_identity()) out += fmt::format("tool: {}\n", transform(robot.tool(), u));
  out += "joints:\n";
  for (const Joint& j : robot.joints()) {
    out +=
        fmt::format("  - {{name: {}, type: {}, a: {}, alpha: {}, d: {}, theta: {}", quoted(j.name), to_string(j.type),
                    number(j.dh.a, l), number(j.dh.alpha, a), number(j.dh.d, l), number(j.dh.theta, a));
    const double unit = u.joint_to_si(j.type);
    if (j.limits)
      out += fmt::format(", limits: [{}, {}]}}\n", number(j.limits->lower, unit), number(j.limits->upper, unit));
    else
      out += ", continuous: true}\n";
  }
  return out;
}

}  // namespace dhik::io
