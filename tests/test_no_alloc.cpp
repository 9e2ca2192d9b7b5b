// Counts heap allocations: a solve, FK and the Jacobian must make none once the workspace exists.
// Both ways in are counted: operator new, and C's malloc family, which Eigen's dynamic matrices use
// (std::malloc, not new). The C functions are replaced by this program's own, which forward to
// glibc's; a sanitizer replaces them itself, so its builds count operator new only.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void count() noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DHIK_COUNT_MALLOC 0
#else
#define DHIK_COUNT_MALLOC 1
#endif

#if DHIK_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  count();
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count();
  return __libc_memalign(a, n);
}
void* memalign(std::size_t a, std::size_t n) {
  count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  count();
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif

void* operator new(std::size_t n) {
  if (!DHIK_COUNT_MALLOC) count();  // else malloc counts it
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

// The counter counts: one Eigen vector of dynamic size (malloc), one std::vector (new).
TEST(NoAllocation, TheCounterSeesNewAndMalloc) {
  g_allocations = 0;
  g_counting = true;
  {
    Eigen::VectorXd v(100);
    v.setZero();
    EXPECT_EQ(v.sum(), 0.0);
  }
  const long eigen = g_allocations.load();
  {
    std::vector<int> w(10, 1);
    EXPECT_EQ(w.size(), 10u);
  }
  g_counting = false;
  EXPECT_EQ(eigen, DHIK_COUNT_MALLOC ? 1 : 0);  // under a sanitizer, new only
  EXPECT_EQ(g_allocations.load(), DHIK_COUNT_MALLOC ? 2 : 1);
}

using namespace dhik;

namespace {
/// 50 reachable targets with random seeds, iteration budgets only.
std::vector<IkRequest> random_requests(const Robot& robot, std::uint64_t seed) {
  return test::random_requests(robot, seed, 50, 3000);
}
}  // namespace

TEST(NoAllocation, FkJacobianAndSerialSolves) {
  for (const std::string name : {"puma560", "iiwa7", "panda", "scara", "stanford"}) {
    const Robot robot = io::load_robot(name);
    Workspace ws(robot);
    IkWorkspace iws(robot);
    Jacobian jac;
    const LmSolver lm;
    const std::vector<IkRequest> reqs = random_requests(robot, 1);
    const Eigen::VectorXd q0 = reqs[0].start;
    g_allocations = 0;
    g_counting = true;
    double sink = 0;
    for (const auto& r : reqs) {
      sink += fk(robot, q0).translation().x();
      sink += fk_jacobian(robot, q0, jac)(0, 0);
      const IkResult res = lm.solve(robot, r, iws);
      sink += res.q[0];
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << name;
    EXPECT_TRUE(std::isfinite(sink));
  }
}

// Racing solves keep their helper threads in the workspace: the first one starts them, the
// following ones allocate nothing.
TEST(NoAllocation, RacingSolvesAfterTheFirst) {
  const Robot robot = io::load_robot("panda");
  IkWorkspace iws(robot);
  LmOptions o;
  o.threads = 2;
  o.race_after_us = 0;  // the helper joins every solve
  const LmSolver lm(o);
  const std::vector<IkRequest> reqs = random_requests(robot, 2);
  ASSERT_TRUE(lm.solve(robot, reqs[0], iws).ok());  // starts the helper
  ASSERT_TRUE(iws.helpers.pool);
  g_allocations = 0;
  g_counting = true;
  int converged = 0;
  for (const auto& r : reqs) converged += lm.solve(robot, r, iws).ok() ? 1 : 0;
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(converged, 50);
}

// The paper's methods: after the first solve on a workspace (which sizes the parallel method's
// candidates and starts its helper thread), solves allocate nothing.
TEST(NoAllocation, PaperSolversAfterTheFirst) {
  for (const std::string name : {"puma560", "iiwa7", "scara"}) {
    const Robot robot = io::load_robot(name);
    IkWorkspace iws(robot);
    PaperOptions paper;
    paper.pose_vector_tolerance = 1.0;
    ParallelOptions par;
    par.paper = paper;
    par.threads = 2;
    const JacobianSolver single(paper);
    const ParallelSolver parallel(par);
    std::vector<IkRequest> reqs = random_requests(robot, 3);
    reqs.resize(10);
    for (auto& r : reqs) r.max_iterations = 300;
    (void)parallel.solve(robot, reqs[0], iws);
    ASSERT_TRUE(iws.helpers.pool);
    g_allocations = 0;
    g_counting = true;
    int iterations = 0;
    for (const auto& r : reqs) {
      iterations += single.solve(robot, r, iws).iterations;
      iterations += parallel.solve(robot, r, iws).iterations;
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << name;
    EXPECT_GT(iterations, 20) << name;
  }
}

// A BatchSolver keeps its threads and workspaces: a batch after the first allocates nothing when the
// caller provides the results.
TEST(NoAllocation, BatchAfterTheFirst) {
  const Robot robot = io::load_robot("ur5");
  BatchOptions opts;
  opts.threads = 2;
  BatchSolver batch(robot, opts);
  const LmSolver lm;
  const std::vector<IkRequest> reqs = random_requests(robot, 4);
  std::vector<IkResult> results(reqs.size());
  batch.solve(lm, reqs, results);
  g_allocations = 0;
  g_counting = true;
  batch.solve(lm, reqs, results);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  for (const auto& r : results) EXPECT_TRUE(r.ok());
}

// solve_all (closed forms, 2-pi copies, the numerical method) and AutoSolver allocate nothing once
// the workspace and the solution set exist and one solve has run.
namespace {
void expect_solve_all_and_auto_allocate_nothing(const std::string& name, const SolveAllOptions& options,
                                                const AutoOptions& auto_options) {
  const Robot robot = io::load_robot(name);
  IkWorkspace ws(robot);
  IkSolutions sols;
  const AutoSolver automatic(auto_options);
  const std::vector<IkRequest> reqs = random_requests(robot, 3);
  solve_all(robot, reqs[0], ws, sols, options);
  (void)automatic.solve(robot, reqs[0], ws);
  g_allocations = 0;
  g_counting = true;
  std::size_t found = 0;
  for (const auto& r : reqs) {
    solve_all(robot, r, ws, sols, options);
    found += sols.size();
    found += automatic.solve(robot, r, ws).ok() ? 1 : 0;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << name;
  EXPECT_GT(found, reqs.size()) << name;
}
}  // namespace

TEST(NoAllocation, SolveAllAndAuto) {
  SolveAllOptions options;
  options.max_attempts = 5;
  for (const std::string name : {"puma560", "ur5", "stanford", "scara", "iiwa7", "panda"})
    expect_solve_all_and_auto_allocate_nothing(name, options, {});
}

// A 7-DoF arm at an arm angle: solve_all's closed form and auto's search over its candidates.
TEST(NoAllocation, SolveAllAndAutoAtAnArmAngle) {
  SolveAllOptions options;
  options.arm_angle = 0.7;
  AutoOptions auto_options;
  auto_options.arm_angle = 0.7;
  expect_solve_all_and_auto_allocate_nothing("iiwa7", options, auto_options);
}

// A copied solution set has its capacity reserved: solving into it allocates nothing either.
TEST(NoAllocation, SolveAllIntoACopiedSet) {
  const Robot robot = io::load_robot("ur5");
  IkWorkspace ws(robot);
  const std::vector<IkRequest> reqs = random_requests(robot, 4);
  IkSolutions original;
  solve_all(robot, reqs[0], ws, original);
  IkSolutions copy = original;
  g_allocations = 0;
  g_counting = true;
  for (const auto& r : reqs) solve_all(robot, r, ws, copy);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_FALSE(copy.empty());
}

// branch_of reads the closed form's set alone: no allocation, even the first time, on every class
// with a closed form (iiwa7 holding its default joint at q's value).
TEST(NoAllocation, BranchOf) {
  for (const std::string name : {"puma560", "ur5", "stanford", "scara", "iiwa7"}) {
    const Robot robot = io::load_robot(name);
    IkWorkspace ws(robot);
    IkSolutions scratch;
    Rng rng(3);
    std::vector<Eigen::VectorXd> qs;
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      qs.push_back(q);
    }
    int labelled = 0, same = 0;
    g_allocations = 0;
    g_counting = true;
    for (const auto& q : qs) {
      const Branch b = branch_of(robot, q), passed = branch_of(robot, q, ws, scratch);
      labelled += b.shoulder != 0 || b.elbow != 0 || b.wrist != 0;
      same += b.shoulder == passed.shoulder && b.elbow == passed.elbow && b.wrist == passed.wrist;
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << name;
    EXPECT_GT(labelled, 0) << name;
    EXPECT_EQ(same, static_cast<int>(qs.size())) << name;
  }
}
