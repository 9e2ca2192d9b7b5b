#pragma once
// Helper threads kept in an IkWorkspace, for the solvers that use more than the caller's thread:
// LM's racing restarts and the parallel method's candidates.

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "dhik/ik.hpp"

namespace dhik::detail {

/// Each helper has its own IkWorkspace and sleeps until it is offered a job: a function pointer and
/// a context on the caller's stack, so handing one over allocates nothing. A helper that wakes too
/// late finds its offer withdrawn and goes back to waiting, so the caller never waits for a
/// wake-up, only for a helper that is running the job. Helpers spin for a few microseconds after a
/// job before they sleep, so that jobs offered back to back (an iteration of Algorithm 2 lasts a
/// few microseconds) find them awake.
class HelperPool {
 public:
  using Job = void (*)(void* context, IkWorkspace& ws);

  HelperPool(const Robot& robot, int helpers);
  HelperPool(const HelperPool&) = delete;
  HelperPool& operator=(const HelperPool&) = delete;
  ~HelperPool();

  [[nodiscard]] int size() const noexcept { return static_cast<int>(helpers_.size()); }
  /// Offers the job to the first `count` helpers and returns at once. finish() must follow before
  /// the next offer.
  void offer(Job job, void* context, int count) noexcept;
  /// Withdraws the offer from helpers that have not taken it, and waits for those that have.
  void finish() noexcept;

 private:
  static constexpr int kIdle = 0, kOffered = 1, kRunning = 2;
  struct Helper {
    std::unique_ptr<IkWorkspace> ws;
    std::thread thread;
    std::atomic<int> state{kIdle};
  };
  void loop(Helper& h);

  std::vector<Helper> helpers_;
  std::atomic<unsigned> generation_{0};
  std::atomic<bool> stop_{false};
  Job job_ = nullptr;
  void* context_ = nullptr;
  int offered_ = 0;
};

/// The pool of `ws` with at least `helpers` helpers, started (or grown) on first use. Allocates
/// only then. helpers must be > 0.
HelperPool& helper_pool(const Robot& robot, IkWorkspace& ws, int helpers);

/// How many helpers a solve may use: the solver's wish, capped by the workspace's limit.
inline int allowed_helpers(int wanted, const IkWorkspace& ws) noexcept {
  if (wanted <= 0) return 0;
  return ws.max_helper_threads < 0 ? wanted : std::min(wanted, ws.max_helper_threads);
}

}  // namespace dhik::detail
