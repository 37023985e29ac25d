// Landmarks of a sequence of frames: the glue type between the landmark stage
// and the metrics.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ae {

// T frames x L landmarks. Positions are image pixels of the render (960x640 by
// default) in render/image.h coordinates: origin at the top-left image corner,
// y down, pixel (x, y)'s centre at (x + 0.5, y + 0.5).
//
// `found[t]` is false when a detector did not find the face in frame t: then
// that frame's points are NaN and its visibility 0 (never filled in). The
// oracle always finds the face; its visibility says whether the surface point
// is seen by the camera (in front, inside the image, not occluded).
struct Landmarks {
  int frames = 0;
  int points = 0;
  int image_width = 960;
  int image_height = 640;
  std::vector<float> xy;            // frames * points * 2, (x, y) per point
  std::vector<uint8_t> visibility;  // frames * points, 1 = visible
  std::vector<uint8_t> found;       // frames, 1 = face found

  // Allocates `t` frames of `l` points: NaN positions, visibility 0, found 0.
  void Resize(int t, int l);
  float x(int t, int i) const { return xy[(static_cast<size_t>(t) * points + i) * 2]; }
  float y(int t, int i) const { return xy[(static_cast<size_t>(t) * points + i) * 2 + 1]; }
  float* frame_xy(int t) { return xy.data() + static_cast<size_t>(t) * points * 2; }
  const float* frame_xy(int t) const { return xy.data() + static_cast<size_t>(t) * points * 2; }
  uint8_t* frame_visibility(int t) { return visibility.data() + static_cast<size_t>(t) * points; }
  const uint8_t* frame_visibility(int t) const {
    return visibility.data() + static_cast<size_t>(t) * points;
  }
  // Marks frame t as not found: NaN points, visibility 0, found 0.
  void SetMissing(int t);
};

// Metadata written beside the arrays (the JSON sidecar).
struct LandmarksInfo {
  std::string scheme = "avatar-eval-100";
  int scheme_version = 1;
  // "oracle" or LandmarkDetector::id() (+ "+ceres"), e.g. "haar+kazemi+parts+ceres".
  std::string detector;
  // LandmarkDetector::model_hash(): FNV-1a 64 hex per model file, joined by
  // "+"; empty for the oracle.
  std::string model_hash;
  std::string source;  // what was measured (avatar/coeffs or image folder), free text
};

// Writes PREFIX.npy (T, L, 2) float32, PREFIX_visibility.npy (T, L) uint8,
// PREFIX_found.npy (T,) uint8 and PREFIX.json (schema "avatar-eval/landmarks",
// version 1: scheme, image size, frames, points, detector, model hash, source,
// frames found). Every file goes to a temporary name first; all are renamed
// only once all are written, so a failure leaves no partial set. `prefix` is a
// path without extension (e.g. "out/LMK"). Throws ae::Error(kIo).
void WriteLandmarks(const std::string& prefix, const Landmarks& landmarks,
                    const LandmarksInfo& info);

// Reads what WriteLandmarks wrote (PREFIX_found.npy optional: absent = all
// found unless a frame's points are NaN). Shapes must agree with each other and
// with the sidecar; a mismatch is an ae::Error(kInput) naming the file.
Landmarks ReadLandmarks(const std::string& prefix, LandmarksInfo* info = nullptr);

}  // namespace ae
