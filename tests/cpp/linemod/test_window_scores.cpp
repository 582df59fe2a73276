// window_scores (the fine-level candidate verification over packed linear memories) against the
// plain sum of LinearMemory::at, for window shapes on the AVX2 path (<= 8 x 8) and the plain
// path, windows starting on even and odd cell rows, features with even and odd row offsets,
// windows touching the last cell row of the last memory, with and without the early stop.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "linemod/response.hpp"
#include "linemod/window_scores.hpp"

namespace lm = posemotion::linemod;

namespace {

struct TestFeature {
  int label, dx, dy;  // memory (label, k = 0) offset by (dx, dy) cells
};

TEST(WindowScores, MatchesThePlainSumForEveryShape) {
  std::mt19937 rng(7);
  const int T = 1;  // one memory per label: offsets are whole cells
  for (const int Gh : {29, 30}) {
    const int Gw = 37;
    cv::Mat spread(Gh, Gw, CV_16U);
    for (int r = 0; r < Gh; ++r)
      for (int c = 0; c < Gw; ++c) spread.at<uint16_t>(r, c) = static_cast<uint16_t>(1u << (rng() % 9));
    const lm::SimilarityTable& table = lm::similarity_table(lm::Modality::DepthNormal, false);
    const lm::LinearMemory mem = lm::linearize(spread, table, T, 1, true);
    for (int nx : {1, 3, 7, 8, 9, 13}) {
      for (int ny : {1, 2, 3, 5, 7, 8, 9, 12}) {
        for (int n_features : {1, 8, 9, 40}) {
          for (int cy_parity = 0; cy_parity < 2; ++cy_parity) {
            std::vector<TestFeature> feats;
            for (int k = 0; k < n_features; ++k)
              feats.push_back({k == 0 ? table.num_labels - 1 : static_cast<int>(rng() % table.num_labels),
                               k == 0 ? 4 : static_cast<int>(rng() % 5), k == 0 ? 4 : static_cast<int>(rng() % 5)});
            // even row offsets first, as window_scores requires
            std::stable_partition(feats.begin(), feats.end(), [](const TestFeature& f) { return f.dy % 2 == 0; });
            size_t n_even = 0;
            std::vector<lm::FeatureRef> refs;
            for (const TestFeature& f : feats) {
              n_even += f.dy % 2 == 0;
              refs.push_back({mem.memory(f.label, 0) + (f.dy / 2) * Gw + f.dx, 8});
            }
            const int max_total = 8 * n_features;
            // the window's last cell plus the largest offset (4, 4) is the last cell of the memory
            const int cx0 = Gw - 5 - nx;
            int cy0 = Gh - 5 - ny;
            if ((cy0 & 1) != cy_parity) --cy0;
            std::vector<uint16_t> expect(static_cast<size_t>(nx) * ny, 0);
            int best = 0;
            for (int r = 0; r < ny; ++r)
              for (int c = 0; c < nx; ++c) {
                int sum = 0;
                for (const TestFeature& f : feats) sum += mem.at(f.label, cx0 + c + f.dx, cy0 + r + f.dy);
                expect[static_cast<size_t>(r) * nx + c] = static_cast<uint16_t>(sum);
                best = std::max(best, sum);
              }
            const auto label = [&] {
              return std::to_string(nx) + "x" + std::to_string(ny) + " at row " + std::to_string(cy0) + ", " +
                     std::to_string(n_features) + " features, Gh " + std::to_string(Gh);
            };
            std::vector<uint16_t> got;
            ASSERT_TRUE(lm::window_scores(refs.data(), refs.size(), n_even, max_total, Gw, cx0, cy0, nx, ny, -1, got));
            EXPECT_EQ(got, expect) << label();
            // Early stop: a reachable threshold gives the same scores, an unreachable one stops
            // (once at least 8 features were added and more remain).
            ASSERT_TRUE(
                lm::window_scores(refs.data(), refs.size(), n_even, max_total, Gw, cx0, cy0, nx, ny, best, got));
            EXPECT_EQ(got, expect) << label();
            if (n_features > 8)
              EXPECT_FALSE(lm::window_scores(refs.data(), refs.size(), n_even, max_total, Gw, cx0, cy0, nx, ny,
                                             8 * n_features + 1, got))
                  << label();
          }
        }
      }
    }
  }
}

}  // namespace
