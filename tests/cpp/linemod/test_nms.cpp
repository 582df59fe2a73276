// The grid-indexed greedy NMS must keep exactly the boxes the quadratic definition keeps.
#include <gtest/gtest.h>

#include <random>

#include "linemod/nms.hpp"

namespace lm = posemotion::linemod;

namespace {

std::vector<int> quadratic_nms(const std::vector<lm::NmsBox>& boxes, float thr) {
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
    bool suppressed = false;
    for (int k : kept)
      if (boxes[k].class_index == boxes[i].class_index && lm::box_iou(boxes[k], boxes[i]) > thr) suppressed = true;
    if (!suppressed) kept.push_back(i);
  }
  return kept;
}

TEST(Nms, GridEqualsQuadraticDefinition) {
  std::mt19937 rng(5);
  size_t suppressed = 0;  // the trials must exercise suppression, not only keep everything
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 300);
    const int span = 50 + static_cast<int>(rng() % 1500);
    std::vector<lm::NmsBox> boxes;
    for (int i = 0; i < n; ++i)
      boxes.push_back({static_cast<int>(rng() % span) - 20, static_cast<int>(rng() % span) - 20,
                       static_cast<int>(rng() % 200), static_cast<int>(rng() % 200), static_cast<int>(rng() % 3)});
    for (float thr : {0.0f, 0.1f, 0.5f, 0.9f, 1.0f}) {
      const std::vector<int> want = quadratic_nms(boxes, thr);
      EXPECT_EQ(lm::greedy_nms(boxes, thr), want) << "trial " << trial << " threshold " << thr;
      suppressed += boxes.size() - want.size();
    }
  }
  EXPECT_GT(suppressed, 1000u);
}

TEST(Nms, IouOfKnownBoxes) {
  EXPECT_FLOAT_EQ(lm::box_iou({0, 0, 10, 10, 0}, {5, 0, 10, 10, 0}), 50.0f / 150.0f);
  EXPECT_EQ(lm::box_iou({0, 0, 10, 10, 0}, {10, 0, 10, 10, 0}), 0.0f);  // touching edges
  EXPECT_EQ(lm::box_iou({0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}), 0.0f);
}

}  // namespace
