// Colour-name modality (the report's third modality, section 3.3.3): basic colour names of
// Berlin & Kay (1969). Each pixel gets the name whose prototype is nearest in CIELab.
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "linemod/quantize.hpp"

namespace posemotion::linemod {
namespace {

constexpr int kNames = 11;
const char* const kNameStrings[kNames] = {"black", "gray", "white",  "red",  "orange", "yellow",
                                          "green", "blue", "purple", "pink", "brown"};
// Representative sRGB values of the 11 names (our choice, documented; not measured focal colours).
constexpr unsigned char kPrototypeRGB[kNames][3] = {{20, 20, 20},   {128, 128, 128}, {240, 240, 240}, {200, 30, 35},
                                                    {240, 130, 30}, {240, 220, 40},  {40, 150, 60},   {40, 80, 190},
                                                    {120, 50, 140}, {240, 150, 180}, {120, 75, 40}};
constexpr float kMinChroma = 15.0f;

void srgb_to_lab(double r8, double g8, double b8, double lab[3]) {
  auto lin = [](double c) {
    c /= 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  const double r = lin(r8), g = lin(g8), b = lin(b8);
  const double X = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
  const double Y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  const double Z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
  auto f = [](double t) { return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; };
  lab[0] = 116.0 * f(Y) - 16.0;
  lab[1] = 500.0 * (f(X) - f(Y));
  lab[2] = 200.0 * (f(Y) - f(Z));
}

// Name of every colour at 5 bits per channel (32^3 entries), built once.
struct NameTable {
  std::array<uint8_t, 32 * 32 * 32> label{};
  NameTable() {
    double proto[kNames][3];
    for (int i = 0; i < kNames; ++i)
      srgb_to_lab(kPrototypeRGB[i][0], kPrototypeRGB[i][1], kPrototypeRGB[i][2], proto[i]);
    for (int r = 0; r < 32; ++r)
      for (int g = 0; g < 32; ++g)
        for (int b = 0; b < 32; ++b) {
          double lab[3];
          srgb_to_lab(r * 8 + 4, g * 8 + 4, b * 8 + 4, lab);
          const bool chromatic = std::hypot(lab[1], lab[2]) >= kMinChroma;
          int best = 0;
          double best_d = 1e300;
          for (int i = chromatic ? 3 : 0; i < (chromatic ? kNames : 3); ++i) {
            const double d = chromatic ? std::pow(lab[0] - proto[i][0], 2) + std::pow(lab[1] - proto[i][1], 2) +
                                             std::pow(lab[2] - proto[i][2], 2)
                                       : std::fabs(lab[0] - proto[i][0]);
            if (d < best_d) {
              best_d = d;
              best = i;
            }
          }
          label[(r << 10) | (g << 5) | b] = static_cast<uint8_t>(best);
        }
  }
};

}  // namespace

const char* color_name(int label) { return label >= 0 && label < kNames ? kNameStrings[label] : "?"; }

Quantized quantize_color_names(const cv::Mat& rgb, const Settings& s, bool training, cv::Mat* bits) {
  (void)s;
  CV_Assert(rgb.type() == CV_8UC3);
  static const NameTable table;
  const int H = rgb.rows, W = rgb.cols;
  cv::Mat smoothed;
  cv::blur(rgb, smoothed, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);  // denoise
  Quantized out;
  out.bits = label_image(H, W, bits, false);  // every pixel is written below
  if (training) {
    out.strength = cv::Mat(H, W, CV_32F);
    out.angle = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  }
  for (int r = 0; r < H; ++r) {
    const uint8_t* p = smoothed.ptr<uint8_t>(r);
    uint16_t* o = out.bits.ptr<uint16_t>(r);
    for (int c = 0; c < W; ++c) {
      const int idx = ((p[3 * c] >> 3) << 10) | ((p[3 * c + 1] >> 3) << 5) | (p[3 * c + 2] >> 3);
      const int label = table.label[idx];
      o[c] = static_cast<uint16_t>(1u << label);
      // Chromatic names are the more distinctive features.
      if (training) out.strength.ptr<float>(r)[c] = label >= 3 ? 2.0f : 1.0f;
    }
  }
  return out;
}

}  // namespace posemotion::linemod
