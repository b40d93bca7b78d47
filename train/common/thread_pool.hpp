// ThreadPool: a fixed set of workers for data-parallel loops. Each worker first runs its own
// contiguous block of items, then helps with any item still unclaimed; callers write results by
// item index, so outputs never depend on scheduling.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace evade {

class ThreadPool {
 public:
  // threads <= 1 runs everything on the calling thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return threads_; }
  // Calls fn(item, worker) for item in [0, n), worker in [0, size()); returns when all are done.
  // The first exception thrown by fn is rethrown here after the loop drains.
  void parallel_for(int n, const std::function<void(int item, int worker)>& fn);

 private:
  void worker_loop(int worker);
  void run_items(int worker);
  void run_one(int item, int worker);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_size_ = 0;
  std::vector<std::atomic<int>> claimed_;  // per item: 0 free, 1 taken
  std::atomic<int> finished_{0};           // helpers done with the current generation
  std::atomic<unsigned> generation_{0};    // bumped once per job
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace evade
