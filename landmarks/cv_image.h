// Module-private (landmarks/*.cpp only; it exposes cv::Mat): conversions from
// a linear-RGB render to the 8-bit images the OpenCV stages read.
#pragma once

#include <opencv2/core.hpp>

#include "landmarks/pixel_source.h"
#include "render/image.h"

namespace ae {

// 8-bit sRGB BGR (CV_8UC3) of the image rectangle `roi` (clipped by the caller
// to the image), encoded exactly as the PNG writer would.
cv::Mat EncodeBgr8(const Image& image, const cv::Rect& roi);

// Gray 8-bit (CV_8UC1) face-finding image, `factor` (a multiple of 8) times
// smaller than the source: output pixel (x, y) is the mean linear RGB of the
// 4x4 pixel block whose top-left corner is its cell's centre, (f x + f/2,
// f y + f/2), sRGB encoded, then converted with OpenCV's BGR->gray weights.
// Size floor(W/f) x floor(H/f). One block of each f x f cell (a quarter of
// the pixels at f = 8) is what the face pass costs on-demand rendering,
// instead of the whole frame a full box filter reads (issue 14).
cv::Mat CoarseGray8(PixelSource& source, int factor);

// The region of the image the facemark reads around a face box (x, y, w, h):
// x in [x - 0.05w, x + 1.05w), y in [y, y + 1.15h), clipped to the image: it
// holds every landmark of the built-in faces with a margin (the cascade box
// starts at the brows and ends below the chin). Pixels outside it read as 0
// both in training and in fitting. Smaller crops are cheaper: FacemarkKazemi
// copies its input image once per cascade level.
cv::Rect FacemarkCrop(int x, int y, int w, int h, int image_width, int image_height);

// The intensity FacemarkKazemi reads at a pixel of a CV_8UC3 image:
// (B + G + R) / 3 in integer arithmetic.
inline int KazemiIntensity(const cv::Vec3b& bgr) { return (bgr[0] + bgr[1] + bgr[2]) / 3; }

}  // namespace ae
