#include "dhik/geometry.hpp"

#include <cmath>

#include "dhik/kinematics.hpp"

namespace dhik {

const char* to_string(AxisRelation relation) noexcept {
  switch (relation) {
    case AxisRelation::coincident:
      return "coincident";
    case AxisRelation::parallel:
      return "parallel";
    case AxisRelation::intersecting:
      return "intersecting";
    case AxisRelation::skew:
      return "skew";
  }
  return "unknown";
}

std::vector<Line> joint_axes(const Robot& robot) {
  return joint_axes(robot, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.dof())));
}

std::vector<Line> joint_axes(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q) {
  Workspace ws(robot);
  fk_frames(robot, q, ws);
  // Standard D-H: joint i moves about z of frame i-1; modified: about z of frame i.
  const std::size_t offset = robot.convention() == DhConvention::standard ? 0 : 1;
  std::vector<Line> axes;
  axes.reserve(robot.dof());
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const Transform& f = ws.frames()[i + offset];
    axes.push_back({f.translation(), f.linear().col(2).normalized()});
  }
  return axes;
}

AxisPair relate(const Line& a, const Line& b, double angle_tolerance, double length_tolerance) {
  AxisPair out;
  const Eigen::Vector3d cross = a.direction.cross(b.direction);
  const double s = cross.norm();
  out.angle = std::atan2(s, a.direction.dot(b.direction));
  const Eigen::Vector3d w = b.point - a.point;
  if (s <= angle_tolerance) {  // parallel: the distance between the lines, measured across a
    const Eigen::Vector3d across = w - a.direction * w.dot(a.direction);
    out.distance = across.norm();
    out.on_a = a.point;
    out.on_b = a.point + across;
    out.relation = out.distance <= length_tolerance ? AxisRelation::coincident : AxisRelation::parallel;
    return out;
  }
  // Closest points: a.point + t a.dir and b.point + u b.dir with the joining vector normal to both,
  // from cross products (1 - (a.b)^2 would cancel for nearly parallel lines).
  const double t = w.cross(b.direction).dot(cross) / (s * s);
  const double u = w.cross(a.direction).dot(cross) / (s * s);
  out.on_a = a.point + t * a.direction;
  out.on_b = b.point + u * b.direction;
  out.distance = std::abs(w.dot(cross)) / s;
  out.relation = out.distance <= length_tolerance ? AxisRelation::intersecting : AxisRelation::skew;
  return out;
}

}  // namespace dhik
