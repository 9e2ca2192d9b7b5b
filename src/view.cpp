#include "dhik/view.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "csv.hpp"
#include "dhik/error.hpp"

namespace dhik::view {
namespace {

/// The joint number of a column named q<k> (k >= 0, saturated at 10^6: a joint no robot has), or
/// -1 for any other name. (Names longer than q99999 were taken for other columns, and ignored.)
int q_column_number(const std::string& name) {
  if (name.size() < 2 || name[0] != 'q') return -1;
  int k = 0;
  for (std::size_t i = 1; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
    k = std::min(10 * k + (name[i] - '0'), 1000000);
  }
  return k;
}

/// The index of a column by name, or -1.
int find_column(const std::vector<std::string>& header, std::initializer_list<const char*> names) {
  for (const char* name : names)
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
  return -1;
}

nlohmann::ordered_json matrix_json(const Transform& t) {
  nlohmann::ordered_json m = nlohmann::ordered_json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.push_back(t.matrix()(r, c));
  return m;
}

nlohmann::ordered_json q_json(const Robot& robot, const Configuration& c, const char* what) {
  if (static_cast<std::size_t>(c.q.size()) != robot.dof())
    throw Error(ErrorContext{{}, {}, {}, what, c.label},
                fmt::format("has {} joint values, {} has {} joints", c.q.size(), robot.name(), robot.dof()));
  if (!c.q.allFinite()) throw Error(ErrorContext{{}, {}, {}, what, c.label}, "has a joint value that is not finite");
  return std::vector<double>(c.q.data(), c.q.data() + c.q.size());
}

}  // namespace

ConfigurationTable parse_configurations_csv(const std::string& text, const std::string& file, const Robot& robot) {
  const std::size_t n = robot.dof();
  ConfigurationTable table;
  std::vector<std::string> header;
  std::vector<std::size_t> q_index(n);  // column of q1..qn
  int label_column = -1, status_column = -1, time_column = -1;
  int rows_read = 0;
  detail::for_each_csv_line(text, [&](int line, const std::string& content) {
    std::vector<std::string> cells = detail::split_csv_line(content, file, line);
    if (header.empty()) {
      header = std::move(cells);
      std::vector<int> seen(n, 0);
      for (std::size_t i = 0; i < header.size(); ++i) {
        const int k = q_column_number(header[i]);
        if (k < 0) continue;
        if (k == 0 || static_cast<std::size_t>(k) > n)
          throw Error(ErrorContext{file, line, {}, "header", header[i]},
                      fmt::format("{} has {} joints: the columns are q1 to q{}", robot.name(), n, n));
        if (seen[static_cast<std::size_t>(k - 1)]++)
          throw Error(ErrorContext{file, line, {}, "header", header[i]}, "this column is given twice");
        q_index[static_cast<std::size_t>(k - 1)] = i;
      }
      for (std::size_t j = 0; j < n; ++j)
        if (!seen[j])
          throw Error(ErrorContext{file, line, {}, "header", content},
                      fmt::format("no column q{}: the header needs q1 to q{}, one per joint of {}, in its units", j + 1,
                                  n, robot.name()));
      label_column = find_column(header, {"label"});
      status_column = find_column(header, {"status"});
      time_column = find_column(header, {"time", "t", "index"});
      table.time_label = time_column >= 0 ? header[static_cast<std::size_t>(time_column)] : "row";
      return;
    }
    if (cells.size() != header.size())
      throw Error(ErrorContext{file, line, {}, "row", fmt::format("{} values", cells.size())},
                  fmt::format("expected {} values, as in the header", header.size()));
    ++rows_read;
    bool all_empty = true;
    for (std::size_t j = 0; j < n; ++j) all_empty = all_empty && cells[q_index[j]].empty();
    if (all_empty) {
      table.skipped_lines.push_back(line);
      return;
    }
    Configuration c;
    c.line = line;
    c.q.resize(static_cast<Eigen::Index>(n));
    for (std::size_t j = 0; j < n; ++j) {
      const std::string& column = header[q_index[j]];
      c.q[static_cast<Eigen::Index>(j)] = detail::finite_cell(cells[q_index[j]], column, file, line) *
                                          robot.units().joint_to_si(robot.joints()[j].type);
    }
    // An empty time cell is no time (NaN): configurations need none; a path refuses it.
    const std::string* time_cell = time_column >= 0 ? &cells[static_cast<std::size_t>(time_column)] : nullptr;
    c.time = !time_cell ? rows_read
             : time_cell->empty()
                 ? std::numeric_limits<double>::quiet_NaN()
                 : detail::finite_cell(*time_cell, header[static_cast<std::size_t>(time_column)], file, line);
    if (label_column >= 0)
      c.label = cells[static_cast<std::size_t>(label_column)];
    else if (status_column >= 0)
      c.label = fmt::format("row {} ({})", rows_read, cells[static_cast<std::size_t>(status_column)]);
    else
      c.label = fmt::format("row {}", rows_read);
    table.rows.push_back(std::move(c));
  });
  if (header.empty())
    throw Error(ErrorContext{file, {}, {}, "header", "(none)"}, "the file is empty: it needs a header row with q1..qn");
  if (table.rows.empty())
    throw Error(ErrorContext{file, {}, {}, "rows", "(none)"}, "the file has no configuration rows");
  return table;
}

ConfigurationTable load_configurations_csv(const std::string& path, const Robot& robot) {
  return parse_configurations_csv(detail::read_text_file(path, "path file (configurations, q1..qn)"), path, robot);
}

ConfigurationTable parse_path_csv(const std::string& text, const std::string& file, const Robot& robot) {
  ConfigurationTable table = parse_configurations_csv(text, file, robot);
  for (std::size_t k = 0; k < table.rows.size(); ++k) {
    const Configuration& c = table.rows[k];
    if (std::isnan(c.time))
      throw Error(ErrorContext{file, c.line, {}, table.time_label, "(empty)"},
                  "a path's rows each need their time (configurations need none)");
    if (k == 0) continue;
    const Configuration& before = table.rows[k - 1];
    if (c.time < before.time)
      throw Error(ErrorContext{file, c.line, {}, table.time_label, fmt::format("{}", c.time)},
                  fmt::format("the path goes back in time: the row above (line {}) is at {}; a path's times must not "
                              "decrease",
                              before.line, before.time));
  }
  return table;
}

ConfigurationTable load_path_csv(const std::string& path, const Robot& robot) {
  return parse_path_csv(detail::read_text_file(path, "path file (configurations, q1..qn)"), path, robot);
}

Eigen::VectorXd home_configuration(const Robot& robot) {
  Eigen::VectorXd q = robot.mid_configuration();
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const auto& lim = robot.joints()[i].limits;
    if (!lim || (lim->lower <= 0 && 0 <= lim->upper)) q[static_cast<Eigen::Index>(i)] = 0;
  }
  return q;
}

std::string scene_json(const Robot& robot, const Scene& scene) {
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const Joint& j : robot.joints()) {
    nlohmann::ordered_json limits = nullptr;
    if (j.limits) limits = {j.limits->lower, j.limits->upper};
    joints.push_back({{"name", j.name},
                      {"type", to_string(j.type)},
                      {"a", j.dh.a},
                      {"alpha", j.dh.alpha},
                      {"d", j.dh.d},
                      {"theta", j.dh.theta},
                      {"limits", limits}});
  }
  const Units& u = robot.units();
  nlohmann::ordered_json doc = {{"format", "dhik-view"},
                                {"version", 1},
                                {"title", scene.title.empty() ? robot.name() : scene.title},
                                {"robot",
                                 {{"name", robot.name()},
                                  {"source", robot.source()},
                                  {"convention", to_string(robot.convention())},
                                  {"units", {{"length", to_string(u.length)}, {"angle", to_string(u.angle)}}},
                                  {"reach", robot.reach_bound()},
                                  {"base", matrix_json(robot.base())},
                                  {"tool", matrix_json(robot.tool())},
                                  {"joints", joints}}}};
  nlohmann::ordered_json configurations = nlohmann::ordered_json::array();
  std::vector<Configuration> shown = scene.configurations;
  if (shown.empty() && scene.path.empty()) shown.push_back({"home", home_configuration(robot), 0, 0});
  for (const Configuration& c : shown) {
    nlohmann::ordered_json q = q_json(robot, c, "configuration");
    configurations.push_back({{"label", c.label}, {"q", q}, {"within_limits", robot.within_limits(c.q, 1e-9)}});
  }
  doc["configurations"] = configurations;
  nlohmann::ordered_json path = nullptr;
  if (!scene.path.empty()) {
    path = {{"time_label", scene.path_time_label},
            {"times", nlohmann::ordered_json::array()},
            {"labels", nlohmann::ordered_json::array()},
            {"q", nlohmann::ordered_json::array()}};
    for (std::size_t k = 0; k < scene.path.size(); ++k) {
      const Configuration& c = scene.path[k];
      if (!std::isfinite(c.time)) throw Error(ErrorContext{{}, {}, {}, "path time", c.label}, "must be finite");
      if (k > 0 && c.time < scene.path[k - 1].time)
        throw Error(ErrorContext{{}, {}, {}, "path time", c.label},
                    fmt::format("goes back in time: {} comes after {} at {}", c.time, scene.path[k - 1].label,
                                scene.path[k - 1].time));
      path["times"].push_back(c.time);
      path["labels"].push_back(c.label);
      path["q"].push_back(q_json(robot, c, "path step"));
    }
  }
  doc["path"] = path;
  nlohmann::ordered_json target = nullptr;
  if (scene.target) {
    if (!scene.target->matrix().allFinite())
      throw Error(ErrorContext{{}, {}, {}, "target", scene.target_label}, "must be finite");
    target = {{"label", scene.target_label}, {"matrix", matrix_json(*scene.target)}};
  }
  doc["target"] = target;
  const std::string text = doc.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<')
      out += "\\u003c";  // only inside strings: so no "</script>" or "<!--" can end the element
    else
      out += c;
  }
  return out;
}

}  // namespace dhik::view
