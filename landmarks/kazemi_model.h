// A FacemarkKazemi model file evaluated without cv::face: the same arithmetic
// as cv::face::FacemarkKazemi::fit (OpenCV 4.6), but with the trees in flat
// arrays, nearest landmarks precomputed and intensities read straight from
// the linear render (sRGB-encoded per sampled pixel), so one fit costs well
// under a millisecond instead of ~6 ms. LandmarkDetector uses it when
// DetectorOptions::evaluator is "native"; landmarks_detector_test checks it
// against OpenCV's fit.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "landmarks/detector.h"
#include "landmarks/pixel_source.h"
#include "render/image.h"

namespace ae {

class KazemiModel {
 public:
  // Reads the model; throws ae::Error (kIo / kInput naming the file).
  explicit KazemiModel(const std::string& path);
  ~KazemiModel();
  KazemiModel(const KazemiModel&) = delete;
  KazemiModel& operator=(const KazemiModel&) = delete;

  int points() const;
  // Fits the model in `box` as FacemarkKazemi::fit does on the image crop
  // `crop` (x, y, width, height; pixels outside it read as 0) and writes
  // points() (x, y) pairs in full-image pixels to `xy`.
  // Every pixel it reads is first requested from `source`. `first_level`
  // (optional) receives the intensities the first cascade level read: the
  // sRGB gray values at the model's first-level sample points placed by the
  // mean shape in `box` (0 outside the crop), one per sample.
  void Fit(PixelSource& source, const FaceBox& crop, const FaceBox& box, float* xy,
           std::vector<int>* first_level = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ae
