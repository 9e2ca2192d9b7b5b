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

  /// Starts up to `helpers` helpers. What cannot be had (a workspace's memory, a thread the system
  /// refuses) leaves the pool smaller, down to none: the work is shared out from one counter that the
  /// caller takes from too, so fewer helpers only take longer, and no solve throws for it.
  HelperPool(const Robot& robot, int helpers) noexcept;
  HelperPool() noexcept = default;  ///< none
  HelperPool(const HelperPool&) = delete;
  HelperPool& operator=(const HelperPool&) = delete;
  ~HelperPool();

  /// The helpers running.
  [[nodiscard]] int size() const noexcept { return started_; }
  /// The helpers asked for (size() or more): the pool is not made again for as many.
  [[nodiscard]] int wanted() const noexcept { return wanted_; }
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
  int started_ = 0, wanted_ = 0;
  std::atomic<unsigned> generation_{0};
  std::atomic<bool> stop_{false};
  Job job_ = nullptr;
  void* context_ = nullptr;
  int offered_ = 0;
};

/// The pool of `ws` with at least `helpers` helpers asked for, started (or grown) on first use.
/// Allocates only then. helpers must be > 0. Never throws: it may have fewer helpers (see HelperPool).
HelperPool& helper_pool(const Robot& robot, IkWorkspace& ws, int helpers) noexcept;

/// A test's stand-in for a system that refuses threads: at most this many helper threads start in
/// a pool (-1: no limit). Only tests set it.
inline std::atomic<int> g_helper_thread_limit{-1};

/// How many helpers a solve may use: the solver's wish, capped by the workspace's limit.
inline int allowed_helpers(int wanted, const IkWorkspace& ws) noexcept {
  if (wanted <= 0) return 0;
  return ws.max_helper_threads < 0 ? wanted : std::min(wanted, ws.max_helper_threads);
}

}  // namespace dhik::detail
