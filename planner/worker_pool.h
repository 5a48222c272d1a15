// A fork-join pool of worker threads, each owning one physics world (a clone of the prototype).
// parallelFor(n, f) calls f(item, worker) once for every item in [0, n) and returns when all are
// done; the calling thread works too (as worker 0). Results must be written per item, so the
// outcome never depends on which worker ran which item or on the number of workers.
// Not re-entrant: one parallelFor at a time, from the owning thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "core/physics_world.h"

namespace kpmp {

class WorkerPool {
 public:
  /// `threads` >= 1 workers; worker i gets world(i), a clone of `prototype` (worker 0 gets the
  /// prototype itself).
  WorkerPool(std::unique_ptr<IPhysicsWorld> prototype, int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(worlds_.size()); }
  IPhysicsWorld& world(int worker) { return *worlds_[static_cast<std::size_t>(worker)]; }

  /// Runs f(item, worker) for every item; rethrows the first exception a worker threw.
  void parallelFor(std::size_t n, const std::function<void(std::size_t, int)>& f);

  /// An ordered search: runs f(item, worker) on items claimed in index order until `decides`
  /// says an item settles the outcome. Each time the run of finished items [0, p) grows,
  /// decides(i) is called for every item i that joined it, in index order, one call at a time
  /// (under the pool's lock: it must not use the pool). Once it returns true no further item is
  /// claimed; items already running finish before this returns. Returns that deciding item, or
  /// n if none decided. An exception (from f or decides) of an item before the deciding one is
  /// rethrown, one from an item past it dropped, as on one thread, where that item never runs. The caller may use the results of [0, returned] only: that set is the
  /// same for every number of workers, while which items past it also ran is not (a worker
  /// that finishes early goes on to the next item instead of waiting for a batch to end).
  std::size_t parallelPrefix(std::size_t n, const std::function<void(std::size_t, int)>& f,
                             const std::function<bool(std::size_t)>& decides);
  /// Inside parallelPrefix's f: an earlier item has decided, so this item's result will not be
  /// used and it may stop (false in parallelFor, and before any item decided).
  bool superseded(std::size_t item) const { return decidedItem_.load(std::memory_order_relaxed) < item; }

 private:
  /// Both calls on the workers: decides null for parallelFor. Returns parallelPrefix's result.
  std::size_t run(std::size_t n, const std::function<void(std::size_t, int)>& f,
                  const std::function<bool(std::size_t)>* decides);
  void workerLoop(int worker);
  void runItems(int worker);

  std::vector<std::unique_ptr<IPhysicsWorld>> worlds_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t, int)>* job_ = nullptr;
  std::size_t items_ = 0;
  std::atomic<std::size_t> next_{0};
  // parallelPrefix's state (decides_ null in parallelFor), guarded by mutex_ but claimStop_.
  const std::function<bool(std::size_t)>* decides_ = nullptr;
  std::vector<char> finished_;
  std::size_t prefix_ = 0;
  std::size_t decidedAt_ = 0;
  std::atomic<bool> claimStop_{false};
  std::atomic<std::size_t> decidedItem_{static_cast<std::size_t>(-1)};  ///< decidedAt_, for superseded()
  std::size_t errorItem_ = 0;  ///< the item error_ came from (the earliest that threw)
  int active_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace kpmp
