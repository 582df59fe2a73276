#include "io/image_io.hpp"

#include "io/file_bytes.hpp"
#include "io/image_check.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace posemotion::io {
namespace {

std::string describe(const cv::Mat& m) {
  const char* depth_names[] = {"uint8", "int8", "uint16", "int16", "int32", "float32", "float64", "float16"};
  return std::to_string(m.rows) + "x" + std::to_string(m.cols) + "x" + std::to_string(m.channels()) + " " +
         depth_names[m.depth()];
}

cv::Mat read_unchanged(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  check_encoded_image(bytes, path);
  cv::Mat image;
  try {
    const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
    image = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": cannot decode image (" + e.msg + ")");
  }
  if (image.empty()) throw std::invalid_argument(path + ": not an image OpenCV can decode (corrupt or unknown format)");
  return image;
}

}  // namespace

cv::Mat read_color(const std::string& path) {
  const cv::Mat raw = read_unchanged(path);
  if (raw.depth() != CV_8U)
    throw std::invalid_argument(path + ": expected an 8-bit colour image, got " + describe(raw) +
                                " (a 16-bit file is a depth map: use read_depth)");
  cv::Mat rgb;
  switch (raw.channels()) {
    case 1: cv::cvtColor(raw, rgb, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(raw, rgb, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(raw, rgb, cv::COLOR_BGRA2RGB); break;
    default: throw std::invalid_argument(path + ": expected 1, 3 or 4 channels, got " + describe(raw));
  }
  return rgb;
}

cv::Mat read_depth(const std::string& path) {
  const cv::Mat raw = read_unchanged(path);
  if (raw.channels() != 1)
    throw std::invalid_argument(path + ": expected a single-channel 16-bit depth image, got " + describe(raw) +
                                " (a colour image is not a depth map: use read_color)");
  if (raw.depth() != CV_16U)
    throw std::invalid_argument(path + ": expected 16-bit depth (uint16 millimetres), got " + describe(raw) +
                                (raw.depth() == CV_8U ? " (8-bit files cannot hold millimetre depth)" : ""));
  return raw;
}

void write_png(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("image: empty image, nothing to write to " + path);
  if (image.dims != 2) throw std::invalid_argument("image: expected a 2-D image");
  cv::Mat to_encode;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, to_encode, cv::COLOR_RGB2BGR);  // imencode expects BGR
  } else if (image.type() == CV_8UC1 || image.type() == CV_16UC1) {
    to_encode = image;
  } else {
    throw std::invalid_argument("image: expected HxWx3 uint8 (RGB), HxW uint8 or HxW uint16, got " + describe(image));
  }
  std::vector<unsigned char> bytes;
  bool encoded = false;
  try {
    encoded = cv::imencode(".png", to_encode, bytes);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": PNG encoding failed (" + e.msg + ")");
  }
  if (!encoded) throw std::invalid_argument(path + ": PNG encoding failed");
  write_file_atomically(path, reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

Eigen::MatrixXd read_opencv_yaml_matrix(const std::string& path, const std::string& key) {
  require_readable_file(path);
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw std::invalid_argument(path + ": not an OpenCV FileStorage file (YAML/XML/JSON)");
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(path + ": malformed OpenCV FileStorage file (" + e.msg + ")");
  }
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw std::invalid_argument(path + ": no entry '" + key + "'");

  if (node.isInt() || node.isReal()) {
    Eigen::MatrixXd scalar(1, 1);
    scalar(0, 0) = node.real();
    return scalar;
  }
  if (node.isSeq()) {
    Eigen::MatrixXd row(1, static_cast<Eigen::Index>(node.size()));
    Eigen::Index i = 0;
    for (const cv::FileNode& item : node) {
      if (!(item.isInt() || item.isReal()))
        throw std::invalid_argument(path + ": entry '" + key + "' has a non-numeric element at index " +
                                    std::to_string(i));
      row(0, i++) = item.real();
    }
    if (row.size() == 0) throw std::invalid_argument(path + ": entry '" + key + "' is an empty sequence");
    return row;
  }
  if (node.isMap() && !node["rows"].empty() && !node["data"].empty()) {
    cv::Mat m;
    try {
      node >> m;
    } catch (const cv::Exception& e) {
      throw std::invalid_argument(path + ": entry '" + key + "' is a malformed opencv-matrix (" + e.msg + ")");
    }
    if (m.empty() || m.dims != 2 || m.channels() != 1)
      throw std::invalid_argument(path + ": entry '" + key + "' is not a non-empty single-channel 2-D matrix");
    cv::Mat as_double;
    m.convertTo(as_double, CV_64F);
    Eigen::MatrixXd out(as_double.rows, as_double.cols);
    for (int r = 0; r < as_double.rows; ++r)
      for (int c = 0; c < as_double.cols; ++c) out(r, c) = as_double.at<double>(r, c);
    return out;
  }
  throw std::invalid_argument(path + ": entry '" + key + "' is not numeric (expected a number, a sequence " +
                              "of numbers or an opencv-matrix)");
}

}  // namespace posemotion::io
