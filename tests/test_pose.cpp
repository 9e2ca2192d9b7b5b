#include <gtest/gtest.h>

#include "dhik/pose.hpp"
#include "dhik/random.hpp"
#include "test_support.hpp"

using namespace dhik;

namespace {
Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
}  // namespace

TEST(Pose, AbcIsRotZRotYRotX) {
  const double a = 0.3, b = -1.1, c = 2.5;
  EXPECT_TRUE(rotation_from_abc(a, b, c).isApprox(rz(a) * ry(b) * rx(c), 1e-14));
  // A 90 deg yaw sends x to y.
  EXPECT_TRUE((rotation_from_abc(M_PI / 2, 0, 0) * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-14));
}

TEST(Pose, AbcRoundTripAwayFromGimbalLock) {
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d abc(rng.uniform(-M_PI, M_PI), rng.uniform(-1.5, 1.5), rng.uniform(-M_PI, M_PI));
    EXPECT_TRUE(abc_from_rotation(rotation_from_abc(abc)).isApprox(abc, 1e-9)) << abc.transpose();
  }
}

TEST(Pose, AbcAtGimbalLockKeepsTheRotation) {
  const Eigen::Matrix3d r = rotation_from_abc(0.4, M_PI / 2, 0.7);
  const Eigen::Vector3d abc = abc_from_rotation(r);
  EXPECT_NEAR(abc[1], M_PI / 2, 1e-9);
  EXPECT_EQ(abc[2], 0.0);
  EXPECT_TRUE(rotation_from_abc(abc).isApprox(r, 1e-9));
}

TEST(Pose, RpyIsFixedAxesXThenYThenZ) {
  const double roll = 0.2, pitch = 0.5, yaw = -0.9;
  EXPECT_TRUE(rotation_from_rpy(roll, pitch, yaw).isApprox(rz(yaw) * ry(pitch) * rx(roll), 1e-14));
  EXPECT_TRUE(
      rpy_from_rotation(rotation_from_rpy(roll, pitch, yaw)).isApprox(Eigen::Vector3d(roll, pitch, yaw), 1e-12));
}

TEST(Pose, QuaternionRoundTripAndSign) {
  const Eigen::Matrix3d r = rotation_from_abc(1.0, 0.2, -2.0);
  const Eigen::Vector4d q = quaternion_from_rotation(r);
  EXPECT_GE(q[0], 0.0);
  EXPECT_NEAR(q.norm(), 1.0, 1e-14);
  EXPECT_TRUE(rotation_from_quaternion(q[0], q[1], q[2], q[3]).isApprox(r, 1e-13));
  // 180 deg about z: (0, 0, 0, 1).
  const Eigen::Vector4d half = quaternion_from_rotation(rz(M_PI));
  EXPECT_NEAR(std::abs(half[3]), 1.0, 1e-14);
}

TEST(Pose, RotationAngleIsAccurateNearZeroAndPi) {
  for (double angle : {0.0, 1e-9, 1e-6, 0.5, 3.0, M_PI - 1e-7, M_PI}) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotation_angle(r), angle, 1e-12 + 1e-9 * angle) << angle;
  }
}

TEST(Pose, LogSo3IsAxisTimesAngle) {
  const Eigen::Vector3d axis = Eigen::Vector3d(-1, 0.5, 2).normalized();
  for (double angle : {1e-8, 1e-3, 1.0, 3.0, M_PI - 1e-9}) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_TRUE(log_so3(r).isApprox(angle * axis, 1e-7)) << angle << " " << log_so3(r).transpose();
  }
}

TEST(Pose, PoseErrorMeasuresDistanceAndAngle) {
  Transform a = transform_from_xyz_abc({1, 2, 3}, {0.1, 0.2, 0.3});
  Transform b = a;
  b.translation() += Eigen::Vector3d(0.003, -0.004, 0);
  b.linear() = a.linear() * rx(0.25);
  const PoseError e = pose_error(a, b);
  EXPECT_NEAR(e.position, 0.005, 1e-15);
  EXPECT_NEAR(e.orientation, 0.25, 1e-12);
}

TEST(Pose, WrapAngle) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.5), 0.5);
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-3 * M_PI / 2), M_PI / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-15);
  EXPECT_NEAR(wrap_angle(7 * M_PI), M_PI, 1e-12);
}
