// Image landmarks: the landmark tracker of the paper's protocol, run on the
// rendered pixels alone. An OpenCV Haar cascade finds the face on a coarse
// image of one 4x4 block per 8x8 cell; an OpenCV FacemarkKazemi model (an ensemble of regression
// trees, trained by landmarks/kazemi_trainer.h on our 100-point scheme) fits
// the landmarks inside the face box. Optional Ceres refinement:
// landmarks/shape_refiner.h.
//
// Not thread-safe: use one detector per thread (OpenCV's cascade and facemark
// objects keep state). Results do not depend on OpenCV's thread count.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "landmarks/pixel_source.h"
#include "render/image.h"

namespace ae {

// A face box in image pixels (integer corners, as the cascade reports them).
struct FaceBox {
  int x = 0, y = 0, width = 0, height = 0;
};

struct FaceFinderOptions {
  std::string cascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";
  // The cascade runs on a (W/downscale x H/downscale) image of one 4x4 block
  // per cell (landmarks/cv_image.h CoarseGray8): 8 or 16.
  int downscale = 8;
  double scale_factor = 1.15;  // cascade pyramid step
  int min_neighbors = 3;
  // Face box side as a fraction of the image height: faces outside this range
  // are not searched (the avatar camera frames the head; this bounds the cost).
  float min_face = 0.5f;
  float max_face = 0.9f;

  // Empty when valid, else one line naming the field.
  std::string Validate() const;
};

// Haar face finding on a linear-RGB Image (8-bit sRGB encoded internally, as a
// PNG of the render would be).
class FaceFinder {
 public:
  // Throws ae::Error(kIo) when the cascade cannot be loaded, kUsage on bad options.
  explicit FaceFinder(const FaceFinderOptions& options);
  ~FaceFinder();
  FaceFinder(const FaceFinder&) = delete;
  FaceFinder& operator=(const FaceFinder&) = delete;

  // The largest face (ties: the topmost, then leftmost), in full-image pixels;
  // false when none is found.
  bool Find(const Image& image, FaceBox* box);
  bool Find(PixelSource& source, FaceBox* box);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A second-stage FacemarkKazemi model for one part of the face (e.g. the
// mouth): it refits `indices` in PartBox of the first stage's points.
struct PartModel {
  std::string model;
  std::vector<int> indices;  // landmark indices, in the part model's point order
};

// The square box a part model works in: centred on the points' centroid, side
// 1.5 x their larger extent + 8 px (integer corners). False for no points or
// non-finite ones. Training and fitting both use it.
bool PartBox(const float* xy, const std::vector<int>& indices, FaceBox* box);

struct DetectorOptions {
  std::string model;             // FacemarkKazemi model file (required)
  std::vector<PartModel> parts;  // optional second stage, applied in order
  // Optional last stage: CNN part models (landmarks/cnn_part.h), applied in
  // order after `parts`, each refining its points from patches around them.
  std::vector<PartModel> cnn_parts;
  FaceFinderOptions face;
  // 1: one facemark fit in the cascade's box. 2: a second fit in the box that
  // best places the model's mean shape on the first fit's points (square box,
  // least squares), which removes most of the cascade box jitter. 2 by
  // default: with the mix-trained model it lowers eyes 1.02 -> 0.88 px and
  // jaw 1.68 -> 1.54 px on the plausible bench (landmarks/README.md).
  int passes = 2;
  // How the FacemarkKazemi models are evaluated: "native" runs the model
  // with landmarks/kazemi_model.h (the arithmetic of OpenCV 4.6's fit; same
  // points to 1e-3 px in landmarks_detector_test and the same bench table, at
  // ~1/10 of the cost); "opencv" calls cv::face::FacemarkKazemi::fit.
  std::string evaluator = "native";
  // Tracking (LandmarkDetector::Track): a tracked fit is kept when the box
  // that best places the mean shape on its points lies within this fraction
  // of the side of the box it was fitted in (each corner coordinate and the
  // side); else the frame is detected from scratch. In (0, 1].
  float track_tolerance = 0.1f;
  // Tracking: a tracked fit is kept only when the intensities its first
  // cascade level read (sample points placed by the box alone) correlate at
  // least this much (Pearson) with the previous frame's: the face is still
  // where the state puts it. "native" evaluator only (the "opencv" one
  // keeps the box test alone). In [-1, 1].
  float track_min_correlation = 0.5f;
  std::string Validate() const;
};

// The longest track the pipeline accepts (--track-interval): a range that
// starts inside a track first landmarks at most this many frames minus one.
constexpr int kMaxTrackInterval = 256;
// "" when `interval` is a valid --track-interval, else the one-line error.
std::string TrackIntervalProblem(int interval);

// What one frame of a sequence hands the next when the detector tracks
// (LandmarkDetector::Track). Empty: no face to track from.
struct TrackState {
  // The face model's points after its passes (before the part and CNN
  // models replace some), points() (x, y) pairs in image pixels.
  std::vector<float> face_xy;
  // The intensities the face model's first cascade level read in the fit
  // that gave face_xy (DetectorOptions::track_min_correlation).
  std::vector<int> appearance;
  void Reset() { face_xy.clear(), appearance.clear(); }
};

// Per-frame cost of the last Detect, milliseconds (wall clock, one thread).
struct DetectorTimings {
  double face_ms = 0;     // downscale + sRGB encode + cascade
  double convert_ms = 0;  // sRGB encoding of the crops for the facemark ("opencv" only)
  double fit_ms = 0;      // facemark fits (all stages)
  double cnn_ms = 0;      // CNN part models (crop + network)
};

class LandmarkDetector {
 public:
  // Loads the model; throws ae::Error (kIo missing file, kInput bad model).
  explicit LandmarkDetector(const DetectorOptions& options);
  ~LandmarkDetector();
  LandmarkDetector(const LandmarkDetector&) = delete;
  LandmarkDetector& operator=(const LandmarkDetector&) = delete;

  // Detects the landmarks of one image: `xy` receives points() (x, y) pairs in
  // image pixels (render/image.h coordinates). Returns false, leaving `xy`
  // untouched, when no face is found. `box` (optional) receives the face box.
  bool Detect(const Image& image, float* xy, FaceBox* box = nullptr);
  // The same, reading only the pixels it states to `source` (bit-identical
  // to Detect on the full image whose pixels the source gives).
  bool Detect(PixelSource& source, float* xy, FaceBox* box = nullptr);
  // Tracking from the previous frame (issue 14): with a non-empty `state`
  // the face pass and the first facemark pass are skipped, and the face
  // model is fitted once in the box that best places its mean shape on
  // state->face_xy (the box the second pass uses, here from the previous
  // frame). A fit whose first-level intensities correlate with the state's
  // below DetectorOptions::track_min_correlation, a fit outside
  // track_tolerance of that box, or an empty state, is a Detect from scratch.
  // The part and CNN models run as in Detect. `state` is then this frame's
  // (empty when no face is found). Reads only the pixels it states to
  // `source`, like Detect.
  bool Track(PixelSource& source, TrackState* state, float* xy, FaceBox* box = nullptr);
  // Whether the last Track kept its tracked fit (false after Detect).
  bool last_tracked() const;

  int points() const;
  // "haar+kazemi", "haar+kazemi+parts" with part models, then "+cnn" with
  // CNN part models (the detector id written to sidecars).
  std::string id() const;
  // FNV-1a 64-bit hash of the model file, 16 hex digits (then "+HASH" per
  // part model, then per CNN part model: its ONNX file's, "." its JSON's).
  const std::string& model_hash() const;
  const DetectorTimings& last_timings() const;

 private:
  // The face pass and the face model's passes; false when no face is found.
  // `first_level`: the last face-model fit's first-level intensities.
  bool FitFace(PixelSource& source, float* xy, FaceBox* box, std::vector<int>* first_level);
  // The part models, then the CNN part models, on the face model's points.
  void FitParts(PixelSource& source, float* xy);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// FNV-1a 64 of a file's bytes as 16 lower-case hex digits; throws kIo.
std::string HashFile(const std::string& path);

}  // namespace ae
