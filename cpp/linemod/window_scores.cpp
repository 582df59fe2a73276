#include "linemod/window_scores.hpp"

#include <algorithm>
#include <emmintrin.h>
#include <immintrin.h>
#include "geometry/cpu_features.hpp"

namespace posemotion::linemod {
namespace {

// Packed memories, any window: one cell at a time (the path for wide windows and for
// processors without AVX2).
bool window_scores_plain(const FeatureRef* features, size_t n, size_t n_even, int max_total, long Gw, int cx0, int cy0,
                         int nx, int ny, int needed, std::vector<uint16_t>& scores) {
  scores.assign(static_cast<size_t>(nx) * ny, 0);
  int remaining = max_total;
  for (size_t i = 0; i < n; ++i) {
    const FeatureRef& f = features[i];
    remaining -= f.max_score;
    const int odd = i < n_even ? 0 : 1;  // the parity of the feature's dy
    for (int r = 0; r < ny; ++r) {
      const int row = cy0 + odd + r;  // memory row 2 * (dy / 2) + row, already in f.src
      const uint8_t* src = f.src + static_cast<long>(row >> 1) * Gw + cx0;
      const int shift = (row & 1) * 4;
      uint16_t* a = scores.data() + static_cast<size_t>(r) * nx;
      for (int c = 0; c < nx; ++c) a[c] = static_cast<uint16_t>(a[c] + ((src[c] >> shift) & 15));
    }
    if (needed >= 0 && (i & 7) == 7 && i + 1 < n &&
        *std::max_element(scores.begin(), scores.end()) + remaining < needed)
      return false;
  }
  return true;
}

// Helpers of window_scores_avx2 (lambdas would not inherit its target attribute).
// Memory rows 2m and 2m + 1 from p (row stride Gw) in one register; the second only if < rows.
__attribute__((target("avx2"), always_inline)) inline __m128i load_pairs(const uint8_t* p, long Gw, int m, int rows) {
  __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + 2 * m * Gw));
  if (2 * m + 1 < rows)
    v = _mm_castpd_si128(_mm_loadh_pd(_mm_castsi128_pd(v), reinterpret_cast<const double*>(p + (2 * m + 1) * Gw)));
  return v;
}

// P folded into O, then the byte sums E and O added to the 16-bit sums; all bytes zeroed.
template <int R>
__attribute__((target("avx2"), always_inline)) inline void widen_packed(__m128i* E, __m128i* O, __m128i* P,
                                                                        __m256i* E16, __m256i* O16) {
  for (int m = 0; m < R; ++m) {
    O[m] = _mm_add_epi8(O[m], _mm_alignr_epi8(P[m + 1], P[m], 8));
    E16[m] = _mm256_add_epi16(E16[m], _mm256_cvtepu8_epi16(E[m]));
    O16[m] = _mm256_add_epi16(O16[m], _mm256_cvtepu8_epi16(O[m]));
    E[m] = O[m] = P[m] = _mm_setzero_si128();
  }
}

// Largest 16-bit sum of the window's cells (lanes selected by the masks).
template <int R>
__attribute__((target("avx2"), always_inline)) inline int best_packed(const __m256i* E16, const __m256i* O16,
                                                                      const __m256i* maskE, const __m256i* maskO) {
  __m256i b = _mm256_and_si256(E16[0], maskE[0]);
  b = _mm256_max_epu16(b, _mm256_and_si256(O16[0], maskO[0]));
  for (int m = 1; m < R; ++m) {
    b = _mm256_max_epu16(b, _mm256_and_si256(E16[m], maskE[m]));
    b = _mm256_max_epu16(b, _mm256_and_si256(O16[m], maskO[m]));
  }
  __m128i x = _mm_max_epu16(_mm256_castsi256_si128(b), _mm256_extracti128_si256(b, 1));
  // the maximum of 8 unsigned lanes is 0xFFFF minus the minimum of their complements
  x = _mm_minpos_epu16(_mm_xor_si128(x, _mm_set1_epi16(-1)));
  return 0xFFFF - (_mm_cvtsi128_si32(x) & 0xFFFF);
}

// The byte sums of features [i0, i1) whose first window row is even ("aligned": window rows
// 2j and 2j + 1 in the low and high nibbles of memory row j from p) or odd ("shifted": window
// rows 2j - 1 and 2j there). Two memory rows go into one 16-byte register (rows 2m and 2m + 1),
// so the nibbles land in byte accumulators holding two window rows each:
//   E[m] rows 4m, 4m+2 (aligned low nibbles, shifted high nibbles),
//   O[m] rows 4m+1, 4m+3 (aligned high nibbles),
//   P[m] rows 4m-1, 4m+1 (shifted low nibbles; folded into O by widen_packed).
// `offset` = the window's memory row (cy0 + parity) / 2 times Gw, plus cx0. Returns the sum of
// the features' max_score.
template <int NY, bool Shifted, int R>
__attribute__((target("avx2"), always_inline)) inline int add_features(const FeatureRef* f, size_t i0, size_t i1,
                                                                       long offset, long Gw, __m128i (&E)[R],
                                                                       __m128i (&O)[R], __m128i (&P)[R + 1]) {
  constexpr int rows = Shifted ? NY / 2 + 1 : (NY + 1) / 2;  // memory rows a feature needs
  constexpr int regs = (rows + 1) / 2;
  const __m128i nib = _mm_set1_epi8(0x0F);
  int spent = 0;
  for (size_t i = i0; i < i1; ++i) {
    const uint8_t* p = f[i].src + offset;
    spent += f[i].max_score;
    for (int m = 0; m < regs; ++m) {
      const __m128i v = load_pairs(p, Gw, m, rows);
      const __m128i lo = _mm_and_si128(v, nib), hi = _mm_and_si128(_mm_srli_epi16(v, 4), nib);
      if (Shifted) {
        P[m] = _mm_add_epi8(P[m], lo);
        E[m] = _mm_add_epi8(E[m], hi);
      } else {
        E[m] = _mm_add_epi8(E[m], lo);
        O[m] = _mm_add_epi8(O[m], hi);
      }
    }
  }
  return spent;
}

// Packed memories, windows of at most 8 x NY cells, AVX2: features in chunks of 8 (at most
// 8 x 15 = 120 per byte), after each chunk the bytes are widened into 16-bit sums (one 256-bit
// register per E and O), where the early stop looks.
template <int NY>
__attribute__((target("avx2"))) bool window_scores_avx2(const FeatureRef* features, size_t n, size_t n_even,
                                                        int max_total, long Gw, int cx0, int cy0, int nx, int needed,
                                                        std::vector<uint16_t>& scores) {
  constexpr int RA = ((NY + 1) / 2 + 1) / 2, RB = (NY / 2 + 2) / 2;
  constexpr int R = RA > RB ? RA : RB;
  __m128i E[R], O[R], P[R + 1];
  __m256i E16[R], O16[R];
  for (int m = 0; m < R; ++m) {
    E[m] = O[m] = P[m] = _mm_setzero_si128();
    E16[m] = O16[m] = _mm256_setzero_si256();
  }
  P[R] = _mm_setzero_si128();
  // Lane masks of the 16-bit sums: columns < nx, rows < NY.
  __m256i maskE[R], maskO[R];
  {
    alignas(32) uint16_t m[16];
    for (int r = 0; r < R; ++r) {
      for (int half = 0; half < 2; ++half)
        for (int q = 0; q < 8; ++q) m[8 * half + q] = (q < nx && 4 * r + 2 * half < NY) ? 0xFFFF : 0;
      maskE[r] = _mm256_load_si256(reinterpret_cast<const __m256i*>(m));
      for (int half = 0; half < 2; ++half)
        for (int q = 0; q < 8; ++q) m[8 * half + q] = (q < nx && 4 * r + 2 * half + 1 < NY) ? 0xFFFF : 0;
      maskO[r] = _mm256_load_si256(reinterpret_cast<const __m256i*>(m));
    }
  }
  // Group g (dy of parity g) starts its window on memory row (cy0 + dy) / 2 = dy / 2 (in f.src)
  // + (cy0 + g) / 2, on the nibble of (cy0 + g) & 1.
  const long offset[2] = {static_cast<long>(cy0 >> 1) * Gw + cx0, static_cast<long>((cy0 + 1) >> 1) * Gw + cx0};
  const bool shifted[2] = {(cy0 & 1) != 0, (cy0 & 1) == 0};
  int remaining = max_total;
  for (size_t i = 0; i < n;) {
    const size_t end = std::min(n, (i | 7) + 1);  // the chunk ends at the next multiple of 8
    while (i < end) {
      const int g = i < n_even ? 0 : 1;
      const size_t stop = g == 0 ? std::min(end, n_even) : end;
      remaining -= shifted[g] ? add_features<NY, true, R>(features, i, stop, offset[g], Gw, E, O, P)
                              : add_features<NY, false, R>(features, i, stop, offset[g], Gw, E, O, P);
      i = stop;
    }
    widen_packed<R>(E, O, P, E16, O16);
    if (needed >= 0 && (end & 7) == 0 && end < n && best_packed<R>(E16, O16, maskE, maskO) + remaining < needed)
      return false;
  }
  scores.resize(static_cast<size_t>(nx) * NY);
  alignas(32) uint16_t lanes[16];
  for (int r = 0; r < NY; ++r) {
    const int m = r / 4, half = (r % 4) / 2;
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), (r & 1) ? O16[m] : E16[m]);
    std::copy(lanes + 8 * half, lanes + 8 * half + nx, scores.data() + static_cast<size_t>(r) * nx);
  }
  return true;
}

}  // namespace

bool window_scores(const FeatureRef* features, size_t n, size_t n_even, int max_total, long Gw, int cx0, int cy0,
                   int nx, int ny, int needed, std::vector<uint16_t>& scores) {
  if (nx <= 8 && geometry::cpu_has_avx2()) switch (ny) {
      case 1: return window_scores_avx2<1>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      case 2: return window_scores_avx2<2>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      case 3: return window_scores_avx2<3>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      case 4: return window_scores_avx2<4>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      case 5: return window_scores_avx2<5>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      case 6: return window_scores_avx2<6>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      case 7: return window_scores_avx2<7>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      case 8: return window_scores_avx2<8>(features, n, n_even, max_total, Gw, cx0, cy0, nx, needed, scores);
      default: break;
    }
  return window_scores_plain(features, n, n_even, max_total, Gw, cx0, cy0, nx, ny, needed, scores);
}

}  // namespace posemotion::linemod
