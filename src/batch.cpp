#include "dhik/batch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "dhik/error.hpp"
#include "helper_pool.hpp"

namespace dhik {
namespace {
constexpr std::size_t kChunk = 16;  // requests a thread takes at a time
}  // namespace

std::size_t batch_threads(const BatchOptions& options, std::size_t requests) {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  return std::clamp<std::size_t>(options.threads > 0 ? static_cast<std::size_t>(options.threads) : cores, 1,
                                 std::max<std::size_t>(1, requests));
}

BatchSolver::BatchSolver(const Robot& robot, BatchOptions options)
    : robot_(robot), options_(std::move(options)), ws_(robot_) {
  ws_.max_helper_threads = 0;
}

BatchSolver::~BatchSolver() = default;

namespace {

/// field: the span's name; entry: what one of its entries is ("result", "set of options").
void check_sizes(const char* function, std::size_t requests, std::size_t given, const char* field, const char* entry) {
  if (requests != given)
    throw Error(
        ErrorContext{{}, {}, {}, field, fmt::format("{} entries", given)},
        fmt::format("BatchSolver::{}: expected one {} per request ({}), got {}", function, entry, requests, given));
}

}  // namespace

void BatchSolver::solve(const Solver& solver, std::span<const IkRequest> requests, std::span<IkResult> results) {
  check_sizes("solve", requests.size(), results.size(), "results", "result");
  struct Job {
    const Solver& solver;
    const Robot& robot;
    std::span<const IkRequest> requests;
    std::span<IkResult> results;
  } job{solver, robot_, requests, results};
  run(
      requests.size(),
      [](void* j, std::size_t i, IkWorkspace& ws) {
        auto& b = *static_cast<Job*>(j);
        b.results[i] = b.solver.solve(b.robot, b.requests[i], ws);
      },
      &job);
}

void BatchSolver::solve(std::span<const IkRequest> requests, std::span<IkResult> results,
                        std::span<const AutoOptions> options) {
  check_sizes("solve", requests.size(), results.size(), "results", "result");
  check_sizes("solve", requests.size(), options.size(), "options", "set of options");
  struct Job {
    const Robot& robot;
    std::span<const IkRequest> requests;
    std::span<IkResult> results;
    std::span<const AutoOptions> options;
  } job{robot_, requests, results, options};
  run(
      requests.size(),
      [](void* j, std::size_t i, IkWorkspace& ws) {
        auto& b = *static_cast<Job*>(j);
        b.results[i] = AutoSolver(b.options[i]).solve(b.robot, b.requests[i], ws);  // no allocation: a few options
      },
      &job);
}

namespace {

/// solve_all of every request on the batch's threads: options[i * stride] for request i (a stride
/// of 0: one set of options for all).
struct AllJob {
  const Robot& robot;
  std::span<const IkRequest> requests;
  std::span<IkSolutions> solutions;
  const SolveAllOptions* options;
  std::size_t stride;
};

void solve_one(void* job, std::size_t i, IkWorkspace& ws) {
  const auto& b = *static_cast<const AllJob*>(job);
  dhik::solve_all(b.robot, b.requests[i], ws, b.solutions[i], b.options[i * b.stride]);
}

}  // namespace

void BatchSolver::solve_all(std::span<const IkRequest> requests, std::span<IkSolutions> solutions,
                            const SolveAllOptions& options) {
  check_sizes("solve_all", requests.size(), solutions.size(), "solutions", "set of solutions");
  AllJob job{robot_, requests, solutions, &options, 0};
  run(requests.size(), solve_one, &job);
}

void BatchSolver::solve_all(std::span<const IkRequest> requests, std::span<IkSolutions> solutions,
                            std::span<const SolveAllOptions> options) {
  check_sizes("solve_all", requests.size(), solutions.size(), "solutions", "set of solutions");
  check_sizes("solve_all", requests.size(), options.size(), "options", "set of options");
  AllJob job{robot_, requests, solutions, options.data(), 1};
  run(requests.size(), solve_one, &job);
}

void BatchSolver::run(std::size_t n, void (*task)(void*, std::size_t, IkWorkspace&), void* user) {
  int helpers = static_cast<int>(batch_threads(options_, n)) - 1;
  if (helpers > 0 && (!pool_ || pool_->wanted() < helpers)) {
    pool_.reset();
    pool_ = std::make_unique<detail::HelperPool>(robot_, helpers);
  }
  // Fewer helpers than asked for where the system refused threads (HelperPool): the rest is the caller's.
  if (helpers > 0) helpers = std::min(helpers, pool_->size());
  std::atomic<std::size_t> next{0}, done{0};
  struct Context {
    std::size_t n;
    void (*task)(void*, std::size_t, IkWorkspace&);
    void* user;
    std::atomic<std::size_t>& next;
    std::atomic<std::size_t>& done;
    const std::function<void(std::size_t, std::size_t)>* progress;  ///< the caller's thread reports
    /// Takes chunks until none is left.
    void run(IkWorkspace& ws, bool caller) const {
      std::size_t reported = 0;
      while (true) {
        const std::size_t begin = next.fetch_add(kChunk, std::memory_order_relaxed);
        if (begin >= n) return;
        const std::size_t end = std::min(begin + kChunk, n);
        for (std::size_t i = begin; i < end; ++i) task(user, i, ws);
        const std::size_t total = done.fetch_add(end - begin, std::memory_order_relaxed) + (end - begin);
        if (caller && *progress && total - reported >= std::max<std::size_t>(kChunk, n / 100)) {
          reported = total;
          (*progress)(total, n);
        }
      }
    }
  } context{n, task, user, next, done, &options_.progress};
  // The helpers' workspaces have no helpers of their own (HelperPool makes them so).
  if (helpers > 0)
    pool_->offer([](void* c, IkWorkspace& ws) { static_cast<Context*>(c)->run(ws, false); }, &context, helpers);
  context.run(ws_, true);
  if (helpers > 0) pool_->finish();
  if (options_.progress) options_.progress(n, n);
}

std::vector<IkResult> solve_batch(const Solver& solver, const Robot& robot, std::span<const IkRequest> requests,
                                  const BatchOptions& options) {
  std::vector<IkResult> results(requests.size());
  BatchSolver batch(robot, options);
  batch.solve(solver, requests, results);
  return results;
}

}  // namespace dhik
