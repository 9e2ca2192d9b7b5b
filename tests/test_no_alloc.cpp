// Counts heap allocations: a solve, FK and the Jacobian must make none once the workspace exists.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace dhik;

TEST(NoAllocation, FkJacobianAndSerialSolves) {
  for (const std::string name : {"puma560", "iiwa7", "panda", "scara", "stanford"}) {
    const Robot robot = io::load_robot(name);
    Workspace ws(robot);
    IkWorkspace iws(robot);
    Jacobian jac;
    const LmSolver lm;
    Rng rng(1);
    std::vector<IkRequest> reqs(50);
    for (auto& r : reqs) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      r.target = fk(robot, q);
      random_configuration(robot, rng, r.seed);
      r.time_budget_s = 0;
      r.max_iterations = 3000;
    }
    const Eigen::VectorXd q0 = reqs[0].seed;
    g_allocations = 0;
    g_counting = true;
    double sink = 0;
    for (const auto& r : reqs) {
      sink += fk(robot, q0, ws).translation().x();
      sink += fk_jacobian(robot, q0, ws, jac)(0, 0);
      const IkResult res = lm.solve(robot, r, iws);
      sink += res.q[0];
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << name;
    EXPECT_TRUE(std::isfinite(sink));
  }
}
