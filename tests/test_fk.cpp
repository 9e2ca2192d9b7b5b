#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_support.hpp"

using namespace dhik;
using dhik::test::deg;

class EveryRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryRobot, FkMatchesIndependentProductOfElementaryTransforms) {
  const Robot robot = io::load_robot(GetParam());
  Workspace ws(robot);
  Rng rng(3);
  for (int i = 0; i < test::cases(200); ++i) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    const Eigen::Matrix4d ref = test::reference_fk(robot, q);
    const Transform t = fk(robot, q);
    EXPECT_LT((t.matrix() - ref).cwiseAbs().maxCoeff(), 1e-12) << GetParam() << " q = " << q.transpose();
    const Transform tf = fk_frames(robot, q, ws);
    EXPECT_TRUE(tf.isApprox(t, 1e-14));
    EXPECT_TRUE((ws.frames().back() * robot.tool()).isApprox(t, 1e-12));
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltIns, EveryRobot, ::testing::ValuesIn(io::builtin_robot_names()));

TEST(Fk, BuiltInsAreTheOnesAskedFor) {
  EXPECT_EQ(io::builtin_robot_names(), (std::vector<std::string>{"iiwa7", "kuka", "panda", "puma260", "puma560",
                                                                 "scara", "stanford", "ur10", "ur5"}));
}

TEST(Fk, Ur5AtZeroIsThePublishedPose) {
  // UR's D-H at q = 0: x = a2 + a3, y = -(d4 + d6), z = d1 - d5; the tool's z-axis along -y.
  const Robot ur5 = io::load_robot("ur5");
  const Transform t = fk(ur5, Eigen::VectorXd::Zero(6));
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(-0.81725, -0.19145, -0.005491), 1e-12));
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE(t.linear().isApprox(r, 1e-12));
}

TEST(Fk, Ur10AtZeroIsThePublishedPose) {
  // The same layout with UR10's D-H: x = a2 + a3 = -1.1843, y = -(d4 + d6) = -0.256141, z = d1 - d5 = 0.0116.
  const Robot ur10 = io::load_robot("ur10");
  const Transform t = fk(ur10, Eigen::VectorXd::Zero(6));
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(-1.1843, -0.256141, 0.0116), 1e-12));
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE(t.linear().isApprox(r, 1e-12));
}

TEST(Fk, PandaAtZeroIsThePublishedPose) {
  // Franka: the flange at q = 0 is at (0.088, 0, 0.926) m, pointing down.
  const Robot panda = io::load_robot("panda");
  const Transform t = fk(panda, Eigen::VectorXd::Zero(7));
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(0.088, 0, 0.926), 1e-12));
  EXPECT_TRUE(t.linear().isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), 1e-12));
}

TEST(Fk, Puma560TableTypedByHand) {
  // The paper's Table I(c), typed here independently of robots/puma560.yaml.
  const double a[] = {0, 0.4318, -0.02032, 0, 0, 0}, d[] = {0, 0.14909, 0, 0.43307, 0, 0.05625};
  const double alpha[] = {-90, 0, 90, -90, 90, 0};
  const Eigen::VectorXd q = deg({78.19, -105.66, 116.78, -45.96, -70.55, 52.69});
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const double ct = std::cos(q[i]), st = std::sin(q[i]), ca = std::cos(alpha[i] * M_PI / 180),
                 sa = std::sin(alpha[i] * M_PI / 180);
    Eigen::Matrix4d m;
    m << ct, -st * ca, st * sa, a[i] * ct, st, ct * ca, -ct * sa, a[i] * st, 0, sa, ca, d[i], 0, 0, 0, 1;
    t = t * m;
  }
  EXPECT_TRUE(fk(io::load_robot("puma560"), q).matrix().isApprox(t, 1e-12));
  // And the printed target of that row, (-200, -45, 870) mm, is within 1 mm of it.
  EXPECT_LT((t.block<3, 1>(0, 3) - Eigen::Vector3d(-0.2, -0.045, 0.87)).norm(), 1e-3);
}

TEST(Fk, ScaraToolAlwaysPointsDown) {
  const Robot scara = io::load_robot("scara");
  Rng rng(5);
  for (int i = 0; i < 50; ++i) {
    Eigen::VectorXd q;
    random_configuration(scara, rng, q);
    EXPECT_TRUE((fk(scara, q).linear().col(2)).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  }
}

TEST(Fk, StandardAndModifiedTablesOfOneRobotAgree) {
  // A standard table rewritten in Craig's convention: row i takes (a, alpha) of row i - 1, and the
  // last row's (a, alpha) become the tool transform. Same robot, same FK.
  for (const std::string name : {"puma560", "stanford", "kuka"}) {
    const Robot s = io::load_robot(name);
    RobotBuilder b;
    b.convention(DhConvention::modified);
    double prev_a = 0, prev_alpha = 0;
    for (const Joint& j : s.joints()) {
      Joint m = j;
      m.dh.a = prev_a;
      m.dh.alpha = prev_alpha;
      prev_a = j.dh.a;
      prev_alpha = j.dh.alpha;
      b.add_joint(m);
    }
    Transform tool = Transform::Identity();
    tool.translate(Eigen::Vector3d(prev_a, 0, 0));
    tool.rotate(Eigen::AngleAxisd(prev_alpha, Eigen::Vector3d::UnitX()));
    b.tool(tool);
    const Robot m = b.build();
    Rng rng(9);
    for (int i = 0; i < 100; ++i) {
      Eigen::VectorXd q;
      random_configuration(s, rng, q);
      EXPECT_TRUE(fk(s, q).isApprox(fk(m, q), 1e-12)) << name;
      Workspace ws(s), wm(m);
      Jacobian js, jm;
      fk_jacobian(s, q, js);
      fk_jacobian(m, q, jm);
      EXPECT_LT((js - jm).cwiseAbs().maxCoeff(), 1e-12) << name;
    }
  }
}

TEST(Fk, BaseAndToolTransformsCompose) {
  const Robot plain = io::load_robot("ur5");
  RobotBuilder b;
  for (const auto& j : plain.joints()) b.add_joint(j);
  const Transform base = transform_from_xyz_abc({0.1, -0.2, 0.3}, {0.5, 0.1, -0.2});
  const Transform tool = transform_from_xyz_abc({0, 0, 0.15}, {0, 0, M_PI});
  const Robot r = b.base(base).tool(tool).build();
  const Eigen::VectorXd q = deg({10, -40, 60, 5, 80, -30});
  EXPECT_TRUE(fk(r, q).isApprox(base * fk(plain, q) * tool, 1e-12));
}

// The paper's printed solutions, run through FK, land where NOTES.md says they do.
TEST(Fk, PaperPrintedSolutionsReachTheirPrintedPositions) {
  const auto cases = paper::parse_cases(paper::builtin_cases_tsv());
  ASSERT_EQ(cases.size(), 30u);
  int within_1_1 = 0, half_turns = 0, checked = 0;
  std::map<std::string, int> row_of_table;
  for (const auto& c : cases) {
    const int row = ++row_of_table[c.table];
    if (c.robot == "redundant7") continue;  // Table IV's robot has no published D-H table
    const Robot r = io::load_robot(c.robot);
    const Transform target = transform_from_pose_vector(c.target, r.units());
    const PoseError e = pose_error(target, fk(r, io::from_robot_units(r, c.paper_q)));
    const double mm = e.position * 1e3, deg_err = e.orientation * 180 / M_PI;
    ++checked;
    double bound = 1.1;
    if (c.table == "III-a" && (row == 3 || row == 5 || row == 6)) bound = 1.8;
    if ((c.table == "III-a" && row == 4) || (c.table == "III-b" && (row == 2 || row == 4))) bound = 7.7;
    EXPECT_LT(mm, bound) << c.table << " row " << row;
    if (bound > 1.8) {
      EXPECT_GT(mm, 5.0) << c.table << " row " << row;
    }
    within_1_1 += mm <= 1.1;
    if (deg_err >= 169.5) {  // NOTES: 170 to 180 deg, to the printed precision
      ++half_turns;
    } else {
      EXPECT_LT(deg_err, 3.0) << c.table << " row " << row;
    }
  }
  EXPECT_EQ(checked, 26);
  EXPECT_EQ(within_1_1, 20);
  EXPECT_EQ(half_turns, 13);
}

TEST(Fk, PaperCasesFileInTestDataIsTheBuiltInCopy) {
  std::ifstream in(DHIK_TEST_DATA "/paper_cases.tsv");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), paper::builtin_cases_tsv());
}
