// The vectorised matching-time quantization must label every pixel exactly as the per-pixel
// training path does (the training path also returns strength and angle), on the real frames,
// at both pyramid levels.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

#include "linemod/quantize.hpp"
#include "linemod/response.hpp"
#include "lm_test_util.hpp"

namespace lm = posemotion::linemod;

namespace {

int differing_pixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

TEST(FastPaths, NormalLabelsEqualThePerPixelPath) {
  const Eigen::Matrix3d K = lmtest::linemod_K();
  lm::Settings s;
  for (const std::string depth_file :
       {std::string(lmtest::kLinemodDir) + "0000_dep.png", std::string(lmtest::kLinemodDir) + "train_dep.png",
        std::string(lmtest::kBearing) + "depth0.png"}) {
    cv::Mat depth = lmtest::read_gray(depth_file);
    ASSERT_EQ(depth.type(), CV_16U);
    double scale = 1.0;
    for (int level = 0; level < 2; ++level) {
      if (level > 0) {
        cv::Mat half;
        cv::resize(depth, half, cv::Size(depth.cols / 2, depth.rows / 2), 0, 0, cv::INTER_NEAREST);
        depth = half;
        scale *= 0.5;
      }
      const lm::Quantized fast =
          lm::quantize_normals(depth, K(0, 0) * scale, K(1, 1) * scale, K(0, 2) * scale, K(1, 2) * scale, s, false);
      const lm::Quantized ref =
          lm::quantize_normals(depth, K(0, 0) * scale, K(1, 1) * scale, K(0, 2) * scale, K(1, 2) * scale, s, true);
      EXPECT_GT(cv::countNonZero(ref.bits), depth.total() / 200) << depth_file;  // the frames have surfaces
      EXPECT_EQ(differing_pixels(fast.bits, ref.bits), 0) << depth_file << " level " << level;
    }
  }
}

// Spreading (SIMD ORs) and linearised responses (byte shuffles, padded tails) against their
// definitions, on sizes that are not multiples of T or of the SIMD widths (16 and 32 cells).
TEST(FastPaths, SpreadAndLinearMemoriesEqualTheirDefinitions) {
  std::mt19937 rng(11);
  for (const auto& [W, H, T] :
       {std::tuple{37, 23, 5}, std::tuple{64, 40, 8}, std::tuple{93, 51, 4}, std::tuple{8, 8, 8},
        std::tuple{333, 21, 5}, std::tuple{520, 17, 8}, std::tuple{45, 30, 5},
        std::tuple{70, 64, 8}}) {  // odd and even numbers of cell rows  // AVX2 blocks of 32 cells + tails
    cv::Mat bits(H, W, CV_16U);
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) bits.at<uint16_t>(r, c) = rng() % 3 ? 0 : static_cast<uint16_t>(1u << (rng() % 11));
    const cv::Mat spread = lm::spread_labels(bits, T);
    const int Gw = (W + T - 1) / T, Gh = (H + T - 1) / T;
    ASSERT_EQ(spread.cols, Gw * T);
    ASSERT_EQ(spread.rows, Gh * T);
    for (int r = 0; r < spread.rows; ++r)
      for (int c = 0; c < spread.cols; ++c) {
        uint16_t expect = 0;
        for (int dy = 0; dy < T; ++dy)
          for (int dx = 0; dx < T; ++dx)
            if (r + dy < H && c + dx < W) expect = static_cast<uint16_t>(expect | bits.at<uint16_t>(r + dy, c + dx));
        ASSERT_EQ(spread.at<uint16_t>(r, c), expect) << W << "x" << H << " T " << T << " at " << c << "," << r;
      }
    for (lm::Modality m : {lm::Modality::ColorGradient, lm::Modality::DepthNormal, lm::Modality::ColorNames}) {
      const lm::SimilarityTable& table = lm::similarity_table(m, false);
      for (const auto& [threads, packed] :
           {std::pair{1, false}, std::pair{2, false}, std::pair{1, true}, std::pair{2, true}}) {
        const lm::LinearMemory mem = lm::linearize(spread, table, T, threads, packed);
        ASSERT_EQ(mem.packed, packed);
        ASSERT_EQ(mem.data.size(), mem.stored_cells() * T * T * table.num_labels + lm::LinearMemory::kPadding);
        if (packed && Gh % 2 == 1)  // the last pair's high nibbles hold no row
          for (int label = 0; label < table.num_labels; ++label)
            for (int k = 0; k < T * T; ++k)
              for (int cx = 0; cx < Gw; ++cx)
                ASSERT_EQ(mem.memory(label, k)[static_cast<size_t>(Gh / 2) * Gw + cx] >> 4, 0);
        for (int label = 0; label < table.num_labels; ++label)
          for (int y = 0; y < spread.rows; ++y)
            for (int x = 0; x < spread.cols; ++x) {
              const unsigned v = spread.at<uint16_t>(y, x);
              int expect = 0;
              for (int b = 0; b < table.num_labels; ++b)
                if ((v >> b) & 1) expect = std::max<int>(expect, table.score[label][b]);
              ASSERT_EQ(mem.at(label, x, y), expect)
                  << "label " << label << " at " << x << "," << y << " packed " << packed << " threads " << threads;
            }
      }
    }
  }
}

}  // namespace

// accumulate_features (byte sums in groups, widened to 16 bits) against the plain sum, for
// lengths around the SIMD block sizes and feature counts around the group size (255 / 8 = 31),
// with every byte at its maximum (the worst case for wrapping) and at random.
TEST(FastPaths, AccumulateFeaturesEqualsPlainSum) {
  std::mt19937 rng(3);
  for (size_t n :
       {size_t{1}, size_t{15}, size_t{16}, size_t{31}, size_t{63}, size_t{64}, size_t{65}, size_t{200}, size_t{1201}}) {
    for (size_t count : {size_t{1}, size_t{30}, size_t{31}, size_t{32}, size_t{63}, size_t{130}}) {
      for (int fill_max = 0; fill_max < 2; ++fill_max) {
        std::vector<std::vector<uint8_t>> rows(count, std::vector<uint8_t>(n));
        std::vector<const uint8_t*> ptrs;
        for (auto& r : rows) {
          for (uint8_t& b : r) b = fill_max ? 8 : static_cast<uint8_t>(rng() % 9);
          ptrs.push_back(r.data());
        }
        std::vector<uint16_t> got(n + 1, 0xBEEF);
        lm::accumulate_features(got.data(), ptrs.data(), count, n, 8);
        for (size_t i = 0; i < n; ++i) {
          unsigned want = 0;
          for (const auto& r : rows) want += r[i];
          ASSERT_EQ(got[i], want) << "n " << n << " count " << count << " cell " << i;
        }
        EXPECT_EQ(got[n], 0xBEEF) << "wrote past n";
      }
    }
  }
}

// accumulate_nibbles (packed rows, the nibble chosen per row) against the plain sum, around the
// SIMD block sizes and the group size (255 / 15 = 17 features), at the nibbles' maximum 15.
TEST(FastPaths, AccumulateNibblesEqualsPlainSum) {
  std::mt19937 rng(5);
  for (size_t n : {size_t{1}, size_t{15}, size_t{16}, size_t{31}, size_t{32}, size_t{33}, size_t{127}, size_t{200}}) {
    for (size_t count : {size_t{1}, size_t{16}, size_t{17}, size_t{18}, size_t{63}, size_t{130}}) {
      for (int fill_max = 0; fill_max < 2; ++fill_max) {
        std::vector<std::vector<uint8_t>> rows(count, std::vector<uint8_t>(n));
        std::vector<const uint8_t*> ptrs;
        std::vector<uint8_t> high;
        for (auto& r : rows) {
          for (uint8_t& b : r) b = fill_max ? 0xFF : static_cast<uint8_t>(rng() % 256);
          ptrs.push_back(r.data());
          high.push_back(static_cast<uint8_t>(rng() % 2));
        }
        std::vector<uint16_t> got(n + 1, 0xBEEF);
        lm::accumulate_nibbles(got.data(), ptrs.data(), high.data(), count, n, 15);
        for (size_t i = 0; i < n; ++i) {
          unsigned want = 0;
          for (size_t f = 0; f < count; ++f) want += high[f] ? rows[f][i] >> 4 : rows[f][i] & 15;
          ASSERT_EQ(got[i], want) << "n " << n << " count " << count << " cell " << i;
        }
        EXPECT_EQ(got[n], 0xBEEF) << "wrote past n";
      }
    }
  }
  std::vector<uint16_t> acc(4);
  const uint8_t row[4] = {}, high = 0;
  const uint8_t* ptr = row;
  EXPECT_THROW(lm::accumulate_nibbles(acc.data(), &ptr, &high, 1, 4, 16), std::invalid_argument);
}

// Packing needs scores that fit a nibble.
TEST(FastPaths, PackedMemoriesRejectScoresAbove15) {
  lm::SimilarityTable table = lm::similarity_table(lm::Modality::ColorGradient, false);
  table.max_score = 16;
  const cv::Mat spread(10, 10, CV_16U, cv::Scalar(1));
  EXPECT_THROW(lm::linearize(spread, table, 5, 1, true), std::invalid_argument);
  EXPECT_NO_THROW(lm::linearize(spread, table, 5, 1, false));
}
