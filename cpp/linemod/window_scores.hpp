#pragma once
// Raw template scores over one small window of cells, read straight from the packed linear
// memories (LinearMemory::packed): the fine-level verification of a coarse candidate (TPAMI
// 2012, sec. 2.5) without touching the rest of the image. Bound by memory traffic, not
// arithmetic: with two cell rows per byte, a feature's 7 window rows are 4 loads from 4
// memory rows, and the level-0 memories of gradients + normals at 640x480 take 2.5 MB instead
// of 4.9 MB (about one core's L2).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace posemotion::linemod {

// One feature of a template at one level: `src` points at the feature's cell column in the
// memory row holding its cell row offset dy (memory(label, k) + (dy / 2) * Gw + f.x / T);
// whether dy is odd is told by the feature's place (see n_even). `max_score` is its table maximum.
struct FeatureRef {
  const uint8_t* src;
  int max_score;
};

// Scores of cells [cx0, cx0 + nx) x [cy0, cy0 + ny) (row stride Gw in the memories) into
// `scores` (ny * nx, row-major). The features with an even `dy` come first (`n_even` of them),
// then those with an odd one: in a window the first group then starts on one nibble and the
// second on the other. Every 8 features the best cell so far plus the maxima of the features
// still to come (`max_total` = sum of every feature's max_score, minus those added) is compared
// with `needed`: below it no cell can reach `needed`, the scan stops and returns false (the
// result of such a window is never used; the scores of a window that passes do not depend on
// the order of the features). needed < 0: no early stop.
// Windows of at most 8 x 8 cells take an AVX2 path when the processor has it, others a plain
// loop. Memories must be readable 8 bytes past every window row (LinearMemory pads its storage).
bool window_scores(const FeatureRef* features, size_t n, size_t n_even, int max_total, long Gw, int cx0, int cy0,
                   int nx, int ny, int needed, std::vector<uint16_t>& scores);

}  // namespace posemotion::linemod
