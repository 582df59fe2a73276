// The worker pool behind parallel_for: every index exactly once, the slot index in range,
// nested and concurrent calls (which fall back to plain threads) complete with the same result.
#include <gtest/gtest.h>

#include <atomic>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "linemod/parallel.hpp"

namespace lm = posemotion::linemod;

namespace {

void expect_each_index_once(int n, int threads, int grain) {
  std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
  std::atomic<int> bad_slot{0};
  lm::parallel_for_slots(n, threads, grain, [&](int slot, int i) {
    if (slot < 0 || slot >= std::max(1, threads)) ++bad_slot;
    ++hits[static_cast<size_t>(i)];
  });
  for (int i = 0; i < n; ++i)
    ASSERT_EQ(hits[static_cast<size_t>(i)].load(), 1) << "index " << i << " threads " << threads;
  EXPECT_EQ(bad_slot.load(), 0);
}

TEST(Parallel, EveryIndexOnceForManyShapes) {
  for (int threads : {1, 2, 3, 4})
    for (int n : {0, 1, 7, 64, 1000})
      for (int grain : {1, 8, 100}) expect_each_index_once(n, threads, grain);
}

TEST(Parallel, NestedAndConcurrentCallsComplete) {
  std::atomic<long> sum{0};
  // nested: the inner call finds the pool busy and uses plain threads
  lm::parallel_for(4, 2, 1, [&](int i) { lm::parallel_for(100, 2, 10, [&](int j) { sum += i * 100 + j; }); });
  long want = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 100; ++j) want += i * 100 + j;
  EXPECT_EQ(sum.load(), want);
  // concurrent callers from several threads
  std::atomic<long> total{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&] {
      for (int rep = 0; rep < 50; ++rep) lm::parallel_for(200, 2, 16, [&](int) { ++total; });
    });
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total.load(), 4L * 50 * 200);
}

// After fork() the parent's pool workers do not exist in the child: parallel_for must fall back
// to plain threads there instead of waiting for them forever.
TEST(Parallel, WorksInAForkedChild) {
  lm::parallel_for(64, 2, 8, [](int) {});  // the pool has its workers now
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::atomic<int> count{0};
    lm::parallel_for(1000, 2, 10, [&](int) { ++count; });
    _exit(count.load() == 1000 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
