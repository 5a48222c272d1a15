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

 private:
  void workerLoop(int worker);
  void runItems(int worker);

  std::vector<std::unique_ptr<IPhysicsWorld>> worlds_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t, int)>* job_ = nullptr;
  std::size_t items_ = 0;
  std::atomic<std::size_t> next_{0};
  int active_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace kpmp
