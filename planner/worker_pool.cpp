#include "planner/worker_pool.h"

namespace kpmp {

WorkerPool::WorkerPool(std::unique_ptr<IPhysicsWorld> prototype, int threads) {
  if (threads < 1) threads = 1;
  worlds_.reserve(static_cast<std::size_t>(threads));
  for (int i = 1; i < threads; ++i) worlds_.push_back(prototype->clone());
  worlds_.insert(worlds_.begin(), std::move(prototype));
  for (int i = 1; i < threads; ++i) threads_.emplace_back([this, i] { workerLoop(i); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::runItems(int worker) {
  for (;;) {
    const std::size_t item = next_.fetch_add(1);
    if (item >= items_) return;
    try {
      (*job_)(item, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void WorkerPool::workerLoop(int worker) {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    runItems(worker);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--active_ == 0) done_.notify_all();
    }
  }
}

void WorkerPool::parallelFor(std::size_t n, const std::function<void(std::size_t, int)>& f) {
  if (n == 0) return;
  if (threads_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) f(i, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &f;
    items_ = n;
    next_.store(0);
    active_ = static_cast<int>(threads_.size());
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  runItems(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return active_ == 0; });
  job_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace kpmp
