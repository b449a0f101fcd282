// Threads of the time step: a fixed team that runs loops over independent items (segments,
// candidate pairs, clusters), each item writing only its own slots, so that results do not
// depend on the number of threads or on which thread ran an item.
//
// Waiting is passive: a worker with nothing to do spins for a few microseconds (a step's
// parallel loops follow each other closely), then sleeps on a condition variable. A run that
// shares its cores with other runs, as in a sweep, then does not burn a core while it waits for
// one that the scheduler gave to another process (OpenMP's default spin-waiting made two threads
// 2.5–3 times slower than one in that case).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace flocsim {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);  // threads - 1 workers; the caller is thread 0
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return threads_; }

  // body(i, thread) for every i in [0, n), thread in [0, threads()). Items are handed out in
  // runs of `chunk` consecutive indices, in increasing order (list expensive items first), so a
  // thread that finishes early takes the next run. Returns when every item is done; a worker
  // still asleep when the caller has run out of items is not waited for. Not reentrant.
  void for_each(int n, int chunk, const std::function<void(int, int)>& body);

 private:
  void work(int thread);
  void run_items(int thread);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  // Guarded by mutex_: one generation per for_each call; whether workers may still join it;
  // workers in it.
  std::uint64_t generation_ = 0;
  bool open_ = false;
  int active_ = 0;
  bool stop_ = false;
  // The current call (written under mutex_ before generation_ advances).
  const std::function<void(int, int)>* body_ = nullptr;
  int items_ = 0, chunk_ = 1;
  std::atomic<int> next_{0};
  std::atomic<std::uint64_t> published_{0};  // generation_, readable without the lock
};

}  // namespace flocsim
