// Path following: paths with a known continuous solution are followed without jumps, paths that
// cannot be followed are refused with the waypoint, the reason and the joint.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "test_support.hpp"

using namespace dhik;

namespace {

/// A joint-space segment at least `margin` inside the limits, at most `spread` per joint long,
/// sampled at `points` configurations: FK of each is a waypoint with a known continuous solution.
std::vector<Eigen::VectorXd> joint_segment(const Robot& r, Rng& rng, int points, double margin, double spread) {
  const auto n = static_cast<Eigen::Index>(r.dof());
  Eigen::VectorXd a(n), b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& lim = r.joints()[static_cast<std::size_t>(i)].limits;
    const double lo = lim ? lim->lower + margin : -M_PI, hi = lim ? lim->upper - margin : M_PI;
    a[i] = rng.uniform(lo, hi);
    b[i] = std::clamp(a[i] + rng.uniform(-spread, spread), lo, hi);
  }
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < points; ++k) qs.push_back(a + (b - a) * (static_cast<double>(k) / (points - 1)));
  return qs;
}

std::vector<Transform> poses_of(const Robot& r, const std::vector<Eigen::VectorXd>& qs, std::size_t first = 1) {
  std::vector<Transform> poses;
  for (std::size_t k = first; k < qs.size(); ++k) poses.push_back(fk(r, qs[k]));
  return poses;
}

double largest_step(const std::vector<Eigen::VectorXd>& qs) {
  double s = 0;
  for (std::size_t k = 1; k < qs.size(); ++k) s = std::max(s, (qs[k] - qs[k - 1]).cwiseAbs().maxCoeff());
  return s;
}

}  // namespace

TEST(Path, FollowsGeneratedPathsWithoutJumps) {
  const double deg = M_PI / 180;
  for (const std::string name : {"puma560", "ur5", "stanford", "iiwa7", "panda"}) {
    const Robot r = io::load_robot(name);
    IkWorkspace ws(r);
    Rng rng(seed_from_text(name));
    const bool redundant = r.dof() > 6;
    int trials = 0, followed = 0;
    for (int trial = 0; trial < test::cases(6); ++trial, ++trials) {
      SCOPED_TRACE(name + " trial " + std::to_string(trial));
      const auto qs = joint_segment(r, rng, 200, 10 * deg, 30 * deg);
      // Tight tolerances, so that q is pinned to 1e-6 near singular poses too (q's error is the pose
      // error over the smallest singular value).
      PathOptions tight;
      tight.position_tolerance = tight.orientation_tolerance = 1e-9;
      tight.max_iterations_per_pose = 200;  // near a singularity the last digits come slowly
      const PathResult p = solve_path(r, poses_of(r, qs), qs[0], tight, ws);
      // Whatever happens, no jump: every point reached is within the step limit of the previous.
      for (const auto& pt : p.points) {
        if (pt.subdivisions == 0) {
          EXPECT_LE(pt.max_step, 5 * deg);
        }
      }
      if (redundant && !p.ok()) {
        // A redundant arm follows the tool with the smallest steps, which can drift in the null
        // space away from the generating path and into a limit or a singularity; then it says so.
        EXPECT_EQ(p.status, PathStatus::discontinuous);
        EXPECT_NE(p.issue, PathIssue::none);
        EXPECT_FALSE(p.message.empty());
        continue;
      }
      ASSERT_TRUE(p.ok()) << p.message;
      ++followed;
      ASSERT_EQ(p.points.size(), qs.size() - 1);
      const double generating = largest_step(qs);
      for (std::size_t k = 0; k < p.points.size(); ++k) {
        EXPECT_LE(p.points[k].position_error, 1e-9);
        EXPECT_LE(p.points[k].orientation_error, 1e-9);
        if (redundant) continue;  // bench_path reports how their steps compare with the generating ones
        // Non-redundant arms follow the generating path itself: the same steps, the same q to 1e-6;
        // near a singularity q is only pinned to the pose error over the smallest singular value.
        EXPECT_LE(p.points[k].max_step, 3 * generating) << k;
        Jacobian j;
        fk_jacobian(r, qs[k + 1], j);
        const double sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(j).singularValues().minCoeff();
        const double off = (p.points[k].q - qs[k + 1]).cwiseAbs().maxCoeff();
        if (off <= std::max(1e-6, 1e-8 / sigma)) continue;
        // Near a fold (a stretched elbow, say) two exact solutions lie closer together than a step:
        // the path may take the other one, when it is no further from the previous point (puma560,
        // DHIK_TEST_CASES=3000, trial 1090: 9e-4 rad apart at sigma 7e-5, both to 1e-14).
        const Eigen::VectorXd previous = k == 0 ? qs[0] : Eigen::VectorXd(p.points[k - 1].q);
        EXPECT_LT(sigma, 1e-3) << k << ": q is " << off << " off the generating path away from any singularity";
        EXPECT_LE((p.points[k].q - previous).norm(), (qs[k + 1] - previous).norm()) << k;
      }
    }
    EXPECT_GE(followed, redundant ? trials * 9 / 10 : trials) << name;
  }
}

TEST(Path, LargeStepsAreSubdivided) {
  const Robot r = io::load_robot("puma560");
  IkWorkspace ws(r);
  Rng rng(4);
  const auto qs = joint_segment(r, rng, 6, 0.2, 1.0);  // steps up to 0.2 rad = 11 deg
  ASSERT_GT(largest_step(qs), 5 * M_PI / 180);
  const PathResult p = solve_path(r, poses_of(r, qs), qs[0], PathOptions{}, ws);
  ASSERT_TRUE(p.ok()) << p.message;
  int subdivisions = 0;
  for (const auto& pt : p.points) subdivisions += pt.subdivisions;
  EXPECT_GT(subdivisions, 0);
  EXPECT_LE((p.points.back().q - qs.back()).cwiseAbs().maxCoeff(), 1e-6);
  // The same path with subdivision forbidden must be refused, not followed by a jump.
  PathOptions strict;
  strict.max_subdivision_depth = 0;
  const PathResult refused = solve_path(r, poses_of(r, qs), qs[0], strict, ws);
  EXPECT_EQ(refused.status, PathStatus::discontinuous);
  EXPECT_GE(refused.failed_index, 0);
  EXPECT_FALSE(refused.message.empty());
}

// A step refused because the subdivisions ran out is step_too_large, not a singularity: with no
// subdivision allowed (depth 0), and where each halving still shrank the joints' step (a step limit
// far below the path's steps, at the default depth). The wrist flip below, a jump that halving does
// not shrink, stays a singularity.
TEST(Path, AStepTooLargeForTheDepthIsNotASingularity) {
  const Robot r = io::load_robot("puma560");
  IkWorkspace ws(r);
  Rng rng(4);
  const auto qs = joint_segment(r, rng, 6, 0.2, 1.0);  // as LargeStepsAreSubdivided: steps up to 11 deg
  PathOptions strict;
  strict.max_subdivision_depth = 0;
  const PathResult none = solve_path(r, poses_of(r, qs), qs[0], strict, ws);
  ASSERT_EQ(none.status, PathStatus::discontinuous);
  EXPECT_EQ(none.failed_index, 0);
  EXPECT_EQ(none.issue, PathIssue::step_too_large) << none.message;
  EXPECT_STREQ(to_string(none.issue), "step_too_large");
  ASSERT_GE(none.joint, 0);
  EXPECT_NE(none.message.find("times the largest step allowed (5 deg), and no subdivision is allowed "
                              "(a depth of 0)"),
            std::string::npos)
      << none.message;
  EXPECT_NE(none.message.find("joint " + std::to_string(none.joint + 1) + " would move by"), std::string::npos)
      << none.message;
  // 0.001 deg per step: the 11 deg steps need 2^14 pieces, 2^8 are allowed.
  PathOptions fine;
  fine.max_revolute_step = 1e-3 * M_PI / 180;
  const PathResult deep = solve_path(r, poses_of(r, qs), qs[0], fine, ws);
  ASSERT_EQ(deep.status, PathStatus::discontinuous);
  EXPECT_EQ(deep.failed_index, 0);
  EXPECT_EQ(deep.issue, PathIssue::step_too_large) << deep.message;
  EXPECT_NE(deep.message.find("(0.001 deg) with the step halved as often as allowed (8 times)"), std::string::npos)
      << deep.message;
  EXPECT_NE(deep.message.find("the step is too large for the depth"), std::string::npos) << deep.message;
  // Allowed deeper, the same path is followed.
  fine.max_subdivision_depth = 16;
  fine.max_revolute_step = 0.1 * M_PI / 180;
  EXPECT_TRUE(solve_path(r, poses_of(r, qs), qs[0], fine, ws).ok());
}

// A PUMA wrist path through its singularity (q5 = 0) with a corner there: the tool turns about x
// until the wrist is straight, then about y. Before the corner q4 = 90 deg, after it q4 = 0: the
// wrist would have to turn q4 and q6 by a quarter turn while the tool stands still. The path is
// refused at the corner, naming a wrist joint, and followed without a jump before it.
TEST(Path, WristFlipIsReported) {
  const Robot r = io::load_robot("puma560");
  IkWorkspace ws(r);
  Workspace kin(r);
  fk_frames(r, test::deg({20, -40, 30, 0, 0, 0}), kin);
  const Transform base_T_3 = kin.frames()[3];
  const double d4 = r.joints()[3].dh.d, d6 = r.joints()[5].dh.d;
  // The PUMA's wrist turns as R_36 = Rz(q4) Ry(q5) Rz(q6) (alpha4 = -90, alpha5 = 90 deg).
  std::vector<Transform> poses;
  for (int k = -20; k <= 20; ++k) {
    const Eigen::Vector3d axis = k <= 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Matrix3d w = Eigen::AngleAxisd(k * M_PI / 180, axis).toRotationMatrix();
    Transform t36 = Transform::Identity();
    t36.linear() = w;
    t36.translation() = Eigen::Vector3d(0, 0, d4) + w * Eigen::Vector3d(0, 0, d6);
    poses.push_back(base_T_3 * t36);
  }
  // The first pose, Rx(-20 deg) = Rz(90) Ry(20) Rz(-90).
  const Eigen::VectorXd start = test::deg({20, -40, 30, 90, 20, -90});
  ASSERT_LT(pose_error(poses[0], fk(r, start)).position, 1e-9);
  ASSERT_LT(pose_error(poses[0], fk(r, start)).orientation, 1e-9);
  const PathResult p = solve_path(r, poses, start, PathOptions{}, ws);
  EXPECT_EQ(p.status, PathStatus::discontinuous);
  EXPECT_EQ(p.issue, PathIssue::singularity) << p.message;
  EXPECT_TRUE(p.joint == 3 || p.joint == 5) << p.joint;
  EXPECT_EQ(p.failed_index, 21) << p.message;  // the first pose after the corner
  ASSERT_EQ(p.points.size(), 21u);
  for (const auto& pt : p.points) EXPECT_LE(pt.max_step, 5 * M_PI / 180);  // no jump before it
  // Without the corner (about x all the way), the same wrist passes straight through q5 = 0.
  std::vector<Transform> straight;
  for (int k = -20; k <= 20; ++k) {
    const Eigen::Matrix3d w = Eigen::AngleAxisd(k * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
    Transform t36 = Transform::Identity();
    t36.linear() = w;
    t36.translation() = Eigen::Vector3d(0, 0, d4) + w * Eigen::Vector3d(0, 0, d6);
    straight.push_back(base_T_3 * t36);
  }
  EXPECT_TRUE(solve_path(r, straight, start, PathOptions{}, ws).ok());
}

TEST(Path, JointLimitIsNamed) {
  const Robot r = io::load_robot("stanford");  // joint 1 within +-170 deg
  IkWorkspace ws(r);
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k <= 30; ++k) qs.push_back(test::deg({150.0 + k, 30, 0, 20, 40, 10}));
  for (auto& q : qs) q[2] = 0.6;  // the prismatic joint, m
  const PathResult p = solve_path(r, poses_of(r, qs), qs[0], PathOptions{}, ws);
  EXPECT_EQ(p.status, PathStatus::discontinuous);
  EXPECT_EQ(p.issue, PathIssue::joint_limit) << p.message;
  EXPECT_EQ(p.joint, 0);
  EXPECT_EQ(p.failed_index, 20);  // the waypoint at 171 deg (the first is qs[1], at 151)
  // Where the joint is at the last point reached (the waypoint at 170 deg): a limit met by a jump
  // would be told from it.
  EXPECT_NE(p.message.find("joint 1 is at its limit (170 deg) and the path would take it beyond (it is at 170 deg "
                           "at the last point reached)"),
            std::string::npos)
      << p.message;
}

TEST(Path, SecondaryGoalsMoveTheNullSpace) {
  const Robot r = io::load_robot("iiwa7");
  IkWorkspace ws(r);
  Rng rng(11);
  const auto qs = joint_segment(r, rng, 100, 0.2, 0.5);
  const auto poses = poses_of(r, qs);
  PathOptions near, mid, manip;
  mid.secondary = SecondaryGoal::mid_limits;
  manip.secondary = SecondaryGoal::manipulability;
  const PathResult a = solve_path(r, poses, qs[0], near, ws);
  const PathResult b = solve_path(r, poses, qs[0], mid, ws);
  const PathResult c = solve_path(r, poses, qs[0], manip, ws);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.message << b.message << c.message;
  auto centred = [&](const JointVector& q) {
    double s = 0;
    for (std::size_t i = 0; i < r.dof(); ++i)
      s += std::pow(q[static_cast<Eigen::Index>(i)] / r.joints()[i].limits->upper, 2);
    return s;
  };
  auto manipulability = [&](const JointVector& q) {
    Jacobian j;
    fk_jacobian(r, q, j);
    return std::sqrt((j * j.transpose()).determinant());
  };
  EXPECT_LT(centred(b.points.back().q), centred(a.points.back().q));
  EXPECT_GT(manipulability(c.points.back().q), manipulability(a.points.back().q));
  for (const PathResult* p : {&b, &c})
    for (const auto& pt : p->points) {
      EXPECT_LE(pt.position_error, 1e-6);
      EXPECT_LE(pt.max_step, 5 * M_PI / 180);
    }
}

// The arm angle held: every point at the start's arm angle and in closed form, the steps within
// the limit, and a closed path (out and back) brings the arm back to its start, which the null
// space's drift does not promise.
TEST(Path, TheArmAngleHeldMakesAClosedPathRepeatable) {
  const Robot r = io::load_robot("iiwa7");
  IkWorkspace ws(r);
  Rng rng(12);
  int followed = 0;
  for (int t = 0; t < test::cases(10); ++t) {
    const auto qs = joint_segment(r, rng, 60, 0.3, 0.4);
    std::vector<Transform> poses = poses_of(r, qs);
    for (std::size_t k = qs.size() - 1; k-- > 0;) poses.push_back(fk(r, qs[k]));  // and back to qs[0]
    PathOptions o;
    o.secondary = SecondaryGoal::arm_angle;
    const PathResult p = solve_path(r, poses, qs[0], o, ws);
    if (!p.ok()) {  // the held arm angle may run into a limit on the way: said so, at a waypoint
      EXPECT_GE(p.failed_index, 0) << p.message;
      continue;
    }
    ++followed;
    const double psi = arm_angle(r, qs[0]);
    for (const PathPoint& pt : p.points) {
      EXPECT_LE(std::abs(std::remainder(arm_angle(r, pt.q) - psi, 2 * M_PI)), 1e-9);
      EXPECT_LE(pt.position_error, 1e-10);
      EXPECT_LE(pt.orientation_error, 1e-10);
      if (pt.subdivisions == 0) {  // else split into steps within it
        EXPECT_LE(pt.max_step, 5 * M_PI / 180 + 1e-12);
      }
    }
    EXPECT_LE((p.points.back().q - qs[0]).cwiseAbs().maxCoeff(), 1e-9) << "back at the start";
    EXPECT_EQ(p.iterations, 0) << "the closed form's";
  }
  EXPECT_GE(followed, test::cases(10) / 2);
  // Only for arms with an arm angle, a full task and a start where it is defined.
  const auto qs = joint_segment(r, rng, 5, 0.3, 0.1);
  PathOptions o;
  o.secondary = SecondaryGoal::arm_angle;
  Eigen::VectorXd stretched = qs[0];
  stretched[3] = 0;
  EXPECT_EQ(solve_path(r, poses_of(r, qs), stretched, o, ws).status, PathStatus::invalid_input);
  o.weights[5] = 0;
  EXPECT_EQ(solve_path(r, poses_of(r, qs), qs[0], o, ws).status, PathStatus::invalid_input);
  const Robot puma = io::load_robot("puma560");
  IkWorkspace pws(puma);
  const std::vector<Transform> one = {fk(puma, Eigen::VectorXd::Zero(6))};
  const PathResult p = solve_path(puma, one, Eigen::VectorXd::Zero(6), o, pws);
  EXPECT_EQ(p.status, PathStatus::invalid_input);
  EXPECT_NE(p.message.find("arm-angle"), std::string::npos) << p.message;
}

// At a held arm angle a line stops where every solution leaves the limits (joint_limit) or where it
// leaves the workspace (unreachable, which a global search confirms), not at a pose another arm
// angle reaches called "outside the workspace".
TEST(Path, TheArmAngleHeldTellsALimitFromTheWorkspacesEdge) {
  const Robot r = io::load_robot("iiwa7");
  IkWorkspace ws(r);
  Rng rng(99);
  int limits = 0, edges = 0;
  for (int t = 0; t < 60; ++t) {
    Eigen::VectorXd q0;
    random_configuration(r, rng, q0);
    const Transform from = fk(r, q0);
    Eigen::Vector3d dir(rng.normal(), rng.normal(), rng.normal());
    Transform to = from;
    to.translation() += 0.2 * dir.normalized();
    std::vector<Transform> poses = line_poses(from, to, 100);
    poses.erase(poses.begin());
    PathOptions o;
    o.secondary = SecondaryGoal::arm_angle;
    if (!std::isfinite(arm_angle(r, q0))) continue;
    const PathResult p = solve_path(r, poses, q0, o, ws);
    if (p.issue == PathIssue::joint_limit) {
      ++limits;
      EXPECT_GE(p.joint, 0) << p.message;
      EXPECT_LT(p.joint, 7) << p.message;
    }
    if (p.issue == PathIssue::unreachable) {
      ++edges;
      IkRequest global;
      global.target = poses[static_cast<std::size_t>(p.failed_index)];
      global.max_iterations = 3000;
      global.time_budget_s = 0;
      EXPECT_FALSE(LmSolver().solve(r, global).ok()) << p.message;
    }
  }
  EXPECT_GE(limits, 1);
  EXPECT_GE(edges, 1);
}

TEST(Path, LinesAndBadInput) {
  const Transform a = transform_from_xyz_abc({0.1, 0.2, 0.3}, {0, 0, 0});
  const Transform b = transform_from_xyz_abc({0.3, 0.2, 0.3}, {M_PI / 2, 0, 0});
  const auto line = line_poses(a, b, 4);
  ASSERT_EQ(line.size(), 5u);
  EXPECT_TRUE(line.front().isApprox(a));
  EXPECT_TRUE(line.back().isApprox(b));
  EXPECT_NEAR(line[2].translation().x(), 0.2, 1e-15);
  EXPECT_NEAR(rotation_angle(a.linear().transpose() * line[2].linear()), M_PI / 4, 1e-12);
  const Robot r = io::load_robot("ur5");
  IkWorkspace ws(r);
  EXPECT_EQ(solve_path(r, line, Eigen::VectorXd::Zero(3), {}, ws).status, PathStatus::invalid_input);
  std::vector<Transform> bad = line;
  bad[1].translation().x() = NAN;
  const PathResult p = solve_path(r, bad, Eigen::VectorXd::Zero(6), {}, ws);
  EXPECT_EQ(p.status, PathStatus::invalid_input);
  EXPECT_NE(p.message.find("pose 1"), std::string::npos);
  // A pose farther than a request's target may be is refused as ik refuses it (it was followed,
  // and called unreachable or discontinuous).
  std::vector<Transform> far = line;
  far[2].translation().x() = 1e20;
  const PathResult too_far = solve_path(r, far, Eigen::VectorXd::Zero(6), {}, ws);
  EXPECT_EQ(too_far.status, PathStatus::invalid_input);
  EXPECT_EQ(too_far.message, "pose 2 is more than 1e9 m away");
  IkWorkspace other(io::load_robot("puma560"));
  EXPECT_EQ(solve_path(r, line, Eigen::VectorXd::Zero(6), {}, other).status, PathStatus::invalid_input);

  // The options are checked as a request's are (found by an audit): weights all 0 crashed (the SVD
  // of a task with no rows), a tolerance of 0 read as "unreachable" and 0 iterations as a
  // singularity, at the start's own pose.
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(6, 0.3);
  const auto near = line_poses(fk(r, q0), fk(r, Eigen::VectorXd::Constant(6, 0.35)), 10);
  auto refused = [&](const PathOptions& o, const char* words) {
    const PathResult x = solve_path(r, near, q0, o, ws);
    EXPECT_EQ(x.status, PathStatus::invalid_input) << words;
    EXPECT_NE(x.message.find(words), std::string::npos) << x.message;
    EXPECT_TRUE(x.points.empty());
  };
  PathOptions o;
  o.weights.setZero();
  refused(o, "weights must be finite");
  o = {};
  o.weights[3] = NAN;
  refused(o, "weights must be finite");
  o = {};
  o.position_tolerance = 0;
  refused(o, "tolerances must be finite and > 0");
  o = {};
  o.orientation_tolerance = INFINITY;
  refused(o, "tolerances must be finite and > 0");
  o = {};
  o.max_iterations_per_pose = 0;
  refused(o, "max_iterations_per_pose must be >= 1, got 0");
  o = {};
  o.max_subdivisions = -1;
  refused(o, "max_subdivisions must be >= 0, got -1");
  o = {};
  o.secondary = static_cast<SecondaryGoal>(42);
  refused(o, "secondary is no SecondaryGoal (42)");
  o = {};
  o.secondary_gain = NAN;
  refused(o, "secondary_gain must be finite and >= 0");
  EXPECT_EQ(solve_path(r, near, q0, {}, ws).status, PathStatus::complete);

  // A continuous joint's start beyond 1e6 rad is refused: a step no longer fits in the angle's
  // resolution there (fuzz_path: a start at 3e296 rad kept every point at it, one of them 0.0016 m
  // off its pose, and called the path complete). Within, the path is followed next to the start.
  const Robot puma = io::load_robot("puma560");  // continuous joints
  IkWorkspace pws(puma);
  Eigen::VectorXd turns = q0;
  const auto puma_near = line_poses(fk(puma, q0), fk(puma, Eigen::VectorXd::Constant(6, 0.35)), 10);
  turns[2] += 2 * M_PI * 1e4;  // the same pose, 62,832 rad
  const PathResult followed = solve_path(puma, puma_near, turns, {}, pws);
  ASSERT_TRUE(followed.ok()) << followed.message;
  EXPECT_NEAR(followed.points.back().q[2] - 2 * M_PI * 1e4, 0.35, 1e-6);
  EXPECT_LE(followed.points.back().position_error, 1e-6);
  turns[2] = 3e296;
  const PathResult far_start = solve_path(puma, puma_near, turns, {}, pws);
  EXPECT_EQ(far_start.status, PathStatus::invalid_input);
  EXPECT_NE(far_start.message.find("start: continuous joint 3 at"), std::string::npos) << far_start.message;
  EXPECT_NE(far_start.message.find("lies beyond +-1e+06 rad"), std::string::npos) << far_start.message;
}

// branch_of(q) reads the labels solve_all gives the solution q, from q alone: every regular solution
// of random targets, on each 6-DoF class, gets back its own labels.
TEST(PathBranches, BranchOfAgreesWithSolveAll) {
  for (const std::string name : {"puma560", "ur5", "stanford", "kuka"}) {
    const Robot r = io::load_robot(name);
    Rng rng(21);
    IkWorkspace ws(r);
    IkSolutions scratch(64);
    int checked = 0;
    for (int t = 0; t < 40; ++t) {
      Eigen::VectorXd q;
      random_configuration(r, rng, q);
      IkRequest req;
      req.target = fk(r, q);
      SolveAllOptions no_copies;
      no_copies.periodic_copies = false;
      for (const IkSolution& s : solve_all(r, req, no_copies)) {
        if (s.singular) continue;
        EXPECT_EQ(branch_of(r, s.q, ws, scratch), s.branch) << name << " " << s.q.transpose();
        ++checked;
      }
    }
    EXPECT_GT(checked, 100) << name;
  }
  EXPECT_EQ(branch_of(io::load_robot("panda"), Eigen::VectorXd::Zero(7)), Branch{});  // no class
  EXPECT_THROW((void)branch_of(io::load_robot("puma560"), Eigen::VectorXd::Zero(3)), Error);
}

// A joint-space path that takes puma560's q5 from +20 to -20 degrees is continuous, and passes the
// wrist singularity (q5 = 0), where the wrist's two branches meet: labelled, it is followed with one
// branch change; with keep_branch it stops there as a singularity.
TEST(PathBranches, KeepBranchStopsAtTheWristSingularity) {
  const Robot r = io::load_robot("puma560");
  const Eigen::VectorXd a = test::deg({10, -40, 30, 15, 20, 5}), b = test::deg({10, -40, 30, 15, -20, 5});
  std::vector<Transform> poses;
  for (int k = 1; k <= 40; ++k) poses.push_back(fk(r, a + (b - a) * (k / 40.0)));
  PathOptions o;
  o.branch_labels = true;
  o.position_tolerance = o.orientation_tolerance = 1e-9;
  IkWorkspace ws(r);
  const PathResult labelled = solve_path(r, poses, a, o, ws);
  ASSERT_TRUE(labelled.ok()) << labelled.message;
  EXPECT_EQ(labelled.branch_changes, 1);
  EXPECT_EQ(labelled.points.front().branch.wrist, -labelled.points.back().branch.wrist);
  EXPECT_EQ(labelled.points.front().branch.elbow, labelled.points.back().branch.elbow);
  EXPECT_LT((labelled.points.back().q - b).cwiseAbs().maxCoeff(), 1e-6);
  o.keep_branch = true;
  const PathResult kept = solve_path(r, poses, a, o, ws);
  EXPECT_EQ(kept.status, PathStatus::discontinuous);
  EXPECT_EQ(kept.issue, PathIssue::singularity);
  EXPECT_GE(kept.failed_index, 18);
  EXPECT_LE(kept.failed_index, 21);
  EXPECT_EQ(static_cast<int>(kept.points.size()), kept.failed_index);
  EXPECT_NE(kept.message.find("branch changes"), std::string::npos) << kept.message;
  // Without labels (the default), nothing is counted.
  const PathResult plain = solve_path(r, poses, a, PathOptions{}, ws);
  EXPECT_TRUE(plain.ok());
  EXPECT_EQ(plain.branch_changes, 0);
  EXPECT_EQ(plain.points.front().branch, Branch{});
}

// A generated stanford path that passes q2 = 0 (its shoulder singularity, on the edge of the wrist
// centre's workspace) at 1e-9: the solve lands on the singular configuration and misses a pose by
// 8e-8 m. The waypoints are all reachable (FK of the generating path), so the path does not call the
// pose outside the workspace, as it did: it names the singularity, and the edge as the alternative.
TEST(Path, ANearMissAtASingularityIsNotUnreachable) {
  const Robot r = io::load_robot("stanford");
  Eigen::VectorXd a(6), b(6);
  a << 1.7542216349814401, -0.16331539789725946, 0.7233640373211737, -2.3044660669599724, -1.0436447187631925,
      -1.4499181135311092;
  b << 1.6387392383576642, 0.04880882541458531, 1.0117935612145408, -2.3423448662466333, -1.3792447625949267,
      -1.836966784698401;
  std::vector<Transform> poses;
  for (int k = 1; k < 50; ++k) poses.push_back(fk(r, Eigen::VectorXd(a + (b - a) * (k / 49.0))));
  PathOptions o;
  o.position_tolerance = o.orientation_tolerance = 1e-9;
  IkWorkspace ws(r);
  const PathResult p = solve_path(r, poses, a, o, ws);
  ASSERT_FALSE(p.ok());  // deterministic: waypoint 37 is missed (if a better solver passes, say so here)
  EXPECT_EQ(p.failed_index, 37);
  EXPECT_EQ(p.issue, PathIssue::singularity) << p.message;
  EXPECT_NE(p.message.find("near a singularity"), std::string::npos) << p.message;
  // At the default tolerance (1e-6) the same path is followed.
  const PathResult loose = solve_path(r, poses, a, PathOptions{}, ws);
  EXPECT_TRUE(loose.ok()) << loose.message;
}

TEST(Path, RedundantRunsOfLargeStepsAreSmoothed) {
  // iiwa7 along a joint-space line whose end crosses q2 = 0 (axes 1 and 3 in line): followed by the
  // nearest-solution rule alone, the null-space drift makes steps of about 10 times the generating
  // one near the crossing; smoothed, every step stays within 3 times it.
  const Robot r = io::load_robot("iiwa7");
  IkWorkspace ws(r);
  Eigen::VectorXd a(7), b(7);
  a << 0.0629, -0.4474, 1.5016, -0.5806, -1.8939, -0.7587, 2.1678;
  b << -0.4278, 0.0161, 1.8123, -0.5519, -1.7919, -0.4041, 2.2509;
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 200; ++k) qs.push_back(a + (b - a) * (k / 199.0));
  const double generating = largest_step(qs);
  PathOptions tight;
  tight.position_tolerance = tight.orientation_tolerance = 1e-9;
  tight.max_iterations_per_pose = 200;
  auto worst_ratio = [&](const PathResult& p) {
    double worst = 0;
    for (const auto& pt : p.points) worst = std::max(worst, pt.max_step / generating);
    return worst;
  };
  PathOptions raw = tight;
  raw.smooth = false;
  const PathResult unsmoothed = solve_path(r, poses_of(r, qs), a, raw, ws);
  ASSERT_TRUE(unsmoothed.ok()) << unsmoothed.message;
  EXPECT_GT(worst_ratio(unsmoothed), 5.0);
  const PathResult smoothed = solve_path(r, poses_of(r, qs), a, tight, ws);
  ASSERT_TRUE(smoothed.ok()) << smoothed.message;
  EXPECT_LE(worst_ratio(smoothed), 3.0);
  // Every smoothed point is still on its pose, and each step is reported as it is.
  const auto poses = poses_of(r, qs);
  for (std::size_t k = 0; k < smoothed.points.size(); ++k) {
    const auto& pt = smoothed.points[k];
    const PoseError e = pose_error(poses[k], fk(r, pt.q));
    EXPECT_LE(e.position, 1e-9);
    EXPECT_LE(e.orientation, 1e-9);
    const Eigen::VectorXd previous = k == 0 ? a : Eigen::VectorXd(smoothed.points[k - 1].q);
    EXPECT_NEAR(pt.max_step, (Eigen::VectorXd(pt.q) - previous).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(pt.waypoint, static_cast<int>(k));  // smoothing keeps it
  }
  // Kept subdivisions, with a step limit near the generating step: smoothing moves points whose
  // subdivisions were solved from the points as they were; those are dropped (at 2 times the
  // generating step, here, all 45), and every row still steps within the limit from the row before.
  int dropped = 0;
  for (const double limit : {1.0, 2.0, 4.0}) {
    SCOPED_TRACE(limit);
    PathOptions dense = tight;
    dense.max_revolute_step = limit * generating;
    const PathResult p = solve_path(r, poses_of(r, qs), a, dense, ws);
    dense.keep_subdivisions = true;
    const PathResult d = solve_path(r, poses_of(r, qs), a, dense, ws);
    ASSERT_TRUE(p.ok()) << p.message;
    ASSERT_TRUE(d.ok()) << d.message;
    int subdivisions = 0, kept = 0;
    for (const PathPoint& pt : p.points) subdivisions += pt.subdivisions;
    std::size_t k = 0;
    for (std::size_t i = 0; i < d.points.size(); ++i) {
      const PathPoint& pt = d.points[i];
      const Eigen::VectorXd previous = i == 0 ? a : Eigen::VectorXd(d.points[i - 1].q);
      EXPECT_LE((Eigen::VectorXd(pt.q) - previous).cwiseAbs().maxCoeff(), dense.max_revolute_step + 1e-12) << i;
      if (pt.fraction < 1.0) {
        ++kept;
        continue;
      }
      ASSERT_LT(k, p.points.size());
      EXPECT_EQ(pt.waypoint, static_cast<int>(k)) << i;
      EXPECT_EQ(Eigen::VectorXd(pt.q), Eigen::VectorXd(p.points[k++].q)) << i;
    }
    EXPECT_EQ(k, p.points.size());
    EXPECT_LE(kept, subdivisions);
    dropped += subdivisions - kept;
  }
  EXPECT_GT(dropped, 0);
}

TEST(Path, NearAWristSingularityQIsTheConfigurationThePoseDefines) {
  // puma560 along a joint-space line whose q5 passes 2e-7 rad from pi (axes 4 and 6 nearly in line):
  // at 1e-9 m and rad a point stopped at the tolerance has q4 and q6 off by up to about 1e-9 / 2e-7
  // (1e-3 without what follows). Each point is polished, and where q stays loose, the closed form's
  // exact solution nearest it is taken, so q is the generating configuration to 1e-6 throughout.
  const Robot r = io::load_robot("puma560");
  IkWorkspace ws(r);
  Eigen::VectorXd a(6), b(6);
  a << 0.3, -0.5, 0.4, 0.9, M_PI - 0.1, 0.7;
  b << 0.5, -0.3, 0.6, 1.1, M_PI + 0.1, 0.9;
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 200; ++k) qs.push_back(a + (b - a) * (k / 199.0));
  const double closest = (0.5 - 100 / 199.0) * 0.2;  // q5 - pi at the nearest point
  for (auto& q : qs) q[4] += 2e-7 - closest;
  PathOptions tight;
  tight.position_tolerance = tight.orientation_tolerance = 1e-9;
  tight.max_iterations_per_pose = 200;
  const PathResult p = solve_path(r, poses_of(r, qs), qs[0], tight, ws);
  ASSERT_TRUE(p.ok()) << p.message;
  double worst = 0;
  for (std::size_t k = 0; k < p.points.size(); ++k)
    worst = std::max(worst, (Eigen::VectorXd(p.points[k].q) - qs[k + 1]).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, 1e-6);
}

TEST(Path, AJointLimitNearASingularityIsStillAJointLimit) {
  // stanford's joint 4 driven into its +-170 deg limit with q5 2e-6 rad from 0 (axes 4 and 6 nearly
  // in line, so q4 and q6 are loose at 1e-9): the closed form's exact neighbour of a point just at
  // the limit may lie beyond it, and the nearest solution within the limits is a wrist flip away;
  // the path must not take it (a jump, reported as a singularity) but stop at the limit.
  const Robot r = io::load_robot("stanford");
  IkWorkspace ws(r);
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k <= 30; ++k) qs.push_back(test::deg({30, 40, 0, 150.0 + k, 0, 10}));
  for (auto& q : qs) {
    q[2] = 0.6;  // the prismatic joint, m
    q[4] = 2e-6;
  }
  PathOptions tight;
  tight.position_tolerance = tight.orientation_tolerance = 1e-9;
  tight.max_iterations_per_pose = 200;
  const PathResult p = solve_path(r, poses_of(r, qs), qs[0], tight, ws);
  EXPECT_EQ(p.status, PathStatus::discontinuous);
  EXPECT_EQ(p.issue, PathIssue::joint_limit) << p.message;
  EXPECT_EQ(p.joint, 3) << p.message;
  for (const auto& pt : p.points) EXPECT_LE(pt.max_step, 5 * M_PI / 180 + 1e-12);
}

// With keep_subdivisions every point solved is a row: each row steps within the limit from the row
// before (what a controller executes), the waypoints' rows are the plain result's, and each
// subdivision lies on its pose, checked here against a position interpolated linearly and an
// orientation slerped by Eigen (not the library's interpolate).
TEST(Path, KeptSubdivisionsStepWithinTheLimitFromRowToRow) {
  struct Case {
    const char* robot;
    int points;
    double max_step;  // rad
  };
  for (const Case c :
       {Case{"puma560", 6, 2 * M_PI / 180}, Case{"ur5", 5, 1 * M_PI / 180}, Case{"iiwa7", 12, 1 * M_PI / 180}}) {
    SCOPED_TRACE(c.robot);
    const Robot r = io::load_robot(c.robot);
    IkWorkspace ws(r);
    Rng rng(seed_from_text(c.robot));
    const auto qs = joint_segment(r, rng, c.points, 0.3, 0.6);
    const auto poses = poses_of(r, qs);
    PathOptions plain;
    plain.max_revolute_step = c.max_step;
    PathOptions dense = plain;
    dense.keep_subdivisions = true;
    const PathResult p = solve_path(r, poses, qs[0], plain, ws);
    const PathResult d = solve_path(r, poses, qs[0], dense, ws);
    ASSERT_TRUE(p.ok()) << p.message;
    ASSERT_TRUE(d.ok()) << d.message;
    int subdivisions = 0, waypoint_rows = 0;
    for (const PathPoint& pt : p.points) subdivisions += pt.subdivisions;
    ASSERT_GT(subdivisions, 0);
    if (r.dof() == 6) {  // iiwa7's smoothing drops the subdivisions of the points it moves
      EXPECT_EQ(d.points.size(), p.points.size() + static_cast<std::size_t>(subdivisions));
    }
    EXPECT_GT(d.points.size(), p.points.size());
    double last_fraction = 0.0;
    for (std::size_t i = 0; i < d.points.size(); ++i) {
      const PathPoint& pt = d.points[i];
      SCOPED_TRACE(i);
      const Eigen::VectorXd previous = i == 0 ? qs[0] : Eigen::VectorXd(d.points[i - 1].q);
      const double step = (Eigen::VectorXd(pt.q) - previous).cwiseAbs().maxCoeff();
      EXPECT_NEAR(pt.max_step, step, 1e-15);
      EXPECT_LE(step, c.max_step + 1e-12);
      ASSERT_GE(pt.waypoint, 0);
      const auto k = static_cast<std::size_t>(pt.waypoint);
      if (pt.fraction == 1.0) {
        ASSERT_EQ(k, static_cast<std::size_t>(waypoint_rows));
        EXPECT_EQ(Eigen::VectorXd(pt.q), Eigen::VectorXd(p.points[k].q));
        EXPECT_EQ(pt.subdivisions, p.points[k].subdivisions);
        ++waypoint_rows;
        last_fraction = 0.0;
        continue;
      }
      EXPECT_GT(pt.fraction, last_fraction);
      EXPECT_LT(pt.fraction, 1.0);
      EXPECT_EQ(pt.subdivisions, 0);
      last_fraction = pt.fraction;
      const Transform a = k == 0 ? fk(r, qs[0]) : poses[k - 1], b = poses[k];
      const Eigen::Vector3d position = a.translation() + pt.fraction * (b.translation() - a.translation());
      const Eigen::Quaterniond rotation =
          Eigen::Quaterniond(a.linear()).slerp(pt.fraction, Eigen::Quaterniond(b.linear()));
      const Transform at = fk(r, pt.q);
      EXPECT_LE((at.translation() - position).norm(), 1e-6);
      EXPECT_LE(Eigen::AngleAxisd(Eigen::Quaterniond(at.linear()) * rotation.inverse()).angle(), 1e-6);
    }
    EXPECT_EQ(waypoint_rows, static_cast<int>(p.points.size()));
  }
}

// A path that needs more subdivisions than PathOptions::max_subdivisions stops where it crosses the
// cap, with the points before kept: a fine step with a deep subdivision (ur5 moving 0.5 rad at 1e-7
// rad steps, depth 24) otherwise solved 13.9 million poses into 15 GB.
TEST(Path, APathNeedingMoreSubdivisionsThanTheCapStopsAtTheLimit) {
  const Robot r = io::load_robot("puma560");
  IkWorkspace ws(r);
  Rng rng(4);
  const auto qs = joint_segment(r, rng, 6, 0.2, 1.0);  // as AStepTooLargeForTheDepthIsNotASingularity
  PathOptions o;
  o.max_revolute_step = 1 * M_PI / 180;
  const PathResult free_run = solve_path(r, poses_of(r, qs), qs[0], o, ws);
  ASSERT_TRUE(free_run.ok()) << to_string(free_run.issue) << ": " << free_run.message;
  long long total = 0;
  int last = -1;  // the last waypoint subdivided
  for (std::size_t k = 0; k < free_run.points.size(); ++k) {
    total += free_run.points[k].subdivisions;
    if (free_run.points[k].subdivisions > 0) last = static_cast<int>(k);
  }
  ASSERT_GT(free_run.points[0].subdivisions, 0) << "the first waypoint subdivided: the test below needs it";
  o.max_subdivisions = total;
  EXPECT_TRUE(solve_path(r, poses_of(r, qs), qs[0], o, ws).ok()) << "exactly the subdivisions it needs";
  o.max_subdivisions = total - 1;
  const PathResult capped = solve_path(r, poses_of(r, qs), qs[0], o, ws);
  ASSERT_EQ(capped.status, PathStatus::discontinuous);
  EXPECT_EQ(capped.issue, PathIssue::subdivision_limit);
  EXPECT_STREQ(to_string(capped.issue), "subdivision_limit");
  EXPECT_EQ(capped.joint, -1);
  EXPECT_EQ(capped.failed_index, last);
  ASSERT_EQ(capped.points.size(), static_cast<std::size_t>(last));
  for (std::size_t k = 0; k < capped.points.size(); ++k)
    EXPECT_EQ(Eigen::VectorXd(capped.points[k].q), Eigen::VectorXd(free_run.points[k].q));
  EXPECT_NE(capped.message.find(fmt::format("waypoint {}: the path needs more than {} subdivisions", last, total - 1)),
            std::string::npos)
      << capped.message;
  // No subdivision allowed: the first step that needs one stops the path.
  o.max_subdivisions = 0;
  const PathResult none = solve_path(r, poses_of(r, qs), qs[0], o, ws);
  EXPECT_EQ(none.issue, PathIssue::subdivision_limit);
  EXPECT_EQ(none.failed_index, 0);
  EXPECT_TRUE(none.points.empty());
}

// A straight line between two reachable waypoints may leave the workspace: puma560 near its folded
// shoulder (joint 2 at about 3 rad), where the middle of a 0.12 rad joint step has no solution (the
// closed form's set complete and empty). The path stops there as unreachable, and says that the pose
// it could not reach is a subdivision's, at its fraction of the step (it said "the next pose" alone,
// which read as the waypoint's).
TEST(Path, AnUnreachableSubdivisionSaysWhereItLies) {
  const Robot r = io::load_robot("puma560");
  IkWorkspace ws(r);
  Rng rng(11);
  const auto qs = joint_segment(r, rng, 6, 0.2, 1.0);
  PathOptions o;
  o.max_revolute_step = 1 * M_PI / 180;
  const PathResult p = solve_path(r, poses_of(r, qs), qs[0], o, ws);
  ASSERT_EQ(p.status, PathStatus::discontinuous);
  EXPECT_EQ(p.issue, PathIssue::unreachable) << p.message;
  EXPECT_EQ(p.failed_index, 2);
  EXPECT_NE(p.message.find("the next pose is outside the workspace"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("of the way along the step to this waypoint (a subdivision)"), std::string::npos)
      << p.message;
  // Every waypoint itself is reachable: the closed form holds each generating configuration.
  for (std::size_t k = 1; k < qs.size(); ++k) {
    IkRequest req;
    req.target = fk(r, qs[k]);
    SolveAllOptions all;
    all.periodic_copies = false;
    EXPECT_NE(solve_all(r, req, all).nearest(), nullptr) << k;
  }
}

// FUZZING.md, finding 34: where LM converged slowly, solve_path polishes the point and kept the
// polish when the sum of its two errors was smaller. Near stanford's wrist singularity a polish
// traded 9.99e-7 m and 3.2e-7 rad for 1.01e-6 m and 2.7e-7 rad: a kept point beyond the 1e-6 m
// asked for, in a path whose points all claim to be within the tolerances. The fuzzer's own input
// takes another route in this build (the steps near the singularity depend on the last bits), so
// these are paths of the same kind, from a start at the wrist singularity, that a scan of 400,000
// found to end beyond the tolerance before the fix (seeds 30611, 117737 and 130818: 1.064e-6,
// 1.019e-6 and 1.084e-6 m) and none after it.
TEST(Path, APolishNeverTakesAPointBeyondTheTolerances) {
  const Robot r = io::load_robot("stanford");
  IkWorkspace ws(r);
  for (const int seed : {30611, 117737, 130818}) {
    Rng rng(static_cast<std::uint64_t>(seed));
    Eigen::VectorXd start = Eigen::VectorXd::Zero(6);
    start[2] = 0.7874;
    start[4] = seed % 2 ? 0.0 : (rng.uniform() - 0.5) * 1e-6;  // q5 at 0, or within 5e-7 of it
    std::vector<Transform> poses;
    Eigen::VectorXd q = start;
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 6; ++i)
        q[i] += (rng.uniform() - 0.5) * std::pow(10.0, -4.0 * rng.uniform()) * (i == 2 ? 0.002 : 0.3);
      poses.push_back(fk(r, q));
    }
    PathOptions o;
    o.max_subdivision_depth = 14;
    o.max_subdivisions = 60;
    o.max_iterations_per_pose = 10 + seed % 30;
    o.secondary = SecondaryGoal::mid_limits;
    o.keep_branch = true;
    o.keep_subdivisions = true;
    const PathResult p = solve_path(r, poses, start, o, ws);
    EXPECT_FALSE(p.points.empty()) << seed << ": " << p.message;
    for (const PathPoint& pt : p.points) {
      EXPECT_LE(pt.position_error, o.position_tolerance) << seed << ": " << pt.waypoint << " " << pt.fraction;
      EXPECT_LE(pt.orientation_error, o.orientation_tolerance) << seed << ": " << pt.waypoint << " " << pt.fraction;
    }
  }
}

// A redundant arm whose solve stops on a joint limit steps aside from it (half a step, through the
// null space) and solves again, before the step is subdivided. No other test reached that retry.
// Of 6,000 paths (panda and iiwa7, each starting 0.02 rad inside one joint's limit and pushed 0.03
// rad outwards four times) it made one complete that fails without it: this one, whose joint
// limit stops it otherwise. (The retry ran on 19,529 steps of those paths: 37 times it helped.)
TEST(Path, ARedundantArmStepsAsideFromALimit) {
  const Robot r = io::load_robot("panda");
  IkWorkspace ws(r);
  Rng rng(1787);
  Eigen::VectorXd start(r.dof());
  random_configuration(r, rng, start);
  const int j = static_cast<int>(rng.uniform() * static_cast<double>(r.dof()));
  const JointLimits& lim = *r.joints()[static_cast<std::size_t>(j)].limits;
  const bool up = rng.uniform() < 0.5;
  start[j] = up ? lim.upper - 0.02 : lim.lower + 0.02;
  std::vector<Transform> poses;
  Eigen::VectorXd q = start;
  for (int k = 0; k < 4; ++k) {
    q[j] += up ? 0.03 : -0.03;
    for (Eigen::Index i = 0; i < q.size(); ++i)
      if (i != j) q[i] += (rng.uniform() - 0.5) * 0.05;
    poses.push_back(fk(r, q));
  }
  const PathResult p = solve_path(r, poses, start, PathOptions{}, ws);
  EXPECT_EQ(p.status, PathStatus::complete) << p.message;
  ASSERT_EQ(p.points.size(), poses.size());
  for (const PathPoint& pt : p.points) {
    EXPECT_TRUE(r.within_limits(pt.q, 1e-9)) << pt.q.transpose();
    EXPECT_LE(pt.position_error, 1e-6);
    EXPECT_LE(pt.orientation_error, 1e-6);
  }
}
