// Parity with OpenCV's cv::linemod (opencv_contrib rgbd): same quantized gradient orientations
// and, with the same templates, the same best match.
#include "linemod/detector.hpp"
#include "linemod/quantize.hpp"
#include "lm_test_util.hpp"

#ifdef POSEMOTION_HAVE_CV_LINEMOD
#include <opencv2/rgbd/linemod.hpp>
#include <set>
#include <tuple>

using namespace posemotion::linemod;

namespace {

const std::vector<std::string> kFrames = {std::string(lmtest::kLinemodDir) + "0000_rgb.png",
                                          std::string(lmtest::kLinemodDir) + "train_rgb.png",
                                          std::string(lmtest::kBearing) + "img0.png",
                                          "tests/data/lmo_sample/rgb/000003.png",
                                          "tests/data/lmo_sample/rgb/000494.png",
                                          "tests/data/lmo_sample/rgb/001144.png"};

Settings parity_settings() {
  Settings s;
  s.opencv_parity = true;
  return s;
}

cv::Mat to_bgr(const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

TEST(LinemodParity, QuantizedGradientsEqualOpenCVOnRealFrames) {
  for (const std::string& path : kFrames) {
    const cv::Mat rgb = lmtest::read_rgb(path);
    cv::Ptr<cv::linemod::ColorGradient> cg = cv::makePtr<cv::linemod::ColorGradient>(10.0f, 63, 55.0f);
    cv::Ptr<cv::linemod::QuantizedPyramid> qp = cg->process(to_bgr(rgb), cv::Mat());
    cv::Mat theirs;
    qp->quantize(theirs);
    cv::Mat ours16 = quantize_gradients(rgb, parity_settings(), false).bits, ours;
    ours16.convertTo(ours, CV_8U);
    ASSERT_EQ(theirs.size(), ours.size());
    const int differ = cv::countNonZero(theirs != ours);
    EXPECT_EQ(differ, 0) << path;
    EXPECT_GT(cv::countNonZero(ours), rgb.total() / 200) << path << ": too few labelled pixels to be a test";
    // The default mode bins exactly (no approximate atan): it may differ only at bin boundaries.
    Settings exact;
    cv::Mat ex16 = quantize_gradients(rgb, exact, false).bits, ex;
    ex16.convertTo(ex, CV_8U);
    EXPECT_LT(cv::countNonZero(theirs != ex), static_cast<int>(rgb.total() / 1000)) << path;
  }
}

namespace {

struct Pair {
  cv::Ptr<cv::linemod::Detector> cv;
  Detector ours{parity_settings()};
};

// Same templates in both: ellipse masks over real frames (and the rendered LINEMOD view).
void train_both(Pair& p, const cv::Mat& rgb, const cv::Mat& mask, const std::string& cls) {
  const int a = p.cv->addTemplate({to_bgr(rgb)}, cls, mask);
  int b = -1;
  try {
    b = p.ours.add_template(cls, Frame{rgb, {}, std::nullopt}, mask);
  } catch (const std::invalid_argument&) {
    b = -1;
  }
  ASSERT_EQ(a < 0, b < 0) << "one detector refused a template the other accepted";
  if (a < 0) return;
  // Identical level-0 features (positions relative to the template and labels).
  const std::vector<cv::linemod::Template>& theirs = p.cv->getTemplates(cls, a);
  const TemplateSet& ours = p.ours.template_set(b);
  ASSERT_EQ(theirs[0].features.size(), ours.templates[0].features.size());
  for (size_t i = 0; i < theirs[0].features.size(); ++i) {
    EXPECT_EQ(theirs[0].features[i].x, ours.templates[0].features[i].x);
    EXPECT_EQ(theirs[0].features[i].y, ours.templates[0].features[i].y);
    EXPECT_EQ(theirs[0].features[i].label, ours.templates[0].features[i].label);
  }
  EXPECT_EQ(theirs[0].width, ours.templates[0].width);
}

}  // namespace

TEST(LinemodParity, SameTemplatesGiveTheSameBestMatch) {
  Pair p;
  p.cv = cv::linemod::getDefaultLINE();
  const std::string dir = lmtest::kLinemodDir;
  const cv::Mat train = lmtest::read_rgb(dir + "train_rgb.png");
  train_both(p, train, lmtest::read_gray(dir + "train_mask.png"), "obj");
  // Patches of real frames as further templates (as "object" views).
  const cv::Mat lmo = lmtest::read_rgb("tests/data/lmo_sample/rgb/000003.png");
  const cv::Mat bearing = lmtest::read_rgb(std::string(lmtest::kBearing) + "img0.png");
  for (int k = 0; k < 6; ++k) {
    train_both(p, lmo, lmtest::ellipse_mask(lmo.size(), 160 + 60 * k, 200 + 15 * k, 50, 40), "lmo");
    train_both(p, bearing, lmtest::ellipse_mask(bearing.size(), 200 + 40 * k, 180 + 20 * k, 60, 50), "bearing");
  }
  ASSERT_GE(p.ours.num_templates(), 8);
  const std::vector<std::string> queries = {dir + "0000_rgb.png", "tests/data/lmo_sample/rgb/000003.png",
                                            "tests/data/lmo_sample/rgb/000061.png",
                                            std::string(lmtest::kBearing) + "img0.png"};
  for (const std::string& q : queries) {
    const cv::Mat rgb = lmtest::read_rgb(q);
    for (float threshold : {60.0f, 80.0f}) {
      std::vector<cv::linemod::Match> theirs;
      p.cv->match({to_bgr(rgb)}, threshold, theirs);
      const std::vector<Match> ours = p.ours.match(Frame{rgb, {}, std::nullopt}, threshold, {}, false);
      ASSERT_EQ(theirs.empty(), ours.empty()) << q << " threshold " << threshold;
      if (theirs.empty()) continue;
      const cv::linemod::Match& a = theirs.front();
      const Match& b = ours.front();
      EXPECT_EQ(a.class_id, b.class_id) << q;
      // OpenCV numbers template ids per class; ours are global.
      int per_class = 0;
      for (int i = 0; i < b.template_id; ++i) per_class += p.ours.template_set(i).class_id == b.class_id;
      EXPECT_EQ(a.template_id, per_class) << q;
      EXPECT_LE(std::abs(a.x - b.x), 1) << q;
      EXPECT_LE(std::abs(a.y - b.y), 1) << q;
      EXPECT_NEAR(a.similarity, b.similarity, 1.0) << q;
    }
  }
}

// Every match, not only the best: OpenCV's coarse search also slides templates over positions
// that wrap around the right border into the next cell row, and refines those candidates back
// into the image, so it finds matches near the right border that a search over fully inside
// positions misses. OpenCV has no NMS and may report a match twice: compared as sets.
TEST(LinemodParity, SameTemplatesGiveEveryMatchExactly) {
  Pair p;
  p.cv = cv::linemod::getDefaultLINE();
  const cv::Mat lmo = lmtest::read_rgb("tests/data/lmo_sample/rgb/000003.png");
  const cv::Mat bearing = lmtest::read_rgb(std::string(lmtest::kBearing) + "img0.png");
  for (int k = 0; k < 4; ++k) {
    train_both(p, lmo, lmtest::ellipse_mask(lmo.size(), 160 + 60 * k, 200 + 15 * k, 50, 40), "lmo");
    train_both(p, bearing, lmtest::ellipse_mask(bearing.size(), 200 + 40 * k, 180 + 20 * k, 60, 50), "bearing");
  }
  using Key = std::tuple<std::string, int, int, int, float>;
  size_t compared = 0;
  for (const std::string& q :
       {std::string(lmtest::kBearing) + "img0.png", std::string("tests/data/lmo_sample/rgb/000494.png")}) {
    const cv::Mat rgb = lmtest::read_rgb(q);
    for (float threshold : {65.0f, 80.0f}) {
      std::vector<cv::linemod::Match> theirs;
      p.cv->match({to_bgr(rgb)}, threshold, theirs);
      std::set<Key> a, b;
      for (const cv::linemod::Match& m : theirs) a.emplace(m.class_id, m.template_id, m.x, m.y, m.similarity);
      for (const Match& m : p.ours.match(Frame{rgb, {}, std::nullopt}, threshold, {}, false)) {
        int per_class = 0;
        for (int i = 0; i < m.template_id; ++i) per_class += p.ours.template_set(i).class_id == m.class_id;
        b.emplace(m.class_id, per_class, m.x, m.y, m.similarity);
      }
      EXPECT_EQ(a, b) << q << " threshold " << threshold;
      compared += b.size();
    }
  }
  EXPECT_GT(compared, 100u);
}

#else
TEST(LinemodParity, DISABLED_OpenCVContribNotFound) {}
#endif
