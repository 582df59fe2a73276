#include "linemod/window_scores.hpp"

#include <algorithm>
#include <emmintrin.h>
#include <immintrin.h>

namespace posemotion::linemod {
namespace {

// Packed memories, any window: one cell at a time (the path for wide windows and for
// processors without AVX2).
bool window_scores_plain(const FeatureRef* features, size_t n, int max_total, long Gw, int cx0, int cy0, int nx,
                         int ny, int needed, std::vector<uint16_t>& scores) {
  scores.assign(static_cast<size_t>(nx) * ny, 0);
  int remaining = max_total;
  for (size_t i = 0; i < n; ++i) {
    const FeatureRef& f = features[i];
    remaining -= f.max_score;
    for (int r = 0; r < ny; ++r) {
      const int row = cy0 + f.dy + r;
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

// Packed memories, windows of at most 8 x NY cells, AVX2. A feature whose first window row is
// even ("aligned") finds window rows 2j and 2j + 1 in the low and high nibbles of memory row
// q0 + j; one whose first row is odd ("shifted") finds rows 2j - 1 and 2j there. Two memory
// rows are loaded into one 16-byte register (pairs 2m and 2m + 1), so the nibbles land in byte
// accumulators holding two window rows each:
//   E[m] rows 4m, 4m+2 (aligned low nibbles, shifted high nibbles),
//   O[m] rows 4m+1, 4m+3 (aligned high nibbles),
//   P[m] rows 4m-1, 4m+1 (shifted low nibbles; folded into O by a byte shift every 8 features).
// Every 8 features (at most 8 x 15 = 120 per byte) the bytes are widened into 16-bit sums
// (one 256-bit register per E and O), where the early stop looks.
template <int NY>
__attribute__((target("avx2"))) bool window_scores_avx2(const FeatureRef* features, size_t n, size_t n_even,
                                                        int max_total, long Gw, int cx0, int cy0, int nx, int needed,
                                                        std::vector<uint16_t>& scores) {
  constexpr int NA = (NY + 1) / 2;  // memory rows an aligned feature needs
  constexpr int NB = NY / 2 + 1;    // and a shifted one
  constexpr int RA = (NA + 1) / 2, RB = (NB + 1) / 2;
  constexpr int R = RA > RB ? RA : RB;
  const __m128i nib = _mm_set1_epi8(0x0F);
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
  int remaining = max_total;
  for (int group = 0; group < 2; ++group) {
    const size_t i0 = group == 0 ? 0 : n_even, i1 = group == 0 ? n_even : n;
    const bool shifted = ((cy0 + group) & 1) != 0;  // group 0: even dy, group 1: odd dy
    for (size_t i = i0; i < i1; ++i) {
      const FeatureRef& f = features[i];
      remaining -= f.max_score;
      const uint8_t* p = f.src + static_cast<long>((cy0 + f.dy) >> 1) * Gw + cx0;
      if (!shifted) {
        for (int m = 0; m < RA; ++m) {
          const __m128i v = load_pairs(p, Gw, m, NA);
          E[m] = _mm_add_epi8(E[m], _mm_and_si128(v, nib));
          O[m] = _mm_add_epi8(O[m], _mm_and_si128(_mm_srli_epi16(v, 4), nib));
        }
      } else {
        for (int m = 0; m < RB; ++m) {
          const __m128i v = load_pairs(p, Gw, m, NB);
          P[m] = _mm_add_epi8(P[m], _mm_and_si128(v, nib));
          E[m] = _mm_add_epi8(E[m], _mm_and_si128(_mm_srli_epi16(v, 4), nib));
        }
      }
      if ((i & 7) == 7) {
        widen_packed<R>(E, O, P, E16, O16);
        if (needed >= 0 && i + 1 < n && best_packed<R>(E16, O16, maskE, maskO) + remaining < needed)
          return false;
      }
    }
  }
  widen_packed<R>(E, O, P, E16, O16);
  scores.resize(static_cast<size_t>(nx) * NY);
  alignas(32) uint16_t lanes[16];
  for (int r = 0; r < NY; ++r) {
    const int m = r / 4, half = (r % 4) / 2;
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), (r & 1) ? O16[m] : E16[m]);
    std::copy(lanes + 8 * half, lanes + 8 * half + nx, scores.data() + static_cast<size_t>(r) * nx);
  }
  return true;
}

bool has_avx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

}  // namespace

bool window_scores(const FeatureRef* features, size_t n, size_t n_even, int max_total, long Gw, int cx0, int cy0,
                   int nx, int ny, int needed, std::vector<uint16_t>& scores) {
  if (nx <= 8 && has_avx2()) switch (ny) {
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
  return window_scores_plain(features, n, max_total, Gw, cx0, cy0, nx, ny, needed, scores);
}

}  // namespace posemotion::linemod
