#include "dynamics/worker_pool.h"

#include <algorithm>

namespace flocsim {

namespace {
// Polls of the next call before a worker sleeps: ~20 us on a 2.6 GHz core, about the gap
// between consecutive loops of a step, far below a step.
constexpr int kSpinPolls = 4000;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
}  // namespace

WorkerPool::WorkerPool(int threads) : threads_(std::max(1, threads)) {
  for (int t = 1; t < threads_; ++t) workers_.emplace_back([this, t] { work(t); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void WorkerPool::run_items(int thread) {
  for (;;) {
    const int first = next_.fetch_add(chunk_, std::memory_order_relaxed);
    if (first >= items_) return;
    const int last = std::min(items_, first + chunk_);
    for (int i = first; i < last; ++i) (*body_)(i, thread);
  }
}

void WorkerPool::for_each(int n, int chunk, const std::function<void(int, int)>& body) {
  if (n <= 0) return;
  if (threads_ == 1 || n == 1) {
    for (int i = 0; i < n; ++i) body(i, 0);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    body_ = &body;
    items_ = n;
    chunk_ = std::max(1, chunk);
    next_.store(0, std::memory_order_relaxed);
    open_ = true;
    ++generation_;
    published_.store(generation_, std::memory_order_release);
  }
  wake_.notify_all();
  run_items(0);
  std::unique_lock lock(mutex_);
  open_ = false;  // a worker that wakes from now on skips this call
  done_.wait(lock, [this] { return active_ == 0; });
}

void WorkerPool::work(int thread) {
  std::uint64_t seen = 0;
  for (;;) {
    for (int k = 0; k < kSpinPolls && published_.load(std::memory_order_acquire) == seen; ++k)
      cpu_relax();
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (!open_) continue;
      ++active_;
    }
    run_items(thread);
    std::lock_guard lock(mutex_);
    if (--active_ == 0 && !open_) done_.notify_one();
  }
}

}  // namespace flocsim
