#include "dhik/pose.hpp"

#include <cmath>
#include <numbers>

namespace dhik {

Eigen::Matrix3d rotation_from_abc(double a, double b, double c) {
  const double ca = std::cos(a), sa = std::sin(a);
  const double cb = std::cos(b), sb = std::sin(b);
  const double cc = std::cos(c), sc = std::sin(c);
  Eigen::Matrix3d r;
  r << ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc,  //
      sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc,   //
      -sb, cb * sc, cb * cc;
  return r;
}

Eigen::Matrix3d rotation_from_abc(const Eigen::Vector3d& abc) { return rotation_from_abc(abc[0], abc[1], abc[2]); }

Eigen::Vector3d abc_from_rotation(const Eigen::Matrix3d& r) {
  const double cb = std::hypot(r(0, 0), r(1, 0));
  const double b = std::atan2(-r(2, 0), cb);
  if (cb < 1e-12) {  // gimbal lock: only A + C (or A - C) is defined; put it all in A
    return {std::atan2(-r(0, 1), r(1, 1)), b, 0.0};
  }
  return {std::atan2(r(1, 0), r(0, 0)), b, std::atan2(r(2, 1), r(2, 2))};
}

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) { return rotation_from_abc(yaw, pitch, roll); }

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d abc = abc_from_rotation(r);
  return {abc[2], abc[1], abc[0]};
}

Eigen::Matrix3d rotation_from_quaternion(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
}

Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {q.w(), q.x(), q.y(), q.z()};
}

Transform transform_from_xyz_abc(const Eigen::Vector3d& xyz, const Eigen::Vector3d& abc) {
  Transform t = Transform::Identity();
  t.linear() = rotation_from_abc(abc);
  t.translation() = xyz;
  return t;
}

double rotation_angle(const Eigen::Matrix3d& r) {
  // atan2(|sin|, cos) is accurate over the whole range, unlike acos((tr - 1) / 2) near 0 and pi.
  const Eigen::Vector3d s(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  const double sin2 = s.norm();         // 2 sin(angle)
  const double cos2 = r.trace() - 1.0;  // 2 cos(angle)
  return std::atan2(sin2, cos2);
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d s(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  const double sin2 = s.norm();
  const double cos2 = r.trace() - 1.0;
  const double angle = std::atan2(sin2, cos2);
  if (angle < 1e-6) {
    // angle / (2 sin angle) = 1/2 + angle^2 / 12 + O(angle^4)
    return (0.5 + angle * angle / 12.0) * s;
  }
  if (angle < std::numbers::pi - 1e-6) {
    return (angle / sin2) * s;
  }
  // Near pi the skew part vanishes: take the axis from the symmetric part, sign from the skew part.
  const Eigen::AngleAxisd aa(r);
  Eigen::Vector3d axis = aa.axis();
  if (axis.dot(s) < 0) axis = -axis;
  return aa.angle() * axis;
}

PoseError pose_error(const Transform& target, const Transform& reached) {
  return {(reached.translation() - target.translation()).stableNorm(),
          rotation_angle(target.linear().transpose() * reached.linear())};
}

Vector6 twist_error(const Transform& target, const Transform& reached) {
  Vector6 e;
  e.head<3>() = target.translation() - reached.translation();
  e.tail<3>() = log_so3(target.linear() * reached.linear().transpose());
  return e;
}

double wrap_angle(double angle) {
  if (angle > -std::numbers::pi && angle <= std::numbers::pi) return angle;
  double w = std::remainder(angle, 2.0 * std::numbers::pi);  // in [-pi, pi]
  if (w <= -std::numbers::pi) w += 2.0 * std::numbers::pi;
  return w;
}

Transform interpolate(const Transform& a, const Transform& b, double s) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Transform t = Transform::Identity();
  t.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  t.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return t;
}

}  // namespace dhik
