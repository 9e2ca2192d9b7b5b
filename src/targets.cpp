#include "dhik/targets.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "csv.hpp"
#include "dhik/error.hpp"
#include "parse_number.hpp"

namespace dhik::io {
namespace {

using dhik::detail::trim;

using Layout = TargetReader::Layout;

Layout read_header(const std::vector<std::string>& h, const std::string& file, std::int64_t line, std::size_t dof) {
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
  for (std::size_t i = first_seed; i < h.size(); ++i)  // a trailing comma, or ",," in the header
    if (h[i].empty()) fail(fmt::format("column {} has no name", i + 1), "(empty)");
  std::size_t end = h.size();
  if (end > first_seed && (h.back() == "arm_angle" || h.back() == "hold_value")) {
    l.redundancy = h.back() == "arm_angle" ? RowRedundancy::arm_angle : RowRedundancy::hold_value;
    --end;
  }
  const std::size_t extra = end - first_seed;
  // A column that is no seed (a label, an id): named, where the count would be the message.
  for (std::size_t i = first_seed; i < end; ++i)
    if (h[i].size() < 2 || h[i][0] != 'q' || h[i].find_first_not_of("0123456789", 1) != std::string::npos)
      fail(fmt::format("unknown column '{}': after the pose come q1..q{} (a seed, optional), then optionally "
                       "arm_angle or hold_value",
                       h[i], dof),
           h[i]);
  if (extra != 0 && extra != dof)
    fail(fmt::format("a seed needs exactly {} columns q1..q{} (one per joint), then optionally arm_angle or "
                     "hold_value",
                     dof, dof),
         fmt::format("{} seed columns", extra));
  for (std::size_t i = 0; i < extra; ++i)
    if (h[first_seed + i] != fmt::format("q{}", i + 1))
      fail(fmt::format("expected column q{}", i + 1), h[first_seed + i]);
  l.start = extra != 0;
  l.columns = h.size();
  return l;
}

TargetRow read_row(const std::vector<std::string>& cells, const std::vector<std::string>& header, const Layout& layout,
                   const Robot& robot, const std::string& file, std::int64_t line) {
  if (cells.size() != layout.columns)
    throw Error(ErrorContext{file, line, {}, "row", fmt::format("{} values", cells.size())},
                fmt::format("expected {} values, as in the header", layout.columns));
  std::vector<double> v;
  for (std::size_t i = 0; i < cells.size(); ++i) v.push_back(detail::finite_cell(cells[i], header[i], file, line));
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
  if (layout.start) {
    const std::size_t first = layout.quaternion ? 7 : 6;
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot.dof()));
    for (std::size_t i = 0; i < robot.dof(); ++i) q[static_cast<Eigen::Index>(i)] = v[first + i];
    row.request.start = from_robot_units(robot, q);
  }
  if (layout.redundancy != RowRedundancy::none) row.redundancy = v.back();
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

TargetReader::TargetReader(std::istream& in, std::string file, const Robot& robot, bool keep_going)
    : in_(in), file_(std::move(file)), robot_(robot), keep_going_(keep_going) {}

bool TargetReader::read(std::size_t max_rows, std::vector<TargetRow>& rows) {
  rows.clear();
  std::string raw;
  while (rows.size() < max_rows && std::getline(in_, raw)) {
    ++line_;
    const std::string t = trim(raw);
    if (t.empty() || t[0] == '#') continue;
    if (header_.empty()) {
      // A UTF-8 byte order mark (spreadsheets' "CSV UTF-8" writes one) before the header.
      header_ =
          detail::split_csv_line(line_ == 1 && t.rfind("\xEF\xBB\xBF", 0) == 0 ? trim(t.substr(3)) : t, file_, line_);
      layout_ = read_header(header_, file_, line_, robot_.dof());
      header_line_ = line_;
      continue;
    }
    ++rows_read_;
    try {
      rows.push_back(read_row(detail::split_csv_line(t, file_, line_), header_, layout_, robot_, file_, line_));
    } catch (const Error& e) {
      if (!keep_going_) throw;
      TargetRow bad;
      bad.line = line_;
      bad.error = e.what();
      rows.push_back(std::move(bad));
    }
  }
  if (in_.bad()) throw Error(ErrorContext{file_, line_, {}, {}, {}}, "reading the target file failed");
  if (header_.empty() && rows.empty())
    throw Error(ErrorContext{file_, {}, {}, "header", "(none)"}, "the target file is empty: it needs a header row");
  return !rows.empty();
}

std::vector<TargetRow> parse_targets_csv(const std::string& text, const std::string& file, const Robot& robot,
                                         bool keep_going) {
  std::istringstream in(text);
  TargetReader reader(in, file, robot, keep_going);
  std::vector<TargetRow> all, chunk;
  while (reader.read(4096, chunk)) std::move(chunk.begin(), chunk.end(), std::back_inserter(all));
  return all;
}

std::vector<TargetRow> load_targets_csv(const std::string& path, const Robot& robot, bool keep_going) {
  std::ifstream in = dhik::detail::open_input(path, "target file");
  TargetReader reader(in, path, robot, keep_going);
  std::vector<TargetRow> all, chunk;
  while (reader.read(4096, chunk)) std::move(chunk.begin(), chunk.end(), std::back_inserter(all));
  return all;
}

const char* to_string(ResultFormat format) noexcept {
  switch (format) {
    case ResultFormat::csv:
      return "csv";
    case ResultFormat::json:
      return "json";
    case ResultFormat::jsonl:
      return "jsonl";
  }
  return "unknown";
}

namespace {

/// A JSON number; NaN and infinities, which JSON cannot hold, as null.
void json_number(std::string& out, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(out), "{}", v);
  else
    out += "null";
}

void json_string(std::string& out, const std::string& s) {
  out += nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void append_q_json(std::string& out, const Robot& robot, const JointVector& q) {
  out += '[';
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (i) out += ", ";
    json_number(out, q[i] / robot.units().joint_to_si(robot.joints()[static_cast<std::size_t>(i)].type));
  }
  out += ']';
}

/// q in the robot's units as CSV cells, each after a comma.
void append_q_csv(std::string& out, const Robot& robot, const JointVector& q) {
  for (Eigen::Index i = 0; i < q.size(); ++i)
    fmt::format_to(std::back_inserter(out), ",{:.12g}",
                   q[i] / robot.units().joint_to_si(robot.joints()[static_cast<std::size_t>(i)].type));
}

}  // namespace

ResultWriter::ResultWriter(const Robot& robot, ResultFormat format, ResultRows rows)
    : robot_(robot), format_(format), rows_(rows) {
  if (format_ == ResultFormat::csv) {
    out_ = rows_ == ResultRows::per_target
               ? "line,status,iterations,position_error,orientation_error,time_us"
               : "line,solution,count,time_us,status,complete,within_limits,position_error,orientation_error,distance,"
                 "shoulder,elbow,wrist";
    for (std::size_t i = 0; i < robot.dof(); ++i) fmt::format_to(std::back_inserter(out_), ",q{}", i + 1);
    out_ += "\n";
  } else if (format_ == ResultFormat::json) {
    out_ = "{\n  \"robot\": ";
    json_string(out_, robot.name());
    fmt::format_to(std::back_inserter(out_),
                   ",\n  \"units\": {{\"length\": \"{}\", \"angle\": \"{}\"}},\n  \"results\": [",
                   to_string(robot.units().length), to_string(robot.units().angle));
  }
}

void ResultWriter::append(const TargetRow& row, const IkResult& res) {
  if (rows_ != ResultRows::per_target)
    throw Error(ErrorContext{{}, {}, {}, "ResultWriter", "per_solution"},
                "append(row, IkResult) needs per_target rows");
  const Units& u = robot_.units();
  auto it = std::back_inserter(out_);
  if (format_ == ResultFormat::csv) {
    if (!row.error.empty()) {
      fmt::format_to(it, "{},invalid_input,,,,", row.line);
      for (std::size_t i = 0; i < robot_.dof(); ++i) out_ += ',';
      out_ += '\n';
      return;
    }
    if (res.status == IkStatus::invalid_input) {  // refused: no errors were measured
      fmt::format_to(it, "{},invalid_input,{},,,{:.3f}", row.line, res.iterations, res.time_us);
    } else {
      fmt::format_to(it, "{},{},{},{:.9g},{:.9g},{:.3f}", row.line, to_string(res.status), res.iterations,
                     res.position_error / u.length_to_si(), res.orientation_error / u.angle_to_si(), res.time_us);
    }
    append_q_csv(out_, robot_, res.q);
    out_ += '\n';
    return;
  }
  if (json_row_begin(row)) {
    fmt::format_to(it, "\"status\": \"{}\", \"iterations\": {}, \"position_error\": ", to_string(res.status),
                   res.iterations);
    const bool refused = res.status == IkStatus::invalid_input;  // no errors were measured: null
    if (refused)
      out_ += "null";
    else
      json_number(out_, res.position_error / u.length_to_si());
    out_ += ", \"orientation_error\": ";
    if (refused)
      out_ += "null";
    else
      json_number(out_, res.orientation_error / u.angle_to_si());
    out_ += ", \"time_us\": ";
    json_number(out_, res.time_us);
    fmt::format_to(it, ", \"within_limits\": {}, \"q\": ", res.within_limits);
    append_q_json(out_, robot_, res.q);
    if (res.status == IkStatus::invalid_input) {
      fmt::format_to(it, ", \"input_error\": \"{}\", \"error\": ", to_string(res.input_error));
      json_string(out_, std::string(res.message()));
    }
  }
  json_row_end();
}

namespace {

void append_branch_json(std::string& out, const char* key, int sign, const char* (*name)(int) noexcept) {
  fmt::format_to(std::back_inserter(out), "\"{}\": ", key);
  if (sign == 0)
    out += "null";
  else
    fmt::format_to(std::back_inserter(out), "\"{}\"", name(sign));
}

}  // namespace

void append_solutions_json(std::string& out, const Robot& robot, const IkSolutions& sols) {
  const Units& u = robot.units();
  auto it = std::back_inserter(out);
  fmt::format_to(it,
                 "\"status\": \"{}\", \"method\": \"{}\", \"kinematic_class\": \"{}\", \"complete\": {}, "
                 "\"truncated\": {}, \"count\": {}, \"distinct\": {}, \"time_us\": ",
                 to_string(sols.status), to_string(sols.method), to_string(sols.kinematic_class), sols.complete,
                 sols.truncated, sols.size(), sols.distinct);
  json_number(out, sols.time_us);
  if (sols.status == IkStatus::invalid_input) {
    fmt::format_to(it, ", \"input_error\": \"{}\", \"error\": ", to_string(sols.input_error));
    json_string(out, std::string(sols.message()));
  }
  out += ", \"solutions\": [";
  bool first = true;
  for (const IkSolution& s : sols) {
    out += first ? "{\"q\": " : ", {\"q\": ";
    first = false;
    append_q_json(out, robot, s.q);
    fmt::format_to(it, ", \"within_limits\": {}, \"position_error\": ", s.within_limits);
    json_number(out, s.position_error / u.length_to_si());
    out += ", \"orientation_error\": ";
    json_number(out, s.orientation_error / u.angle_to_si());
    out += ", \"distance\": ";
    json_number(out, s.distance);
    fmt::format_to(it, ", \"singular\": {}, \"free_joints\": [", s.singular);
    bool first_free = true;
    for (std::size_t j = 0; j < robot.dof() && j < 32; ++j)
      if (s.free_joints & (1u << j)) {
        fmt::format_to(it, "{}{}", first_free ? "" : ", ", j + 1);
        first_free = false;
      }
    out += "], \"branch\": {";
    append_branch_json(out, "shoulder", s.branch.shoulder, shoulder_name);
    out += ", ";
    append_branch_json(out, "elbow", s.branch.elbow, elbow_name);
    out += ", ";
    append_branch_json(out, "wrist", s.branch.wrist, wrist_name);
    fmt::format_to(it, "}}, \"family\": {}}}", s.family);
  }
  out += ']';
}

void ResultWriter::append(const TargetRow& row, const IkSolutions& sols) {
  if (rows_ != ResultRows::per_solution)
    throw Error(ErrorContext{{}, {}, {}, "ResultWriter", "per_target"},
                "append(row, IkSolutions) needs per_solution rows");
  const Units& u = robot_.units();
  auto it = std::back_inserter(out_);
  if (format_ == ResultFormat::csv) {
    // 13 + n columns: line, solution, count, time_us, status, complete, then 7 + n left empty
    if (!row.error.empty() || sols.empty()) {
      fmt::format_to(it, "{},0,0,", row.line);
      if (row.error.empty()) fmt::format_to(it, "{:.3f}", sols.time_us);
      fmt::format_to(it, ",{},", row.error.empty() ? to_string(sols.status) : "invalid_input");
      if (row.error.empty()) out_ += sols.complete ? "true" : "false";
      for (std::size_t i = 0; i < 7 + robot_.dof(); ++i) out_ += ',';
      out_ += '\n';
      return;
    }
    for (std::size_t k = 0; k < sols.size(); ++k) {
      const IkSolution& s = sols[k];
      fmt::format_to(it, "{},{},{},{:.3f},{},{},{},{:.9g},{:.9g},{:.9g},{},{},{}", row.line, k + 1, sols.size(),
                     sols.time_us, to_string(sols.status), sols.complete, s.within_limits,
                     s.position_error / u.length_to_si(), s.orientation_error / u.angle_to_si(), s.distance,
                     shoulder_name(s.branch.shoulder), elbow_name(s.branch.elbow), wrist_name(s.branch.wrist));
      append_q_csv(out_, robot_, s.q);
      out_ += '\n';
    }
    return;
  }
  if (json_row_begin(row)) append_solutions_json(out_, robot_, sols);
  json_row_end();
}

bool ResultWriter::json_row_begin(const TargetRow& row) {
  if (format_ == ResultFormat::json) out_ += first_ ? "\n    " : ",\n    ";
  first_ = false;
  fmt::format_to(std::back_inserter(out_), "{{\"line\": {}, ", row.line);
  if (row.error.empty()) return true;
  out_ += "\"status\": \"invalid_input\", \"error\": ";
  json_string(out_, row.error);
  return false;
}

void ResultWriter::json_row_end() {
  out_ += '}';
  if (format_ == ResultFormat::jsonl) out_ += '\n';
}

void ResultWriter::finish() {
  if (format_ == ResultFormat::json) out_ += first_ ? "]\n}\n" : "\n  ]\n}\n";
}

std::string ResultWriter::take() {
  std::string s;
  s.swap(out_);
  return s;
}

namespace {
std::string write_all(const Robot& robot, ResultFormat format, const std::vector<TargetRow>& rows,
                      const std::vector<IkResult>& results) {
  ResultWriter w(robot, format);
  for (std::size_t r = 0; r < rows.size(); ++r) w.append(rows[r], results[r]);
  w.finish();
  return w.take();
}
}  // namespace

std::string results_csv(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results) {
  return write_all(robot, ResultFormat::csv, rows, results);
}

std::string results_json(const Robot& robot, const std::vector<TargetRow>& rows, const std::vector<IkResult>& results) {
  return write_all(robot, ResultFormat::json, rows, results);
}

}  // namespace dhik::io
