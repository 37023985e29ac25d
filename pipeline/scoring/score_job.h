// `avatar-eval score`: the paper's protocol end to end on one sequence. The
// GT and the predicted coefficients are decoded, rendered and landmarked frame
// by frame in memory (in parallel, deterministically), per-frame records are
// computed (metrics/frame_record.h, metrics/geometry.h) and summarized; GT
// landmarks are cached by content hash (pipeline/gt_cache.h) so scoring
// another model against the same GT renders only the prediction.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "decoder/npy.h"
#include "landmarks/anchors.h"
#include "landmarks/shape_model.h"
#include "metrics/results_io.h"
#include "metrics/summary.h"
#include "render/renderer.h"

namespace ae {

struct ScoreJobOptions {
  std::string avatar;  // built-in name or .gltf/.glb path; empty = default avatar
  // --avatar-descriptor: the descriptor of a template-mesh avatar (.obj/.ply,
  // decoder/template_mesh.h); empty = NAME.avatar.json beside it.
  std::string avatar_descriptor;
  AnchorOptions anchors;  // --anchors, --scheme (landmarks/anchors.h)
  // Vertex sets for LVE/MVE/FDD (metrics/geometry.h): a sidecar file; empty =
  // NAME.vertex_sets.json beside the glTF, else the materials, else derived
  // from the anchors.
  std::string vertex_sets;
  // GT and predicted coefficients: .npy, .npz, .csv or .json
  // (decoder/coefficient_file.h), by extension unless *_format names it.
  std::string gt, pred;
  std::string gt_format, pred_format;
  // In-memory coefficients instead of the files (the Python module): (T, D)
  // in the avatar's coefficient order (pipeline/io/sequence.h
  // AvatarSequenceFromArray), at gt_fps / pred_fps (0 = `fps`). `gt` and
  // `pred` are then only the labels results.json records, and the content
  // hash is of the array (shape and float32 values).
  std::shared_ptr<const NpyArray> gt_data, pred_data;
  // Frame rates, Hz. A file that states its rate (CSV timecodes, JSON
  // exportFps, npz fps) uses it; otherwise gt_fps / pred_fps, where 0 means
  // `fps`. Both are put on the scoring rate `score_fps` (0 = the GT's) by
  // linear interpolation on a common time axis (frame 0 of each file at
  // t = 0) when their rates differ from it; a file already at it is used as is.
  double fps = 100;
  double gt_fps = 0, pred_fps = 0;
  double score_fps = 0;
  double timecode_fps = 0;      // CSV timecode rate; 0 = inferred
  bool ignore_unknown = false;  // named columns the avatar lacks: ignored, else an error
  std::string frames;           // "A:B" half-open range of the (resampled) GT frames; empty = all
  // A length mismatch (after resampling) is an error unless `trim`: then both
  // are cut to the shorter length (before `frames` applies).
  bool trim = false;

  std::string detector = "image";  // "image" (OpenCV on the renders) or "oracle"
  std::string landmark_model;      // empty = LandmarkModelFor(avatar)
  bool refine = false;             // Ceres shape refinement (image detector)
  // --full-frames: render every pixel of a frame before the image detector
  // runs, instead of tracing only the blocks it reads. Same landmarks, bit
  // for bit (the reference the on-demand path is tested against); slower.
  bool full_frames = false;
  // Image detector: frame t is tracked from frame t - 1 (LandmarkDetector::
  // Track: no face pass, one facemark pass) unless t is a multiple of this
  // (then found from scratch); 1 = every frame from scratch. Frame t's
  // landmarks depend on frames floor(t / K) K .. t only, so ranges, shards
  // and thread counts give the same bytes.
  int track_interval = 16;
  // The per-frame progress line on a terminal (io/progress.h); off in a
  // batch, which shows its own (pipeline/batch/batch_progress.h).
  bool frame_progress = true;
  RefineOptions refine_options;

  std::string model_name;   // label of the model; empty = the prediction file's stem
  std::string sequence_id;  // empty = the GT file's stem
  std::string subject;      // empty = the avatar's name
  std::string task;         // free text, e.g. "descriptive"; may be empty

  // GT landmark cache folder; empty = $AVATAR_EVAL_CACHE, else
  // $XDG_CACHE_HOME/avatar-eval, else $HOME/.cache/avatar-eval.
  std::string cache_dir;
  bool use_cache = true;

  std::string out;  // results folder (results.json + per-frame arrays); empty = print only

  // Render settings: width, height, spp, shadows; `threads` is the number of
  // frame workers (0 = all hardware threads), each rendering single-threaded.
  RenderOptions render;
  double closure_threshold_px = 2.0;
  SummaryOptions summary;

  std::string Validate() const;
};

// Mean per-frame cost of each stage, milliseconds of one worker.
struct ScoreTimings {
  double decode_ms = 0;   // GT + prediction decode
  double render_ms = 0;   // BVH refit + trace/shade (prediction; GT when not cached)
  double refit_ms = 0;    // of which the BVH refit
  double detect_ms = 0;   // landmark detection/projection (+ refinement)
  double metrics_ms = 0;  // per-frame records
  // Image detector: the share of the frame's pixels traced (1 with
  // full_frames; 0 for the oracle), over every frame it ran on (a range's
  // warm-up frames included).
  double traced_fraction = 0;
  // Image detector: the share of the frames it ran on whose tracked fit was
  // kept (0 without tracking; keyframes and lost faces are not).
  double tracked_fraction = 0;
};

struct ScoreJobResult {
  Results results;                  // one sequence
  std::vector<MetricValue> pooled;  // Summarize over it
  bool gt_from_cache = false;
  std::string gt_cache_entry;  // folder of the cache entry used or made; empty without cache
  long frames = 0;
  int workers = 0;
  double seconds = 0;  // wall clock of the frame loop
  ScoreTimings timings;
  std::vector<std::string> warnings;  // missing / ignored names of the inputs, one line each
};

// Throws ae::Error; writes nothing under `out` unless everything succeeded.
ScoreJobResult RunScoreJob(const ScoreJobOptions& options);

// Fills the GT cache entry of `options` (no prediction needed); returns the
// entry's folder. Used by batch runs to render each GT once.
// `warnings` (optional) receives a note when a cache entry failed its
// verification and was recomputed.
std::string PrepareGtCache(const ScoreJobOptions& options, bool* was_cached,
                           std::vector<std::string>* warnings = nullptr);

// The Table-1-style text summary `score` prints: a row of per-region MSE
// (px^2) with the lip-closure F1, then RMSE / mean distance per region,
// closure details and geometry, every value with its unit and interval.
std::string ScoreSummaryText(const ScoreJobResult& result);

}  // namespace ae
