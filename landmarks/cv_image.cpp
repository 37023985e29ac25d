#include "landmarks/cv_image.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "landmarks/srgb8.h"

namespace ae {

cv::Rect FacemarkCrop(int x, int y, int w, int h, int image_width, int image_height) {
  const int x0 = std::max(0, x - w / 20), y0 = std::max(0, y);
  const int x1 = std::min(image_width, x + (21 * w) / 20),
            y1 = std::min(image_height, y + (23 * h) / 20);
  return cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
}

cv::Mat EncodeBgr8(const Image& image, const cv::Rect& roi) {
  const Srgb8Encoder& enc = Srgb8Encoder::Get();
  cv::Mat out(roi.height, roi.width, CV_8UC3);
  for (int y = 0; y < roi.height; ++y) {
    const float* src =
        image.rgb.data() + (static_cast<size_t>(y + roi.y) * image.width + roi.x) * 3;
    uint8_t* dst = out.ptr<uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      dst[3 * x + 0] = enc(src[3 * x + 2]);
      dst[3 * x + 1] = enc(src[3 * x + 1]);
      dst[3 * x + 2] = enc(src[3 * x + 0]);
    }
  }
  return out;
}

cv::Mat CoarseGray8(PixelSource& source, int factor) {
  const Image& image = source.image();
  const Srgb8Encoder& enc = Srgb8Encoder::Get();
  const int w = image.width / factor, h = image.height / factor, half = factor / 2;
  std::vector<PixelRect> rects;
  rects.reserve(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int x0 = x * factor + half, y0 = y * factor + half;
      rects.push_back({x0, y0, x0 + 4, y0 + 4});
    }
  source.Need(rects.data(), rects.size());
  cv::Mat bgr(h, w, CV_8UC3);
  const float inv = 1.0f / 16.0f;
  for (int y = 0; y < h; ++y) {
    uint8_t* dst = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      float s[3] = {0, 0, 0};
      for (int dy = 0; dy < 4; ++dy) {
        const float* src =
            image.rgb.data() +
            (static_cast<size_t>(y * factor + half + dy) * image.width + x * factor + half) * 3;
        for (int dx = 0; dx < 4; ++dx) {
          s[0] += src[3 * dx];
          s[1] += src[3 * dx + 1];
          s[2] += src[3 * dx + 2];
        }
      }
      dst[3 * x + 0] = enc(s[2] * inv);
      dst[3 * x + 1] = enc(s[1] * inv);
      dst[3 * x + 2] = enc(s[0] * inv);
    }
  }
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

}  // namespace ae
