#pragma once
// Where the matcher reads each feature of every template set in the linear memories, level by
// level, computed once when a set is added to a detector and kept in one contiguous array in
// the order of the sets. Deriving it per frame (a division and a remainder by T per coordinate
// for every feature of every set) took about a fifth of the matching time at 3000 template
// sets; and since sets are matched in order, the contiguous array streams through the cache
// where per-set allocations cost a cache miss per set and level.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "linemod/types.hpp"

namespace posemotion::linemod {

// One feature at one level: its memory is LinearMemory::memory(label, k), k = (y % T) * T + x % T,
// stored as the index label * T * T + k (< 16 labels * 256); its cell offset is (x / T, y / T).
struct CellRef {
  uint16_t memory;
  uint16_t dx, dy;
  uint8_t modality;   // index into Settings::modalities
  uint8_t max_score;  // the modality's table maximum
};

class FeatureLayouts {
 public:
  // One template set at one level.
  struct Level {
    size_t first = 0;  // its features are features()[first .. first + count)
    uint32_t count = 0;
    uint32_t n_even = 0;        // the first n_even have an even dy (window_scores' order), then the odd
    int max_raw = 0;            // sum of the features' max_score
    int width = 0, height = 0;  // extent of the set's features at this level (Template::width, height)
  };

  // Appends the layout of `set` for the settings (T per level); nothing changes if it throws
  // (std::invalid_argument for a set that does not fit the settings).
  void add(const Settings& s, const TemplateSet& set);
  size_t size() const { return levels_per_set_ ? levels_.size() / levels_per_set_ : 0; }
  const Level& level(size_t set, int l) const { return levels_[set * levels_per_set_ + l]; }
  const CellRef* features(const Level& lv) const { return cells_.data() + lv.first; }

 private:
  size_t levels_per_set_ = 0;
  std::vector<CellRef> cells_;
  std::vector<Level> levels_;
};

}  // namespace posemotion::linemod
