// Matching on real frames: any image size, borders, threads, NMS, score definition.
#include <algorithm>
#include <random>
#include <set>

#include "linemod/detector.hpp"
#include "lm_test_util.hpp"

using namespace posemotion::linemod;

namespace {

cv::Mat bearing_rgb() { return lmtest::read_rgb(std::string(lmtest::kBearing) + "img0.png"); }

// The bearing housing: a patch with strong edges around the object (found by eye in img0).
cv::Mat object_mask(cv::Size size, double sx = 1.0, double sy = 1.0) {
  return lmtest::ellipse_mask(size, static_cast<int>(320 * sx), static_cast<int>(240 * sy), static_cast<int>(90 * sx),
                              static_cast<int>(80 * sy));
}

}  // namespace

TEST(LinemodMatching, FindsTheTrainedViewAtEveryImageSize) {
  const cv::Mat base = bearing_rgb();
  for (const cv::Size size :
       {cv::Size(640, 480), cv::Size(720, 480), cv::Size(631, 479), cv::Size(1280, 960), cv::Size(1920, 1080)}) {
    cv::Mat rgb;
    cv::resize(base, rgb, size, 0, 0, cv::INTER_LINEAR);
    Detector det;
    const double sx = size.width / 640.0, sy = size.height / 480.0;
    const int id = det.add_template("bearing", Frame{rgb, {}, std::nullopt}, object_mask(size, sx, sy));
    const TemplateSet& ts = det.template_set(id);
    const std::vector<Match> ms = det.match(Frame{rgb, {}, std::nullopt}, 80.0f);
    ASSERT_FALSE(ms.empty()) << size;
    EXPECT_LE(std::abs(ms[0].x - ts.offset_x), 3) << size;
    EXPECT_LE(std::abs(ms[0].y - ts.offset_y), 3) << size;
    EXPECT_GT(ms[0].similarity, 95.0f) << size;
    for (const Match& m : ms) {
      EXPECT_GE(m.x, 0);
      EXPECT_GE(m.y, 0);
      EXPECT_LE(m.x - 2 + m.width, size.width - 1) << "template read outside the image";
      EXPECT_LE(m.y - 2 + m.height, size.height - 1);
    }
  }
}

TEST(LinemodMatching, ObjectAtTheTopLeftBorderIsFound) {
  // OpenCV loses matches near the top/left border (opencv_contrib #1522). Train on the full
  // frame, then crop the query so that the template's corner sits at (dx, dy) near the border.
  const cv::Mat rgb = bearing_rgb();
  Detector det;
  const int id = det.add_template("bearing", Frame{rgb, {}, std::nullopt}, object_mask(rgb.size()));
  const TemplateSet& ts = det.template_set(id);
  for (int d : {0, 1, 3, 6}) {
    const cv::Rect crop(ts.offset_x - d, ts.offset_y - d, 400, 320);
    const cv::Mat q = rgb(crop).clone();
    const std::vector<Match> ms = det.match(Frame{q, {}, std::nullopt}, 85.0f);
    ASSERT_FALSE(ms.empty()) << "object at " << d << " px from the border was lost";
    EXPECT_LE(std::abs(ms[0].x - d), 3);
    EXPECT_LE(std::abs(ms[0].y - d), 3);
  }
}

TEST(LinemodMatching, ScoreDefinitionIsConsistent) {
  const cv::Mat rgb = bearing_rgb();
  Detector det;
  det.add_template("bearing", Frame{rgb, {}, std::nullopt}, object_mask(rgb.size()));
  const cv::Mat other = lmtest::read_rgb("tests/data/lmo_sample/rgb/000003.png");
  det.add_template("lmo", Frame{other, {}, std::nullopt}, lmtest::ellipse_mask(other.size(), 300, 250, 70, 60));
  const Frame f{rgb, {}, std::nullopt};
  const std::vector<Match> ms = det.match(f, 50.0f, {}, false);
  ASSERT_GT(ms.size(), 3u);
  for (size_t i = 0; i < std::min<size_t>(ms.size(), 20); ++i) {
    const Match s = det.similarity(ms[i].template_id, f, ms[i].x, ms[i].y);
    EXPECT_EQ(s.raw, ms[i].raw);
    EXPECT_FLOAT_EQ(s.similarity, ms[i].similarity);
    // percent of the maximum: 8 per gradient feature in the default table
    const int n = static_cast<int>(det.template_set(ms[i].template_id).templates[0].features.size());
    EXPECT_NEAR(ms[i].similarity, 100.0 * ms[i].raw / (8.0 * n), 1e-3);
    EXPECT_GE(ms[i].similarity, 50.0f);
  }
  for (size_t i = 1; i < ms.size(); ++i) EXPECT_GE(ms[i - 1].similarity, ms[i].similarity);
  // class filter
  for (const Match& m : det.match(f, 50.0f, {"lmo"}, false)) EXPECT_EQ(m.class_id, "lmo");
}

TEST(LinemodMatching, TwoThreadsGiveIdenticalMatches) {
  const cv::Mat rgb = bearing_rgb();
  Settings s;
  s.modalities = {Modality::ColorGradient, Modality::ColorNames};
  Detector det(s);
  for (int k = 0; k < 12; ++k)
    det.add_template("patch", Frame{rgb, {}, std::nullopt},
                     lmtest::ellipse_mask(rgb.size(), 150 + 30 * k, 150 + 12 * k, 45, 40));
  const Frame f{rgb, {}, std::nullopt};
  const std::vector<Match> one = det.match(f, 60.0f, {}, false);
  det.set_num_threads(2);
  const std::vector<Match> two = det.match(f, 60.0f, {}, false);
  ASSERT_EQ(one.size(), two.size());
  ASSERT_FALSE(one.empty());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].template_id, two[i].template_id);
    EXPECT_EQ(one[i].x, two[i].x);
    EXPECT_EQ(one[i].y, two[i].y);
    EXPECT_EQ(one[i].raw, two[i].raw);
  }
}

TEST(LinemodMatching, NonMaximumSuppressionRemovesOverlappingMatches) {
  const cv::Mat rgb = bearing_rgb();
  Detector det;
  for (int k = 0; k < 4; ++k)
    det.add_template("bearing", Frame{rgb, {}, std::nullopt},
                     lmtest::ellipse_mask(rgb.size(), 320 + 4 * k, 240, 90, 80));
  const Frame f{rgb, {}, std::nullopt};
  const std::vector<Match> raw = det.match(f, 70.0f, {}, false);
  const std::vector<Match> kept = det.match(f, 70.0f, {}, true);
  EXPECT_LT(kept.size(), raw.size());
  ASSERT_FALSE(kept.empty());
  EXPECT_EQ(kept[0].similarity, raw[0].similarity);
  for (size_t i = 0; i < kept.size(); ++i)
    for (size_t j = i + 1; j < kept.size(); ++j) {
      const Match &a = kept[i], &b = kept[j];
      const int ix = std::max(0, std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x));
      const int iy = std::max(0, std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y));
      const double inter = double(ix) * iy, uni = double(a.width) * a.height + double(b.width) * b.height - inter;
      EXPECT_LE(inter / uni, 0.5 + 1e-9);
    }
}

TEST(LinemodMatching, NoFeatureCapAt63) {
  const cv::Mat rgb = bearing_rgb();
  Settings s;
  s.num_features = 300;
  Detector det(s);
  const int id = det.add_template("bearing", Frame{rgb, {}, std::nullopt}, object_mask(rgb.size()));
  EXPECT_EQ(det.template_set(id).templates[0].features.size(), 300u);
  EXPECT_EQ(det.template_set(id).templates[1].features.size(), 150u);
  const std::vector<Match> ms = det.match(Frame{rgb, {}, std::nullopt}, 90.0f);
  ASSERT_FALSE(ms.empty());
  EXPECT_GT(ms[0].raw, 255) << "scores above the 8-bit range must not wrap";
  EXPECT_GT(ms[0].similarity, 95.0f);
}

TEST(LinemodMatching, TooFewFeaturesIsAClearError) {
  const cv::Mat rgb = bearing_rgb();
  Detector det;
  cv::Mat tiny = lmtest::ellipse_mask(rgb.size(), 20, 20, 3, 3);
  try {
    det.add_template("x", Frame{rgb, {}, std::nullopt}, tiny);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("63 required"), std::string::npos) << e.what();
  }
  Settings s;
  s.min_features = 1;
  Detector lenient(s);
  // Growing masks on the object's edge: some have between 1 and 62 features, accepted now.
  bool short_template = false;
  for (int r = 2; r <= 12 && !short_template; ++r) {
    try {
      const int id =
          lenient.add_template("x", Frame{rgb, {}, std::nullopt}, lmtest::ellipse_mask(rgb.size(), 320, 165, r, r));
      const size_t n = lenient.template_set(id).templates[0].features.size();
      short_template = n >= 1 && n < 63;
    } catch (const std::invalid_argument&) {
      // no feature at all at some level: still refused
    }
  }
  EXPECT_TRUE(short_template);
  EXPECT_THROW(det.add_template("x", Frame{rgb, {}, std::nullopt}, cv::Mat::zeros(rgb.size(), CV_8U)),
               std::invalid_argument);
}

TEST(LinemodMatching, ManyCopiesScoreConsistently) {
  // 150 copies of one textured patch on a black background: hundreds of coarse candidates, so
  // the finer level scores them in one pass over the rows they cover (the band pass over the
  // packed memories) instead of window by window. Every copy must be found, and every score
  // must equal the definition (similarity at the match).
  cv::Mat patch(28, 28, CV_8UC3);
  std::mt19937 rng(9);
  for (int r = 0; r < patch.rows; r += 7)
    for (int c = 0; c < patch.cols; c += 7)
      patch(cv::Rect(c, r, 7, 7)).setTo(cv::Scalar(rng() % 256, rng() % 256, rng() % 256));
  cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<cv::Point> corners;
  for (int y = 10; y + 28 < 470; y += 46)
    for (int x = 10; x + 28 < 630; x += 42) {
      patch.copyTo(rgb(cv::Rect(x, y, 28, 28)));
      corners.push_back({x, y});
    }
  ASSERT_EQ(corners.size(), 150u);
  cv::Mat mask(rgb.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(corners[0].x, corners[0].y, 28, 28)).setTo(255);
  Detector det;
  const int id = det.add_template("patch", Frame{rgb, {}, std::nullopt}, mask);
  const TemplateSet& ts = det.template_set(id);
  const Frame f{rgb, {}, std::nullopt};
  const std::vector<Match> ms = det.match(f, 90.0f, {}, false);
  for (const Match& m : ms) {
    const Match s = det.similarity(m.template_id, f, m.x, m.y);
    ASSERT_EQ(s.raw, m.raw) << "at " << m.x << "," << m.y;
  }
  const std::vector<Match> kept = det.match(f, 90.0f);
  int found = 0;
  for (const cv::Point& p : corners) {
    const int ex = p.x + ts.offset_x - corners[0].x, ey = p.y + ts.offset_y - corners[0].y;
    found += std::any_of(kept.begin(), kept.end(), [&](const Match& m) {
      return std::abs(m.x - ex) <= 2 && std::abs(m.y - ey) <= 2 && m.similarity > 99.0f;
    });
  }
  EXPECT_EQ(found, 150);
  det.set_num_threads(2);
  const std::vector<Match> ms2 = det.match(f, 90.0f, {}, false);
  ASSERT_EQ(ms2.size(), ms.size());
  for (size_t i = 0; i < ms.size(); ++i)
    EXPECT_TRUE(ms2[i].x == ms[i].x && ms2[i].y == ms[i].y && ms2[i].raw == ms[i].raw);
}

TEST(LinemodMatching, PeriodicTextureIsFoundEverywhere) {
  // On a checkerboard the coarse score is one plateau over the whole image. Keeping only the
  // first cell of a plateau (the plain local-maximum rule) found one match; every place of the
  // pattern must be found, each scoring like similarity() there.
  cv::Mat rgb(240, 320, CV_8UC3);
  for (int r = 0; r < rgb.rows; ++r)
    for (int c = 0; c < rgb.cols; ++c) {
      const uint8_t v = static_cast<uint8_t>(((c / 12) + (r / 12)) % 2 == 0 ? 200 : 40);
      rgb.at<cv::Vec3b>(r, c) = cv::Vec3b(v, static_cast<uint8_t>(255 - v), 90);
    }
  Detector det;
  det.add_template("checker", Frame{rgb, {}, std::nullopt}, lmtest::ellipse_mask(rgb.size(), 150, 110, 30, 26));
  const Frame f{rgb, {}, std::nullopt};
  const std::vector<Match> ms = det.match(f, 90.0f);
  ASSERT_FALSE(ms.empty());
  const int w = ms[0].width, h = ms[0].height;
  // the non-overlapping boxes that fit: NMS keeps about one per box area
  const int expect = ((rgb.cols - 1) / w) * ((rgb.rows - 1) / h);
  EXPECT_GE(static_cast<int>(ms.size()), expect) << "boxes of " << w << "x" << h;
  for (const Match& m : ms) {
    EXPECT_GE(m.similarity, 90.0f);
    EXPECT_EQ(det.similarity(m.template_id, f, m.x, m.y).raw, m.raw) << "at " << m.x << "," << m.y;
  }
}
