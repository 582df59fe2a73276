#include "linemod/layout.hpp"

#include <limits>
#include <stdexcept>

#include "linemod/response.hpp"

namespace posemotion::linemod {

std::vector<LevelLayout> make_layout(const Settings& s, const TemplateSet& set) {
  const size_t M = s.modalities.size(), L = s.T.size();
  if (set.templates.size() != L * M)
    throw std::invalid_argument("template set: expected " + std::to_string(L * M) + " templates, got " +
                                std::to_string(set.templates.size()));
  std::vector<LevelLayout> levels(L);
  for (size_t l = 0; l < L; ++l) {
    const int T = s.T[l];
    LevelLayout& out = levels[l];
    for (int odd = 0; odd < 2; ++odd) {
      for (size_t mi = 0; mi < M; ++mi) {
        const int fmax = similarity_table(s.modalities[mi], s.opencv_parity).max_score;
        for (const Feature& f : set.templates[l * M + mi].features) {
          if (f.x < 0 || f.y < 0 || f.x / T > std::numeric_limits<uint16_t>::max() ||
              f.y / T > std::numeric_limits<uint16_t>::max())
            throw std::invalid_argument("template set: feature position out of range");
          if (((f.y / T) & 1) != odd) continue;
          out.features.push_back({static_cast<uint32_t>(f.label * T * T + (f.y % T) * T + f.x % T),
                                  static_cast<uint16_t>(f.x / T), static_cast<uint16_t>(f.y / T),
                                  static_cast<uint8_t>(mi), static_cast<uint8_t>(fmax)});
        }
      }
      if (odd == 0) out.n_even = out.features.size();
    }
    out.remaining_after.resize(out.features.size());
    int rest = 0;
    for (size_t i = out.features.size(); i-- > 0;) {
      out.remaining_after[i] = rest;
      rest += out.features[i].max_score;
    }
    out.max_raw = rest;
  }
  return levels;
}

}  // namespace posemotion::linemod
