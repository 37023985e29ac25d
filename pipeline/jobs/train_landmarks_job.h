// `avatar-eval train-landmarks`: renders the built-in avatars under
// expressions drawn from a mix of distributions (plausible, random,
// realistic: assets/expression_distribution.h), small head-pose and
// lighting jitter, labels every render with the oracle, and trains the image
// landmark model (landmarks/kazemi_trainer.h) plus the PCA shape model the
// Ceres refinement uses (landmarks/shape_model.h). Seeded: the same options
// give the same model files, byte for byte, at any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "assets/expression_distribution.h"
#include "landmarks/anchors.h"
#include "landmarks/detector.h"
#include "landmarks/kazemi_trainer.h"
#include "render/image.h"
#include "render/renderer.h"

namespace ae {

// Render-time variation of a synthetic landmark set.
struct JitterOptions {
  // Head pose relative to the camera, uniformly in +-: the decoded mesh is
  // moved rigidly about its landmarks' centroid (equivalent to perturbing the
  // camera transform, without rebuilding the renderer's camera).
  double rotation_deg = 4.0;    // about each axis
  double translation_mm = 5.0;  // along each axis
  // Lighting: `light_variants` copies of each avatar's lights, each with
  // intensities scaled by 1 +- light_intensity, directions/positions rotated
  // by up to light_rotation_deg, and ambient scaled by 1 +- light_intensity.
  int light_variants = 3;
  double light_intensity = 0.25;
  double light_rotation_deg = 15.0;

  std::string Validate() const;
};

struct RenderSetOptions {
  std::vector<std::string> avatars = {"amara", "kenji", "lukas"};  // built-in names or paths
  // --anchors, --scheme (landmarks/anchors.h) for every avatar; all avatars
  // must resolve to the same scheme. `anchors.anchors` needs a single avatar.
  AnchorOptions anchors;
  int frames_per_avatar = 500;
  // Which distribution each frame's expression comes from, by share
  // (AssignDistributions: exact counts per avatar, interleaved, the same for
  // every avatar). The default is the retrain's: 40% plausible (the bench's
  // issue-4 distribution), 30% random (untrained / noisy / over-driven
  // models), 30% realistic (captures). Each distribution draws from its own
  // stream per avatar; the plausible stream is the one a plausible-only set
  // always used, so mix = {{kPlausible, 1}} gives the renders (and models)
  // of before the mix existed, byte for byte.
  DistributionMix mix = {{ExpressionDistribution::kPlausible, 0.4},
                         {ExpressionDistribution::kRandom, 0.3},
                         {ExpressionDistribution::kRealistic, 0.3}};
  uint64_t expression_seed = 1;
  // A coefficient file (.npy/.npz/.csv/.json, pipeline/io/sequence.h) whose
  // rows are rendered instead of drawing from `mix`: frame f of every avatar
  // renders row f, so frames_per_avatar must not exceed its frame count, and
  // its columns map onto each avatar as `score` maps a prediction. The way to
  // train for a neural avatar, whose latent codes no ARKit distribution
  // draws (encode expressions into its code space first:
  // assets/neural/README.md). Empty = the mix.
  std::string expressions;
  uint64_t jitter_seed = 2;
  JitterOptions jitter;
  // 960x640 by default. Training and the bench read colour only (the oracle's
  // visibility is Renderer::Visible), so AOVs are off.
  RenderOptions render = [] {
    RenderOptions r;
    r.aovs = false;
    return r;
  }();

  std::string Validate() const;
};

// One render of a set, with its oracle labels.
struct LabelledRender {
  int avatar = 0;  // index into RenderSetOptions::avatars
  int frame = 0;   // 0 .. frames_per_avatar-1
  // The distribution the frame's expression was drawn from (options.mix);
  // meaningless with RenderSetOptions::expressions.
  ExpressionDistribution distribution = ExpressionDistribution::kPlausible;
  const Image* image;                // the render (colour; AOVs as RenderSetOptions::render)
  const float* oracle_xy;            // L (x, y) pixels
  const uint8_t* oracle_visibility;  // L flags
  int points = 0;
  const LandmarkScheme* scheme = nullptr;  // the avatar's scheme (L landmarks)
};

// Renders the set avatar by avatar, frame by frame, and calls `fn` for each
// (the buffers are reused: copy what you keep). Every avatar is checked
// against its landmark scheme first. Throws ae::Error.
void ForEachLabelledRender(const RenderSetOptions& options,
                           const std::function<void(const LabelledRender&)>& fn);

// The left-right mirror of a render: pixel i <-> width - 1 - i, so
// continuous x <-> width - x (render/image.h). `out` is resized.
void MirrorImage(const Image& image, Image* out);
// Points (and optional visibility flags) of `points` landmarks mirrored
// with the scheme's pairs swapped: landmark i moves to mirror_map[i]
// (LandmarkScheme::MirrorMap), x to width - x. `xy_out` / `vis_out` are
// resized; `vis`/`vis_out` may be null.
void MirrorLandmarks(const float* xy, const uint8_t* vis, int points,
                     const std::vector<int>& mirror_map, int width, std::vector<float>* xy_out,
                     std::vector<uint8_t>* vis_out);

struct TrainLandmarksOptions {
  RenderSetOptions set;  // the training renders
  KazemiTrainOptions train;
  FaceFinderOptions face;
  // Also train on every render mirrored left-right, with the scheme's mirror
  // pairs swapped (the face finder runs again on the mirrored image).
  bool mirror = true;
  // Second-stage part models (landmarks/detector.h PartModel), one per region
  // named here (each a region of the avatars' scheme; the default "mouth"
  // needs a scheme with one), written to out + "." + region + ".dat". Their
  // training boxes
  // are PartBox of the oracle points, jittered (shift +-4%, size +-6%) to
  // cover the first stage's errors.
  std::vector<std::string> part_regions = {"mouth"};
  int shape_modes = 24;  // PCA modes kept for the Ceres refinement
  std::string out;       // model path; the shape model goes to out + ".shape.npy"
  bool quiet = false;    // no progress line

  std::string Validate() const;
};

struct TrainLandmarksResult {
  int renders = 0;
  int samples = 0;       // training samples (renders + mirrored renders with a face)
  int faces_missed = 0;  // renders (or mirrors) the face finder missed (not used)
  double render_seconds = 0;
  double train_seconds = 0;
  std::string model_path, shape_model_path, model_hash;
  std::vector<std::string> part_model_paths;
  std::string provenance_path;  // MODEL.json (pipeline/scoring/model_provenance.h)
  long model_bytes = 0;
  // (distribution, renders), in the mix's order; empty with
  // RenderSetOptions::expressions.
  std::vector<std::pair<ExpressionDistribution, int>> renders_per_distribution;
};

TrainLandmarksResult RunTrainLandmarksJob(const TrainLandmarksOptions& options);

// The options as the train-landmarks command line that makes the same model
// (recorded in the model's provenance).
std::string TrainLandmarksRecipe(const TrainLandmarksOptions& options);

}  // namespace ae
