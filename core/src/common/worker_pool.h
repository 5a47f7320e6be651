#pragma once
/// \file Worker threads kept for many short parallel loops (the dart thrower's flushes and
/// windows, thousands per pass), so that a loop neither starts threads nor waits for one that
/// the kernel has not run yet. Private to core/src.
///
/// run(count, chunk_size, task, max_workers) calls task(worker, chunk, begin, end) once per
/// chunk, as for_each_chunk_on_workers (common/parallel.h) does: `worker` 0 is the caller, 1..
/// the pool's threads (below `max_workers`), an index into per-thread scratch; chunks run in any order and at once, so a
/// task must touch only its chunk's outputs and its worker's scratch. The caller takes chunks
/// itself and returns once every chunk is done: a pool thread that wakes up late takes none.

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace bluedart::core::detail {

class WorkerPool {
 public:
  /// `threads` workers in all, the caller's included (>= 1; 1 starts no thread).
  explicit WorkerPool(unsigned threads) {
    for (unsigned w = 1; w < std::max(1u, threads); ++w) {
      threads_.emplace_back([this, w] { work(w); });
    }
  }
  ~WorkerPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
  }  // the jthreads join here
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  unsigned size() const { return static_cast<unsigned>(threads_.size()) + 1; }

  template <class Task>
  void run(std::size_t count, std::size_t chunk_size, Task&& task,
           std::size_t max_workers = static_cast<std::size_t>(-1)) {
    const std::size_t chunks = (count + chunk_size - 1) / chunk_size;
    auto invoke = [&](std::size_t worker, std::size_t chunk) {
      const std::size_t begin = chunk * chunk_size;
      task(worker, chunk, begin, std::min(count, begin + chunk_size));
    };
    if (threads_.empty() || chunks <= 1 || max_workers <= 1) {
      for (std::size_t chunk = 0; chunk < chunks; ++chunk) invoke(0, chunk);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      job_ = &invoke;
      call_ = [](void* job, std::size_t worker, std::size_t chunk) {
        (*static_cast<decltype(invoke)*>(job))(worker, chunk);
      };
      chunks_ = chunks;
      max_workers_ = max_workers;
      next_.store(0, std::memory_order_relaxed);
      ++generation_;
      open_ = true;
    }
    wake_.notify_all();
    for (std::size_t chunk = next_++; chunk < chunks; chunk = next_++) invoke(0, chunk);
    // Every chunk is taken: close the job and wait for the threads still running one.
    std::unique_lock lock(mutex_);
    open_ = false;
    idle_.wait(lock, [&] { return inside_ == 0; });
  }

 private:
  void work(std::size_t worker) {
    std::unique_lock lock(mutex_);
    std::size_t seen = 0;
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || (open_ && generation_ != seen); });
      if (stop_) return;
      seen = generation_;
      if (worker >= max_workers_) continue;
      ++inside_;
      void* job = job_;
      void (*call)(void*, std::size_t, std::size_t) = call_;
      const std::size_t chunks = chunks_;
      lock.unlock();
      for (std::size_t chunk = next_++; chunk < chunks; chunk = next_++) call(job, worker, chunk);
      lock.lock();
      if (--inside_ == 0) idle_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;  // a job opened, or stop
  std::condition_variable idle_;  // no thread inside a job
  void* job_ = nullptr;           // the open job and its caller, valid while open_ or inside_
  void (*call_)(void*, std::size_t, std::size_t) = nullptr;
  std::size_t chunks_ = 0;
  std::size_t max_workers_ = 0;
  std::atomic<std::size_t> next_{0};  // the next chunk to take
  std::size_t generation_ = 0;
  std::size_t inside_ = 0;  // threads running chunks of the current job
  bool open_ = false;
  bool stop_ = false;
  std::vector<std::jthread> threads_;  // last: started after the members above, joined first
};

}  // namespace bluedart::core::detail
