// `avatar-eval landmarks`: landmarks of a coefficient sequence (rendered and
// detected frame by frame in memory) or of existing PNG renders (--images).
//
// Output: OUT.npy (T, L, 2) float32 pixels, OUT_visibility.npy (T, L) uint8,
// OUT_found.npy (T,) uint8 and the OUT.json sidecar (landmarks/landmarks.h),
// written atomically once every frame is done; optionally one overlay PNG per
// frame (landmarks coloured by region on the render).
#pragma once

#include <string>
#include <vector>

#include "landmarks/anchors.h"
#include "landmarks/detector.h"
#include "landmarks/scheme.h"
#include "landmarks/shape_model.h"
#include "pipeline/io/sequence.h"
#include "render/renderer.h"

namespace ae {

// The installed image landmark model: AssetDir()/landmarks/kazemi100.dat
// (made by `avatar-eval train-landmarks`, see README); its shape model is the
// same path + ".shape.npy".
std::string DefaultLandmarkModelPath();

// The image landmark model an avatar uses when none is named: STEM.kazemi.dat
// beside the avatar file (a .gltf/.glb, a neural descriptor .json or a
// template mesh; e.g. the neural demo avatar's amara_dam.kazemi.dat) when it
// exists, else DefaultLandmarkModelPath(). Either way its provenance is
// checked against the avatar (pipeline/scoring/model_provenance.h).
std::string LandmarkModelFor(const std::string& avatar_path);

// The part models installed beside `model` (MODEL.mouth.dat, MODEL.eyes.dat,
// ... for the scheme's regions, when the file exists), with their indices.
std::vector<PartModel> InstalledPartModels(const std::string& model, const LandmarkScheme& scheme);
// The CNN part models installed beside `model` (MODEL.REGION.cnnN.onnx with
// its .json, landmarks/cnn_part.h, for N = 1, 2, ... while the file exists:
// the stages in the order they run) for the scheme's regions.
std::vector<PartModel> InstalledCnnPartModels(const std::string& model,
                                              const LandmarkScheme& scheme);

struct LandmarksJobOptions {
  // Source: either a sequence to render...
  std::string avatar;  // built-in name or .gltf/.glb path; empty = default avatar
  // --avatar-descriptor: the descriptor of a template-mesh avatar (.obj/.ply,
  // decoder/template_mesh.h); empty = NAME.avatar.json beside it.
  std::string avatar_descriptor;
  // Coefficient file (.npy, .npz, .csv, .json; pipeline/io/sequence.h),
  // processed frame by frame at its own rate, as `render` reads it.
  std::string coeffs;
  SequenceOptions sequence;       // format, CSV timecode rate, --ignore-unknown for `coeffs`
  std::string frames;             // "A:B" half-open; empty = all
  std::vector<std::string> sets;  // "NAME=VALUE" overrides (or the single frame without coeffs)
  // ...or a folder of PNG/EXR renders, processed in file-name order (image
  // detector only).
  std::string images;

  std::string detector = "image";  // "image" (OpenCV, from pixels) or "oracle" (projected mesh)
  std::string model;               // empty = LandmarkModelFor(the avatar)
  // Ceres shape-model refinement after the facemark, image detector only.
  // Off by default: with the model trained on the three-distribution mix it
  // raises the RMSE of eyes, nose and all on every bench distribution
  // (landmarks/README.md, "Held-out bench").
  bool refine = false;
  RefineOptions refine_options;
  FaceFinderOptions face;
  std::string evaluator = "native";  // DetectorOptions::evaluator: native or opencv
  // Image detector: frames tracked from the previous one, from scratch at
  // multiples of this (ScoreJobOptions::track_interval: the same landmarks
  // as `score`); 1 = every frame from scratch. A --frames range that starts
  // inside a track first landmarks its frames before the range.
  int track_interval = 16;

  std::string out;          // output prefix, e.g. "out/LMK" (writes out/LMK.npy, ...)
  std::string overlay_dir;  // when set: overlay_dir/frame_NNNNNN.png per frame
  // --anchors, --scheme (landmarks/anchors.h). With --images only the
  // scheme is used: a name or file; empty = the shipped avatar-eval-100.
  AnchorOptions anchors;
  RenderOptions render;

  std::string Validate() const;
};

struct LandmarksJobResult {
  long frames = 0;
  long found = 0;    // frames with a face (always all for the oracle)
  long tracked = 0;  // frames whose tracked fit was kept (LandmarkDetector::Track)
  double seconds = 0;
  std::string prefix;
  std::string warning;  // AvatarSequence::Warning() of `coeffs`, or ""
};

// Throws ae::Error; leaves no partial output.
LandmarksJobResult RunLandmarksJob(const LandmarksJobOptions& options);

}  // namespace ae
