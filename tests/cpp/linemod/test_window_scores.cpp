// window_scores (the fine-level candidate verification) against a plain scalar sum, for window
// shapes on the register path (<= 8 x 8) and the generic path, with and without the early stop.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "linemod/window_scores.hpp"

namespace lm = posemotion::linemod;

namespace {

TEST(WindowScores, MatchesScalarSumForEveryShape) {
  std::mt19937 rng(7);
  const long Gw = 37, Gh = 29;
  const int n_mem = 6;
  // memories back to back plus the 16 bytes of padding LinearMemory guarantees
  std::vector<uint8_t> data(static_cast<size_t>(n_mem) * Gw * Gh + 16, 0);
  for (size_t i = 0; i + 16 < data.size(); ++i) data[i] = static_cast<uint8_t>(rng() % 9);
  for (int nx : {1, 3, 7, 8, 9, 13}) {
    for (int ny : {1, 2, 7, 8, 9, 12}) {
      for (int n_features : {1, 8, 9, 40}) {
        std::vector<lm::FeatureRef> feats;
        std::vector<std::pair<int, int>> offsets;  // (memory, cell offset of the feature)
        for (int k = 0; k < n_features; ++k) {
          const int mem = static_cast<int>(rng() % n_mem);
          const int fx = static_cast<int>(rng() % 5), fy = static_cast<int>(rng() % 4);
          offsets.push_back({mem, static_cast<int>(fy * Gw + fx)});
          feats.push_back({data.data() + static_cast<size_t>(mem) * Gw * Gh + fy * Gw + fx, 8});
        }
        std::vector<int> remaining(feats.size());
        for (size_t i = 0; i < feats.size(); ++i) remaining[i] = 8 * static_cast<int>(feats.size() - 1 - i);
        // the window's last cell plus the largest feature offset stays inside a memory
        const int cx0 = static_cast<int>(Gw) - 5 - nx, cy0 = static_cast<int>(Gh) - 4 - ny;
        std::vector<uint16_t> expect(static_cast<size_t>(nx) * ny, 0);
        int best = 0;
        for (int r = 0; r < ny; ++r)
          for (int c = 0; c < nx; ++c) {
            int sum = 0;
            for (const auto& [mem, off] : offsets)
              sum += data[static_cast<size_t>(mem) * Gw * Gh + off + (cy0 + r) * Gw + cx0 + c];
            expect[static_cast<size_t>(r) * nx + c] = static_cast<uint16_t>(sum);
            best = std::max(best, sum);
          }
        std::vector<uint16_t> got;
        ASSERT_TRUE(lm::window_scores(feats.data(), remaining.data(), feats.size(), Gw, cx0, cy0, nx, ny, -1, got));
        EXPECT_EQ(got, expect) << nx << "x" << ny << " features " << n_features;
        // Early stop: a reachable threshold gives the same scores, an unreachable one stops
        // (once at least 8 features were added and more remain).
        ASSERT_TRUE(lm::window_scores(feats.data(), remaining.data(), feats.size(), Gw, cx0, cy0, nx, ny, best, got));
        EXPECT_EQ(got, expect);
        if (n_features > 8)
          EXPECT_FALSE(lm::window_scores(feats.data(), remaining.data(), feats.size(), Gw, cx0, cy0, nx, ny, 8 * n_features + 1, got));
      }
    }
  }
}

}  // namespace
