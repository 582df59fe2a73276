// Image and OpenCV-YAML reading: real files from the repository's test data, round trips
// through write_png, and every documented failure (missing, corrupt, wrong bit depth).
#include "io/image_io.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

namespace fs = std::filesystem;
using posemotion::io::read_color;
using posemotion::io::read_depth;
using posemotion::io::read_opencv_yaml_matrix;
using posemotion::io::write_png;

namespace {

std::string source_dir() {
  const char* env = std::getenv("POSEMOTION_SOURCE_DIR");
  return env ? env : POSEMOTION_SOURCE_DIR;
}
std::string data(const std::string& relative) { return source_dir() + "/" + relative; }
const std::string kLmoRgb = "tests/data/lmo_sample/rgb/000003.png";
const std::string kDepth = "tests/data/linemod_rgbd_frames/0000_dep.png";
const std::string kBearing = "python/posemotion/data/bearing_rgbd/";

// A temporary directory removed at the end of each test.
class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("posemotion_image_io_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string tmp(const std::string& name) const { return (dir_ / name).string(); }
  void write_text(const std::string& path, const std::string& text) const { std::ofstream(path) << text; }
  fs::path dir_;
};

// Expects std::invalid_argument whose message contains `fragment`.
template <typename F>
void expect_error(F&& f, const std::string& fragment) {
  try {
    f();
    FAIL() << "no exception; expected one containing '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

TEST_F(ImageIo, ReadColorReturnsRgbOfTheRealFrame) {
  const cv::Mat rgb = read_color(data(kLmoRgb));
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.rows, 480);
  EXPECT_EQ(rgb.cols, 640);
  const cv::Mat bgr = cv::imread(data(kLmoRgb), cv::IMREAD_COLOR);
  for (int r = 0; r < rgb.rows; r += 37)
    for (int c = 0; c < rgb.cols; c += 41) {
      const auto a = rgb.at<cv::Vec3b>(r, c), b = bgr.at<cv::Vec3b>(r, c);
      ASSERT_EQ(a[0], b[2]);
      ASSERT_EQ(a[1], b[1]);
      ASSERT_EQ(a[2], b[0]);
    }
}

TEST_F(ImageIo, ColorRoundTripKeepsChannelOrder) {
  cv::Mat rgb(4, 5, CV_8UC3, cv::Scalar(0, 0, 0));
  rgb.at<cv::Vec3b>(1, 2) = cv::Vec3b(255, 10, 20);  // red in RGB
  write_png(tmp("red.png"), rgb);
  // OpenCV's own reader sees BGR: the red value must be in its last channel.
  const cv::Mat bgr = cv::imread(tmp("red.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(bgr.at<cv::Vec3b>(1, 2), cv::Vec3b(20, 10, 255));
  const cv::Mat back = read_color(tmp("red.png"));
  EXPECT_EQ(cv::norm(back, rgb, cv::NORM_INF), 0.0);
}

TEST_F(ImageIo, GreyAndAlphaFilesBecomeRgb) {
  cv::Mat grey(3, 3, CV_8UC1, cv::Scalar(77));
  write_png(tmp("grey.png"), grey);
  const cv::Mat rgb = read_color(tmp("grey.png"));
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(2, 2), cv::Vec3b(77, 77, 77));
  cv::Mat bgra(2, 2, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  cv::imwrite(tmp("alpha.png"), bgra);
  EXPECT_EQ(read_color(tmp("alpha.png")).at<cv::Vec3b>(0, 0), cv::Vec3b(3, 2, 1));
}

TEST_F(ImageIo, ReadDepthReturnsUint16Millimetres) {
  const cv::Mat depth = read_depth(data(kDepth));
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.cols, 640);
  EXPECT_EQ(depth.rows, 480);
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi);
  EXPECT_GT(hi, 300.0);  // a table-top scene: hundreds of millimetres
  EXPECT_LT(hi, 10000.0);
  const cv::Mat bearing = read_depth(data(kBearing + "depth0.png"));
  EXPECT_EQ(bearing.type(), CV_16UC1);
}

TEST_F(ImageIo, DepthRoundTripIsExact) {
  cv::Mat depth(6, 7, CV_16UC1);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) depth.at<uint16_t>(r, c) = static_cast<uint16_t>(r * 9000 + c * 17);
  write_png(tmp("d.png"), depth);
  EXPECT_EQ(cv::norm(read_depth(tmp("d.png")), depth, cv::NORM_INF), 0.0);
}

TEST_F(ImageIo, WrongBitDepthIsRejectedWithAHint) {
  expect_error([&] { read_depth(data(kLmoRgb)); }, "use read_color");
  cv::Mat grey8(3, 3, CV_8UC1, cv::Scalar(5));
  write_png(tmp("grey8.png"), grey8);
  expect_error([&] { read_depth(tmp("grey8.png")); }, "8-bit");
  expect_error([&] { read_color(data(kDepth)); }, "use read_depth");
}

TEST_F(ImageIo, MissingAndCorruptFilesNameThePath) {
  expect_error([&] { read_color(tmp("absent.png")); }, "absent.png: no such file");
  expect_error([&] { read_depth(tmp("absent.png")); }, "no such file");
  expect_error([&] { read_color(dir_.string()); }, "is a directory, not a file");
  write_text(tmp("text.png"), "this is not a PNG");
  expect_error([&] { read_color(tmp("text.png")); }, "not an image");
  // A truncated PNG: the header is right, the data is missing.
  std::ifstream in(data(kLmoRgb), std::ios::binary);
  std::string bytes(200, '\0');
  in.read(&bytes[0], 200);
  std::ofstream(tmp("truncated.png"), std::ios::binary) << bytes;
  expect_error([&] { read_color(tmp("truncated.png")); }, "truncated.png: corrupt PNG file");
  expect_error([&] { read_color(""); }, "empty file name");
}

TEST_F(ImageIo, WritePngRejectsBadImagesAndPaths) {
  expect_error([&] { write_png(tmp("e.png"), cv::Mat()); }, "image: empty");
  expect_error([&] { write_png(tmp("f.png"), cv::Mat(2, 2, CV_32FC1, cv::Scalar(1))); }, "float32");
  expect_error([&] { write_png(tmp("g.png"), cv::Mat(2, 2, CV_16UC3, cv::Scalar(1))); }, "uint16");
  expect_error([&] { write_png(tmp("no_such_dir/x.png"), cv::Mat(2, 2, CV_8UC1, cv::Scalar(1))); },
               "cannot open for writing");
}

TEST_F(ImageIo, YamlMatrixScalarAndSequenceFromTheBearingFiles) {
  const Eigen::MatrixXd R = read_opencv_yaml_matrix(data(kBearing + "pose0.yml"), "rotMat");
  ASSERT_EQ(R.rows(), 3);
  ASSERT_EQ(R.cols(), 3);
  EXPECT_DOUBLE_EQ(R(0, 0), 6.5663456916809082e-02);
  EXPECT_DOUBLE_EQ(R(1, 0), -6.4684629440307617e-01);  // row-major data
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-6);
  const Eigen::MatrixXd p = read_opencv_yaml_matrix(data(kBearing + "pose0.yml"), "position");
  ASSERT_EQ(p.rows(), 1);
  ASSERT_EQ(p.cols(), 3);
  EXPECT_DOUBLE_EQ(p(0, 2), 6.1265930523587429e+02);
  const std::string settings = data(kBearing + "linemod_settings.yml");
  EXPECT_DOUBLE_EQ(read_opencv_yaml_matrix(settings, "camera fx")(0, 0), 1044.87);
  EXPECT_DOUBLE_EQ(read_opencv_yaml_matrix(settings, "camera cy")(0, 0), 240.0);
  const Eigen::MatrixXd dist = read_opencv_yaml_matrix(settings, "distortion parameters");
  ASSERT_EQ(dist.cols(), 5);
  EXPECT_DOUBLE_EQ(dist(0, 1), 2.0942424424199252e-01);
}

TEST_F(ImageIo, YamlErrorsNameFileAndKey) {
  const std::string pose = data(kBearing + "pose0.yml");
  expect_error([&] { read_opencv_yaml_matrix(pose, "translation"); }, "no entry 'translation'");
  expect_error([&] { read_opencv_yaml_matrix(tmp("absent.yml"), "a"); }, "no such file");
  expect_error([&] { read_opencv_yaml_matrix(data(kBearing + "linemod_settings.yml"), "model folder"); },
               "not numeric");
  write_text(tmp("bad.yml"), "%YAML:1.0\n---\na: [1, 2\nb: {{{\n");
  expect_error([&] { read_opencv_yaml_matrix(tmp("bad.yml"), "a"); }, "bad.yml");
  write_text(tmp("mixed.yml"), "%YAML:1.0\n---\na: [1, x, 3]\n");
  expect_error([&] { read_opencv_yaml_matrix(tmp("mixed.yml"), "a"); }, "non-numeric element at index 1");
}
