// cv::linemod's YAML layout (opencv_yaml.hpp): lossless round trip, refusals, malformed files,
// and, with opencv_contrib, both directions matched by both libraries on real frames.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "linemod/detector.hpp"
#include "linemod/opencv_yaml.hpp"
#include "lm_test_util.hpp"

#ifdef POSEMOTION_HAVE_CV_LINEMOD
#include <opencv2/rgbd/linemod.hpp>
#endif

using namespace posemotion::linemod;
namespace fs = std::filesystem;

namespace {

Settings parity_settings() {
  Settings s;
  s.opencv_parity = true;
  return s;
}

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("opencv_yaml_" + name);
  fs::remove_all(p);
  return p.string();
}

const std::string kBearingFrame = std::string(lmtest::kBearing) + "img0.png";
const std::string kLmoFrame = "tests/data/lmo_sample/rgb/000003.png";

// Template sets of two classes, interleaved (so global and per-class ids differ), some with a
// pose and K: ellipses over two real frames.
Detector trained(const Settings& s = parity_settings()) {
  Detector det(s);
  const cv::Mat bearing = lmtest::read_rgb(kBearingFrame), lmo = lmtest::read_rgb(kLmoFrame);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topRightCorner<3, 1>() << 0.01, -0.02, 0.7;
  for (int k = 0; k < 3; ++k) {
    T(0, 3) += 0.1;
    det.add_template("bearing", Frame{bearing, {}, lmtest::linemod_K()},
                     lmtest::ellipse_mask(bearing.size(), 260 + 50 * k, 220 + 10 * k, 70, 60), T);
    det.add_template("lmo part", Frame{lmo, {}, std::nullopt},
                     lmtest::ellipse_mask(lmo.size(), 200 + 70 * k, 220 + 15 * k, 55, 45));
  }
  return det;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
}

// Replaces the first occurrence of `from` (which must be there).
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const size_t p = text.find(from);
  EXPECT_NE(p, std::string::npos) << "no '" << from << "' to replace";
  if (p == std::string::npos) return text;
  return text.substr(0, p) + to + text.substr(p + from.size());
}

// Replaces the value of the first `key: value` line.
std::string with_value(const std::string& text, const std::string& key, const std::string& value) {
  const size_t p = text.find(key + ": ");
  EXPECT_NE(p, std::string::npos) << "no '" << key << "' in the file";
  if (p == std::string::npos) return text;
  const size_t b = p + key.size() + 2, e = text.find('\n', b);
  return text.substr(0, b) + value + text.substr(e);
}

// load_opencv must throw std::invalid_argument whose message contains every one of `parts`.
void expect_rejected(const std::string& dir, const std::vector<std::string>& parts) {
  try {
    load_opencv(dir);
    ADD_FAILURE() << "accepted; expected an error with '" << parts.front() << "'";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

}  // namespace

TEST(LinemodOpenCVYaml, RoundTripKeepsEverything) {
  const Detector det = trained();
  const std::string dir = fresh_dir("roundtrip");
  save_opencv(det, dir);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "detector.yml"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "templates_bearing.yml"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "templates_lmo part.yml"));
  const Detector back = load_opencv(dir);
  // Settings, every set (ids, offsets, poses, K, features with angles and depths) bit for bit.
  EXPECT_EQ(back.serialize(), det.serialize());
  EXPECT_TRUE(back.template_set(0).has_pose);
  EXPECT_FALSE(back.template_set(1).has_pose);
  EXPECT_EQ(back.template_set(1).class_id, "lmo part");
  const Frame q{lmtest::read_rgb(kBearingFrame), {}, std::nullopt};
  const std::vector<Match> a = det.match(q, 70.0f, {}, false), b = back.match(q, 70.0f, {}, false);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::tie(a[i].template_id, a[i].x, a[i].y, a[i].raw),
              std::tie(b[i].template_id, b[i].x, b[i].y, b[i].raw));
    EXPECT_EQ(a[i].similarity, b[i].similarity);
  }
}

TEST(LinemodOpenCVYaml, RefusesWhatOpenCVCannotRepresent) {
  const cv::Mat rgb = lmtest::read_rgb(kBearingFrame);
  const cv::Mat mask = lmtest::ellipse_mask(rgb.size(), 320, 240, 90, 80);
  const auto refused = [&](Settings s, const std::string& why) {
    Detector det(s);
    try {
      save_opencv(det, fresh_dir("refused"));
      ADD_FAILURE() << "saved; expected '" << why << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(fs::path(fresh_dir("refused")) / "detector.yml"));
  };
  refused(Settings{}, "parity");
  Settings names = parity_settings();
  names.modalities = {Modality::ColorGradient, Modality::ColorNames};
  refused(names, "color_names");
  Settings normals = parity_settings();
  normals.modalities = {Modality::ColorGradient, Modality::DepthNormal};
  refused(normals, "depth_normal");
  // A class id that cannot be a file name: nothing is written.
  Detector det(parity_settings());
  det.add_template("a/b", Frame{rgb, {}, std::nullopt}, mask);
  const std::string dir = fresh_dir("slash");
  EXPECT_THROW(save_opencv(det, dir), std::invalid_argument);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "detector.yml"));
}

TEST(LinemodOpenCVYaml, MalformedFilesRaiseNamingTheFileAndEntry) {
  const std::string good = fresh_dir("good");
  save_opencv(trained(), good);
  const std::string det_text = read_text(good + "/detector.yml");
  const std::string cls_text = read_text(good + "/templates_bearing.yml");
  const std::string dir = fresh_dir("bad");
  const auto with = [&](const std::string& detector, const std::string& cls) {
    fs::remove_all(dir);
    fs::copy(good, dir);
    write_text(dir + "/detector.yml", detector);
    write_text(dir + "/templates_bearing.yml", cls);
  };
  expect_rejected(dir + "/missing", {"is not a directory", "does not exist"});
  with(det_text, cls_text);
  fs::remove(dir + "/detector.yml");
  expect_rejected(dir, {"detector.yml", "no such file"});
  fs::remove(dir + "/templates_bearing.yml");
  with(det_text, cls_text);
  fs::remove(dir + "/templates_bearing.yml");
  expect_rejected(dir, {"templates_bearing.yml", "no such file"});
  with("pyramid_levels: [1, 2\n  T: }\n", cls_text);
  expect_rejected(dir, {"detector.yml", "not a valid YAML file"});
  with(det_text.substr(0, det_text.size() / 2), cls_text);
  expect_rejected(dir, {"detector.yml"});
  with("", cls_text);
  expect_rejected(dir, {"detector.yml"});
  with(replaced(det_text, "ColorGradient", "Colour"), cls_text);
  expect_rejected(dir, {"detector.yml", "modalities[0]", "unknown modality 'Colour'"});
  with(replaced(det_text, "ColorGradient", "DepthNormal"), cls_text);
  expect_rejected(dir, {"detector.yml", "DepthNormal is not supported"});
  with(replaced(det_text, "pyramid_levels: 2", "pyramid_levels: two"), cls_text);
  expect_rejected(dir, {"detector.yml", "pyramid_levels", "expected an integer"});
  with(replaced(det_text, "pyramid_levels: 2", "pyramid_levels: 3"), cls_text);
  expect_rejected(dir, {"detector.yml", "T: expected 3..3 entries"});
  with(replaced(det_text, "num_features: 63", "num_features: 64"), cls_text);
  expect_rejected(dir, {"detector.yml", "num_features", "out of range"});
  with(replaced(det_text, "T: [ 5, 8 ]", "T: [ 5, 0 ]"), cls_text);
  expect_rejected(dir, {"detector.yml", "T[1]", "out of range"});
  with(replaced(det_text, "version: 1", "version: 7"), cls_text);
  expect_rejected(dir, {"detector.yml", "newer"});
  // Class files.
  with(det_text, "%YAML:1.0\n---\nclass_id: bearing\n");
  expect_rejected(dir, {"templates_bearing.yml", "modalities: missing"});
  with(det_text, replaced(cls_text, "class_id: bearing", "class_id: other"));
  expect_rejected(dir, {"templates_bearing.yml", "'other' differs"});
  with(det_text, replaced(cls_text, "modalities: [ ColorGradient ]", "modalities: [ DepthNormal ]"));
  expect_rejected(dir, {"templates_bearing.yml", "modalities[0]"});
  with(det_text, replaced(cls_text, "template_id: 0", "template_id: 4"));
  expect_rejected(dir, {"templates_bearing.yml", "template_pyramids[0].template_id", "out of range"});
  with(det_text, with_value(cls_text, "width", "-3"));
  expect_rejected(dir, {"templates_bearing.yml", "templates[0].width", "out of range"});
  with(det_text, with_value(cls_text, "pyramid_level", "1"));
  expect_rejected(dir, {"templates_bearing.yml", "templates[0].pyramid_level", "expected 0"});
  // Features: a label beyond OpenCV's 8, a coordinate outside the template, a wrong arity / type.
  const size_t f0 = cls_text.find("- [ ", cls_text.find("features:"));
  const size_t f1 = cls_text.find(" ]", f0);
  const std::string first = cls_text.substr(f0, f1 + 2 - f0);
  with(det_text, replaced(cls_text, first, "- [ 1, 1, 8 ]"));
  expect_rejected(dir, {"templates_bearing.yml", "features[0] label", "8 out of range 0..7"});
  with(det_text, replaced(cls_text, first, "- [ 1, 100000, 3 ]"));
  expect_rejected(dir, {"templates_bearing.yml", "features[0] y", "out of range"});
  with(det_text, replaced(cls_text, first, "- [ -1, 2, 3 ]"));
  expect_rejected(dir, {"templates_bearing.yml", "features[0] x", "out of range"});
  with(det_text, replaced(cls_text, first, "- [ 1, 2 ]"));
  expect_rejected(dir, {"templates_bearing.yml", "features[0]", "expected 3..3 entries"});
  with(det_text, replaced(cls_text, first, "- [ 1.5, 2, 3 ]"));
  expect_rejected(dir, {"templates_bearing.yml", "features[0] x", "expected an integer"});
  with(det_text, replaced(cls_text, first, "- { x: 1 }"));
  expect_rejected(dir, {"templates_bearing.yml", "features[0]", "expected a list"});
  // posemotion's own keys are checked as strictly.
  with(det_text, replaced(cls_text, "T_cam_obj: [ ", "T_cam_obj: [ 2., "));
  expect_rejected(dir, {"templates_bearing.yml", "T_cam_obj"});
  with(det_text, with_value(cls_text, "offset", "[ -4, 0 ]"));
  expect_rejected(dir, {"templates_bearing.yml", "offset[0]", "out of range"});
  // The unchanged files still load (the cases above failed for their own reason).
  with(det_text, cls_text);
  EXPECT_NO_THROW(load_opencv(dir));
}

TEST(LinemodOpenCVYaml, ClassIdsNeedNotBeIdentifiers) {
  const cv::Mat rgb = lmtest::read_rgb(kBearingFrame);
  Detector det(parity_settings());
  const std::vector<std::string> ids = {"42", "a b: c", "[x]", "{y}", "'q\"", "#1", "é"};
  for (size_t k = 0; k < ids.size(); ++k)
    det.add_template(ids[k], Frame{rgb, {}, std::nullopt},
                     lmtest::ellipse_mask(rgb.size(), 200 + 30 * static_cast<int>(k), 240, 70, 60));
  const std::string dir = fresh_dir("ids");
  save_opencv(det, dir);
  EXPECT_EQ(load_opencv(dir).serialize(), det.serialize());
}

#ifdef POSEMOTION_HAVE_CV_LINEMOD
namespace {

cv::Mat to_bgr(const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

// A match as both libraries report it: class, per-class template id, position, similarity.
using Key = std::tuple<std::string, int, int, int, float>;

std::vector<Key> ours(const Detector& det, const cv::Mat& rgb, float threshold) {
  std::vector<Key> out;
  for (const Match& m : det.match(Frame{rgb, {}, std::nullopt}, threshold, {}, false)) {
    int per_class = 0;
    for (int i = 0; i < m.template_id; ++i) per_class += det.template_set(i).class_id == m.class_id;
    out.emplace_back(m.class_id, per_class, m.x, m.y, m.similarity);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Key> theirs(const cv::linemod::Detector& det, const cv::Mat& rgb, float threshold) {
  std::vector<cv::linemod::Match> ms;
  det.match({to_bgr(rgb)}, threshold, ms);
  std::vector<Key> out;
  for (const cv::linemod::Match& m : ms) out.emplace_back(m.class_id, m.template_id, m.x, m.y, m.similarity);
  std::sort(out.begin(), out.end());
  return out;
}

// Every match of both on the real frames, exactly (OpenCV has no NMS: ours without it).
void expect_same_matches(const Detector& pm, const cv::linemod::Detector& cv) {
  size_t compared = 0;
  for (const std::string& frame : {kBearingFrame, kLmoFrame, std::string("tests/data/lmo_sample/rgb/000494.png")}) {
    const cv::Mat rgb = lmtest::read_rgb(frame);
    for (float threshold : {65.0f, 80.0f}) {
      std::vector<Key> a = ours(pm, rgb, threshold), b = theirs(cv, rgb, threshold);
      b.erase(std::unique(b.begin(), b.end()), b.end());
      std::vector<Key> only_a, only_b;
      std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(only_a));
      std::set_difference(b.begin(), b.end(), a.begin(), a.end(), std::back_inserter(only_b));
      EXPECT_EQ(only_a, std::vector<Key>{}) << frame << " threshold " << threshold;
      EXPECT_EQ(only_b, std::vector<Key>{}) << frame << " threshold " << threshold;
      compared += a.size();
    }
  }
  EXPECT_GT(compared, 100u) << "too few matches to be a comparison";
  ::testing::Test::RecordProperty("matches_compared", static_cast<int>(compared));
}

}  // namespace

TEST(LinemodOpenCVYaml, OpenCVReadsOurFilesAndMatchesTheSame) {
  const Detector det = trained();
  const std::string dir = fresh_dir("to_opencv");
  save_opencv(det, dir);
  cv::linemod::Detector cv;
  cv::FileStorage in(dir + "/detector.yml", cv::FileStorage::READ);
  cv.read(in.root());
  cv.readClasses({"bearing", "lmo part"}, dir + "/templates_%s.yml");
  ASSERT_EQ(cv.numTemplates(), det.num_templates());
  EXPECT_EQ(cv.pyramidLevels(), 2);
  EXPECT_EQ(cv.getT(1), 8);
  // The same features, template for template.
  for (int id = 0; id < det.num_templates(); ++id) {
    const TemplateSet& ts = det.template_set(id);
    int per_class = 0;
    for (int i = 0; i < id; ++i) per_class += det.template_set(i).class_id == ts.class_id;
    const std::vector<cv::linemod::Template>& t = cv.getTemplates(ts.class_id, per_class);
    ASSERT_EQ(t.size(), ts.templates.size());
    for (size_t l = 0; l < t.size(); ++l) {
      EXPECT_EQ(t[l].width, ts.templates[l].width);
      EXPECT_EQ(t[l].pyramid_level, ts.templates[l].level);
      ASSERT_EQ(t[l].features.size(), ts.templates[l].features.size());
      for (size_t j = 0; j < t[l].features.size(); ++j)
        EXPECT_EQ(
            std::tie(t[l].features[j].x, t[l].features[j].y, t[l].features[j].label),
            std::tie(ts.templates[l].features[j].x, ts.templates[l].features[j].y, ts.templates[l].features[j].label));
    }
  }
  expect_same_matches(det, cv);
}

TEST(LinemodOpenCVYaml, WeReadOpenCVsFilesAndMatchTheSame) {
  // Trained by OpenCV, written by OpenCV's own Detector::write and writeClasses (its default
  // .yml.gz), read here.
  cv::Ptr<cv::linemod::Detector> cv = cv::linemod::getDefaultLINE();
  const cv::Mat bearing = lmtest::read_rgb(kBearingFrame), lmo = lmtest::read_rgb(kLmoFrame);
  for (int k = 0; k < 3; ++k) {
    ASSERT_GE(cv->addTemplate({to_bgr(bearing)}, "bearing",
                              lmtest::ellipse_mask(bearing.size(), 260 + 50 * k, 220 + 10 * k, 70, 60)),
              0);
    ASSERT_GE(cv->addTemplate({to_bgr(lmo)}, "lmo", lmtest::ellipse_mask(lmo.size(), 200 + 70 * k, 220, 55, 45)), 0);
  }
  const std::string dir = fresh_dir("from_opencv");
  fs::create_directories(dir);
  {
    cv::FileStorage out(dir + "/detector.yml", cv::FileStorage::WRITE);
    cv->write(out);
  }
  cv->writeClasses(dir + "/templates_%s.yml.gz");
  const Detector det = load_opencv(dir);
  EXPECT_TRUE(det.settings().opencv_parity);
  EXPECT_EQ(det.settings().T, (std::vector<int>{5, 8}));
  ASSERT_EQ(det.num_templates(), 6);
  EXPECT_EQ(det.class_ids(), (std::vector<std::string>{"bearing", "lmo"}));  // OpenCV's order
  EXPECT_FALSE(det.template_set(0).has_pose);
  expect_same_matches(det, *cv);
}
#endif
