// Module-private (pipeline/*.cpp only): landmarks of single rendered frames,
// by the image detector or the oracle: how `score` measures them, shared with
// the jobs that draw landmarks (video, worst-frames).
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
#include "pipeline/scoring/on_demand_pixels.h"
#include "render/image.h"
#include "render/renderer.h"

namespace ae {

// The metric regions of a scheme (what score_job computes records over):
// its regions in report order, then "all". Throws ae::Error(kInput) when a
// region has no landmarks.
LandmarkRegions MetricRegionsOf(const LandmarkScheme& scheme);

// What a detector needs, loaded once and shared read-only.
struct LandmarkMethod {
  bool image = false;   // image detector (else the oracle)
  bool refine = false;  // Ceres refinement after the image detector
  DetectorOptions detector;
  ShapeModel shape_model;
  RefineOptions refine_options;
  // "oracle", or LandmarkDetector::id() (+ "+ceres" with refinement), and the
  // model hash (empty for the oracle): what results and caches record.
  std::string id = "oracle";
  std::string model_hash;
  // Image detector: 1 detects every frame from scratch; K > 1 tracks frame t
  // of a sequence from frame t - 1 (LandmarkDetector::Track) unless t is a
  // multiple of K (a keyframe), so frame t's landmarks depend on frames
  // floor(t / K) K .. t alone, whatever range, shard or thread count
  // (SetTracking).
  int track_interval = 1;
  // The detector loaded to check the model; the first FrameLandmarker made
  // from this method takes it over (loading a model costs ~0.25 s).
  std::unique_ptr<LandmarkDetector> first_detector;
  // CheckLandmarkModelFor's warning (an explicit model not made for this
  // avatar), or "".
  std::string warning;
};

// `detector` is "image" or "oracle"; `model` empty = LandmarkModelFor(avatar_path).
// Checks that the model was trained for the avatar at `avatar_path` and the
// scheme (pipeline/scoring/model_provenance.h; a non-empty `model` is the user's
// explicit choice: a mismatch warns instead), then loads it once to check its
// point count against the scheme (kept as `first_detector`). Throws
// ae::Error (kIo missing model, kInput wrong point count or avatar).
LandmarkMethod MakeLandmarkMethod(const std::string& detector, const std::string& model,
                                  bool refine, const LandmarkScheme& scheme,
                                  const std::string& avatar_path,
                                  const RefineOptions& refine_options = {});

// Sets method->track_interval (the image detector only; the oracle has
// nothing to track) and records it in method->id ("+trackK"), so results and
// GT caches name it. Throws ae::Error(kUsage) for interval < 1.
void SetTracking(int interval, LandmarkMethod* method);

// What a detector id appends for tracking at `interval`: "+trackK", or ""
// for 1 (every frame from scratch).
std::string TrackSuffix(int interval);
// The track interval a detector id names ("...+trackK" -> K; 1 without),
// the inverse of TrackSuffix, for readers of results.
int TrackIntervalOf(const std::string& detector_id);

// Whether frame `t` of a sequence starts a track: a multiple of `interval`.
inline bool IsKeyframe(long t, int interval) { return interval <= 1 || t % interval == 0; }
// The keyframe of frame `t`'s track: frame t's landmarks depend on frames
// TrackStart(t) .. t only (t itself without tracking).
inline long TrackStart(long t, int interval) { return interval <= 1 ? t : t - t % interval; }

// One thread's landmarker (the image detector is not thread-safe).
class FrameLandmarker {
 public:
  // Takes over method.first_detector when it is still there.
  explicit FrameLandmarker(LandmarkMethod& method);
  // True when the image detector needs the frame's pixels (Renderer::Render);
  // the oracle only needs Renderer::Update.
  bool needs_pixels() const { return detector_ != nullptr; }
  // Landmarks of `frame`, which `renderer` last rendered (or updated) into
  // `image`: L (x, y) pixels into `xy`, L visibility flags into `vis`. False
  // when the image detector found no face (then NaN points, visibility 0).
  // With `track` (the sequence's state, reset by the caller at keyframes),
  // the image detector tracks from the previous frame; null: from scratch.
  bool Run(const Avatar& avatar, const Frame& frame, const Renderer& renderer, const Image& image,
           int points, float* xy, uint8_t* vis, TrackState* track = nullptr);
  // The same for the scoring path: binds `frame` to `pixels` (BVH refit, no
  // tracing) and lets the detector trace only the blocks it reads.
  // Bit-identical to Render + Run (tests/pipeline/on_demand_test.cpp).
  bool RunOnDemand(const Avatar& avatar, const Frame& frame, OnDemandPixels& pixels, int points,
                   float* xy, uint8_t* vis, TrackState* track = nullptr);
  // Whether the last image detection kept its tracked fit.
  bool last_tracked() const { return detector_ && detector_->last_tracked(); }

 private:
  bool Detect(PixelSource& source, int points, float* xy, uint8_t* vis, TrackState* track);

  const LandmarkMethod& method_;
  std::unique_ptr<LandmarkDetector> detector_;
};

}  // namespace ae
