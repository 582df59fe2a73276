#include "linemod/window_scores.hpp"

#include <algorithm>
#include <emmintrin.h>

namespace posemotion::linemod {
namespace {

// Unsigned 16-bit maximum of the lanes of `v` selected by `mask` (SSE2 has only the signed max:
// flip the sign bit, which maps unsigned order onto signed order).
inline int masked_max_u16(__m128i v, __m128i mask) {
  const __m128i flip = _mm_set1_epi16(static_cast<short>(0x8000));
  __m128i m = _mm_xor_si128(_mm_and_si128(v, mask), flip);
  m = _mm_max_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_max_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_max_epi16(m, _mm_shufflelo_epi16(m, _MM_SHUFFLE(2, 3, 0, 1)));
  return (_mm_cvtsi128_si32(m) & 0xFFFF) ^ 0x8000;
}

// __m128i carries attributes that std::vector's template argument would drop.
struct Lanes {
  __m128i v;
};

// Windows of at most 8 x NY cells (the default T = {5, 8} gives 7 x 7): the NY row
// accumulators stay in registers over all features.
template <int NY>
bool window_scores_narrow(const FeatureRef* features, const int* remaining_after, size_t n, long Gw,
                          long origin, int nx, int needed, std::vector<uint16_t>& scores) {
  __m128i acc[NY];
  for (int r = 0; r < NY; ++r) acc[r] = _mm_setzero_si128();
  alignas(16) uint16_t m[8];
  for (int q = 0; q < 8; ++q) m[q] = q < nx ? 0xFFFF : 0;
  const __m128i mask = _mm_load_si128(reinterpret_cast<const __m128i*>(m));
  const __m128i zero = _mm_setzero_si128();
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* src = features[i].src + origin;
    for (int r = 0; r < NY; ++r) {
      const __m128i b = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + r * Gw));
      acc[r] = _mm_add_epi16(acc[r], _mm_unpacklo_epi8(b, zero));
    }
    if (needed >= 0 && (i & 7) == 7 && i + 1 < n) {
      __m128i best = acc[0];
      // maximum over rows first (unsigned: via the sign flip inside masked_max_u16 at the end)
      const __m128i flip = _mm_set1_epi16(static_cast<short>(0x8000));
      best = _mm_xor_si128(_mm_and_si128(best, mask), flip);
      for (int r = 1; r < NY; ++r) best = _mm_max_epi16(best, _mm_xor_si128(_mm_and_si128(acc[r], mask), flip));
      if (masked_max_u16(_mm_xor_si128(best, flip), mask) + remaining_after[i] < needed) return false;
    }
  }
  scores.resize(static_cast<size_t>(nx) * NY);
  alignas(16) uint16_t lanes[8];
  for (int r = 0; r < NY; ++r) {
    _mm_store_si128(reinterpret_cast<__m128i*>(lanes), acc[r]);
    std::copy(lanes, lanes + nx, scores.data() + static_cast<size_t>(r) * nx);
  }
  return true;
}

}  // namespace

bool window_scores(const FeatureRef* features, const int* remaining_after, size_t n, long Gw,
                   int cx0, int cy0, int nx, int ny, int needed, std::vector<uint16_t>& scores) {
  // Accumulators: ny rows x ceil(nx / 8) chunks of 8 lanes; lanes past nx collect bytes of the
  // next cells, which are masked out of every maximum and never copied out.
  const long origin = static_cast<long>(cy0) * Gw + cx0;
  if (nx <= 8) switch (ny) {
      case 1: return window_scores_narrow<1>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      case 2: return window_scores_narrow<2>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      case 3: return window_scores_narrow<3>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      case 4: return window_scores_narrow<4>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      case 5: return window_scores_narrow<5>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      case 6: return window_scores_narrow<6>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      case 7: return window_scores_narrow<7>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      case 8: return window_scores_narrow<8>(features, remaining_after, n, Gw, origin, nx, needed, scores);
      default: break;
    }
  const int chunks = (nx + 7) / 8;
  thread_local std::vector<Lanes> acc;
  thread_local std::vector<Lanes> lane_mask;
  acc.assign(static_cast<size_t>(ny) * chunks, Lanes{_mm_setzero_si128()});
  lane_mask.resize(static_cast<size_t>(chunks));
  for (int ch = 0; ch < chunks; ++ch) {
    alignas(16) uint16_t m[8];
    for (int q = 0; q < 8; ++q) m[q] = ch * 8 + q < nx ? 0xFFFF : 0;
    lane_mask[ch].v = _mm_load_si128(reinterpret_cast<const __m128i*>(m));
  }
  const __m128i zero = _mm_setzero_si128();
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* src = features[i].src + origin;
    Lanes* a = acc.data();
    for (int r = 0; r < ny; ++r, src += Gw)
      for (int ch = 0; ch < chunks; ++ch, ++a) {
        const __m128i b = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(src + 8 * ch));
        a->v = _mm_add_epi16(a->v, _mm_unpacklo_epi8(b, zero));
      }
    if (needed >= 0 && (i & 7) == 7 && i + 1 < n) {
      int best = 0;
      for (int r = 0, k = 0; r < ny; ++r)
        for (int ch = 0; ch < chunks; ++ch, ++k) best = std::max(best, masked_max_u16(acc[k].v, lane_mask[ch].v));
      if (best + remaining_after[i] < needed) return false;
    }
  }
  scores.resize(static_cast<size_t>(nx) * ny);
  alignas(16) uint16_t lanes[8];
  for (int r = 0; r < ny; ++r)
    for (int ch = 0; ch < chunks; ++ch) {
      _mm_store_si128(reinterpret_cast<__m128i*>(lanes), acc[static_cast<size_t>(r) * chunks + ch].v);
      const int len = std::min(8, nx - 8 * ch);
      std::copy(lanes, lanes + len, scores.data() + static_cast<size_t>(r) * nx + 8 * ch);
    }
  return true;
}

}  // namespace posemotion::linemod
