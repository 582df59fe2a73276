// make_layout: each feature's memory index and cell offset at every level's T, even cell rows
// first (training order kept within each group), the early stop's bounds, and a set whose
// template count does not fit the settings.
#include <gtest/gtest.h>

#include "linemod/layout.hpp"
#include "linemod/response.hpp"

namespace lm = posemotion::linemod;

namespace {

lm::Feature feature(int x, int y, int label) {
  lm::Feature f;
  f.x = x;
  f.y = y;
  f.label = label;
  return f;
}

TEST(Layout, CellsOrderAndBounds) {
  lm::Settings s;
  s.modalities = {lm::Modality::ColorGradient, lm::Modality::DepthNormal};
  s.T = {5, 8};
  lm::TemplateSet set;
  set.templates.resize(4);  // level * 2 + modality
  set.templates[0].features = {feature(12, 7, 3), feature(4, 11, 1), feature(0, 0, 7)};  // dy 1, 2, 0
  set.templates[1].features = {feature(9, 5, 8), feature(23, 14, 2)};                    // dy 1, 2
  set.templates[2].features = {feature(17, 9, 5)};                                       // T = 8: dy 1
  set.templates[3].features = {feature(3, 16, 0)};                                       // dy 2
  const std::vector<lm::LevelLayout> layout = lm::make_layout(s, set);
  ASSERT_EQ(layout.size(), 2u);
  const lm::LevelLayout& l0 = layout[0];
  ASSERT_EQ(l0.features.size(), 5u);
  EXPECT_EQ(l0.n_even, 3u);
  // even dy: (4,11) gradient, (0,0) gradient, (23,14) normal; then odd: (12,7) gradient, (9,5) normal
  const int expect[5][4] = {{1 * 25 + 1 * 5 + 4, 0, 2, 0}, {7 * 25, 0, 0, 0}, {2 * 25 + 4 * 5 + 3, 4, 2, 1},
                            {3 * 25 + 2 * 5 + 2, 2, 1, 0}, {8 * 25 + 0 * 5 + 4, 1, 1, 1}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(static_cast<int>(l0.features[i].memory), expect[i][0]) << i;
    EXPECT_EQ(l0.features[i].dx, expect[i][1]) << i;
    EXPECT_EQ(l0.features[i].dy, expect[i][2]) << i;
    EXPECT_EQ(l0.features[i].modality, expect[i][3]) << i;
    EXPECT_EQ(l0.features[i].max_score, 8) << i;
  }
  EXPECT_EQ(l0.max_raw, 40);
  EXPECT_EQ(l0.remaining_after, (std::vector<int>{32, 24, 16, 8, 0}));
  const lm::LevelLayout& l1 = layout[1];
  ASSERT_EQ(l1.features.size(), 2u);
  EXPECT_EQ(l1.n_even, 1u);  // the normal at dy 2 comes first
  EXPECT_EQ(l1.features[0].modality, 1);
  EXPECT_EQ(static_cast<int>(l1.features[0].memory), 0 * 64 + 0 * 8 + 3);
  EXPECT_EQ(static_cast<int>(l1.features[1].memory), 5 * 64 + 1 * 8 + 1);
  EXPECT_EQ(l1.features[1].dx, 2);
  // the parity tables' maxima (4) bound the early stop there
  s.opencv_parity = true;
  EXPECT_EQ(lm::make_layout(s, set)[0].max_raw, 20);
  set.templates.pop_back();
  EXPECT_THROW(lm::make_layout(s, set), std::invalid_argument);
}

}  // namespace
