#pragma once
// Shared helpers of the linemod tests: the repository's real frames.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace lmtest {

inline std::string data(const std::string& rel) { return std::string(POSEMOTION_SOURCE_DIR) + "/" + rel; }

// RGB (posemotion's convention) from a PNG file.
inline cv::Mat read_rgb(const std::string& rel) {
  cv::Mat bgr = cv::imread(data(rel), cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("cannot read " + rel);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}
inline cv::Mat read_gray(const std::string& rel) {
  cv::Mat m = cv::imread(data(rel), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error("cannot read " + rel);
  return m;
}
inline const char* kLinemodDir = "tests/data/linemod_rgbd_frames/";
inline const char* kBearing = "python/posemotion/data/bearing_rgbd/";

// LINEMOD intrinsics (Kinect, 572.4 / 573.6 px).
inline Eigen::Matrix3d linemod_K() {
  Eigen::Matrix3d K;
  K << 572.4114, 0, 325.2611, 0, 573.57043, 242.04899, 0, 0, 1;
  return K;
}

// Elliptic mask centred at (cx, cy).
inline cv::Mat ellipse_mask(cv::Size size, int cx, int cy, int ax, int ay) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  cv::ellipse(m, cv::Point(cx, cy), cv::Size(ax, ay), 0, 0, 360, cv::Scalar(255), cv::FILLED);
  return m;
}

}  // namespace lmtest
