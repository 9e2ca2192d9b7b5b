#include "helper_pool.hpp"

#include <algorithm>
#include <new>
#include <system_error>

namespace dhik::detail {
namespace {
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}
}  // namespace

HelperPool::HelperPool(const Robot& robot, int helpers) noexcept : wanted_(helpers) {
  int ready = 0;
  try {
    helpers_ = std::vector<Helper>(static_cast<std::size_t>(std::max(helpers, 0)));
    for (auto& h : helpers_) {
      h.ws = std::make_unique<IkWorkspace>(robot);
      h.ws->max_helper_threads = 0;  // a helper never starts helpers of its own
      ++ready;
    }
  } catch (const std::bad_alloc&) {  // the helpers whose workspace was made
  }
  const int limit = g_helper_thread_limit.load(std::memory_order_relaxed);
  if (limit >= 0) ready = std::min(ready, limit);
  for (; started_ < ready; ++started_) {
    Helper& h = helpers_[static_cast<std::size_t>(started_)];
    try {
      h.thread = std::thread([this, &h] { loop(h); });
    } catch (const std::system_error&) {  // the system refuses more threads: these are the pool
      break;
    }
  }
}

HelperPool::~HelperPool() {
  if (started_ == 0) return;
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (int i = 0; i < started_; ++i) helpers_[static_cast<std::size_t>(i)].thread.join();
}

void HelperPool::offer(Job job, void* context, int count) noexcept {
  if (started_ == 0) return;  // nothing to offer to (and the empty pool is shared: no writes)
  job_ = job;
  context_ = context;
  offered_ = std::min(count, size());
  for (int i = 0; i < offered_; ++i)
    helpers_[static_cast<std::size_t>(i)].state.store(kOffered, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
}

void HelperPool::finish() noexcept {
  if (started_ == 0) return;  // as offer
  for (int i = 0; i < offered_; ++i) {
    Helper& h = helpers_[static_cast<std::size_t>(i)];
    int expected = kOffered;
    if (h.state.compare_exchange_strong(expected, kIdle, std::memory_order_acq_rel)) continue;
    for (int s = h.state.load(std::memory_order_acquire); s != kIdle; s = h.state.load(std::memory_order_acquire))
      h.state.wait(s, std::memory_order_acquire);
  }
  offered_ = 0;
}

void HelperPool::loop(Helper& h) {
  unsigned seen = 0;
  while (true) {
    unsigned g = generation_.load(std::memory_order_acquire);
    for (int spins = 0; g == seen && spins < 2000; ++spins) {  // tens of microseconds
      cpu_relax();
      g = generation_.load(std::memory_order_acquire);
    }
    while (g == seen) {
      generation_.wait(seen, std::memory_order_acquire);
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    if (stop_.load(std::memory_order_acquire)) return;
    int expected = kOffered;
    if (!h.state.compare_exchange_strong(expected, kRunning, std::memory_order_acq_rel)) continue;  // withdrawn
    job_(context_, *h.ws);
    h.state.store(kIdle, std::memory_order_release);
    h.state.notify_all();
  }
}

HelperPool& helper_pool(const Robot& robot, IkWorkspace& ws, int helpers) noexcept {
  auto& pool = ws.helpers.pool;
  if (!pool || pool->wanted() < helpers) {
    pool.reset();  // its threads first, then the new ones
    try {
      pool = std::make_unique<HelperPool>(robot, helpers);
    } catch (const std::bad_alloc&) {  // the pool itself: the caller works alone
    }
  }
  static HelperPool none;
  return pool ? *pool : none;
}

HelperSlot::HelperSlot() noexcept = default;
HelperSlot::HelperSlot(const HelperSlot&) noexcept {}  // a copy shares no threads
HelperSlot& HelperSlot::operator=(const HelperSlot&) {
  pool.reset();
  return *this;
}
HelperSlot::HelperSlot(HelperSlot&&) noexcept = default;
HelperSlot& HelperSlot::operator=(HelperSlot&&) noexcept = default;
HelperSlot::~HelperSlot() = default;

}  // namespace dhik::detail
