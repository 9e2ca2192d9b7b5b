// Degenerate but legal robots (zero-length links, every axis parallel, 1 DoF, 32 DoF, prismatic
// only) and hostile requests (NaN, infinity, huge numbers, non-unit rotations, out of reach,
// malformed fields). Every solver must come back with a finite q of dof() entries, within its
// iteration and time budgets, with the status the header promises.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "dhik/dhik.hpp"

namespace dhik {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Slack over a time budget: a loaded CI machine, sanitizers, the final FK of a result.
constexpr double kSlackUs = 50e3;

struct NamedRobot {
  std::string name;
  Robot robot;
};

Robot zero_links() {  // three revolute joints, every length zero, axes all along z: a pure wrist about z
  RobotBuilder b;
  b.name("zero_links");
  for (int i = 0; i < 3; ++i) b.add_revolute({0.0, 0.0, 0.0, 0.0});
  return b.build();
}

Robot planar6() {  // six parallel axes: motion in the x-y plane plus yaw only
  RobotBuilder b;
  b.name("planar6");
  for (int i = 0; i < 6; ++i) b.add_revolute({0.3, 0.0, 0.0, 0.0}, JointLimits{-3.0, 3.0});
  return b.build();
}

Robot one_dof() { return RobotBuilder().name("one_dof").add_revolute({0.5, 0.0, 0.0, 0.0}).build(); }

Robot dof32() {
  RobotBuilder b;
  b.name("dof32");
  for (int i = 0; i < 32; ++i)
    b.add_revolute({0.05, (i % 2 ? 1.0 : -1.0) * kPi / 2, 0.02, 0.0}, JointLimits{-2.0, 2.0});
  return b.build();
}

Robot cartesian() {  // three prismatic joints along three orthogonal axes; orientation fixed
  return RobotBuilder()
      .name("cartesian")
      .add_prismatic({0.0, -kPi / 2, 0.0, 0.0}, {-1.0, 1.0})
      .add_prismatic({0.0, -kPi / 2, 0.0, -kPi / 2}, {-1.0, 1.0})
      .add_prismatic({0.0, 0.0, 0.0, 0.0}, {-1.0, 1.0})
      .build();
}

std::vector<NamedRobot> hostile_robots() {
  return {{"zero_links", zero_links()},
          {"planar6", planar6()},
          {"one_dof", one_dof()},
          {"dof32", dof32()},
          {"cartesian", cartesian()}};
}

LmSolver lm_solver() { return LmSolver(); }
JacobianSolver jacobian_solver() { return JacobianSolver(); }
ParallelSolver parallel_solver() {
  ParallelOptions o;
  o.threads = 2;
  o.candidates = 8;
  return ParallelSolver(o);
}

/// The three solvers by name, made fresh for each use.
struct SolverSet {
  LmSolver lm = lm_solver();
  JacobianSolver jacobian = jacobian_solver();
  ParallelSolver parallel = parallel_solver();
  [[nodiscard]] std::vector<const Solver*> all() const { return {&lm, &jacobian, &parallel}; }
};

/// A configuration inside the limits (continuous joints in [-pi, pi)), reproducible.
Eigen::VectorXd random_q(const Robot& robot, std::uint64_t seed) {
  Rng rng(seed);
  JointVector q;
  random_configuration(robot, rng, q);
  return q;
}

Transform translated(double x, double y, double z) {
  Transform t = Transform::Identity();
  t.translation() << x, y, z;
  return t;
}

/// What every result must satisfy, whatever the request.
void expect_sane(const Robot& robot, const IkRequest& req, const IkResult& res, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(res.q.size(), static_cast<Eigen::Index>(robot.dof()));
  EXPECT_TRUE(res.q.allFinite()) << res.q.transpose();
  EXPECT_GE(res.iterations, 0);
  EXPECT_LE(res.iterations, std::max(0, req.max_iterations));
  EXPECT_TRUE(std::isfinite(res.time_us));
  if (req.time_budget_s > 0) {
    EXPECT_LE(res.time_us, req.time_budget_s * 1e6 + kSlackUs);
  }
  if (res.status != IkStatus::invalid_input && res.status != IkStatus::non_finite) {
    EXPECT_TRUE(std::isfinite(res.position_error)) << to_string(res.status);
    EXPECT_TRUE(std::isfinite(res.orientation_error)) << to_string(res.status);
    EXPECT_GE(res.position_error, 0.0);
    EXPECT_GE(res.orientation_error, 0.0);
    EXPECT_LE(res.orientation_error, kPi + 1e-12);
  }
}

// -------------------------------------------------------------------------------------------------
// The robots themselves

TEST(HostileRobots, ForwardKinematicsHasTheExpectedShape) {
  {  // zero-length links: the tool never leaves the origin, and turns about z by the sum of q
    const Robot r = zero_links();
    EXPECT_DOUBLE_EQ(r.reach_bound(), 0.0);
    const Eigen::Vector3d q(0.4, -1.1, 2.0);
    const Transform t = fk(r, q);
    EXPECT_EQ(t.translation().norm(), 0.0);
    EXPECT_NEAR(
        rotation_angle(t.linear().transpose() * Eigen::AngleAxisd(1.3, Eigen::Vector3d::UnitZ()).toRotationMatrix()),
        0.0, 1e-12);
  }
  {  // 1 DoF: a circle of radius 0.5
    const Robot r = one_dof();
    const Transform t = fk(r, Eigen::VectorXd::Constant(1, 0.9));
    EXPECT_NEAR(t.translation().x(), 0.5 * std::cos(0.9), 1e-15);
    EXPECT_NEAR(t.translation().y(), 0.5 * std::sin(0.9), 1e-15);
    EXPECT_EQ(t.translation().z(), 0.0);
  }
  {  // planar 6R: every joint axis is the base z axis, the tool stays in z = 0
    const Robot r = planar6();
    Workspace ws(r);
    Jacobian j;
    const Transform t = fk_jacobian(r, random_q(r, 7), j);
    EXPECT_NEAR(t.translation().z(), 0.0, 1e-15);
    for (Eigen::Index c = 0; c < j.cols(); ++c) {
      EXPECT_NEAR((j.block<3, 1>(3, c) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15) << c;
      EXPECT_NEAR(j(2, c), 0.0, 1e-15) << c;
    }
  }
  {  // 3 prismatic: three orthonormal directions, constant orientation, no angular part
    const Robot r = cartesian();
    Workspace ws(r);
    Jacobian j;
    const Transform t0 = fk_jacobian(r, Eigen::Vector3d(0.3, -0.7, 0.9), j);
    const Eigen::Matrix3d lin = j.topRows<3>();
    EXPECT_NEAR(std::abs(lin.determinant()), 1.0, 1e-12);
    EXPECT_NEAR((lin.transpose() * lin - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_EQ(j.bottomRows<3>().norm(), 0.0);
    const Transform t1 = fk(r, Eigen::Vector3d(-1.0, 1.0, 0.0));
    EXPECT_NEAR(rotation_angle(t0.linear().transpose() * t1.linear()), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(r.reach_bound(), 3.0);
  }
  {  // 32 DoF: the most the library takes; one more is refused
    const Robot r = dof32();
    EXPECT_EQ(r.dof(), 32u);
    EXPECT_TRUE(fk(r, random_q(r, 3)).matrix().allFinite());
    RobotBuilder b;
    for (int i = 0; i < 33; ++i) b.add_revolute({0.01, 0.0, 0.0, 0.0});
    EXPECT_THROW((void)b.build(), Error);
  }
}

// -------------------------------------------------------------------------------------------------
// Reachable targets: LM converges on every degenerate robot

TEST(HostileRobots, LmConvergesOnReachableTargets) {
  const LmSolver lm;
  for (const auto& [name, robot] : hostile_robots()) {
    for (std::uint64_t s = 1; s <= 5; ++s) {
      SCOPED_TRACE(name + " target " + std::to_string(s));
      IkRequest req;
      req.target = fk(robot, random_q(robot, 100 + s));
      req.random_seed = s;
      req.time_budget_s = 0.5;  // generous: this is about correctness, not speed
      const IkResult res = lm.solve(robot, req);
      expect_sane(robot, req, res, name);
      EXPECT_EQ(res.status, IkStatus::converged) << to_string(res.status);
      EXPECT_LE(res.position_error, req.position_tolerance);
      EXPECT_LE(res.orientation_error, req.orientation_tolerance);
      EXPECT_TRUE(res.within_limits);
      const PoseError e = pose_error(req.target, fk(robot, res.q));
      EXPECT_NEAR(e.position, res.position_error, 1e-15);
    }
  }
}

TEST(HostileRobots, PaperMethodsConvergeOnOneDofAndCartesian) {
  // A circle and a box: the finite-difference Jacobian's pseudo-inverse step is exact enough.
  SolverSet s;
  for (const Robot& robot : {one_dof(), cartesian()}) {
    IkRequest req;
    req.target = fk(
        robot, robot.dof() == 1 ? Eigen::VectorXd::Constant(1, 0.9) : Eigen::VectorXd(Eigen::Vector3d(0.4, -0.3, 0.2)));
    req.time_budget_s = 0.5;
    for (const Solver* solver : {static_cast<const Solver*>(&s.jacobian), static_cast<const Solver*>(&s.parallel)}) {
      const IkResult res = solver->solve(robot, req);
      expect_sane(robot, req, res, std::string(solver->name()) + " on " + robot.name());
      EXPECT_EQ(res.status, IkStatus::converged)
          << solver->name() << " on " << robot.name() << ": " << to_string(res.status);
      EXPECT_LE(res.position_error, 1e-6);
    }
  }
}

// -------------------------------------------------------------------------------------------------
// Out of reach

TEST(HostileTargets, BeyondTheReachBoundIsUnreachable) {
  const LmSolver lm;
  for (const auto& [name, robot] : hostile_robots()) {
    SCOPED_TRACE(name);
    const double dist = 2.0 * robot.reach_bound() + 0.5;
    IkRequest req;
    req.target = translated(dist / std::sqrt(3.0), dist / std::sqrt(3.0), dist / std::sqrt(3.0));
    const IkResult res = lm.solve(robot, req);
    expect_sane(robot, req, res, name);
    EXPECT_EQ(res.status, IkStatus::unreachable) << to_string(res.status);
    EXPECT_LE(res.attempts, 4);  // beyond reach: a few attempts, not the whole budget
    EXPECT_TRUE(res.within_limits);
    // The tool is never farther than the reach bound from the base.
    EXPECT_GE(res.position_error, dist - robot.reach_bound() - 1e-9);
  }
  {  // zero-length links: the position error is exactly the distance to the origin
    const Robot r = zero_links();
    IkRequest req;
    req.target = translated(0.25, 0.0, 0.0);
    const IkResult res = lm.solve(r, req);
    EXPECT_EQ(res.status, IkStatus::unreachable);
    EXPECT_DOUBLE_EQ(res.position_error, 0.25);
  }
}

TEST(HostileTargets, OutsideTheBoxOfAPrismaticRobotStopsAtTheLimit) {
  // Inside the reach bound (3 m) but 0.5 m beyond joint 1's upper limit: LM must end at the limit,
  // 0.5 m away, and say unreachable; it must not wander outside the limits.
  const Robot r = cartesian();
  Workspace ws(r);
  Jacobian j;
  const Eigen::Vector3d q_edge(1.0, 0.2, -0.3);
  Transform target = fk_jacobian(r, q_edge, j);
  target.translation() += 0.5 * j.block<3, 1>(0, 0);
  IkRequest req;
  req.target = target;
  req.time_budget_s = 0.05;
  const IkResult res = LmSolver().solve(r, req);
  expect_sane(r, req, res, "cartesian");
  EXPECT_EQ(res.status, IkStatus::unreachable) << to_string(res.status);
  EXPECT_TRUE(res.within_limits);
  EXPECT_NEAR(res.q[0], 1.0, 1e-9);
  EXPECT_NEAR(res.q[1], 0.2, 1e-6);
  EXPECT_NEAR(res.q[2], -0.3, 1e-6);
  EXPECT_NEAR(res.position_error, 0.5, 1e-6);

  // With the limits respected, the paper's methods end at the same edge.
  PaperOptions po;
  po.respect_limits = true;
  const IkResult rj = JacobianSolver(po).solve(r, req);
  expect_sane(r, req, rj, "jacobian");
  EXPECT_NE(rj.status, IkStatus::converged);
  EXPECT_TRUE(rj.within_limits);
  EXPECT_NEAR(rj.position_error, 0.5, 1e-3);
}

TEST(HostileTargets, OrientationsAPlanarArmCannotReach) {
  // Planar 6R, a reachable position but the tool tilted about x: no solution exists; LM must say
  // unreachable (every attempt stalls) and return the best planar pose, at the right distance.
  const Robot r = planar6();
  IkRequest req;
  req.target = fk(r, random_q(r, 5));
  req.target.linear() = req.target.linear() * Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitX()).toRotationMatrix();
  req.time_budget_s = 0.02;
  SolverSet s;
  for (const Solver* solver : s.all()) {
    const IkResult res = solver->solve(r, req);
    expect_sane(r, req, res, std::string(solver->name()));
    EXPECT_NE(res.status, IkStatus::converged) << solver->name();
    EXPECT_NE(res.status, IkStatus::invalid_input) << solver->name();
    EXPECT_NE(res.status, IkStatus::non_finite) << solver->name();
    // No planar pose is closer than the tilt itself.
    EXPECT_GE(res.orientation_error, 0.8 - 1e-9) << solver->name();
  }
  // Unreachable when every attempt stalled; time_limit when some attempt was still creeping along
  // when the budget ran out (the header's rule: unreachable needs evidence). Never anything else.
  const IkResult res = s.lm.solve(r, req);
  EXPECT_TRUE(res.status == IkStatus::unreachable || res.status == IkStatus::time_limit) << to_string(res.status);
  EXPECT_NEAR(res.orientation_error, 0.8, 1e-6);
  EXPECT_NEAR(res.position_error, 0.0, 1e-6);
  // Masking the unreachable components makes the same target solvable.
  req.weights << 1, 1, 1, 0, 0, 1;
  const IkResult masked = s.lm.solve(r, req);
  EXPECT_EQ(masked.status, IkStatus::converged) << to_string(masked.status);
  EXPECT_NEAR(masked.position_error, 0.0, 1e-6);
}

// -------------------------------------------------------------------------------------------------
// Malformed requests

TEST(HostileTargets, MalformedRequestsAreInvalidInput) {
  const Robot r = planar6();
  const Transform good = fk(r, random_q(r, 9));
  struct Case {
    std::string name;
    IkRequest req;
    InputError expected;
  };
  std::vector<Case> cases;
  auto add = [&](std::string name, InputError expected, auto&& edit) {
    IkRequest req;
    req.target = good;
    edit(req);
    cases.push_back({std::move(name), req, expected});
  };
  add("NaN in the target position", InputError::target_not_finite,
      [](IkRequest& q) { q.target.translation().x() = kNaN; });
  add("infinity in the target position", InputError::target_not_finite,
      [](IkRequest& q) { q.target.translation().y() = kInf; });
  add("NaN in the target rotation", InputError::target_not_finite,
      [](IkRequest& q) { q.target.linear()(1, 2) = kNaN; });
  add("rotation scaled by 2", InputError::target_not_rotation, [](IkRequest& q) { q.target.linear() *= 2.0; });
  add("rotation sheared", InputError::target_not_rotation, [](IkRequest& q) { q.target.linear()(0, 1) += 0.01; });
  add("zero rotation", InputError::target_not_rotation, [](IkRequest& q) { q.target.linear().setZero(); });
  add("last row not (0 0 0 1)", InputError::target_not_finite, [](IkRequest& q) { q.target.matrix()(3, 0) = kNaN; });
  add("seed too short", InputError::start_size, [](IkRequest& q) { q.start = Eigen::VectorXd::Zero(5); });
  add("seed too long", InputError::start_size, [](IkRequest& q) { q.start = Eigen::VectorXd::Zero(7); });
  add("NaN in the seed", InputError::start_not_finite, [](IkRequest& q) {
    q.start = Eigen::VectorXd::Zero(6);
    q.start[3] = kNaN;
  });
  add("infinite seed", InputError::start_not_finite,
      [](IkRequest& q) { q.start = Eigen::VectorXd::Constant(6, -kInf); });
  add("zero position tolerance", InputError::tolerance, [](IkRequest& q) { q.position_tolerance = 0.0; });
  add("zero orientation tolerance", InputError::tolerance, [](IkRequest& q) { q.orientation_tolerance = 0.0; });
  add("negative tolerance", InputError::tolerance, [](IkRequest& q) { q.position_tolerance = -1e-6; });
  add("NaN tolerance", InputError::tolerance, [](IkRequest& q) { q.orientation_tolerance = kNaN; });
  add("infinite tolerance", InputError::tolerance, [](IkRequest& q) { q.position_tolerance = kInf; });
  add("all weights zero", InputError::weights, [](IkRequest& q) { q.weights.setZero(); });
  add("negative weight", InputError::weights, [](IkRequest& q) { q.weights[2] = -1.0; });
  add("NaN weight", InputError::weights, [](IkRequest& q) { q.weights[4] = kNaN; });
  add("negative iteration budget", InputError::budget, [](IkRequest& q) { q.max_iterations = -1; });
  add("NaN time budget", InputError::budget, [](IkRequest& q) { q.time_budget_s = kNaN; });

  SolverSet s;
  const Eigen::VectorXd mid = r.mid_configuration();
  for (const Case& c : cases) {
    for (const Solver* solver : s.all()) {
      SCOPED_TRACE(c.name + " / " + std::string(solver->name()));
      const IkResult res = solver->solve(r, c.req);
      EXPECT_EQ(res.status, IkStatus::invalid_input) << to_string(res.status);
      EXPECT_EQ(res.input_error, c.expected) << to_string(res.input_error) << ": " << res.message();
      EXPECT_FALSE(res.message().empty());
      EXPECT_EQ(res.iterations, 0);
      ASSERT_EQ(res.q.size(), 6);
      EXPECT_TRUE(res.q.allFinite());
      // The q of an invalid request is the seed when it is usable, else the middle of the limits.
      const bool usable_seed = c.req.start.size() == 6 && c.req.start.allFinite();
      EXPECT_TRUE(res.q.isApprox(usable_seed ? Eigen::VectorXd(c.req.start) : mid) || (res.q - mid).norm() == 0.0);
      EXPECT_LE(res.time_us, kSlackUs);
    }
  }
  // The same target, well formed, is solved: the cases above fail for the field they change.
  IkRequest ok;
  ok.target = good;
  EXPECT_EQ(s.lm.solve(r, ok).status, IkStatus::converged);
}

TEST(HostileTargets, HugeAndTinyNumbers) {
  const Robot r = dof32();
  const LmSolver lm;
  SolverSet s;
  {  // 1e6 m away: a valid request, beyond reach
    IkRequest req;
    req.target = translated(1e6, -1e6, 1e6);
    for (const Solver* solver : s.all()) {
      const IkResult res = solver->solve(r, req);
      expect_sane(r, req, res, std::string(solver->name()) + " 1e6");
      EXPECT_NE(res.status, IkStatus::converged);
      EXPECT_NE(res.status, IkStatus::invalid_input);
      EXPECT_GT(res.position_error, 1.7e6 - r.reach_bound() - 1.0);
    }
    EXPECT_EQ(lm.solve(r, req).status, IkStatus::unreachable);
  }
  {  // 1e300 m: finite, but its square is not. Either answer is fine: rejected up front as
     // invalid_input, or solved and found unreachable / non_finite. Never converged, never NaN.
    IkRequest req;
    req.target = translated(1e300, 0, 0);
    for (const Solver* solver : s.all()) {
      const IkResult res = solver->solve(r, req);
      expect_sane(r, req, res, std::string(solver->name()) + " 1e300");
      EXPECT_NE(res.status, IkStatus::converged);
      EXPECT_FALSE(std::isnan(res.position_error));
    }
    const IkResult res = lm.solve(r, req);
    EXPECT_TRUE(res.status == IkStatus::unreachable || res.status == IkStatus::non_finite ||
                res.status == IkStatus::invalid_input)
        << to_string(res.status);
    EXPECT_LE(res.attempts, 4);
  }
  {  // denormal tolerances are still tolerances (> 0): valid, and nothing converges that tightly
    const Robot p = one_dof();
    IkRequest req;
    req.target = fk(p, Eigen::VectorXd::Constant(1, 0.3));
    req.position_tolerance = std::numeric_limits<double>::denorm_min();
    req.orientation_tolerance = std::numeric_limits<double>::denorm_min();
    req.max_iterations = 500;
    req.time_budget_s = 0.05;
    for (const Solver* solver : s.all()) {
      const IkResult res = solver->solve(p, req);
      expect_sane(p, req, res, std::string(solver->name()) + " denormal tolerance");
      EXPECT_NE(res.status, IkStatus::invalid_input);
      EXPECT_LT(res.position_error, 1e-9);  // it still gets as close as doubles allow
    }
  }
  {  // a seed far outside the limits (finite): valid; LM clamps it in and converges
    const Robot p = planar6();
    IkRequest req;
    req.target = fk(p, random_q(p, 11));
    req.start = Eigen::VectorXd::Constant(6, 1e200);
    req.time_budget_s = 0.5;
    const IkResult res = lm.solve(p, req);
    expect_sane(p, req, res, "huge seed");
    EXPECT_EQ(res.status, IkStatus::converged) << to_string(res.status);
    EXPECT_TRUE(res.within_limits);
  }
}

// -------------------------------------------------------------------------------------------------
// Budgets

TEST(HostileBudgets, IterationBudgetIsNeverExceeded) {
  SolverSet s;
  for (const auto& [name, robot] : hostile_robots()) {
    std::vector<Transform> targets;
    targets.push_back(fk(robot, random_q(robot, 21)));                   // reachable
    targets.push_back(translated(robot.reach_bound() + 1.0, 0.0, 0.0));  // beyond reach
    Transform tilted = fk(robot, random_q(robot, 22));
    tilted.linear() =
        tilted.linear() * Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    tilted.translation() += Eigen::Vector3d(0.01, -0.02, 0.03);
    targets.push_back(tilted);  // most likely not reachable by the degenerate robots
    for (int budget : {1, 2, 7, 31, 64}) {
      for (std::size_t t = 0; t < targets.size(); ++t) {
        IkRequest req;
        req.target = targets[t];
        req.max_iterations = budget;
        req.time_budget_s = 0.0;  // iterations only
        req.random_seed = static_cast<std::uint64_t>(budget);
        for (const Solver* solver : s.all()) {
          const std::string what = name + " / " + std::string(solver->name()) + " / budget " + std::to_string(budget) +
                                   " / target " + std::to_string(t);
          const IkResult res = solver->solve(robot, req);
          expect_sane(robot, req, res, what);
          EXPECT_LE(res.iterations, budget) << what;
          EXPECT_NE(res.status, IkStatus::invalid_input) << what;
          EXPECT_NE(res.status, IkStatus::time_limit) << what;  // there is no time limit
          if (res.status == IkStatus::iteration_limit) {
            EXPECT_EQ(res.iterations, budget) << what;
          }
        }
      }
    }
  }
}

TEST(HostileBudgets, TimeBudgetIsKept) {
  // Targets no solver can reach, an iteration budget that never runs out, restarts/stall detection
  // that never give up: only the time budget can end these solves.
  const double budget_s = 2e-3;
  LmOptions lo;
  lo.stall_iterations = 1 << 30;  // attempts end on their own iteration cap: never "all stalled"
  const LmSolver lm(lo);
  PaperOptions po;
  po.stall_iterations = 1 << 30;
  const JacobianSolver jac(po);
  ParallelOptions pa;
  pa.paper = po;
  pa.threads = 2;
  pa.candidates = 8;
  const ParallelSolver par(pa);
  const std::vector<const Solver*> solvers = {&lm, &jac, &par};

  for (const auto& [name, robot] : hostile_robots()) {
    Transform target = fk(robot, random_q(robot, 31));
    target.linear() =
        target.linear() * Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 0, 1).normalized()).toRotationMatrix();
    if (name == "dof32")
      target.translation() += Eigen::Vector3d(0.0, 0.0, 5.0);  // the others cannot tilt; this one cannot reach
    IkRequest req;
    req.target = target;
    req.max_iterations = std::numeric_limits<int>::max();
    req.time_budget_s = budget_s;
    for (const Solver* solver : solvers) {
      const std::string what = name + " / " + std::string(solver->name());
      const IkResult res = solver->solve(robot, req);
      expect_sane(robot, req, res, what);
      EXPECT_LE(res.time_us, budget_s * 1e6 + kSlackUs) << what;
      if (name == "dof32" && solver == &lm) {
        // Beyond the reach bound: LM gives up after a few attempts, well inside the budget.
        EXPECT_EQ(res.status, IkStatus::unreachable) << what << ": " << to_string(res.status);
        EXPECT_LE(res.attempts, 4) << what;
      } else {
        EXPECT_EQ(res.status, IkStatus::time_limit) << what << ": " << to_string(res.status);
        EXPECT_GE(res.time_us, budget_s * 1e6 * 0.9) << what;  // it used the budget, did not give up early
      }
    }
  }
}

// -------------------------------------------------------------------------------------------------
// Known library bugs, found by fuzz_ik (FUZZING.md). Disabled so the suite stays green; run them
// with --gtest_also_run_disabled_tests. Each one passes once its bug is fixed.

// Finding 1: a weight so large that the weighted error squared overflows makes every LM attempt end
// at once (non_finite, 0 iterations); with no time budget the solve never ends (2^31 attempts).
/// Exits 0 when the solve ends with a finite q; a hang is cut by alarm() into SIGALRM.
[[noreturn]] void solve_with_huge_weights() {
  alarm(5);
  const Robot r = one_dof();
  IkRequest req;
  req.target = translated(0.5, 0.0, 0.0);
  req.target.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  req.weights << 1, 1, 1, 1e308, 1e308, 1e308;
  req.max_iterations = 200;
  req.time_budget_s = 0.0;
  const IkResult res = LmSolver().solve(r, req);
  std::exit(res.q.allFinite() && res.iterations <= 200 ? 0 : 1);
}

TEST(HostileBugsDeathTest, HugeWeightsWithoutTimeBudgetEnd) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(solve_with_huge_weights(), ::testing::ExitedWithCode(0), "");
}

// Finding 2: max_iterations = 0 gives status non_finite, and q is whatever the workspace held from
// the previous solve (state leaks between calls).
TEST(HostileBugs, ZeroIterationBudgetReturnsTheSeedNotStaleState) {
  const Robot r = planar6();
  const LmSolver lm;
  IkWorkspace ws(r);
  IkRequest other;
  other.target = fk(r, Eigen::VectorXd::Constant(6, 0.7));
  ASSERT_EQ(lm.solve(r, other, ws).status, IkStatus::converged);
  IkRequest req;
  req.target = fk(r, Eigen::VectorXd::Constant(6, -0.4));
  req.max_iterations = 0;
  const IkResult res = lm.solve(r, req, ws);
  EXPECT_EQ(res.status, IkStatus::iteration_limit) << to_string(res.status);
  EXPECT_TRUE(res.q.isApprox(r.mid_configuration())) << res.q.transpose();
  // The racing solver answers the same (it said non_finite before, having run no attempt).
  LmOptions racing;
  racing.threads = 2;
  const IkResult raced = LmSolver(racing).solve(r, req, ws);
  EXPECT_EQ(raced.status, IkStatus::iteration_limit) << to_string(raced.status);
  EXPECT_TRUE(raced.q.isApprox(r.mid_configuration())) << raced.q.transpose();
  EXPECT_EQ(raced.attempts, 0);
  // With the start on the target, the start is a solution: converged, not iteration_limit (found by
  // an audit; the paper's solvers, auto and solve_all said converged already).
  IkRequest there;
  there.target = fk(r, r.mid_configuration());
  there.max_iterations = 0;
  for (const LmSolver& solver : {lm, LmSolver(racing)}) {
    const IkResult at = solver.solve(r, there, ws);
    EXPECT_EQ(at.status, IkStatus::converged) << to_string(at.status);
    EXPECT_EQ(at.iterations, 0);
    EXPECT_TRUE(at.q.isApprox(r.mid_configuration())) << at.q.transpose();
    EXPECT_LE(at.position_error, 1e-12);
  }
}

// Finding 3: a reflection (det = -1) passes the request check (only R^T R = I is tested), so LM
// spends its whole time budget on a target no robot can reach instead of returning invalid_input.
TEST(HostileBugs, ReflectionTargetIsInvalidInput) {
  const Robot r = planar6();
  IkRequest req;
  req.target = fk(r, Eigen::VectorXd::Constant(6, 0.2));
  req.target.linear() = req.target.linear() * Eigen::Vector3d(1, 1, -1).asDiagonal();
  const IkResult res = LmSolver().solve(r, req);
  EXPECT_EQ(res.status, IkStatus::invalid_input) << to_string(res.status);
}

}  // namespace
}  // namespace dhik
