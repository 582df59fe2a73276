// FeatureLayouts: each feature's memory index and cell offset at every level's T, even cell rows
// first (training order kept within each group), the early stop's bound, the extent per level,
// sets appended in order, and sets that do not fit the settings (nothing is appended).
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
  set.templates.resize(4);                                                               // level * 2 + modality
  set.templates[0].features = {feature(12, 7, 3), feature(4, 11, 1), feature(0, 0, 7)};  // dy 1, 2, 0
  set.templates[1].features = {feature(9, 5, 8), feature(23, 14, 2)};                    // dy 1, 2
  set.templates[2].features = {feature(17, 9, 5)};                                       // T = 8: dy 1
  set.templates[3].features = {feature(3, 16, 0)};                                       // dy 2
  set.templates[0].width = 24;
  set.templates[0].height = 15;
  set.templates[2].width = 18;
  set.templates[2].height = 17;
  lm::FeatureLayouts layouts;
  layouts.add(s, set);
  set.templates[0].features.pop_back();
  layouts.add(s, set);
  ASSERT_EQ(layouts.size(), 2u);
  const lm::FeatureLayouts::Level& l0 = layouts.level(0, 0);
  ASSERT_EQ(l0.count, 5u);
  EXPECT_EQ(l0.n_even, 3u);
  EXPECT_EQ(l0.width, 24);
  EXPECT_EQ(l0.height, 15);
  // even dy: (4,11) gradient, (0,0) gradient, (23,14) normal; then odd: (12,7) gradient, (9,5) normal
  const int expect[5][4] = {{1 * 25 + 1 * 5 + 4, 0, 2, 0},
                            {7 * 25, 0, 0, 0},
                            {2 * 25 + 4 * 5 + 3, 4, 2, 1},
                            {3 * 25 + 2 * 5 + 2, 2, 1, 0},
                            {8 * 25 + 0 * 5 + 4, 1, 1, 1}};
  const lm::CellRef* c0 = layouts.features(l0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(c0[i].memory, expect[i][0]) << i;
    EXPECT_EQ(c0[i].dx, expect[i][1]) << i;
    EXPECT_EQ(c0[i].dy, expect[i][2]) << i;
    EXPECT_EQ(c0[i].modality, expect[i][3]) << i;
    EXPECT_EQ(c0[i].max_score, 8) << i;
  }
  EXPECT_EQ(l0.max_raw, 40);
  const lm::FeatureLayouts::Level& l1 = layouts.level(0, 1);
  ASSERT_EQ(l1.count, 2u);
  EXPECT_EQ(l1.n_even, 1u);  // the normal at dy 2 comes first
  EXPECT_EQ(l1.width, 18);
  const lm::CellRef* c1 = layouts.features(l1);
  EXPECT_EQ(c1[0].modality, 1);
  EXPECT_EQ(c1[0].memory, 0 * 64 + 0 * 8 + 3);
  EXPECT_EQ(c1[1].memory, 5 * 64 + 1 * 8 + 1);
  EXPECT_EQ(c1[1].dx, 2);
  // the second set: its own features, after the first set's
  const lm::FeatureLayouts::Level& second = layouts.level(1, 0);
  EXPECT_EQ(second.count, 4u);
  EXPECT_EQ(second.n_even, 2u);
  EXPECT_EQ(second.max_raw, 32);
  EXPECT_GE(second.first, l1.first + l1.count);
  // the parity tables' maxima (4) bound the early stop there
  s.opencv_parity = true;
  lm::FeatureLayouts parity;
  parity.add(s, set);
  EXPECT_EQ(parity.level(0, 0).max_raw, 16);
  // sets that do not fit: nothing appended
  lm::TemplateSet missing = set;
  missing.templates.pop_back();
  EXPECT_THROW(layouts.add(s, missing), std::invalid_argument);
  lm::TemplateSet bad_label = set;
  bad_label.templates[3].features[0].label = 16;
  EXPECT_THROW(layouts.add(s, bad_label), std::invalid_argument);
  EXPECT_EQ(layouts.size(), 2u);
}

}  // namespace
