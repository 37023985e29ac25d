// Module-private (pipeline/*.cpp only): landmarks of single rendered frames,
// by the image detector or the oracle, the way `score` measures them, for the
// jobs that draw landmarks (video, worst-frames).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "decoder/avatar.h"
#include "decoder/frame.h"
#include "landmarks/detector.h"
#include "landmarks/scheme.h"
#include "landmarks/shape_model.h"
#include "metrics/frame_record.h"
#include "render/image.h"
#include "render/renderer.h"

namespace ae {

// The metric regions of a scheme (what score_job computes records over).
// Throws ae::Error(kInput) when a region has no landmarks.
LandmarkRegions MetricRegionsOf(const LandmarkScheme& scheme);

// What a detector needs, loaded once and shared read-only.
struct LandmarkMethod {
  bool image = false;  // image detector (else the oracle)
  bool refine = true;  // Ceres refinement after the image detector
  DetectorOptions detector;
  ShapeModel shape_model;
  RefineOptions refine_options;
};

// `detector` is "image" or "oracle"; `model` empty = DefaultLandmarkModelPath().
// Loads the model once to check its point count against the scheme. Throws
// ae::Error (kIo missing model, kInput wrong point count).
LandmarkMethod MakeLandmarkMethod(const std::string& detector, const std::string& model,
                                  bool refine, const LandmarkScheme& scheme);

// One thread's landmarker (the image detector is not thread-safe).
class FrameLandmarker {
 public:
  explicit FrameLandmarker(const LandmarkMethod& method);
  // True when the image detector needs the frame's pixels (Renderer::Render);
  // the oracle only needs Renderer::Update.
  bool needs_pixels() const { return detector_ != nullptr; }
  // Landmarks of `frame`, which `renderer` last rendered (or updated) into
  // `image`: L (x, y) pixels into `xy`, L visibility flags into `vis`. False
  // when the image detector found no face (then NaN points, visibility 0).
  bool Run(const Avatar& avatar, const Frame& frame, const Renderer& renderer, const Image& image,
           int points, float* xy, uint8_t* vis);

 private:
  const LandmarkMethod& method_;
  std::unique_ptr<LandmarkDetector> detector_;
};

}  // namespace ae
