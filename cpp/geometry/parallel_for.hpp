#pragma once
// Index-parallel loop on plain std::threads, for batches of independent, coarse work items
// (renders, template sets). Threads pull indices from a shared counter, so uneven items
// balance themselves; the results go to slots the caller indexes, so they do not depend on
// the split. An exception on any thread (e.g. std::bad_alloc) stops the others from taking
// new items and is rethrown on the calling thread.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace posemotion::geometry {

// Thread count for n items: `requested` (<= 0: all hardware threads), at most n, at least 1.
inline int resolve_thread_count(int requested, size_t n) {
  const int wanted = requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::min<size_t>(static_cast<size_t>(wanted), std::max<size_t>(1, n)));
}

// body(i) for every i in [0, n) on `threads` threads (1: on the calling thread).
template <class Body>
void parallel_for_index(size_t n, int threads, Body&& body) {
  threads = std::max(1, threads);
  std::atomic<size_t> next{0};
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto work = [&](int t) {
    try {
      for (size_t i = next++; i < n; i = next++) body(i);
    } catch (...) {
      errors[static_cast<size_t>(t)] = std::current_exception();
      next = n;
    }
  };
  if (threads == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace posemotion::geometry
