// `avatar-eval landmark-crops`: the training set of a CNN part model
// (landmarks/cnn_part.h). Renders avatars as train-landmarks does
// (pipeline/jobs/train_landmarks_job.h: the same distributions, pose and lighting
// jitter, mirrors), runs the image detector without its CNN stage to place
// each point's patch exactly as fitting will (so the network learns from the
// first stages' real errors, on renders those stages were not trained on:
// other seeds than the model's), adds jittered copies, and writes the
// network's inputs and targets as NumPy arrays for
// landmarks/cnn/train_part_cnn.py. Seeded: the same options give the same
// files at any thread count.
#pragma once

#include <string>

#include "pipeline/jobs/train_landmarks_job.h"

namespace ae {

struct LandmarkCropsOptions {
  // The renders. Seeds differ from the installed model's (1, 2) and the
  // bench's (1001.., 2002..).
  RenderSetOptions set = [] {
    RenderSetOptions s;
    s.frames_per_avatar = 4000;
    s.expression_seed = 11;
    s.jitter_seed = 12;
    s.mix = {{ExpressionDistribution::kPlausible, 0.3},
             {ExpressionDistribution::kRandom, 0.4},
             {ExpressionDistribution::kRealistic, 0.3}};
    return s;
  }();
  std::string model;  // the FacemarkKazemi model placing the patches; empty = installed
  // How many of the model's installed CNN stages for `region` run before the
  // patches are cut (0: the cascades alone). A stage N + 1 trains on what the
  // first N hand it, the estimates it will refine when it runs.
  int cnn_stages = 0;
  std::string region = "mouth";
  int patch_size = 32;  // P (landmarks/cnn_part.h)
  int scale = 1;        // s: image pixels per patch pixel
  // Patches per point and render: one around the detector's estimate, then
  // `jitter_copies` around the estimate moved by N(0, jitter_px) per axis.
  int jitter_copies = 1;
  double jitter_px = 2.0;
  bool mirror = true;  // also every render mirrored, mirror pairs swapped
  std::string out;     // folder (created)
  bool quiet = false;

  std::string Validate() const;
};

struct LandmarkCropsResult {
  int renders = 0;
  int samples = 0;       // renders (and mirrors) with patches
  int faces_missed = 0;  // renders (or mirrors) the detector found no face on
  int points = 0;        // K
  long patches = 0;
  double seconds = 0;
  std::string out;
};

// Writes to options.out, with N = renders (x 2 mirrored) x (1 + jitter_copies)
// x K points: patches.npy (N, P, P, 3) uint8 BGR (AppendCnnPatch),
// offsets.npy (N, 2) float32 the oracle point's offset from the patch centre
// in units of sP / 2 (the network's target), initial.npy (N, 2) float32 the
// same for the detector's estimate without its CNN stage, points.npy (N, 2)
// float32 the image point the patch is cut at (the estimate; for a copy the
// jittered estimate), px, samples.npy (N, 7)
// int64 (avatar, frame, distribution index of
// assets/expression_distribution.h, mirrored, copy: 0 = at the estimate,
// point 0..K-1, oracle visibility) and crops.json (the options, the region's
// indices, counts). All files appear together or not at all. Throws ae::Error.
LandmarkCropsResult RunLandmarkCropsJob(const LandmarkCropsOptions& options);

}  // namespace ae
