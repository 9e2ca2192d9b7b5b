#include <fmt/format.h>

#include <charconv>
#include <sstream>

#include "dhik/error.hpp"
#include "dhik/paper.hpp"
#include "parse_number.hpp"

namespace dhik::paper {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

double number(const std::string& s, const std::string& file, int line, const char* field) {
  double v = 0;
  if (detail::parse_double(s, v) != std::errc()) throw Error(ErrorContext{file, line, {}, field, s}, "not a number");
  return v;
}

Eigen::VectorXd vec(const std::string& s, const std::string& file, int line, const char* field) {
  const auto parts = split(s, ',');
  Eigen::VectorXd v(static_cast<Eigen::Index>(parts.size()));
  for (std::size_t i = 0; i < parts.size(); ++i) v[static_cast<Eigen::Index>(i)] = number(parts[i], file, line, field);
  return v;
}

std::pair<double, double> pair(const std::string& s, const std::string& file, int line, const char* field) {
  const auto parts = split(s, '/');
  if (parts.size() != 2) throw Error(ErrorContext{file, line, {}, field, s}, "expected a/b");
  return {number(parts[0], file, line, field), number(parts[1], file, line, field)};
}

}  // namespace

std::vector<Case> parse_cases(const std::string& text, const std::string& file) {
  std::vector<Case> out;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  bool header = false;
  while (std::getline(in, raw)) {
    ++line;
    if (raw.empty() || raw[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    const auto f = split(raw, '\t');
    if (f.size() != 14)
      throw Error(ErrorContext{file, line, {}, "row", fmt::format("{} fields", f.size())},
                  "expected 14 tab-separated fields");
    Case c;
    c.robot = f[0];
    c.table = f[1];
    for (int i = 0; i < 6; ++i) c.target[i] = number(f[static_cast<std::size_t>(2 + i)], file, line, "target");
    if (f[8] != "home") c.start = vec(f[8], file, line, "start");
    c.paper_q = vec(f[9], file, line, "paper_q");
    const auto it = pair(f[10], file, line, "iters");
    c.paper_iterations_parallel = static_cast<int>(it.first);
    c.paper_iterations_single = static_cast<int>(it.second);
    const auto er = pair(f[11], file, line, "err");
    c.paper_position_error_mm = er.first;
    c.paper_orientation_error_deg = er.second;
    c.paper_time_ms = number(f[12], file, line, "ms");
    if (f[13] != "-") c.singular_q = vec(f[13], file, line, "singular_q");
    out.push_back(std::move(c));
  }
  return out;
}

const std::vector<Headline>& headlines() {
  static const std::vector<Headline> h = {
      {"puma260", 34, 28.50, 169.5, 0.85, 0.46, 22.811},    {"kuka", 22, 38.68, 283.13, 0.87, 0.40, 32.975},
      {"puma560", 36, 32.97, 350.19, 0.85, 0.40, 20.416},   {"scara", 20, 24.45, 221.65, 0.83, 0.33, 8.931},
      {"redundant7", 21, 39.33, 95.14, 0.85, 0.41, 14.749},
  };
  return h;
}

}  // namespace dhik::paper
