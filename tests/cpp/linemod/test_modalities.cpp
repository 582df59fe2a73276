// Normals, colour names, bad input and online learning.
#include "linemod/detector.hpp"
#include "linemod/quantize.hpp"
#include "lm_test_util.hpp"

using namespace posemotion::linemod;

namespace {
Frame linemod_frame(const std::string& prefix) {
  const std::string dir = lmtest::kLinemodDir;
  return Frame{lmtest::read_rgb(dir + prefix + "_rgb.png"), lmtest::read_gray(dir + prefix + "_dep.png"),
               lmtest::linemod_K()};
}
}  // namespace

TEST(LinemodModalities, NormalsOfATiltedPlaneFallInTheExpectedBins) {
  // Synthetic plane z = 800 + 2 u mm, receding to the right: its normal, oriented towards the
  // camera, is (k, 0, -1), i.e. azimuth bin 0 (pointing to +u) everywhere inside.
  cv::Mat depth(120, 160, CV_16U);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) depth.at<uint16_t>(v, u) = static_cast<uint16_t>(800 + 2 * u);
  Settings s;
  const Quantized q = quantize_normals(depth, 500, 500, 80, 60, s, false);
  int bin0 = 0, labelled = 0;
  for (int v = 2; v < depth.rows - 2; ++v)
    for (int u = 2; u < depth.cols - 2; ++u) {
      const uint16_t b = q.bits.at<uint16_t>(v, u);
      labelled += b != 0;
      bin0 += b == (1u << 0);
    }
  EXPECT_EQ(labelled, (depth.rows - 4) * (depth.cols - 4));
  EXPECT_EQ(bin0, labelled);
  // A fronto-parallel plane is "frontal" (label 8); a depth jump cuts the normals.
  cv::Mat flat(60, 60, CV_16U, cv::Scalar(900));
  flat.colRange(30, 60).setTo(1200);
  const Quantized f = quantize_normals(flat, 500, 500, 30, 30, s, false);
  EXPECT_EQ(f.bits.at<uint16_t>(30, 10), 1u << 8);
  EXPECT_EQ(f.bits.at<uint16_t>(30, 29), 0u) << "normal across a 300 mm jump";
}

TEST(LinemodModalities, ColourNamesOfPrimaryColours) {
  cv::Mat rgb(8, 8 * 6, CV_8UC3);
  const cv::Vec3b colours[6] = {{220, 20, 20},   {20, 160, 40}, {30, 60, 220},
                                {250, 250, 250}, {5, 5, 5},     {250, 230, 30}};
  const char* expected[6] = {"red", "green", "blue", "white", "black", "yellow"};
  for (int i = 0; i < 6; ++i)
    rgb.colRange(8 * i, 8 * i + 8).setTo(cv::Scalar(colours[i][0], colours[i][1], colours[i][2]));
  const Quantized q = quantize_color_names(rgb, Settings{}, false);
  for (int i = 0; i < 6; ++i) {
    const int label = __builtin_ctz(q.bits.at<uint16_t>(4, 8 * i + 4));
    EXPECT_STREQ(color_name(label), expected[i]);
  }
}

TEST(LinemodModalities, AllThreeModalitiesFindTheLinemodObject) {
  Settings s;
  s.modalities = {Modality::ColorGradient, Modality::DepthNormal, Modality::ColorNames};
  s.num_features = 50;
  Detector det(s);
  const Frame train = linemod_frame("train");
  const int id = det.add_template("obj", train, lmtest::read_gray(std::string(lmtest::kLinemodDir) + "train_mask.png"));
  const TemplateSet& ts = det.template_set(id);
  ASSERT_EQ(ts.templates.size(), 6u);
  for (const Feature& f : ts.templates[1].features) EXPECT_GT(f.depth_mm, 0);
  const std::vector<Match> self = det.match(train, 90.0f);
  ASSERT_FALSE(self.empty());
  EXPECT_LE(std::abs(self[0].x - ts.offset_x), 2);
  EXPECT_LE(std::abs(self[0].y - ts.offset_y), 2);
  const std::vector<cv::Mat> q = det.quantize(train);
  ASSERT_EQ(q.size(), 3u);
  EXPECT_GT(cv::countNonZero(q[1]), 1000);
}

TEST(LinemodModalities, BadInputIsRejectedWithTheArgumentName) {
  Settings s;
  s.modalities = {Modality::ColorGradient, Modality::DepthNormal};
  Detector det(s);
  const Frame f = linemod_frame("0000");
  auto message = [&](const Frame& fr, const cv::Mat* mask) -> std::string {
    try {
      if (mask) det.add_template("c", fr, *mask);
      else det.match(fr, 80.0f);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  cv::Mat gray;
  cv::cvtColor(f.rgb, gray, cv::COLOR_RGB2GRAY);
  EXPECT_EQ(message(Frame{gray, f.depth, f.K}, nullptr).rfind("color:", 0), 0u);
  EXPECT_EQ(message(Frame{f.rgb, {}, f.K}, nullptr).rfind("depth:", 0), 0u);
  EXPECT_EQ(message(Frame{f.rgb, f.depth, std::nullopt}, nullptr).rfind("K:", 0), 0u);
  Eigen::Matrix3d badK = *f.K;
  badK(0, 0) = -1;
  EXPECT_EQ(message(Frame{f.rgb, f.depth, badK}, nullptr).rfind("K:", 0), 0u);
  cv::Mat depth8;
  f.depth.convertTo(depth8, CV_8U);
  EXPECT_EQ(message(Frame{f.rgb, depth8, f.K}, nullptr).rfind("depth:", 0), 0u);
  cv::Mat small_mask(100, 100, CV_8U, cv::Scalar(255));
  EXPECT_EQ(message(f, &small_mask).rfind("mask:", 0), 0u);
  Settings bad;
  bad.T = {5, 0};
  EXPECT_THROW(Detector{bad}, std::invalid_argument);
  EXPECT_THROW(modality_from_name("sonar"), std::invalid_argument);
}

TEST(LinemodModalities, OnlineLearningAddsOnlyBetweenTheThresholds) {
  Detector det;
  const cv::Mat rgb = lmtest::read_rgb(std::string(lmtest::kBearing) + "img0.png");
  const Frame f{rgb, {}, std::nullopt};
  const cv::Mat mask = lmtest::ellipse_mask(rgb.size(), 320, 240, 90, 80);
  LearnResult r = det.learn("bearing", f, mask, 60.0f, 90.0f);
  EXPECT_TRUE(r.added);
  EXPECT_EQ(r.reason.rfind("class empty", 0), 0u);
  // The same view again: already represented (about 100 %), not added.
  r = det.learn("bearing", f, mask, 60.0f, 90.0f);
  EXPECT_FALSE(r.added);
  EXPECT_GT(r.best_similarity, 90.0f);
  EXPECT_NE(r.reason.find("above t_high"), std::string::npos) << r.reason;
  // A different part of the image: the class scores low there, below t_low.
  const cv::Mat other = lmtest::ellipse_mask(rgb.size(), 150, 120, 60, 50);
  r = det.learn("bearing", f, other, 99.0f, 100.0f);
  EXPECT_FALSE(r.added);
  EXPECT_NE(r.reason.find("below t_low"), std::string::npos) << r.reason;
  // Rotated view: similar but not the same -> between the thresholds, added.
  cv::Mat rotated, rmask;
  const cv::Mat R = cv::getRotationMatrix2D(cv::Point2f(320, 240), 12.0, 1.0);
  cv::warpAffine(rgb, rotated, R, rgb.size());
  cv::warpAffine(mask, rmask, R, rgb.size(), cv::INTER_NEAREST);
  r = det.learn("bearing", Frame{rotated, {}, std::nullopt}, rmask, 30.0f, 95.0f);
  EXPECT_TRUE(r.added) << r.reason << " " << r.best_similarity;
  EXPECT_EQ(r.template_id, 1);
  EXPECT_EQ(det.num_templates("bearing"), 2);
}
