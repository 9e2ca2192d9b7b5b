#include "dhik/batch.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

namespace dhik {

std::size_t batch_threads(const BatchOptions& options, std::size_t requests) {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  return std::clamp<std::size_t>(options.threads > 0 ? static_cast<std::size_t>(options.threads) : cores, 1,
                                 std::max<std::size_t>(1, requests));
}

std::vector<IkResult> solve_batch(const Solver& solver, const Robot& robot, std::span<const IkRequest> requests,
                                  const BatchOptions& options) {
  std::vector<IkResult> results(requests.size());
  const std::size_t threads = batch_threads(options, requests.size());
  constexpr std::size_t chunk = 16;
  std::atomic<std::size_t> next{0}, done{0};
  auto work = [&](bool reports) {
    IkWorkspace ws(robot);
    while (true) {
      const std::size_t begin = next.fetch_add(chunk);
      if (begin >= requests.size()) return;
      const std::size_t end = std::min(begin + chunk, requests.size());
      for (std::size_t i = begin; i < end; ++i) results[i] = solver.solve(robot, requests[i], ws);
      const std::size_t total = done.fetch_add(end - begin) + (end - begin);
      if (reports && options.progress) options.progress(total, requests.size());
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (options.progress) options.progress(requests.size(), requests.size());
  return results;
}

}  // namespace dhik
