// The closed forms and solve_all, against FK as the independent reference: random configurations
// go through FK and the set of solutions must contain them; every solution must reproduce the
// target by the tests' own reference FK; LM from many seeds must find nothing the set lacks.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <map>
#include <sstream>

#include "test_support.hpp"

using namespace dhik;

namespace {

constexpr double kTwoPi = 2 * M_PI;

/// The largest difference over joints, revolute ones modulo 2 pi.
double wrapped_distance(const Robot& robot, const Eigen::VectorXd& a, const JointVector& b) {
  double d = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double x = a[i] - b[i];
    if (robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute) x = std::remainder(x, kTwoPi);
    d = std::max(d, std::abs(x));
  }
  return d;
}

bool contains(const Robot& robot, const IkSolutions& sols, const Eigen::VectorXd& q, double tolerance = 1e-9) {
  for (const IkSolution& s : sols)
    if (wrapped_distance(robot, q, s.q) <= tolerance) return true;
  return false;
}

/// How far apart two configurations that reach the same rounded target can be: the target's
/// rounding (a few 1e-16 m or rad) through the Jacobian's smallest singular value, with a margin;
/// at least 1e-9. Near a singularity no method can recover the generating configuration better.
double recoverable(const Robot& robot, const Eigen::VectorXd& q) {
  Jacobian jac;
  fk_jacobian(robot, q, jac);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(jac)};
  const double smallest = svd.singularValues()[svd.singularValues().size() - 1];
  return std::max(1e-9, 1e-13 / smallest);
}

/// The robot's table, for a failure's message.
std::string table(const Robot& robot) {
  std::ostringstream out;
  out.precision(17);
  out << to_string(robot.convention()) << "\n";
  for (const Joint& j : robot.joints()) {
    out << to_string(j.type) << " " << j.dh.a << " " << j.dh.alpha << " " << j.dh.d << " " << j.dh.theta;
    if (j.limits) out << " [" << j.limits->lower << ", " << j.limits->upper << "]";
    out << "\n";
  }
  out << "base\n" << robot.base().matrix() << "\ntool\n" << robot.tool().matrix() << "\n";
  return out.str();
}

/// Errors of q against the target by the reference FK (4 x 4 products of Eigen's own rotations).
PoseError reference_error(const Robot& robot, const Transform& target, const JointVector& q) {
  Transform reached;
  reached.matrix() = test::reference_fk(robot, Eigen::VectorXd(q));
  return pose_error(target, reached);
}

IkRequest request_for(const Transform& target) {
  IkRequest r;
  r.target = target;
  r.time_budget_s = 0;
  r.max_iterations = 20000;
  return r;
}

/// Every solution reproduces the target (by the reference FK), is finite, and is marked right.
void expect_all_verified(const Robot& robot, const IkRequest& req, const IkSolutions& sols, double tol = 1e-10) {
  for (const IkSolution& s : sols) {
    ASSERT_EQ(s.q.size(), static_cast<Eigen::Index>(robot.dof()));
    ASSERT_TRUE(s.q.allFinite());
    const PoseError e = reference_error(robot, req.target, s.q);
    EXPECT_LE(e.position, tol) << robot.name() << " q " << s.q.transpose();
    EXPECT_LE(e.orientation, tol) << robot.name() << " q " << s.q.transpose();
    EXPECT_EQ(s.within_limits, robot.within_limits(s.q, 1e-9)) << s.q.transpose();
  }
  // Sorted: within the limits first, each group by distance.
  for (std::size_t i = 1; i < sols.size(); ++i) {
    if (sols[i - 1].within_limits == sols[i].within_limits) EXPECT_LE(sols[i - 1].distance, sols[i].distance);
    else EXPECT_TRUE(sols[i - 1].within_limits);
  }
}

// ---------------------------------------------------------------------------------------------
// Random D-H tables of each class (standard or modified convention, random base and tool).

double uniform(Rng& rng, double lo, double hi) { return rng.uniform(lo, hi); }
/// A twist that is neither 0 nor pi (a generic angle between consecutive axes).
double generic_angle(Rng& rng) { return (rng.uniform() < 0.5 ? -1 : 1) * uniform(rng, 0.3, 2.8); }
Transform random_transform(Rng& rng, double size) {
  return transform_from_xyz_abc({uniform(rng, -size, size), uniform(rng, -size, size), uniform(rng, -size, size)},
                                {uniform(rng, -3, 3), uniform(rng, -1.5, 1.5), uniform(rng, -3, 3)});
}

struct RowSpec {
  bool prismatic = false;
  double a, alpha, d, theta;
};

Robot build(const std::vector<RowSpec>& rows, DhConvention convention, Rng& rng, bool limits, bool tool = false) {
  RobotBuilder b;
  b.name("random").convention(convention);
  if (rng.uniform() < 0.5) b.base(random_transform(rng, 0.3));
  if (tool || rng.uniform() < 0.5) b.tool(random_transform(rng, 0.2));
  for (const RowSpec& r : rows) {
    const DhRow dh{r.a, r.alpha, r.d, r.theta};
    if (r.prismatic)
      b.add_prismatic(dh, {uniform(rng, -0.4, 0.0), uniform(rng, 0.3, 0.8)});
    else if (limits)
      b.add_revolute(dh, JointLimits{-uniform(rng, 2.0, 6.0), uniform(rng, 2.0, 6.0)});
    else
      b.add_revolute(dh);
  }
  return b.build();
}

/// Rows whose axes i, i+1 (0-based, joint numbers) are given a zero common normal and, for
/// `meet`, the same meeting point; `parallel` gives a twist of 0 or pi.
/// Standard D-H: axis i is z_{i-1}; the link between axes i and i+1 is row i+1's (a, alpha), and
/// the offset along axis i+1 between consecutive normals is row i+1's d. Modified: axis i is z_i;
/// the link between axes i and i+1 is row i+2's... i.e. row (i+1)'s (a, alpha) in 0-based rows.
struct Shape {
  std::vector<RowSpec> rows;
};

Robot random_spherical(Rng& rng) {
  const DhConvention conv = rng.uniform() < 0.5 ? DhConvention::standard : DhConvention::modified;
  std::vector<RowSpec> r(6);
  for (int i = 0; i < 6; ++i)
    r[static_cast<std::size_t>(i)] = {i < 3 && rng.uniform() < 0.25, uniform(rng, -0.5, 0.5), generic_angle(rng),
                                      uniform(rng, -0.5, 0.5), uniform(rng, -3, 3)};
  if (conv == DhConvention::standard) {
    // axes 4, 5, 6 = z3, z4, z5: a4 = a5 = 0 (rows 3, 4) and d5 = 0 (row 4).
    r[3].a = 0;
    r[4].a = 0;
    r[4].d = 0;
  } else {
    // axes 4, 5, 6 = z4, z5, z6 (rows 3, 4, 5): the links between them are rows 4 and 5; d5 = 0.
    r[4].a = 0;
    r[5].a = 0;
    r[4].d = 0;
  }
  return build(r, conv, rng, rng.uniform() < 0.5);
}

Robot random_three_parallel(Rng& rng) {
  const DhConvention conv = rng.uniform() < 0.5 ? DhConvention::standard : DhConvention::modified;
  std::vector<RowSpec> r(6);
  for (int i = 0; i < 6; ++i)
    r[static_cast<std::size_t>(i)] = {false, uniform(rng, -0.6, 0.6), generic_angle(rng), uniform(rng, -0.3, 0.3),
                                      uniform(rng, -3, 3)};
  // Axes 2, 3, 4 parallel: the twists between them 0 or pi, the links long enough.
  const std::size_t first = conv == DhConvention::standard ? 1 : 2;
  for (std::size_t i = first; i < first + 2; ++i) {
    r[i].alpha = rng.uniform() < 0.8 ? 0.0 : M_PI;
    r[i].a = (rng.uniform() < 0.5 ? -1 : 1) * uniform(rng, 0.2, 0.6);
  }
  if (rng.uniform() < 0.5) {  // UR-like: axes 5 and 6 meet
    r[conv == DhConvention::standard ? 4 : 5].a = 0;
  }
  return build(r, conv, rng, rng.uniform() < 0.5);
}

Robot random_srs(Rng& rng) {
  // Standard D-H, iiwa-like: shoulder axes 1-3 meet (a1 = a2 = 0, d2 = 0), wrist axes 5-7 meet.
  std::vector<RowSpec> r(7);
  for (int i = 0; i < 7; ++i)
    r[static_cast<std::size_t>(i)] = {false, 0.0, generic_angle(rng), 0.0, uniform(rng, -3, 3)};
  r[0].d = uniform(rng, 0.1, 0.4);
  r[2].d = uniform(rng, 0.2, 0.5);
  r[3].a = uniform(rng, -0.1, 0.1);
  r[2].a = uniform(rng, -0.1, 0.1);
  r[3].d = uniform(rng, -0.1, 0.1);
  r[4].d = uniform(rng, 0.2, 0.5);
  r[6].d = uniform(rng, 0.05, 0.2);
  return build(r, DhConvention::standard, rng, rng.uniform() < 0.5);
}

Robot random_planar(Rng& rng, bool scara) {
  std::vector<RowSpec> r;
  const int revolute = rng.uniform() < 0.5 ? 2 : 3;
  for (int i = 0; i < revolute; ++i)
    r.push_back({false, (rng.uniform() < 0.5 ? -1 : 1) * uniform(rng, 0.2, 0.6), rng.uniform() < 0.7 ? 0.0 : M_PI,
                 uniform(rng, -0.2, 0.2), uniform(rng, -3, 3)});
  if (scara) {
    const auto at = static_cast<std::ptrdiff_t>(rng.uniform(0, static_cast<double>(r.size()) + 0.999));
    r.insert(r.begin() + at, RowSpec{true, uniform(rng, -0.3, 0.3), rng.uniform() < 0.7 ? 0.0 : M_PI,
                                     uniform(rng, -0.2, 0.2), uniform(rng, -3, 3)});
  }
  // A 2R arm needs its tool point off the last axis: in modified D-H the flange lies on it.
  return build(r, rng.uniform() < 0.5 ? DhConvention::standard : DhConvention::modified, rng, rng.uniform() < 0.5,
               revolute == 2);
}

/// A random configuration, and its target; checks that the generating configuration is among the
/// solutions and every solution is right. Returns the set.
IkSolutions round_trip(const Robot& robot, Rng& rng, const SolveAllOptions& options = {}) {
  Eigen::VectorXd q;
  random_configuration(robot, rng, q);
  IkRequest req = request_for(fk(robot, q));
  if (robot.kinematic_class() == KinematicClass::spherical_shoulder_wrist) {
    // The set is complete for the locked joint's value: the generating configuration's.
    req.start = q;
  }
  IkSolutions sols = solve_all(robot, req, options);
  EXPECT_EQ(sols.method, SolveMethod::closed_form) << robot.name();
  EXPECT_TRUE(sols.ok()) << robot.name();
  const double tolerance = recoverable(robot, q);
  EXPECT_TRUE(contains(robot, sols, q, tolerance))
      << robot.name() << " q " << q.transpose() << " among " << sols.size() << ", tolerance " << tolerance << "\n"
      << table(robot);
  expect_all_verified(robot, req, sols);
  return sols;
}

}  // namespace

TEST(Analytic, BuiltInRobotsAreRecognised) {
  const std::map<std::string, KinematicClass> expected = {
      {"puma560", KinematicClass::spherical_wrist}, {"puma260", KinematicClass::spherical_wrist},
      {"kuka", KinematicClass::spherical_wrist},    {"stanford", KinematicClass::spherical_wrist},
      {"ur5", KinematicClass::three_parallel},      {"ur10", KinematicClass::three_parallel},
      {"scara", KinematicClass::scara},             {"iiwa7", KinematicClass::spherical_shoulder_wrist},
      {"panda", KinematicClass::general}};
  for (const auto& [name, kind] : expected) {
    const Robot robot = io::load_robot(name);
    EXPECT_EQ(classify(robot), kind) << name << ": " << to_string(classify(robot));
    EXPECT_EQ(robot.kinematic_class(), kind);
  }
  EXPECT_STREQ(to_string(KinematicClass::spherical_wrist), "spherical_wrist");
}

class AnalyticBuiltIn : public ::testing::TestWithParam<std::string> {};

TEST_P(AnalyticBuiltIn, EveryRandomConfigurationIsAmongTheSolutions) {
  const Robot robot = io::load_robot(GetParam());
  Rng rng(11);
  std::map<int, int> counts;
  for (int i = 0; i < test::cases(300); ++i) {
    const IkSolutions sols = round_trip(robot, rng);
    ++counts[sols.distinct];
    EXPECT_TRUE(sols.complete);
    EXPECT_LE(sols.distinct, 8);
  }
  if (GetParam() == "puma560" || GetParam() == "puma260") {
    // Offsets make every reachable wrist centre reachable by both shoulders and both elbows.
    EXPECT_EQ(counts.size(), 1u);
    EXPECT_EQ(counts.begin()->first, 8);
  }
}

INSTANTIATE_TEST_SUITE_P(Classes, AnalyticBuiltIn,
                         ::testing::Values("puma560", "puma260", "kuka", "stanford", "ur5", "ur10", "scara", "iiwa7"));

// Random D-H tables of each class: recognised, and every random configuration of each is found.
TEST(Analytic, RandomTablesOfEachClass) {
  struct Kind {
    const char* name;
    KinematicClass expected;
    Robot (*make)(Rng&);
  };
  const Kind kinds[] = {
      {"spherical", KinematicClass::spherical_wrist, random_spherical},
      {"three_parallel", KinematicClass::three_parallel, random_three_parallel},
      {"srs", KinematicClass::spherical_shoulder_wrist, random_srs},
      {"planar", KinematicClass::planar, [](Rng& r) { return random_planar(r, false); }},
      {"scara", KinematicClass::scara, [](Rng& r) { return random_planar(r, true); }},
  };
  Rng rng(2024);
  for (const Kind& k : kinds) {
    const int tables = test::cases(40);
    for (int t = 0; t < tables; ++t) {
      const Robot robot = k.make(rng);
      ASSERT_EQ(robot.kinematic_class(), k.expected) << k.name << " table " << t;
      for (int i = 0; i < 10; ++i) {
        SCOPED_TRACE(std::string(k.name) + " table " + std::to_string(t));
        round_trip(robot, rng);
      }
    }
  }
}
