// URDF reader: tinyxml2 for the XML (with line numbers), then the link tree, then the serial chain
// between two links, handed to the D-H converter (urdf_to_dh.cpp).

#include <fmt/format.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "csv.hpp"
#include "dhik/error.hpp"
#include "dhik/io.hpp"
#include "dhik/pose.hpp"
#include "dhik/urdf.hpp"
#include "parse_number.hpp"
#include "urdf_chain.hpp"

namespace dhik::io {
namespace {

using tinyxml2::XMLAttribute;
using tinyxml2::XMLElement;

// Bounds beyond which a number is taken for a typing error (as RobotBuilder's).
constexpr double kMaxLength = 1e4;  // m
constexpr double kMaxAngle = 1e3;   // rad

enum class Kind { revolute, continuous, prismatic, fixed, floating, planar };

struct UrdfJoint {
  std::string name;
  Kind kind = Kind::fixed;
  std::size_t parent = 0, child = 0;  // link indices
  Transform origin = Transform::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  bool has_limit = false;
  std::optional<double> lower, upper;
  int limit_line = 0;
  std::string mimic;  // the joint it mimics; empty: none
  int mimic_line = 0;
  int line = 0;
};

bool movable(Kind k) { return k != Kind::fixed; }

/// An attribute value shortened for an error message.
std::string shown(std::string_view v) {
  if (v.size() <= 80) return std::string(v);
  return std::string(v.substr(0, 77)) + "...";
}

class Document {
 public:
  Document(const std::string& xml, std::string file) : file_(std::move(file)) {
    tinyxml2::XMLDocument doc;
    if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
      std::string what = doc.ErrorStr() ? doc.ErrorStr() : doc.ErrorName();
      throw Error(
          ErrorContext{
              file_, doc.ErrorLineNum() > 0 ? std::optional<int>(doc.ErrorLineNum()) : std::nullopt, {}, "xml", {}},
          fmt::format("not a well-formed XML document: {}", what));
    }
    const XMLElement* robot = doc.RootElement();
    if (!robot) throw Error(ErrorContext{file_, {}, {}, "xml", {}}, "no root element: a URDF file holds one <robot>");
    if (std::string_view(robot->Name()) != "robot")
      fail(robot->GetLineNum(), "root element", robot->Name(), "a URDF file's root element must be <robot>");
    if (const char* n = robot->Attribute("name")) name_ = n;
    for (const XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string_view tag = e->Name();
      if (tag == "link")
        read_link(e);
      else if (tag == "joint")
        read_joint(e);
      else if (tag.substr(0, 6) == "xacro:")
        fail(e->GetLineNum(), "element", std::string(tag),
             "this is an unexpanded xacro file: expand it first (xacro robot.urdf.xacro > robot.urdf)");
    }
    for (auto& j : pending_) resolve(j);
    build_tree();
  }

  /// The chain from base to tip (empty names: the defaults); base and tip are set to the links used.
  detail::SerialChain chain(std::string& base, std::string& tip) const {
    if (links_.empty()) throw Error(ErrorContext{file_, {}, {}, "link", {}}, "the robot has no links");
    const std::size_t b = base.empty() ? root() : link(base, "base");
    // The base's ancestors through fixed joints: the chain may start by going up them.
    std::vector<std::size_t> up{b};
    std::vector<int> up_pos(links_.size(), -1);
    up_pos[b] = 0;
    while (parent_joint_[up.back()] >= 0 &&
           joints_[static_cast<std::size_t>(parent_joint_[up.back()])].kind == Kind::fixed) {
      up.push_back(joints_[static_cast<std::size_t>(parent_joint_[up.back()])].parent);
      up_pos[up.back()] = static_cast<int>(up.size() - 1);
    }
    const std::size_t t = tip.empty() ? default_tip(b, up_pos) : link(tip, "tip");
    base = links_[b].name;
    tip = links_[t].name;
    if (t == b)
      fail(links_[t].line, "tip", tip, fmt::format("the tip is the base link '{}': the chain is empty", base));
    if (up_pos[t] >= 0)
      fail(links_[t].line, "tip", tip, fmt::format("the tip is above the base '{}': nothing moves between them", base));
    // Down from the meeting point to the tip.
    std::vector<std::size_t> down;  // joints, tip first
    std::size_t l = t;
    while (up_pos[l] < 0) {
      if (parent_joint_[l] < 0) {
        std::string why = fmt::format("the tip '{}' is not below the base '{}'", tip, base);
        if (is_ancestor(t, b))
          why += " (the base is below the tip: swap them)";
        else if (const UrdfJoint* m = movable_above(b))
          why += fmt::format(" (above the base, joint '{}' moves: the chain cannot go up through it)", m->name);
        fail(links_[t].line, "tip", tip, why);
      }
      down.push_back(static_cast<std::size_t>(parent_joint_[l]));
      l = joints_[down.back()].parent;
    }
    detail::SerialChain c;
    c.file = file_;
    c.name = name_.empty() ? std::filesystem::path(file_).stem().string() : name_;
    c.source = fmt::format("URDF {}, links {} to {}", file_, base, tip);
    Transform acc = Transform::Identity();
    for (int i = 0; i < up_pos[l]; ++i)
      acc = acc * joints_[static_cast<std::size_t>(parent_joint_[up[static_cast<std::size_t>(i)]])].origin.inverse(
                      Eigen::Isometry);
    std::size_t count = 0;
    for (auto it = down.rbegin(); it != down.rend(); ++it) count += movable(joints_[*it].kind) ? 1 : 0;
    if (count > kMaxJoints)
      fail(links_[t].line, "tip", tip,
           fmt::format("the chain from '{}' to '{}' has {} movable joints; at most {} are supported", base, tip, count,
                       kMaxJoints));
    bool mounted = false;  // fixed joints down from the meeting point before joint 1
    for (auto it = down.rbegin(); it != down.rend(); ++it) {
      const UrdfJoint& j = joints_[*it];
      if (j.kind != Kind::fixed && c.joints.empty() && mounted) c.anchor = acc;
      acc = acc * j.origin;
      if (j.kind == Kind::fixed) {
        mounted = true;
        continue;
      }
      c.joints.push_back(chain_joint(j, acc));
      acc = Transform::Identity();
    }
    c.after = acc;
    if (c.joints.empty())
      fail(links_[t].line, "tip", tip,
           fmt::format("no movable joint between the base '{}' and the tip '{}': only fixed ones", base, tip));
    return c;
  }

 private:
  struct Link {
    std::string name;
    int line = 0;
  };
  struct Pending {  // a joint whose links are resolved once every link is known
    UrdfJoint joint;
    std::string parent, child;
    int parent_line = 0, child_line = 0;
  };

  [[noreturn]] void fail(int line, const std::string& field, const std::string& value, const std::string& what) const {
    throw Error(ErrorContext{file_, line > 0 ? std::optional<int>(line) : std::nullopt, {}, field, shown(value)}, what);
  }

  static int line_of(const XMLElement* e, const XMLAttribute* a) {
    return a && a->GetLineNum() > 0 ? a->GetLineNum() : e->GetLineNum();
  }

  /// A required attribute's value.
  std::string required(const XMLElement* e, const char* attr, const std::string& field) const {
    const XMLAttribute* a = e->FindAttribute(attr);
    if (!a) fail(e->GetLineNum(), field, "", fmt::format("<{}> has no '{}' attribute", e->Name(), attr));
    return a->Value();
  }

  double number(std::string_view token, int line, const std::string& field, const std::string& whole) const {
    double v = 0.0;
    const std::errc ec = detail::parse_double(token, v);
    if (ec == std::errc::result_out_of_range) fail(line, field, whole, "a number is out of the range of a double");
    if (ec != std::errc()) {
      const bool xacro = token.find('$') != std::string_view::npos;
      fail(line, field, whole,
           xacro ? "not a number: an unexpanded xacro expression (expand the file with xacro first)" : "not a number");
    }
    if (!std::isfinite(v)) fail(line, field, whole, "must be a finite number");
    return v;
  }

  /// Whitespace-separated numbers of an attribute (absent: `fallback`).
  Eigen::Vector3d triple(const XMLElement* e, const char* attr, const std::string& field,
                         const Eigen::Vector3d& fallback) const {
    const XMLAttribute* a = e->FindAttribute(attr);
    if (!a) return fallback;
    const std::string text = a->Value();
    const int line = line_of(e, a);
    std::vector<std::string_view> tokens;
    std::string_view rest = text;
    while (!rest.empty()) {
      const std::size_t start = rest.find_first_not_of(" \t\r\n");
      if (start == std::string_view::npos) break;
      rest.remove_prefix(start);
      const std::size_t end = std::min(rest.find_first_of(" \t\r\n"), rest.size());
      tokens.push_back(rest.substr(0, end));
      rest.remove_prefix(end);
    }
    if (tokens.size() != 3) fail(line, field, text, fmt::format("must be 3 numbers, not {}", tokens.size()));
    return {number(tokens[0], line, field, text), number(tokens[1], line, field, text),
            number(tokens[2], line, field, text)};
  }

  std::optional<double> single(const XMLElement* e, const char* attr, const std::string& field) const {
    const XMLAttribute* a = e->FindAttribute(attr);
    if (!a) return std::nullopt;
    std::string_view v = a->Value();
    const std::size_t start = v.find_first_not_of(" \t\r\n");
    v = start == std::string_view::npos ? std::string_view() : v.substr(start);
    v = v.substr(0, v.find_last_not_of(" \t\r\n") + 1);
    return number(v, line_of(e, a), field, a->Value());
  }

  void read_link(const XMLElement* e) {
    const std::string name = required(e, "name", "<link name>");
    if (link_index_.count(name))
      fail(e->GetLineNum(), "<link name>", name,
           fmt::format("a second link of this name (the first is on line {})", links_[link_index_[name]].line));
    link_index_.emplace(name, links_.size());
    links_.push_back({name, e->GetLineNum()});
  }

  void read_joint(const XMLElement* e) {
    Pending p;
    UrdfJoint& j = p.joint;
    j.line = e->GetLineNum();
    j.name = required(e, "name", "<joint name>");
    if (!joint_names_.emplace(j.name, j.line).second)
      fail(j.line, "<joint name>", j.name,
           fmt::format("a second joint of this name (the first is on line {})", joint_names_[j.name]));
    const std::string where = fmt::format(" of joint \"{}\"", j.name);
    const std::string type = required(e, "type", "<joint type>" + where);
    static const std::pair<const char*, Kind> kinds[] = {
        {"revolute", Kind::revolute}, {"continuous", Kind::continuous}, {"prismatic", Kind::prismatic},
        {"fixed", Kind::fixed},       {"floating", Kind::floating},     {"planar", Kind::planar}};
    const auto k = std::find_if(std::begin(kinds), std::end(kinds), [&](const auto& kv) { return type == kv.first; });
    if (k == std::end(kinds))
      fail(j.line, "<joint type>" + where, type,
           "unknown joint type (expected revolute, continuous, prismatic, fixed, floating or planar)");
    j.kind = k->second;
    std::unordered_map<std::string, int> seen;
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Name();
      if (tag != "origin" && tag != "parent" && tag != "child" && tag != "axis" && tag != "limit" && tag != "mimic")
        continue;  // calibration, dynamics, safety_controller, ...: nothing for the kinematics
      if (const auto [it, fresh] = seen.emplace(tag, c->GetLineNum()); !fresh)
        fail(c->GetLineNum(), "<" + tag + ">" + where, tag, fmt::format("given twice (first on line {})", it->second));
      if (tag == "origin") {
        const Eigen::Vector3d xyz = triple(c, "xyz", "<origin xyz>" + where, Eigen::Vector3d::Zero());
        const Eigen::Vector3d rpy = triple(c, "rpy", "<origin rpy>" + where, Eigen::Vector3d::Zero());
        if (xyz.cwiseAbs().maxCoeff() > kMaxLength)
          fail(line_of(c, c->FindAttribute("xyz")), "<origin xyz>" + where, c->Attribute("xyz"),
               fmt::format("is beyond {} m", kMaxLength));
        if (rpy.cwiseAbs().maxCoeff() > kMaxAngle)
          fail(line_of(c, c->FindAttribute("rpy")), "<origin rpy>" + where, c->Attribute("rpy"),
               fmt::format("is beyond {} rad", kMaxAngle));
        j.origin.linear() = rotation_from_rpy(rpy[0], rpy[1], rpy[2]);
        j.origin.translation() = xyz;
      } else if (tag == "parent" || tag == "child") {
        const std::string l = required(c, "link", "<" + tag + " link>" + where);
        (tag == "parent" ? p.parent : p.child) = l;
        (tag == "parent" ? p.parent_line : p.child_line) = c->GetLineNum();
      } else if (tag == "axis") {
        const Eigen::Vector3d axis = triple(c, "xyz", "<axis xyz>" + where, Eigen::Vector3d::UnitX());
        if (axis.cwiseAbs().maxCoeff() < 1e-9)
          fail(line_of(c, c->FindAttribute("xyz")), "<axis xyz>" + where, c->Attribute("xyz"),
               "the axis must not be zero");
        j.axis = axis / axis.cwiseAbs().maxCoeff();
        j.axis.normalize();
      } else if (tag == "limit") {
        j.has_limit = true;
        j.limit_line = c->GetLineNum();
        j.lower = single(c, "lower", "<limit lower>" + where);
        j.upper = single(c, "upper", "<limit upper>" + where);
      } else {
        j.mimic = required(c, "joint", "<mimic joint>" + where);
        j.mimic_line = c->GetLineNum();
      }
    }
    if (p.parent.empty()) fail(j.line, "<parent>" + where, "", "the joint has no <parent link=...>");
    if (p.child.empty()) fail(j.line, "<child>" + where, "", "the joint has no <child link=...>");
    pending_.push_back(std::move(p));
  }

  void resolve(Pending& p) {
    UrdfJoint& j = p.joint;
    const std::string where = fmt::format(" of joint \"{}\"", j.name);
    auto find = [&](const std::string& name, int line, const char* role) {
      const auto it = link_index_.find(name);
      if (it == link_index_.end())
        fail(line, fmt::format("<{} link>{}", role, where), name, "no <link> of this name in the file");
      return it->second;
    };
    j.parent = find(p.parent, p.parent_line, "parent");
    j.child = find(p.child, p.child_line, "child");
    if (j.parent == j.child)
      fail(p.child_line, "<child link>" + where, p.child, "the joint connects a link to itself: a cycle");
    joints_.push_back(std::move(j));
  }

  void build_tree() {
    parent_joint_.assign(links_.size(), -1);
    for (std::size_t i = 0; i < joints_.size(); ++i) {
      const UrdfJoint& j = joints_[i];
      if (parent_joint_[j.child] >= 0) {
        const UrdfJoint& other = joints_[static_cast<std::size_t>(parent_joint_[j.child])];
        fail(j.line, fmt::format("<child link> of joint \"{}\"", j.name), links_[j.child].name,
             fmt::format("the link is already the child of joint '{}' (line {}): a URDF is a tree", other.name,
                         other.line));
      }
      parent_joint_[j.child] = static_cast<std::ptrdiff_t>(i);
    }
    has_children_.assign(links_.size(), false);
    for (const UrdfJoint& j : joints_) has_children_[j.parent] = true;
    // Cycles: walk up from every link; a walk that comes back to a link of its own is one.
    std::vector<int> state(links_.size(), 0);  // 0 unseen, 1 on the current walk, 2 done
    std::vector<std::size_t> walk;
    for (std::size_t start = 0; start < links_.size(); ++start) {
      walk.clear();
      std::size_t l = start;
      bool cycle = false;
      while (state[l] != 2) {
        if (state[l] == 1) {
          cycle = true;
          break;
        }
        state[l] = 1;
        walk.push_back(l);
        if (parent_joint_[l] < 0) break;
        l = joints_[static_cast<std::size_t>(parent_joint_[l])].parent;
      }
      if (cycle) {
        std::string loop = links_[l].name;
        std::size_t m = l;
        int steps = 0;
        do {
          m = joints_[static_cast<std::size_t>(parent_joint_[m])].parent;
          loop += " <- " + links_[m].name;
        } while (m != l && ++steps < 8);
        if (m != l) loop += " <- ...";
        const UrdfJoint& j = joints_[static_cast<std::size_t>(parent_joint_[l])];
        fail(j.line, fmt::format("<parent link> of joint \"{}\"", j.name), links_[j.parent].name,
             fmt::format("the joints form a cycle ({}): a URDF is a tree", loop));
      }
      for (const std::size_t w : walk) state[w] = 2;
    }
  }

  std::size_t link(const std::string& name, const char* role) const {
    const auto it = link_index_.find(name);
    if (it != link_index_.end()) return it->second;
    std::string some;
    for (std::size_t i = 0; i < links_.size() && i < 12; ++i) some += (i ? ", " : "") + links_[i].name;
    if (links_.size() > 12) some += fmt::format(", ... ({} in all)", links_.size());
    throw Error(ErrorContext{file_, {}, {}, role, shown(name)}, fmt::format("no link of this name (links: {})", some));
  }

  std::size_t root() const {
    std::vector<std::size_t> roots;
    for (std::size_t i = 0; i < links_.size(); ++i)
      if (parent_joint_[i] < 0) roots.push_back(i);
    if (roots.size() != 1) {
      std::string list;
      for (std::size_t i = 0; i < roots.size() && i < 12; ++i) list += (i ? ", " : "") + links_[roots[i]].name;
      if (roots.size() > 12) list += fmt::format(", ... ({} in all)", roots.size());
      fail(links_[roots[1]].line, "base", "",
           fmt::format("the links form {} trees, not one (roots: {}): give the base link", roots.size(), list));
    }
    return roots[0];
  }

  bool is_ancestor(std::size_t a, std::size_t l) const {  // a strictly above l
    while (parent_joint_[l] >= 0) {
      l = joints_[static_cast<std::size_t>(parent_joint_[l])].parent;
      if (l == a) return true;
    }
    return false;
  }

  /// The first movable joint above a link, or nullptr.
  const UrdfJoint* movable_above(std::size_t l) const {
    while (parent_joint_[l] >= 0) {
      const UrdfJoint& j = joints_[static_cast<std::size_t>(parent_joint_[l])];
      if (movable(j.kind)) return &j;
      l = j.parent;
    }
    return nullptr;
  }

  /// The one leaf below the base (through its fixed ancestors) with a movable joint on the way.
  std::size_t default_tip(std::size_t b, const std::vector<int>& up_pos) const {
    // moves[l]: movable joints from the nearest link of `up_pos` down to l; -1 not below them.
    std::vector<int> moves(links_.size(), -2);  // -2: not yet known
    std::vector<std::size_t> stack;
    for (std::size_t l = 0; l < links_.size(); ++l) {
      std::size_t cur = l;
      stack.clear();
      while (moves[cur] == -2 && up_pos[cur] < 0 && parent_joint_[cur] >= 0) {
        stack.push_back(cur);
        cur = joints_[static_cast<std::size_t>(parent_joint_[cur])].parent;
      }
      if (moves[cur] == -2) moves[cur] = up_pos[cur] >= 0 ? 0 : -1;
      for (auto it = stack.rbegin(); it != stack.rend(); ++it) {
        const UrdfJoint& j = joints_[static_cast<std::size_t>(parent_joint_[*it])];
        moves[*it] = moves[j.parent] < 0 ? -1 : moves[j.parent] + (movable(j.kind) ? 1 : 0);
      }
    }
    std::vector<std::size_t> candidates;
    for (std::size_t l = 0; l < links_.size(); ++l)
      if (!has_children_[l] && moves[l] >= 1) candidates.push_back(l);
    if (candidates.size() == 1) return candidates[0];
    if (candidates.empty())
      fail(links_[b].line, "tip", "",
           fmt::format("no leaf link below the base '{}' is reached through a movable joint", links_[b].name));
    std::string list;
    for (std::size_t i = 0; i < candidates.size() && i < 12; ++i) list += (i ? ", " : "") + links_[candidates[i]].name;
    if (candidates.size() > 12) list += fmt::format(", ... ({} in all)", candidates.size());
    throw Error(ErrorContext{file_, {}, {}, "tip", {}},
                fmt::format("the tip is ambiguous: {} leaf links below the base '{}' end a chain with movable joints "
                            "({}); give the tip link",
                            candidates.size(), links_[b].name, list));
  }

  detail::ChainJoint chain_joint(const UrdfJoint& j, const Transform& before) const {
    const std::string where = fmt::format(" of joint \"{}\"", j.name);
    if (!j.mimic.empty())
      fail(j.mimic_line, "<mimic>" + where, j.mimic,
           fmt::format("joint '{}' mimics joint '{}': a D-H chain has independent joints only (choose a tip before "
                       "it)",
                       j.name, j.mimic));
    if (j.kind == Kind::floating || j.kind == Kind::planar)
      fail(j.line, "<joint type>" + where, j.kind == Kind::floating ? "floating" : "planar",
           "a floating or planar joint cannot be in a D-H chain (choose a base after it)");
    detail::ChainJoint c;
    c.name = j.name;
    c.type = j.kind == Kind::prismatic ? JointType::prismatic : JointType::revolute;
    c.axis = j.axis;
    c.before = before;
    c.line = j.line;
    if (j.kind != Kind::continuous) {
      if (!j.has_limit)
        fail(j.line, "<limit>" + where, "",
             fmt::format("a {} joint needs <limit lower=... upper=...>",
                         j.kind == Kind::prismatic ? "prismatic" : "revolute"));
      if (!j.lower || !j.upper)
        fail(j.limit_line, "<limit>" + where, "", fmt::format("<limit> has no '{}'", j.lower ? "upper" : "lower"));
      if (*j.lower > *j.upper)
        fail(j.limit_line, "<limit>" + where, fmt::format("lower {} upper {}", *j.lower, *j.upper),
             "the lower limit is above the upper one");
      c.limits = JointLimits{*j.lower, *j.upper};
    }
    return c;
  }

  std::string file_;
  std::string name_;
  std::vector<Link> links_;
  std::unordered_map<std::string, std::size_t> link_index_;
  std::unordered_map<std::string, int> joint_names_;
  std::vector<Pending> pending_;
  std::vector<UrdfJoint> joints_;
  std::vector<std::ptrdiff_t> parent_joint_;  // per link: the joint whose child it is, or -1
  std::vector<bool> has_children_;
};

}  // namespace

UrdfImport import_urdf(const std::string& xml, const std::string& file, const UrdfOptions& options) {
  std::string base = options.base, tip = options.tip;
  const detail::SerialChain chain = Document(xml, file).chain(base, tip);
  UrdfImport out = detail::chain_to_dh(chain, options);
  out.file = file;
  out.base = base;
  out.tip = tip;
  return out;
}

UrdfImport import_urdf_file(const std::string& path, const UrdfOptions& options) {
  return import_urdf(dhik::detail::read_text_file(path, "URDF file"), path, options);
}

Robot load_urdf(const std::string& path, const UrdfOptions& options) { return import_urdf_file(path, options).robot; }

Robot load_robot(const std::string& name_or_path, const UrdfOptions& urdf) {
  if (is_urdf_path(name_or_path)) return load_urdf(name_or_path, urdf);
  const UrdfOptions defaults;
  const char* field = !urdf.base.empty()  ? "base"
                      : !urdf.tip.empty() ? "tip"
                      : urdf.units.length != defaults.units.length || urdf.units.angle != defaults.units.angle
                          ? "units"
                          : nullptr;
  if (field)
    throw Error(ErrorContext{{}, {}, {}, field, name_or_path},
                fmt::format("the {} option is for URDF robots (a path ending in .urdf), not for this one", field));
  return load_robot(name_or_path);
}

bool is_urdf_path(const std::string& path) {
  if (path.size() < 5) return false;
  std::string ext = path.substr(path.size() - 5);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".urdf";
}

}  // namespace dhik::io
