#include "linemod/layout.hpp"

#include <limits>
#include <stdexcept>
#include <string>

#include "linemod/response.hpp"

namespace posemotion::linemod {

void FeatureLayouts::add(const Settings& s, const TemplateSet& set) {
  const size_t M = s.modalities.size(), L = s.T.size();
  if (set.templates.size() != L * M)
    throw std::invalid_argument("template set: expected " + std::to_string(L * M) + " templates, got " +
                                std::to_string(set.templates.size()));
  if (levels_per_set_ != 0 && levels_per_set_ != L)
    throw std::invalid_argument("template set: the layouts were made for another number of levels");
  std::vector<CellRef> cells;
  std::vector<Level> levels(L);
  for (size_t l = 0; l < L; ++l) {
    const int T = s.T[l];
    Level& lv = levels[l];
    lv.first = cells_.size() + cells.size();
    lv.width = set.templates[l * M].width;
    lv.height = set.templates[l * M].height;
    for (int odd = 0; odd < 2; ++odd) {
      for (size_t mi = 0; mi < M; ++mi) {
        const int fmax = similarity_table(s.modalities[mi], s.opencv_parity).max_score;
        for (const Feature& f : set.templates[l * M + mi].features) {
          if (f.x < 0 || f.y < 0 || f.x / T > std::numeric_limits<uint16_t>::max() ||
              f.y / T > std::numeric_limits<uint16_t>::max() || f.label < 0 || f.label >= 16)
            throw std::invalid_argument("template set: feature out of range");
          if (((f.y / T) & 1) != odd) continue;
          cells.push_back({static_cast<uint16_t>(f.label * T * T + (f.y % T) * T + f.x % T),
                           static_cast<uint16_t>(f.x / T), static_cast<uint16_t>(f.y / T), static_cast<uint8_t>(mi),
                           static_cast<uint8_t>(fmax)});
          lv.max_raw += fmax;
        }
      }
      if (odd == 0) lv.n_even = static_cast<uint32_t>(cells_.size() + cells.size() - lv.first);
    }
    lv.count = static_cast<uint32_t>(cells_.size() + cells.size() - lv.first);
  }
  const size_t old_cells = cells_.size();
  try {
    cells_.insert(cells_.end(), cells.begin(), cells.end());
    levels_.insert(levels_.end(), levels.begin(), levels.end());
  } catch (...) {
    cells_.resize(old_cells);  // levels_ is unchanged: an insert at the end that throws has no effect
    throw;
  }
  levels_per_set_ = L;
}

}  // namespace posemotion::linemod
