#pragma once
/// Many requests at once, on several cores: one workspace per thread, results in input order.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "dhik/analytic.hpp"
#include "dhik/ik.hpp"

namespace dhik {

struct BatchOptions {
  int threads = 0;  ///< threads, the caller's included; 0: std::thread::hardware_concurrency()
  /// Called now and then, from the calling thread, with (solved, total); may be empty.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// The random seed of the target with global index `index` in a batch seeded with `seed`: the CLI's
/// `--targets` with `--seed`/`--first-index` and Python's `ik_batch(seed=, first_index=)` use it, so
/// that a file cut into shards gives the same results as the whole.
constexpr std::uint64_t batch_random_seed(std::uint64_t seed, std::uint64_t index) noexcept {
  return derive_seed(seed, index);
}

/// The number of threads a batch of `requests` requests runs on: options.threads (or the cores),
/// at most one per request, at least one.
std::size_t batch_threads(const BatchOptions& options, std::size_t requests);

namespace detail {
class HelperPool;
}

/// A reusable batch runner for one robot: its worker threads and their workspaces are made once,
/// so batches after the first allocate nothing (with the results given by the caller). Solves
/// inside a batch use no helper threads of their own (IkWorkspace::max_helper_threads = 0): the
/// batch's threads are all the threads there are.
class BatchSolver {
 public:
  explicit BatchSolver(const Robot& robot, BatchOptions options = {});
  BatchSolver(const BatchSolver&) = delete;
  BatchSolver& operator=(const BatchSolver&) = delete;
  ~BatchSolver();

  /// Solves requests[i] into results[i]. Throws dhik::Error when the sizes differ. The solver must
  /// be thread-safe (every dhik solver is).
  void solve(const Solver& solver, std::span<const IkRequest> requests, std::span<IkResult> results);
  /// AutoSolver with options[i] for requests[i]: a 7-DoF arm's held joint value or arm angle per
  /// target, as solve_all's per-target options. Throws dhik::Error when the sizes differ.
  void solve(std::span<const IkRequest> requests, std::span<IkResult> results, std::span<const AutoOptions> options);
  /// solve_all of requests[i] into solutions[i], on the same threads. Throws dhik::Error when the
  /// sizes differ. Allocates nothing after the first batch when the sets have room (IkSolutions'
  /// capacity).
  void solve_all(std::span<const IkRequest> requests, std::span<IkSolutions> solutions,
                 const SolveAllOptions& options = {});
  /// As above with options[i] for requests[i]: a held joint's value or an arm angle per target (a
  /// 7-DoF arm's redundancy swept across a dataset, say). Throws dhik::Error when the sizes differ.
  void solve_all(std::span<const IkRequest> requests, std::span<IkSolutions> solutions,
                 std::span<const SolveAllOptions> options);
  /// Runs task(i, workspace) for i in [0, n) on the batch's threads (the caller's included), each
  /// thread with its own workspace for this robot: work of one's own per request beside a solve
  /// (reading its input, writing its output), so that nothing of it runs on one thread alone. The
  /// task must be safe to call from several threads at once and must not throw (std::terminate).
  template <class Task>
  void for_each(std::size_t n, Task& task) {
    run(
        n, [](void* t, std::size_t i, IkWorkspace& ws) noexcept { (*static_cast<Task*>(t))(i, ws); }, &task);
  }

  [[nodiscard]] const Robot& robot() const noexcept { return robot_; }
  /// Threads, the caller's included, that a batch of this size would run on.
  [[nodiscard]] std::size_t threads(std::size_t requests) const { return batch_threads(options_, requests); }

 private:
  /// Runs task(user, i, workspace) for i in [0, n) on the batch's threads, each with its own workspace.
  void run(std::size_t n, void (*task)(void*, std::size_t, IkWorkspace&), void* user);
  Robot robot_;
  BatchOptions options_;
  IkWorkspace ws_;
  std::unique_ptr<detail::HelperPool> pool_;
};

/// Solves every request with `solver` on a BatchSolver made for the call.
std::vector<IkResult> solve_batch(const Solver& solver, const Robot& robot, std::span<const IkRequest> requests,
                                  const BatchOptions& options = {});

}  // namespace dhik
