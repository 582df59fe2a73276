#include "linemod/nms.hpp"

#include <algorithm>

namespace posemotion::linemod {

float box_iou(const NmsBox& a, const NmsBox& b) {
  const int ix = std::max(0, std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x));
  const int iy = std::max(0, std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y));
  const double inter = static_cast<double>(ix) * iy;
  const double uni = static_cast<double>(a.width) * a.height + static_cast<double>(b.width) * b.height - inter;
  return uni > 0 ? static_cast<float>(inter / uni) : 0.0f;
}

std::vector<int> greedy_nms(const std::vector<NmsBox>& boxes, float iou_threshold) {
  std::vector<int> kept;
  if (boxes.empty()) return kept;
  int x0 = boxes[0].x, y0 = boxes[0].y, x1 = x0, y1 = y0;
  for (const NmsBox& b : boxes) {
    x0 = std::min(x0, b.x);
    y0 = std::min(y0, b.y);
    x1 = std::max(x1, b.x + std::max(0, b.width));
    y1 = std::max(y1, b.y + std::max(0, b.height));
  }
  constexpr int kCell = 32;  // pixels per grid cell
  const int gw = (x1 - x0) / kCell + 1, gh = (y1 - y0) / kCell + 1;
  std::vector<std::vector<int>> grid(static_cast<size_t>(gw) * gh);  // kept boxes touching each cell
  // Grid cells covered by a box, half-open extent [x, x + width): empty boxes touch no cell
  // (they intersect nothing, so they neither suppress nor are suppressed).
  const auto cells = [&](const NmsBox& b, int& cx0, int& cy0, int& cx1, int& cy1) {
    if (b.width <= 0 || b.height <= 0) return false;
    cx0 = (b.x - x0) / kCell;
    cy0 = (b.y - y0) / kCell;
    cx1 = (b.x + b.width - 1 - x0) / kCell;
    cy1 = (b.y + b.height - 1 - y0) / kCell;
    return true;
  };
  for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
    const NmsBox& b = boxes[i];
    int cx0, cy0, cx1, cy1;
    if (!cells(b, cx0, cy0, cx1, cy1)) {  // IoU 0 with every box: kept, suppresses nothing
      kept.push_back(i);
      continue;
    }
    bool suppressed = false;
    for (int cy = cy0; cy <= cy1 && !suppressed; ++cy)
      for (int cx = cx0; cx <= cx1 && !suppressed; ++cx)
        for (int k : grid[static_cast<size_t>(cy) * gw + cx])
          if (boxes[k].class_index == b.class_index && box_iou(boxes[k], b) > iou_threshold) {
            suppressed = true;
            break;
          }
    if (suppressed) continue;
    kept.push_back(i);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) grid[static_cast<size_t>(cy) * gw + cx].push_back(i);
  }
  return kept;
}

}  // namespace posemotion::linemod
