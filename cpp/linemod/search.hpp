#pragma once
// The LINEMOD search of Detector::match and Detector::similarity (TPAMI 2012, sec. 2.5;
// report 3.3.5): preprocessing of a frame into linear memories per pyramid level, then per
// template set a full search at the coarsest level and local refinement at the finer
// levels. Internal to the linemod component (detector.cpp is its one user).
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "linemod/detector.hpp"
#include "linemod/response.hpp"

namespace posemotion::linemod::search {

// Linear memories of every modality on every pyramid level of one frame.
struct Prepared {
  std::vector<int> W, H;                      // image size per level
  std::vector<std::vector<LinearMemory>> lm;  // [level][modality]
  // Buffers reused from frame to frame: the pyramid images of the levels above 0, the labels
  // and their spread images per level and modality.
  std::vector<cv::Mat> rgb, depth;
  std::vector<std::vector<cv::Mat>> bits, spread;
};

// Fills p, reusing its buffers (callers keep one Prepared per thread between frames).
void prepare(Prepared& p, const Frame& frame, const Settings& s, int levels);

// One Prepared per calling thread, reused from frame to frame.
Prepared& thread_prepared();

// A match before NMS: what sorting and suppression need (the Match is built for the kept ones).
struct Hit {
  float similarity;
  int template_id, x, y, raw;
};

// One template set (id template_id, its layouts in `layouts`): appends its hits reaching
// `threshold` (percent) to out; acc is the caller's (per-thread) score buffer.
void match_one(const Prepared& p, const Settings& s, const TemplateSet& set, const FeatureLayouts& layouts,
               int template_id, float threshold, std::vector<Hit>& out, std::vector<uint16_t>& acc);

// Best first: similarity, then template id, then position (a total order on distinct hits).
bool better(const Hit& a, const Hit& b);

// Raw score and similarity (percent) of one template set placed at (x, y) on level 0 of p.
struct Score {
  int raw;
  float similarity;
};
Score score_at(const Prepared& p, const Settings& s, const TemplateSet& set, int x, int y);

}  // namespace posemotion::linemod::search
