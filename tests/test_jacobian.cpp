#include <gtest/gtest.h>

#include "kinematics_detail.hpp"
#include "test_support.hpp"

using namespace dhik;

class JacobianOf : public ::testing::TestWithParam<std::string> {};

// Columns against central differences: linear rows from the tool position, angular rows from
// log(R(q + h) R(q - h)^T) / 2h.
TEST_P(JacobianOf, MatchesCentralFiniteDifferences) {
  const Robot robot = io::load_robot(GetParam());
  Workspace ws(robot);
  Jacobian jac;
  Rng rng(17);
  const double h = 1e-6;
  for (int trial = 0; trial < test::cases(50); ++trial) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    const Transform t = fk_jacobian(robot, q, jac);
    EXPECT_TRUE(t.isApprox(fk(robot, q), 1e-14));
    for (Eigen::Index c = 0; c < q.size(); ++c) {
      Eigen::VectorXd qp = q, qm = q;
      qp[c] += h;
      qm[c] -= h;
      const Transform tp = fk(robot, qp), tm = fk(robot, qm);
      Vector6 num;
      num.head<3>() = (tp.translation() - tm.translation()) / (2 * h);
      num.tail<3>() = log_so3(tp.linear() * tm.linear().transpose()) / (2 * h);
      EXPECT_LT((jac.col(c) - num).norm(), 1e-7) << GetParam() << " column " << c;
    }
  }
}

TEST_P(JacobianOf, PaperForwardDifferenceJacobianApproximatesThePoseVectorDerivative) {
  const Robot robot = io::load_robot(GetParam());
  Workspace ws(robot);
  Jacobian paper_j;
  Rng rng(23);
  Eigen::VectorXd q;
  random_configuration(robot, rng, q);
  const Vector6 x = paper_jacobian(robot, q, robot.units(), 0.01, paper_j);
  EXPECT_TRUE(x.isApprox(pose_vector(fk(robot, q), robot.units()), 1e-12));
  // Against a much finer central difference of the same pose vector (mm and deg per joint unit).
  for (Eigen::Index c = 0; c < q.size(); ++c) {
    const double unit = robot.units().joint_to_si(robot.joints()[static_cast<std::size_t>(c)].type);
    Eigen::VectorXd qp = q, qm = q;
    qp[c] += 1e-4 * unit;
    qm[c] -= 1e-4 * unit;
    Vector6 d = pose_vector(fk(robot, qp), robot.units()) - pose_vector(fk(robot, qm), robot.units());
    for (int k = 3; k < 6; ++k) d[k] = wrap_angle(d[k] * M_PI / 180) * 180 / M_PI;
    const Vector6 fine = d / 2e-4;
    EXPECT_LT((paper_j.col(c) - fine).norm(), 0.05 * (1 + fine.norm())) << GetParam() << " column " << c;
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltIns, JacobianOf, ::testing::ValuesIn(io::builtin_robot_names()));

TEST(Jacobian, PrismaticColumnIsTheAxis) {
  const Robot scara = io::load_robot("scara");
  Workspace ws(scara);
  Jacobian jac;
  fk_jacobian(scara, Eigen::Vector4d(0.3, -0.2, 0.05, 1.0), jac);
  EXPECT_TRUE(jac.col(2).isApprox((Vector6() << 0, 0, -1, 0, 0, 0).finished(), 1e-12));
}

// The singular-value test against a JacobiSVD of the weighted task rows, computed here: its
// Cholesky shortcut must give the eigenvalues' answer on random configurations, near the puma's
// wrist singularity (q5 -> 0) and on its stretched elbow, for full and masked weights and a held
// joint.
TEST(Jacobian, SingularValueRatioBelowAgreesWithAnSvdOfTheTaskRows) {
  Rng rng(20261224);
  int near = 0, far = 0;
  for (const std::string name : {"puma560", "panda", "scara", "ur5"}) {
    const Robot robot = io::load_robot(name);
    const auto n = static_cast<Eigen::Index>(robot.dof());
    for (int k = 0; k < 400; ++k) {
      Eigen::VectorXd q(n);
      random_configuration(robot, rng, q);
      if (name == "puma560" && k % 2 == 1) q[4] = std::pow(10.0, -(k % 12));  // toward the wrist singularity
      if (name == "puma560" && k % 7 == 0) q[4] = 0.0;
      Vector6 weights = Vector6::Ones();
      if (k % 3 == 1) weights << 1, 1, 1, 0, 0, 0;
      if (k % 3 == 2) weights << 4, 4, 4, 0.25, 0.25, 0.25;
      const int held = k % 5 == 0 ? static_cast<int>(k % n) : -1;
      Jacobian jac;
      fk_jacobian(robot, q, jac);
      if (held >= 0) jac.col(held).setZero();
      Eigen::MatrixXd rows(6, jac.cols());
      Eigen::Index m = 0;
      for (int r = 0; r < 6; ++r)
        if (weights[r] > 0) rows.row(m++) = std::sqrt(weights[r]) * jac.row(r);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(rows.topRows(m));
      const auto& sv = svd.singularValues();
      const double ratio = sv[sv.size() - 1] / sv[0];
      for (const double bound : {1e-5, 1e-3, 1e-2, 0.1, 0.5}) {
        // Within rounding of the bound, either answer is right.
        if (std::abs(ratio - bound) <= 1e-6 * bound) continue;
        const JointVector qj = q;
        EXPECT_EQ(detail::task_singular_value_ratio_below(robot, weights, qj, bound, held), ratio < bound)
            << name << " k " << k << " ratio " << ratio << " bound " << bound;
        (ratio < bound ? near : far) += 1;
      }
    }
  }
  // Both answers are exercised.
  EXPECT_GT(near, 500);
  EXPECT_GT(far, 2000);
}
