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
    if (claimStop_.load()) return;
    const std::size_t item = next_.fetch_add(1);
    if (item >= items_) return;
    try {
      (*job_)(item, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      // The earliest item's: in an ordered search, one past the deciding item is dropped (on
      // one thread it would never have run), and one before it ends the search there.
      if (!error_ || item < errorItem_) {
        error_ = std::current_exception();
        errorItem_ = item;
      }
      claimStop_.store(true);  // every earlier item was claimed already
    }
    if (!decides_) continue;
    std::lock_guard<std::mutex> lock(mutex_);
    finished_[item] = 1;
    while (decidedAt_ == items_ && prefix_ < items_ && finished_[prefix_] && !(error_ && prefix_ >= errorItem_)) {
      bool decided = false;
      try {
        decided = (*decides_)(prefix_);
      } catch (...) {
        error_ = std::current_exception();  // prefix_ < errorItem_: it is the earliest
        errorItem_ = prefix_;
        claimStop_.store(true);
        break;
      }
      if (decided) {
        decidedAt_ = prefix_;
        decidedItem_.store(prefix_);
        claimStop_.store(true);
      }
      ++prefix_;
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
  decidedItem_.store(static_cast<std::size_t>(-1));
  if (n == 0) return;
  if (threads_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) f(i, 0);
    return;
  }
  run(n, f, nullptr);
}

std::size_t WorkerPool::parallelPrefix(std::size_t n, const std::function<void(std::size_t, int)>& f,
                                       const std::function<bool(std::size_t)>& decides) {
  decidedItem_.store(static_cast<std::size_t>(-1));  // one at a time: none is ever superseded
  if (threads_.empty() || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) {
      f(i, 0);
      if (decides(i)) return i;
    }
    return n;
  }
  return run(n, f, &decides);
}

std::size_t WorkerPool::run(std::size_t n, const std::function<void(std::size_t, int)>& f,
                            const std::function<bool(std::size_t)>* decides) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &f;
    decides_ = decides;
    items_ = n;
    next_.store(0);
    claimStop_.store(false);
    if (decides) finished_.assign(n, 0);
    prefix_ = 0;
    decidedAt_ = n;
    active_ = static_cast<int>(threads_.size());
    error_ = nullptr;
    errorItem_ = n;
    ++generation_;
  }
  wake_.notify_all();
  runItems(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return active_ == 0; });
  job_ = nullptr;
  const bool searched = decides_ != nullptr;
  decides_ = nullptr;
  if (error_ && !(searched && decidedAt_ < errorItem_)) std::rethrow_exception(error_);
  return decidedAt_;
}

}  // namespace kpmp
