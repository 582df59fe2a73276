#pragma once
// Spreading, response maps by lookup table and linearised memories (TPAMI 2012, sec. 2.3-2.5).
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "linemod/types.hpp"

namespace posemotion::linemod {

// Per-feature score of a template label against a pixel of a spread image:
// max over the image labels b present in the pixel of score[label][b] (eq. 2 of the paper with
// the cosine replaced by a table). Tables (t = template label, b = image label):
//  - gradients, parity: 4 - d (d = circular bin distance 0..4, OpenCV's 4,3,2,1,0);
//    default: 8, 6, 1, 0, 0, a sharpened cosine (round(8 cos^2) for d <= 1, like
//    shape_based_matching's 4/3/0): the plain |cos| table (8, 7, 6, 3, 0) scores spread
//    textured background at 80-90 %, which floods the coarse level with candidates.
//  - normals: same azimuth 8, neighbouring azimuth 6 (cos 45 deg), frontal vs frontal 8, frontal vs
//    tilted 3, otherwise 0 (parity mode: halved).
//  - colour names: same name 8, related names (red-orange, red-pink, red-brown, orange-yellow,
//    orange-brown, pink-purple, purple-blue, blue-green, green-yellow, black-gray, gray-white) 4.
struct SimilarityTable {
  int num_labels = 0;
  int max_score = 0;
  uint8_t score[16][16] = {};
  // score over the low and high byte of a 16-bit spread pixel, per template label
  uint8_t lo[16][256] = {};
  uint8_t hi[16][256] = {};
};
const SimilarityTable& similarity_table(Modality m, bool parity);

// OR of the labels in the T x T window to the bottom right of each pixel (the paper's
// spreading, with OpenCV's window placement). Output is zero-padded to Gw*T x Gh*T where
// Gw = ceil(W/T), Gh = ceil(H/T), so that any image size works.
cv::Mat spread_labels(const cv::Mat& bits, int T);
// The same into `out`, reusing its buffer when the size matches.
void spread_labels(const cv::Mat& bits, int T, cv::Mat& out);

// Response maps reordered so that every T-th pixel of a row with the same offset (dx, dy) in
// its T x T cell is contiguous: memory(label, k = dy*T + dx)[cy*Gw + cx] is the score of `label`
// at pixel (cx*T + dx, cy*T + dy).
//
// Packed layout (`packed`, scores <= 15): two cell rows per byte, memory(label, k)[(cy/2)*Gw + cx]
// holds cell row cy in its low nibble when cy is even, in its high nibble when cy is odd (the
// last pair's high nibble is 0 when Gh is odd). Half the bytes, and a window of 7 cell rows
// spans 4 memory rows instead of 7: the fine-level verification, which is bound by memory
// traffic, reads half the cache lines (see window_scores.hpp).
struct LinearMemory {
  int T = 0, Gw = 0, Gh = 0, num_labels = 0;
  bool packed = false;
  std::vector<uint8_t> data;  // the memories, then kPadding zero bytes
  static constexpr size_t kPadding = 16;
  size_t cells() const { return static_cast<size_t>(Gw) * Gh; }
  // Rows of bytes per memory: Gh, or ceil(Gh / 2) when packed.
  int stored_rows() const { return packed ? (Gh + 1) / 2 : Gh; }
  size_t stored_cells() const { return static_cast<size_t>(Gw) * stored_rows(); }
  const uint8_t* memory(int label, int k) const { return memory(static_cast<size_t>(label) * T * T + k); }
  // Memory number `index` = label * T * T + k.
  const uint8_t* memory(size_t index) const { return data.data() + index * stored_cells(); }
  // Score of `label` at pixel (x, y), 0 outside.
  int at(int label, int x, int y) const {
    if (x < 0 || y < 0 || x >= Gw * T || y >= Gh * T) return 0;
    const int cy = y / T;
    const uint8_t* m = memory(label, (y % T) * T + x % T);
    if (!packed) return m[static_cast<size_t>(cy) * Gw + x / T];
    const uint8_t b = m[static_cast<size_t>(cy / 2) * Gw + x / T];
    return (cy & 1) ? b >> 4 : b & 15;
  }
};
LinearMemory linearize(const cv::Mat& spread, const SimilarityTable& table, int T, int num_threads = 1,
                       bool packed = false);
// The same into `lm`, reusing its storage (every byte is overwritten). `packed` requires the
// table's scores to fit a nibble (std::invalid_argument otherwise).
void linearize(const cv::Mat& spread, const SimilarityTable& table, int T, int num_threads, LinearMemory& lm,
               bool packed = false);

// acc[i] += src[i] for i < n (16-bit accumulation: no 63-feature cap). AVX2 when the processor
// has it (checked at run time), SSE2 otherwise.
void accumulate(uint16_t* acc, const uint8_t* src, size_t n);
// acc[i] = sum over f < count of src[f][i] for i < n (acc is overwritten; only the n bytes
// of every row are read). `max_value` bounds every byte of the rows (the tables' largest
// score): features are summed in bytes in groups of 255 / max_value, so no byte sum can wrap,
// then widened to 16 bits. AVX2 or SSE2, chosen at run time like accumulate().
void accumulate_features(uint16_t* acc, const uint8_t* const* src, size_t count, size_t n, int max_value);
// The same over packed memories (LinearMemory::packed): row f is read at src[f] and each byte
// contributes its low nibble (high_nibble[f] == 0) or its high nibble (1). Used by the band pass
// over level-0 memories, one cell row at a time.
void accumulate_nibbles(uint16_t* acc, const uint8_t* const* src, const uint8_t* high_nibble, size_t count, size_t n,
                        int max_value);
// Name of the accumulation path in use ("avx2" or "sse2"), for benchmarks.
const char* accumulate_path();

}  // namespace posemotion::linemod
