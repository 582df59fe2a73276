#pragma once
// Minimal fork-join over std::thread. OpenMP was tried first: on a loaded 2-core machine its
// idle workers spin-wait after every parallel region and took more than half of the CPU time
// of a match; short-lived threads cost ~30 us per call, which is negligible here.
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace posemotion::linemod {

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
  auto worker = [&] {
    for (;;) {
      const int start = next.fetch_add(grain);
      if (start >= n) return;
      const int stop = std::min(n, start + grain);
      for (int i = start; i < stop; ++i) fn(i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
}

// Same with a per-thread slot index (0 .. threads-1) passed as fn(slot, i).
template <class F>
void parallel_for_slots(int n, int threads, int grain, F&& fn) {
  threads = std::max(1, std::min(threads, (n + grain - 1) / std::max(1, grain)));
  std::atomic<int> next{0};
  auto worker = [&](int slot) {
    for (;;) {
      const int start = next.fetch_add(grain);
      if (start >= n) return;
      const int stop = std::min(n, start + grain);
      for (int i = start; i < stop; ++i) fn(slot, i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (std::thread& th : pool) th.join();
}

}  // namespace posemotion::linemod
