#pragma once
// Where the matcher reads each feature of a template set in the linear memories, level by
// level, computed once when the set is added to a detector. Deriving it per frame (a division
// and a remainder by T per coordinate, for every feature of every set) took about a fifth of
// the matching time at 3000 template sets.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "linemod/types.hpp"

namespace posemotion::linemod {

// One feature at one level: its memory is LinearMemory::memory(label, k), k = (y % T) * T + x % T,
// stored as the index label * T * T + k; its cell offset is (x / T, y / T).
struct CellRef {
  uint32_t memory;
  uint16_t dx, dy;
  uint8_t modality;   // index into Settings::modalities
  uint8_t max_score;  // the modality's table maximum
};

struct LevelLayout {
  // Every modality's features, those with an even dy first (window_scores' order; sums do not
  // depend on the order), in training order within each group.
  std::vector<CellRef> features;
  size_t n_even = 0;
  // remaining_after[i] = sum of max_score of features i+1..end (the early stop's bound).
  std::vector<int> remaining_after;
  int max_raw = 0;  // sum of every feature's max_score
};

// One LevelLayout per pyramid level of the set, for the detector's settings (T per level).
std::vector<LevelLayout> make_layout(const Settings& s, const TemplateSet& set);

}  // namespace posemotion::linemod
