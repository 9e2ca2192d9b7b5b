#include "dhik/targets.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dhik/error.hpp"
#include "parse_number.hpp"

namespace dhik::io {
namespace {

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(
        trim(std::string_view(line).substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

/// The meaning of each column, found from the header.
struct Layout {
  bool quaternion = false;
  bool seed = false;
  std::size_t columns = 0;
};

Layout read_header(const std::vector<std::string>& h, const std::string& file, int line, std::size_t dof) {
  auto fail = [&](const std::string& what, const std::string& value) {
    throw Error(ErrorContext{file, line, {}, "header", value}, what);
  };
  const std::vector<std::string> abc = {"x", "y", "z", "A", "B", "C"};
  const std::vector<std::string> quat = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  Layout l;
  auto matches = [&](const std::vector<std::string>& want) {
    if (h.size() < want.size()) return false;
    for (std::size_t i = 0; i < want.size(); ++i)
      if (h[i] != want[i]) return false;
    return true;
  };
  std::size_t first_seed = 0;
  if (matches(abc))
    first_seed = 6;
  else if (matches(quat)) {
    l.quaternion = true;
    first_seed = 7;
  } else {
    std::string got;
    for (const auto& s : h) got += (got.empty() ? "" : ",") + s;
    fail("the header must start with x,y,z,A,B,C or x,y,z,qw,qx,qy,qz", got);
  }
  const std::size_t extra = h.size() - first_seed;
  if (extra != 0 && extra != dof)
    fail(fmt::format("a seed needs exactly {} columns q1..q{} (one per joint)", dof, dof),
         fmt::format("{} seed columns", extra));
  for (std::size_t i = 0; i < extra; ++i)
    if (h[first_seed + i] != fmt::format("q{}", i + 1))
      fail(fmt::format("expected column q{}", i + 1), h[first_seed + i]);
  l.seed = extra != 0;
  l.columns = h.size();
  return l;
}

double cell(const std::string& s, const std::string& column, const std::string& file, int line) {
  double v = 0;
  if (detail::parse_double(s, v) != std::errc())
    throw Error(ErrorContext{file, line, {}, column, s.empty() ? "(empty)" : s}, "not a number");
  if (!std::isfinite(v)) throw Error(ErrorContext{file, line, {}, column, s}, "must be finite");
  return v;
}

TargetRow read_row(const std::vector<std::string>& cells, const std::vector<std::string>& header, const Layout& layout,
                   const Robot& robot, const std::string& file, int line) {
  if (cells.size() != layout.columns)
    throw Error(ErrorContext{file, line, {}, "row", fmt::format("{} values", cells.size())},
                fmt::format("expected {} values, as in the header", layout.columns));
  std::vector<double> v;
  for (std::size_t i = 0; i < cells.size(); ++i) v.push_back(cell(cells[i], header[i], file, line));
  const Units& u = robot.units();
  TargetRow row;
  row.line = line;
  Transform& t = row.request.target;
  t = Transform::Identity();
  t.translation() = Eigen::Vector3d(v[0], v[1], v[2]) * u.length_to_si();
  if (layout.quaternion) {
    const Eigen::Vector4d q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw Error(ErrorContext{file, line, {}, "qw,qx,qy,qz", fmt::format("norm {:.6g}", q.norm())},
                  "the quaternion is not a unit quaternion (norm must be within 1e-3 of 1)");
    t.linear() = rotation_from_quaternion(q[0], q[1], q[2], q[3]);
  } else {
    t.linear() = rotation_from_abc(Eigen::Vector3d(v[3], v[4], v[5]) * u.angle_to_si());
  }
  if (layout.seed) {
    const std::size_t first = layout.quaternion ? 7 : 6;
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot.dof()));
    for (std::size_t i = 0; i < robot.dof(); ++i) q[static_cast<Eigen::Index>(i)] = v[first + i];
    row.request.start = from_robot_units(robot, q);
  }
  return row;
}

}  // namespace

Eigen::VectorXd to_robot_units(const Robot& robot, const Eigen::VectorXd& q_si) {
  Eigen::VectorXd q = q_si;
  for (Eigen::Index i = 0; i < q.size() && static_cast<std::size_t>(i) < robot.dof(); ++i)
    q[i] /= robot.units().joint_to_si(robot.joints()[static_cast<std::size_t>(i)].type);
  return q;
}

Eigen::VectorXd from_robot_units(const Robot& robot, const Eigen::VectorXd& q_units) {
  Eigen::VectorXd q = q_units;
  for (Eigen::Index i = 0; i < q.size() && static_cast<std::size_t>(i) < robot.dof(); ++i)
    q[i] *= robot.units().joint_to_si(robot.joints()[static_cast<std::size_t>(i)].type);
  return q;
}

std::vector<TargetRow> parse_targets_csv(const std::string& text, const std::string& file, const Robot& robot,
                                         bool keep_going) {
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  std::vector<std::string> header;
  Layout layout;
  std::vector<TargetRow> rows;
  while (std::getline(in, raw)) {
    ++line;
    const std::string t = trim(raw);
    if (t.empty() || t[0] == '#') continue;
    if (header.empty()) {
      header = split(t);
      layout = read_header(header, file, line, robot.dof());
      continue;
    }
    try {
      rows.push_back(read_row(split(t), header, layout, robot, file, line));
    } catch (const Error& e) {
      if (!keep_going) throw;
      TargetRow bad;
      bad.line = line;
      bad.error = e.what();
      rows.push_back(std::move(bad));
    }
  }
  if (header.empty())
    throw Error(ErrorContext{file, {}, {}, "header", "(none)"}, "the target file is empty: it needs a header row");
  return rows;
}

std::vector<TargetRow> load_targets_csv(const std::string& path, const Robot& robot, bool keep_going) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorContext{path, {}, {}, {}, {}}, "cannot open the target file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_targets_csv(ss.str(), path, robot, keep_going);
}

std::string results_csv(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results) {
  const Units& u = robot.units();
  std::string out = "line,status,iterations,position_error,orientation_error,time_us";
  for (std::size_t i = 0; i < robot.dof(); ++i) out += fmt::format(",q{}", i + 1);
  out += "\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (!rows[r].error.empty()) {
      out += fmt::format("{},invalid_input,,,,", rows[r].line);
      for (std::size_t i = 0; i < robot.dof(); ++i) out += ",";
      out += "\n";
      continue;
    }
    const IkResult& res = results[r];
    out += fmt::format("{},{},{},{:.9g},{:.9g},{:.3f}", rows[r].line, to_string(res.status), res.iterations,
                       res.position_error / u.length_to_si(), res.orientation_error / u.angle_to_si(), res.time_us);
    const Eigen::VectorXd q = to_robot_units(robot, res.q);
    for (Eigen::Index i = 0; i < q.size(); ++i) out += fmt::format(",{:.12g}", q[i]);
    out += "\n";
  }
  return out;
}

std::string results_json(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results) {
  const Units& u = robot.units();
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    nlohmann::ordered_json j;
    j["line"] = rows[r].line;
    if (!rows[r].error.empty()) {
      j["status"] = "invalid_input";
      j["error"] = rows[r].error;
      arr.push_back(j);
      continue;
    }
    const IkResult& res = results[r];
    j["status"] = to_string(res.status);
    j["iterations"] = res.iterations;
    j["position_error"] = res.position_error / u.length_to_si();
    j["orientation_error"] = res.orientation_error / u.angle_to_si();
    j["time_us"] = res.time_us;
    j["within_limits"] = res.within_limits;
    const Eigen::VectorXd q = to_robot_units(robot, res.q);
    j["q"] = std::vector<double>(q.data(), q.data() + q.size());
    arr.push_back(j);
  }
  nlohmann::ordered_json doc;
  doc["robot"] = robot.name();
  doc["units"] = {{"length", to_string(u.length)}, {"angle", to_string(u.angle)}};
  doc["results"] = arr;
  return doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace dhik::io
