#pragma once
// Reading and writing images and OpenCV-YAML matrices, with checks and clear errors.
//
// OpenCV's cv::imread returns an empty matrix for every failure (missing file, not an
// image, unsupported codec) and silently converts bit depths unless told not to; these
// wrappers read with IMREAD_UNCHANGED and check what came back, so a depth file read as
// colour (or the other way round) is an error naming the file, never silent garbage.
// Conventions (CONTRIBUTING.md): colour is HxWx3 uint8 RGB, depth HxW uint16 millimetres.
// Every failure throws std::invalid_argument whose message starts with the path.
// IMREAD_UNCHANGED also means no EXIF re-orientation: pixels stay as the sensor stored
// them, which is the frame the camera intrinsics refer to.
#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <string>

namespace posemotion::io {

// An 8-bit image as HxW CV_8UC3 in RGB order (OpenCV's BGR is converted). Grey-scale
// files are replicated to three channels; an alpha channel is dropped. 16-bit or float
// files are rejected (a depth map is not a colour image).
cv::Mat read_color(const std::string& path);

// A single-channel 16-bit depth image (millimetres for the data sets used here) as HxW
// CV_16UC1. 8-bit or multi-channel files are rejected with a message saying so.
cv::Mat read_depth(const std::string& path);

// Writes a PNG (whatever the extension of `path`): HxW CV_8UC3 RGB, HxW CV_8UC1 (grey,
// masks) or HxW CV_16UC1 (depth). Other types, empty images or an unwritable path throw.
void write_png(const std::string& path, const cv::Mat& image);

// A numeric entry `key` of an OpenCV FileStorage file (YAML/XML/JSON): an
// `!!opencv-matrix` (rows x cols), a plain sequence of numbers (returned as 1 x N) or a
// single number (1 x 1). Missing file, missing key, malformed file or a non-numeric entry
// throw. Used for bearing_rgbd/pose0.yml (rotMat, position) and linemod_settings.yml.
Eigen::MatrixXd read_opencv_yaml_matrix(const std::string& path, const std::string& key);

}  // namespace posemotion::io
