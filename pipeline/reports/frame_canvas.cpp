#include "pipeline/reports/frame_canvas.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cstring>

#include "decoder/error.h"
#include "render/image_io.h"

namespace ae {
namespace {

// LinearToSrgb8 by table: threshold[c] is the smallest positive float that
// encodes to c (c >= 1), found by bisection over float bit patterns, so the
// lookup equals LinearToSrgb8 for every float while costing a binary search.
class Srgb8Table {
 public:
  Srgb8Table() {
    threshold_[0] = 0.0f;
    for (int c = 1; c < 256; ++c) {
      uint32_t lo = 0, hi = 0x3f800000u;  // bit patterns of 0.0f and 1.0f
      while (lo + 1 < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        float v;
        std::memcpy(&v, &mid, sizeof(v));
        if (LinearToSrgb8(v) >= c)
          hi = mid;
        else
          lo = mid;
      }
      std::memcpy(&threshold_[c], &hi, sizeof(float));
    }
  }
  uint8_t operator()(float v) const {
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return 255;
    return static_cast<uint8_t>(std::upper_bound(threshold_.begin() + 1, threshold_.end(), v) -
                                threshold_.begin() - 1);
  }
  static const Srgb8Table& Get() {
    static const Srgb8Table table;
    return table;
  }

 private:
  std::array<float, 256> threshold_{};
};

}  // namespace

Image ScaleLinear(const Image& src, int width, int height) {
  Image out;
  out.width = width;
  out.height = height;
  out.rgb.resize(out.pixel_count() * 3);
  if (width == src.width && height == src.height) {
    out.rgb = src.rgb;
    return out;
  }
  const cv::Mat in(src.height, src.width, CV_32FC3, const_cast<float*>(src.rgb.data()));
  cv::Mat dst(height, width, CV_32FC3, out.rgb.data());
  cv::resize(in, dst, dst.size(), 0, 0, cv::INTER_AREA);
  if (dst.data != reinterpret_cast<uchar*>(out.rgb.data()))
    throw InternalError("ScaleLinear: cv::resize reallocated its output");
  return out;
}

void PutLinear(const Image& image, int x, int y, cv::Mat* canvas) {
  if (x < 0 || y < 0 || x + image.width > canvas->cols || y + image.height > canvas->rows)
    throw InternalError("PutLinear: image outside the canvas");
  const Srgb8Table& enc = Srgb8Table::Get();
  for (int r = 0; r < image.height; ++r) {
    uint8_t* row = canvas->ptr<uint8_t>(y + r) + 3 * x;
    const float* src = image.rgb.data() + static_cast<size_t>(r) * image.width * 3;
    for (int k = 0; k < 3 * image.width; ++k) row[k] = enc(src[k]);
  }
}

cv::Scalar SrgbColor(const float rgb[3]) {
  return cv::Scalar(LinearToSrgb8(rgb[0]), LinearToSrgb8(rgb[1]), LinearToSrgb8(rgb[2]));
}

void DrawText(cv::Mat* canvas, const std::string& text, int x, int y, double scale,
              const cv::Scalar& rgb, int thickness) {
  cv::putText(*canvas, text, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, scale, rgb, thickness,
              cv::LINE_AA);
}

int TextWidth(const std::string& text, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline).width;
}

Image CanvasToLinear(const cv::Mat& canvas) {
  float table[256];
  for (int v = 0; v < 256; ++v) table[v] = Srgb8ToLinear(static_cast<unsigned char>(v));
  Image out;
  out.width = canvas.cols;
  out.height = canvas.rows;
  out.rgb.resize(out.pixel_count() * 3);
  for (int r = 0; r < canvas.rows; ++r) {
    const uint8_t* row = canvas.ptr<uint8_t>(r);
    for (int k = 0; k < 3 * canvas.cols; ++k)
      out.rgb[static_cast<size_t>(r) * canvas.cols * 3 + k] = table[row[k]];
  }
  return out;
}

}  // namespace ae
