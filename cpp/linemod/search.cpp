// Over 400 lines on purpose: the coarse search, the level refinement and the match output share
// the per-thread preprocessing buffers and the packed-memory layout defined here.
// The LINEMOD search (see search.hpp): preprocessing into linear memories per pyramid level,
// then per template set a full search at the coarsest level and local refinement at the finer
// levels (TPAMI 2012, sec. 2.5; report 3.3.5).
#include "linemod/search.hpp"

#include <algorithm>
#include <emmintrin.h>
#include <opencv2/imgproc.hpp>

#include "linemod/parallel.hpp"
#include "linemod/quantize.hpp"
#include "linemod/window_scores.hpp"

namespace posemotion::linemod::search {
namespace {

int cell_offset(int T) { return (T - 1) / 2; }

struct LevelTemplates {
  const TemplateSet* set;
  int level;
  size_t M;
  const Template& t(size_t mi) const { return set->templates[level * M + mi]; }
  int width() const { return t(0).width; }
  int height() const { return t(0).height; }
};

int max_raw(const Settings& s, const LevelTemplates& lt) {
  int total = 0;
  for (size_t mi = 0; mi < lt.M; ++mi)
    total += static_cast<int>(lt.t(mi).features.size()) * similarity_table(s.modalities[mi], s.opencv_parity).max_score;
  return total;
}

// Largest score of any active modality's table (bounds every byte of the linear memories).
int max_table_score(const Settings& s) {
  int m = 0;
  for (Modality mod : s.modalities) m = std::max(m, similarity_table(mod, s.opencv_parity).max_score);
  return m;
}

int num_features(const LevelTemplates& lt) {
  int n = 0;
  for (size_t mi = 0; mi < lt.M; ++mi) n += static_cast<int>(lt.t(mi).features.size());
  return n;
}

// Number of cell origins c with c*T + extent <= size - 1 (all features inside the image).
int valid_cells(int size, int extent, int T, int grid) {
  if (size - 1 - extent < 0) return 0;
  return std::min(grid, (size - 1 - extent) / T + 1);
}

struct Candidate {
  int x, y;  // reported position at its level (cell origin + offset)
  int raw;
};

// Raw scores of the template at cells [cx0, cx0+nx) x [cy0, cy0+ny) of one level into acc
// (row-major, nx per row). Parity mode reads like OpenCV's similarityLocal (linear index, may
// wrap to the next row) but never outside the memory.
// With needed >= 0 the scan stops early (returns false) once no cell of the window can reach
// `needed` even if every remaining feature scored its maximum: the same result, less work.
bool local_scores(const Prepared& p, const Settings& s, const LevelTemplates& lt, int cx0, int cy0, int nx, int ny,
                  bool parity_reads, int needed, std::vector<uint16_t>& acc) {
  const size_t n = static_cast<size_t>(nx) * ny;
  acc.assign(n, 0);
  int remaining = needed >= 0 ? max_raw(s, lt) : 0;
  int since_check = 0;
  for (size_t mi = 0; mi < lt.M; ++mi) {
    const LinearMemory& lm = p.lm[lt.level][mi];
    const int T = lm.T;
    const long cells = static_cast<long>(lm.cells());
    const int feature_max = similarity_table(s.modalities[mi], s.opencv_parity).max_score;
    for (const Feature& f : lt.t(mi).features) {
      if (needed >= 0) {  // `remaining` = maximum of the features not added yet
        if (++since_check == 8) {
          since_check = 0;
          const int best = *std::max_element(acc.begin(), acc.end());
          if (best + remaining < needed) return false;
        }
        remaining -= feature_max;
      }
      const uint8_t* mem = lm.memory(f.label, (f.y % T) * T + f.x % T);
      for (int r = 0; r < ny; ++r) {
        const long base = static_cast<long>(cy0 + r + f.y / T) * lm.Gw + cx0 + f.x / T;
        if (!parity_reads) {
          uint16_t* a = acc.data() + static_cast<size_t>(r) * nx;
          const uint8_t* src = mem + base;
          for (int c = 0; c < nx; ++c) a[c] = static_cast<uint16_t>(a[c] + src[c]);
        } else {
          for (int c = 0; c < nx; ++c) {
            const long idx = base + c;
            if (idx >= 0 && idx < cells) acc[static_cast<size_t>(r) * nx + c] += mem[idx];
          }
        }
      }
    }
  }
  return true;
}

// Smallest raw score worth verifying at a finer level (default mode; one below the exact
// value so that float rounding can never reject a passing window). Parity mode: -1 (no early stop).
int level_needed(const Settings& s, float threshold, int mx) {
  if (s.opencv_parity) return -1;
  return std::max(0, static_cast<int>(threshold * static_cast<float>(mx) / 100.0f) - 1);
}

// Cells of the band pass worth one window row (8 cells) of window_scores (see match_one).
constexpr size_t kWindowRowCells = 16;

// The level's features as pointers into its packed linear memories, in the layout's order.
void feature_refs(const Prepared& p, int level, const CellRef* cells, size_t n, std::vector<FeatureRef>& refs) {
  refs.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const CellRef& c = cells[i];
    const LinearMemory& lm = p.lm[level][c.modality];
    refs[i] = {lm.memory(c.memory) + static_cast<size_t>(c.dy / 2) * lm.Gw + c.dx, c.max_score};
  }
}

// Bit q set when s[q] >= min_pass, q < 16 (SSE2: unsigned compare via the sign-bit bias).
unsigned cells_reaching(const uint16_t* s, int min_pass) {
  if (min_pass <= 0) return 0xFFFF;  // every score passes
  if (min_pass > 0xFFFF) return 0;
  const __m128i bias = _mm_set1_epi16(static_cast<short>(0x8000));
  const __m128i t = _mm_xor_si128(_mm_set1_epi16(static_cast<short>(min_pass - 1)), bias);
  const __m128i a = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s)), bias);
  const __m128i b = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s + 8)), bias);
  return static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(_mm_cmpgt_epi16(a, t), _mm_cmpgt_epi16(b, t))));
}

// Local maxima among the 16 cells c[0..15] (cells bx .. bx+15 of a row of the coarse score
// map, row stride Gw, ncx valid cells per row), as bit masks: `strict` has bit q when cell q is
// greater than its 3 x 3 neighbours before it in raster order and at least equal to the ones
// after it; `plateau` when it is at least equal to all of them. Neighbours outside the valid
// cells (left of 0, from ncx on, the rows above the first and below the last: has_up,
// has_down) do not count. SSE2, unsigned 16-bit compares via the sign-bit bias.
// c[-Gw-1 .. Gw+16] must be readable.
struct MaxBits {
  unsigned strict, plateau;
};
MaxBits local_max_bits(const uint16_t* c, long Gw, bool has_up, bool has_down, int bx, int ncx) {
  const __m128i bias = _mm_set1_epi16(static_cast<short>(0x8000));
  const __m128i ones = _mm_set1_epi16(-1);
  const auto at = [&](long offset) {
    return _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(c + offset)), bias);
  };
  const auto gt = [](__m128i a, __m128i b) { return _mm_cmpgt_epi16(a, b); };
  const auto ge = [&](__m128i a, __m128i b) { return _mm_xor_si128(_mm_cmpgt_epi16(b, a), ones); };
  __m128i strict[2], plateau[2];
  for (int h = 0; h < 2; ++h) {
    const long o = 8 * h;
    const __m128i cx =
        _mm_add_epi16(_mm_set1_epi16(static_cast<short>(bx + o)), _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7));
    const __m128i no_left = _mm_cmpeq_epi16(cx, _mm_setzero_si128());  // cx == 0
    const __m128i no_right =
        _mm_xor_si128(_mm_cmpgt_epi16(_mm_set1_epi16(static_cast<short>(ncx - 1)), cx), ones);  // cx + 1 >= ncx
    const __m128i v = at(o);
    // after: at least equal for both masks; before: greater (strict) or at least equal (plateau)
    __m128i after = _mm_or_si128(ge(v, at(o + 1)), no_right);
    __m128i before_gt = _mm_or_si128(gt(v, at(o - 1)), no_left);
    __m128i before_ge = _mm_or_si128(ge(v, at(o - 1)), no_left);
    if (has_up) {
      const __m128i ul = at(o - Gw - 1), u = at(o - Gw), ur = at(o - Gw + 1);
      before_gt = _mm_and_si128(before_gt, _mm_and_si128(_mm_or_si128(gt(v, ul), no_left),
                                                         _mm_and_si128(gt(v, u), _mm_or_si128(gt(v, ur), no_right))));
      before_ge = _mm_and_si128(before_ge, _mm_and_si128(_mm_or_si128(ge(v, ul), no_left),
                                                         _mm_and_si128(ge(v, u), _mm_or_si128(ge(v, ur), no_right))));
    }
    if (has_down) {
      after = _mm_and_si128(after, _mm_or_si128(ge(v, at(o + Gw - 1)), no_left));
      after = _mm_and_si128(after, ge(v, at(o + Gw)));
      after = _mm_and_si128(after, _mm_or_si128(ge(v, at(o + Gw + 1)), no_right));
    }
    strict[h] = _mm_and_si128(after, before_gt);
    plateau[h] = _mm_and_si128(after, before_ge);
  }
  return {static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(strict[0], strict[1]))),
          static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(plateau[0], plateau[1])))};
}

// Parity mode's coarse candidates, as OpenCV's similarity() and matchClass() find them: the
// template slides over span_y * W + span_x + 1 consecutive cells of the linear memories (span =
// cells per side minus the template's extent in cells), so in every row but the last it also
// visits the columns where it wraps around into the next cell row; the refinement then clamps
// such candidates back into the image, where they may become matches. Kept: a cell scoring
// above the threshold remapped to [2n, 4n] (strict). Reads past the end of a memory, which
// OpenCV makes outside its buffer, count 0.
void parity_coarse_candidates(const Prepared& p, const Settings& s, const FeatureLayouts::Level& top,
                              const CellRef* cells, float threshold, std::vector<Candidate>& cands,
                              std::vector<uint16_t>& acc) {
  const int L = static_cast<int>(s.T.size());
  const LinearMemory& lm0 = p.lm[L - 1][0];
  const int T = lm0.T;
  const long W = lm0.Gw, H = lm0.Gh;
  const long wf = (top.width - 1) / T + 1, hf = (top.height - 1) / T + 1;
  const long positions = (H - hf) * W + (W - wf) + 1;
  if (positions <= 0) return;
  acc.assign(static_cast<size_t>(positions), 0);
  for (size_t i = 0; i < top.count; ++i) {
    const CellRef& c = cells[i];
    if (c.dx >= W || c.dy >= H) continue;  // OpenCV skips a feature outside the image
    const LinearMemory& lm = p.lm[L - 1][c.modality];
    const uint8_t* mem = lm.memory(c.memory);
    const long base = static_cast<long>(c.dy) * W + c.dx;
    const long n = std::min(positions, static_cast<long>(lm.cells()) - base);
    for (long j = 0; j < n; ++j) acc[j] = static_cast<uint16_t>(acc[j] + mem[base + j]);
  }
  const int n_top = static_cast<int>(top.count);
  const int raw_threshold = static_cast<int>(2 * n_top + (threshold / 100.f) * (2 * n_top) + 0.5f);
  for (long j = 0; j < positions; ++j)
    if (acc[j] > raw_threshold)
      cands.push_back(
          {static_cast<int>(j % W) * T + cell_offset(T), static_cast<int>(j / W) * T + cell_offset(T), acc[j]});
}

// Candidates of one template set at the coarsest level: every valid cell is scored and the
// local maxima reaching the threshold are kept (parity mode: parity_coarse_candidates).
void coarse_candidates(const Prepared& p, const Settings& s, const FeatureLayouts::Level& top, const CellRef* cells,
                       float threshold, std::vector<Candidate>& cands, std::vector<uint16_t>& acc) {
  cands.clear();
  if (s.opencv_parity) return parity_coarse_candidates(p, s, top, cells, threshold, cands, acc);
  const int L = static_cast<int>(s.T.size());
  // Coarsest level: every valid cell.
  const LinearMemory& lm0 = p.lm[L - 1][0];
  const int T = lm0.T;
  const int ncx = valid_cells(p.W[L - 1], top.width, T, lm0.Gw);
  const int ncy = valid_cells(p.H[L - 1], top.height, T, lm0.Gh);
  if (ncx <= 0 || ncy <= 0) return;
  const size_t run = static_cast<size_t>(ncy - 1) * lm0.Gw + ncx;
  // The score map sc = acc + kGuard, with kGuard zero cells before and 2 * kGuard after the
  // run, so that the scan below can read whole 16-cell blocks and their neighbours.
  constexpr size_t kGuard = 16;
  acc.resize(kGuard + run + 2 * kGuard);
  std::fill(acc.begin(), acc.begin() + kGuard, uint16_t{0});
  std::fill(acc.begin() + kGuard + run, acc.end(), uint16_t{0});
  uint16_t* const sc = acc.data() + kGuard;
  thread_local std::vector<const uint8_t*> rows;
  rows.resize(top.count);
  for (size_t i = 0; i < rows.size(); ++i) {
    const CellRef& c = cells[i];
    const LinearMemory& lm = p.lm[L - 1][c.modality];
    rows[i] = lm.memory(c.memory) + static_cast<size_t>(c.dy) * lm.Gw + c.dx;
  }
  accumulate_features(sc, rows.data(), rows.size(), run, max_table_score(s));
  const int max_top = top.max_raw;
  const long Gw = lm0.Gw;
  // The smallest raw score passing `raw * 100 >= threshold * max` (evaluated in float exactly
  // as below), so that rows can be skipped 8 cells at a time by an integer compare.
  const auto passes = [&](int raw) {
    return static_cast<float>(raw) * 100.0f >= threshold * static_cast<float>(max_top);
  };
  int min_pass = std::max(0, static_cast<int>(threshold * static_cast<float>(max_top) / 100.0f) - 2);
  while (min_pass <= max_top && !passes(min_pass)) ++min_pass;
  while (min_pass > 0 && passes(min_pass - 1)) --min_pass;
  // Cells reaching min_pass found 16 at a time (a bit mask per block), and of those the local
  // maxima of the coarse score map (also 16 at a time, local_max_bits): the refinement window
  // of a cell (+-1 coarse cell and more) covers its neighbours' refinements anyway. On a
  // plateau (a maximum equal to a neighbour before it in raster order) a cell is kept unless
  // an equal neighbour before it was kept: a plateau of any size (a periodic texture, a flat
  // score over a uniform region) yields candidates at most 2 cells apart, so no part of it is
  // lost, where keeping only its first cell would drop every match beyond that cell's window.
  thread_local std::vector<uint8_t> kept;  // per cell of this row and the previous one
  kept.assign(2 * static_cast<size_t>(ncx), 0);
  for (int cy = 0; cy < ncy; ++cy) {
    const uint16_t* row = sc + static_cast<size_t>(cy) * Gw;
    uint8_t* kept_here = kept.data() + static_cast<size_t>(cy & 1) * ncx;
    const uint8_t* kept_above = kept.data() + static_cast<size_t>((cy + 1) & 1) * ncx;
    std::fill(kept_here, kept_here + ncx, uint8_t{0});
    for (int bx = 0; bx < ncx; bx += 16) {
      unsigned reach = cells_reaching(row + bx, min_pass);
      if (ncx - bx < 16) reach &= (1u << (ncx - bx)) - 1;
      if (!reach) continue;
      const MaxBits mb = local_max_bits(row + bx, Gw, cy > 0, cy + 1 < ncy, bx, ncx);
      const unsigned strict = reach & mb.strict;
      unsigned bits = reach & mb.plateau;  // strict maxima are plateau maxima too
      while (bits) {
        const int q = __builtin_ctz(bits);
        bits &= bits - 1;
        const int cx = bx + q;
        if (!((strict >> q) & 1)) {
          // an equal neighbour before it (left, or the row above) that was kept covers it
          const uint16_t v = row[cx];
          bool covered = cx > 0 && kept_here[cx - 1] && row[cx - 1] == v;
          if (cy > 0)
            for (int dx = -1; dx <= 1 && !covered; ++dx)
              covered = cx + dx >= 0 && cx + dx < ncx && kept_above[cx + dx] && row[cx + dx - Gw] == v;
          if (covered) continue;
        }
        kept_here[cx] = 1;
        cands.push_back({cx * T + cell_offset(T), cy * T + cell_offset(T), row[cx]});
      }
    }
  }
}

// Search window of a candidate at a finer level, in cells of that level.
struct Window {
  int cx0, cy0, nx, ny;
};

struct LevelScoring {
  int Tl, Gw, n, mx, needed;
};

// Keeps the window's best cell (first in raster order among equal scores) as a candidate if
// it passes the threshold; `local` holds the window's scores (ny x nx, row-major).
bool best_of_window(const Settings& s, const LevelScoring& ls, const Window& w, float threshold,
                    const std::vector<uint16_t>& local, Candidate& out) {
  const bool parity = s.opencv_parity;
  int best = parity ? 0 : -1, br = -1, bc = -1;
  for (int r = 0; r < w.ny; ++r)
    for (int q = 0; q < w.nx; ++q)
      if (local[static_cast<size_t>(r) * w.nx + q] > best) {
        best = local[static_cast<size_t>(r) * w.nx + q];
        br = r;
        bc = q;
      }
  if (br < 0) {
    if (!parity) return false;
    br = bc = -1;  // OpenCV keeps the candidate with score 0 at cell (-1, -1)
    best = 0;
  }
  const bool keep = parity ? (best * 100.f) / (4 * ls.n) >= threshold
                           : static_cast<float>(best) * 100.0f >= threshold * static_cast<float>(ls.mx);
  if (!keep) return false;
  out = {(w.cx0 + bc) * ls.Tl + cell_offset(ls.Tl), (w.cy0 + br) * ls.Tl + cell_offset(ls.Tl), best};
  return true;
}

// Refinement of one template set's candidates from level l + 1 to level l into `refined`.
void refine_level(const Prepared& p, const Settings& s, const TemplateSet& set, const FeatureLayouts::Level& layout,
                  const CellRef* cells, int l, float threshold, const std::vector<Candidate>& cands,
                  std::vector<Candidate>& refined, std::vector<uint16_t>& local) {
  refined.clear();
  const size_t M = s.modalities.size();
  const bool parity = s.opencv_parity;
  LevelTemplates lt{&set, l, M};  // parity mode reads the features themselves (local_scores)
  const LinearMemory& lm = p.lm[l][0];
  const int Tl = lm.T, Tc = s.T[l + 1];
  const int n = static_cast<int>(layout.count), mx = layout.max_raw;
  const int vx = valid_cells(p.W[l], layout.width, Tl, lm.Gw), vy = valid_cells(p.H[l], layout.height, Tl, lm.Gh);
  thread_local std::vector<Window> windows;
  windows.clear();
  const int Rw = (Tc + Tl - 1) / Tl + 1;  // +-Tc/2 coarse = +-Tc pixels here, in cells, rounded up
  for (const Candidate& c : cands) {
    if (parity) {  // OpenCV: 16x16 cells around the upsampled position, clamped 8 cells in
      const int border = 8 * Tl;
      int x = std::max(c.x * 2 + 1, border), y = std::max(c.y * 2 + 1, border);
      x = std::min(x, p.W[l] - layout.width - border);
      y = std::min(y, p.H[l] - layout.height - border);
      windows.push_back({x / Tl - 8, y / Tl - 8, 16, 16});
    } else {
      const int ccx = (2 * c.x) / Tl, ccy = (2 * c.y) / Tl;
      const int cx0 = std::max(0, ccx - Rw), cy0 = std::max(0, ccy - Rw);
      const int nx = std::min(vx, ccx + Rw + 1) - cx0, ny = std::min(vy, ccy + Rw + 1) - cy0;
      if (nx > 0 && ny > 0) windows.push_back({cx0, cy0, nx, ny});
    }
  }
  const LevelScoring ls{Tl, lm.Gw, n, mx, level_needed(s, threshold, mx)};
  // Many candidates: one SIMD pass over the rows their windows cover is cheaper than the
  // windows one by one (same scores either way).
  int ry0 = vy, ry1 = 0;
  for (const Window& w : windows) {
    ry0 = std::min(ry0, w.cy0);
    ry1 = std::max(ry1, w.cy0 + w.ny);
  }
  const size_t band_run = !parity && ry1 > ry0 ? static_cast<size_t>(ry1 - ry0 - 1) * lm.Gw + vx : 0;
  // Cost model (from callgrind counts on the benchmark's templates; see cpp/linemod/README.md):
  // a window row costs one 8-byte load and add per feature, the band one 32-cell AVX2
  // step per feature but it streams whole memories through the cache, so a window row is worth
  // about kWindowRowCells band cells. Either way the scores are the same.
  size_t window_rows = 0;
  for (const Window& w : windows) window_rows += static_cast<size_t>(w.ny) * ((w.nx + 7) / 8);
  const bool use_full = band_run > 0 && window_rows * kWindowRowCells > band_run;
  thread_local std::vector<uint16_t> full;
  thread_local std::vector<const uint8_t*> rows;
  thread_local std::vector<uint8_t> high_nibble;
  if (use_full) {
    full.resize(band_run);
    // Packed memories (every level below the coarsest, default mode): one cell row at a time,
    // since a feature's nibble alternates from row to row; only the vx valid cells of a row
    // are used.
    CV_Assert(lm.packed);
    rows.resize(layout.count);
    high_nibble.resize(layout.count);
    for (int cy = ry0; cy < ry1; ++cy) {
      for (size_t i = 0; i < rows.size(); ++i) {
        const CellRef& c = cells[i];
        const LinearMemory& lmm = p.lm[l][c.modality];
        const int row = cy + c.dy;
        rows[i] = lmm.memory(c.memory) + static_cast<size_t>(row / 2) * lmm.Gw + c.dx;
        high_nibble[i] = static_cast<uint8_t>(row & 1);
      }
      accumulate_nibbles(full.data() + static_cast<size_t>(cy - ry0) * lm.Gw, rows.data(), high_nibble.data(),
                         rows.size(), static_cast<size_t>(vx), max_table_score(s));
    }
  }
  // Default mode, few windows: scores straight from the memories, window by window, with the
  // exact early stop (see window_scores).
  thread_local std::vector<FeatureRef> refs;
  if (!parity && !use_full) feature_refs(p, l, cells, layout.count, refs);
  for (const Window& w : windows) {
    const int cx0 = w.cx0, cy0 = w.cy0, nx = w.nx, ny = w.ny;
    if (!parity && !use_full) {
      if (!window_scores(refs.data(), refs.size(), layout.n_even, layout.max_raw, lm.Gw, cx0, cy0, nx, ny, ls.needed,
                         local))
        continue;
    } else if (use_full) {
      local.resize(static_cast<size_t>(nx) * ny);
      for (int r = 0; r < ny; ++r)
        for (int q = 0; q < nx; ++q)
          local[static_cast<size_t>(r) * nx + q] = full[static_cast<size_t>(cy0 - ry0 + r) * lm.Gw + cx0 + q];
    } else if (!local_scores(p, s, lt, cx0, cy0, nx, ny, parity, parity ? -1 : ls.needed, local)) {
      continue;  // cannot reach the threshold anywhere in the window
    }
    Candidate c;
    if (best_of_window(s, ls, w, threshold, local, c)) refined.push_back(c);
  }
}

void emit_hits(const Settings& s, const FeatureLayouts::Level& finest, int template_id,
               const std::vector<Candidate>& cands, std::vector<Hit>& out) {
  const int n0 = static_cast<int>(finest.count), max0 = finest.max_raw;
  for (const Candidate& c : cands) {
    const float similarity =
        s.opencv_parity ? (c.raw * 100.f) / (4 * n0) : 100.0f * static_cast<float>(c.raw) / static_cast<float>(max0);
    out.push_back({similarity, template_id, c.x, c.y, c.raw});
  }
}

}  // namespace

void prepare(Prepared& p, const Frame& frame, const Settings& s, int levels) {
  p.W.clear();
  p.H.clear();
  p.lm.resize(levels);
  p.rgb.resize(levels);
  p.depth.resize(levels);
  p.bits.resize(levels);
  p.spread.resize(levels);
  cv::Mat rgb = frame.rgb, depth = frame.depth;
  Eigen::Matrix3d K = frame.K ? *frame.K : Eigen::Matrix3d::Identity();
  for (int l = 0; l < levels; ++l) {
    if (l > 0) {
      const cv::Size half(rgb.cols / 2, rgb.rows / 2);
      cv::pyrDown(rgb, p.rgb[l], half);
      rgb = p.rgb[l];
      if (!depth.empty()) {
        cv::resize(depth, p.depth[l], half, 0, 0, cv::INTER_NEAREST);
        depth = p.depth[l];
      }
      K.topRows<2>() *= 0.5;
    }
    p.W.push_back(rgb.cols);
    p.H.push_back(rgb.rows);
    std::vector<LinearMemory>& per_modality = p.lm[l];
    per_modality.resize(s.modalities.size());
    const int T = s.T[l];
    const int M = static_cast<int>(s.modalities.size());
    // Several modalities: one thread each; one modality: its rows are split instead.
    Settings inner = s;
    if (M > 1) inner.num_threads = 1;
    p.bits[l].resize(M);
    p.spread[l].resize(M);
    parallel_for(M, s.num_threads, 1, [&](int mi) {
      const Modality mod = s.modalities[mi];
      cv::Mat* bits = &p.bits[l][mi];
      Quantized q;
      if (mod == Modality::ColorGradient) q = quantize_gradients(rgb, inner, false, bits);
      else if (mod == Modality::DepthNormal)
        q = quantize_normals(depth, K(0, 0), K(1, 1), K(0, 2), K(1, 2), inner, false, bits);
      else q = quantize_color_names(rgb, inner, false, bits);
      cv::Mat& spread = p.spread[l][mi];
      spread_labels(q.bits, T, spread);
      // Levels below the coarsest are read only window by window (refinement) and by
      // similarity(): packed two scores per byte (see LinearMemory). Parity mode keeps
      // OpenCV's byte layout for its wrapping reads.
      const bool packed = !s.opencv_parity && l + 1 < levels;
      linearize(spread, similarity_table(mod, s.opencv_parity), T, inner.num_threads, per_modality[mi], packed);
    });
  }
}

Prepared& thread_prepared() {
  static thread_local Prepared cache;
  return cache;
}

// One template set: coarse candidates, then level by level to level 0. (Verifying all sets'
// windows sorted by position, so that windows at the same place run one after another, was
// tried: 1.5x slower; a set's windows share its 63 memories, which is the better locality.)
void match_one(const Prepared& p, const Settings& s, const TemplateSet& set, const FeatureLayouts& layouts,
               int template_id, float threshold, std::vector<Hit>& out, std::vector<uint16_t>& acc) {
  thread_local std::vector<Candidate> cands, refined;
  thread_local std::vector<uint16_t> local;
  const int L = static_cast<int>(s.T.size());
  const FeatureLayouts::Level& top = layouts.level(template_id, L - 1);
  coarse_candidates(p, s, top, layouts.features(top), threshold, cands, acc);
  for (int l = L - 2; l >= 0 && !cands.empty(); --l) {
    const FeatureLayouts::Level& lv = layouts.level(template_id, l);
    refine_level(p, s, set, lv, layouts.features(lv), l, threshold, cands, refined, local);
    cands.swap(refined);
  }
  emit_hits(s, layouts.level(template_id, 0), template_id, cands, out);
}

bool better(const Hit& a, const Hit& b) {
  if (a.similarity != b.similarity) return a.similarity > b.similarity;
  if (a.template_id != b.template_id) return a.template_id < b.template_id;
  if (a.y != b.y) return a.y < b.y;
  return a.x < b.x;
}

Score score_at(const Prepared& p, const Settings& s, const TemplateSet& set, int x, int y) {
  const size_t M = s.modalities.size();
  LevelTemplates lt{&set, 0, M};
  const int off = cell_offset(s.T[0]);
  int raw = 0;
  for (size_t mi = 0; mi < M; ++mi)
    for (const Feature& f : lt.t(mi).features) {
      const int px = x - off + f.x, py = y - off + f.y;
      if (px < p.W[0] && py < p.H[0]) raw += p.lm[0][mi].at(f.label, px, py);
    }
  const float similarity = s.opencv_parity ? (raw * 100.f) / (4 * num_features(lt))
                                           : 100.0f * static_cast<float>(raw) / static_cast<float>(max_raw(s, lt));
  return {raw, similarity};
}

}  // namespace posemotion::linemod::search
