#pragma once
// Raw template scores over one small window of cells, read straight from the linear memories:
// the fine-level verification of a coarse candidate (TPAMI 2012, sec. 2.5) without touching the
// rest of the image. A feature contributes one 8-byte load per window row (SSE2), so a template
// with few candidates never streams whole linear memories.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace posemotion::linemod {

// One feature of a template at one level: `src` points at the feature's byte in its linear
// memory for cell (0, 0) (memory(label, k) + (f.y / T) * Gw + f.x / T); `max_score` is its
// table maximum.
struct FeatureRef {
  const uint8_t* src;
  int max_score;
};

// Scores of cells [cx0, cx0 + nx) x [cy0, cy0 + ny) (row stride Gw in the memories) into
// `scores` (ny * nx, row-major). Features are added in order; every 8 features the best cell so
// far plus the maxima of the features still to come (`remaining_after[i]` = sum of max_score of
// features i+1..end) is compared with `needed`: below it no cell can reach `needed`, the scan
// stops and returns false (the result of such a window is never used). needed < 0: no early stop.
// Memories must be readable 8 bytes past every window row (LinearMemory pads its storage).
bool window_scores(const FeatureRef* features, const int* remaining_after, size_t n, long Gw,
                   int cx0, int cy0, int nx, int ny, int needed, std::vector<uint16_t>& scores);

}  // namespace posemotion::linemod
