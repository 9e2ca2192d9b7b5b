// A URDF serial chain -> an exact D-H table with a base and a tool transform.
//
// The algorithm, in the base link's frame at q = 0:
//  1. Each movable joint is a line (its origin, its axis direction; a prismatic joint's line may be
//     moved sideways freely, as only its direction moves anything).
//  2. Directions, pair by pair from the base: two axes within the angle tolerance of parallel or of
//     perpendicular are made exactly so, by turning the rest of the chain (every later axis and the
//     tip) about the later joint's origin. Everything downstream moves rigidly, so one rounded rpy
//     is one small correction and never spreads.
//  3. Common normals, pair by pair: a prismatic axis is first placed to meet its neighbours
//     (coincident with a parallel one, else through both when it can, else through the previous
//     one). Two axes closer than the length tolerance are made to meet (or coincide) by a shift of
//     the rest of the chain. Then the normal's direction x_k (sign chosen so that the angle theta_k
//     from the previous normal lies in (-90, 90] deg), its feet P_k on axis k and Q_k on axis k+1:
//     skew: the closest points; meeting: the intersection, x_k along the cross product; parallel: the
//     foot P_k is where the previous normal met axis k, so d_k = 0 (D-H leaves d free); coincident:
//     x_k = x_{k-1}, no offset at all. theta_k within the angle tolerance of a quarter turn and d_k
//     within the length tolerance of 0 are snapped by turning or shifting the rest of the chain about
//     or along axis k. A normal whose feet lie farther than max_offset from their joints (nearly
//     parallel axes that were not snapped) is refused, naming the two joints.
//  4. Frames: standard frame k sits at Q_k with z along axis k+1 and x = x_k; modified frame k at P_k
//     with z along axis k. Frame 0 lies on axis 1 at the foot of the base link's origin, its x the
//     base x (or y, for an axis near x) made perpendicular to the axis; the last standard frame sits
//     on the last axis level with the tip (d_n takes the tip's offset along it), the last modified
//     frame where the last normal meets the last axis; both keep x_{n-1} (theta_n = 0).
//  5. Rows from F_{k-1}^-1 F_k, base = F_0, tool = F_n^-1 tip; base and tool within the tolerances of
//     a quarter-turn rotation and of zero offsets are snapped too.
//  6. FK of the D-H robot against the URDF chain at q = 0 and 1000 random q: the residual. Without
//     snapping the tolerances are round-off (1e-13), and a residual above 1e-12 is refused.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dhik/error.hpp"
#include "dhik/kinematics.hpp"
#include "dhik/pose.hpp"
#include "dhik/random.hpp"
#include "urdf_chain.hpp"

namespace dhik::detail {

Transform chain_fk(const SerialChain& chain, const Eigen::VectorXd& q) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    const ChainJoint& j = chain.joints[i];
    const double qi = q[static_cast<Eigen::Index>(i)];
    Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
    if (j.type == JointType::revolute)
      motion.topLeftCorner<3, 3>() = Eigen::AngleAxisd(qi, j.axis).toRotationMatrix();
    else
      motion.topRightCorner<3, 1>() = j.axis * qi;
    t = t * j.before.matrix() * motion;
  }
  Transform out;
  out.matrix() = t * chain.after.matrix();
  return out;
}

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kQuarter = kPi / 2;
// Round-off: deviations below these are cleaned silently in both modes (a chain of rpy products
// carries a few 1e-16; 1e-13 leaves a wide margin and is still far below what FK can resolve).
constexpr double kRoundOffAngle = 1e-13;
constexpr double kRoundOffLength = 1e-13;  // per metre of chain
// Without snapping, FK must agree to this (m per metre of chain, rad).
constexpr double kExact = 1e-12;

Transform rotation_about(const Eigen::Vector3d& pivot, const Eigen::Matrix3d& r) {
  Transform m = Transform::Identity();
  m.linear() = r;
  m.translation() = pivot - r * pivot;
  return m;
}

Transform translation(const Eigen::Vector3d& v) {
  Transform m = Transform::Identity();
  m.translation() = v;
  return m;
}

/// Signed angle from u to v about the unit axis n (u and v perpendicular to n), in (-pi, pi].
double signed_angle(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& n) {
  const double a = std::atan2(u.cross(v).dot(n), u.dot(v));
  return a == -kPi ? kPi : a;
}

/// The multiple of a quarter turn nearest to an angle.
double nearest_quarter(double angle) { return std::round(angle / kQuarter) * kQuarter; }

/// A frame from its x and z axes (z unit; x made perpendicular to it) and its origin.
Transform frame(Eigen::Vector3d x, const Eigen::Vector3d& z, const Eigen::Vector3d& origin) {
  x = (x - x.dot(z) * z).normalized();
  Transform f = Transform::Identity();
  f.linear().col(0) = x;
  f.linear().col(1) = z.cross(x);
  f.linear().col(2) = z;
  f.translation() = origin;
  return f;
}

/// The D-H row of a relative transform, and how far the transform is from that row's form.
struct RowFit {
  DhRow row;
  double misfit = 0.0;
};

Eigen::Matrix4d rot_x(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d rot_z(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}
Eigen::Matrix4d trans(double x, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 3) = x;
  m(2, 3) = z;
  return m;
}

RowFit fit_row(const Transform& t, DhConvention convention) {
  const Eigen::Matrix3d& r = t.linear();
  const Eigen::Vector3d p = t.translation();
  RowFit f;
  Eigen::Matrix4d rebuilt;
  if (convention == DhConvention::standard) {  // RotZ(theta) TransZ(d) TransX(a) RotX(alpha)
    f.row.theta = std::atan2(r(1, 0), r(0, 0));
    f.row.alpha = std::atan2(r(2, 1), r(2, 2));
    f.row.d = p.z();
    f.row.a = p.x() * std::cos(f.row.theta) + p.y() * std::sin(f.row.theta);
    rebuilt = rot_z(f.row.theta) * trans(0, f.row.d) * trans(f.row.a, 0) * rot_x(f.row.alpha);
  } else {  // RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
    f.row.alpha = std::atan2(-r(1, 2), r(2, 2));
    f.row.theta = std::atan2(-r(0, 1), r(0, 0));
    f.row.a = p.x();
    f.row.d = -std::sin(f.row.alpha) * p.y() + std::cos(f.row.alpha) * p.z();
    rebuilt = rot_x(f.row.alpha) * trans(f.row.a, 0) * rot_z(f.row.theta) * trans(0, f.row.d);
  }
  f.misfit = (rebuilt - t.matrix()).topRows<3>().cwiseAbs().maxCoeff();
  return f;
}

class Converter {
 public:
  Converter(const SerialChain& chain, const io::UrdfOptions& options) : chain_(chain), opt_(options) {
    check_options();
    const std::size_t n = chain.joints.size();
    Transform t = Transform::Identity();
    double length = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      t = t * chain.joints[i].before;
      length += chain.joints[i].before.translation().norm();
      point_.push_back(t.translation());
      center_.push_back(t.translation());
      dir_.push_back((t.linear() * chain.joints[i].axis).normalized());
    }
    tip_ = t * chain.after;
    length += chain.after.translation().norm();
    length_ = length;
    scale_ = std::max(1.0, length);
    round_off_length_ = kRoundOffLength * scale_;
    tol_angle_ = opt_.snap ? std::max(opt_.snap_angle, kRoundOffAngle) : kRoundOffAngle;
    tol_length_ = opt_.snap ? std::max(opt_.snap_length, round_off_length_) : round_off_length_;
    max_offset_ = opt_.max_offset > 0 ? opt_.max_offset : std::max(10.0, 10.0 * length);
  }

  io::UrdfImport run() {
    snap_directions();
    build_normals();
    io::UrdfImport out{build_robot(), {}, {}, {}, 0.0, 0.0, notes_};
    measure(out);
    return out;
  }

 private:
  [[noreturn]] void fail(std::optional<std::size_t> joint, const std::string& field, const std::string& value,
                         const std::string& what) const {
    std::optional<int> line;
    if (joint) line = chain_.joints[*joint].line;
    throw Error(ErrorContext{chain_.file, line, {}, field, value}, what);
  }

  void check_options() const {
    auto check = [&](const char* field, double v, double hi) {
      if (!std::isfinite(v) || v < 0 || v > hi)
        throw Error(ErrorContext{chain_.file, {}, {}, field, fmt::format("{}", v)},
                    fmt::format("must be a number in [0, {}]", hi));
    };
    check("snap_angle", opt_.snap_angle, 0.1);
    check("snap_length", opt_.snap_length, 0.1);
    check("max_offset", opt_.max_offset, 1e4);
  }

  const std::string& name(std::size_t j) const { return chain_.joints[j].name; }
  bool prismatic(std::size_t j) const { return chain_.joints[j].type == JointType::prismatic; }

  /// Moves joints from..n-1 and the tip rigidly by m: the chain from joint `from` on is corrected.
  void move(std::size_t from, const Transform& m) {
    for (std::size_t j = from; j < dir_.size(); ++j) {
      point_[j] = m * point_[j];
      center_[j] = m * center_[j];
      dir_[j] = (m.linear() * dir_[j]).normalized();
    }
    tip_ = m * tip_;
  }

  /// An angle (rad) or a length (m) in the robot's units, with the unit: the notes' numbers.
  [[nodiscard]] std::string angle_text(double rad) const {
    return fmt::format("{:.3g} {}", rad / opt_.units.angle_to_si(), to_string(opt_.units.angle));
  }
  [[nodiscard]] std::string length_text(double m) const {
    return fmt::format("{:.3g} {}", m / opt_.units.length_to_si(), to_string(opt_.units.length));
  }

  void note(double deviation, double round_off, std::string what) {
    if (deviation > round_off) notes_.push_back(std::move(what));
  }

  // Step 2: parallel and perpendicular directions.
  void snap_directions() {
    for (std::size_t j = 0; j + 1 < dir_.size(); ++j) {
      const Eigen::Vector3d a = dir_[j], b = dir_[j + 1];
      const double s = a.cross(b).norm(), c = a.dot(b);
      const double angle = std::atan2(s, c);
      const double off_parallel = std::min(angle, kPi - angle);
      if (off_parallel <= tol_angle_) {
        const Eigen::Vector3d target = c >= 0 ? a : Eigen::Vector3d(-a);
        if (s > 0) {
          move(j + 1, rotation_about(center_[j + 1], Eigen::Quaterniond::FromTwoVectors(b, target).toRotationMatrix()));
          note(off_parallel, kRoundOffAngle,
               fmt::format("{} -> {}: axes {} from parallel, made parallel", name(j), name(j + 1),
                           angle_text(off_parallel)));
        }
        dir_[j + 1] = target;
      } else if (std::abs(angle - kQuarter) <= tol_angle_ && angle != kQuarter) {
        const Eigen::Vector3d axis = a.cross(b) / s;
        move(j + 1, rotation_about(center_[j + 1], Eigen::AngleAxisd(kQuarter - angle, axis).toRotationMatrix()));
        dir_[j + 1] = (dir_[j + 1] - dir_[j + 1].dot(a) * a).normalized();
        note(std::abs(angle - kQuarter), kRoundOffAngle,
             fmt::format("{} -> {}: axes {} from perpendicular, made perpendicular", name(j), name(j + 1),
                         angle_text(std::abs(angle - kQuarter))));
      }
    }
  }

  static Eigen::Vector3d across(const Eigen::Vector3d& v, const Eigen::Vector3d& u) { return v - v.dot(u) * u; }

  /// Places prismatic joint j's line (its direction stays): on a parallel next (revolute) axis, the
  /// one it carries; else on a parallel previous axis; else through the previous and the next axis
  /// where one line meets both, else through the previous axis, else through the next; alone, the
  /// first joint passes through frame 0's anchor.
  void place_prismatic(std::size_t j) {
    const Eigen::Vector3d u = dir_[j];
    const double axial = center_[j].dot(u);
    const bool has_prev = j > 0;
    const bool has_next = j + 1 < dir_.size() && !prismatic(j + 1);
    auto parallel_to_u = [&](std::size_t k) { return dir_[k].cross(u).norm() <= 1e-15; };
    // Lines projected on the plane through the origin perpendicular to u.
    auto proj_point = [&](std::size_t k) { return across(point_[k], u); };
    auto proj_dir = [&](std::size_t k) { return across(dir_[k], u).normalized(); };
    auto nearest_on = [&](std::size_t k, const Eigen::Vector3d& to) {
      const Eigen::Vector3d p = proj_point(k), d = proj_dir(k);
      return Eigen::Vector3d(p + (to - p).dot(d) * d);
    };
    Eigen::Vector3d chosen = across(j == 0 ? chain_.anchor.translation() : center_[j], u);
    if (has_next && parallel_to_u(j + 1)) {
      chosen = proj_point(j + 1);
    } else if (has_prev && parallel_to_u(j - 1)) {
      chosen = proj_point(j - 1);
    } else if (has_prev) {
      chosen = nearest_on(j - 1, across(center_[j], u));
      if (has_next) {
        const Eigen::Vector3d pa = proj_point(j - 1), da = proj_dir(j - 1), pb = proj_point(j + 1),
                              db = proj_dir(j + 1);
        const double den = da.cross(db).dot(u);
        if (std::abs(den) > 1e-9) {
          const double s = (pb - pa).cross(db).dot(u) / den;
          const Eigen::Vector3d meet = pa + s * da;
          if ((meet - across(center_[j], u)).norm() <= length_) chosen = meet;  // not a far one
        }
      }
    } else if (has_next) {
      chosen = nearest_on(j + 1, chosen);
    }
    point_[j] = chosen + axial * u;
    center_[j] = point_[j];
  }

  // Steps 3 and 4's geometry: frame 0, the common normals, the last frame's origin.
  void build_normals() {
    const std::size_t n = dir_.size();
    if (prismatic(0)) place_prismatic(0);
    const Transform& anchor = chain_.anchor;
    x0_ = across(anchor.linear().col(0), dir_[0]);
    if (x0_.norm() < 0.1) x0_ = across(anchor.linear().col(1), dir_[0]);
    x0_.normalize();
    o0_ = point_[0] + (anchor.translation() - point_[0]).dot(dir_[0]) * dir_[0];
    x_.assign(n, Eigen::Vector3d::Zero());
    p_.assign(n, Eigen::Vector3d::Zero());
    q_.assign(n, Eigen::Vector3d::Zero());
    for (std::size_t j = 0; j + 1 < n; ++j) {
      if (prismatic(j + 1)) place_prismatic(j + 1);
      normal(j);
    }
    const Eigen::Vector3d& foot = n > 1 ? q_[n - 2] : o0_;
    double d_last = (tip_.translation() - foot).dot(dir_[n - 1]);
    if (std::abs(d_last) <= tol_length_) d_last = 0.0;  // a free choice: the tool takes it exactly
    on_ = foot + d_last * dir_[n - 1];
  }

  /// The common normal of axes j and j+1 (0-based), with the snapping of step 3.
  void normal(std::size_t j) {
    const Eigen::Vector3d a = dir_[j], b = dir_[j + 1];
    const Eigen::Vector3d prev_foot = j == 0 ? o0_ : q_[j - 1];
    const Eigen::Vector3d prev_x = j == 0 ? x0_ : x_[j - 1];
    // A shift of axis j+1 and what follows it; a prismatic axis alone moves (its line is free).
    auto shift = [&](const Eigen::Vector3d& v) {
      if (prismatic(j + 1)) {
        point_[j + 1] += v;
        center_[j + 1] += v;
      } else {
        move(j + 1, translation(v));
      }
    };
    Eigen::Vector3d x, p, q;
    if (a.cross(b).norm() <= 1e-15) {  // parallel (made exactly so in step 2)
      Eigen::Vector3d w = across(point_[j + 1] - prev_foot, a);
      const double rho = w.norm();
      if (rho <= tol_length_) {
        if (rho > 0) shift(-w);
        note(rho, round_off_length_,
             fmt::format("{} -> {}: parallel axes {} apart, made coincident", name(j), name(j + 1), length_text(rho)));
        x = prev_x;
        p = q = prev_foot;
      } else {
        x = w / rho;
        p = prev_foot;
        q = prev_foot + w;
      }
    } else {
      // The feet and the normal's direction from cross products: for nearly parallel axes
      // 1 - (a.b)^2 cancels, and the feet lie far off, where the short difference q - p would carry
      // their round-off into x.
      const Eigen::Vector3d w = point_[j + 1] - point_[j], n = a.cross(b);
      const double nn = n.squaredNorm(), ab = a.dot(b);
      p = point_[j] + (w.cross(b).dot(n) / nn) * a;
      q = point_[j + 1] + (w.cross(a).dot(n) / nn) * b;
      x = n.normalized();
      double dist = (q - p).dot(x);
      if (dist < 0) {
        x = -x;
        dist = -dist;
      }
      if (dist <= tol_length_) {
        if (dist > 0) shift(p - q);
        note(dist, round_off_length_,
             fmt::format("{} -> {}: axes {} from meeting, made to meet", name(j), name(j + 1), length_text(dist)));
        dist = 0;
      }
      q = p + dist * x;
      const double far = std::max((p - center_[j]).norm(), (q - center_[j + 1]).norm());
      if (far > max_offset_) {
        const double angle = std::atan2(a.cross(b).norm(), ab);
        fail(j + 1, "axis", fmt::format("{:.3g} rad from parallel", std::min(angle, kPi - angle)),
             fmt::format("joints '{}' (line {}) and '{}' (line {}): their axes are {:.3g} rad from parallel, more than "
                         "the snapping tolerance ({:g} rad){}, and an exact D-H table would put their common normal "
                         "{:.3g} m from the joints (the limit is {:.3g} m); snap with a larger angle tolerance or "
                         "correct the URDF",
                         name(j), chain_.joints[j].line, name(j + 1), chain_.joints[j + 1].line,
                         std::min(angle, kPi - angle), opt_.snap ? opt_.snap_angle : 0.0,
                         opt_.snap ? "" : " (snapping is off)", far, max_offset_));
      }
    }
    x = across(x, a).normalized();
    // The sign of x: theta_j in (-90, 90] deg.
    double theta = signed_angle(prev_x, x, a);
    if (theta > kQuarter + 1e-12 || theta <= -kQuarter + 1e-12) {
      x = -x;
      theta = signed_angle(prev_x, x, a);
    }
    // theta within the tolerance of a quarter turn: turn the rest of the chain about axis j.
    const double dtheta = nearest_quarter(theta) - theta;
    if (dtheta != 0 && std::abs(dtheta) <= tol_angle_) {
      const Eigen::Matrix3d r = Eigen::AngleAxisd(dtheta, a).toRotationMatrix();
      move(j + 1, rotation_about(p, r));
      x = across(r * x, a).normalized();
      q = p + r * (q - p);
      note(std::abs(dtheta), kRoundOffAngle,
           fmt::format("{}: theta offset {} from {:g} {}, snapped", name(j), angle_text(std::abs(dtheta)),
                       nearest_quarter(theta) / opt_.units.angle_to_si() + 0.0, to_string(opt_.units.angle)));
    }
    // d within the tolerance of 0: shift the rest of the chain along axis j.
    const double d = (p - prev_foot).dot(a);
    if (d != 0 && std::abs(d) <= tol_length_) {
      move(j + 1, translation(-d * a));
      p -= d * a;
      q -= d * a;
      note(std::abs(d), round_off_length_,
           fmt::format("{}: offset d {} from 0, snapped", name(j), length_text(std::abs(d))));
    }
    x_[j] = x;
    p_[j] = p;
    q_[j] = q;
  }

  /// Snaps a base or tool transform: offsets within the length tolerance of 0, a rotation within the
  /// angle tolerance of a quarter-turn rotation.
  Transform clean(Transform t, const char* what) {
    for (Eigen::Index i = 0; i < 3; ++i) {
      const double v = t.translation()[i];
      if (v != 0 && std::abs(v) <= tol_length_) {
        t.translation()[i] = 0.0;
        note(std::abs(v), round_off_length_,
             fmt::format("{}: offset {} from 0, snapped", what, length_text(std::abs(v))));
      }
      t.translation()[i] = clean_length(t.translation()[i]);
    }
    Eigen::Matrix3d p = Eigen::Matrix3d::Zero();
    for (Eigen::Index c = 0; c < 3; ++c) {
      Eigen::Index r = 0;
      t.linear().col(c).cwiseAbs().maxCoeff(&r);
      p(r, c) = t.linear()(r, c) > 0 ? 1.0 : -1.0;
    }
    if ((p.transpose() * p - Eigen::Matrix3d::Identity()).norm() < 1e-9 && p.determinant() > 0) {
      const double off = rotation_angle(p.transpose() * t.linear());
      if (off != 0 && off <= tol_angle_) {
        t.linear() = p;
        note(off, kRoundOffAngle,
             fmt::format("{}: rotation {} from a quarter-turn one, snapped", what, angle_text(off)));
      }
    }
    // Round-off dust in the Z-Y-X angles (5e-15 where a rotation about one axis was meant).
    Eigen::Vector3d abc = abc_from_rotation(t.linear());
    for (Eigen::Index i = 0; i < 3; ++i) abc[i] = clean_angle(abc[i]);
    const Eigen::Matrix3d tidy = rotation_from_abc(abc);
    if (rotation_angle(tidy.transpose() * t.linear()) <= kRoundOffAngle) t.linear() = tidy;
    return t;
  }

  /// Lengths: round-off dust to 0, and a value within 4 ulps of a whole number of nanometres to it
  /// (0.3999999999999999 -> 0.4), so that tables read as they were written.
  double clean_length(double v) const {
    if (std::abs(v) <= 0.1 * round_off_length_) return 0.0;
    const double r = std::round(v * 1e9) / 1e9;
    const double ulp = std::nextafter(std::abs(v), INFINITY) - std::abs(v);
    return std::abs(r - v) <= 4 * ulp ? r : v;
  }
  static double clean_angle(double v) {
    const double q = nearest_quarter(v);
    double out = std::abs(v - q) <= 1e-14 ? q : v;
    if (out <= -kPi) out = kPi;
    return out == 0.0 ? 0.0 : out;  // no -0
  }

  // Steps 4 and 5.
  Robot build_robot() {
    const std::size_t n = dir_.size();
    const bool standard = opt_.convention == DhConvention::standard;
    std::vector<Transform> frames;
    frames.push_back(frame(x0_, dir_[0], o0_));
    for (std::size_t k = 1; k < n; ++k)
      frames.push_back(standard ? frame(x_[k - 1], dir_[k], q_[k - 1]) : frame(x_[k - 1], dir_[k - 1], p_[k - 1]));
    const Eigen::Vector3d& last_x = n > 1 ? x_[n - 2] : x0_;
    frames.push_back(standard ? frame(last_x, dir_[n - 1], on_) : frame(last_x, dir_[n - 1], n > 1 ? q_[n - 2] : o0_));
    RobotBuilder b;
    b.name(chain_.name).source(chain_.source).convention(opt_.convention).units(opt_.units);
    b.base(clean(frames[0], "base"));
    b.tool(clean(frames[n].inverse(Eigen::Isometry) * tip_, "tool"));
    for (std::size_t k = 1; k <= n; ++k) {
      const RowFit f = fit_row(frames[k - 1].inverse(Eigen::Isometry) * frames[k], opt_.convention);
      if (!(f.misfit <= 1e-9 * scale_))  // the frames are built to fit: only a bug gets here
        fail(k - 1, "joint", name(k - 1), fmt::format("internal error: D-H row {} misfit {:.3g}", k, f.misfit));
      const ChainJoint& cj = chain_.joints[k - 1];
      Joint j;
      j.name = cj.name;
      j.type = cj.type;
      j.limits = cj.limits;
      j.dh = {clean_length(f.row.a), clean_angle(f.row.alpha), clean_length(f.row.d), clean_angle(f.row.theta)};
      b.add_joint(j);
    }
    try {
      return b.build();
    } catch (const Error& e) {
      std::optional<int> line;
      if (e.context().joint && *e.context().joint >= 1 && static_cast<std::size_t>(*e.context().joint) <= n)
        line = chain_.joints[static_cast<std::size_t>(*e.context().joint - 1)].line;
      throw e.with_location(chain_.file, line);
    }
  }

  // Step 6.
  void measure(io::UrdfImport& out) const {
    const Robot& robot = out.robot;
    Rng rng(0x75726466);  // "urdf"
    Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.dof()));
    for (int i = 0; i <= 1000; ++i) {
      if (i > 0) random_configuration(robot, rng, q);
      const Transform a = chain_fk(chain_, q), b = fk(robot, q);
      out.residual_position = std::max(out.residual_position, (a.translation() - b.translation()).norm());
      out.residual_orientation =
          std::max(out.residual_orientation, rotation_angle(a.linear().transpose() * b.linear()));
    }
    if (!(out.residual_position <= kExact * scale_ && out.residual_orientation <= kExact) && !opt_.snap)
      throw Error(ErrorContext{chain_.file, {}, {}, "chain", chain_.source},
                  fmt::format("the D-H table misses the URDF chain by {:.3g} m and {:.3g} rad, more than round-off "
                              "({:g} m, {:g} rad): the conversion is not exact",
                              out.residual_position, out.residual_orientation, kExact * scale_, kExact));
    if (!std::isfinite(out.residual_position) || !std::isfinite(out.residual_orientation))
      throw Error(ErrorContext{chain_.file, {}, {}, "chain", chain_.source}, "the chain's FK is not finite");
  }

  const SerialChain& chain_;
  io::UrdfOptions opt_;
  std::vector<Eigen::Vector3d> point_, center_, dir_;  // per joint: a point on the axis, the URDF origin, direction
  Transform tip_ = Transform::Identity();
  double length_ = 0.0, scale_ = 1.0, round_off_length_ = kRoundOffLength;
  double tol_angle_ = 0, tol_length_ = 0, max_offset_ = 0;
  Eigen::Vector3d x0_, o0_, on_;
  std::vector<Eigen::Vector3d> x_, p_, q_;  // per pair j, j+1: the normal's direction, feet on j and on j+1
  std::vector<std::string> notes_;
};

}  // namespace

io::UrdfImport chain_to_dh(const SerialChain& chain, const io::UrdfOptions& options) {
  if (chain.joints.empty())
    throw Error(ErrorContext{chain.file, {}, {}, "chain", chain.source}, "the chain has no movable joint");
  return Converter(chain, options).run();
}

}  // namespace dhik::detail
