#include "dhik/robot.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>

#include "analytic_model.hpp"
#include "checks.hpp"
#include "dhik/error.hpp"
#include "text.hpp"

namespace dhik {

const char* to_string(JointType type) noexcept { return type == JointType::revolute ? "revolute" : "prismatic"; }
const char* to_string(DhConvention convention) noexcept {
  return convention == DhConvention::standard ? "standard" : "modified";
}
const char* to_string(LengthUnit unit) noexcept { return unit == LengthUnit::mm ? "mm" : "m"; }
const char* to_string(AngleUnit unit) noexcept { return unit == AngleUnit::deg ? "deg" : "rad"; }
double Units::angle_to_si() const noexcept { return angle == AngleUnit::deg ? std::numbers::pi / 180.0 : 1.0; }

bool Robot::within_limits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance) const {
  detail::check_size("Robot::within_limits", "q", q.size(), joints_.size());
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const double v = q[static_cast<Eigen::Index>(i)];
    if (!std::isfinite(v)) return false;
    const auto& lim = joints_[i].limits;
    if (lim && (v < lim->lower - tolerance || v > lim->upper + tolerance)) return false;
  }
  return true;
}

Eigen::VectorXd Robot::mid_configuration() const {
  Eigen::VectorXd q;
  dhik::mid_configuration(*this, q);
  return q;
}

RobotBuilder& RobotBuilder::name(std::string name) {
  robot_.name_ = std::move(name);
  return *this;
}
RobotBuilder& RobotBuilder::source(std::string source) {
  robot_.source_ = std::move(source);
  return *this;
}
RobotBuilder& RobotBuilder::convention(DhConvention convention) {
  robot_.convention_ = convention;
  return *this;
}
RobotBuilder& RobotBuilder::units(Units units) {
  robot_.units_ = units;
  return *this;
}
RobotBuilder& RobotBuilder::base(const Transform& base) {
  robot_.base_ = base;
  return *this;
}
RobotBuilder& RobotBuilder::tool(const Transform& tool) {
  robot_.tool_ = tool;
  return *this;
}
RobotBuilder& RobotBuilder::add_joint(Joint joint) {
  robot_.joints_.push_back(std::move(joint));
  return *this;
}
RobotBuilder& RobotBuilder::add_revolute(const DhRow& dh, std::optional<JointLimits> limits, std::string name) {
  return add_joint(Joint{std::move(name), JointType::revolute, dh, limits});
}
RobotBuilder& RobotBuilder::add_prismatic(const DhRow& dh, JointLimits limits, std::string name) {
  return add_joint(Joint{std::move(name), JointType::prismatic, dh, limits});
}

namespace {

constexpr double kMaxLength = kMaxRobotLength;  // m
constexpr double kMaxAngle = kMaxRobotAngle;    // rad

[[noreturn]] void fail(std::optional<int> joint, const std::string& field, double value, const std::string& what) {
  throw Error(ErrorContext{{}, {}, joint, field, fmt::format("{}", value)}, what);
}

void check_length(std::optional<int> joint, const std::string& field, double v) {
  if (!std::isfinite(v)) fail(joint, field, v, "must be a finite number");
  if (std::abs(v) > kMaxLength) fail(joint, field, v, fmt::format("is beyond {} m in absolute value", kMaxLength));
}

void check_angle(std::optional<int> joint, const std::string& field, double v) {
  if (!std::isfinite(v)) fail(joint, field, v, "must be a finite number");
  if (std::abs(v) > kMaxAngle) fail(joint, field, v, fmt::format("is beyond {} rad in absolute value", kMaxAngle));
}

void check_transform(const std::string& field, const Transform& t) {
  const auto& m = t.matrix();
  for (Eigen::Index i = 0; i < 3; ++i)
    for (Eigen::Index j = 0; j < 4; ++j)
      if (!std::isfinite(m(i, j))) fail(std::nullopt, field, m(i, j), "must hold finite numbers");
  for (Eigen::Index i = 0; i < 3; ++i) check_length(std::nullopt, field, t.translation()[i]);
  const double orth = (t.linear().transpose() * t.linear() - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-6 || t.linear().determinant() < 0)
    fail(std::nullopt, field, orth, "rotation is not a proper rotation matrix");
}

bool is_identity(const Transform& t) { return t.isApprox(Transform::Identity(), 1e-15); }

/// FNV-1a over the bytes of the values the kinematics depend on.
class Fingerprint {
 public:
  void add(double v) {
    if (v == 0.0) v = 0.0;  // -0 and +0 are the same robot
    unsigned char bytes[sizeof(double)];
    std::memcpy(bytes, &v, sizeof v);
    for (const unsigned char b : bytes) {
      h_ ^= b;
      h_ *= 0x100000001b3ull;
    }
  }
  void add(const Transform& t) {
    for (Eigen::Index i = 0; i < 3; ++i)
      for (Eigen::Index j = 0; j < 4; ++j) add(t.matrix()(i, j));
  }
  [[nodiscard]] std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

}  // namespace

Robot RobotBuilder::build() const {
  Robot r = robot_;
  if (r.joints_.empty())
    throw Error(ErrorContext{{}, {}, {}, "joints", "[]"}, "the chain is empty: a robot needs at least one joint");
  if (r.joints_.size() > kMaxJoints)
    throw Error(ErrorContext{{}, {}, {}, "joints", fmt::format("{} joints", r.joints_.size())},
                fmt::format("too many joints: at most {} are supported", kMaxJoints));
  if (r.name_.empty()) r.name_ = "robot";
  // Names are printed into JSON, SVG and HTML: valid UTF-8 only (a robot file's name: "\xff").
  if (!detail::valid_utf8(r.name_))
    throw Error(ErrorContext{{}, {}, {}, "name", detail::printable(r.name_)}, "is not valid UTF-8");
  if (!detail::valid_utf8(r.source_))
    throw Error(ErrorContext{{}, {}, {}, "source", detail::printable(r.source_)}, "is not valid UTF-8");
  check_transform("base", r.base_);
  check_transform("tool", r.tool_);

  struct Named {
    int joint;
    bool by_default;
  };
  std::map<std::string, Named> names;  // each name's first joint, and whether it was given
  double reach = r.base_.translation().norm() + r.tool_.translation().norm();
  for (std::size_t i = 0; i < r.joints_.size(); ++i) {
    Joint& j = r.joints_[i];
    const int idx = static_cast<int>(i) + 1;
    const bool by_default = j.name.empty();
    if (by_default) j.name = fmt::format("j{}", idx);
    if (!detail::valid_utf8(j.name))
      throw Error(ErrorContext{{}, {}, idx, "name", detail::printable(j.name)}, "is not valid UTF-8");
    // A clash with a default name says so: joint 2 without a name was blamed for the 'j2' that
    // joint 1 was given.
    if (const auto [it, fresh] = names.emplace(j.name, Named{idx, by_default}); !fresh) {
      const Named& first = it->second;
      throw Error(ErrorContext{{}, {}, idx, "name", j.name},
                  by_default ? fmt::format("duplicated joint name: joint {} has no name, and its default name is joint "
                                           "{}'s; name one of them",
                                           idx, first.joint)
                  : first.by_default
                      ? fmt::format("duplicated joint name: it is joint {}'s default name (joint {} has none); name "
                                    "one of them",
                                    first.joint, first.joint)
                      : fmt::format("duplicated joint name: joint {} has it too", first.joint));
    }
    check_length(idx, "a", j.dh.a);
    check_length(idx, "d", j.dh.d);
    check_angle(idx, "alpha", j.dh.alpha);
    check_angle(idx, "theta", j.dh.theta);
    if (j.limits) {
      const auto [lo, hi] = *j.limits;
      if (j.type == JointType::revolute) {
        check_angle(idx, "limits", lo);
        check_angle(idx, "limits", hi);
      } else {
        check_length(idx, "limits", lo);
        check_length(idx, "limits", hi);
      }
      if (lo > hi)
        throw Error(ErrorContext{{}, {}, idx, "limits", fmt::format("[{}, {}]", lo, hi)},
                    "lower limit is above the upper limit");
    } else if (j.type == JointType::prismatic) {
      throw Error(ErrorContext{{}, {}, idx, "limits", "none"},
                  "a prismatic joint needs limits (it cannot be continuous)");
    }
    double travel = 0.0;
    if (j.type == JointType::prismatic) travel = std::max(std::abs(j.limits->lower), std::abs(j.limits->upper));
    reach += std::abs(j.dh.a) + std::abs(j.dh.d) + travel;
  }
  r.reach_bound_ = reach;
  r.base_identity_ = is_identity(r.base_);
  r.tool_identity_ = is_identity(r.tool_);
  Fingerprint f;
  f.add(r.convention_ == DhConvention::standard ? 0.0 : 1.0);
  f.add(r.base_);
  f.add(r.tool_);
  for (const Joint& j : r.joints_) {
    f.add(j.type == JointType::revolute ? 0.0 : 1.0);
    for (const double v : {j.dh.a, j.dh.alpha, j.dh.d, j.dh.theta}) f.add(v);
    f.add(j.limits ? j.limits->lower : -INFINITY);
    f.add(j.limits ? j.limits->upper : INFINITY);
  }
  r.fingerprint_ = f.value();
  r.pre_.clear();
  for (const Joint& j : r.joints_) {
    const double ca = std::cos(j.dh.alpha), sa = std::sin(j.dh.alpha);
    constexpr double kExact = 1e-15;
    const std::uint8_t twist = std::abs(sa) <= kExact   ? (ca > 0 ? 1 : 4)
                               : std::abs(ca) <= kExact ? (sa > 0 ? 2 : 3)
                                                        : 0;
    r.pre_.push_back({ca, sa, j.dh.a, j.dh.d, j.dh.theta, j.type == JointType::revolute, twist});
  }
  r.closed_form_ = detail::analyse(r);  // the kinematic class, once, from the finished robot
  return r;
}

}  // namespace dhik
