// Slow: OpenCV's stock frontal-face Haar cascade must find the built-in faces
// on renders of random plausible expressions, where the landmarks are.
//
// Detector parameters (documented in assets/README.md): grey image from the
// 8-bit sRGB render, cv::equalizeHist, detectMultiScale(scaleFactor 1.1,
// minNeighbors 3, flags 0, minSize 80x80). A frame passes when exactly one
// face is found and its box overlaps the bounding box of the 100 projected
// landmark anchors with IoU >= 0.5.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "assets/builtin.h"
#include "assets/expression_sampler.h"
#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "render/camera.h"
#include "render/image_io.h"
#include "render/renderer.h"
#include "tests/assets/avatar_test_util.h"

namespace ae {
namespace {

constexpr int kFrames = 200;

double IoU(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  return inter / (a.area() + b.area() - inter);
}

class HaarFaceTest : public ::testing::TestWithParam<std::string> {};

TEST_P(HaarFaceTest, FindsTheFaceOnRandomExpressions) {
  cv::CascadeClassifier cascade;
  ASSERT_TRUE(cascade.load("/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml"))
      << "install opencv-data";
  const Avatar avatar = LoadAvatar(ResolveAvatar(GetParam()));
  const Decoder decoder(avatar);
  RenderOptions options;  // 960x640, 1 spp
  Renderer renderer(avatar, options);
  ASSERT_TRUE(avatar.camera.has_value());
  const CameraModel camera(*avatar.camera, options.width, options.height);
  ExpressionSampler sampler(20210105);
  Frame frame;
  Image image;
  cv::Mat grey(options.height, options.width, CV_8UC1);
  int passed = 0, none = 0, several = 0, misplaced = 0;
  double iou_sum = 0.0, iou_min = 1.0;
  for (int i = 0; i < kFrames; ++i) {
    const std::vector<float> w = sampler.Next();
    decoder.Decode(w.data(), w.size(), &frame);
    renderer.Render(frame, &image);
    for (int p = 0; p < options.width * options.height; ++p) {
      const float* c = &image.rgb[3 * static_cast<size_t>(p)];
      // Rec. 601 luma on the sRGB-encoded values, as cv::cvtColor does.
      grey.data[p] = static_cast<unsigned char>(std::lround(
          0.299 * LinearToSrgb8(c[0]) + 0.587 * LinearToSrgb8(c[1]) + 0.114 * LinearToSrgb8(c[2])));
    }
    cv::Mat eq;
    cv::equalizeHist(grey, eq);
    std::vector<cv::Rect> faces;
    cascade.detectMultiScale(eq, faces, 1.1, 3, 0, cv::Size(80, 80));
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (size_t l = 0; l < avatar.landmarks.size(); ++l) {
      glm::vec2 px;
      ASSERT_TRUE(camera.Project(test::AnchorPosition(avatar, frame, l), &px));
      x0 = std::min<double>(x0, px.x);
      y0 = std::min<double>(y0, px.y);
      x1 = std::max<double>(x1, px.x);
      y1 = std::max<double>(y1, px.y);
    }
    const cv::Rect2d lm_box(x0, y0, x1 - x0, y1 - y0);
    if (faces.empty()) {
      ++none;
    } else if (faces.size() > 1) {
      ++several;
    } else {
      const double iou = IoU(cv::Rect2d(faces[0]), lm_box);
      iou_sum += iou;
      iou_min = std::min(iou_min, iou);
      if (iou >= 0.5)
        ++passed;
      else
        ++misplaced;
    }
  }
  const double rate = passed / static_cast<double>(kFrames);
  std::printf(
      "%s: Haar face found with IoU >= 0.5 on %d/%d renders (%.1f%%); no face %d, "
      "several %d, misplaced %d; IoU of single detections: mean %.3f, min %.3f\n",
      GetParam().c_str(), passed, kFrames, 100.0 * rate, none, several, misplaced,
      passed + misplaced > 0 ? iou_sum / (passed + misplaced) : 0.0, iou_min);
  EXPECT_GE(rate, 0.95);
}

INSTANTIATE_TEST_SUITE_P(Identities, HaarFaceTest, ::testing::Values("amara", "kenji", "lukas"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace ae
