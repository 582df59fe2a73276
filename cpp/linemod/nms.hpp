#pragma once
// Greedy non-maximum suppression over boxes already sorted best first.
#include <vector>

namespace posemotion::linemod {

struct NmsBox {
  int x, y, width, height;
  int class_index;  // boxes suppress only boxes of the same class
};

// Intersection over union of two boxes (0 when they do not overlap).
float box_iou(const NmsBox& a, const NmsBox& b);

// Indices (ascending) of the boxes kept when every box, in order, is dropped if it overlaps an
// already kept box of its class by IoU > iou_threshold (iou_threshold >= 0). Kept boxes are
// indexed in a coarse grid, so a box is compared only with kept boxes it intersects (a box it
// does not intersect has IoU 0 and cannot suppress it): the same result as comparing with
// every kept box, without the quadratic cost when matches are many.
std::vector<int> greedy_nms(const std::vector<NmsBox>& boxes, float iou_threshold);

}  // namespace posemotion::linemod
