#pragma once
/// Many requests at once, on all cores: one workspace per thread, results in input order.

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "dhik/ik.hpp"

namespace dhik {

struct BatchOptions {
  int threads = 0;  ///< 0: std::thread::hardware_concurrency()
  /// Called now and then from one worker thread with (solved, total); may be empty.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// The number of threads solve_batch runs for `requests` requests: options.threads (or the cores),
/// at most one per request, at least one.
std::size_t batch_threads(const BatchOptions& options, std::size_t requests);

/// Solves every request with `solver`. The solver must be thread-safe (every dhik solver is).
std::vector<IkResult> solve_batch(const Solver& solver, const Robot& robot, std::span<const IkRequest> requests,
                                  const BatchOptions& options = {});

}  // namespace dhik
