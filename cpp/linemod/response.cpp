// Over 400 lines on purpose: spreading, response maps and linearised memories each have scalar,
// SSE2/SSSE3 and AVX2 versions that must stay bit-identical; they are kept side by side.
#include "linemod/response.hpp"

#include "geometry/cpu_features.hpp"
#include "linemod/parallel.hpp"
#include "linemod/scratch.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <emmintrin.h>
#include <immintrin.h>
#include <stdexcept>
#include <string>

namespace posemotion::linemod {
namespace {

SimilarityTable make_table(Modality m, bool parity) {
  SimilarityTable t;
  t.num_labels = modality_num_labels(m);
  const int n = t.num_labels;
  if (m == Modality::ColorGradient) {
    static const int opencv[5] = {4, 3, 2, 1, 0}, cosine[5] = {8, 6, 1, 0, 0};
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) {
        int d = std::abs(a - b);
        d = std::min(d, 8 - d);
        t.score[a][b] = static_cast<uint8_t>(parity ? opencv[d] : cosine[d]);
      }
    t.max_score = parity ? 4 : 8;
  } else if (m == Modality::DepthNormal) {
    for (int a = 0; a < 9; ++a)
      for (int b = 0; b < 9; ++b) {
        int v;
        if (a == 8 || b == 8) v = (a == b) ? 8 : 3;
        else {
          int d = std::abs(a - b);
          d = std::min(d, 8 - d);
          v = d == 0 ? 8 : (d == 1 ? 6 : 0);
        }
        t.score[a][b] = static_cast<uint8_t>(parity ? v / 2 : v);
      }
    t.max_score = parity ? 4 : 8;
  } else {
    // 0 black 1 gray 2 white 3 red 4 orange 5 yellow 6 green 7 blue 8 purple 9 pink 10 brown
    static const int related[][2] = {{3, 4}, {3, 9}, {3, 10}, {4, 5}, {4, 10}, {9, 8},
                                     {8, 7}, {7, 6}, {6, 5},  {0, 1}, {1, 2}};
    for (int a = 0; a < n; ++a) t.score[a][a] = 8;
    for (const auto& p : related) t.score[p[0]][p[1]] = t.score[p[1]][p[0]] = 4;
    t.max_score = 8;
    if (parity) {
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) t.score[a][b] /= 2;
      t.max_score = 4;
    }
  }
  for (int l = 0; l < n; ++l)
    for (int v = 0; v < 256; ++v) {
      int lo = 0, hi = 0;
      for (int b = 0; b < 8; ++b) {
        if ((v >> b) & 1) {
          if (b < n) lo = std::max<int>(lo, t.score[l][b]);
          if (b + 8 < n) hi = std::max<int>(hi, t.score[l][b + 8]);
        }
      }
      t.lo[l][v] = static_cast<uint8_t>(lo);
      t.hi[l][v] = static_cast<uint8_t>(hi);
    }
  return t;
}

void accumulate_sse2(uint16_t* acc, const uint8_t* src, size_t n) {
  size_t i = 0;
  const __m128i zero = _mm_setzero_si128();
  for (; i + 16 <= n; i += 16) {
    const __m128i s = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i));
    __m128i a0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(acc + i));
    __m128i a1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(acc + i + 8));
    a0 = _mm_add_epi16(a0, _mm_unpacklo_epi8(s, zero));
    a1 = _mm_add_epi16(a1, _mm_unpackhi_epi8(s, zero));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + i), a0);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + i + 8), a1);
  }
  for (; i < n; ++i) acc[i] = static_cast<uint16_t>(acc[i] + src[i]);
}

__attribute__((target("avx2"))) void accumulate_avx2(uint16_t* acc, const uint8_t* src, size_t n) {
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    const __m128i s0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i));
    const __m128i s1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i + 16));
    __m256i a0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc + i));
    __m256i a1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc + i + 16));
    a0 = _mm256_add_epi16(a0, _mm256_cvtepu8_epi16(s0));
    a1 = _mm256_add_epi16(a1, _mm256_cvtepu8_epi16(s1));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + i), a0);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + i + 16), a1);
  }
  for (; i < n; ++i) acc[i] = static_cast<uint16_t>(acc[i] + src[i]);
}

// Sums of `count` rows of scores into 16-bit lanes: within a group of features whose largest
// possible total fits a byte (`group` = 255 / max_value features) the sum is taken in bytes
// (one load and one byte add per 32 cells and feature), then the group's sum is widened into
// 16-bit accumulators kept in registers; exact, since no byte sum can exceed 255. The rows are
// read through a policy: Bytes (one score per byte) or Nibbles (packed memories: the low or
// the high nibble of every byte, chosen per row by a 16-bit shift by 0 or 4).
struct Bytes {
  const uint8_t* const* src;
  unsigned at(size_t f, size_t i) const { return src[f][i]; }
  __m128i sse2(size_t f, size_t i) const { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(src[f] + i)); }
  __attribute__((target("avx2"), always_inline)) __m256i avx2(size_t f, size_t i) const {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src[f] + i));
  }
};

struct Nibbles {
  const uint8_t* const* src;
  const uint8_t* high;  // 0 or 1 per row
  unsigned at(size_t f, size_t i) const { return high[f] ? src[f][i] >> 4 : src[f][i] & 15u; }
  __m128i sse2(size_t f, size_t i) const {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src[f] + i));
    return _mm_and_si128(_mm_srl_epi16(v, _mm_cvtsi32_si128(4 * high[f])), _mm_set1_epi8(0x0F));
  }
  __attribute__((target("avx2"), always_inline)) __m256i avx2(size_t f, size_t i) const {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src[f] + i));
    return _mm256_and_si256(_mm256_srl_epi16(v, _mm_cvtsi32_si128(4 * high[f])), _mm256_set1_epi8(0x0F));
  }
};

template <class Rows>
void accumulate_rows_scalar(uint16_t* acc, const Rows& rows, size_t count, size_t n, size_t i) {
  for (; i < n; ++i) {
    unsigned sum = 0;
    for (size_t f = 0; f < count; ++f) sum += rows.at(f, i);
    acc[i] = static_cast<uint16_t>(sum);
  }
}

// Cells [i, n) (the AVX2 path hands over its last < 64 cells here).
template <class Rows>
void accumulate_rows_sse2(uint16_t* acc, const Rows& rows, size_t count, size_t n, size_t group, size_t i = 0) {
  const __m128i zero = _mm_setzero_si128();
  for (; i + 16 <= n; i += 16) {
    __m128i lo = zero, hi = zero;
    for (size_t f0 = 0; f0 < count; f0 += group) {
      const size_t f1 = std::min(count, f0 + group);
      __m128i b = zero;
      for (size_t f = f0; f < f1; ++f) b = _mm_add_epi8(b, rows.sse2(f, i));
      lo = _mm_add_epi16(lo, _mm_unpacklo_epi8(b, zero));
      hi = _mm_add_epi16(hi, _mm_unpackhi_epi8(b, zero));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + i), lo);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + i + 8), hi);
  }
  accumulate_rows_scalar(acc, rows, count, n, i);
}

template <class Rows>
__attribute__((target("avx2"))) void accumulate_rows_avx2(uint16_t* acc, const Rows& rows, size_t count, size_t n,
                                                          size_t group) {
  size_t i = 0;
  for (; i + 64 <= n; i += 64) {  // two 32-cell blocks per pass over the features
    __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
    for (size_t f0 = 0; f0 < count; f0 += group) {
      const size_t f1 = std::min(count, f0 + group);
      __m256i b0 = _mm256_setzero_si256(), b1 = b0;
      for (size_t f = f0; f < f1; ++f) {
        b0 = _mm256_add_epi8(b0, rows.avx2(f, i));
        b1 = _mm256_add_epi8(b1, rows.avx2(f, i + 32));
      }
      a0 = _mm256_add_epi16(a0, _mm256_cvtepu8_epi16(_mm256_castsi256_si128(b0)));
      a1 = _mm256_add_epi16(a1, _mm256_cvtepu8_epi16(_mm256_extracti128_si256(b0, 1)));
      a2 = _mm256_add_epi16(a2, _mm256_cvtepu8_epi16(_mm256_castsi256_si128(b1)));
      a3 = _mm256_add_epi16(a3, _mm256_cvtepu8_epi16(_mm256_extracti128_si256(b1, 1)));
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + i), a0);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + i + 16), a1);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + i + 32), a2);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + i + 48), a3);
  }
  accumulate_rows_sse2(acc, rows, count, n, group, i);
}

template <class Rows>
void accumulate_rows(uint16_t* acc, const Rows& rows, size_t count, size_t n, size_t group) {
  if (geometry::cpu_has_avx2()) accumulate_rows_avx2(acc, rows, count, n, group);
  else accumulate_rows_sse2(acc, rows, count, n, group);
}

using AccumulateFn = void (*)(uint16_t*, const uint8_t*, size_t);
AccumulateFn pick_accumulate() { return geometry::cpu_has_avx2() ? accumulate_avx2 : accumulate_sse2; }
const AccumulateFn g_accumulate = pick_accumulate();

}  // namespace

const SimilarityTable& similarity_table(Modality m, bool parity) {
  static const SimilarityTable tables[2][3] = {
      {make_table(Modality::ColorGradient, false), make_table(Modality::DepthNormal, false),
       make_table(Modality::ColorNames, false)},
      {make_table(Modality::ColorGradient, true), make_table(Modality::DepthNormal, true),
       make_table(Modality::ColorNames, true)}};
  return tables[parity ? 1 : 0][static_cast<int>(m)];
}

void spread_labels(const cv::Mat& bits, int T, cv::Mat& out) {
  CV_Assert(bits.type() == CV_16U && T > 0);
  const int H = bits.rows, W = bits.cols;
  const int Gw = (W + T - 1) / T, Gh = (H + T - 1) / T;
  const int Wp = Gw * T, Hp = Gh * T;
  // Separable: OR over T columns to the right, then over T rows below; zero padding beyond.
  struct Horizontal {};
  cv::Mat& horiz = sized_scratch<Horizontal, cv::Mat>(H, W);
  horiz.create(H, Wp, CV_16U);
  for (int r = 0; r < H; ++r) {
    const uint16_t* s = bits.ptr<uint16_t>(r);
    uint16_t* d = horiz.ptr<uint16_t>(r);
    // d[c] = OR of s[c .. min(c + T, W) - 1]: 8 pixels per SSE2 step while c + T - 1 + 8 <= W.
    int c = 0;
    for (; c + T - 1 + 8 <= W; c += 8) {
      __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + c));
      for (int dx = 1; dx < T; ++dx) v = _mm_or_si128(v, _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + c + dx)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(d + c), v);
    }
    for (; c < W; ++c) {
      uint16_t v = 0;
      for (int dx = 0; dx < T && c + dx < W; ++dx) v = static_cast<uint16_t>(v | s[c + dx]);
      d[c] = v;
    }
    std::fill(d + W, d + Wp, uint16_t{0});
  }
  out.create(Hp, Wp, CV_16U);
  for (int r = 0; r < Hp; ++r) {
    uint16_t* d = out.ptr<uint16_t>(r);
    if (r >= H) {
      std::fill(d, d + Wp, uint16_t{0});
      continue;
    }
    const int rows = std::min(T, H - r);  // rows r .. r + rows - 1 exist
    const uint16_t* src[16];              // T <= 16 (Settings::validate)
    for (int dy = 0; dy < rows; ++dy) src[dy] = horiz.ptr<uint16_t>(r + dy);
    int c = 0;
    for (; c + 8 <= Wp; c += 8) {
      __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src[0] + c));
      for (int dy = 1; dy < rows; ++dy)
        v = _mm_or_si128(v, _mm_loadu_si128(reinterpret_cast<const __m128i*>(src[dy] + c)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(d + c), v);
    }
    for (; c < Wp; ++c) {
      uint16_t v = 0;
      for (int dy = 0; dy < rows; ++dy) v = static_cast<uint16_t>(v | src[dy][c]);
      d[c] = v;
    }
  }
}

cv::Mat spread_labels(const cv::Mat& bits, int T) {
  cv::Mat out;
  spread_labels(bits, T, out);
  return out;
}

namespace {

// Nibble tables of one template label: the score of bits 0-3, 4-7 and 8-11 of a spread pixel.
struct NibbleTables {
  alignas(16) uint8_t t[3][16];
};

NibbleTables nibble_tables(const SimilarityTable& table, int label) {
  NibbleTables n{};
  for (int part = 0; part < 3; ++part)
    for (int v = 0; v < 16; ++v) {
      int best = 0;
      for (int b = 0; b < 4; ++b) {
        const int bit = 4 * part + b;
        if (((v >> b) & 1) && bit < table.num_labels) best = std::max<int>(best, table.score[label][bit]);
      }
      n.t[part][v] = static_cast<uint8_t>(best);
    }
  return n;
}

// out[i] = score of spread pixel s[i] (n pixels).
void respond_scalar(const uint16_t* s, size_t n, const NibbleTables& nt, uint8_t* out) {
  for (size_t i = 0; i < n; ++i) {
    const unsigned v = s[i];
    out[i] = std::max(std::max(nt.t[0][v & 15], nt.t[1][(v >> 4) & 15]), nt.t[2][(v >> 8) & 15]);
  }
}

// Scores of 16 spread pixels (a: pixels 0-7, b: 8-15) for every label: the nibble indices
// are computed once and shared by every label's three byte shuffles (SSSE3 table lookups, as
// in the paper), so a label costs 3 shuffles and 2 maxima; store(l, scores) takes the result.
template <typename Store>
__attribute__((target("ssse3"))) inline void respond_block_ssse3(__m128i a, __m128i b, const NibbleTables* nt,
                                                                 int labels, Store store) {
  const __m128i low = _mm_set1_epi16(0x00FF), nib = _mm_set1_epi8(0x0F);
  const __m128i lo = _mm_packus_epi16(_mm_and_si128(a, low), _mm_and_si128(b, low));
  const __m128i hi = _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8));
  const __m128i i0 = _mm_and_si128(lo, nib);
  const __m128i i1 = _mm_and_si128(_mm_srli_epi16(lo, 4), nib);
  const __m128i i2 = _mm_and_si128(hi, nib);
  for (int l = 0; l < labels; ++l) {
    const __m128i r0 = _mm_shuffle_epi8(_mm_load_si128(reinterpret_cast<const __m128i*>(nt[l].t[0])), i0);
    const __m128i r1 = _mm_shuffle_epi8(_mm_load_si128(reinterpret_cast<const __m128i*>(nt[l].t[1])), i1);
    const __m128i r2 = _mm_shuffle_epi8(_mm_load_si128(reinterpret_cast<const __m128i*>(nt[l].t[2])), i2);
    store(l, _mm_max_epu8(_mm_max_epu8(r0, r1), r2));
  }
}

// All labels of n spread pixels s[i]: out[l][i] = score of label l, 16 pixels per block.
__attribute__((target("ssse3"))) void respond_all_ssse3(const uint16_t* s, size_t n, const NibbleTables* nt, int labels,
                                                        uint8_t* const* out) {
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i + 8));
    respond_block_ssse3(a, b, nt, labels,
                        [&](int l, __m128i r) { _mm_storeu_si128(reinterpret_cast<__m128i*>(out[l] + i), r); });
  }
  if (i < n) {
    // Tail: one more block from a zero-padded copy, stored through a scratch block, so that
    // nothing past out[l] + n is written (other threads own the next cells).
    alignas(16) uint16_t pad[16] = {};
    std::copy(s + i, s + n, pad);
    const __m128i a = _mm_load_si128(reinterpret_cast<const __m128i*>(pad));
    const __m128i b = _mm_load_si128(reinterpret_cast<const __m128i*>(pad + 8));
    respond_block_ssse3(a, b, nt, labels, [&](int l, __m128i r) {
      alignas(16) uint8_t block[16];
      _mm_store_si128(reinterpret_cast<__m128i*>(block), r);
      std::copy(block, block + (n - i), out[l] + i);
    });
  }
}

// The same 32 pixels per step with AVX2 byte shuffles (the nibble tables in both 128-bit
// halves); the last < 32 pixels by the SSSE3 routine.
__attribute__((target("avx2"))) void respond_all_avx2(const uint16_t* s, size_t n, const NibbleTables* nt, int labels,
                                                      uint8_t* const* out) {
  __m256i tab[16][3];  // labels <= 16
  for (int l = 0; l < labels; ++l)
    for (int part = 0; part < 3; ++part)
      tab[l][part] = _mm256_broadcastsi128_si256(_mm_load_si128(reinterpret_cast<const __m128i*>(nt[l].t[part])));
  const __m256i low = _mm256_set1_epi16(0x00FF), nib = _mm256_set1_epi8(0x0F);
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + i));
    const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + i + 16));
    // packus works per 128-bit half: 0xD8 puts the four 8-pixel groups back in order
    const __m256i lo =
        _mm256_permute4x64_epi64(_mm256_packus_epi16(_mm256_and_si256(a, low), _mm256_and_si256(b, low)), 0xD8);
    const __m256i hi =
        _mm256_permute4x64_epi64(_mm256_packus_epi16(_mm256_srli_epi16(a, 8), _mm256_srli_epi16(b, 8)), 0xD8);
    const __m256i i0 = _mm256_and_si256(lo, nib);
    const __m256i i1 = _mm256_and_si256(_mm256_srli_epi16(lo, 4), nib);
    const __m256i i2 = _mm256_and_si256(hi, nib);
    for (int l = 0; l < labels; ++l) {
      const __m256i r =
          _mm256_max_epu8(_mm256_max_epu8(_mm256_shuffle_epi8(tab[l][0], i0), _mm256_shuffle_epi8(tab[l][1], i1)),
                          _mm256_shuffle_epi8(tab[l][2], i2));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[l] + i), r);
    }
  }
  if (i < n) {
    uint8_t* rest[16];
    for (int l = 0; l < labels; ++l) rest[l] = out[l] + i;
    respond_all_ssse3(s + i, n - i, nt, labels, rest);
  }
}

void respond_all_scalar(const uint16_t* s, size_t n, const NibbleTables* nt, int labels, uint8_t* const* out) {
  for (int l = 0; l < labels; ++l) respond_scalar(s, n, nt[l], out[l]);
}

using RespondAllFn = void (*)(const uint16_t*, size_t, const NibbleTables*, int, uint8_t* const*);
RespondAllFn pick_respond() {
  if (geometry::cpu_has_avx2()) return respond_all_avx2;
  return geometry::cpu_has_ssse3() ? respond_all_ssse3 : respond_all_scalar;
}
const RespondAllFn g_respond = pick_respond();

// Packed rows (LinearMemory::packed): out[l][i] = score(s0[i]) | score(s1[i]) << 4, the scores
// of the even cell row in the low nibble and of the odd one in the high nibble.
void respond_pair_generic(const uint16_t* s0, const uint16_t* s1, size_t n, const NibbleTables* nt, int labels,
                          uint8_t* const* out) {
  thread_local std::vector<uint8_t> tmp;
  tmp.resize(2 * n * static_cast<size_t>(labels));
  uint8_t* even[16];
  uint8_t* odd[16];
  for (int l = 0; l < labels; ++l) {
    even[l] = tmp.data() + 2 * n * l;
    odd[l] = even[l] + n;
  }
  g_respond(s0, n, nt, labels, even);
  g_respond(s1, n, nt, labels, odd);
  for (int l = 0; l < labels; ++l)
    for (size_t i = 0; i < n; ++i) out[l][i] = static_cast<uint8_t>(even[l][i] | (odd[l][i] << 4));
}

// The three nibble indices of 32 spread pixels (AVX2), as in respond_all_avx2.
struct NibbleIndices {
  __m256i i0, i1, i2;
};
__attribute__((target("avx2"), always_inline)) inline NibbleIndices nibble_indices(const uint16_t* s) {
  const __m256i low = _mm256_set1_epi16(0x00FF), nib = _mm256_set1_epi8(0x0F);
  const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s));
  const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + 16));
  // packus works per 128-bit half: 0xD8 puts the four 8-pixel groups back in order
  const __m256i lo =
      _mm256_permute4x64_epi64(_mm256_packus_epi16(_mm256_and_si256(a, low), _mm256_and_si256(b, low)), 0xD8);
  const __m256i hi =
      _mm256_permute4x64_epi64(_mm256_packus_epi16(_mm256_srli_epi16(a, 8), _mm256_srli_epi16(b, 8)), 0xD8);
  return {_mm256_and_si256(lo, nib), _mm256_and_si256(_mm256_srli_epi16(lo, 4), nib), _mm256_and_si256(hi, nib)};
}

// The AVX2 kernel of respond_all_avx2 on both rows at once; the scores are <= 15, so a 16-bit
// shift by 4 moves each byte's score into its own high nibble without touching its neighbour.
__attribute__((target("avx2"))) void respond_pair_avx2(const uint16_t* s0, const uint16_t* s1, size_t n,
                                                       const NibbleTables* nt, int labels, uint8_t* const* out) {
  __m256i tab[16][3];  // labels <= 16
  for (int l = 0; l < labels; ++l)
    for (int part = 0; part < 3; ++part)
      tab[l][part] = _mm256_broadcastsi128_si256(_mm_load_si128(reinterpret_cast<const __m128i*>(nt[l].t[part])));
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    const NibbleIndices e = nibble_indices(s0 + i), o = nibble_indices(s1 + i);
    for (int l = 0; l < labels; ++l) {
      const __m256i re =
          _mm256_max_epu8(_mm256_max_epu8(_mm256_shuffle_epi8(tab[l][0], e.i0), _mm256_shuffle_epi8(tab[l][1], e.i1)),
                          _mm256_shuffle_epi8(tab[l][2], e.i2));
      const __m256i ro =
          _mm256_max_epu8(_mm256_max_epu8(_mm256_shuffle_epi8(tab[l][0], o.i0), _mm256_shuffle_epi8(tab[l][1], o.i1)),
                          _mm256_shuffle_epi8(tab[l][2], o.i2));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[l] + i), _mm256_or_si256(re, _mm256_slli_epi16(ro, 4)));
    }
  }
  if (i < n) {
    uint8_t* rest[16];
    for (int l = 0; l < labels; ++l) rest[l] = out[l] + i;
    respond_pair_generic(s0 + i, s1 + i, n - i, nt, labels, rest);
  }
}

using RespondPairFn = void (*)(const uint16_t*, const uint16_t*, size_t, const NibbleTables*, int, uint8_t* const*);
RespondPairFn pick_respond_pair() { return geometry::cpu_has_avx2() ? respond_pair_avx2 : respond_pair_generic; }
const RespondPairFn g_respond_pair = pick_respond_pair();

}  // namespace

LinearMemory linearize(const cv::Mat& spread, const SimilarityTable& table, int T, int num_threads, bool packed) {
  LinearMemory lm;
  linearize(spread, table, T, num_threads, lm, packed);
  return lm;
}

void linearize(const cv::Mat& spread, const SimilarityTable& table, int T, int num_threads, LinearMemory& lm,
               bool packed) {
  CV_Assert(spread.type() == CV_16U && spread.cols % T == 0 && spread.rows % T == 0);
  if (packed && table.max_score > 15)
    throw std::invalid_argument("linearize: packed memories need scores of at most 15, the table's maximum is " +
                                std::to_string(table.max_score));
  lm.T = T;
  lm.Gw = spread.cols / T;
  lm.Gh = spread.rows / T;
  lm.num_labels = table.num_labels;
  lm.packed = packed;
  const size_t stored = lm.stored_cells();
  // Every byte is written below; the 16 bytes of padding let window_scores() read 8 bytes
  // from the last cell of a memory (zeroed: those lanes are never used).
  lm.data.resize(stored * T * T * table.num_labels + LinearMemory::kPadding);
  std::fill(lm.data.end() - LinearMemory::kPadding, lm.data.end(), uint8_t{0});
  std::vector<NibbleTables> tables;
  for (int l = 0; l < table.num_labels; ++l) tables.push_back(nibble_tables(table, l));
  const size_t Gw = static_cast<size_t>(lm.Gw);
  // Spread pixels of row y split by their column offset dx (one strided pass), so that every
  // (label, dx) row of the linear memory is a contiguous SIMD table lookup.
  const auto split_row = [&](int y, uint16_t* split) {
    const uint16_t* s = spread.ptr<uint16_t>(y);
    for (int dx = 0; dx < T; ++dx) {
      uint16_t* d = split + static_cast<size_t>(dx) * Gw;
      for (size_t cx = 0, x = dx; cx < Gw; ++cx, x += T) d[cx] = s[x];
    }
  };
  // Tasks write disjoint rows of every memory, so they can be split over threads: one pixel row
  // each, or (packed) the pixel rows of cell rows 2p and 2p + 1 with the same offset dy.
  const int tasks = packed ? lm.stored_rows() * T : spread.rows;
  parallel_for(tasks, num_threads, 16, [&](int task) {
    thread_local std::vector<uint16_t> split;
    split.resize(2 * static_cast<size_t>(spread.cols));
    const int dy = task % T, row_of_memory = task / T;
    const int y0 = packed ? 2 * row_of_memory * T + dy : task;
    split_row(y0, split.data());
    if (packed) {  // the last pair of an odd Gh has no odd row: its high nibbles are 0
      if (y0 + T < spread.rows) split_row(y0 + T, split.data() + spread.cols);
      else std::fill(split.begin() + spread.cols, split.end(), uint16_t{0});
    }
    const size_t row_cell = static_cast<size_t>(row_of_memory) * Gw;
    uint8_t* out[16];
    for (int dx = 0; dx < T; ++dx) {
      for (int l = 0; l < table.num_labels; ++l)
        out[l] = lm.data.data() + (static_cast<size_t>(l) * T * T + dy * T + dx) * stored + row_cell;
      const uint16_t* even = split.data() + static_cast<size_t>(dx) * Gw;
      if (packed) g_respond_pair(even, even + spread.cols, Gw, tables.data(), table.num_labels, out);
      else g_respond(even, Gw, tables.data(), table.num_labels, out);
    }
  });
}

void accumulate(uint16_t* acc, const uint8_t* src, size_t n) { g_accumulate(acc, src, n); }

void accumulate_features(uint16_t* acc, const uint8_t* const* src, size_t count, size_t n, int max_value) {
  if (max_value <= 0) max_value = 1;  // all rows zero: any grouping is exact
  if (max_value > 255) throw std::invalid_argument("accumulate_features: max_value must be at most 255");
  if (count == 0) {
    std::fill(acc, acc + n, uint16_t{0});
    return;
  }
  accumulate_rows(acc, Bytes{src}, count, n, static_cast<size_t>(255 / max_value));
}
void accumulate_nibbles(uint16_t* acc, const uint8_t* const* src, const uint8_t* high_nibble, size_t count, size_t n,
                        int max_value) {
  if (max_value <= 0) max_value = 1;
  if (max_value > 15) throw std::invalid_argument("accumulate_nibbles: max_value must be at most 15");
  if (count == 0) {
    std::fill(acc, acc + n, uint16_t{0});
    return;
  }
  accumulate_rows(acc, Nibbles{src, high_nibble}, count, n, static_cast<size_t>(255 / max_value));
}
const char* accumulate_path() { return g_accumulate == accumulate_sse2 ? "sse2" : "avx2"; }

}  // namespace posemotion::linemod
