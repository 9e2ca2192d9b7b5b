#include <gtest/gtest.h>

#include <atomic>

#include "test_support.hpp"

using namespace dhik;

namespace {

PaperOptions paper_tolerance() {
  PaperOptions p;
  p.pose_vector_tolerance = 1.0;  // the paper's eps_r: about 1 mm / 1 deg
  return p;
}

ParallelOptions parallel_options(int threads, PaperOptions p = paper_tolerance()) {
  ParallelOptions o;
  o.paper = p;
  o.threads = threads;
  return o;
}

IkRequest request(const Transform& target, std::uint64_t seed = 1) {
  IkRequest r;
  r.target = target;
  r.random_seed = seed;
  r.time_budget_s = 0;
  r.max_iterations = 5000;
  return r;
}

/// Reachable as judged by the default solver: within 0.1 mm and 0.01 deg.
bool reachable(const Robot& robot, const Transform& target) {
  IkRequest r = request(target);
  r.position_tolerance = 1e-4;
  r.orientation_tolerance = 1e-4;
  r.max_iterations = 30000;
  return LmSolver().solve(robot, r).ok();
}

}  // namespace

TEST(PaperMethods, SolveEveryReachablePrintedCase) {
  const auto cases = paper::parse_cases(paper::builtin_cases_tsv());
  const JacobianSolver single(paper_tolerance());
  const ParallelSolver parallel(parallel_options(2));
  int solved = 0, skipped = 0;
  for (const auto& c : cases) {
    if (c.robot == "redundant7" || c.robot == "scara") continue;  // separate tests below
    const Robot r = io::load_robot(c.robot);
    const Transform target = transform_from_pose_vector(c.target, r.units());
    if (!reachable(r, target)) {
      ++skipped;
      continue;
    }
    IkRequest req = request(target);
    if (c.start) req.start = io::from_robot_units(r, *c.start);
    for (const Solver* s : {static_cast<const Solver*>(&single), static_cast<const Solver*>(&parallel)}) {
      const IkResult res = s->solve(r, req);
      EXPECT_TRUE(res.ok()) << s->name() << " " << c.table << " " << c.target.transpose() << " "
                            << to_string(res.status);
      EXPECT_LT(res.position_error, 1e-3) << s->name() << " " << c.table;
      EXPECT_LT(res.orientation_error, 2.0 * M_PI / 180) << s->name() << " " << c.table;
    }
    ++solved;
  }
  // Puma 560 II-c row 1 (= III-a row 2) lies 3.9 mm outside the workspace. (III-b rows 2-4, printed
  // to 0.01 from singular boundary configurations, lie 6 to 11 um outside it: solved at 0.1 mm.)
  EXPECT_EQ(solved, 20);
  EXPECT_EQ(skipped, 2);
}

TEST(PaperMethods, ReachOneMicrometreWhenAsked) {
  const Robot r = io::load_robot("puma560");
  const Transform target = fk(r, test::deg({20, -40, 30, 10, 50, -20}));
  PaperOptions tight;  // pose_vector_tolerance 0: the request's true tolerances
  for (const Solver* s : std::initializer_list<const Solver*>{new JacobianSolver(tight),
                                                              new ParallelSolver(parallel_options(2, tight))}) {
    const IkResult res = s->solve(r, request(target));
    EXPECT_TRUE(res.ok()) << s->name() << " " << to_string(res.status);
    EXPECT_LE(res.position_error, 1e-6);
    EXPECT_LE(res.orientation_error, 1e-6);
    delete s;
  }
}

TEST(PaperMethods, ParallelResultIsBitIdenticalWhateverTheThreadCount) {
  const Robot r = io::load_robot("puma260");
  const Transform target = transform_from_pose_vector((Vector6() << -70, -160, 360, 30, 85, 0).finished(), r.units());
  const IkRequest req = request(target, 42);
  const IkResult a = ParallelSolver(parallel_options(1)).solve(r, req);
  const IkResult b = ParallelSolver(parallel_options(2)).solve(r, req);
  const IkResult c = ParallelSolver(parallel_options(16)).solve(r, req);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.q, c.q);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.iterations, c.iterations);
  // Another seed gives another path.
  const IkResult d = ParallelSolver(parallel_options(2)).solve(r, request(target, 43));
  EXPECT_NE(a.q, d.q);
}

TEST(PaperMethods, SingularStartConverges) {
  // Table III(a): the Puma 560 starts at (90, -90, 92.6864, 0, 90, 0), a singular configuration.
  const Robot r = io::load_robot("puma560");
  IkRequest req = request(transform_from_pose_vector((Vector6() << -100, 150, 850, 30, 60, 0).finished(), r.units()));
  req.start = test::deg({90, -90, 92.6864, 0, 90, 0});
  Workspace ws(r);
  Jacobian j;
  fk_jacobian(r, req.start, j);
  const Eigen::MatrixXd jd = j;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jd);
  EXPECT_LT(svd.singularValues()[5] / svd.singularValues()[0], 1e-3);  // it really is singular
  EXPECT_TRUE(JacobianSolver(paper_tolerance()).solve(r, req).ok());
  EXPECT_TRUE(ParallelSolver(parallel_options(2)).solve(r, req).ok());
}

TEST(PaperMethods, SingularGoalsConverge) {
  // Table III(b): targets made from singular configurations (taken exactly, not as printed).
  const Robot r = io::load_robot("puma560");
  for (const auto& q : {test::deg({30, -45, 2.9167, 0, 0, 0}), test::deg({-30, -45, 2.9167, 0, 45, 0}),
                        test::deg({15, -90, 92.6864, 30, 0, 60}), test::deg({80, -90, 92.6864, 0, 60, 0})}) {
    const IkRequest req = request(fk(r, q));
    const IkResult a = JacobianSolver(paper_tolerance()).solve(r, req);
    const IkResult b = ParallelSolver(parallel_options(2)).solve(r, req);
    EXPECT_TRUE(a.ok()) << to_string(a.status) << " " << a.position_error;
    EXPECT_TRUE(b.ok()) << to_string(b.status) << " " << b.position_error;
    EXPECT_LT(b.position_error, 1e-3);
  }
}

TEST(PaperMethods, RedundantIiwaConverges) {
  const Robot r = io::load_robot("iiwa7");
  Rng rng(4);
  for (int i = 0; i < test::cases(10); ++i) {
    Eigen::VectorXd q;
    random_configuration(r, rng, q);
    const IkRequest req = request(fk(r, q), static_cast<std::uint64_t>(i));
    const IkResult a = JacobianSolver(paper_tolerance()).solve(r, req);
    const IkResult b = ParallelSolver(parallel_options(2)).solve(r, req);
    EXPECT_TRUE(a.ok()) << i << " " << to_string(a.status);
    EXPECT_TRUE(b.ok()) << i << " " << to_string(b.status);
    EXPECT_EQ(b.within_limits,
              r.within_limits(b.q, kWithinLimitsTolerance));  // the paper's methods ignore limits: say so
  }
}

TEST(PaperMethods, ScaraPrintedTargetIsUnreachableAndItsC180ReadingConverges) {
  const Robot r = io::load_robot("scara");
  const Vector6 printed = (Vector6() << 500, 300, -150, -85, 0, 0).finished();
  for (const Solver* s : std::initializer_list<const Solver*>{new JacobianSolver(paper_tolerance()),
                                                              new ParallelSolver(parallel_options(2))}) {
    const IkResult bad = s->solve(r, request(transform_from_pose_vector(printed, r.units())));
    EXPECT_EQ(bad.status, IkStatus::unreachable) << s->name();
    EXPECT_LT(bad.position_error, 2e-3) << s->name();  // the position is reached, to the paper's ~1 mm
    EXPECT_NEAR(bad.orientation_error, M_PI, 1e-3) << s->name();
    Vector6 c180 = printed;
    c180[5] = 180;
    const IkResult good = s->solve(r, request(transform_from_pose_vector(c180, r.units())));
    EXPECT_TRUE(good.ok()) << s->name() << " " << to_string(good.status);
    EXPECT_LT(good.orientation_error, 1.0 * M_PI / 180);
    delete s;
  }
}

TEST(PaperMethods, SelectionRuleCanBeReplaced) {
  // A rule that prefers candidates keeping joint 1 near zero, among those that get closer.
  const Robot r = io::load_robot("puma560");
  const Transform target = fk(r, test::deg({5, -40, 30, 10, 50, -20}));
  ParallelOptions o = parallel_options(2);
  std::atomic<int> calls{0};  // the rule runs on the worker threads, concurrently
  o.selection = [&calls](const Candidate& c, const IkRequest&) {
    ++calls;
    return c.pose_vector_error + 100.0 * std::abs((*c.q)[0]);
  };
  const IkResult res = ParallelSolver(o).solve(r, request(target));
  EXPECT_TRUE(res.ok());
  EXPECT_GT(calls, 16);
  EXPECT_LT(std::abs(res.q[0]), 0.2);
}

TEST(PaperMethods, AttenuationSchedules) {
  EXPECT_STREQ(to_string(Attenuation::constant), "constant");
  const Robot r = io::load_robot("puma260");
  const IkRequest req = request(fk(r, test::deg({20, -40, 30, 10, 50, -20})));
  for (const auto a : {Attenuation::constant, Attenuation::exponential, Attenuation::error_ratio}) {
    PaperOptions p = paper_tolerance();
    p.attenuation = a;
    IkRequest traced = req;
    traced.record_trace = true;
    const IkResult res = JacobianSolver(p).solve(r, traced);
    EXPECT_TRUE(res.ok()) << to_string(a);
    ASSERT_EQ(static_cast<int>(res.trace.size()), res.iterations + 1);  // the start, then every iteration
    EXPECT_DOUBLE_EQ(res.trace[1].alpha, 1.0);
  }
}
