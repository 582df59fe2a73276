#pragma once
// Minimal fork-join over a persistent pool of std::threads. OpenMP was tried first: on a loaded
// 2-core machine its idle workers spin-wait after every parallel region and took more than half
// of the CPU time of a match. The pool's workers sleep on a condition variable between jobs;
// they persist so that their thread-local scratch buffers (scratch.hpp) survive from frame to
// frame and no thread is created per call.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <unistd.h>
#include <vector>

namespace posemotion::linemod {

class WorkerPool {
 public:
  // Never destroyed: at process exit the sleeping workers simply end with the process (joining
  // them from a static destructor could race with other exit-time work, and in a forked child
  // the parent's threads do not exist).
  static WorkerPool& instance() {
    static WorkerPool* pool = new WorkerPool;
    return *pool;
  }

  // Runs fn(slot) for slot 1 .. threads-1 on pool workers and fn(0) on the caller, returns when
  // all are done. False (nothing run) when the pool is busy with another caller's job (also a
  // nested call from a worker) or the process was forked: the caller then uses plain threads.
  bool try_run(int threads, const std::function<void(int)>& fn) {
    if (getpid() != pid_) return false;
    std::unique_lock<std::mutex> run(run_mutex_, std::try_to_lock);
    if (!run.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lk(m_);
      while (static_cast<int>(workers_.size()) < threads - 1) {
        const int slot = static_cast<int>(workers_.size()) + 1;
        workers_.emplace_back([this, slot] { loop(slot); });
      }
      job_ = &fn;
      job_threads_ = threads;
      pending_ = threads - 1;
      ++generation_;
    }
    start_.notify_all();
    fn(0);
    std::unique_lock<std::mutex> lk(m_);
    done_.wait(lk, [this] { return pending_ == 0; });
    job_ = nullptr;
    return true;
  }

 private:
  WorkerPool() : pid_(getpid()) {}

  void loop(int slot) {
    long seen = 0;
    std::unique_lock<std::mutex> lk(m_);
    for (;;) {
      start_.wait(lk, [&] { return generation_ != seen; });
      seen = generation_;
      if (slot >= job_threads_) continue;  // not needed for this job
      const std::function<void(int)>* fn = job_;
      lk.unlock();
      (*fn)(slot);
      lk.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  const pid_t pid_;
  std::mutex run_mutex_;  // one job at a time
  std::mutex m_;
  std::condition_variable start_, done_;
  std::vector<std::thread> workers_;
  const std::function<void(int)>* job_ = nullptr;
  int job_threads_ = 0, pending_ = 0;
  long generation_ = 0;
};

// Runs worker(slot) for slot 0 .. threads-1, on the pool when it is free, else on new threads.
template <class W>
void run_workers(int threads, W&& worker) {
  const std::function<void(int)> fn = [&](int slot) { worker(slot); };
  if (WorkerPool::instance().try_run(threads, fn)) return;
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(fn, t);
  fn(0);
  for (std::thread& th : pool) th.join();
}

// Calls fn(i) for every i in [0, n) on up to `threads` threads. Work is handed out in chunks of
// `grain` indices from a shared counter, so uneven items (templates) balance themselves.
template <class F>
void parallel_for(int n, int threads, int grain, F&& fn) {
  threads = std::max(1, std::min(threads, (n + grain - 1) / std::max(1, grain)));
  if (threads <= 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  run_workers(threads, [&](int) {
    for (;;) {
      const int start = next.fetch_add(grain);
      if (start >= n) return;
      const int stop = std::min(n, start + grain);
      for (int i = start; i < stop; ++i) fn(i);
    }
  });
}

// Same with a per-thread slot index (0 .. threads-1) passed as fn(slot, i).
template <class F>
void parallel_for_slots(int n, int threads, int grain, F&& fn) {
  threads = std::max(1, std::min(threads, (n + grain - 1) / std::max(1, grain)));
  if (threads <= 1) {
    for (int i = 0; i < n; ++i) fn(0, i);
    return;
  }
  std::atomic<int> next{0};
  run_workers(threads, [&](int slot) {
    for (;;) {
      const int start = next.fetch_add(grain);
      if (start >= n) return;
      const int stop = std::min(n, start + grain);
      for (int i = start; i < stop; ++i) fn(slot, i);
    }
  });
}

}  // namespace posemotion::linemod
