// Module-private (pipeline/*.cpp only; it exposes cv::Mat): 8-bit sRGB
// canvases the video and worst-frames jobs compose their pictures on. A canvas
// is a CV_8UC3 cv::Mat in R, G, B byte order (what ffmpeg's rgb24 reads), so
// OpenCV colours are cv::Scalar(r, g, b).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

#include "render/image.h"

namespace ae {

// A linear-RGB render resampled to `width` x `height` by area averaging
// (cv::resize INTER_AREA on the linear floats: for an integer factor f, each
// output pixel is the mean of an f x f block). AOVs are not carried over.
Image ScaleLinear(const Image& src, int width, int height);

// Writes `image` (linear RGB) into `canvas` with its top-left corner at (x, y),
// each channel encoded exactly as render/image_io.h LinearToSrgb8 does. The
// image must fit inside the canvas.
void PutLinear(const Image& image, int x, int y, cv::Mat* canvas);

// 8-bit sRGB colour of a linear-RGB triple (LinearToSrgb8 per channel).
cv::Scalar SrgbColor(const float rgb[3]);

// Anti-aliased FONT_HERSHEY_SIMPLEX text with its baseline starting at (x, y).
void DrawText(cv::Mat* canvas, const std::string& text, int x, int y, double scale,
              const cv::Scalar& rgb, int thickness = 1);
// Width in pixels DrawText gives `text`.
int TextWidth(const std::string& text, double scale, int thickness = 1);

// The canvas as a linear-RGB Image (Srgb8ToLinear per byte), so WritePng
// writes back the same bytes.
Image CanvasToLinear(const cv::Mat& canvas);

}  // namespace ae
