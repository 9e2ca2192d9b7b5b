#pragma once
/// Rigid transforms and orientation conversions. SI units (metres, radians) throughout.
///
/// Orientation conventions, named by what they do:
///  - `abc`: Z-Y-X Euler angles (A, B, C): R = RotZ(A) * RotY(B) * RotX(C), the paper's and KUKA's.
///  - `rpy`: roll, pitch, yaw about the fixed x, y, z axes: R = RotZ(yaw) * RotY(pitch) * RotX(roll).
///    The same matrix as abc(yaw, pitch, roll); both are offered so that call sites say what they mean.
///  - quaternions are (w, x, y, z), unit, with w >= 0 when produced here.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dhik {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Transform = Eigen::Isometry3d;

/// Rotation from Z-Y-X Euler angles A, B, C (radians).
Eigen::Matrix3d rotation_from_abc(double a, double b, double c);
Eigen::Matrix3d rotation_from_abc(const Eigen::Vector3d& abc);
/// Z-Y-X Euler angles (A, B, C) of a rotation, B in [-pi/2, pi/2]. At B = +-pi/2 (gimbal lock)
/// C is set to 0 and A carries the whole rotation about z.
Eigen::Vector3d abc_from_rotation(const Eigen::Matrix3d& r);

/// Rotation from roll, pitch, yaw about the fixed x, y, z axes (radians).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);
/// (roll, pitch, yaw) of a rotation.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r);

/// Rotation from a quaternion (w, x, y, z); it is normalised first. The caller checks the norm.
Eigen::Matrix3d rotation_from_quaternion(double w, double x, double y, double z);
/// (w, x, y, z) of a rotation, w >= 0.
Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d& r);

/// A transform from a position and Z-Y-X Euler angles.
Transform transform_from_xyz_abc(const Eigen::Vector3d& xyz, const Eigen::Vector3d& abc);

/// Rotation angle of R (radians, in [0, pi]), computed robustly for angles near 0 and near pi.
double rotation_angle(const Eigen::Matrix3d& r);

/// The rotation vector (axis * angle) of R: the SO(3) logarithm.
Eigen::Vector3d log_so3(const Eigen::Matrix3d& r);

/// How far a reached pose is from a target.
struct PoseError {
  double position = 0.0;     ///< |p_reached - p_target| in metres
  double orientation = 0.0;  ///< rotation angle of R_target^T * R_reached, radians, in [0, pi]
};
PoseError pose_error(const Transform& target, const Transform& reached);

/// The 6-vector twist error [p_target - p; log(R_target * R^T)] in the base frame: the error that a
/// Jacobian expressed in the base frame maps joint steps onto.
Vector6 twist_error(const Transform& target, const Transform& reached);

/// The pose a fraction s in [0, 1] of the way from a to b: the position linearly, the orientation
/// by spherical linear interpolation (the shorter way round).
Transform interpolate(const Transform& a, const Transform& b, double s);

/// Wraps an angle to (-pi, pi].
double wrap_angle(double angle);

}  // namespace dhik
