#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace dhik;

namespace {

IkRequest request_for(const Transform& target, std::uint64_t seed) {
  IkRequest r;
  r.target = target;
  r.random_seed = seed;
  r.time_budget_s = 0;  // iterations only, so results do not depend on the machine's load
  r.max_iterations = 20000;
  return r;
}

}  // namespace

class LmRoundTrip : public ::testing::TestWithParam<std::string> {};

// FK -> IK -> FK on random targets within the limits, from the middle of the limits and from random seeds.
TEST_P(LmRoundTrip, ReachesEveryRandomTargetWithinLimits) {
  const Robot robot = io::load_robot(GetParam());
  const LmSolver solver;
  IkWorkspace ws(robot);
  Rng rng(101);
  const int n = test::cases(200);
  int converged = 0;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q_true, seed;
    random_configuration(robot, rng, q_true);
    IkRequest req = request_for(fk(robot, q_true), static_cast<std::uint64_t>(i));
    if (i % 2) random_configuration(robot, rng, req.start);
    const IkResult r = solver.solve(robot, req, ws);
    const PoseError e = pose_error(req.target, fk(robot, r.q));
    if (r.ok()) {
      ++converged;
      EXPECT_LE(e.position, 1e-6);
      EXPECT_LE(e.orientation, 1e-6);
      EXPECT_TRUE(robot.within_limits(r.q, 1e-12)) << r.q.transpose();
      EXPECT_TRUE(r.within_limits);
    }
    EXPECT_NEAR(r.position_error, e.position, 1e-12);
  }
  EXPECT_EQ(converged, n) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(BuiltIns, LmRoundTrip,
                         ::testing::Values("puma260", "kuka", "puma560", "iiwa7", "stanford", "ur5", "panda"));

TEST(Lm, ScaraWithItsFourDofMask) {
  // x, y, z and the rotation about z: what a 4-DoF SCARA can do.
  const Robot scara = io::load_robot("scara");
  const LmSolver solver;
  Rng rng(7);
  for (int i = 0; i < test::cases(100); ++i) {
    Eigen::VectorXd q;
    random_configuration(scara, rng, q);
    IkRequest req = request_for(fk(scara, q), static_cast<std::uint64_t>(i));
    req.weights << 1, 1, 1, 0, 0, 1;
    const IkResult r = solver.solve(scara, req);
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    EXPECT_LE(r.position_error, 1e-6);
    EXPECT_LE(r.orientation_error, 1e-6);  // reachable targets: the masked axes agree anyway
  }
}

TEST(Lm, PositionOnlyIgnoresOrientation) {
  const Robot robot = io::load_robot("puma560");
  Transform target = fk(robot, test::deg({10, -60, 40, 20, 30, 40}));
  target.linear() = rotation_from_abc(1, 2, 3);  // an orientation the position is never reached with
  IkRequest req = request_for(target, 1);
  req.weights << 1, 1, 1, 0, 0, 0;
  const IkResult r = LmSolver().solve(robot, req);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r.position_error, 1e-6);
  EXPECT_GT(r.orientation_error, 1e-3);
}

TEST(Lm, OrientationOnly) {
  const Robot robot = io::load_robot("ur5");
  Transform target = fk(robot, test::deg({10, -60, 40, 20, 30, 40}));
  target.translation() = Eigen::Vector3d(5, 5, 5);  // far out of reach: ignored
  IkRequest req = request_for(target, 2);
  req.weights << 0, 0, 0, 1, 1, 1;
  const IkResult r = LmSolver().solve(robot, req);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_LE(r.orientation_error, 1e-6);
}

TEST(Lm, BeyondReachIsUnreachableWithTheClosestPose) {
  const Robot robot = io::load_robot("puma560");
  const Transform target = transform_from_xyz_abc({2.0, 0, 0.5}, {0, 0, 0});
  IkRequest req = request_for(target, 3);
  const IkResult r = LmSolver().solve(robot, req);
  EXPECT_EQ(r.status, IkStatus::unreachable);
  EXPECT_TRUE(r.q.allFinite());
  // The closest pose is the arm stretched towards the target: about 2 - reach away.
  EXPECT_GT(r.position_error, 1.0);
  EXPECT_LT(r.position_error, 1.25);
}

TEST(Lm, UnreachableOrientationEndsUnreachable) {
  // The SCARA's tool always points down; (A, 0, 0) asks for it to point up.
  const Robot scara = io::load_robot("scara");
  IkRequest req =
      request_for(transform_from_pose_vector((Vector6() << 500, 300, -150, -85, 0, 0).finished(), scara.units()), 4);
  req.max_iterations = 3000;
  const IkResult r = LmSolver().solve(scara, req);
  EXPECT_EQ(r.status, IkStatus::unreachable);
  EXPECT_LT(r.position_error, 1e-6);             // the position is reached...
  EXPECT_NEAR(r.orientation_error, M_PI, 1e-6);  // ...the orientation is a half-turn off
}

TEST(Lm, TimeBudgetIsHonoured) {
  const Robot scara = io::load_robot("scara");
  IkRequest req;
  req.target = transform_from_pose_vector((Vector6() << 500, 300, -150, -85, 0, 0).finished(), scara.units());
  req.time_budget_s = 2e-3;
  req.max_iterations = 1000000000;  // without the time budget this would run for minutes
  const IkResult r = LmSolver().solve(scara, req);
  EXPECT_FALSE(r.ok());
  // Unreachable once 32 attempts stalled (kStallEvidence), else the budget's status: a sanitizer
  // build runs fewer in 2 ms.
  if (r.attempts >= 32)
    EXPECT_EQ(r.status, IkStatus::unreachable);
  else
    EXPECT_EQ(r.status, IkStatus::time_limit);
  EXPECT_LT(r.time_us, 500e3);  // generous: sanitizer builds and a loaded machine
  EXPECT_GT(r.attempts, 1);
}

TEST(Lm, NearSingularTargets) {
  // Wrist singular (q5 = 0), elbow fully stretched (q3 such that a3/d4 align), and shoulder over the base.
  const Robot robot = io::load_robot("puma560");
  const LmSolver solver;
  int k = 0;
  for (const auto& q : {test::deg({30, -45, 2.9167, 0, 1e-4, 0}), test::deg({-30, -45, 2.9167, 0, 45, 0}),
                        test::deg({15, -90, 92.6864, 30, 0, 60}), test::deg({80, -90, 92.6864, 0, 60, 0})}) {
    const IkResult r = solver.solve(robot, request_for(fk(robot, q), static_cast<std::uint64_t>(k++)));
    EXPECT_TRUE(r.ok()) << to_string(r.status) << " " << r.position_error << " " << r.orientation_error;
  }
}

TEST(Lm, TargetsAtTheJointLimits) {
  const Robot robot = io::load_robot("iiwa7");
  const LmSolver solver;
  Rng rng(55);
  for (int i = 0; i < test::cases(50); ++i) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    for (Eigen::Index j = 0; j < q.size(); j += 2)
      q[j] = (i + j) % 2 ? robot.joint(static_cast<std::size_t>(j)).limits->upper
                         : robot.joint(static_cast<std::size_t>(j)).limits->lower;
    const IkResult r = solver.solve(robot, request_for(fk(robot, q), static_cast<std::uint64_t>(i)));
    ASSERT_TRUE(r.ok()) << i;
    EXPECT_TRUE(robot.within_limits(r.q, 0.0));
  }
}

TEST(Lm, ContinuousJointsComeBackWrapped) {
  const Robot robot = io::load_robot("puma560");
  IkRequest req = request_for(fk(robot, test::deg({170, -60, 40, 170, 30, -170})), 5);
  req.start = test::deg({900, 0, 0, -700, 0, 0});
  const IkResult r = LmSolver().solve(robot, req);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r.q.cwiseAbs().maxCoeff(), M_PI + 1e-12);
}

TEST(Lm, DeterministicForASeed) {
  const Robot robot = io::load_robot("panda");
  const LmSolver solver;
  Rng rng(8);
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q), 1234 + static_cast<std::uint64_t>(i));
    random_configuration(robot, rng, req.start);
    const IkResult a = solver.solve(robot, req), b = solver.solve(robot, req);
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

TEST(Lm, RacingRestartsAreDeterministicWhateverTheThreadCount) {
  const Robot robot = io::load_robot("panda");
  Rng rng(9);
  LmOptions o1, o2, o4, late;
  o2.threads = 2;
  o4.threads = 4;
  o2.race_after_us = o4.race_after_us = 0;  // the helpers join every solve at once
  late.threads = 2;                         // the default: they join after 20 us
  IkWorkspace shared(robot);                // its helpers are rebuilt when the thread count changes
  IkWorkspace reused(robot);                // and reused when it does not
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q), 99 + static_cast<std::uint64_t>(i));
    random_configuration(robot, rng, req.start);
    const IkResult a = LmSolver(o1).solve(robot, req);
    const IkResult b = LmSolver(o2).solve(robot, req, shared);
    const IkResult c = LmSolver(o4).solve(robot, req, shared);
    const IkResult d = LmSolver(late).solve(robot, req, reused);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok() && d.ok());
    EXPECT_EQ(a.q, b.q) << i;
    EXPECT_EQ(a.q, c.q) << i;
    EXPECT_EQ(a.q, d.q) << i;
  }
  LmOptions fast;
  fast.threads = 2;
  fast.race_after_us = 0;
  fast.deterministic = false;
  IkWorkspace ws(robot);
  for (int i = 0; i < 50; ++i) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q), static_cast<std::uint64_t>(i));
    random_configuration(robot, rng, req.start);
    const IkResult r = LmSolver(fast).solve(robot, req, ws);
    ASSERT_TRUE(r.ok()) << i;
    EXPECT_LE(pose_error(req.target, fk(robot, r.q)).position, 1e-6);
  }
}

TEST(Lm, InvalidRequests) {
  const Robot robot = io::load_robot("ur5");
  const LmSolver solver;
  IkRequest req;
  req.start = Eigen::VectorXd::Zero(5);
  EXPECT_EQ(solver.solve(robot, req).status, IkStatus::invalid_input);
  req.start = Eigen::VectorXd();
  req.target.translation().x() = std::nan("");
  IkResult r = solver.solve(robot, req);
  EXPECT_EQ(r.status, IkStatus::invalid_input);
  EXPECT_TRUE(r.q.allFinite());
  req.target = Transform::Identity();
  req.position_tolerance = 0;
  EXPECT_EQ(solver.solve(robot, req).status, IkStatus::invalid_input);
  req.position_tolerance = 1e-6;
  req.weights.setZero();
  EXPECT_EQ(solver.solve(robot, req).status, IkStatus::invalid_input);
}

TEST(Lm, StatusNames) {
  EXPECT_STREQ(to_string(IkStatus::converged), "converged");
  EXPECT_STREQ(to_string(IkStatus::unreachable), "unreachable");
  EXPECT_STREQ(to_string(IkStatus::iteration_limit), "iteration_limit");
  EXPECT_STREQ(to_string(IkStatus::time_limit), "time_limit");
  EXPECT_STREQ(to_string(IkStatus::non_finite), "non_finite");
  EXPECT_STREQ(to_string(IkStatus::invalid_input), "invalid_input");
}

TEST(Lm, TraceRecordsEveryIteration) {
  const Robot robot = io::load_robot("puma560");
  IkRequest req = request_for(fk(robot, test::deg({10, -50, 30, 20, 40, 50})), 1);
  req.record_trace = true;
  const IkResult r = LmSolver().solve(robot, req);
  ASSERT_TRUE(r.ok());
  const std::vector<TraceRow>& trace = r.trace;
  ASSERT_EQ(static_cast<int>(trace.size()), r.iterations);
  EXPECT_LT(trace.back().position_error, trace.front().position_error);
}

namespace {

struct FirstAttemptStats {
  int first_attempt = 0;  ///< solves that converged in their first attempt
  long iterations = 0;
  int converged = 0;
};

FirstAttemptStats random_seed_solves(const Robot& robot, const LmSolver& solver, int n) {
  IkWorkspace ws(robot);
  Rng rng(303);
  FirstAttemptStats s;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q_true;
    random_configuration(robot, rng, q_true);
    IkRequest req = request_for(fk(robot, q_true), static_cast<std::uint64_t>(i));
    random_configuration(robot, rng, req.start);
    const IkResult r = solver.solve(robot, req, ws);
    s.converged += r.ok() ? 1 : 0;
    s.first_attempt += (r.ok() && r.attempts == 1) ? 1 : 0;
    s.iterations += r.iterations;
  }
  return s;
}

}  // namespace

// The null-space centring only acts on redundant tasks: a 6-DoF arm on a full pose is untouched.
TEST(Lm, CentringLeavesNonRedundantSolvesBitIdentical) {
  const Robot robot = io::load_robot("puma560");
  LmOptions off;
  off.centring = 0;
  const LmSolver with{LmOptions{}}, without{off};
  IkWorkspace ws(robot);
  Rng rng(17);
  for (int i = 0; i < 50; ++i) {
    Eigen::VectorXd q_true;
    random_configuration(robot, rng, q_true);
    IkRequest req = request_for(fk(robot, q_true), static_cast<std::uint64_t>(i));
    random_configuration(robot, rng, req.start);
    const IkResult a = with.solve(robot, req, ws), b = without.solve(robot, req, ws);
    ASSERT_EQ(a.iterations, b.iterations) << "target " << i;
    ASSERT_EQ(a.q, b.q) << "target " << i;
  }
}

// On the 7-DoF arms, pulling towards the middle of the limits in the first attempt makes that
// attempt succeed more often from random seeds (measured on these targets: panda 157 -> 224 of 300,
// iiwa7 216 -> 260; iterations -18 to -21 %).
TEST(Lm, CentringHelpsRedundantArmsFromRandomSeeds) {
  for (const char* name : {"panda", "iiwa7"}) {
    const Robot robot = io::load_robot(name);
    LmOptions off;
    off.centring = 0;
    const FirstAttemptStats with = random_seed_solves(robot, LmSolver{}, 300);
    const FirstAttemptStats without = random_seed_solves(robot, LmSolver{off}, 300);
    EXPECT_EQ(with.converged, 300) << name;
    EXPECT_EQ(without.converged, 300) << name;
    EXPECT_GT(with.first_attempt, without.first_attempt + 30) << name;
    EXPECT_LT(with.iterations, without.iterations) << name;
    std::printf("%s: first attempt %d -> %d of 300, iterations %ld -> %ld\n", name, without.first_attempt,
                with.first_attempt, without.iterations, with.iterations);
  }
}

// Path following (issue 12): later attempts restart near the start instead of at the middle of the
// limits and at uniform draws. Forced to restart (six iterations an attempt, starts a radian off), LM then ends at the
// solution nearest the start (the closed form's, the independent reference) far more often.
TEST(Lm, RestartNearStartKeepsLaterAttemptsNearTheStart) {
  EXPECT_FALSE(LmOptions{}.restart_near_start);
  const Robot robot = io::load_robot("puma560");
  LmOptions near;
  near.max_iterations_per_attempt = 6;
  near.restart_near_start = true;
  LmOptions spread = near;
  spread.restart_near_start = false;
  IkWorkspace ws(robot);
  Rng rng(21);
  int restarted = 0, nearest_near = 0, nearest_spread = 0, converged_near = 0;
  const int n = test::cases(100);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    IkRequest req = request_for(fk(robot, q), static_cast<std::uint64_t>(i));
    req.start = q;
    for (Eigen::Index k = 0; k < 6; ++k) req.start[k] += rng.uniform(-1.0, 1.0);
    const IkResult a = LmSolver(near).solve(robot, req, ws), b = LmSolver(spread).solve(robot, req, ws);
    converged_near += a.ok() ? 1 : 0;
    if (a.attempts == 1) {
      EXPECT_TRUE((a.q - b.q).isZero(0));  // attempt 0 (the start) is the same
      continue;
    }
    ++restarted;
    const IkSolutions all = solve_all(robot, req);
    ASSERT_NE(all.nearest(), nullptr);
    auto is_nearest = [&](const IkResult& r) {
      double d = 0;
      for (Eigen::Index k = 0; k < 6; ++k)
        d = std::max(d, std::abs(std::remainder(r.q[k] - all.nearest()->q[k], 2 * M_PI)));
      return r.ok() && d < 1e-5;
    };
    nearest_near += is_nearest(a) ? 1 : 0;
    nearest_spread += is_nearest(b) ? 1 : 0;
  }
  EXPECT_GE(converged_near, n - n / 100);  // six iterations an attempt leave a rare one at 2e-6
  ASSERT_GE(restarted, n / 10);            // the test exercises restarts
  EXPECT_GE(nearest_near, restarted / 3) << restarted << " restarted, " << nearest_spread << " without the option";
  EXPECT_GT(nearest_near, 2 * nearest_spread) << restarted << " restarted";
}

// Stalled attempts are evidence of an unreachable target only in numbers: a budget that ends the
// search after a few stalls answers the budget's status (two stalls were taken as evidence, and
// reachable panda targets were called unreachable: 0.05 % of 200,000 under load).
TEST(Lm, AFewStallsAreNoEvidenceOfUnreachable) {
  const Robot scara = io::load_robot("scara");  // its tool points down: (A, 0, 0) asks for up
  IkRequest req =
      request_for(transform_from_pose_vector((Vector6() << 500, 300, -150, -85, 0, 0).finished(), scara.units()), 4);
  req.max_iterations = 60;  // a few attempts, each stalling
  IkResult r = LmSolver().solve(scara, req);
  EXPECT_EQ(r.status, IkStatus::iteration_limit);
  EXPECT_GE(r.attempts, 2);
  EXPECT_LT(r.attempts, 32);
  req.max_iterations = 3000;  // plenty: the stalls are evidence
  r = LmSolver().solve(scara, req);
  EXPECT_EQ(r.status, IkStatus::unreachable);
  EXPECT_GE(r.attempts, 32);
}
