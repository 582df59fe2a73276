// Training of one template set from a masked view (report 3.3.4): crop to the mask's bounding
// box plus a margin first (never reprocess the whole image), quantize every modality on every
// pyramid level, pick scattered features, and record what pose estimation needs.
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "linemod/detector.hpp"
#include "linemod/quantize.hpp"

namespace posemotion::linemod {
namespace {

struct Candidate {
  int x, y, label;
  float strength, angle;
};

// Greedy selection of features at least `distance` apart, relaxing the distance by one pixel
// after every pass over the candidates (sorted strongest first). In parity mode this is
// OpenCV's rule exactly (which may pick a candidate twice once the distance reaches 0);
// otherwise a candidate is never picked twice.
std::vector<Candidate> select_scattered(const std::vector<Candidate>& cands, size_t want, float distance, bool parity) {
  std::vector<Candidate> out;
  std::vector<char> taken(cands.size(), 0);
  if (cands.empty()) return out;
  if (!parity) want = std::min(want, cands.size());
  float d2 = distance * distance;
  size_t i = 0;
  while (out.size() < want) {
    if (parity || !taken[i]) {
      const Candidate& c = cands[i];
      bool keep = true;
      for (size_t j = 0; j < out.size() && keep; ++j) {
        const int dx = c.x - out[j].x, dy = c.y - out[j].y;
        keep = static_cast<float>(dx * dx + dy * dy) >= d2;
      }
      if (keep) {
        out.push_back(c);
        taken[i] = 1;
      }
    }
    if (++i == cands.size()) {
      i = 0;
      distance -= 1.0f;
      if (!parity && distance < 0.0f) distance = 0.0f;
      d2 = distance * distance;
    }
  }
  return out;
}

cv::Mat candidate_region(Modality m, const cv::Mat& mask, bool parity) {
  cv::Mat region;
  if (m == Modality::ColorGradient) {
    if (parity) {  // OpenCV: the mask's contour ring (mask minus its 3x3 erosion)
      cv::Mat eroded;
      cv::erode(mask, eroded, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
      cv::subtract(mask, eroded, region);
    } else {  // the whole silhouette plus one pixel, so edges on either side of it count
      cv::dilate(mask, region, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    }
  } else {  // interior only: depth and colour at the silhouette mix object and background
    cv::erode(mask, region, cv::Mat(), cv::Point(-1, -1), 2, cv::BORDER_REPLICATE);
  }
  return region;
}

}  // namespace

TemplateSet train_template_set(const Settings& s, const std::string& class_id, const Frame& frame,
                               const cv::Mat& mask_in) {
  cv::Mat mask = mask_in != 0;  // CV_8U 0/255
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) throw std::invalid_argument("mask: empty (no non-zero pixel)");
  const int L = static_cast<int>(s.T.size());
  const int align = 1 << (L - 1);
  // 7x7 blur + Sobel + 3x3 vote reach 5 pixels at each level; keep twice that at the coarsest.
  const int margin = 16 * align;
  const int W = frame.rgb.cols, H = frame.rgb.rows;
  const int x0 = (std::max(0, box.x - margin) / align) * align;
  const int y0 = (std::max(0, box.y - margin) / align) * align;
  const int x1 = std::min(W, box.x + box.width + margin), y1 = std::min(H, box.y + box.height + margin);
  const cv::Rect crop(x0, y0, x1 - x0, y1 - y0);

  cv::Mat rgb = frame.rgb(crop).clone(), m = mask(crop).clone(), depth;
  if (!frame.depth.empty()) depth = frame.depth(crop).clone();
  Eigen::Matrix3d K = frame.K ? *frame.K : Eigen::Matrix3d::Identity();
  K(0, 2) -= x0;
  K(1, 2) -= y0;

  const size_t M = s.modalities.size();
  TemplateSet set;
  set.class_id = class_id;
  set.templates.resize(L * M);
  const int required0 = s.min_features > 0 ? s.min_features : s.num_features;
  for (int l = 0; l < L; ++l) {
    if (l > 0) {
      const cv::Size half(rgb.cols / 2, rgb.rows / 2);
      if (half.width < 3 || half.height < 3) throw std::invalid_argument("mask: too small for the pyramid");
      cv::Mat next;
      cv::pyrDown(rgb, next, half);
      rgb = next;
      cv::resize(m, next, half, 0, 0, cv::INTER_NEAREST);
      m = next;
      if (!depth.empty()) {
        cv::resize(depth, next, half, 0, 0, cv::INTER_NEAREST);
        depth = next;
      }
      K.topRows<2>() *= 0.5;
    }
    const size_t want = std::max(1, s.num_features >> l);
    for (size_t mi = 0; mi < M; ++mi) {
      const Modality mod = s.modalities[mi];
      Quantized q;
      if (mod == Modality::ColorGradient) q = quantize_gradients(rgb, s, true);
      else if (mod == Modality::DepthNormal) q = quantize_normals(depth, K(0, 0), K(1, 1), K(0, 2), K(1, 2), s, true);
      else q = quantize_color_names(rgb, s, true);
      const cv::Mat region = candidate_region(mod, m, s.opencv_parity);
      std::vector<Candidate> cands;
      for (int r = 0; r < q.bits.rows; ++r) {
        const uint16_t* b = q.bits.ptr<uint16_t>(r);
        const float* st = q.strength.ptr<float>(r);
        const float* an = q.angle.ptr<float>(r);
        const uint8_t* rg = region.ptr<uint8_t>(r);
        for (int c = 0; c < q.bits.cols; ++c)
          if (rg[c] && b[c] && st[c] > 0.0f) cands.push_back({c, r, __builtin_ctz(b[c]), st[c], an[c]});
      }
      const size_t needed = s.opencv_parity ? want : (l == 0 ? static_cast<size_t>(required0) : 1);
      if (cands.size() < needed)
        throw std::invalid_argument("mask: only " + std::to_string(cands.size()) + " " + modality_name(mod) +
                                    " feature candidates found at pyramid level " + std::to_string(l) + ", " +
                                    std::to_string(needed) +
                                    " required (enlarge the mask, lower "
                                    "strong_threshold or set min_features)");
      std::stable_sort(cands.begin(), cands.end(),
                       [](const Candidate& a, const Candidate& b) { return a.strength > b.strength; });
      // Parity: OpenCV's start distance for candidates on a contour ring (N / n + 1). Default:
      // candidates fill a region, whose spacing for n features is about sqrt(N / n).
      const float distance =
          s.opencv_parity ? static_cast<float>(cands.size() / want + 1)
                          : std::max(1.0f, std::sqrt(static_cast<float>(cands.size()) / static_cast<float>(want)));
      const std::vector<Candidate> chosen = select_scattered(cands, want, distance, s.opencv_parity);
      Template& t = set.templates[l * M + mi];
      t.modality = mod;
      t.level = l;
      for (const Candidate& c : chosen) {
        Feature f;
        f.x = c.x + (x0 >> l);
        f.y = c.y + (y0 >> l);
        f.label = c.label;
        f.angle = c.angle;
        if (!frame.depth.empty())
          f.depth_mm = frame.depth.at<uint16_t>(std::min(H - 1, f.y << l), std::min(W - 1, f.x << l));
        t.features.push_back(f);
      }
    }
  }
  // Express features relative to the top-left of all features (at level-0 scale), aligned to
  // the coarsest level so that every level's offset is exact (OpenCV's cropTemplates).
  int min_x = std::numeric_limits<int>::max(), min_y = min_x, max_x = 0, max_y = 0;
  for (const Template& t : set.templates)
    for (const Feature& f : t.features) {
      min_x = std::min(min_x, f.x << t.level);
      min_y = std::min(min_y, f.y << t.level);
      max_x = std::max(max_x, f.x << t.level);
      max_y = std::max(max_y, f.y << t.level);
    }
  min_x -= min_x % align;
  min_y -= min_y % align;
  for (Template& t : set.templates) {
    t.width = (max_x - min_x) >> t.level;
    t.height = (max_y - min_y) >> t.level;
    for (Feature& f : t.features) {
      f.x -= min_x >> t.level;
      f.y -= min_y >> t.level;
    }
  }
  set.offset_x = min_x;
  set.offset_y = min_y;
  set.width = max_x - min_x;
  set.height = max_y - min_y;
  if (frame.K) {
    set.has_K = true;
    set.K = *frame.K;
  }
  return set;
}

}  // namespace posemotion::linemod
