#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <unistd.h>

#include "builtin_data.hpp"
#include "csv.hpp"
#include "dhik/error.hpp"
#include "dhik/io.hpp"
#include "dhik/urdf.hpp"
#include "parse_number.hpp"
#include "text.hpp"

namespace dhik::io {
namespace {

/// Reads one YAML document into a Robot, remembering where each node stood for error messages.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  Robot read(const YAML::Node& root) {
    if (!root.IsMap()) fail(root, {}, "", "the document must be a mapping with 'units' and 'joints'");
    check_keys(root, {}, {"name", "source", "convention", "units", "base", "tool", "joints"});

    RobotBuilder b;
    if (root["name"]) b.name(text(root["name"], {}, "name"));
    if (root["source"]) b.source(text(root["source"], {}, "source"));
    b.convention(DhConvention::standard);
    if (root["convention"]) {
      const std::string c = scalar(root["convention"], {}, "convention");
      if (c == "standard")
        b.convention(DhConvention::standard);
      else if (c == "modified")
        b.convention(DhConvention::modified);
      else
        fail(root["convention"], {}, "convention", "must be 'standard' or 'modified'", c);
    }
    read_units(root);
    b.units(units_);
    if (root["base"]) b.base(transform(root["base"], "base"));
    if (root["tool"]) b.tool(transform(root["tool"], "tool"));

    const YAML::Node joints = required(root, {}, "joints");
    if (!joints.IsSequence()) fail_shown(joints, {}, "joints", "must be a list of joints");
    if (joints.size() == 0) fail(joints, {}, "joints", "the chain is empty: a robot needs at least one joint", "[]");
    if (joints.size() > kMaxJoints)
      fail(joints, {}, "joints", fmt::format("too many joints: at most {} are supported", kMaxJoints),
           fmt::format("{} joints", joints.size()));
    std::vector<int> lines;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const YAML::Node j = joints[i];
      lines.push_back(line_of(j));
      b.add_joint(joint(j, static_cast<int>(i) + 1));
    }
    try {
      return b.build();
    } catch (const Error& e) {
      std::optional<int> line;
      if (e.context().joint && *e.context().joint >= 1 && static_cast<std::size_t>(*e.context().joint) <= lines.size())
        line = lines[static_cast<std::size_t>(*e.context().joint - 1)];
      throw e.with_location(file_, line);
    }
  }

 private:
  static int line_of(const YAML::Node& n) { return n.Mark().line + 1; }

  /// A node as the file gives it, for an error's value: a scalar's text, a list or mapping in flow
  /// style ([0, 0], {length: mm}), "(empty)" for none (`a:` or `a: ~`).
  static std::string shown(const YAML::Node& n) {
    if (!n.IsDefined() || n.IsNull()) return "(empty)";
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.good() ? std::string(e.c_str()) : std::string();
  }

  /// fail, with the node itself as the value.
  [[noreturn]] void fail_shown(const YAML::Node& n, std::optional<int> joint, const std::string& field,
                               const std::string& what) const {
    fail(n, joint, field, what, shown(n));
  }

  [[noreturn]] void fail(const YAML::Node& n, std::optional<int> joint, const std::string& field,
                         const std::string& what, const std::string& value = {}) const {
    ErrorContext c{file_, {}, joint, field, value};
    if (n.IsDefined() && n.Mark().line >= 0) c.line = line_of(n);
    throw Error(std::move(c), what);
  }

  void check_keys(const YAML::Node& map, std::optional<int> joint, std::initializer_list<const char*> allowed) const {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }) == allowed.end()) {
        std::string list;
        for (const char* a : allowed) list += fmt::format("{}{}", list.empty() ? "" : ", ", a);
        fail(kv.first, joint, key, fmt::format("unknown key (expected one of: {})", list), key);
      }
      if (!seen.insert(key).second) fail(kv.first, joint, key, "key given twice", key);
    }
  }

  YAML::Node required(const YAML::Node& map, std::optional<int> joint, const char* key) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, joint, key, "missing field");
    return n;
  }

  std::string scalar(const YAML::Node& n, std::optional<int> joint, const std::string& field) const {
    if (n.IsNull()) fail_shown(n, joint, field, "is empty: give it a value");
    if (!n.IsScalar()) fail_shown(n, joint, field, "must be a single value, not a list or mapping");
    return n.Scalar();
  }

  /// A name or a note: valid UTF-8 (it is printed into JSON, SVG and HTML).
  std::string text(const YAML::Node& n, std::optional<int> joint, const std::string& field) const {
    std::string s = scalar(n, joint, field);
    if (!dhik::detail::valid_utf8(s)) fail(n, joint, field, "is not valid UTF-8", dhik::detail::printable(s));
    return s;
  }

  double number(const YAML::Node& n, std::optional<int> joint, const std::string& field) const {
    const std::string s = scalar(n, joint, field);
    std::string lower = s;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    if (lower == ".nan" || lower == "nan" || lower == ".inf" || lower == "+.inf" || lower == "-.inf" ||
        lower == "inf" || lower == "-inf" || lower == "infinity" || lower == "-infinity")
      fail(n, joint, field, "must be a finite number", s);
    double v = 0.0;
    const std::errc ec = dhik::detail::parse_double(s, v);
    if (ec == std::errc::result_out_of_range) fail(n, joint, field, "is out of the range of a double", s);
    if (ec != std::errc()) fail(n, joint, field, "must be a number", s);
    if (!std::isfinite(v)) fail(n, joint, field, "must be a finite number", s);
    return v;
  }

  void read_units(const YAML::Node& root) {
    const YAML::Node u = required(root, {}, "units");
    if (!u.IsMap()) fail_shown(u, {}, "units", "must be a mapping like {length: mm, angle: deg}");
    check_keys(u, {}, {"length", "angle"});
    const std::string length = scalar(required(u, {}, "length"), {}, "units.length");
    const std::string angle = scalar(required(u, {}, "angle"), {}, "units.angle");
    if (length == "mm")
      units_.length = LengthUnit::mm;
    else if (length == "m")
      units_.length = LengthUnit::m;
    else
      fail(u["length"], {}, "units.length", "unknown length unit (expected 'mm' or 'm')", length);
    if (angle == "deg")
      units_.angle = AngleUnit::deg;
    else if (angle == "rad")
      units_.angle = AngleUnit::rad;
    else
      fail(u["angle"], {}, "units.angle", "unknown angle unit (expected 'deg' or 'rad')", angle);
  }

  Eigen::Vector3d triple(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence() || n.size() != 3) fail_shown(n, {}, field, "must be a list of 3 numbers");
    return {number(n[0], {}, field), number(n[1], {}, field), number(n[2], {}, field)};
  }

  Transform transform(const YAML::Node& n, const std::string& field) const {
    if (!n.IsMap()) fail_shown(n, {}, field, "must be a mapping like {xyz: [x, y, z], abc: [A, B, C]}");
    check_keys(n, {}, {"xyz", "abc"});
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), abc = Eigen::Vector3d::Zero();
    if (n["xyz"]) xyz = triple(n["xyz"], field + ".xyz") * units_.length_to_si();
    if (n["abc"]) abc = triple(n["abc"], field + ".abc") * units_.angle_to_si();
    for (int i = 0; i < 3; ++i)
      if (std::abs(xyz[i]) > 1e4)
        fail(n["xyz"], {}, field + ".xyz", "is beyond 10 km", fmt::format("{}", xyz[i] / units_.length_to_si()));
    return transform_from_xyz_abc(xyz, abc);
  }

  /// A length (kind prismatic) or an angle (revolute) in the file's units, in SI; beyond the bounds
  /// RobotBuilder::build refuses, refused here with the value as written and the bound in the
  /// file's units (the builder would name the SI value: 1e5 deg as 1745.3 rad).
  double in_si(const YAML::Node& n, int idx, const char* field, JointType kind) const {
    const double v = number(n, idx, field), unit = units_.joint_to_si(kind);
    const bool length = kind == JointType::prismatic;
    const double bound = length ? kMaxRobotLength : kMaxRobotAngle;
    if (!(std::abs(v * unit) <= bound)) {
      const char* name = length ? to_string(units_.length) : to_string(units_.angle);
      const std::string si = unit == 1 ? "" : fmt::format(" ({:g} {})", bound, length ? "m" : "rad");
      fail(n, idx, field,
           fmt::format("is beyond {:g} {}{} in absolute value: larger numbers are taken for typing errors",
                       bound / unit, name, si),
           n.Scalar());
    }
    return v * unit;
  }

  Joint joint(const YAML::Node& n, int idx) const {
    if (!n.IsMap())
      fail_shown(n, idx, "joints",
                 "each joint must be a mapping like {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}");
    check_keys(n, idx, {"name", "type", "a", "alpha", "d", "theta", "limits", "continuous"});
    Joint j;
    if (n["name"]) {
      j.name = text(n["name"], idx, "name");
      // It was taken for no name, and j<k> given silently.
      if (j.name.empty()) fail(n["name"], idx, "name", "is empty: give the joint a name, or drop 'name'", "''");
    }
    const std::string type = scalar(required(n, idx, "type"), idx, "type");
    if (type == "revolute")
      j.type = JointType::revolute;
    else if (type == "prismatic")
      j.type = JointType::prismatic;
    else
      fail(n["type"], idx, "type", "unknown joint type (expected 'revolute' or 'prismatic')", type);
    j.dh.a = in_si(required(n, idx, "a"), idx, "a", JointType::prismatic);
    j.dh.alpha = in_si(required(n, idx, "alpha"), idx, "alpha", JointType::revolute);
    j.dh.d = in_si(required(n, idx, "d"), idx, "d", JointType::prismatic);
    j.dh.theta = in_si(required(n, idx, "theta"), idx, "theta", JointType::revolute);
    bool continuous = false;
    if (n["continuous"]) {
      const std::string c = scalar(n["continuous"], idx, "continuous");
      if (c == "true")
        continuous = true;
      else if (c != "false")
        fail(n["continuous"], idx, "continuous", "must be true or false", c);
      if (continuous && j.type == JointType::prismatic)
        fail(n["continuous"], idx, "continuous", "a prismatic joint cannot be continuous", c);
    }
    if (n["limits"]) {
      const YAML::Node l = n["limits"];
      if (continuous) fail(l, idx, "limits", "a continuous joint has no limits: drop one of 'limits' and 'continuous'");
      if (!l.IsSequence() || l.size() != 2) fail_shown(l, idx, "limits", "must be a list [lower, upper]");
      const double lo = in_si(l[0], idx, "limits", j.type), hi = in_si(l[1], idx, "limits", j.type);
      if (lo > hi)
        fail(l, idx, "limits", "lower limit is above the upper limit",
             fmt::format("[{}, {}]", l[0].Scalar(), l[1].Scalar()));
      j.limits = JointLimits{lo, hi};
    } else if (n["continuous"] && !continuous && j.type == JointType::revolute) {
      // A revolute joint without limits is continuous: 'continuous: false' alone contradicted itself.
      fail(n["continuous"], idx, "continuous",
           "false needs 'limits: [lower, upper]' (without them the joint is continuous)", "false");
    }
    return j;
  }

  std::string file_;
  Units units_;
};

}  // namespace

namespace {

/// The 1-based line where a second YAML document starts (a "---" after content or after another
/// "---", or content after a "..."), or 0. Document markers stand at the start of a line.
int second_document_line(std::string_view text) {
  bool content = false, started = false, ended = false;
  int number = 0;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    auto marker = [&](std::string_view m) {
      return line.substr(0, 3) == m && (line.size() == 3 || line[3] == ' ' || line[3] == '\t');
    };
    if (marker("---")) {
      if (content || started || ended) return number;
      started = true;
      const std::size_t rest = line.find_first_not_of(" \t", 3);  // "--- {units: ...}": content on the line
      content = rest != std::string_view::npos && line[rest] != '#';
      continue;
    }
    if (marker("...")) {
      ended = true;
      continue;
    }
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#' || (line[0] == '%' && !content)) continue;
    if (ended) return number;
    content = true;
  }
  return 0;
}

}  // namespace

Robot parse_robot_yaml(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    // One robot a file: a second document would be dropped unread. (yaml-cpp's LoadAll, which
    // would count them, loops forever on some malformed text: a fuzz finding.)
    if (const int line = second_document_line(text); line > 0)
      throw Error(ErrorContext{file, line, {}, {}, {}},
                  "a second YAML document starts here: a robot file holds one robot");
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp names a tab in an indent only where it looks for one ("illegal block entry" where a
    // list item is tab-indented): the error's own line is checked (a tab inside a flow mapping on
    // an earlier line is legal, and was blamed: audit).
    std::string tab;
    if (e.mark.line >= 0) {
      std::size_t at = 0;  // the line's first character
      for (int k = 0; k < e.mark.line && at < text.size(); ++k) {
        const std::size_t newline = text.find('\n', at);
        at = newline == std::string::npos ? text.size() : newline + 1;
      }
      if (at < text.size()) {
        const std::size_t end = std::min(text.find('\n', at), text.size());
        const std::size_t content = text.find_first_not_of(" \t", at);
        if (text.find('\t', at) < std::min(content, end))
          tab = fmt::format(" (line {} is indented with a tab: YAML indents with spaces only)", e.mark.line + 1);
      }
    }
    throw Error(ErrorContext{file, e.mark.line >= 0 ? std::optional<int>(e.mark.line + 1) : std::nullopt, {}, {}, {}},
                fmt::format("malformed YAML: {}{}", e.msg, tab));
  }
  try {
    return Reader(file).read(root);
  } catch (const YAML::Exception& e) {  // yaml-cpp's own conversion errors, should any slip through
    throw Error(ErrorContext{file, e.mark.line >= 0 ? std::optional<int>(e.mark.line + 1) : std::nullopt, {}, {}, {}},
                fmt::format("invalid robot description: {}", e.msg));
  }
}

Robot load_robot_file(const std::string& path) {
  const std::string text = dhik::detail::read_text_file(path, "robot file");
  // A URDF file under another name (.xml) would read as one YAML scalar: say what it is.
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '<')
    throw Error(ErrorContext{path, 1, {}, {}, {}},
                "this is XML, not a robot file (YAML): a URDF file's path must end in .urdf");
  return parse_robot_yaml(text, path);
}

std::vector<std::string> unit_notes(const Robot& robot) {
  constexpr double kTurn = 2 * std::numbers::pi;
  const Units& u = robot.units();
  const double unit = u.angle_to_si();
  const char* name = to_string(u.angle);
  const bool in_rad = u.angle == AngleUnit::rad;
  std::vector<std::string> notes;
  // A value (rad) that reads as written in the other unit.
  // Rounded values count as what they round (6.2832 rad as a turn, 3.14 deg as pi): 0.01 of slack.
  constexpr double kSlack = 0.01;
  auto odd = [&](double v) {
    if (in_rad) return std::abs(v) > kTurn + kSlack;
    const double written = v / unit;  // the number in the file, in deg
    const double quarter = std::round(written / (std::numbers::pi / 2));
    return quarter != 0 && std::abs(quarter) <= 4 && std::abs(written - quarter * std::numbers::pi / 2) <= kSlack;
  };
  const std::string hint = in_rad ? "more than a turn: if it is in degrees, the file's units.angle should be deg"
                                  : "a multiple of pi/2 as a number of degrees: if it is in radians, the file's "
                                    "units.angle should be rad";
  int revolute_limited = 0, within_a_turn = 0;
  for (std::size_t k = 0; k < robot.dof(); ++k) {
    const Joint& j = robot.joints()[k];
    for (const auto& [field, v] : {std::pair{"alpha", j.dh.alpha}, std::pair{"theta", j.dh.theta}})
      if (odd(v))
        notes.push_back(fmt::format("joint {} ({}): {} = {:.6g} {} is {}", k + 1, j.name, field, v / unit, name, hint));
    if (j.type != JointType::revolute || !j.limits) continue;
    const double widest = std::max(std::abs(j.limits->lower), std::abs(j.limits->upper));
    ++revolute_limited;
    within_a_turn += widest <= (kTurn + kSlack) * unit;
    if (in_rad && widest > 2 * kTurn + kSlack)
      notes.push_back(fmt::format(
          "joint {} ({}): limits [{:.6g}, {:.6g}] rad reach {:.3g} turns: if they are in degrees, the file's "
          "units.angle should be deg",
          k + 1, j.name, j.limits->lower, j.limits->upper, widest / kTurn));
  }
  // Two joints at least: one wrist of a few degrees on a gantry is a robot.
  if (!in_rad && revolute_limited > 1 && within_a_turn == revolute_limited)
    notes.push_back(fmt::format(
        "every revolute joint's limits lie within +-{:.4g} deg (2 pi as a number of degrees): if they are in "
        "radians, the file's units.angle should be rad",
        kTurn));
  return notes;
}

std::vector<std::string> builtin_robot_names() {
  std::vector<std::string> names;
  for (const auto& r : detail::embedded_robots()) names.emplace_back(r.name);
  std::sort(names.begin(), names.end());
  return names;
}

bool is_builtin_robot(const std::string& name) {
  const auto& all = detail::embedded_robots();
  return std::any_of(all.begin(), all.end(), [&](const auto& r) { return name == r.name; });
}

const std::string& builtin_robot_yaml(const std::string& name) {
  static const std::map<std::string, std::string> texts = [] {
    std::map<std::string, std::string> m;
    for (const auto& r : detail::embedded_robots()) m.emplace(r.name, r.yaml);
    return m;
  }();
  const auto it = texts.find(name);
  if (it == texts.end()) throw Error(ErrorContext{{}, {}, {}, "robot", name}, "no built-in robot of this name");
  return it->second;
}

Robot load_robot(const std::string& name_or_path) {
  if (is_builtin_robot(name_or_path))
    return parse_robot_yaml(builtin_robot_yaml(name_or_path), "robots/" + name_or_path + ".yaml");
  if (!std::filesystem::exists(name_or_path)) {
    std::string list;
    for (const auto& n : builtin_robot_names()) list += (list.empty() ? "" : ", ") + n;
    throw Error(ErrorContext{{}, {}, {}, "robot", name_or_path},
                fmt::format("neither a built-in robot ({}) nor an existing file", list));
  }
  if (is_urdf_path(name_or_path)) return load_urdf(name_or_path);
  return load_robot_file(name_or_path);
}

}  // namespace dhik::io
