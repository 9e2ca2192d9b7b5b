// The closed forms and solve_all, against FK as the independent reference: random configurations
// go through FK and the set of solutions must contain them; every solution must reproduce the
// target by the tests' own reference FK; LM from many seeds must find nothing the set lacks.
#include <fmt/format.h>

#include <gtest/gtest.h>
#include <functional>

#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "analytic_model.hpp"  // the class's setup, to check which solve runs
#include "lm_internal.hpp"     // LM with a joint held
#include "singular_snaps.hpp"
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
/// rounding (`error`: a few 1e-16 m or rad) through the Jacobian's smallest singular value (of the
/// joints not held), with a margin; at least 1e-9. Near a singularity no method can recover the
/// generating configuration better.
double recoverable(const Robot& robot, const Eigen::VectorXd& q, int held = -1, double error = 1e-15) {
  return std::max(1e-9, 100 * error / test::jacobian_singular_values(robot, q, held).smallest);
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

/// solve_all without the 2-pi copies.
IkSolutions solve_all_without_copies(const Robot& robot, const IkRequest& req) {
  SolveAllOptions o;
  o.periodic_copies = false;
  return solve_all(robot, req, o);
}

/// Every solution reproduces the target (by the reference FK), is finite, and is marked right.
void expect_all_verified(const Robot& robot, const IkRequest& req, const IkSolutions& sols, double tol = 1e-10) {
  for (const IkSolution& s : sols) {
    ASSERT_EQ(s.q.size(), static_cast<Eigen::Index>(robot.dof()));
    ASSERT_TRUE(s.q.allFinite());
    const PoseError e = reference_error(robot, req.target, s.q);
    EXPECT_LE(e.position, tol) << robot.name() << " q " << s.q.transpose();
    EXPECT_LE(e.orientation, tol) << robot.name() << " q " << s.q.transpose();
    EXPECT_EQ(s.within_limits, robot.within_limits(s.q, 1e-10)) << s.q.transpose();
  }
  // Sorted: within the limits first, each group by distance.
  for (std::size_t i = 1; i < sols.size(); ++i) {
    if (sols[i - 1].within_limits == sols[i].within_limits)
      EXPECT_LE(sols[i - 1].distance, sols[i].distance);
    else
      EXPECT_TRUE(sols[i - 1].within_limits);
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

/// Axes 4, 5 and 6 of six rows made to meet in one point (a spherical wrist).
void meet_in_a_wrist(DhConvention conv, std::vector<RowSpec>& r) {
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
}

Robot random_spherical(Rng& rng) {
  const DhConvention conv = rng.uniform() < 0.5 ? DhConvention::standard : DhConvention::modified;
  std::vector<RowSpec> r(6);
  for (int i = 0; i < 6; ++i)
    r[static_cast<std::size_t>(i)] = {i < 3 && rng.uniform() < 0.25, uniform(rng, -0.5, 0.5), generic_angle(rng),
                                      uniform(rng, -0.5, 0.5), uniform(rng, -3, 3)};
  const std::size_t link = conv == DhConvention::standard ? 3 : 4;  // the rows linking axes 4-5 and 5-6
  meet_in_a_wrist(conv, r);
  // Half of them with the usual orthogonal wrist (twists of +-90 deg; its theta offsets random):
  // the closed form's flipped second wrist solution.
  if (rng.uniform() < 0.5)
    for (std::size_t i = link; i < link + 2; ++i) r[i].alpha = (rng.uniform() < 0.5 ? -0.5 : 0.5) * M_PI;
  // A third of the all-revolute ones with axes 2 and 3 parallel (the row linking them: a twist of
  // 0 or pi), as in most industrial arms: with an offset shoulder the closed form solves joint 1 first.
  if (rng.uniform() < 1.0 / 3 && !r[0].prismatic && !r[1].prismatic && !r[2].prismatic)
    r[conv == DhConvention::standard ? 1 : 2].alpha = rng.uniform() < 0.5 ? 0.0 : M_PI;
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
  const double tolerance =
      recoverable(robot, q, robot.kinematic_class() == KinematicClass::spherical_shoulder_wrist ? 2 : -1);
  EXPECT_TRUE(contains(robot, sols, q, tolerance))
      << robot.name() << " q " << q.transpose() << " among " << sols.size() << ", tolerance " << tolerance << "\n"
      << table(robot);
  expect_all_verified(robot, req, sols);
  return sols;
}

}  // namespace

TEST(Analytic, BuiltInRobotsAreRecognised) {
  const std::map<std::string, KinematicClass> expected = {{"puma560", KinematicClass::spherical_wrist},
                                                          {"puma260", KinematicClass::spherical_wrist},
                                                          {"kuka", KinematicClass::spherical_wrist},
                                                          {"stanford", KinematicClass::spherical_wrist},
                                                          {"ur5", KinematicClass::three_parallel},
                                                          {"ur10", KinematicClass::three_parallel},
                                                          {"scara", KinematicClass::scara},
                                                          {"iiwa7", KinematicClass::spherical_shoulder_wrist},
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

// A revolute joint 1 and a prismatic joint 2 at right angles to it (a cylindrical or polar
// positioner: a radial slide on a turntable, then joint 3 either kind) before a spherical wrist.
// The random tables above draw generic twists, so the slide always had a part along axis 1 (its
// height linear in its travel); at a right angle the distance from axis 1 is quadratic in the
// travel instead: two travels, or one where the slide's line touches the circle. A branch of the
// back-substitution that no other test reached (a coverage run's finding, 2026-12-25).
TEST(Analytic, ARadialSlideOnATurntable) {
  Rng rng(77);
  std::map<int, int> counts;
  for (int t = 0; t < test::cases(40); ++t) {
    const DhConvention conv = rng.uniform() < 0.5 ? DhConvention::standard : DhConvention::modified;
    std::vector<RowSpec> r(6);
    for (int i = 0; i < 6; ++i)
      r[static_cast<std::size_t>(i)] = {false, uniform(rng, -0.5, 0.5), generic_angle(rng), uniform(rng, -0.5, 0.5),
                                        uniform(rng, -3, 3)};
    r[1].prismatic = true;
    r[2].prismatic = rng.uniform() < 0.5;
    // The twist between axes 1 and 2 (row 0 in the standard convention, row 1 in the modified).
    r[conv == DhConvention::standard ? 0 : 1].alpha = (rng.uniform() < 0.5 ? -0.5 : 0.5) * M_PI;
    meet_in_a_wrist(conv, r);
    const Robot robot = build(r, conv, rng, true);
    ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist) << table(robot);
    for (int i = 0; i < 10; ++i) {
      SCOPED_TRACE("table " + std::to_string(t));
      ++counts[round_trip(robot, rng).distinct];
    }
  }
  // Two travels of the slide for each of joint 3's roots, two wrists each: up to 8.
  EXPECT_LE(counts.rbegin()->first, 8);
  EXPECT_GT(counts.count(8) + counts.count(4), 0u);
}

// ---------------------------------------------------------------------------------------------
// Singular targets: valid solutions, no NaN, the free joints flagged and taken from the start.

namespace {

/// A PUMA without offsets: axes 1 and 2 meet, so the wrist centre can lie on axis 1.
Robot plain_puma() {
  RobotBuilder b;
  b.name("plain_puma");
  b.add_revolute({0, -M_PI / 2, 0, 0});
  b.add_revolute({0.4, 0, 0, 0});
  b.add_revolute({0, M_PI / 2, 0, 0});
  b.add_revolute({0, -M_PI / 2, 0.4, 0});
  b.add_revolute({0, M_PI / 2, 0, 0});
  b.add_revolute({0, 0, 0.1, 0});
  return b.build();
}

/// The wrist centre (frame 4's origin: a4 = 0) at q.
Eigen::Vector3d wrist_centre(const Robot& robot, const Eigen::VectorXd& q) {
  Workspace ws(robot);
  fk_frames(robot, q, ws);
  return ws.frames()[4].translation();
}

/// The solutions within `tol` of q on the joints in `joints` (0-based).
int matching_on(const Robot& robot, const IkSolutions& sols, const Eigen::VectorXd& q, std::vector<int> joints,
                double tol) {
  int n = 0;
  for (const IkSolution& s : sols) {
    bool ok = true;
    for (const int j : joints) ok = ok && std::abs(std::remainder(s.q[j] - q[j], kTwoPi)) <= tol;
    n += ok ? 1 : 0;
  }
  (void)robot;
  return n;
}

/// A root of f on [-pi, pi]: the first sign change of a coarse scan, then bisection.
template <class F>
double first_root(F&& f) {
  double lo = -M_PI, hi = -M_PI;
  for (int i = 1; i <= 360 && f(lo) * f(hi) >= 0; ++i) {
    lo = hi;
    hi = -M_PI + i * kTwoPi / 360;
  }
  EXPECT_LT(f(lo) * f(hi), 0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) * f(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

/// A q2 that puts the wrist centre on axis 1 at q1 = 0 (x = 0 there: axis 1 is the base's z axis),
/// with the elbow at q3.
double wrist_on_axis1(const Robot& robot, double q3) {
  return first_root(
      [&](double q2) { return wrist_centre(robot, (Eigen::VectorXd(6) << 0, q2, q3, 0, 0, 0).finished()).x(); });
}

/// The q3 that stretches the elbow at q2: the wrist centre farthest from axis 2's foot on joint
/// 1's frame (frame 1's origin), which joint 2 does not move; a coarse scan, then golden section.
double stretching_q3(const Robot& robot, double q2) {
  Workspace ws(robot);
  fk_frames(robot, Eigen::VectorXd::Zero(6), ws);
  const Eigen::Vector3d shoulder = ws.frames()[1].translation();
  auto reach = [&](double q3) {
    return (wrist_centre(robot, (Eigen::VectorXd(6) << 0, q2, q3, 0, 0, 0).finished()) - shoulder).norm();
  };
  double best = -M_PI;
  for (int i = 0; i <= 720; ++i) {
    const double t = -M_PI + i * kTwoPi / 720;
    if (reach(t) > reach(best)) best = t;
  }
  return test::golden_minimum([&](double q3) { return -reach(q3); }, best - 0.02, best + 0.02);
}

}  // namespace

TEST(AnalyticSingular, WristWithAxes4And6InLine) {
  const Robot robot = io::load_robot("puma560");
  const Eigen::VectorXd q = test::deg({20, -30, 25, 40, 0, 70});
  IkRequest req = request_for(fk(robot, q));
  req.start = test::deg({0, 0, 0, -15, 0, 0});
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  expect_all_verified(robot, req, sols);
  int free_ones = 0;
  for (const IkSolution& s : sols) {
    if (s.free_joints == 0) continue;
    ++free_ones;
    EXPECT_EQ(s.free_joints, (1u << 3) | (1u << 5));
    EXPECT_TRUE(s.singular);
    EXPECT_NEAR(std::remainder(s.q[3] - req.start[3], kTwoPi), 0.0, 1e-9);  // q4 from the start
  }
  EXPECT_GE(free_ones, 1);
  // The generating configuration's family: q1-q3 and q5 as generated, q4 + q6 as generated.
  bool family = false;
  for (const IkSolution& s : sols)
    family = family || (wrapped_distance(robot, q.head(3), JointVector(s.q.head(3))) <= 1e-9 &&
                        std::abs(std::remainder(s.q[3] + s.q[5] - q[3] - q[5], kTwoPi)) <= 1e-9 &&
                        std::abs(std::remainder(s.q[4], kTwoPi)) <= 1e-7);
  EXPECT_TRUE(family);
}

/// q's target's complete closed-form set (no copies; at q's arm angle where `by_arm_angle`): every
/// solution verified, q among them, and each singular exactly where near(solution) says; at least
/// `least` flagged.
void expect_singular_where(const Robot& robot, const Eigen::VectorXd& q, bool by_arm_angle,
                           const std::function<bool(const JointVector&)>& near, int least) {
  const IkRequest req = request_for(fk(robot, q));
  SolveAllOptions o;
  o.periodic_copies = false;
  if (by_arm_angle) o.arm_angle = arm_angle(robot, q);
  const IkSolutions sols = solve_all(robot, req, o);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  EXPECT_TRUE(sols.complete);
  expect_all_verified(robot, req, sols);
  EXPECT_TRUE(contains(robot, sols, q, 1e-7));
  int flagged = 0;
  for (const IkSolution& s : sols) {
    EXPECT_EQ(s.singular, near(s.q)) << s.q.transpose();
    EXPECT_EQ(s.free_joints, 0u);
    flagged += s.singular;
  }
  EXPECT_GE(flagged, least);
}

// Near the wrist singularity (q5 -> 0), with no joint free: a solution is singular where its axes
// 4 and 6 lie within kNearSingularSine (1e-5 rad) of parallel, |sin q5| < 1e-5 on these orthogonal
// wrists (the generating one, its flipped twin, and on stanford the other elbow's pair at q5 near
// pi; on ur5 both elbows of the generating shoulder), and nothing else is (1e-6 from it, puma560's
// closed form flagged none, where LM's top-ups flagged theirs by the Jacobian).
TEST(AnalyticSingular, SolutionsNearTheWristSingularityAreSingular) {
  for (const std::string name : {"puma560", "kuka", "stanford", "ur5"}) {
    const Robot robot = io::load_robot(name);
    for (const double q5 : {-1e-3, -1e-4, -3e-6, -1e-6, 1e-6, 3e-6, 1e-4, 1e-3}) {
      SCOPED_TRACE(fmt::format("{} q5 {}", name, q5));
      Eigen::VectorXd q(6);
      q << 0.4, -0.6, 0.3, 0.9, q5, -0.5;
      if (name == "stanford") q[2] = 0.5;  // prismatic, m
      expect_singular_where(
          robot, q, false, [](const JointVector& s) { return std::abs(std::sin(s[4])) < 1e-5; },
          std::abs(q5) < 1e-5 ? 2 : 0);
    }
  }
}

// The same on iiwa7 at a given arm angle: its spherical shoulder and wrist (three_axes) flag a
// solution whose outer axes lie within 1e-5 rad of in line, |sin q2| or |sin q6| < 1e-5.
TEST(AnalyticSingular, ArmAngleSolutionsNearTheShoulderOrWristSingularityAreSingular) {
  const Robot robot = io::load_robot("iiwa7");
  for (const int joint : {1, 5}) {
    // 1e-7 and 1e-8 from it the two roots merge: the flipped twin, half a turn away, is still
    // listed (it was missing, in a set said complete).
    for (const double v : {-1e-3, -1e-4, -3e-6, -1e-6, -1e-7, -1e-8, 1e-8, 1e-7, 1e-6, 3e-6, 1e-4, 1e-3}) {
      SCOPED_TRACE(fmt::format("q{} {}", joint + 1, v));
      Eigen::VectorXd q(7);
      q << 0.4, -0.6, 0.3, 1.2, -0.7, 0.8, 0.2;
      q[joint] = v;
      expect_singular_where(
          robot, q, true,
          [](const JointVector& s) { return std::abs(std::sin(s[1])) < 1e-5 || std::abs(std::sin(s[5])) < 1e-5; },
          std::abs(v) < 1e-5 ? 2 : 0);
    }
  }
}

// puma560's elbow near its stretched pose (a3 and d4 in line with a2, q3 = atan2(a3, d4) - pi/2):
// every solution there is flagged within 1e-5 rad of it, none from 1e-4 on (1e-6 from it the
// complete set flagged nothing, where the kuka's offset-shoulder elbow was flagged).
TEST(AnalyticSingular, PumaSolutionsNearTheStretchedElbowAreSingular) {
  const Robot robot = io::load_robot("puma560");
  const double stretched = std::atan2(0.02032, 0.43307) - M_PI / 2;
  for (const double off : {-1e-3, -1e-4, -3e-6, -1e-6, 1e-6, 3e-6, 1e-4, 1e-3}) {
    SCOPED_TRACE(fmt::format("off {}", off));
    Eigen::VectorXd q(6);
    q << 0.3, -0.5, stretched + off, 0.4, 0.8, 0.2;
    expect_singular_where(
        robot, q, false, [&](const JointVector& s) { return std::abs(wrap_angle(s[2] - stretched)) < 1e-5; },
        std::abs(off) < 1e-5 ? 2 : 0);
  }
}

// Near a shoulder singularity (puma560's wrist centre on the plane of axes 1 and 2, past its offset;
// the kuka's on axis 1; stanford's arm upright; the UR arms' wrist point on the plane of axes 1 and
// 2), found where det J changes sign along q2. The spherical wrists flag the generating solution
// within 1e-5 (relative) of it, the UR arms where joint 0's two roots are within 1e-5 rad of
// merging (half their difference: a narrower band of q2); 1e-3 from it no solution is flagged (1e-6
// from it, these complete sets flagged nothing).
TEST(AnalyticSingular, SolutionsNearTheShoulderSingularityAreSingular) {
  // The robot, q but q2, and q2's bracket of the singularity.
  const std::vector<std::tuple<std::string, std::array<double, 6>, double, double>> cases = {
      {"puma560", {0.3, 0, 0.5, 0.4, 0.7, 0.2}, -1.1, -0.9},
      {"kuka", {1.9579, 0, -2.5123, 1.547, -1.9812, 0.5685}, 2.3, 2.45},
      {"stanford", {1.8491, 0, 0.4015, 1.4611, -1.8712, 0.5369}, -0.1, 0.1},
      {"ur5", {3.9158, 0, -5.0247, 3.0941, -3.9624, 1.137}, 4.15, 4.3},
      {"ur10", {3.9158, 0, -5.0247, 3.0941, -3.9624, 1.137}, 4.13, 4.28}};
  for (const auto& [name, values, lo, hi] : cases) {
    const Robot robot = io::load_robot(name);
    const bool by_roots = detail::closed_form_model(robot).kind == KinematicClass::three_parallel;
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(values.data(), 6);
    auto det_at = [&](double q2) {
      q[1] = q2;
      Jacobian j(6, 6);
      fk_jacobian(robot, q, j);
      return j.determinant();
    };
    double a = lo, b = hi;
    const double fa = det_at(a);
    ASSERT_LT(fa * det_at(b), 0) << name;
    for (int i = 0; i < 100; ++i) {
      const double m = 0.5 * (a + b);
      (fa * det_at(m) <= 0 ? b : a) = m;
    }
    const double singular_q2 = a;
    for (const double off : {-1e-3, -5e-6, -2e-6, -1e-6, 1e-6, 2e-6, 5e-6, 1e-3}) {
      SCOPED_TRACE(fmt::format("{} off {}", name, off));
      q[1] = singular_q2 + off;
      const IkRequest req = request_for(fk(robot, q));
      const IkSolutions sols = solve_all_without_copies(robot, req);
      ASSERT_EQ(sols.method, SolveMethod::closed_form);
      EXPECT_TRUE(sols.complete);
      expect_all_verified(robot, req, sols);
      // Joint 0's roots: the generating value and the other one nearest it.
      double other = INFINITY;
      for (const IkSolution& s : sols)
        if (const double d = std::abs(wrap_angle(s.q[0] - q[0])); d > 1e-9) other = std::min(other, d);
      const bool near = by_roots ? std::sin(0.5 * other) < 1e-5 : std::abs(off) < 1e-4;
      int flagged = 0, matched = 0;
      for (const IkSolution& s : sols) {
        flagged += s.singular;
        if (wrapped_distance(robot, q, s.q) <= 1e-7) {
          ++matched;
          EXPECT_EQ(s.singular, near) << s.q.transpose() << ", joint 0's other root " << other;
        }
      }
      EXPECT_EQ(matched, 1);
      if (std::abs(off) <= 1e-6) {
        EXPECT_TRUE(near);
      }
      if (std::abs(off) > 1e-4) {
        EXPECT_EQ(flagged, 0);
      }
    }
  }
}

// branch_of keeps the labels of a solution flagged only for lying near a singularity, as solve_all
// gives them (it said 0, 0, 0 of puma560 at q5 = 1e-6); at the singularity itself (q5 = 0, joints 4
// and 6 free) it has none.
TEST(AnalyticSingular, BranchOfNearASingularityIsTheSolutionsBranch) {
  const Robot robot = io::load_robot("puma560");
  for (const double q5 : {-9e-6, -1e-6, 1e-6, 9e-6, 0.0}) {
    SCOPED_TRACE(q5);
    Eigen::VectorXd q(6);
    q << 0.3, -0.5, 0.4, 0.6, q5, 0.1;
    const Branch b = branch_of(robot, q);
    if (q5 == 0.0) {
      EXPECT_EQ(b, Branch{});
      continue;
    }
    const IkSolutions sols = solve_all(robot, request_for(fk(robot, q)));
    const IkSolution* match = nullptr;
    for (const IkSolution& s : sols)
      if (wrapped_distance(robot, q, s.q) <= 1e-6) match = &s;
    ASSERT_NE(match, nullptr);
    EXPECT_TRUE(match->singular);
    EXPECT_EQ(b, match->branch);
    EXPECT_NE(b.shoulder, 0);
    EXPECT_NE(b.elbow, 0);
    EXPECT_NE(b.wrist, 0);
  }
}

/// The wrist centre on axis 1 (q2 from wrist_on_axis1, the elbow at q3): every solution has joint
/// 1 free, taken from the start, and the generating arm is among them (q2 and q3 as generated, up
/// to the rotation about axis 1).
void expect_free_joint1_at_wrist_on_axis1(const Robot& robot, double q3) {
  Eigen::VectorXd q(6);
  q << 0.7, wrist_on_axis1(robot, q3), q3, 0.3, 0.8, -0.4;
  ASSERT_LT(wrist_centre(robot, q).head<2>().norm(), 1e-14);
  IkRequest req = request_for(fk(robot, q));
  req.start = Eigen::VectorXd::Constant(6, 0.25);
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  ASSERT_FALSE(sols.empty());
  expect_all_verified(robot, req, sols);
  for (const IkSolution& s : sols) {
    EXPECT_TRUE(s.free_joints & 1u) << s.q.transpose();
    EXPECT_TRUE(s.singular);
    EXPECT_NEAR(std::remainder(s.q[0] - 0.25, kTwoPi), 0.0, 1e-9);  // q1 from the start
  }
  EXPECT_GE(matching_on(robot, sols, q, {1, 2}, 1e-9), 1);
}

TEST(AnalyticSingular, WristCentreOnAxis1) {
  const Robot robot = plain_puma();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  expect_free_joint1_at_wrist_on_axis1(robot, 0.9);
}

// A planar arm and a SCARA whose first two links are equal, folded (joint 2 at pi): the point the
// 2R arm places lies on axis 1, which then turns nothing that matters, so joint 1 is free. Each
// solution has it free, at the start's value, flagged singular, and verified; the generating arm is
// among them up to that rotation (joint 2 folded). No other test folded a planar arm onto its axis.
TEST(AnalyticSingular, APlanarArmFoldedOntoItsFirstAxis) {
  for (const bool scara : {false, true}) {
    SCOPED_TRACE(scara ? "scara" : "planar");
    RobotBuilder b;
    b.name(scara ? "folded_scara" : "folded_planar");
    b.add_revolute(DhRow{0.4, 0.0, 0.0, 0.0});
    b.add_revolute(DhRow{0.4, scara ? M_PI : 0.0, 0.0, 0.0});
    if (scara) b.add_prismatic(DhRow{0.0, 0.0, 0.0, 0.0}, {0.0, 0.3});
    b.add_revolute(DhRow{0.15, 0.0, scara ? 0.1 : 0.0, 0.0});
    const Robot robot = b.build();
    ASSERT_EQ(robot.kinematic_class(), scara ? KinematicClass::scara : KinematicClass::planar);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.dof()));
    q[0] = 0.7;
    q[1] = M_PI;
    if (scara) q[2] = 0.12;
    q[robot.dof() - 1] = -0.4;
    IkRequest req = request_for(fk(robot, q));
    if (scara)
      req.weights << 1, 1, 1, 0, 0, 1;
    else
      req.weights << 1, 1, 0, 0, 0, 1;
    req.start = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(robot.dof()), 0.25);
    if (scara) req.start[2] = 0.05;
    const IkSolutions sols = solve_all(robot, req);
    ASSERT_EQ(sols.method, SolveMethod::closed_form);
    ASSERT_FALSE(sols.empty());
    expect_all_verified(robot, req, sols);
    bool generating = false;
    for (const IkSolution& s : sols) {
      EXPECT_TRUE(s.free_joints & 1u) << s.q.transpose();
      EXPECT_TRUE(s.singular);
      EXPECT_NEAR(std::remainder(s.q[0] - 0.25, kTwoPi), 0.0, 1e-9);  // q1 from the start
      generating = generating || std::abs(std::remainder(s.q[1] - M_PI, kTwoPi)) <= 1e-9;
    }
    EXPECT_TRUE(generating);
  }
}

TEST(AnalyticSingular, StretchedElbow) {
  const Robot robot = plain_puma();
  Eigen::VectorXd q(6);
  q << 0.4, 0.3, stretching_q3(robot, 0.3), -0.6, 1.1, 0.2;
  IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  expect_all_verified(robot, req, sols);
  // Elbow up and down are one: two shoulders by two wrists, each singular.
  EXPECT_EQ(sols.distinct, 4);
  for (const IkSolution& s : sols) EXPECT_TRUE(s.singular) << s.q.transpose();
  EXPECT_TRUE(contains(robot, sols, q, 1e-7));  // a fold: the angle is known to sqrt(eps)
}

// Near a stretched elbow the two elbow solutions come within kSameSolution (1e-6) of each other
// before the root finder calls the root double: kuka 3e-7 and 1e-7 from it listed one of the two
// unflagged (audit), where 3e-8 from it flagged both. Two branches within 1e-6 are singular, and
// so are solutions whose links lie within 1e-5 rad of in line (kNearSingularSine: 1e-6 from it,
// two solutions 2e-6 apart were listed unflagged).
TEST(AnalyticSingular, ElbowSolutionsNearAStretchedElbowAreSingular) {
  const Robot robot = io::load_robot("kuka");
  const double stretched = 2 * M_PI - std::atan2(1.5, -0.055);  // a3 = -55 mm and d4 = 1500 mm in line with a2
  for (const double off : {-1e-4, -1e-6, -3e-7, -1e-7, -3e-8, 0.0, 3e-8, 1e-7, 3e-7, 1e-6, 3e-6, 3e-5, 1e-4}) {
    SCOPED_TRACE(off);
    Eigen::VectorXd q(6);
    q << -2.486105, -1.57913696, stretched + off, 0.49297222, -2.43522815, -0.40123836;
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all_without_copies(robot, req);
    ASSERT_EQ(sols.method, SolveMethod::closed_form);
    expect_all_verified(robot, req, sols);
    int near = 0, near_singular = 0;  // the solutions with joint 3 near the stretched elbow
    for (const IkSolution& s : sols) {
      if (std::abs(wrap_angle(s.q[2] - stretched)) > 1e-4) continue;
      ++near;
      near_singular += s.singular;
    }
    // Two elbows by two wrists where they are apart (flagged within 1e-5 rad of the stretched
    // elbow), else one elbow by two wrists, flagged.
    if (std::abs(off) >= 1e-6) {
      EXPECT_EQ(near, 4);
      EXPECT_EQ(near_singular, std::abs(off) < 1e-5 ? 4 : 0);
    } else {
      EXPECT_EQ(near, 2);
      EXPECT_EQ(near_singular, 2);
    }
    EXPECT_TRUE(contains(robot, sols, q, std::max(2 * std::abs(off), 1e-7)));
  }
}

// An offset shoulder (kuka: axes 1 and 2 a1 = 0.75 m apart, axes 2 and 3 parallel), which solves
// joint 1 first (PositionerSetup::shoulder_first), at its own singularities.
TEST(AnalyticSingular, OffsetShoulderSolvesJoint1First) {
  EXPECT_TRUE(detail::closed_form_model(io::load_robot("kuka")).spherical.pos.shoulder_first);
  // puma560's axes 1 and 2 meet: joint 3 from the distance, no quartic to avoid.
  EXPECT_FALSE(detail::closed_form_model(io::load_robot("puma560")).spherical.pos.shoulder_first);
  EXPECT_FALSE(detail::closed_form_model(io::load_robot("stanford")).spherical.pos.shoulder_first);
}

TEST(AnalyticSingular, OffsetShoulderWithTheWristCentreOnAxis1) {
  expect_free_joint1_at_wrist_on_axis1(io::load_robot("kuka"), 0.6);
}

TEST(AnalyticSingular, OffsetShoulderWithAStretchedElbow) {
  const Robot robot = io::load_robot("kuka");
  Eigen::VectorXd q(6);
  q << 0.4, -0.5, stretching_q3(robot, -0.5), -0.6, 1.1, 0.2;
  IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  expect_all_verified(robot, req, sols);
  EXPECT_TRUE(contains(robot, sols, q, 1e-7));  // a fold: the angle is known to sqrt(eps)
  // With the generating shoulder, elbow up and down are one: two wrists, each singular. The other
  // shoulder puts axis 2 on the far side of axis 1, where the elbow is bent.
  int same_shoulder = 0;
  for (const IkSolution& s : sols) {
    if (std::abs(std::remainder(s.q[0] - q[0], kTwoPi)) > 1e-9) continue;
    ++same_shoulder;
    EXPECT_TRUE(s.singular) << s.q.transpose();
  }
  EXPECT_EQ(same_shoulder, 2);
}

TEST(AnalyticSingular, UrWristWithAxis6ParallelToTheArm) {
  const Robot robot = io::load_robot("ur5");
  const Eigen::VectorXd q = test::deg({30, -60, 80, -40, 0, 25});
  IkRequest req = request_for(fk(robot, q));
  req.start = test::deg({0, 0, 0, 0, 0, 10});
  dhik::SolveAllOptions one_copy;
  one_copy.periodic_copies = false;
  const IkSolutions sols = solve_all(robot, req, one_copy);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  expect_all_verified(robot, req, sols);
  int free_ones = 0;
  for (const IkSolution& s : sols)
    if (s.free_joints & (1u << 5)) {
      ++free_ones;
      EXPECT_NEAR(std::remainder(s.q[5] - req.start[5], kTwoPi), 0.0, 1e-9);
    }
  EXPECT_GE(free_ones, 1);
  for (const IkSolution& s : sols) EXPECT_TRUE(s.q.allFinite());
}

// ---------------------------------------------------------------------------------------------
// Near a class is not in it; the tolerance is 1e-10.

TEST(Analytic, RobotsNearAClassAreSolvedNumerically) {
  auto puma_with = [](double d5, double alpha2) {
    RobotBuilder b;
    const Robot p = io::load_robot("puma560");
    for (std::size_t i = 0; i < 6; ++i) {
      Joint j = p.joints()[i];
      if (i == 4) j.dh.d = d5;
      if (i == 1) j.dh.alpha = alpha2;
      b.add_joint(j);
    }
    return b.build();
  };
  EXPECT_EQ(puma_with(0, 0).kinematic_class(), KinematicClass::spherical_wrist);
  EXPECT_EQ(puma_with(1e-11, 0).kinematic_class(), KinematicClass::spherical_wrist);  // within 1e-10 m
  const Robot off = puma_with(1e-9, 0);                                               // the wrist axes 1e-9 m apart
  EXPECT_EQ(off.kinematic_class(), KinematicClass::general);
  auto ur_with = [](double alpha2) {
    RobotBuilder b;
    const Robot u = io::load_robot("ur5");
    for (std::size_t i = 0; i < 6; ++i) {
      Joint j = u.joints()[i];
      if (i == 1) j.dh.alpha = alpha2;
      b.add_joint(j);
    }
    return b.build();
  };
  EXPECT_EQ(ur_with(0).kinematic_class(), KinematicClass::three_parallel);
  EXPECT_EQ(ur_with(1e-9).kinematic_class(), KinematicClass::general);  // axes 2 and 3 1e-9 rad apart
  // Numerical: a set, not claimed complete, every member within the tolerance.
  Rng rng(5);
  Eigen::VectorXd q;
  random_configuration(off, rng, q);
  IkRequest req = request_for(fk(off, q));
  SolveAllOptions o;
  o.max_attempts = 12;
  const IkSolutions sols = solve_all(off, req, o);
  EXPECT_EQ(sols.method, SolveMethod::numerical);
  EXPECT_FALSE(sols.complete);
  EXPECT_TRUE(sols.ok());
  EXPECT_GE(sols.attempts, 12);
  expect_all_verified(off, req, sols, 1e-6);
  for (std::size_t i = 0; i < sols.size(); ++i)
    for (std::size_t j = i + 1; j < sols.size(); ++j)
      EXPECT_GT(wrapped_distance(off, Eigen::VectorXd(sols[i].q), sols[j].q), 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Completeness against an independent search: LM from many seeds finds nothing the set lacks.

TEST(Analytic, LmFromManySeedsFindsNothingTheClosedFormLacks) {
  for (const std::string name : {"puma560", "kuka", "stanford", "ur5", "ur10"}) {
    const Robot robot = io::load_robot(name);
    const LmSolver lm;
    IkWorkspace ws(robot);
    Rng rng(77);
    for (int t = 0; t < test::cases(6); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      IkRequest req = request_for(fk(robot, q));
      req.position_tolerance = 1e-9;
      req.orientation_tolerance = 1e-9;
      const IkSolutions sols = solve_all(robot, req);
      for (int s = 0; s < 40; ++s) {
        IkRequest r = req;
        random_configuration(robot, rng, r.start);
        r.random_seed = static_cast<std::uint64_t>(s);
        const IkResult res = lm.solve(robot, r, ws);
        if (!res.ok()) continue;
        // LM stops within 1e-9: near a singularity that leaves its q further from the exact one.
        const double tol = std::max(1e-6, recoverable(robot, Eigen::VectorXd(res.q), -1, 1e-9));
        EXPECT_TRUE(contains(robot, sols, Eigen::VectorXd(res.q), tol))
            << name << ": LM found " << res.q.transpose() << ", not among " << sols.size();
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Labels, copies, sorting.

TEST(Analytic, BranchLabelsTellThe8SolutionsApart) {
  for (const std::string name : {"puma560", "puma260", "ur5", "ur10"}) {
    const Robot robot = io::load_robot(name);
    Rng rng(3);
    SolveAllOptions one_copy;
    one_copy.periodic_copies = false;
    for (int t = 0; t < test::cases(50); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      const IkSolutions sols = solve_all(robot, request_for(fk(robot, q)), one_copy);
      if (sols.distinct != 8) continue;
      std::set<std::tuple<int, int, int>> labels;
      for (const IkSolution& s : sols) {
        EXPECT_NE(s.branch.shoulder, 0);
        EXPECT_NE(s.branch.elbow, 0);
        EXPECT_NE(s.branch.wrist, 0);
        labels.insert({s.branch.shoulder, s.branch.elbow, s.branch.wrist});
      }
      EXPECT_EQ(labels.size(), 8u) << name;
    }
  }
  EXPECT_STREQ(shoulder_name(1), "right");
  EXPECT_STREQ(elbow_name(-1), "down");
  EXPECT_STREQ(wrist_name(-1), "flip");
}

TEST(Analytic, TwoPiCopiesWithinTheLimitsCountAsSolutions) {
  const Robot robot = io::load_robot("ur5");  // +-360 deg: two copies of every angle but 0
  Rng rng(9);
  for (int t = 0; t < test::cases(20); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all(robot, req);
    ASSERT_TRUE(sols.complete);
    EXPECT_EQ(sols.size(), 64u * static_cast<std::size_t>(sols.distinct));
    std::map<int, int> per_family;
    for (const IkSolution& s : sols) {
      ++per_family[s.family];
      EXPECT_TRUE(s.within_limits);
    }
    for (const auto& [family, count] : per_family) EXPECT_EQ(count, 64);
    for (std::size_t i = 0; i < sols.size(); ++i)
      for (std::size_t j = i + 1; j < sols.size(); ++j) EXPECT_GT((sols[i].q - sols[j].q).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_TRUE(contains(robot, sols, q, 0.0) || contains(robot, sols, q, 1e-9));
    SolveAllOptions one_copy;
    one_copy.periodic_copies = false;
    EXPECT_EQ(solve_all(robot, req, one_copy).size(), static_cast<std::size_t>(sols.distinct));
  }
}

TEST(Analytic, ContinuousJointsComeAsTheCopyNearestTheStart) {
  const Robot robot = io::load_robot("puma560");  // continuous joints
  IkRequest req = request_for(fk(robot, test::deg({10, 20, 30, 40, 50, 60})));
  req.start = Eigen::VectorXd::Constant(6, 10.0);
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.size(), 8u);
  for (const IkSolution& s : sols)
    for (int i = 0; i < 6; ++i) EXPECT_LE(std::abs(s.q[i] - 10.0), M_PI + 1e-12);
  expect_all_verified(robot, req, sols);
  ASSERT_NE(sols.nearest(), nullptr);
  EXPECT_EQ(sols.nearest(), &sols[0]);
}

TEST(Analytic, SolutionsOutsideTheLimitsAreListedAfterTheOthers) {
  const Robot robot = io::load_robot("stanford");  // +-170 deg
  Rng rng(4);
  int outside = 0;
  for (int t = 0; t < test::cases(40); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all(robot, req);
    expect_all_verified(robot, req, sols);  // checks the marks and the order
    for (const IkSolution& s : sols) outside += s.within_limits ? 0 : 1;
  }
  EXPECT_GT(outside, 0);  // the test saw some
}

TEST(Analytic, ScaraWithItsFourComponentMask) {
  const Robot robot = io::load_robot("scara");
  Rng rng(8);
  for (int t = 0; t < test::cases(50); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q));
    // Tilt the target: with x, y, z and the turn about z weighted, the tilt does not matter.
    req.target.linear() = req.target.linear() * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
    req.weights << 1, 1, 1, 0, 0, 1;
    const IkSolutions sols = solve_all(robot, req);
    EXPECT_EQ(sols.method, SolveMethod::closed_form);
    ASSERT_TRUE(contains(robot, sols, q, 1e-9)) << q.transpose();
    // Full weights: the tilted target cannot be reached, and the set is empty and complete.
    req.weights.setOnes();
    const IkSolutions none = solve_all(robot, req);
    EXPECT_TRUE(none.empty());
    EXPECT_TRUE(none.complete);
    EXPECT_EQ(none.status, IkStatus::unreachable);
  }
}

TEST(Analytic, Iiwa7WithAJointHeld) {
  const Robot robot = io::load_robot("iiwa7");
  Rng rng(6);
  for (const int held : {0, 1, 2}) {
    for (int t = 0; t < test::cases(30); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      const IkRequest req = request_for(fk(robot, q));
      SolveAllOptions o;
      o.locked_joint = held;
      o.locked_value = q[held];
      const IkSolutions sols = solve_all(robot, req, o);
      ASSERT_EQ(sols.method, SolveMethod::closed_form) << held;
      EXPECT_TRUE(contains(robot, sols, q, recoverable(robot, q, held))) << held << ": " << q.transpose();
      expect_all_verified(robot, req, sols);
      EXPECT_LE(sols.distinct, 8);
      for (const IkSolution& s : sols) EXPECT_EQ(s.q[held], q[held]);
    }
  }
  SolveAllOptions other;
  other.locked_joint = 4;  // not one the closed form can hold: numerical, at the start's value (0)
  const IkSolutions held = solve_all(robot, request_for(fk(robot, Eigen::VectorXd::Zero(7))), other);
  EXPECT_EQ(held.method, SolveMethod::numerical);
  ASSERT_FALSE(held.empty());
  for (const IkSolution& s : held) EXPECT_EQ(s.q[4], 0.0);
}

// A held joint on a robot whose closed form holds none: the numerical method holds it, on the
// panda (no closed form: a 6-joint chain remains) and on a 6-DoF arm reaching for a position only
// (ur5: 5 joints for 3 components). Every solution has the joint exactly at the value and reaches
// the target; the generating configuration is found where the solutions are isolated (the panda).
TEST(SolveAll, AHeldJointWhereNoClosedFormHoldsOne) {
  struct Case {
    const char* robot;
    int joint;
    bool position_only;
  };
  for (const Case c : {Case{"panda", 6, false}, Case{"panda", 0, false}, Case{"ur5", 1, true}}) {
    const Robot robot = io::load_robot(c.robot);
    Rng rng(71);
    IkWorkspace ws(robot);
    IkSolutions sols(64);
    int found = 0, empty = 0;
    for (int t = 0; t < test::cases(6); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      IkRequest req = request_for(fk(robot, q));
      if (c.position_only) req.weights << 1, 1, 1, 0, 0, 0;
      SolveAllOptions o;
      o.locked_joint = c.joint;
      o.locked_value = q[c.joint];
      o.periodic_copies = false;
      o.max_attempts = 100;
      solve_all(robot, req, ws, sols, o);
      ASSERT_EQ(sols.method, SolveMethod::numerical) << c.robot;
      EXPECT_FALSE(sols.complete);
      if (sols.empty()) {
        // Restarts can miss a narrow basin: the panda with joint 7 held, joints 4 and 6 near their
        // limits, has two solutions within them, which 100 attempts missed and 1,000 found.
        EXPECT_NE(sols.status, IkStatus::converged);
        ++empty;
        continue;
      }
      // The held joint at the value, or (ur5, limits of +-2 pi) at its copy nearest the start.
      auto held_at = [&](double v) { return std::remainder(v - q[c.joint], kTwoPi) == 0.0; };
      for (const IkSolution& s : sols) {
        EXPECT_TRUE(held_at(s.q[c.joint])) << c.robot << ": the held joint moved to " << s.q[c.joint];
        // Polished on the weighted components, also where LM stopped on a limit; near a singular
        // configuration (the panda's joint 2 at 0.007: joints 1 and 3 nearly in line) LM's answers
        // along the weak direction can stay approximate, within the request's 1e-6 and flagged.
        const PoseError e = reference_error(robot, req.target, s.q);
        const double tolerance = s.singular ? 1e-6 : 1e-9;
        EXPECT_LE(e.position, tolerance) << c.robot << " at " << s.q.transpose();
        if (!c.position_only) {
          EXPECT_LE(e.orientation, tolerance) << c.robot << " at " << s.q.transpose();
        }
      }
      if (!c.position_only) found += contains(robot, sols, q, 1e-6) ? 1 : 0;
      // auto: LM at once, holding it.
      AutoOptions ao;
      ao.locked_joint = c.joint;
      ao.locked_value = q[c.joint];
      const IkResult r = AutoSolver(ao).solve(robot, req, ws);
      ASSERT_TRUE(r.ok()) << c.robot << ": " << to_string(r.status);
      EXPECT_GT(r.iterations, 0) << "the closed form answered: it holds nothing";
      EXPECT_TRUE(held_at(r.q[c.joint])) << c.robot;
    }
    // Restarts find what they find: the generating configuration on most targets.
    if (!c.position_only) {
      EXPECT_GE(2 * found, test::cases(6)) << c.robot << " joint " << c.joint;
    }
    EXPECT_LE(100 * empty, test::cases(6)) << c.robot << " joint " << c.joint << ": no solution on " << empty;
  }
}

// LM's bounded answers can lie on a joint's limit; the polish then runs with that joint held there,
// rather than step past the limit and leave LM's 1e-7. Before, over 200 targets of 20 attempts:
// ur5 reaching for a position (+-2 pi limits) 84 of 3,595 solutions, the panda's full pose 56 of
// 1,809. Every numerical solution is now polished to 1e-10.
TEST(SolveAll, TheNumericalMethodPolishesSolutionsOnALimit) {
  for (const char* name : {"ur5", "panda"}) {
    const Robot robot = io::load_robot(name);
    const bool position_only = robot.dof() == 6;  // ur5's closed form takes the full pose
    Rng rng(71);
    IkWorkspace ws(robot);
    IkSolutions sols(64);
    for (int t = 0; t < test::cases(40); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      IkRequest req = request_for(fk(robot, q));
      if (position_only) req.weights << 1, 1, 1, 0, 0, 0;
      SolveAllOptions o;
      o.periodic_copies = false;
      o.max_attempts = 20;
      solve_all(robot, req, ws, sols, o);
      ASSERT_EQ(sols.method, SolveMethod::numerical);
      for (const IkSolution& s : sols) {
        const PoseError e = reference_error(robot, req.target, s.q);
        EXPECT_LE(e.position, 1e-10) << name << ": " << s.q.transpose();
        EXPECT_LE(s.position_error, 1e-10) << name;
        if (!position_only) {
          EXPECT_LE(e.orientation, 1e-10) << name;
        }
      }
    }
  }
}

// A target just beyond one branch's reach, at a stretched elbow (ur5, found by an audit: 9 of
// 712,635 rows of 100,000 targets): the closed form finds 6 exact solutions and is doubtful, and
// LM's restarts stop anywhere along the near-singular direction within the tolerance, 0.005 rad
// apart in joint 3. They were listed as six more solutions (12 "distinct" on a 6-joint arm); they
// are one, the one nearest the target kept.
TEST(SolveAll, ApproximateAnswersAlongANearSingularDirectionAreOne) {
  const Robot robot = io::load_robot("ur5");
  Eigen::VectorXd q(6);
  q << 3.89308309, -4.77430393, 6.2703671, 1.87065713, 4.55525392, 2.2257359;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all_without_copies(robot, req);
  EXPECT_EQ(sols.method, SolveMethod::closed_form);
  EXPECT_FALSE(sols.complete);
  EXPECT_LE(sols.distinct, 8);
  int exact = 0, approximate = 0;
  for (const IkSolution& s : sols) {
    const PoseError e = reference_error(robot, req.target, s.q);
    EXPECT_NEAR(e.position, s.position_error, 1e-12);
    EXPECT_LE(e.position, req.position_tolerance);
    EXPECT_LE(e.orientation, req.orientation_tolerance);
    (e.position <= 1e-10 && e.orientation <= 1e-10 ? exact : approximate) += 1;
  }
  EXPECT_EQ(exact, 6);
  EXPECT_EQ(approximate, 1);
}

// A set with less room than the closed form has solutions (found by an audit): the first generated
// were kept (stanford, capacity 1: the one outside the limits, status unreachable, truncated false).
// Now the best are kept, in the sort's order, and the set says it was truncated and not complete.
TEST(SolveAll, TooSmallASetKeepsTheBestAndSaysSo) {
  for (const char* name : {"stanford", "kuka", "puma560", "ur5"}) {
    const Robot robot = io::load_robot(name);
    IkWorkspace ws(robot);
    Rng rng(17);
    for (int t = 0; t < test::cases(20); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      const IkRequest req = request_for(fk(robot, q));
      SolveAllOptions o;
      o.periodic_copies = false;
      IkSolutions all(64);
      solve_all(robot, req, ws, all, o);
      ASSERT_EQ(all.method, SolveMethod::closed_form) << name;
      for (std::size_t room = 1; room < all.size(); ++room) {
        IkSolutions some(room);
        solve_all(robot, req, ws, some, o);
        ASSERT_EQ(some.size(), room) << name;
        EXPECT_TRUE(some.truncated) << name;
        EXPECT_FALSE(some.complete) << name;
        EXPECT_EQ(some.status, all.status) << name << " room " << room;
        for (std::size_t k = 0; k < room; ++k) {
          EXPECT_EQ(some[k].within_limits, all[k].within_limits) << name << " room " << room << " #" << k;
          EXPECT_NEAR(some[k].distance, all[k].distance, 1e-12) << name << " room " << room << " #" << k;
        }
      }
    }
  }
}

// A singular target's free joint takes the start's value; a start outside the limits gave it a
// value outside them (iiwa7, joint 1 at 3.0 rad past its 2.967: the only solution outside the
// limits, "unreachable" and complete). It takes the copy within them, else the nearest limit.
TEST(SolveAll, AFreeJointStaysWithinTheLimitsWhenTheStartIsNot) {
  const Robot robot = io::load_robot("iiwa7");
  IkWorkspace ws(robot);
  const double limit = robot.joints()[0].limits->upper;
  for (const double s0 : {3.0, 1e5, -3.0}) {
    IkRequest req = request_for(fk(robot, Eigen::VectorXd::Zero(7)));
    req.start = Eigen::VectorXd::Zero(7);
    req.start[0] = s0;
    IkSolutions sols;
    solve_all(robot, req, ws, sols);
    ASSERT_EQ(sols.status, IkStatus::converged) << s0;
    ASSERT_FALSE(sols.empty());
    EXPECT_TRUE(sols[0].within_limits);
    EXPECT_NE(sols[0].free_joints & 1u, 0u);
    EXPECT_LE(std::abs(sols[0].q[0]), limit + 1e-12) << s0;
    expect_all_verified(robot, req, sols);
    EXPECT_EQ(AutoSolver().solve(robot, req, ws).status, IkStatus::converged) << s0;
  }
}

// A held value given outside the joint's limits (iiwa7's joint 5 at q5 + 2 pi, outside +-170 deg)
// is held at its copy within them: LM's solutions are then within the limits and polished to
// 1e-10, not left at LM's 1e-7 (before: 239 of 291 solutions over 50 targets).
TEST(SolveAll, AHeldValueOutsideTheLimitsIsHeldAtItsCopy) {
  const Robot robot = io::load_robot("iiwa7");
  Rng rng(5);
  IkWorkspace ws(robot);
  IkSolutions sols(64);
  int count = 0;
  for (int t = 0; t < test::cases(10); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    const IkRequest req = request_for(fk(robot, q));
    SolveAllOptions o;
    o.periodic_copies = false;
    o.max_attempts = 20;
    o.locked_joint = 4;
    o.locked_value = q[4] + kTwoPi;
    solve_all(robot, req, ws, sols, o);
    ASSERT_EQ(sols.method, SolveMethod::numerical);
    for (const IkSolution& s : sols) {
      ++count;
      EXPECT_TRUE(s.within_limits);
      EXPECT_LE(std::abs(s.q[4] - q[4]), 1e-12) << "not the copy within the limits";
      EXPECT_LE(s.position_error, 1e-10);
      EXPECT_LE(reference_error(robot, req.target, s.q).position, 1e-10);
    }
    AutoOptions ao;
    ao.locked_joint = 4;
    ao.locked_value = q[4] + kTwoPi;
    const IkResult r = AutoSolver(ao).solve(robot, req, ws);
    ASSERT_TRUE(r.ok());
    EXPECT_LE(std::abs(r.q[4] - q[4]), 1e-12);
  }
  EXPECT_GT(count, 0);
}

/// The numerical method's set (one copy of each solution) with joint `joint` held at `value`.
IkSolutions numerical_holding(const Robot& robot, const IkRequest& req, int joint, double value, int attempts) {
  IkWorkspace ws(robot);
  SolveAllOptions o;
  o.periodic_copies = false;
  o.max_attempts = attempts;
  o.locked_joint = joint;
  o.locked_value = value;
  IkSolutions sols(64);
  solve_all(robot, req, ws, sols, o);
  EXPECT_EQ(sols.method, SolveMethod::numerical);
  return sols;
}

// Near a singular valley Newton's full step overshoots: iiwa7 with joint 5 held, joints 2 and 4
// near 0 (3e-3 and 1e-2 rad), where LM's answers stopped 1e-7 off and the polish's first step made
// them worse. The damped refinement (refine_and_verify) takes them to 1e-10; before, one of the
// solutions was left at 8.6e-7.
TEST(SolveAll, TheNumericalMethodRefinesWhereNewtonOvershoots) {
  const Robot robot = io::load_robot("iiwa7");
  Eigen::VectorXd q(7);
  q << 1.8461605088183246, 0.0027635946247155374, 2.472484273738293, -0.01329266231837023, 2.555084601086433,
      -1.6528992961425295, 1.2115033218902429;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = numerical_holding(robot, req, 4, q[4], 20);
  ASSERT_GE(sols.size(), 2u);
  for (const IkSolution& s : sols) {
    const PoseError e = reference_error(robot, req.target, s.q);
    EXPECT_LE(e.position, 1e-10) << s.q.transpose();
    EXPECT_LE(e.orientation, 1e-10) << s.q.transpose();
    EXPECT_EQ(s.q[4], q[4]);
  }
}

// An answer that no polish makes exact lies near a singularity (a local minimum of the error above
// zero is one) and is flagged: the panda with joint 7 held, at a configuration whose Jacobian has
// a conditioning of 3.4e-7, gave answers 1e-7 off where it is 1.5e-5, unflagged (above 1e-5).
TEST(SolveAll, AnApproximateNumericalAnswerIsFlaggedSingular) {
  const Robot robot = io::load_robot("panda");
  Eigen::VectorXd q(7);
  q << -1.2724905505507982, 0.63417574517166164, -0.62541494409134124, -0.28027154516415287, 1.5708982559572719,
      1.3184531605972378, -1.638121222232878;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = numerical_holding(robot, req, 6, q[6], 100);
  int approximate = 0;
  for (const IkSolution& s : sols) {
    const PoseError e = reference_error(robot, req.target, s.q);
    EXPECT_LE(e.position, 1e-6);
    EXPECT_LE(e.orientation, 1e-6);
    if (e.position <= 1e-10 && e.orientation <= 1e-10) continue;
    ++approximate;
    EXPECT_TRUE(s.singular) << s.q.transpose();
  }
  EXPECT_GT(approximate, 0) << "every answer exact: the test shows nothing";
}

// locked_joint names a joint of the robot (or -1), and a value without a joint needs a class that
// holds one by default: else invalid_input, not a silent free joint.
TEST(SolveAll, AHeldJointTheRobotLacksIsRefused) {
  const Robot panda = io::load_robot("panda"), puma = io::load_robot("puma560"), iiwa = io::load_robot("iiwa7");
  const IkRequest req = request_for(fk(puma, Eigen::VectorXd::Constant(6, 0.3)));
  SolveAllOptions o;
  o.locked_joint = 7;
  IkSolutions s = solve_all(panda, request_for(fk(panda, Eigen::VectorXd::Zero(7))), o);
  EXPECT_EQ(s.status, IkStatus::invalid_input);
  EXPECT_EQ(s.input_error, InputError::held_joint);
  EXPECT_NE(s.message().find("locked_joint 7 is not a joint of the robot (0 to 6"), std::string_view::npos)
      << s.message();
  o.locked_joint = -3;
  EXPECT_EQ(solve_all(puma, req, o).input_error, InputError::held_joint);
  o.locked_joint = -1;
  o.locked_value = 0.5;  // puma560 holds no joint by default
  s = solve_all(puma, req, o);
  EXPECT_EQ(s.input_error, InputError::held_joint);
  EXPECT_NE(s.message().find("without locked_joint"), std::string_view::npos) << s.message();
  AutoOptions ao;
  ao.locked_value = 0.5;
  IkWorkspace ws(puma);
  const IkResult r = AutoSolver(ao).solve(puma, req, ws);
  EXPECT_EQ(r.status, IkStatus::invalid_input);
  EXPECT_EQ(r.input_error, InputError::held_joint);
  // The 7-DoF arm's default is joint 2 (0-based): a value alone holds it.
  o.locked_value = 0.25;
  const IkSolutions h = solve_all(iiwa, request_for(fk(iiwa, Eigen::VectorXd::Constant(7, 0.25))), o);
  ASSERT_EQ(h.method, SolveMethod::closed_form);
  ASSERT_FALSE(h.empty());
  for (const IkSolution& x : h) EXPECT_EQ(x.q[2], 0.25);
  // The rule in one place, which the CLI and Python name: joint 2 on the iiwa, none elsewhere.
  EXPECT_EQ(default_held_joint(iiwa), 2);
  EXPECT_EQ(default_held_joint(puma), -1);
  EXPECT_EQ(default_held_joint(panda), -1);
  EXPECT_EQ(default_held_joint(io::load_robot("scara")), -1);
}

// The arm angle from the D-H frames, written apart from the library's screws: for standard D-H
// tables of the iiwa's kind (shoulder at frame 1's origin, elbow at frame 3's, wrist at frame 5's,
// axis 1 the base z axis).
double reference_arm_angle(const Robot& robot, const Eigen::VectorXd& q) {
  Workspace ws(robot);
  fk_frames(robot, q, ws);
  const Eigen::Vector3d s = ws.frames()[1].translation(), e = ws.frames()[3].translation(),
                        w = ws.frames()[5].translation();
  const Eigen::Vector3d n = (w - s).normalized(), z = ws.frames()[0].linear().col(2);
  const Eigen::Vector3d u = (z - z.dot(n) * n).normalized(), v = n.cross(u);
  return std::atan2((e - s).dot(v), (e - s).dot(u));
}

/// How far iiwa7's arm angle at q and reference_arm_angle's may differ: the angle is ill-conditioned
/// near a stretched elbow (rounding over the triangle's height) and where the shoulder-wrist line
/// nears axis 1 (the reference plane's normal part of axis 1 shrinks): at DHIK_TEST_CASES=10000,
/// 6.1e-11 at q4 = -4e-4 with the line 0.015 rad from axis 1, on a fixed 1e-12.
double reference_tolerance(const Robot& robot, const Eigen::VectorXd& q) {
  Workspace ws(robot);
  fk_frames(robot, q, ws);
  const Eigen::Vector3d n = (ws.frames()[5].translation() - ws.frames()[1].translation()).normalized();
  const Eigen::Vector3d z = ws.frames()[0].linear().col(2);
  return 1e-12 + 1e-15 / (std::abs(std::sin(q[3])) * (z - z.dot(n) * n).norm());
}

/// The distance between two angles, modulo 2 pi.
double angle_apart(double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); }

/// The request's set at arm angle psi, without the 2-pi copies.
IkSolutions solve_at_arm_angle(const Robot& robot, const IkRequest& req, double psi) {
  SolveAllOptions o;
  o.arm_angle = psi;
  o.periodic_copies = false;
  return solve_all(robot, req, o);
}

TEST(ArmAngle, AgreesWithTheDhFramesOnIiwa7) {
  const Robot robot = io::load_robot("iiwa7");
  ASSERT_TRUE(has_arm_angle(robot));
  Rng rng(41);
  for (int t = 0; t < test::cases(200); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    EXPECT_LE(angle_apart(arm_angle(robot, q), reference_arm_angle(robot, q)), reference_tolerance(robot, q))
        << q.transpose();
  }
  // Joint 3 at 0 puts the elbow in the plane of axis 1 and the shoulder-wrist line: 0 or pi.
  Eigen::VectorXd q(7);
  q << 0.4, 0.7, 0.0, -1.1, 0.3, 0.5, 0.2;
  EXPECT_LE(std::min(angle_apart(arm_angle(robot, q), 0), angle_apart(arm_angle(robot, q), M_PI)), 1e-12);
  // Joint 1 turns the arm and the reference plane together (axis 1 is the reference direction),
  // and the wrist joints move neither point: the arm angle stays.
  const double a0 = arm_angle(robot, q);
  q[0] += 1.3;
  q[4] -= 0.7;
  q[6] += 2.0;
  EXPECT_LE(angle_apart(arm_angle(robot, q), a0), 1e-12);
}

TEST(ArmAngle, WhereItIsNotDefined) {
  const Robot robot = io::load_robot("iiwa7");
  Eigen::VectorXd q(7);
  q << 0.4, 0.7, 0.3, 0.0, 0.3, 0.5, 0.2;  // a stretched elbow: no triangle
  EXPECT_TRUE(std::isnan(arm_angle(robot, q)));
  q[3] = NAN;
  EXPECT_TRUE(std::isnan(arm_angle(robot, q)));
  EXPECT_THROW((void)arm_angle(robot, Eigen::VectorXd::Zero(6)), Error);
  for (const char* name : {"puma560", "ur5", "panda"}) {
    const Robot other = io::load_robot(name);
    EXPECT_FALSE(has_arm_angle(other)) << name;
    EXPECT_THROW((void)arm_angle(other, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(other.dof()))), Error);
  }
}

// Every solution at an arm angle: the generating configuration among them, each verified by FK and
// at that arm angle, at most 8, labelled apart. On iiwa7 and on random SRS arms with elbow offsets.
TEST(ArmAngle, EverySolutionAtAGivenArmAngle) {
  Rng rng(43);
  std::vector<Robot> robots = {io::load_robot("iiwa7")};
  for (int i = 0; i < 10; ++i) robots.push_back(random_srs(rng));
  std::map<int, int> counts;
  for (const Robot& robot : robots) {
    ASSERT_TRUE(has_arm_angle(robot)) << table(robot);
    for (int t = 0; t < test::cases(40); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      const double psi = arm_angle(robot, q);
      const IkRequest req = request_for(fk(robot, q));
      const IkSolutions sols = solve_at_arm_angle(robot, req, psi);
      ASSERT_EQ(sols.method, SolveMethod::closed_form);
      EXPECT_TRUE(sols.complete) << table(robot) << q.transpose();
      // The arm angle fixes the redundancy: the generating configuration is as recoverable as
      // with joint 3 held (to its rounding through the Jacobian), and at least to 1e-9.
      EXPECT_TRUE(contains(robot, sols, q, 10 * recoverable(robot, q, 2))) << table(robot) << q.transpose();
      expect_all_verified(robot, req, sols);
      EXPECT_LE(sols.distinct, 8);
      std::set<std::tuple<int, int, int>> labels;
      for (const IkSolution& s : sols) {
        EXPECT_LE(angle_apart(arm_angle(robot, s.q), psi), 1e-9) << s.q.transpose();
        if (!s.singular) labels.insert({s.branch.shoulder, s.branch.elbow, s.branch.wrist});
        for (const int b : {s.branch.shoulder, s.branch.elbow, s.branch.wrist}) EXPECT_NE(b, 0);
      }
      int regular = 0;
      for (const IkSolution& s : sols) regular += s.singular ? 0 : 1;
      if (&robot == &robots.front()) {  // iiwa7's axes meet at right angles: the labels tell every solution apart
        EXPECT_EQ(static_cast<int>(labels.size()), regular) << q.transpose();
        ++counts[sols.distinct];
        EXPECT_LE(angle_apart(psi, reference_arm_angle(robot, q)), reference_tolerance(robot, q)) << q.transpose();
      }
    }
  }
  EXPECT_GE(counts[8], test::cases(40) * 9 / 10) << "iiwa7: 8 solutions for generic targets";
}

TEST(ArmAngle, SingularTargetsGiveFlaggedSolutions) {
  const Robot robot = io::load_robot("iiwa7");
  // The wrist point on axis 1 (d3 = d5: joint 4 at -2 q2 brings it back): the reference plane is
  // undefined, axis 2 stands in. Joint 2 at 0: axes 1 and 3 in line (joints 1 and 3 free together).
  // Joint 6 at 0: axes 5 and 7 in line.
  std::vector<Eigen::VectorXd> configs(3, Eigen::VectorXd(7));
  configs[0] << 0.3, 0.6, 0.0, -1.2, 0.4, 0.5, 0.1;
  configs[1] << 0.3, 0.0, 0.2, -1.2, 0.4, 0.5, 0.1;
  configs[2] << 0.3, 0.6, 0.2, -1.2, 0.4, 0.0, 0.1;
  for (const Eigen::VectorXd& q : configs) {
    const double psi = arm_angle(robot, q);
    ASSERT_TRUE(std::isfinite(psi)) << q.transpose();
    IkRequest req = request_for(fk(robot, q));
    req.start = q;
    SolveAllOptions o;
    o.arm_angle = psi;
    const IkSolutions sols = solve_all(robot, req, o);
    ASSERT_EQ(sols.method, SolveMethod::closed_form);
    expect_all_verified(robot, req, sols);
    EXPECT_TRUE(contains(robot, sols, q, 1e-9)) << q.transpose();
    bool flagged = false;
    for (const IkSolution& s : sols) flagged = flagged || s.singular;
    EXPECT_TRUE(flagged) << q.transpose();
  }
  // A stretched elbow, and one folded back to put the wrist point on the shoulder point (d3 = d5),
  // at any arm angle: solutions, flagged, no NaN.
  for (const double q4 : {0.0, M_PI}) {
    Eigen::VectorXd q(7);
    q << 0.3, 0.6, 0.2, q4, 0.4, 0.5, 0.1;
    EXPECT_TRUE(std::isnan(arm_angle(robot, q))) << q4;
    SolveAllOptions o;
    o.arm_angle = 1.0;
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all(robot, req, o);
    expect_all_verified(robot, req, sols, 1e-9);
    ASSERT_FALSE(sols.empty()) << q4;
    for (const IkSolution& s : sols) EXPECT_TRUE(s.singular) << q4;
  }
}

// The polish holds the arm angle, not joint 3: a candidate near the shoulder's singularity (q2 =
// +-3.2e-4, axes 1 and 3 nearly in line) on an arm with an 11.4 m upper arm came out of the closed
// form 1e-9 m off the target; polished with joint 3 held, the pose became exact and the arm angle
// moved 5.5e-7 rad, unflagged (found by fuzz_analytic, 2026-12-24). The arm angle is a good handle
// here (its gradient 159 rad/rad): with it as the polish's seventh equation, every solution holds
// it to rounding.
TEST(ArmAngle, ThePolishHoldsTheArmAngle) {
  RobotBuilder b;
  const double twist[7] = {-M_PI / 2, 1.5707963267512408, -1.5706376853075366, 1.570796326794385, -M_PI / 2, M_PI / 2,
                           0};
  const double d[7] = {0.34, 0, 11.408, 0, 0.4, 0, 0.126};
  for (int i = 0; i < 7; ++i) b.add_revolute({0, twist[i], d[i], 0});
  const Robot robot = b.build();
  ASSERT_TRUE(has_arm_angle(robot));
  Eigen::VectorXd q(7);
  q << -2.2636869265673526e-05, 7.9395769122700707e-19, 0, -2.9670597283903604, -2.0943951023931953, 2.9670597283903604,
      -2.0943951023931953;
  const double psi = arm_angle(robot, q);
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_at_arm_angle(robot, req, psi);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  expect_all_verified(robot, req, sols);
  int near_shoulder = 0;  // the regular solutions with q2 = +-3.2e-4
  for (const IkSolution& s : sols) {
    if (s.singular) continue;
    EXPECT_LE(angle_apart(arm_angle(robot, s.q), psi), 1e-12) << s.q.transpose();
    near_shoulder += std::abs(std::abs(s.q[1]) - 3.17e-4) < 1e-6;
  }
  EXPECT_EQ(near_shoulder, 4);
}

TEST(ArmAngle, AutoSolverReturnsTheNearestAtTheArmAngle) {
  const Robot robot = io::load_robot("iiwa7");
  Rng rng(47);
  IkWorkspace ws(robot);
  for (int t = 0; t < test::cases(50); ++t) {
    Eigen::VectorXd q, start;
    random_configuration(robot, rng, q);
    random_configuration(robot, rng, start);
    IkRequest req = request_for(fk(robot, q));
    req.start = start;
    AutoOptions ao;
    ao.arm_angle = arm_angle(robot, q);
    SolveAllOptions so;
    so.arm_angle = ao.arm_angle;
    const IkSolutions sols = solve_all(robot, req, so);
    const IkResult r = AutoSolver(ao).solve(robot, req, ws);
    ASSERT_EQ(r.status, IkStatus::converged);
    ASSERT_NE(sols.nearest(), nullptr);
    EXPECT_LE(wrapped_distance(robot, r.q, sols.nearest()->q), 1e-9);
    EXPECT_EQ(r.iterations, 0) << "the closed form's";
    EXPECT_LE(angle_apart(arm_angle(robot, r.q), ao.arm_angle), 1e-9);
  }
}

// At an arm angle where the closed form (every solution at it) has none within the limits, auto
// says so instead of answering LM's solution at another arm angle.
TEST(ArmAngle, AutoSolverHoldsTheArmAngleOrSaysItCannot) {
  const Robot robot = io::load_robot("iiwa7");
  Rng rng(53);
  IkWorkspace ws(robot);
  int held = 0, none = 0;
  for (int t = 0; t < test::cases(60); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    const IkRequest req = request_for(fk(robot, q));
    AutoOptions ao;
    ao.arm_angle = rng.uniform(-M_PI, M_PI);  // mostly not the generating configuration's
    SolveAllOptions so;
    so.arm_angle = ao.arm_angle;
    so.periodic_copies = false;
    const IkSolutions sols = solve_all(robot, req, so);
    ASSERT_TRUE(sols.complete);
    const IkResult r = AutoSolver(ao).solve(robot, req, ws);
    if (sols.nearest() != nullptr) {
      ++held;
      ASSERT_EQ(r.status, IkStatus::converged);
      EXPECT_LE(angle_apart(arm_angle(robot, r.q), ao.arm_angle), 1e-9);
    } else {
      ++none;
      EXPECT_EQ(r.status, IkStatus::unreachable) << "arm angle " << ao.arm_angle << ", q " << q.transpose();
      EXPECT_TRUE((r.q - robot.mid_configuration()).isZero(0)) << "the start";
      EXPECT_EQ(r.iterations, 0);
    }
  }
  EXPECT_GT(held, 0);
  EXPECT_GT(none, 0) << "no arm angle without a solution: the test shows nothing";
}

// A held joint (hold_value) stays held when the closed form has no solution within the limits and
// LM takes over: LM runs with that joint fixed, and a converged answer has it at the value.
TEST(AutoSolver, TheFallbackKeepsAHeldJointHeld) {
  const Robot robot = io::load_robot("iiwa7");
  Rng rng(59);
  IkWorkspace ws(robot);
  int fallbacks = 0;
  for (int t = 0; t < test::cases(40); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q));
    req.max_iterations = 600;
    AutoOptions ao;
    ao.locked_joint = 2;
    ao.locked_value = q[2] + rng.uniform(0.5, 2.0);
    const IkResult r = AutoSolver(ao).solve(robot, req, ws);
    if (r.iterations > 0) ++fallbacks;
    if (r.ok()) {
      EXPECT_LE(std::abs(std::remainder(r.q[2] - ao.locked_value, kTwoPi)), 1e-12) << "joint 3 moved";
      EXPECT_TRUE(r.within_limits);
      EXPECT_LE(reference_error(robot, req.target, r.q).position, 1e-6);
    } else {
      EXPECT_NE(r.status, IkStatus::converged);
    }
  }
  EXPECT_GT(fallbacks, 0) << "the closed form answered every target: the test shows nothing";
}

// The numerical method holds a given held joint too: its set, from seeded restarts, is the closed
// form's (each solution with the joint exactly at the value), so that the two compare.
TEST(SolveAll, TheNumericalMethodHoldsAGivenHeldJoint) {
  const Robot robot = io::load_robot("iiwa7");
  Rng rng(67);
  IkWorkspace ws(robot);
  int missed = 0;
  for (int t = 0; t < test::cases(8); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    const IkRequest req = request_for(fk(robot, q));
    SolveAllOptions closed;
    closed.locked_joint = 2;
    closed.locked_value = q[2];
    closed.periodic_copies = false;
    SolveAllOptions numerical = closed;
    numerical.closed_form = false;
    numerical.max_attempts = 200;
    IkSolutions a(64), b(64);
    solve_all(robot, req, ws, a, closed);
    solve_all(robot, req, ws, b, numerical);
    ASSERT_EQ(a.method, SolveMethod::closed_form);
    ASSERT_EQ(b.method, SolveMethod::numerical);
    ASSERT_FALSE(b.empty());
    // Near a singular configuration (the wrist 0.003 rad from in line) LM's answers can stay
    // approximate: within the request's 1e-6 and flagged singular, anywhere along the weak
    // direction, so as far from the generating configuration as 1e-6 over the weak singular value.
    // Restarts are evidence, not proof: 200 attempts found 7 of the 8 and missed the generating
    // configuration on 26 of 10,000 targets.
    if (!contains(robot, b, q, recoverable(robot, q, 2, 1e-6))) ++missed;
    for (const IkSolution& s : b) {
      EXPECT_EQ(s.q[2], q[2]) << "joint 3 moved";
      if (s.position_error > 1e-10 || s.orientation_error > 1e-10) {
        EXPECT_TRUE(s.singular) << "approximate but not flagged: " << s.q.transpose();
        EXPECT_LE(reference_error(robot, req.target, s.q).position, 1e-6);
        EXPECT_LE(reference_error(robot, req.target, s.q).orientation, 1e-6);
        continue;
      }
      EXPECT_TRUE(contains(robot, a, Eigen::VectorXd(s.q), 1e-6))
          << "not one of the closed form's: " << s.q.transpose();
    }
  }
  EXPECT_LE(100 * missed, test::cases(8)) << "the generating configuration missed on " << missed;
}

// LM with a joint held: converges with the joint exactly at its value (no closed form: the panda).
TEST(LmHeld, AHeldJointStaysAtItsValue) {
  for (const char* name : {"panda", "iiwa7"}) {
    const Robot robot = io::load_robot(name);
    Rng rng(61);
    IkWorkspace ws(robot);
    for (int t = 0; t < test::cases(20); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      const IkRequest req = request_for(fk(robot, q));
      const int j = t % 7;
      const IkResult r = detail::lm_solve_held(robot, req, ws, LmOptions{}, j, q[j]);
      ASSERT_TRUE(r.ok()) << name << " joint " << j << ": " << to_string(r.status);
      EXPECT_EQ(r.q[j], q[j]) << name << " joint " << j;
      const PoseError e = reference_error(robot, req.target, r.q);
      EXPECT_LE(e.position, 1e-6);
      EXPECT_LE(e.orientation, 1e-6);
    }
  }
}

// The held chain's setup turned from the model's template (locked_spherical) solves as a fresh
// prepare_spherical at the held value does: the same candidates.
TEST(Analytic, TheHeldJointsTemplateSolvesAsAFreshSetup) {
  Rng rng(31);
  std::vector<Robot> robots = {io::load_robot("iiwa7")};
  for (int i = 0; i < test::cases(20); ++i) robots.push_back(random_srs(rng));
  int compared = 0;
  for (const Robot& robot : robots) {
    const detail::ClosedFormModel& model = detail::closed_form_model(robot);
    ASSERT_TRUE(model.lock_template_ok) << table(robot);
    for (const double t : {0.0, 1e-9, detail::kLockTemplate, -2.0, M_PI, rng.uniform(-M_PI, M_PI)}) {
      const detail::PoeChain chain = detail::lock_joint(model.chain, 2, t);
      detail::SphericalSetup fresh, turned;
      if (!detail::prepare_spherical(chain, fresh)) continue;  // degenerate there: the numerical method
      ASSERT_TRUE(detail::locked_spherical(model, chain, std::cos(t), std::sin(t), true, turned));
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      q[2] = t;
      const std::array<double, 7> preferred{};
      detail::Candidates a, b;
      detail::solve_spherical(chain, fresh, fk(robot, q), preferred.data(), a);
      detail::solve_spherical(chain, turned, fk(robot, q), preferred.data(), b);
      ASSERT_EQ(a.count, b.count) << table(robot) << "held at " << t;
      ASSERT_GT(a.count, 0);
      for (int i = 0; i < a.count; ++i) {
        double nearest = INFINITY;
        for (int k = 0; k < b.count; ++k) {
          double d = 0;
          for (std::size_t j = 0; j < 6; ++j)
            d = std::max(
                d, std::abs(std::remainder(
                       a.items[static_cast<std::size_t>(i)].q[j] - b.items[static_cast<std::size_t>(k)].q[j], kTwoPi)));
          nearest = std::min(nearest, d);
        }
        // Unpolished: each to the rounding over the Jacobian's weakest direction (1e-8 apart at
        // DHIK_TEST_CASES=1000, where that bound is larger still).
        EXPECT_LE(nearest, recoverable(robot, q, 2)) << table(robot) << "held at " << t;
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 6 * static_cast<int>(robots.size()));  // the fresh setup degenerates at none of them
}

TEST(Analytic, InvalidRequestsAreAnsweredNotThrown) {
  const Robot robot = io::load_robot("puma560");
  IkRequest req;
  req.start = Eigen::VectorXd::Zero(3);
  const IkSolutions sols = solve_all(robot, req);
  EXPECT_EQ(sols.status, IkStatus::invalid_input);
  EXPECT_EQ(sols.input_error, InputError::start_size);
  EXPECT_FALSE(sols.message().empty());
  EXPECT_TRUE(sols.empty());
  IkRequest nan_target;
  nan_target.target.translation().x() = NAN;
  EXPECT_EQ(solve_all(robot, nan_target).input_error, InputError::target_not_finite);
  IkWorkspace other(io::load_robot("ur5"));
  IkSolutions out;
  solve_all(robot, IkRequest{}, other, out);
  EXPECT_EQ(out.input_error, InputError::workspace);
}

TEST(Analytic, CapacityIsKeptAndTheNearestCopiesFirst) {
  const Robot robot = io::load_robot("ur5");
  IkRequest req = request_for(fk(robot, test::deg({10, -50, 60, -30, 40, 20})));
  IkWorkspace ws(robot);
  IkSolutions small(10);
  solve_all(robot, req, ws, small);
  EXPECT_EQ(small.size(), 10u);
  EXPECT_TRUE(small.truncated);
  EXPECT_FALSE(small.complete);
  IkSolutions all;
  solve_all(robot, req, ws, all);
  // The nearest solution is the same.
  EXPECT_TRUE((small[0].q - all[0].q).isZero(0));
}

TEST(Analytic, CopiesAgreeWithABruteForceCount) {
  // A PUMA without offsets whose joints have every kind of limit: less than a turn, a turn and a
  // bit (asymmetric), several turns, none (continuous), a range off zero, and +-360 deg.
  RobotBuilder b;
  b.name("every_limit");
  b.add_revolute({0, -M_PI / 2, 0, 0}, JointLimits{-2.9, 2.9});
  b.add_revolute({0.4, 0, 0, 0}, JointLimits{-7.0, 5.0});
  b.add_revolute({0, M_PI / 2, 0, 0}, JointLimits{-18.8, 15.7});
  b.add_revolute({0, -M_PI / 2, 0.4, 0});
  b.add_revolute({0, M_PI / 2, 0, 0}, JointLimits{0.2, 3.5});
  b.add_revolute({0, 0, 0.1, 0}, JointLimits{-kTwoPi, kTwoPi});
  const Robot robot = b.build();
  Rng rng(31);
  int copied = 0, outside = 0;
  for (int t = 0; t < test::cases(60); ++t) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q));
    req.start = Eigen::VectorXd(6);
    for (int i = 0; i < 6; ++i) req.start[i] = uniform(rng, -12.0, 12.0);
    if (t % 4 == 1) req.start[1] = 2e3;  // beyond any copy: the one nearest it is the highest
    SolveAllOptions one;
    one.periodic_copies = false;
    const IkSolutions bases = solve_all(robot, req, one);
    const IkSolutions all = solve_all(robot, req);
    ASSERT_EQ(bases.method, SolveMethod::closed_form);
    ASSERT_EQ(bases.size(), static_cast<std::size_t>(bases.distinct));
    ASSERT_EQ(all.distinct, bases.distinct);
    expect_all_verified(robot, req, bases);
    expect_all_verified(robot, req, all);
    std::size_t expected = 0;
    for (const IkSolution& base : bases) {
      // Each joint's copies within its limits (widened by 1e-10), by brute force; a continuous
      // joint's one copy is the one nearest the start.
      std::vector<std::vector<double>> per_joint(6);
      for (int i = 0; i < 6; ++i) {
        const Joint& j = robot.joints()[static_cast<std::size_t>(i)];
        const double v = std::remainder(base.q[i], kTwoPi), s = req.start[i];
        if (!j.limits) {
          per_joint[static_cast<std::size_t>(i)].push_back(v + kTwoPi * std::round((s - v) / kTwoPi));
          continue;
        }
        for (int k = -10; k <= 10; ++k) {
          const double x = v + kTwoPi * k;
          if (x >= j.limits->lower - 1e-10 && x <= j.limits->upper + 1e-10)
            per_joint[static_cast<std::size_t>(i)].push_back(x);
        }
      }
      std::size_t product = 1;
      for (const auto& c : per_joint) product *= c.size();
      std::vector<const IkSolution*> members;
      for (const IkSolution& s : all)
        if (s.family == base.family) members.push_back(&s);
      if (product == 0) {  // some joint has no copy within its limits: listed once, outside
        ++outside;
        EXPECT_FALSE(base.within_limits);
        ASSERT_EQ(members.size(), 1u);
        ++expected;
        continue;
      }
      ASSERT_TRUE(base.within_limits);
      ASSERT_EQ(members.size(), product) << "family " << base.family;
      expected += product;
      copied += product > 1 ? 1 : 0;
      // Every member is one of the brute-force copies, and the base is the one nearest the start.
      double nearest = INFINITY;
      for (const IkSolution* m : members) {
        for (int i = 0; i < 6; ++i) {
          const auto& c = per_joint[static_cast<std::size_t>(i)];
          double gap = INFINITY;
          for (const double x : c) gap = std::min(gap, std::abs(x - m->q[i]));
          EXPECT_LE(gap, 1e-12) << "joint " << i;
        }
        EXPECT_NEAR(m->distance, (m->q - JointVector(req.start)).norm(), 1e-9 * (1 + m->distance));
        nearest = std::min(nearest, m->distance);
      }
      EXPECT_NEAR(base.distance, nearest, 1e-9 * (1 + nearest));
      for (std::size_t x = 0; x < members.size(); ++x)
        for (std::size_t y = x + 1; y < members.size(); ++y)
          EXPECT_GT((members[x]->q - members[y]->q).cwiseAbs().maxCoeff(), 1.0);
    }
    EXPECT_EQ(all.size(), expected);
  }
  EXPECT_GT(copied, 0);
  EXPECT_GT(outside, 0);
}

// ---------------------------------------------------------------------------------------------
// AutoSolver: the closed form's nearest solution within the limits, else LM.

TEST(AutoSolver, ClosedFormNearestTheStart) {
  for (const std::string name : {"puma560", "stanford", "ur5", "ur10", "kuka", "scara"}) {
    const Robot robot = io::load_robot(name);
    const AutoSolver solver;
    EXPECT_EQ(solver.name(), "auto");
    IkWorkspace ws(robot);
    Rng rng(12);
    for (int t = 0; t < test::cases(50); ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      IkRequest req = request_for(fk(robot, q));
      if (name == "scara") req.weights << 1, 1, 1, 0, 0, 1;
      if (t % 3 != 0) random_configuration(robot, rng, req.start);  // else the middle of the limits
      const IkResult r = solver.solve(robot, req, ws);
      ASSERT_TRUE(r.ok()) << name;
      EXPECT_EQ(r.iterations, 0) << name;  // no fallback
      EXPECT_TRUE(robot.within_limits(r.q, 1e-9));
      EXPECT_TRUE(r.within_limits);
      const IkSolutions sols = solve_all(robot, req);
      ASSERT_NE(sols.nearest(), nullptr);
      EXPECT_LE((r.q - sols.nearest()->q).cwiseAbs().maxCoeff(), 1e-12) << name;
      const PoseError e = reference_error(robot, req.target, r.q);
      EXPECT_LE(e.position, 1e-10);
      EXPECT_NEAR(r.position_error, e.position, 1e-12);
    }
  }
}

TEST(AutoSolver, FallsBackToLm) {
  // A general robot: what LM gives, bit for bit.
  const Robot panda = io::load_robot("panda");
  IkRequest req = request_for(fk(panda, test::deg({10, 20, 30, -40, 50, 60, 70})));
  const IkResult a = AutoSolver().solve(panda, req), l = LmSolver().solve(panda, req);
  EXPECT_EQ(a.status, l.status);
  EXPECT_TRUE((a.q - l.q).isZero(0));
  // Beyond reach: the closed form has nothing, LM says unreachable.
  const Robot puma = io::load_robot("puma560");
  IkRequest far = request_for(transform_from_xyz_abc({5, 0, 0}, {0, 0, 0}));
  EXPECT_EQ(AutoSolver().solve(puma, far).status, IkStatus::unreachable);
  // Position only: no closed form for a 6-DoF arm, LM answers.
  IkRequest position = request_for(fk(puma, test::deg({10, 20, 30, 40, 50, 60})));
  position.weights << 1, 1, 1, 0, 0, 0;
  const IkResult p = AutoSolver().solve(puma, position);
  EXPECT_TRUE(p.ok());
  EXPECT_GT(p.iterations, 0);
  // Invalid input is answered as every solver does.
  IkRequest bad;
  bad.position_tolerance = -1;
  EXPECT_EQ(AutoSolver().solve(puma, bad).input_error, InputError::tolerance);
}

// ---------------------------------------------------------------------------------------------
// fuzz_analytic's findings (fuzz/reproducers/analytic_*.bin), fixed.

TEST(AnalyticFuzzFindings, AnAbsurdStartLeavesContinuousJointsWrapped) {
  // The copy of a continuous joint "nearest" a start at 1e246 had lost every digit.
  const Robot robot = io::load_robot("puma560");
  IkRequest req = request_for(fk(robot, test::deg({10, 20, 30, 40, 50, 60})));
  req.start = Eigen::VectorXd::Constant(6, 1e246);
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.size(), 8u);
  expect_all_verified(robot, req, sols);
  for (const IkSolution& s : sols) EXPECT_LE(s.q.cwiseAbs().maxCoeff(), M_PI + 1e-12);
  EXPECT_TRUE(std::isfinite(sols[0].distance));
}

TEST(AnalyticFuzzFindings, DistancesFromAnAbsurdStartStaySorted) {
  // (q - start)^2 overflowed: inf - inf made NaN distances, and the sort had no order.
  const Robot robot = io::load_robot("ur5");
  IkRequest req = request_for(fk(robot, test::deg({10, -50, 60, -30, 40, 20})));
  req.start = Eigen::VectorXd::Constant(6, 5e173);
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_FALSE(sols.empty());
  for (const IkSolution& s : sols) EXPECT_FALSE(std::isnan(s.distance));
  expect_all_verified(robot, req, sols);  // checks the order
}

TEST(AnalyticFuzzFindings, PrismaticPositionerRootsOfVeryDifferentSizes) {
  // Joint 3 prismatic, axes 1 and 2 1e-3 rad from parallel: E(t) is nearly quadratic with a double
  // root at t = 0 and tiny cubic and quartic terms. Deflating from the largest root (1e7) lost the
  // small ones; the fitted coefficients' rounding hid the double root.
  {
    RobotBuilder b;
    b.add_revolute({1.024, -0.001, -1, 1}, JointLimits{-0.001196, 0});
    b.add_revolute({-1.5707963267948966, 0.412, 0, -3}, JointLimits{-16.391, 0});
    b.add_prismatic({3, 0, -0.000256, -1}, {0, 1.28});
    b.add_revolute({0, 16.384, 0, -3}, JointLimits{0.008699, 17.453});
    b.add_revolute({0, -18.432, 0, 0}, JointLimits{0.001, 0.191});
    b.add_revolute({0, 6.149, 0, -2.56}, JointLimits{-27.208, 1.28});
    const Robot robot = b.build();
    ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
    Eigen::VectorXd q(6);
    q << -0.001196, 0, 0, 0.008699, 0.001, 0;
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all(robot, req);
    EXPECT_TRUE(contains(robot, sols, q, recoverable(robot, q)));
    expect_all_verified(robot, req, sols);
  }
  {
    RobotBuilder b;
    b.add_revolute({11.544, -0.001196, -0.007, -1}, JointLimits{1e-6, M_PI});
    b.add_revolute({-1, -1, -1, -1}, JointLimits{-1.5707963267366889, 0});
    b.add_prismatic({-1, -1, -1, -1}, {0, 0});
    b.add_revolute({0, -1, -1, -1}, JointLimits{-0.018432, 18.504});
    b.add_revolute({0, -1, 0, -1}, JointLimits{0, 0.048});
    b.add_revolute({-1, -1, -1, 191}, JointLimits{0, 1.28});
    const Robot robot = b.build();
    ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
    Eigen::VectorXd q(6);
    q << M_PI, 0, 0, 1e-6, 0.048, 0;
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all(robot, req);
    EXPECT_TRUE(contains(robot, sols, q, recoverable(robot, q)));
    expect_all_verified(robot, req, sols);
  }
}

/// solve_all of q's pose holds q (within what its conditioning allows), every solution verified.
void expect_recovers(const Robot& robot, const Eigen::VectorXd& q) {
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all(robot, req);
  EXPECT_TRUE(contains(robot, sols, q, recoverable(robot, q)));
  expect_all_verified(robot, req, sols);
}

TEST(AnalyticFuzzFindings, APrismaticRootOnABracketingProbe) {
  // Joint 3 prismatic at its lower limit: the quartic in its value has a root exactly where the
  // search that brackets an end piece probed (u = -1, one step out from 0). The probe's value was
  // exactly 0, taken for a sign, and Newton's bracket then had none at that end: no solution.
  RobotBuilder b;
  b.add_revolute({0.016, 5.8670582946760059e-304, 0.412, 0}, JointLimits{-1, 16.377});
  b.add_revolute({-3, 3, -0.001, -1}, JointLimits{-1, 0.154});
  b.add_prismatic({-1, -1, -1, -1}, {0, 1});
  b.add_revolute({0, -1, -1, -1}, JointLimits{0.011, 0.244});
  b.add_revolute({0, -6, 0, -1}, JointLimits{0, 28.716});
  b.add_revolute({-1, -1, -1, -1}, JointLimits{0, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << 0, 0, 0, 0.011, 0, 0;
  expect_recovers(robot, q);
}

TEST(AnalyticFuzzFindings, AnIllConditionedThreeParallelArmKeepsEveryFamily) {
  // Joint 5's axis 1 deg from parallel to joints 2-4: the rank is ill-conditioned, each of joint 1's
  // four roots gives up to three values of joint 5, and the families' capacity of eight dropped the
  // fourth root's, the generating configuration's: no solution at all.
  RobotBuilder b;
  b.add_revolute({0.4, -0.001, -1, -225});
  b.add_revolute({-1, M_PI, -1, 0.017476});
  b.add_revolute({0.017476, M_PI, 0.017476, 0.017476});
  b.add_revolute({0.017476, 0.017476, 0.017476, 0.017476});
  b.add_revolute({0.017476, 0.017476, 0.017476, 0.017476});
  b.add_revolute({0.01745, -4, -1, -1});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  Eigen::VectorXd q(6);
  q << -1, -1, -1, -1, 1.9213319398184368, -1;
  expect_recovers(robot, q);
}

// FUZZING.md, finding 35: a three-parallel arm whose joints 0, 4 and 5 are nearly parallel to one
// another (twists of 0.0012, 0.017 and 2.5e-4 rad), at its stretched elbow (joint 2 at 0). Its
// families (joints 0, 4 and 5) are known to about 1e-5 there, and the elbow's equation missed its
// tangency by 2.2e-5 (relative), beyond kBackTolerance: no elbow root, no candidate, and an empty
// set called complete for a reachable target. AutoSolver took that for proof: unreachable.
TEST(AnalyticFuzzFindings, AStretchedElbowAfterAnIllConditionedFamily) {
  RobotBuilder b;
  b.convention(DhConvention::modified);
  b.add_revolute({0, 24.832000000000001, 0, 0});
  b.add_revolute({11.52, -0.001196, 8.697000000000001, 1.343});
  b.add_revolute({23.488, M_PI, 0, 3.259949190066491e-311});
  b.add_revolute({-12.282999999999999, 0, 1.98, 23.301000000000002});
  b.add_revolute({-3.7749999999999999, 6.3000000000000007, 1.28, 0});
  b.add_revolute({4.4999999999999996e-05, 0.00025099999999999998, 0, 28.672000000000001});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  for (const double q2 : {0.0, 1e-5, -1e-3}) {
    SCOPED_TRACE(q2);
    Eigen::VectorXd q(6);
    q << 0, 0.24399999999999999, q2, 1.6975559215387577, -1.9088146928204139, 0.252;
    IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all_without_copies(robot, req);
    EXPECT_EQ(sols.method, SolveMethod::closed_form);
    expect_all_verified(robot, req, sols);
    double best = INFINITY;
    for (const IkSolution& s : sols) best = std::min(best, wrapped_distance(robot, q, s.q));
    // Near the stretched elbow the configurations within 1e-10 of the target spread along the
    // singular direction (the conditioning at q2 = 0 is 2e-17). At the singularity itself the
    // elbow's double root now verifies; 1e-5 from it its polish does not converge, and the set says
    // that it is what was found (LM's top-up finds nothing there either).
    if (q2 == 0.0 || sols.complete) {
      EXPECT_LE(best, 1e-4);
    }
    EXPECT_FALSE(sols.complete && sols.empty());
    IkWorkspace ws(robot);
    req.start = q;
    EXPECT_EQ(AutoSolver().solve(robot, req, ws).status, IkStatus::converged);
  }
}

TEST(AnalyticFuzzFindings, AHeldChainsWristCentreNearItsFirstAxis) {
  // A 7-DoF spherical-shoulder-wrist arm whose consecutive axes lie nearly parallel (twists of
  // 1e-6, 0.0087 and 0.001 rad beside 1.28), joint 1 held. The wrist centre is 1.8e-5 m from axis
  // 2 (the held chain's first) on a 17.5 m arm, where joint 2's angle carries the errors of the
  // joints before it: 3.6e-5 rad off, and the wrist (twists 0.0087 and 1.28 rad, all three joints
  // at 0: at its tangency) missed by 2.5e-3 of its SP4's coefficients. No wrist for any position,
  // and an empty set called complete (FUZZING.md, finding 36).
  Transform tool = Transform::Identity();
  tool.matrix() << 0.049704975788677538, -0.96043595243226998, -0.27402955435019305, 0, 0.16608171991283779,
      0.27849687087927416, -0.94596847475021417, 0, 0.98485850643259443, 0.0015080404408830917, 0.17335353507035264,
      0.002, 0, 0, 0, 1;
  RobotBuilder b;
  b.tool(tool);
  b.add_revolute({0, 1e-6, 0, 1.28});
  b.add_revolute({0, 0.008699, 0, 0});
  b.add_revolute({0, 1.28, 17.453, 0.008699});
  b.add_revolute({0.191, 0.001, 0, 0.006144});
  b.add_revolute({0, 0.008699, 0.063, 0});
  b.add_revolute({0, 1.28, 0, 0});
  b.add_revolute({0, 1.28, 17.453, 0.008699});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_shoulder_wrist);
  SolveAllOptions o;
  o.locked_joint = 0;
  o.locked_value = 0.063;
  o.periodic_copies = false;
  AutoOptions ao;
  ao.locked_joint = 0;
  ao.locked_value = 0.063;
  for (const double wrist : {0.0, 1e-6, 1e-3}) {
    SCOPED_TRACE(wrist);
    Eigen::VectorXd q(7);
    q << 0.063, -1.8, 1.7375199473384015, 0.65651805583857803, wrist, wrist, wrist;
    IkRequest req = request_for(fk(robot, q));
    const IkSolutions found = solve_all(robot, req, o);
    EXPECT_EQ(found.method, SolveMethod::closed_form);
    // LM's restarts top up a set not known complete: their solutions meet its tolerances.
    expect_all_verified(robot, req, found, 1e-6);
    // Joint 2 is taken as free too (near its axis), so the set is what was found.
    EXPECT_FALSE(found.complete);
    // From the generating configuration, joint 2 free at the start's value leads to it.
    req.start = q;
    const IkSolutions from_q = solve_all(robot, req, o);
    expect_all_verified(robot, req, from_q, 1e-6);
    double best = INFINITY;
    for (const IkSolution& s : from_q) best = std::min(best, wrapped_distance(robot, q, s.q));
    EXPECT_LE(best, 1e-9);
    IkWorkspace ws(robot);
    EXPECT_EQ(AutoSolver(ao).solve(robot, req, ws).status, IkStatus::converged);
  }
}

/// The closed form's sets as it gives them: one attempt of the numerical top-up, no 2-pi copies.
SolveAllOptions single_attempt() {
  SolveAllOptions o;
  o.periodic_copies = false;
  o.max_attempts = 1;
  return o;
}

/// An arm whose positioner is ill-conditioned (PositionerSetup::ill): on `targets` random targets
/// no set is empty and called complete, every solution verifies (LM's restarts top up a set not
/// known complete: to their tolerances), and from the generating configuration solve_all finds it
/// (within `near`, or what the target's rounding allows) and AutoSolver converges.
void expect_no_empty_set_called_complete(const Robot& robot, KinematicClass kind, int targets, double near) {
  ASSERT_EQ(robot.kinematic_class(), kind);
  const SolveAllOptions o = single_attempt();
  IkWorkspace ws(robot);
  Rng rng(5);
  Eigen::VectorXd q(robot.dof());
  IkSolutions sols(64);
  for (int i = 0; i < targets; ++i) {
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q));
    solve_all(robot, req, ws, sols, o);
    expect_all_verified(robot, req, sols, 1e-6);
    EXPECT_FALSE(sols.complete && sols.empty()) << q.transpose();
    req.start = q;
    solve_all(robot, req, ws, sols, o);
    double best = INFINITY;
    for (const IkSolution& s : sols) best = std::min(best, wrapped_distance(robot, q, s.q));
    // Or as near as the target's rounding (1e-15 of the reach) allows, where that is further.
    EXPECT_LE(best, std::max(near, recoverable(robot, q, -1, 1e-15 * (1 + robot.reach_bound())))) << q.transpose();
    EXPECT_EQ(AutoSolver().solve(robot, req, ws).status, IkStatus::converged) << q.transpose();
  }
}

TEST(AnalyticFuzzFindings, ARoughRankOneRootIsFlagged) {
  // Axes 1 and 2 1e-6 m apart and 2.5e-4 rad from parallel (modified D-H): joint 1's two invariant
  // equations are read as rank one, and the part the reading drops (3.5e-5) over the equation's
  // slope is 0.072 rad. The roots of joint 3 came 7e-3 rad off, neither led to a position, and the
  // set was empty and called complete, for 29 % of random targets (AutoSolver: unreachable). Such
  // a root is now flagged: the set is what was found (FUZZING.md, finding 37).
  Transform base = Transform::Identity();
  base.matrix() << 1, 0, 0, 0.007, 0, 0.99181917870405556, -0.12765076088614874, 6.149, 0, 0.12765076088614874,
      0.99181917870405556, 0, 0, 0, 0, 1;
  RobotBuilder b;
  b.convention(DhConvention::modified).base(base);
  b.add_revolute({1e-6, 0, 0, 0.009214});
  b.add_revolute({1e-6, 0.000254, 1e-6, 0.000254});
  b.add_revolute({0.005, 1.28, 17.453, 0.008699});
  b.add_revolute({0.063, 0, 0, 0});
  b.add_revolute({0, M_PI / 2, 0, 0});
  b.add_revolute({0, M_PI / 2, 0, 0});
  const Robot robot = b.build();
  expect_no_empty_set_called_complete(robot, KinematicClass::spherical_wrist, 200, 1e-9);
  // The fuzzer's configuration, 1e-6 from the wrist singularity.
  Eigen::VectorXd q(6);
  q << -1.3023706143591731, -0.1, -2.2654824574366899, -2.4577301999614605, 1e-6, 0.4;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all_without_copies(robot, req);
  EXPECT_FALSE(sols.complete);
  expect_all_verified(robot, req, sols, 1e-6);
}

TEST(AnalyticFuzzFindings, ANearlyRankOnePositionerWithNoPositionIsNotComplete) {
  // Axes 1 and 2 1e-6 m apart and 1e-6 rad from parallel (modified D-H): joint 1's equations are
  // read as rank one, with rows of about 1e-6. Joint 3's root, 1.4e-4 rad off (within its spread),
  // moved the dominant equation's right side by 1.7 times its coefficients' size, and its SP4 had
  // no root: an empty set called complete for 710 of 1,000 random targets, and AutoSolver, even
  // from the generating configuration, said unreachable. An ill-conditioned positioner with no
  // candidate now leaves the set what was found (FUZZING.md, finding 38).
  RobotBuilder b;
  b.convention(DhConvention::modified);
  b.add_revolute({17.453, -1.28, 0.063, 1.28});
  b.add_revolute({1e-6, 1e-6, 0.5, 0.000254});
  b.add_revolute({1e-6, M_PI / 2, 17.453, 1.28});
  b.add_revolute({0.005, M_PI / 2, 0.5, 0});
  b.add_revolute({0, 0.008699, 0, 0});
  b.add_revolute({0, 1.28, 0.005, 0});
  expect_no_empty_set_called_complete(b.build(), KinematicClass::spherical_wrist, 200, 1e-9);
}

TEST(AnalyticFuzzFindings, AnIllConditionedPositionerWithNoCandidateIsNotComplete) {
  // Every axis within about 1e-6 m of one point: the wrist centre stays 1e-6 m from axes 1 and 2
  // wherever the arm is, and joint 1's two equations are ill-conditioned (rows of 1e-6). Joint 3's
  // equation is then a near-tangency whose terms cancel to 1e-35 of nothing: for 18 of 1,000
  // random targets it had no root, and the set was empty and called complete (AutoSolver, even
  // from the generating configuration: unreachable). FUZZING.md, finding 38.
  RobotBuilder b;
  b.add_revolute({1e-6, 1e-6, 0.191, -1.28});
  b.add_revolute({0, 0.3, 0, 0.3});
  b.add_revolute({1e-6, 0.008699, 0, M_PI});
  b.add_revolute({0, 0.3, 0, 0});
  b.add_revolute({0, 0.3, 0, 0});
  b.add_revolute({0.5, 0.008699, 1, 0});
  // Ill-conditioned everywhere: the configurations within 1e-10 of a target spread by up to 8.7e-6
  // rad (the nearest solution to the generating configuration, over these 1,000).
  expect_no_empty_set_called_complete(b.build(), KinematicClass::spherical_wrist, 1000, 1e-4);
}

TEST(AnalyticFuzzFindings, ARankOneEquationKnownToTheTargetsRounding) {
  // A 7-DoF arm with an 11.6 m tool, joint 3 held, its joints 4 and 5 0.00024 rad from parallel
  // and joint 4 at a tangent root of its rank-one equation: the equation (terms of 0.4, a value of
  // 1.9e-7 where they cancel) was 87 ulps of its terms off, the target's rounding carried through
  // the tool, against a tolerance of 16. No root, and an empty set called complete (FUZZING.md,
  // finding 39).
  RobotBuilder b;
  b.add_revolute({0, -M_PI / 2, 0.34, 0}, JointLimits{0, 1.0758896606283591e-308});
  b.add_revolute({0, 1.6957963261546221, 0, 0}, JointLimits{0.1, 1.992});
  b.add_revolute({0, -1.5707944194462637, 0.001, 0}, JointLimits{0.038, 0.1});
  b.add_revolute({0, 0.00023752396567320515, 0, 0}, JointLimits{0, 16.584});
  b.add_revolute({0, -1.5707966526559343, 0.4, 0}, JointLimits{0, 0});
  b.add_revolute({0, M_PI / 2, 0, 0}, JointLimits{0, 0});
  b.add_revolute({0, 0, -11.588, -0.016377}, JointLimits{0, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_shoulder_wrist);
  Eigen::VectorXd q(7);
  q << 0, 0.1, 0.038, 0, 0, 0, 0;
  const IkRequest req = request_for(fk(robot, q));
  SolveAllOptions o;
  o.periodic_copies = false;
  o.locked_joint = 2;
  o.locked_value = 0.038;
  const IkSolutions sols = solve_all(robot, req, o);
  EXPECT_EQ(sols.method, SolveMethod::closed_form);
  expect_all_verified(robot, req, sols, 1e-6);
  double best = INFINITY;
  for (const IkSolution& s : sols) best = std::min(best, wrapped_distance(robot, q, s.q));
  EXPECT_LE(best, 1e-9);
}

TEST(AnalyticProperty, NearDegenerateSphericalWristTables) {
  // Spherical-wrist tables whose lengths and twists come from the fuzzer's palette (1e-6 m and
  // 1e-6 rad beside 17.45 m and 1.28 rad: axes nearly parallel, nearly meeting, nearly one), 20
  // random targets each, every fourth 1e-6 from the wrist singularity. No set is empty and called
  // complete, and a complete set at a regular configuration holds the generating one (to 1e-13
  // over the conditioning, as fuzz_analytic asks). Findings 37 to 39 and 42 came from this
  // family; with DHIK_TEST_CASES at 40,000 its open cases show (FUZZING.md, finding 43).
  const double lengths[] = {0, 0, 1e-6, 0.005, 0.063, 0.191, 0.5, 1, 17.453};
  const double twists[] = {0, 1e-6, 2.54e-4, 0.008699, 1.28, M_PI / 2, M_PI / 2, M_PI, -1.28, 0.3};
  const double wrist_twists[] = {M_PI / 2, M_PI / 2, 1.28, 0.3, -M_PI / 2, 0.008699};
  Rng rng(38);
  auto pick = [&](const auto& values) { return values[rng.next() % std::size(values)]; };
  int classified = 0;
  for (int t = 0; t < test::cases(1500); ++t) {
    RobotBuilder b;
    const bool modified = rng.next() & 1;
    b.convention(modified ? DhConvention::modified : DhConvention::standard);
    for (int i = 0; i < 3; ++i) b.add_revolute({pick(lengths), pick(twists), pick(lengths), pick(twists)});
    if (modified) {
      b.add_revolute({pick(lengths), pick(twists), pick(lengths), 0});
      b.add_revolute({0, pick(wrist_twists), 0, 0});
      b.add_revolute({0, pick(wrist_twists), pick(lengths), 0});
    } else {
      b.add_revolute({0, pick(wrist_twists), pick(lengths), 0});
      b.add_revolute({0, pick(wrist_twists), 0, 0});
      b.add_revolute({pick(lengths), pick(twists), pick(lengths), 0});
    }
    const Robot robot = b.build();
    if (robot.kinematic_class() != KinematicClass::spherical_wrist || robot.reach_bound() > 100) continue;
    ++classified;
    IkWorkspace ws(robot);
    IkSolutions sols(64);
    SolveAllOptions o;
    o.max_attempts = 1;
    o.periodic_copies = false;
    for (int k = 0; k < 20; ++k) {
      Eigen::VectorXd q(6);
      for (int i = 0; i < 6; ++i) q[i] = rng.uniform(-M_PI, M_PI);
      if (k % 4 == 1) q[4] = 1e-6;
      IkRequest req = request_for(fk(robot, q));
      req.max_iterations = 500;
      solve_all(robot, req, ws, sols, o);
      if (!sols.complete) continue;
      ASSERT_FALSE(sols.empty()) << "table " << t << " q " << q.transpose();
      const test::SingularValues sv = test::jacobian_singular_values(robot, q);
      const double cond = sv.smallest / sv.largest;
      if (!(cond > 1e-6)) continue;
      double best = INFINITY;
      for (const IkSolution& s : sols) best = std::min(best, wrapped_distance(robot, q, s.q));
      EXPECT_LE(best, std::max(1e-9, 1e-13 / cond)) << "table " << t << " q " << q.transpose();
    }
  }
  EXPECT_GT(classified, test::cases(1500) / 2);
}

TEST(AnalyticFuzzFindings, NearSingularPositionsWithNoWristAreNotComplete) {
  // Axes 1 and 2 parallel and axis 3 1e-6 rad from them: every position of the wrist centre is
  // near a shoulder singularity. At q5 = 1e-6, with wrist twists of 0.3 rad, the wrist's SP4 is
  // near its tangency, and for some targets neither position gave a wrist: an empty set called
  // complete (FUZZING.md, finding 42, from AnalyticProperty.NearDegenerateSphericalWristTables'
  // scan at 6,000 tables).
  RobotBuilder b;
  b.add_revolute({0.063, 0, 0.5, 1e-6});
  b.add_revolute({0.5, 1e-6, 17.453, M_PI});
  b.add_revolute({0, 1.28, 0.191, -1.28});
  b.add_revolute({0, 0.3, 1, 0});
  b.add_revolute({0, 0.3, 0, 0});
  b.add_revolute({1e-6, M_PI / 2, 0.005, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  const SolveAllOptions o = single_attempt();
  IkWorkspace ws(robot);
  IkSolutions sols(64);
  Rng rng(42);
  Eigen::VectorXd q(6);
  for (int i = 0; i < 400; ++i) {
    random_configuration(robot, rng, q);
    q[4] = 1e-6;
    IkRequest req = request_for(fk(robot, q));
    solve_all(robot, req, ws, sols, o);
    expect_all_verified(robot, req, sols, 1e-6);
    EXPECT_FALSE(sols.complete && sols.empty()) << q.transpose();
  }
}

TEST(AnalyticFuzzFindings, ACandidateNewtonOvershootsIsRefined) {
  // A modified-D-H spherical-wrist arm with axes 2 and 3 1e-6 m apart and a 17.45 m upper arm:
  // joint 1's equations ill-conditioned, and joint 3's roots 8e-4 rad off (1e-6 m). At
  // conditionings of 1e-5 Newton's first step from such a candidate raised the error, the polish
  // gave up, and a set called complete missed the generating configuration (0.74 rad to the
  // nearest solution). Such a candidate now gets Levenberg-Marquardt's steps (FUZZING.md, finding
  // 43, from AnalyticProperty.NearDegenerateSphericalWristTables at 40,000 tables).
  RobotBuilder b;
  b.convention(DhConvention::modified);
  b.add_revolute({0.5, 2.54e-4, 0.5, 1.28});
  b.add_revolute({1e-6, M_PI / 2, 0, M_PI / 2});
  b.add_revolute({17.453, 1.28, 1e-6, 0.3});
  b.add_revolute({0.005, M_PI / 2, 0.005, 0});
  b.add_revolute({0, M_PI / 2, 0, 0});
  b.add_revolute({0, 1.28, 0.191, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  const SolveAllOptions o = single_attempt();
  IkWorkspace ws(robot);
  IkSolutions sols(64);
  Rng rng(43);
  Eigen::VectorXd q(6);
  q << 2.4995754249886826, 1.3404028428639245, -2.8250141578075105, 2.3823090541413547, -0.31349542575159806,
      0.78088509559289543;
  for (int i = 0; i < 200; ++i) {
    if (i > 0) random_configuration(robot, rng, q);
    const IkRequest req = request_for(fk(robot, q));
    solve_all(robot, req, ws, sols, o);
    expect_all_verified(robot, req, sols, 1e-6);
    const test::SingularValues sv = test::jacobian_singular_values(robot, q);
    if (!sols.complete || !(sv.smallest > 1e-6 * sv.largest)) continue;
    EXPECT_TRUE(contains(robot, sols, q, std::max(1e-9, 1e-13 * sv.largest / sv.smallest))) << q.transpose();
  }
}

TEST(AnalyticFuzzFindings, AnIllConditionedThreeParallelArmWithNoCandidateIsNotComplete) {
  // A three-parallel arm whose axes 5 and 6 lie 1e-6 and 0.0087 rad from the parallel ones: joint
  // 1's two equations ill-conditioned, and for 520 of 1,000 random targets no candidate: an empty
  // set called complete, and AutoSolver, from the generating configuration too, unreachable
  // (FUZZING.md, finding 40; the fuzzer's configuration, all joints at 0, is its reproducer).
  RobotBuilder b;
  b.add_revolute({0.017, M_PI / 2, 0.089159, 0});
  b.add_revolute({-0.425, 0, 0, 0});
  b.add_revolute({-0.39225, 0, 17.453, 0.008699});
  b.add_revolute({0.191, 1e-6, 0, 1.28});
  b.add_revolute({-18.899, 0.008699, 0.063, -1.154});
  b.add_revolute({16.312, 0.001, 0, 0});
  expect_no_empty_set_called_complete(b.build(), KinematicClass::three_parallel, 200, 1e-9);
}

TEST(AnalyticFuzzFindings, AStalledPolishGoesOnUndamped) {
  // Axes 2 to 4 parallel, axis 5 0.011 rad from them and axis 6 1e-6 m off axis 5, a tool 30.7 m
  // out: J's smallest singular value 2.2e-6 against 74, below the polish's damping (1e-14 of J J^T's
  // trace). At q = 0 the damped steps stalled at 7.6e-11 rad, verified but 3.5e-5 rad from the
  // generating configuration, in a set called complete with no flag (FUZZING.md, finding 41). A
  // stall above 1e-12 now goes on with Newton's own steps: within 1e-12 of the reach, and the
  // generating configuration as near as the target's digits allow.
  Transform tool = Transform::Identity();
  tool.matrix() << 0.97032068882687594, -0.23185146164048037, 0.068721616466072027, -30.72, 0.24157145053749965,
      0.9422781617019369, -0.23185146164048037, 0, -0.010999778168008754, 0.24157145053749965, 0.97032068882687594, 0,
      0, 0, 0, 1;
  RobotBuilder b;
  b.tool(tool);
  b.add_revolute({0.011, 0.244, 0.011, 0.244});
  b.add_revolute({0.244, 0, 0.244, 0.011});
  b.add_revolute({0.244, 0, 0.244, 0.011});
  b.add_revolute({0.244, 0.011, -0.003839, 0.254});
  b.add_revolute({1e-6, 0.253, 2e-6, 0.252});
  b.add_revolute({0, 0, 0, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  Rng rng(41);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  for (int i = 0; i < 100; ++i) {
    if (i > 0) random_configuration(robot, rng, q);
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all(robot, req);
    ASSERT_EQ(sols.method, SolveMethod::closed_form);
    if (!sols.complete) continue;
    expect_all_verified(robot, req, sols, 1e-12 * (1 + robot.reach_bound()));
    // The target's rounding on a 32 m arm: 1e-15 of its reach.
    EXPECT_TRUE(contains(robot, sols, q, recoverable(robot, q, -1, 1e-15 * (1 + robot.reach_bound()))))
        << q.transpose();
  }
}

TEST(AnalyticFuzzFindings, NearlyParallelShoulderAxesKeepTheirRoots) {
  // Axes 1 and 2 0.001 rad from parallel, 32 m apart along them: joint 3's equation is the
  // difference of two terms that nearly cancel (values about 1e-6), against a magnitude bound of
  // 4e7 that squared the worst case of its inputs. It was taken for identically zero, joint 3 for
  // free, and the closed form said it was complete with no solution.
  Transform base = Transform::Identity(), tool = Transform::Identity();
  base.matrix() << 0.87319830445628177, -0.48727477738055441, -0.009381493666039617, 0.1, 0.47703040785184297,
      0.85058048970277178, 0.2212573626383931, 0.136, -0.099833416646828155, -0.19767681165408388, 0.97517032720181596,
      0.3, 0, 0, 0, 1;
  tool.matrix() << 0.96664657544860977, -0.25106800976836435, -0.050589056567874234, 0.001, 0, -0.19752551576208857,
      0.98029774590321328, 0, -0.25611403353482032, -0.9476014589973325, -0.1909373633751433, 0.1, 0, 0, 0, 1;
  RobotBuilder b;
  b.base(base).tool(tool);
  b.add_revolute({2.048, 0.001, 0.006, 0});
  b.add_revolute({0.044, 0, -31.744, 768});
  b.add_revolute({-0.4, 1, 3.598, 1});
  b.add_revolute({0, 1, 1, 1});
  b.add_revolute({0, 1, 0, 1});
  b.add_revolute({1, 0.3, -0.4, 0.5});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << -0.013108, 0.0163, -1.024, 0.1, 0.1, 0;
  expect_recovers(robot, q);
}

TEST(AnalyticFuzzFindings, AnIllConditionedDoubleRootIsNotCalledComplete) {
  // Axes 1 and 2 2 mm apart at 17 m (the positioner's system nearly rank one) and the generating
  // configuration at a double root of the prismatic joint's equation: the root is 6e-5 m off, the
  // back-substitution multiplies that into 0.7 rad, and no candidate verifies. The closed form
  // said its empty set was complete; now a singular candidate that fails makes it "what was found",
  // LM's restarts top the set up, and AutoSolver goes on to LM.
  RobotBuilder b;
  b.add_revolute({-0.002048, 1.28, -17.453, 0.084}, JointLimits{-0.021332, 0});
  b.add_revolute({0, 0.1, 0, 0}, JointLimits{0, 511});
  b.add_prismatic({0, 0, 0, 0}, {-21.504, 24.672});
  b.add_revolute({0, M_PI / 2, 0.000289, 0}, JointLimits{-0.021332, -0.021332});
  b.add_revolute({0, -M_PI / 2, 0, 0.000684}, JointLimits{-0.021332, -0.021332});
  b.add_revolute({0, 0, M_PI, -0.021332}, JointLimits{-0.021332, -0.001109});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << 0, 0, 0, -0.021332, -0.021332, -0.001109;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  EXPECT_FALSE(sols.complete);
  EXPECT_GT(sols.attempts, 0);  // the top-up ran
  ASSERT_FALSE(sols.empty());   // and found the target's solutions
  // LM's solutions, within the request's 1e-6 (the zero-width limits of joints 4 and 5 keep the
  // polish from taking them further).
  expect_all_verified(robot, req, sols, 2e-6);
  EXPECT_TRUE(contains(robot, sols, q, 1e-5)) << sols.size() << " solutions";
  const IkResult r = AutoSolver().solve(robot, req);
  EXPECT_TRUE(r.ok());
  EXPECT_LE(reference_error(robot, req.target, r.q).position, 1e-6);
}

TEST(AnalyticFuzzFindings, ANearlyRankOneShoulderKeepsItsTangentRoot) {
  // Axes 1 and 2 a micrometre apart at 25 m: the positioner's system is read as rank one, and
  // joint 3's equation, which drops the weak row's 2e-6, put the generating configuration's tangent
  // (double) root 2e-5 beyond the circle: no root at all, and an empty set called complete. The
  // rank-one reading's own error (PositionerSetup::rank_slack) is now the equation's slack.
  Transform base = Transform::Identity();
  base.matrix() << 0.99999950000004167, -0.0009684155148952055, 0.00024934124644142845, 0, 0.00099999983333334168,
      0.96841519209001237, -0.24934116332767409, 25.6, 0, 0.24934128799830768, 0.96841567629781011, 0, 0, 0, 0, 1;
  RobotBuilder b;
  b.base(base);
  b.add_revolute({1e-6, 25.602, 25.6, 25.6});
  b.add_revolute({25.6, M_PI, 0.0256, 0});
  b.add_revolute({0.013674, 0, 0, 0.01024});
  b.add_revolute({0, M_PI / 2, 0, 0});
  b.add_revolute({0, M_PI / 2, 0, 0});
  b.add_revolute({0, 0, 0, 0.064});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  ASSERT_EQ(detail::closed_form_model(robot).spherical.pos.rank, detail::PositionerSetup::Rank::one);
  Eigen::VectorXd q(6);
  q << 0, 0, 0, 0.217, 0.032, 0;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  // The tangent's other back-substitution (the far shoulder) is no solution and fails: the set is
  // then "what was found", topped up by LM; the generating configuration comes from the closed form.
  EXPECT_TRUE(contains(robot, sols, q, recoverable(robot, q)));
  expect_all_verified(robot, req, sols);
}

TEST(AnalyticFuzzFindings, ANearlyParallelFirstAxisIsNoFreeJointWithoutDoubt) {
  // Axis 1 2e-4 rad from the three parallel axes of a 29 m arm: joint 0's equation fell within its
  // bound and joint 0 was taken as free (the wrist point on axis 1), at the start's value 0, where
  // the elbow has no root. The set was empty and called complete; the generating configuration
  // has joint 0 at 1.63. Now the set is "what was found", topped up by LM.
  Transform base = Transform::Identity();
  base.matrix() << 0.99970350090853866, 0.017513051188194635, -0.016917544422621118, 11.585000000000001,
      -0.017216596055847494, 0.99969839544651151, 0.017513051188194635, -0.017219999999999999, 0.017219148976109735,
      -0.017216596055847494, 0.99970350090853866, -0.017219999999999999, 0, 0, 0, 1;
  RobotBuilder b;
  b.base(base);
  b.add_revolute({-0.017358999999999999, 0.00018799999999999999, -17.400000000000002, -0.017219999999999999});
  b.add_revolute({0.003084, 0, 0.003084, 0.003084});
  b.add_revolute({0.003084, 0, 0.003084, 3.0840000000000001});
  b.add_revolute({0.003084, 0.003084, 0.003084, 0.011276});
  b.add_revolute({0.003084, -0.01722, -0.01722, -0.01722});
  b.add_revolute({-0.01722, -0.01722, -0.01722, -0.01736});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  Eigen::VectorXd q(6);
  q << 1.6295559215387598, 0.017, 2.236, 0, 0, 0;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  EXPECT_FALSE(sols.complete);
  EXPECT_FALSE(sols.empty());                   // LM's top-up finds the target's solutions
  expect_all_verified(robot, req, sols, 2e-6);  // at LM's tolerance (1e-6 m, 1e-6 rad by default)
  // AutoSolver took the empty "complete" set for proof and said unreachable at once; now LM runs.
  IkWorkspace ws(robot);
  const IkResult r = AutoSolver().solve(robot, req, ws);
  EXPECT_EQ(r.status, IkStatus::converged);
}

TEST(Analytic, ACopiedSetKeepsItsCapacity) {
  const Robot robot = io::load_robot("ur5");
  const IkRequest req = request_for(fk(robot, test::deg({10, -50, 60, -30, 40, 20})));
  IkSolutions a(700);
  IkWorkspace ws(robot);
  solve_all(robot, req, ws, a);
  const IkSolutions b = a;  // NOLINT(performance-unnecessary-copy-initialization): the copy is the test
  EXPECT_EQ(b.capacity(), 700u);
  EXPECT_EQ(b.size(), a.size());
  EXPECT_TRUE((b[3].q - a[3].q).isZero(0));
  IkSolutions c(1);
  c = a;
  EXPECT_EQ(c.capacity(), 700u);
  EXPECT_EQ(c.solutions().capacity() >= 700u, true);
}

// Where the closed form cannot know it has every solution, the set says "what was found", and the
// numerical top-up finds the rest (both reported by the audit of 2026-12-24; before, each said
// complete):
//  - stanford at q5 = 0, the free q4 taken from the start putting q6 past its limit (170 deg):
//    "unreachable", though q4 + q6 can be split within the limits;
//  - ur5 at q5 = 0, the free q6 taken from the start leaving the elbow no solution: none at all;
//  - kuka at q5 = 1e-8: the two wrists merged as one root, the flipped wrist (180 deg away) lost.
TEST(SolveAll, SingularWristsSayWhatWasFoundWhereASolutionMayBeMissing) {
  struct Case {
    const char* robot;
    std::array<double, 6> q;  // deg, and mm for stanford's joint 3
  };
  for (const Case& c :
       {Case{"stanford", {25.5902, -101.6892, 674.5177, -79.4719, 0, -110.3917}},
        Case{"ur5", {-83.1158, 333.6127, -307.7392, -136.2620, 0, 146.1820}}, Case{"kuka", {10, -40, 30, 20, 0, 15}}}) {
    SCOPED_TRACE(c.robot);
    const Robot robot = io::load_robot(c.robot);
    Eigen::VectorXd q = io::from_robot_units(robot, Eigen::Map<const Eigen::VectorXd>(c.q.data(), 6));
    const bool near = std::string(c.robot) == "kuka";
    if (near) q[4] = 1e-8;
    IkRequest req = request_for(fk(robot, q));
    if (near) req.start = q;  // started at a solution the set did not hold
    IkWorkspace ws(robot);
    IkSolutions sols;
    solve_all(robot, req, ws, sols);
    EXPECT_EQ(sols.method, SolveMethod::closed_form);
    EXPECT_FALSE(sols.complete);
    ASSERT_EQ(sols.status, IkStatus::converged);
    EXPECT_TRUE(sols[0].within_limits);
    if (near) {
      EXPECT_TRUE(contains(robot, sols, q, 1e-6)) << "the generating configuration";
    }
    EXPECT_EQ(AutoSolver().solve(robot, req, ws).status, IkStatus::converged);
  }
}

// A free joint whose value, the start's, leaves its partial solution no candidate: the set is
// what was found, not complete. A spherical wrist whose twists are 45 deg reaches only some
// orientations; with the wrist centre on axis 0, joint 0 is free, and at the start's value 0 the
// wrist could not reach the target's orientation (generated at joint 0 = -2): the set was empty
// and called complete, and AutoSolver said unreachable (review of 2026-12-24, the twin of the
// finding above). The same arm with right-angle twists reaches every orientation: its set, joint 0
// at the start's value, stays complete.
TEST(SolveAll, AFreeJointThatLeavesNoCandidateMakesTheSetIncomplete) {
  for (const double twist : {M_PI / 4, M_PI / 2}) {
    SCOPED_TRACE(twist);
    RobotBuilder b;
    b.add_revolute({0, M_PI / 2, 0.5, 0});
    b.add_revolute({0.4, 0, 0, 0});
    b.add_revolute({0, M_PI / 2, 0, 0});
    b.add_revolute({0, -twist, 0.4, 0});
    b.add_revolute({0, twist, 0, 0});
    b.add_revolute({0, 0, 0.1, 0});
    const Robot robot = b.build();
    ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
    Eigen::VectorXd q(6);
    q << -2, 1.2, 3 * M_PI / 2 - 2 * 1.2, -1, 3, 1;  // equal links: this q2 puts the wrist centre above the shoulder
    const Transform target = fk(robot, q);
    const Eigen::Vector3d centre = target.translation() - 0.1 * target.linear().col(2);
    ASSERT_LT(centre.head<2>().norm(), 1e-12) << "the wrist centre on axis 0";
    const IkRequest req = request_for(target);
    IkWorkspace ws(robot);
    IkSolutions sols;
    solve_all(robot, req, ws, sols);
    ASSERT_EQ(sols.method, SolveMethod::closed_form);
    ASSERT_FALSE(sols.empty());
    if (twist < 1) {
      EXPECT_FALSE(sols.complete);
      expect_all_verified(robot, req, sols, 2e-6);  // LM's top-up, at its tolerance
    } else {
      EXPECT_TRUE(sols.complete);
      EXPECT_EQ(sols.distinct, 4);
      expect_all_verified(robot, req, sols, 1e-10);
      for (const IkSolution& s : sols) EXPECT_EQ(s.q[0], 0.0) << "joint 0 free, at the start's value";
    }
    const IkResult r = AutoSolver().solve(robot, req, ws);
    EXPECT_EQ(r.status, IkStatus::converged);
  }
}

// A wrist whose twists are not right angles is singular where its three axes are coplanar, with
// axes 4 and 6 not in line: there joint 5's two values merge. 3e-6 rad from it (joint 5's values
// 6e-6 apart, neither near-double by the root finder's test) the two solutions were not flagged;
// now the wrist label's product, det[h4, h5, h6], within 1e-5 flags them (as does their distance,
// within 2e-5), and 1e-3 away nothing does.
TEST(AnalyticSingular, AWristWhoseAxesAreCoplanarIsSingular) {
  RobotBuilder b;
  b.add_revolute({0, M_PI / 2, 0.5, 0});
  b.add_revolute({0.4, 0, 0, 0});
  b.add_revolute({0.05, M_PI / 2, 0, 0});
  b.add_revolute({0, 0.6, 0.4, 0});
  b.add_revolute({0, -1.1, 0, 0});
  b.add_revolute({0, 0, 0.1, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << 0.3, 0.7, -0.4, 1.1, 0, -0.6;
  // Joint 5 where det[h4, h5, h6] (the angular Jacobian's last three columns) vanishes.
  auto det = [&](double v) {
    Eigen::VectorXd x = q;
    x[4] = v;
    Jacobian j;
    fk_jacobian(robot, x, j);
    return Eigen::Vector3d(j.block<3, 1>(3, 3)).dot(Eigen::Vector3d(j.block<3, 1>(3, 4)).cross(j.block<3, 1>(3, 5)));
  };
  const double coplanar = first_root(det);  // det: A cos + B sin
  for (const double off : {3e-6, 1e-3}) {
    SCOPED_TRACE(off);
    q[4] = coplanar + off;
    const IkRequest req = request_for(fk(robot, q));
    const IkSolutions sols = solve_all_without_copies(robot, req);
    ASSERT_EQ(sols.method, SolveMethod::closed_form);
    expect_all_verified(robot, req, sols);
    ASSERT_TRUE(contains(robot, sols, q, 1e-6));
    int near = 0, flagged = 0;  // the solutions of q's position (joints 1-3 as q's)
    for (const IkSolution& s : sols) {
      if (wrapped_distance(robot, Eigen::VectorXd(s.q.head<3>()), Eigen::VectorXd(q.head<3>())) > 1e-6) continue;
      ++near;
      flagged += s.singular;
    }
    EXPECT_EQ(near, 2) << "joint 5's two values";
    EXPECT_EQ(flagged, off < 1e-5 ? 2 : 0);
  }
}

// Two distinct solutions within 2e-5 of each other (a near-double root, here of a three-parallel
// arm whose axes 5 and 6 do not meet, at a crossing of its singular set that no named test sees:
// found by the property test below) are both flagged singular.
TEST(AnalyticSingular, TwoSolutionsOfANearDoubleRootAreSingular) {
  Transform base = Transform::Identity(), tool = Transform::Identity();
  base.matrix() << -0.22527148286799847, -0.10932246148434221, 0.96814325304753202, -0.23384089816414289,
      0.41111678391003209, -0.91155367752213645, -0.007272068711243973, -0.18465176825385593, 0.88330954313531851,
      0.39638175085499783, 0.25029134742376008, 0.24483377585643634, 0, 0, 0, 1;
  tool.matrix() << -0.82099826951495414, -0.33122235120630311, -0.46503074684887152, -0.10508420030211441,
      -0.56918699386611638, 0.53845282903500158, 0.62136520414153951, -0.11640630820883945, 0.044587077355489273,
      0.77482921019123419, -0.63059629523755034, 0.0084152160020020683, 0, 0, 0, 1;
  RobotBuilder b;
  b.base(base).tool(tool);
  b.add_revolute({0.49894923521356038, 1.2598926750183199, 0.29109271548989596, -1.5316367655424916});
  b.add_revolute({0.5143811447864084, 0, -0.067794787312515481, 2.2460170067119041});
  b.add_revolute({-0.30221390569777051, 0, -0.27371594759676726, -2.4291057025413001});
  b.add_revolute({-0.11034703665219198, -2.6970498591689394, 0.018913964665916161, -2.5921828047556685});
  b.add_revolute({0.52284429050039349, -2.7323240264302644, 0.018099494339600397, -1.6493408282144328});
  b.add_revolute({0.32229018171881585, -1.9206113223929158, -0.21304320634900853, -0.69231240704667663});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  Eigen::VectorXd q(6);
  q << 3.0529766994278358, 1.8275198704570768, -0.30260770226817213, -0.26951197819121697, -2.2152310645883961,
      0.29508275237607862;
  const IkRequest req = request_for(fk(robot, q));
  const IkSolutions sols = solve_all_without_copies(robot, req);
  ASSERT_EQ(sols.method, SolveMethod::closed_form);
  expect_all_verified(robot, req, sols);
  int pair = 0, flagged = 0, others = 0, others_flagged = 0;
  for (const IkSolution& s : sols) {
    const bool in_pair = wrapped_distance(robot, q, s.q) < 1e-4;
    (in_pair ? pair : others) += 1;
    (in_pair ? flagged : others_flagged) += s.singular;
  }
  EXPECT_EQ(pair, 2);
  EXPECT_EQ(flagged, 2);
  EXPECT_GT(others, 0);
}

/// q's target at a singular configuration of a closed-form arm, solved without the 2-pi copies
/// (holding what `o` and `ao` hold): a set that is not empty, every solution verified to LM's
/// tolerance (the top-up of a set not known complete), q among them within `within` (0: not asked),
/// and AutoSolver converged. The set, for the caller's own checks.
IkSolutions expect_solved_at_singular(const Robot& robot, const Eigen::VectorXd& q, SolveAllOptions o = {},
                                      const AutoOptions& ao = {}, double within = 1e-6) {
  const IkRequest req = request_for(fk(robot, q));
  IkWorkspace ws(robot);
  IkSolutions sols;
  o.periodic_copies = false;
  solve_all(robot, req, ws, sols, o);
  EXPECT_EQ(sols.method, SolveMethod::closed_form);
  EXPECT_FALSE(sols.empty());
  expect_all_verified(robot, req, sols, 2e-6);
  if (within > 0) {
    EXPECT_TRUE(contains(robot, sols, q, within));
  }
  EXPECT_EQ(AutoSolver(ao).solve(robot, req, ws).status, IkStatus::converged);
  return sols;
}

// Three-parallel arms whose wrist twists are 1 rad, with axis 6 parallel to the arm's axes (joint
// 5 where axes 4 and 6 come in line: found by fuzz_analytic, 2026-12-24). Joint 0's root is
// near-double there, 1.4e-8 off, and joint 5's value came from that error's direction (0.28 rad
// instead of -1): no elbow root, and an empty set called complete. Joint 5 within kNearFreeSine of
// free is now also taken as free: the set is what was found, and holds solutions. On the second arm
// (modified D-H) the near-double root came out as two roots 7.5e-8 apart, neither flagged: a set of
// 2 called complete, without the generating configuration's family; such roots are now near-double.
TEST(AnalyticSingular, AThreeParallelWristInLineIsNotACompleteSetWithoutIt) {
  for (const bool modified : {false, true}) {
    SCOPED_TRACE(modified);
    RobotBuilder b;
    if (modified) b.convention(DhConvention::modified);
    const double a0 = modified ? -28.014 : 29.041, theta0 = modified ? -1e-6 : -1;
    const std::array<double, 6> twist =
        modified ? std::array<double, 6>{-0.11, -1, 0, M_PI, -1, -1} : std::array<double, 6>{-1, 0, 0, -1, -1, -1};
    for (int i = 0; i < 6; ++i)
      b.add_revolute({i == 0 ? a0 : -1, twist[static_cast<std::size_t>(i)], -1, i == 0 ? theta0 : -1});
    const Robot robot = b.build();
    ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
    Eigen::VectorXd q(6);
    q << -1, modified ? -1 : -0.001, -1, -1, -2.1415926535897922, -1;
    const auto sv = test::jacobian_singular_values(robot, q);
    ASSERT_LT(sv.smallest, 1e-12 * sv.largest) << "axes 4 and 6 in line";
    const IkSolutions sols = expect_solved_at_singular(robot, q, {}, {}, 0);
    EXPECT_FALSE(sols.complete);
    int free_wrist = 0;  // the closed form's, joint 5 free at the start's value (the middle: 0)
    for (const IkSolution& s : sols) free_wrist += s.singular && (s.free_joints & 32u) && s.q[5] == 0.0;
    EXPECT_GT(free_wrist, 0);
  }
}

// The same wrist in line on an arm whose axis 1 is 0.001 rad from the parallel axes (found by
// fuzz_analytic, 2026-12-24): joint 0's double root came out as two roots 2.6e-5 rad apart, too far
// apart for kNearDoubleRoots, though the equation between them vanished within 1e-18 of its terms
// (the rounding splits a double root by its square root). Neither was flagged, joint 5 came from
// noise, and an empty set was called complete. Such a pair is now near-double too (trig2_roots),
// and finding 12's rule applies.
TEST(AnalyticSingular, ADoubleRootSplitFarByTheRoundingIsNearDouble) {
  RobotBuilder b;
  b.tool(transform_from_xyz_abc({0.1, 0.05, 0.256}, {-0.001, 0, 0}));
  b.add_revolute({0, 0.001, -1, -0.1});
  b.add_revolute({-1, 0, -1, -1});
  b.add_revolute({-0.001, 0, -1, -1});
  b.add_revolute({-1, -1, -1, -2});
  b.add_revolute({-1, -1, -1, -1});
  b.add_revolute({-1, -1, -1, -1});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  Eigen::VectorXd q(6);
  q << -0.001, -1, -1, -1, -2.1415926535897922, -1;
  const IkSolutions sols = expect_solved_at_singular(robot, q, {}, {}, 0);
  EXPECT_FALSE(sols.complete);
}

// Joint 0 free where the wrist has no root at the start's value: a UR-type arm whose axes 5 and 6
// are tilted 0.109 and 0.095 rad (axis 4 to 5, 5 to 6) with a 1.57 m link between axes 4 and 5,
// at a configuration where joint 0's equation vanishes identically (the Jacobian's conditioning
// 7e-17: found by fuzz_analytic, 2026-12-25). The invariant equations there have rank one, and
// joint 4 has roots only where joint 0 keeps the dominant one's right side small: not at the start's
// 0, where the set was empty and called complete, and AutoSolver took that for proof: unreachable.
// The set is now incomplete, and LM's restarts find the continuum.
TEST(AnalyticSingular, AFreeJointWithoutAWristAtTheStartMakesTheSetIncomplete) {
  RobotBuilder b;
  b.add_revolute({0, M_PI / 2, 0.0445795, 0});
  b.add_revolute({-0.425, 0, 0, 0});
  b.add_revolute({-0.39225, 0, 0, 0});
  b.add_revolute({M_PI / 2, 0.10915, 0, 0});
  b.add_revolute({0, 0.09465, 0, 0});
  b.add_revolute({0, -0.763, -2.56, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  Eigen::VectorXd q(6);
  q << 0.3, -0.4, -0.080818813674637308, -0.6, 0.7, -0.8;
  const auto sv = test::jacobian_singular_values(robot, q);
  ASSERT_LT(sv.smallest, 1e-12 * sv.largest);
  const IkSolutions sols = expect_solved_at_singular(robot, q, {}, {}, 0);  // a continuum
  EXPECT_FALSE(sols.complete);
  for (const IkSolution& s : sols) EXPECT_TRUE(s.singular) << s.q.transpose();
}

// A rank-one reading's slack moves joint 3's root: a spherical wrist whose axes are 0.0087 rad
// apart (axis 4 to 5, 5 to 6), on a 37 m arm whose first common normal is 1e-6 m (found by
// fuzz_analytic, 2026-12-25). The positioner's equations count as rank one there (2.7e-8 of the
// arm's size, below kRankOne), and what that drops moved joint 3's root 6.3e-6 rad off; at q5 =
// 0.002 the wrist's SP4 is near its tangent, and missed by 2.6e-5 of its coefficients: an empty
// set called complete, AutoSolver unreachable. The root's spread now reaches the wrist's SP4.
TEST(AnalyticSingular, ARankOneReadingsSlackReachesTheWrist) {
  RobotBuilder b;
  b.add_revolute({1e-6, 1.28, 17.453, -0.005637});
  b.add_revolute({0, 41, -1, 0});
  b.add_revolute({2.048, 0, 6.149, 0});
  b.add_revolute({0, 0.008699, 0.191, 1.28});
  b.add_revolute({0, 0.008699, 0, 0});
  b.add_revolute({0, 1.28, 10.541, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[4] = 0.002048;
  const IkSolutions sols = expect_solved_at_singular(robot, q);
  for (const IkSolution& s : sols) EXPECT_TRUE(s.singular) << s.q.transpose();
}

// A prismatic joint 2 whose direction is 3e-7 rad from normal to axis 1: its travel comes from a
// division by that cosine, which magnifies the rounding 3e6 times (found by fuzz_analytic,
// 2026-12-25; joint 3's axis 1e-6 rad from axis 4, the Jacobian's conditioning 1e-14 at q = 0).
// Joint 3's equation missed its tangent by 2.2e-7, against terms of 1,800: no root, an empty set
// called complete, AutoSolver unreachable. The samples' magnitude now carries that division.
TEST(AnalyticSingular, APrismaticTravelFromASmallCosineKeepsItsTangent) {
  RobotBuilder b;
  b.add_revolute({0, -1.5707960128809813, -0.001, 29});
  b.add_prismatic({-25.519, -25.481, 16.347, 0}, {0, 0});
  b.add_revolute({0, 1e-6, 0.254, 1e-6});
  b.add_revolute({0, M_PI / 2, -0.96, -8.191});
  b.add_revolute({0, M_PI / 2, 0, 0.008699});
  b.add_revolute({0, 0, 0, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  const IkSolutions sols = expect_solved_at_singular(robot, Eigen::VectorXd::Zero(6));
  for (const IkSolution& s : sols) EXPECT_TRUE(s.singular) << s.q.transpose();
}

// A singular position whose wrist finds nothing makes the set incomplete: a 7-DoF arm with joint 1
// held at 0 and joint 2 at 0 (its limits [0, 0]: axes 1 and 3 in line), a 24.8 m upper arm, wrist
// twists of 0.26 and -0.13 rad, q6 = 0.0087 (the wrist near its tangent; the Jacobian's
// conditioning 6e-20: found by fuzz_analytic, 2026-12-25). The position, flagged singular, had
// joint 2 1.3e-6 rad off; the wrist's SP4 then missed by 4.8e-6 of its coefficients, and the set
// was empty and called complete. It is now what was found, and LM's restarts top it up.
TEST(AnalyticSingular, ASingularPositionWithoutAWristMakesTheSetIncomplete) {
  RobotBuilder b;
  b.add_revolute({0, -M_PI / 2, 0.34, 0}, JointLimits{-M_PI / 2, 0.4});
  b.add_revolute({0, M_PI / 2, 0, 0}, JointLimits{0, 0});
  b.add_revolute({0, -M_PI / 2, 0.4, 0}, JointLimits{M_PI / 2, 2.048});
  b.add_revolute({24.832, 6.149, 0, 0}, JointLimits{-1, 0});
  b.add_revolute({0, 0.261, 0, 0}, JointLimits{0, 0.126});
  b.add_revolute({0, 6.149, 0, 0}, JointLimits{-2.9670597283903604, 0});
  b.add_revolute({-1, 0, 0, 0}, JointLimits{0, 0.063});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_shoulder_wrist);
  Eigen::VectorXd q(7);
  q << 0, 0, M_PI / 2, 0, 0.008699, 0, 0.001;
  SolveAllOptions o;
  o.locked_joint = 0;
  o.locked_value = 0;
  AutoOptions ao;
  ao.locked_joint = 0;
  ao.locked_value = 0;
  const IkSolutions sols = expect_solved_at_singular(robot, q, o, ao, 0);
  EXPECT_FALSE(sols.complete);
  for (const IkSolution& s : sols) EXPECT_EQ(s.q[0], 0.0) << "joint 1 held";
}

// A rank-one reading's equation within its slack everywhere may vanish: a UR-type arm whose
// axis 1 and wrist twists are 0.0031 rad, axes 5 and 6 1.2e-5 rad apart, every offset 3.1 mm and
// a 11.3 m wrist link, at q = 0 (the Jacobian's conditioning 1e-8: found by fuzz_analytic,
// 2026-12-25). Its invariant equations read as rank one, and joint 0's equation was -3.7e-8 at
// every angle (terms of 25): no root, an empty set called complete. Within the reading's slack
// (ParallelSetup::rank_slack) it is now identically zero: joint 0 free, taken from the start.
TEST(AnalyticSingular, ARankOneEquationWithinItsSlackFreesTheJoint) {
  RobotBuilder b;
  constexpr double k = 0.003084;
  b.add_revolute({k, k, k, k});
  b.add_revolute({k, 0, k, k});
  b.add_revolute({k, 0, k, k});
  b.add_revolute({k, k, k, k});
  b.add_revolute({k, 1.2e-5, 11.264, 0});
  b.add_revolute({0, 0, 0, 0});
  Transform tool = Transform::Identity();
  tool.linear() << 0.99999048897415332, -0.0030744694646893324, 0.0030934768052089689, 0.0030839804453060612,
      0.99999051830611052, -0.0030744694646893324, -0.0030839951113195408, 0.0030839804453060612, 0.99999048897415332;
  tool.translation() << 3.072, k, k;
  b.tool(tool);
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  const IkSolutions sols = expect_solved_at_singular(robot, Eigen::VectorXd::Zero(6));
  EXPECT_FALSE(sols.complete);
}

// A wrist whose SP4 coefficients are 8.7e-9 (twists of 1e-6 and 0.0087 rad) sees the position's
// rounding: a 7-DoF arm, joint 3 held at 8.699, several joints on their limits (the Jacobian's
// conditioning 6e-16: found by fuzz_analytic, 2026-12-25). Joint 4's root, 1.3e-10 rad off by its
// equation's rounding over its slope, put the wrist's SP4 8e-5 of its coefficients beyond its
// tolerance: an empty set called complete. Such a wrist's positioner roots now carry that spread
// (PositionerSetup::root_spreads).
TEST(AnalyticSingular, ANearlyParallelWristSeesTheRootsRounding) {
  RobotBuilder b;
  b.add_revolute({0, -1.5707963305201869, 0.34, 0}, JointLimits{0.001, 0.191});
  b.add_revolute({0, 1.570796326797625, 0, 0}, JointLimits{0, 1.28});
  b.add_revolute({0, -1.570796200687715, 0.4, 0.512}, JointLimits{0.007, 8.699});
  b.add_revolute({0.002, 1.28, 17.453, 0.008699}, JointLimits{0, 0.063});
  b.add_revolute({0, 1e-6, 0, 1.28}, JointLimits{0, 1.28});
  b.add_revolute({0, 0.008683, 0, 0}, JointLimits{0.008699, 17.453});
  b.add_revolute({0, 1.28, 17.453, 0.008699}, JointLimits{0.001, 0.191});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_shoulder_wrist);
  Eigen::VectorXd q(7);
  q << 0.001, 1.28, 8.699, 0.008699, 0.063, 0.008699, 0.001;
  SolveAllOptions o;
  o.locked_joint = 2;
  o.locked_value = q[2];
  AutoOptions ao;
  ao.locked_joint = 2;
  ao.locked_value = q[2];
  const IkSolutions sols = expect_solved_at_singular(robot, q, o, ao, 1e-6);
  for (const IkSolution& s : sols) EXPECT_NEAR(std::remainder(s.q[2] - q[2], kTwoPi), 0, 1e-12) << "joint 3 held";
}

// A near-double root of joint 0 with no wrist at it makes the set incomplete: a UR-type arm whose
// axes 4 and 5 are 1e-6 rad apart and axes 5 and 6 0.0275 rad, at q = 0 (the Jacobian's
// conditioning 2e-17: found by fuzz_analytic, 2026-12-25). Read as rank one, joint 0's double
// root at 0 came out as two at +-9.8e-4 rad, where joint 4 has no root: an empty set called
// complete. LM's restarts now top it up.
TEST(AnalyticSingular, ANearDoubleJoint0WithoutAWristMakesTheSetIncomplete) {
  RobotBuilder b;
  b.add_revolute({0, 0.256, -0.001196, -16.391});
  b.add_revolute({0.412, 0, -22.784, 0});
  b.add_revolute({0.011, 0, 1.035, 1e-6});
  b.add_revolute({0.238, 1e-6, 0.253, 2e-6});
  b.add_revolute({-27.396, -0.0275, 3e-6, 0});
  b.add_revolute({0, 0, 0, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::three_parallel);
  const IkSolutions sols = expect_solved_at_singular(robot, Eigen::VectorXd::Zero(6), {}, {}, 0);
  EXPECT_FALSE(sols.complete);
}

// A tangent of joint 3's equation missed by its samples' rounding is the double root there: a
// spherical-wrist arm 17 m long whose positioner's links are 0.6 mm and 20 mm, axes 2, 3 and 4
// parallel, at q = 0 (a stretched elbow, the Jacobian's conditioning 1e-21: found by
// fuzz_analytic, 2026-12-24). The equation's variation, 2.4e-5, is small against its terms (about
// 300), and the tangent was missed by 1.1e-13 (4.7e-9 of the variation, beyond the relative 1e-9):
// no root, an empty set called complete, and AutoSolver said unreachable.
TEST(AnalyticSingular, ATangentMissedByTheRoundingIsTheDoubleRoot) {
  RobotBuilder b;
  const double a[6] = {0, 0.00059921875, -0.02032, 0, 0, 0.253};
  const double twist[6] = {-M_PI / 2, 0, 3.7528756835229949e-299, 1.28, 869.9, 2e-6};
  const double d[6] = {0, 0, 0, 17.453, 0, 0.508};
  for (int i = 0; i < 6; ++i) b.add_revolute({a[i], twist[i], d[i], i == 3 ? 0.008699 : 0.0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  EXPECT_FALSE(expect_solved_at_singular(robot, Eigen::VectorXd::Zero(6)).complete) << "a continuum, topped up by LM";
}

// A wrist whose twists are 1e-6 and 3e-6 (its three axes meet and lie within 3e-6 of one line):
// its SP4 for joint 4 has coefficients of 3e-12, so the rounding of its right side alone put the
// generating configuration's q4 beyond the relative tolerance: no root, an empty set called
// complete, and AutoSolver said unreachable (found by fuzz_analytic, 2026-12-24). The SP4's
// tolerance now adds that rounding over its coefficients (SphericalSetup::sp4_tolerance).
TEST(AnalyticSingular, AWristOfNearZeroTwistsKeepsItsRoots) {
  RobotBuilder b;
  b.add_revolute({0, -M_PI / 2, 0.412, 0.259});
  b.add_revolute({-14.336, 0, 25.6, 0});
  b.add_prismatic({-12.544, 0.001, 0, 0}, {0, 6.149});
  b.add_revolute({0, 1e-6, 0, 0});
  b.add_revolute({0, 3e-6, 0, 0});
  b.add_revolute({6.149, 0, 0, 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << 0, 1.792, 0, 0, 0, 0;
  expect_solved_at_singular(robot, q);
}

// A double root that the rounding split in two is near-double: a planar 2R arm whose first link is
// 1 um against a 0.9 m second link and a 3.4 m tool, stretched (q = 0; found by fuzz_analytic,
// 2026-12-24). The elbow's equation has coefficients |v| |u| = 4.3e-6 against a right side of
// about 19, whose rounding alone moved it 1.6e-10 inside the tangent: two roots at +-1.8e-5 rad,
// each reaching the target, neither flagged, and the generating configuration between them.
TEST(AnalyticSingular, ADoubleRootSplitByTheRoundingIsFlagged) {
  RobotBuilder b;
  b.add_revolute({1e-6, 0, 0, 0.3});
  b.add_revolute({0.9, 0, 0, 0});
  Transform tool = Transform::Identity();
  tool.translation().x() = 3.428;
  b.tool(tool);
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::planar);
  const IkSolutions sols = expect_solved_at_singular(robot, Eigen::VectorXd::Zero(2), {}, {}, 1e-4);
  for (const IkSolution& s : sols) EXPECT_TRUE(s.singular) << s.q.transpose();
}

// A wrist centre from two axes at a good angle: a spherical wrist whose axes 4 and 5 are 3e-6 rad
// apart (twists 3e-6 and -1) on a 27 m arm, axes 2 and 3 0.017 rad from parallel, at a
// configuration whose Jacobian's conditioning is 1e-11 (found by fuzz_analytic, 2026-12-24). The
// centre, taken where axes 4 and 5 meet, was 2e-9 m off (the rounding over sin 3e-6), which took
// joint 3's root 1.7e-6 rad away: the wrist's SP4 then found nothing, the set was empty and called
// complete, and AutoSolver said unreachable. Axes 5 and 6, 1 rad apart, place it to the rounding.
TEST(AnalyticSingular, AWristCentreComesFromAxesFarFromParallel) {
  RobotBuilder b;
  b.base(transform_from_xyz_abc({0.1, 0.2, 0.3}, {-0.001, 0.1, -0.2}));
  b.tool(transform_from_xyz_abc({0, 0, 0.1}, {0, 0, 3.4088146928204135}));
  b.add_revolute({0, -1.5707963267958061, 0, 0});
  b.add_revolute({0, 6.3, 25.7, 0.2});
  b.add_revolute({0.128, 0.1, 2.048, 0});
  b.add_revolute({0, 3e-6, -0.256, -1});
  b.add_revolute({0, -1, 0, -1});
  b.add_revolute({-1, -1, -1, -1});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << -1.1327412287183449, 1.6578146928204136, 1.3498146928204138, -0.027442, -2.2384157288149211, 1.8248404524804656;
  const auto sv = test::jacobian_singular_values(robot, q);
  ASSERT_LT(sv.smallest, 1e-10 * sv.largest);
  const IkSolutions sols = expect_solved_at_singular(robot, q, {}, {}, 1e-4);
  EXPECT_TRUE(sols.complete);
}

// A prismatic joint's root moves the point that joints 2 and 1 then place by its rounding: a
// Stanford-type arm with an 18 m tool, its prismatic joint 3 at 1e-6 m (the wrist centre 1e-6 m
// from axis 2) and its wrist in line (found by fuzz_analytic, 2026-12-24). The root came out 2e-12
// off, which moved joint 2's SP4 off its tangent by 2e-6 (relative), beyond kBackTolerance: no
// position, an empty set called complete. The SP4 now allows that spread (PositionSolution::spread).
TEST(AnalyticSingular, APrismaticRootsRoundingIsTheBackSubstitutionsTolerance) {
  RobotBuilder b;
  b.add_revolute({0, -M_PI / 2, 0.412, 0});
  b.add_revolute({0, M_PI / 2, 0.154, 0});
  b.add_prismatic({0, 0, 0, -1.5707963267962608}, {1e-6, 0.254});
  b.add_revolute({0, -M_PI / 2, 0, 0});
  b.add_revolute({0, M_PI / 2, 0, 0});
  b.add_revolute({0, 0, 18.439, -0.018432});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << 1.1e-5, 1e-6, 1e-6, 2e-6, 0, 0;
  expect_solved_at_singular(robot, q, {}, {}, 0);
}

// The same with wrist twists of -0.134 rad, a 16 m last link and joint limits (found by
// fuzz_analytic, 2026-12-24). The root came out 1.5e-10 off, 1.7 times the samples' rounding over
// the slope, and the SP4 missed by 1e-7 beyond that: the spread allows for the fit's amplification
// (kFitAmplification). Then the set's solutions have joint 2 at 0, near a continuum, and the
// target's at its lower limit, 0.011: none within the limits, which AutoSolver took for proof
// (unreachable at once). With a singular solution in the set it goes on to LM.
TEST(AnalyticSingular, APrismaticRootsSpreadAllowsForTheFit) {
  RobotBuilder b;
  b.add_revolute({0, -M_PI / 2, 0.412, 0}, JointLimits{0, 0.244});
  b.add_revolute({0, M_PI / 2, 0.154, 0}, JointLimits{0.011, 0.244});
  b.add_prismatic({0, 0, 0, -M_PI / 2}, {1e-6, 0.011});
  b.add_revolute({0, 6.149, 0, 0}, JointLimits{-3, M_PI});
  b.add_revolute({0, 6.149, 0, 0}, JointLimits{-7.096, 3});
  b.add_revolute({-16.384, 0, 0, 1}, JointLimits{-3, 3});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << 0.184, 0.011, 1e-6, 0, 2.88, -0.001;
  const IkSolutions sols = expect_solved_at_singular(robot, q, {}, {}, 0);
  for (const IkSolution& s : sols) EXPECT_TRUE(s.singular);
}

// A prismatic joint's double root split by the rounding: a Stanford-type arm whose wrist centre
// is on axis 2 at q3 = 0, the wrist's twists 0.175 and -1.396 rad (found by fuzz_analytic,
// 2026-12-24). Joint 3's equation is t^2 there; its fit gave roots at +-7.4e-6 m, unflagged, whose
// wrist centres lie too far from axis 2 for joint 2 to count as free and too near for its SP4: no
// candidate, an empty set called complete. Both are now near-double, and their midpoint (1.4e-12)
// is a third root, from which the closed form finds the generating configuration.
TEST(AnalyticSingular, APrismaticDoubleRootSplitByTheRoundingKeepsItsMidpoint) {
  RobotBuilder b;
  b.add_revolute({0, -M_PI / 2, 0.412, 0});
  b.add_revolute({0, 1.5707963268039808, 0.154, 0});
  b.add_prismatic({0, 0, 0, 30.208}, {-3, 3});
  b.add_revolute({0, 0.175, 0, 0});
  b.add_revolute({0, 17.453, 0, 0.244});
  b.add_revolute({0.011, 0.244, 0.011, 1e-6});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << -0.8, 0, 0, 0.3, 0, 0;
  const IkSolutions sols = expect_solved_at_singular(robot, q, {}, {}, 1e-9);
  EXPECT_FALSE(sols.complete) << "joint 2 free, and roots that led nowhere";
}

// A root of higher multiplicity, moved off the real axis by the rounding: a 6R arm whose twists are
// all -1 rad, its wrist centre on axis 1 at a second singularity (the Jacobian's conditioning 2e-17:
// found by fuzz_analytic, 2026-12-24). Joint 3's quartic had a quadruple root there, found as two
// complex pairs 6e-4 and 1.1e-5 off the axis: no real root, and an empty set called complete. A
// nearly real pair (RealRoots::miss) where the exact equation vanishes within its rounding is now a
// near-double root.
TEST(AnalyticSingular, ARootMovedOffTheRealAxisByTheRoundingIsKept) {
  RobotBuilder b;
  b.base(transform_from_xyz_abc({0.1, 0.2, 0.3}, {0.5, 0.038, 0.1}));
  b.tool(transform_from_xyz_abc({-0.2, 0, 0}, {1.6136293856408268, 0, 0}));
  b.add_revolute({-0.001, -1, -1, -1});
  b.add_revolute({-1, -1, -1, -1});
  b.add_revolute({-1, -1, -1, -1});
  b.add_revolute({0, -1, -1, -1});
  b.add_revolute({0, -1, 0, -1});
  b.add_revolute({-1, -1, -1, -1});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_wrist);
  Eigen::VectorXd q(6);
  q << -1, -2.1421637572020553, 2.7425492105884079, 0, -1.2851825504061978, 0;
  const auto sv = test::jacobian_singular_values(robot, q);
  ASSERT_LT(sv.smallest, 1e-12 * sv.largest);
  expect_solved_at_singular(robot, q, {}, {}, 0);  // the wrist centre on axis 1: joint 1 free
}

// A near-double root whose back-substitution finds no position makes the set incomplete: a 7-DoF
// arm, joint 3 held, its first two axes 0.0115 rad from parallel, at a stretched elbow (q2, q4 and
// q6 at 0: found by fuzz_analytic's singular snaps, 2026-12-24). The elbow's double root is known
// to about 1e-8, and joint 2's tangency then missed by 1.3e-6, beyond kBackTolerance: no position,
// and an empty set called complete (AutoSolver took it for proof: unreachable).
TEST(AnalyticSingular, ANearDoubleRootThatLeadsNowhereMakesTheSetIncomplete) {
  RobotBuilder b;
  const double twist[7] = {0.011544, M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, 1.5707963267657927, 0};
  const double d[7] = {0, 0, 0.4, 0, 0.4, 0, 1.15};
  for (int i = 0; i < 7; ++i) b.add_revolute({0, twist[i], d[i], 0});
  const Robot robot = b.build();
  ASSERT_EQ(robot.kinematic_class(), KinematicClass::spherical_shoulder_wrist);
  Eigen::VectorXd q(7);
  q << 0, 0, -1, 0, 0, 0, M_PI / 2;
  SolveAllOptions o;
  o.locked_joint = 2;
  o.locked_value = -1;
  AutoOptions ao;
  ao.locked_joint = 2;
  ao.locked_value = -1;
  const IkSolutions sols = expect_solved_at_singular(robot, q, o, ao, 0);  // a continuum: q need not be listed
  EXPECT_FALSE(sols.complete);
  for (const IkSolution& s : sols) EXPECT_EQ(s.q[2], -1.0) << "joint 3 held";
}

// Singular configurations of random arms of the 6-DoF classes (wrists with any twists, prismatic
// joints, offsets, base and tool transforms), where a generic target is seldom: the wrist centre
// on axis 1 (joints 2 and 3 placed by Gauss-Newton), a joint moved to where the Jacobian's
// smallest singular value has a minimum (a crossing of the singular set: elbows, shoulders,
// wrists), or the wrist's axes 4 and 6 as near in line as joint 5 takes them. Each target comes
// from a configuration within the limits, so AutoSolver must never say unreachable, and a set
// called complete must hold a solution within the limits and, where none of its solutions is
// flagged singular, the generating configuration. Before 2026-12-24, 6 to 7 % of such targets of
// spherical-wrist arms failed (most often AutoSolver saying unreachable with the wrist centre on
// axis 1 and a wrist without right-angle twists; also complete sets missing a continuum, with
// the wrist centre on axis 2 or a prismatic joint 3 at the end of its reach).
TEST(AnalyticProperty, SingularConfigurationsOfRandomArms) {
  Rng rng(20261224);
  std::array<int, 3> made{};
  const int arms = test::cases(120);
  for (int arm = 0; arm < arms; ++arm) {
    const bool spherical = arm % 3 != 2;
    const Robot robot = spherical ? random_spherical(rng) : random_three_parallel(rng);
    if (robot.kinematic_class() == KinematicClass::general) continue;
    IkWorkspace ws(robot);
    IkSolutions sols;
    Eigen::VectorXd q(6);
    for (int trial = 0; trial < 8; ++trial) {
      random_configuration(robot, rng, q);
      const int mode = static_cast<int>(rng.uniform() * 3);
      if (mode == 0) {  // joints 2 and 3 move the wrist centre onto axis 1
        if (!spherical || robot.joints()[0].type != JointType::revolute) continue;
        if (!test::snap_wrist_centre_onto_axis_0(robot, {1, 2}, q)) continue;
      } else if (mode == 1) {
        test::snap_smallest_singular_value(robot, static_cast<Eigen::Index>(rng.uniform() * 6), q);
      } else {
        test::snap_axes_in_line(robot, 4, q);
      }
      for (Eigen::Index i = 0; i < 6; ++i)
        if (robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute)
          q[i] = std::remainder(q[i], kTwoPi);
      if (!robot.within_limits(q, 0)) continue;
      ++made[static_cast<std::size_t>(mode)];
      SCOPED_TRACE(table(robot));
      SCOPED_TRACE(fmt::format("mode {} q {:.17g}", mode, fmt::join(q, ", ")));
      IkRequest req = request_for(fk(robot, q));
      EXPECT_NE(AutoSolver().solve(robot, req, ws).status, IkStatus::unreachable) << "from the middle";
      random_configuration(robot, rng, req.start);
      EXPECT_NE(AutoSolver().solve(robot, req, ws).status, IkStatus::unreachable) << "from a random start";
      req.start.resize(0);
      solve_all(robot, req, ws, sols);
      if (!sols.complete) continue;
      EXPECT_EQ(sols.status, IkStatus::converged);
      bool singular = false;
      for (const IkSolution& s : sols) singular = singular || s.singular;
      if (!singular) {
        // At the singularity itself the generating configuration lies between a merged pair's two
        // solutions, each verified to 1e-10, known to about the square root of the target's
        // rounding; such a pair within 2e-5 is flagged singular (kNearPair), a wider one may not be
        // (at DHIK_TEST_CASES=4000, once, 4.1e-5 from the generating configuration): 1e-4 there,
        // else 1e-6.
        double nearest = INFINITY;
        for (const IkSolution& s : sols) nearest = std::min(nearest, wrapped_distance(robot, q, s.q));
        const auto sv = test::jacobian_singular_values(robot, q);
        EXPECT_LE(nearest, sv.smallest < 1e-8 * sv.largest ? 1e-4 : 1e-6)
            << "the generating configuration (the Jacobian's conditioning " << sv.smallest / sv.largest << ", "
            << sols.size() << " solutions)";
      }
    }
  }
  // Each kind of configuration was made (the count is the test's own check).
  EXPECT_GT(made[0], arms / 8);
  EXPECT_GT(made[1], arms / 2);
  EXPECT_GT(made[2], arms / 2);
}

// Near a singularity, a set not known to be complete flags every solution at it, LM's top-ups too
// (puma560 1e-8 from its wrist singularity listed 12 there, none flagged: audit), by the task
// Jacobian's conditioning; so does the numerical method. Solutions away from the singularity are
// not flagged. (At a fold, a stretched elbow, LM's answers to 1e-6 m lie up to 2e-3 rad from it,
// where the Jacobian is not near singular: they are not flagged.)
TEST(SolveAll, SolutionsAtASingularityAreFlaggedWhereverTheyComeFrom) {
  const Robot puma = io::load_robot("puma560");
  for (const double q5 : {1e-8, 1e-7}) {
    SCOPED_TRACE(q5);
    Eigen::VectorXd q(6);
    q << 0.3, -0.7, 0, 0.4, q5, -0.5;
    SolveAllOptions o;
    o.periodic_copies = false;
    const IkSolutions sols = solve_all(puma, request_for(fk(puma, q)), o);
    ASSERT_EQ(sols.method, SolveMethod::closed_form);
    EXPECT_FALSE(sols.complete);
    int at = 0;
    for (const IkSolution& s : sols) {
      const bool wrist_in_line = std::abs(std::sin(s.q[4])) < 1e-4;
      at += wrist_in_line;
      EXPECT_EQ(s.singular, wrist_in_line) << s.q.transpose();
    }
    EXPECT_GT(at, 1);
  }
  // The numerical method (the closed form off) at the same wrist, and with it bent.
  SolveAllOptions numerical;
  numerical.closed_form = false;
  numerical.periodic_copies = false;
  numerical.max_attempts = 30;
  for (const double q5 : {1e-8, 0.4}) {
    SCOPED_TRACE(q5);
    Eigen::VectorXd q(6);
    q << 0.3, -0.7, 0, 0.4, q5, -0.5;
    const IkSolutions sols = solve_all(puma, request_for(fk(puma, q)), numerical);
    ASSERT_EQ(sols.method, SolveMethod::numerical);
    ASSERT_FALSE(sols.empty());
    for (const IkSolution& s : sols) EXPECT_EQ(s.singular, std::abs(std::sin(s.q[4])) < 1e-4) << s.q.transpose();
    EXPECT_EQ(sols[0].singular, q5 < 1e-3);
  }
}

// A closed-form set known complete with no solution within the limits is proof: auto answers
// unreachable at once, with no LM iteration (it ran LM for its whole 5 ms budget and answered
// time_limit on 3 % to 47 % of such targets: audit of 2026-12-24). Not where the set may be
// incomplete (above), nor where a joint is held (iiwa7's joint 3: LM may move it).
TEST(AutoSolver, ACompleteSetWithNoneWithinTheLimitsIsUnreachableAtOnce) {
  const Robot stanford = io::load_robot("stanford");
  Eigen::VectorXd q(6);
  q << -1.37973247, -0.09304785, 0.2768912, 2.9006777, 1.41239685, 0.25903597;  // joint 3 beyond its limits
  IkRequest req;
  req.target = fk(stanford, q);
  const IkSolutions all = solve_all(stanford, req);
  ASSERT_TRUE(all.complete);
  ASSERT_EQ(all.status, IkStatus::unreachable);
  ASSERT_FALSE(all.empty());
  IkResult r = AutoSolver().solve(stanford, req);
  EXPECT_EQ(r.status, IkStatus::unreachable);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.attempts, 1);
  EXPECT_TRUE(r.within_limits);  // q: the start (the middle of the limits)
  const Robot puma = io::load_robot("puma560");
  req.target = transform_from_xyz_abc(Eigen::Vector3d(0.1, 0.1, 0.9), Eigen::Vector3d::Zero());  // beyond reach
  ASSERT_TRUE(solve_all(puma, req).empty());
  r = AutoSolver().solve(puma, req);
  EXPECT_EQ(r.status, IkStatus::unreachable);
  EXPECT_EQ(r.iterations, 0);
}
