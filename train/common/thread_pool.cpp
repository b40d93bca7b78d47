#include "common/thread_pool.hpp"

#include <chrono>

namespace evade {

namespace {
// Workers and the caller spin this long before sleeping: a vector step of the environments is
// ~0.2 ms, and a futex wake-up in a VM costs tens of microseconds each way.
constexpr auto kSpinTime = std::chrono::microseconds(200);

template <class Pred>
bool spin_until(Pred pred) {
  const auto deadline = std::chrono::steady_clock::now() + kSpinTime;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::yield();
  }
  return pred();
}
}  // namespace

ThreadPool::ThreadPool(int threads) : threads_(threads < 1 ? 1 : threads) {
  // The calling thread is worker 0; threads_ - 1 helpers wait for jobs.
  for (int w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::run_items(int worker) {
  // Static blocks first (balanced when items cost the same, no contention), then whatever is
  // left is claimed dynamically so a late or slow worker is covered by the others.
  const int begin = static_cast<int>(static_cast<long>(job_size_) * worker / threads_);
  const int end = static_cast<int>(static_cast<long>(job_size_) * (worker + 1) / threads_);
  for (int item = begin; item < end; ++item) {
    if (claimed_[item].exchange(1) != 0) continue;
    run_one(item, worker);
  }
  for (int item = 0; item < job_size_; ++item) {
    if (claimed_[item].load() != 0 || claimed_[item].exchange(1) != 0) continue;
    run_one(item, worker);
  }
}

void ThreadPool::run_one(int item, int worker) {
  {
    try {
      (*job_)(item, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void ThreadPool::worker_loop(int worker) {
  unsigned seen = 0;
  while (true) {
    if (!spin_until([&] { return generation_.load() != seen; })) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load() != seen; });
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);  // pairs with the job's publication
      if (stop_) return;
      seen = generation_.load();
    }
    run_items(worker);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_.fetch_add(1);
    }
    done_.notify_all();
  }
}

void ThreadPool::parallel_for(int n, const std::function<void(int, int)>& fn) {
  if (n <= 0) return;
  if (threads_ == 1) {
    for (int i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &fn;
    job_size_ = n;
    if (static_cast<int>(claimed_.size()) < n) claimed_ = std::vector<std::atomic<int>>(n);
    for (int i = 0; i < n; ++i) claimed_[i].store(0);
    error_ = nullptr;
    finished_.store(0);
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  run_items(0);
  // Every helper must have finished this generation before fn may go out of scope.
  if (!spin_until([&] { return finished_.load() == threads_ - 1; })) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_.load() == threads_ - 1; });
  }
  std::lock_guard<std::mutex> lock(mutex_);
  job_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace evade
