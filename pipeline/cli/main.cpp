// avatar-eval: the command-line front end. Parses arguments into the options
// struct of one library function, calls it, and maps errors to exit codes
// (pipeline/cli/exit_codes.h). No logic lives here.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "assets/builtin.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "pipeline/batch/batch_plan.h"
#include "pipeline/batch/merge_job.h"
#include "pipeline/cli/exit_codes.h"
#include "pipeline/io/sequence.h"
#include "pipeline/io/version.h"
#include "pipeline/jobs/anchor_job.h"
#include "pipeline/jobs/avatar_info.h"
#include "pipeline/jobs/bench_landmarks_job.h"
#include "pipeline/jobs/decode_job.h"
#include "pipeline/jobs/landmark_crops_job.h"
#include "pipeline/jobs/landmarks_job.h"
#include "pipeline/jobs/render_job.h"
#include "pipeline/jobs/train_landmarks_job.h"
#include "pipeline/reports/check/check_job.h"
#include "pipeline/reports/compare_images_job.h"
#include "pipeline/reports/compare_job.h"
#include "pipeline/reports/contact_sheet.h"
#include "pipeline/reports/table_job.h"
#include "pipeline/reports/video_job.h"
#include "pipeline/reports/worst_frames_job.h"
#include "pipeline/scoring/score_items.h"
#include "pipeline/scoring/score_job.h"

namespace {

constexpr const char* kVersion = ae::kToolVersion;

std::string BuiltinList() {
  std::string s;
  for (const std::string& n : ae::BuiltinAvatarNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// --coeffs-format, --timecode-fps, --ignore-unknown (and --fps when the rate
// matters to the command) of a command that reads one coefficient file.
void AddSequenceOptions(CLI::App* app, ae::SequenceOptions* o, bool with_fps) {
  app->add_option("--coeffs-format", o->format,
                  "npy, npz, csv or json (default: by the file's extension)");
  if (with_fps)
    app->add_option("--fps", o->fps, "Frame rate of a file that states none, Hz")
        ->capture_default_str();
  app->add_option("--timecode-fps", o->timecode_fps,
                  "CSV timecode rate, Hz (default: inferred from the frame field)");
  app->add_flag("--ignore-unknown", o->ignore_unknown,
                "Ignore named columns the avatar lacks (else an error listing them)");
}

// --avatar, and --avatar-descriptor when `descriptor` is given.
void AddAvatarOption(CLI::App* app, std::string* avatar, std::string* descriptor = nullptr) {
  app->add_option("--avatar", *avatar,
                  "Built-in avatar name (" + BuiltinList() +
                      ") or path to a .gltf/.glb, a template mesh .obj/.ply whose "
                      "coefficients are vertex positions, or a neural avatar's descriptor "
                      ".json (an ONNX decoder on a template glTF); default: the first built-in");
  if (descriptor)
    app->add_option("--avatar-descriptor", *descriptor,
                    "Descriptor JSON of a template mesh (unit, up/front, camera, albedo; "
                    "default: NAME.avatar.json beside it)");
}

// --anchors and --scheme of a command that needs landmark anchors.
// --track-interval of the jobs that landmark sequences (score, landmarks,
// video): the same tracking, so the same landmarks.
void AddTrackIntervalOption(CLI::App* app, int* interval) {
  app->add_option("--track-interval", *interval,
                  "Image detector: track each frame from the previous one, finding the face "
                  "from scratch every K frames; score, landmarks and video track alike (1 = "
                  "every frame from scratch)")
      ->capture_default_str();
}

void AddAnchorOptions(CLI::App* app, ae::AnchorOptions* o) {
  app->add_option("--anchors", o->anchors,
                  "Landmark anchors sidecar JSON (default: NAME.anchors.json beside the glTF, "
                  "else its extras; README \"Any avatar\")");
  app->add_option("--scheme", o->scheme,
                  "Landmark scheme of the anchor set to use: a shipped name (avatar-eval-100, "
                  "ibug-68) or a scheme file (default: the first anchor set found)");
}

// The training-render set of train-landmarks and landmark-crops: avatars,
// frames, anchors, the expression mix (as text, parsed after the command
// line: `mix`) and the seeds.
void AddRenderSetOptions(CLI::App* app, ae::RenderSetOptions* o, std::string* mix) {
  app->add_option("--avatars", o->avatars, "Avatars to render (repeatable)")->capture_default_str();
  app->add_option("--frames-per-avatar", o->frames_per_avatar, "Renders per avatar")
      ->capture_default_str();
  AddAnchorOptions(app, &o->anchors);
  *mix = ae::FormatDistributionMix(o->mix);
  app->add_option("--mix", *mix,
                  "Expression distributions by share, NAME=SHARE,... of plausible, random, "
                  "realistic (plausible=1: the sets of before the mix)")
      ->capture_default_str();
  app->add_option("--expression-seed", o->expression_seed, "Expression sampler seed")
      ->capture_default_str();
  app->add_option("--expressions", o->expressions,
                  "Coefficient file whose rows to render instead of the mix (frame f = row f; "
                  "a neural avatar's codes)");
  app->add_option("--jitter-seed", o->jitter_seed, "Pose/lighting (and crop) jitter seed")
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avatar-eval: render-based scoring of facial-animation models"};
  app.set_version_flag("--version", kVersion);
  app.require_subcommand(1);

  // render
  ae::RenderJobOptions render;
  CLI::App* render_cmd = app.add_subcommand(
      "render", "Render a coefficient sequence (or named coefficients, or the neutral face)");
  AddAvatarOption(render_cmd, &render.avatar, &render.avatar_descriptor);
  render_cmd->add_option("--coeffs", render.coeffs,
                         "Coefficient file: .npy (T, D), .npz, .csv (Live Link Face) or .json "
                         "(audio-to-face export); without it and --set: the neutral face");
  AddSequenceOptions(render_cmd, &render.sequence, false);
  render_cmd->add_option("--frames", render.frames, "Half-open frame range A:B (default: all)");
  render_cmd->add_option("--set", render.sets,
                         "NAME=VALUE coefficient setting (repeatable); without --coeffs renders "
                         "one frame from these alone");
  render_cmd->add_option("--embree-isa", render.render.embree_isa,
                         "Embree kernel set (default: the best this CPU runs)");
  render_cmd->add_option("--spp", render.render.spp, "Samples per pixel: 1, 4 or 16")
      ->capture_default_str();
  render_cmd->add_option("--threads", render.render.threads, "Threads (0 = all cores)")
      ->capture_default_str();
  render_cmd->add_option("--width", render.render.width, "Image width, px")->capture_default_str();
  render_cmd->add_option("--height", render.render.height, "Image height, px")
      ->capture_default_str();
  render_cmd->add_flag("--shadows", render.render.shadows, "Trace shadow rays");
  render_cmd->add_option("--format", render.format, "png (8-bit sRGB) or exr (linear + AOVs)")
      ->capture_default_str();
  render_cmd->add_option("--out", render.out_dir, "Output folder")->required();

  // decode: decoded vertices (and a texture rectangle) as NumPy arrays.
  ae::DecodeJobOptions decode;
  CLI::App* decode_cmd = app.add_subcommand(
      "decode", "Decode a coefficient sequence to vertices (and texels) as .npy files");
  AddAvatarOption(decode_cmd, &decode.avatar, &decode.avatar_descriptor);
  decode_cmd
      ->add_option("--coeffs", decode.coeffs,
                   "Coefficient file: .npy (T, D), .npz, .csv (Live Link Face) or .json")
      ->required();
  AddSequenceOptions(decode_cmd, &decode.sequence, false);
  decode_cmd->add_option("--frames", decode.frames, "Half-open frame range A:B (default: all)");
  decode_cmd->add_option("--vertex-list", decode.vertex_list,
                         ".npy of vertex indices to write, in that order (default: all)");
  decode_cmd->add_option("--texture-rect", decode.texture_rect,
                         "X,Y,W,H texel rectangle of --texture to write as texture.npy "
                         "(default: no texture output)");
  decode_cmd->add_option("--texture", decode.texture, "Texture index")->capture_default_str();
  decode_cmd
      ->add_option("--texture-scale", decode.texture_scale,
                   "Average S x S texel blocks of the rectangle")
      ->capture_default_str();
  decode_cmd
      ->add_option("--out", decode.out_dir,
                   "Output folder (vertices.npy (T, K, 3) metres; texture.npy "
                   "(T, H, W, 3) linear)")
      ->required();

  // anchor: landmark anchors for a new head, from a built-in registered to it.
  ae::AnchorJobOptions anchor;
  CLI::App* anchor_cmd = app.add_subcommand(
      "anchor", "Place landmark anchors on a new head (registers a built-in head to it)");
  AddAvatarOption(anchor_cmd, &anchor.avatar, &anchor.avatar_descriptor);
  anchor_cmd->add_option("--out", anchor.out, "Anchors sidecar JSON to write")->required();
  anchor_cmd->add_option("--scheme", anchor.scheme,
                         "Scheme of the source's anchor set (default: its first)");
  anchor_cmd->add_option("--source", anchor.source,
                         "Built-in head to register (default: the first built-in)");
  anchor_cmd->add_option("--overlay", anchor.overlay, "Also write an overlay PNG of the anchors");
  anchor_cmd->add_option("--threads", anchor.threads, "Overlay render threads (0 = all cores)")
      ->capture_default_str();
  anchor_cmd->add_option("--nodes", anchor.fit.nodes, "Embedded-deformation nodes (0 = rigid)")
      ->capture_default_str();

  // info
  std::string info_avatar, info_coeffs;
  ae::SequenceOptions info_sequence;
  CLI::App* info_cmd = app.add_subcommand(
      "info", "Describe an avatar, or how a coefficient file maps onto it (--coeffs)");
  AddAvatarOption(info_cmd, &info_avatar);
  info_cmd->add_option("--coeffs", info_coeffs,
                       "Coefficient file: print its format, rate and name mapping instead");
  AddSequenceOptions(info_cmd, &info_sequence, true);

  // contact-sheet
  ae::ContactSheetOptions sheet;
  CLI::App* sheet_cmd = app.add_subcommand(
      "contact-sheet", "One PNG: avatars (rows) x expressions (columns), rendered");
  sheet_cmd->add_option("--avatar", sheet.avatars,
                        "Avatar names or paths (repeatable; default: every built-in)");
  sheet_cmd->add_option("--downscale", sheet.downscale, "Cell = 960x640 render / this factor")
      ->capture_default_str();
  sheet_cmd->add_option("--spp", sheet.spp, "Samples per pixel: 1, 4 or 16")->capture_default_str();
  sheet_cmd->add_option("--threads", sheet.threads, "Threads (0 = all cores)")
      ->capture_default_str();
  sheet_cmd->add_option("--out", sheet.out, "Output .png")->required();

  // landmarks
  ae::LandmarksJobOptions lmk;
  bool lmk_refine = false, lmk_no_refine = false;
  CLI::App* lmk_cmd =
      app.add_subcommand("landmarks", "Landmarks of a rendered sequence (or of existing renders)");
  AddAvatarOption(lmk_cmd, &lmk.avatar, &lmk.avatar_descriptor);
  lmk_cmd->add_option("--coeffs", lmk.coeffs,
                      "Coefficient file: .npy (T, D), .npz, .csv (Live Link Face) or .json "
                      "(audio-to-face export), every frame at the file's own rate");
  AddSequenceOptions(lmk_cmd, &lmk.sequence, false);
  lmk_cmd->add_option("--frames", lmk.frames, "Half-open frame range A:B (default: all)");
  lmk_cmd->add_option("--set", lmk.sets, "NAME=VALUE coefficient setting (repeatable)");
  lmk_cmd->add_option("--images", lmk.images,
                      "Folder of PNG/EXR renders to run the image detector on, in name order");
  lmk_cmd->add_option("--detector", lmk.detector, "image (OpenCV, from pixels) or oracle")
      ->capture_default_str();
  lmk_cmd->add_option(
      "--model", lmk.model,
      "Image landmark model (default: NAME.kazemi.dat beside the avatar, else the installed one)");
  lmk_cmd->add_flag("--refine", lmk_refine,
                    "Ceres shape-model refinement after the image detector");
  lmk_cmd->add_flag("--no-refine", lmk_no_refine, "No Ceres refinement (the default)");
  lmk_cmd->add_option("--evaluator", lmk.evaluator, "native or opencv (same model, same points)")
      ->capture_default_str();
  AddTrackIntervalOption(lmk_cmd, &lmk.track_interval);
  AddAnchorOptions(lmk_cmd, &lmk.anchors);
  lmk_cmd->add_option("--overlay", lmk.overlay_dir, "Also write overlay PNGs to this folder");
  lmk_cmd->add_option("--spp", lmk.render.spp, "Samples per pixel: 1, 4 or 16")
      ->capture_default_str();
  lmk_cmd->add_option("--threads", lmk.render.threads, "Render threads (0 = all cores)")
      ->capture_default_str();
  lmk_cmd->add_option("--out", lmk.out, "Output prefix: writes PREFIX.npy, PREFIX.json, ...")
      ->required();

  // train-landmarks: defaults are the settings of the installed model.
  ae::TrainLandmarksOptions train;
  train.set.frames_per_avatar = 1500;
  train.train.trees = 120;
  bool train_no_mirror = false;
  CLI::App* train_cmd = app.add_subcommand(
      "train-landmarks", "Train the image landmark model on oracle-labelled renders");
  std::string train_mix;
  AddRenderSetOptions(train_cmd, &train.set, &train_mix);
  train_cmd->add_option("--trees", train.train.trees, "Trees per cascade level")
      ->capture_default_str();
  train_cmd->add_option("--cascades", train.train.cascades, "Cascade levels")
      ->capture_default_str();
  train_cmd
      ->add_option("--oversampling", train.train.oversampling, "Initial shapes per training image")
      ->capture_default_str();
  train_cmd
      ->add_option("--threads", train.train.threads,
                   "Training threads (the model does not depend on it)")
      ->capture_default_str();
  train_cmd->add_flag("--no-mirror", train_no_mirror, "Do not add mirrored renders");
  train_cmd->add_option("--parts", train.part_regions, "Regions with a second-stage model")
      ->capture_default_str();
  train_cmd->add_option("--shape-modes", train.shape_modes, "PCA modes for the Ceres step")
      ->capture_default_str();
  train_cmd->add_flag("--quiet", train.quiet, "No progress line");
  train_cmd->add_option("--out", train.out, "Model path (.dat)")->required();

  // landmark-crops: the training set of a CNN part model.
  ae::LandmarkCropsOptions crops;
  bool crops_no_mirror = false;
  CLI::App* crops_cmd = app.add_subcommand(
      "landmark-crops",
      "Write the crops and oracle targets a CNN part model trains on (landmarks/cnn/)");
  std::string crops_mix;
  AddRenderSetOptions(crops_cmd, &crops.set, &crops_mix);
  crops_cmd->add_option("--model", crops.model, "Model placing the crops (default: installed)");
  crops_cmd->add_option("--region", crops.region, "Scheme region the network fits")
      ->capture_default_str();
  crops_cmd
      ->add_option("--cnn-stages", crops.cnn_stages,
                   "Installed CNN stages of the region to run before cutting (stage N+1 trains "
                   "on what stages 1..N hand it)")
      ->capture_default_str();
  crops_cmd->add_option("--patch-size", crops.patch_size, "Patch side in pixels (even)")
      ->capture_default_str();
  crops_cmd->add_option("--scale", crops.scale, "Image pixels per patch pixel")
      ->capture_default_str();
  crops_cmd->add_option("--jitter-copies", crops.jitter_copies, "Extra jittered patches per point")
      ->capture_default_str();
  crops_cmd->add_option("--jitter-px", crops.jitter_px, "Jitter of the copies, px (sigma)")
      ->capture_default_str();
  crops_cmd->add_flag("--no-mirror", crops_no_mirror, "Do not add mirrored renders");
  crops_cmd->add_flag("--quiet", crops.quiet, "No progress line");
  crops_cmd->add_option("--out", crops.out, "Output folder")->required();

  // bench-landmarks
  ae::BenchLandmarksOptions bench;
  bool bench_no_parts = false;
  bool bench_no_cnn = false;
  CLI::App* bench_cmd = app.add_subcommand(
      "bench-landmarks", "Image landmarks vs the oracle on held-out renders: the issue-4 table");
  bench_cmd->add_option(
      "--model", bench.model,
      "Model (default: NAME.kazemi.dat beside the first avatar, else the installed one)");
  bench_cmd->add_option("--frames-per-avatar", bench.set.frames_per_avatar, "Renders per avatar")
      ->capture_default_str();
  bench_cmd->add_option("--avatars", bench.set.avatars, "Avatars to render (repeatable)")
      ->capture_default_str();
  AddAnchorOptions(bench_cmd, &bench.set.anchors);
  std::vector<std::string> bench_distributions;
  bench_cmd->add_option("--distribution", bench_distributions,
                        "plausible, random or realistic (repeatable; default: all three)");
  bench_cmd
      ->add_option("--expression-seed", bench.set.expression_seed,
                   "Expression seed of plausible (random: this + 1, realistic: this + 2)")
      ->capture_default_str();
  bench_cmd
      ->add_option("--jitter-seed", bench.set.jitter_seed,
                   "Pose/lighting jitter seed of plausible (random + 1, realistic + 2)")
      ->capture_default_str();
  bench_cmd->add_option("--expressions", bench.set.expressions,
                        "Coefficient file whose rows to bench instead of the distributions "
                        "(frame f = row f; a neural avatar's codes)");
  bench_cmd->add_option("--passes", bench.passes, "Facemark passes (1 or 2)")
      ->capture_default_str();
  bench_cmd->add_flag("--no-parts", bench_no_parts, "Without the second-stage part models");
  bench_cmd->add_flag("--no-cnn", bench_no_cnn, "Without the CNN part models");
  bench_cmd->add_option("--evaluator", bench.evaluator, "native or opencv")->capture_default_str();
  bench_cmd->add_flag("--quiet", bench.quiet, "No progress line");

  // score
  ae::ScoreJobOptions score;
  bool score_gt_only = false;
  bool score_refine = false, score_no_refine = false, score_no_cache = false, score_no_ci = false;
  ae::ScoreItemsOptions score_items;
  CLI::App* score_cmd = app.add_subcommand(
      "score", "Score predicted coefficients against the GT: render, landmarks, metrics");
  AddAvatarOption(score_cmd, &score.avatar, &score.avatar_descriptor);
  AddAnchorOptions(score_cmd, &score.anchors);
  score_cmd->add_option("--vertex-sets", score.vertex_sets,
                        "Vertex sets JSON for LVE/MVE/FDD (default: NAME.vertex_sets.json beside "
                        "the glTF, else the lips/skin materials, else derived from the anchors)");
  score_cmd->add_option("--gt", score.gt, "GT coefficients: .npy, .npz, .csv or .json");
  score_cmd->add_option("--pred", score.pred, "Predicted coefficients: .npy, .npz, .csv or .json")
      ->required();
  score_cmd->add_option("--gt-format", score.gt_format,
                        "npy, npz, csv or json (default: by extension)");
  score_cmd->add_option("--pred-format", score.pred_format,
                        "npy, npz, csv or json (default: by extension)");
  score_cmd->add_option("--frames", score.frames, "Half-open frame range A:B (default: all)");
  score_cmd->add_flag("--trim", score.trim,
                      "Score the common length when GT and prediction differ");
  score_cmd->add_option("--fps", score.fps, "Frame rate of a file that states none, Hz")
      ->capture_default_str();
  score_cmd->add_option("--gt-fps", score.gt_fps,
                        "GT rate when the file states none (default: --fps)");
  score_cmd->add_option("--pred-fps", score.pred_fps,
                        "Prediction rate when the file states none (default: --fps)");
  score_cmd->add_option("--score-fps", score.score_fps,
                        "Scoring rate: both are linearly resampled to it (default: the GT's)");
  score_cmd->add_option("--timecode-fps", score.timecode_fps,
                        "CSV timecode rate, Hz (default: inferred from the frame field)");
  score_cmd->add_flag("--ignore-unknown", score.ignore_unknown,
                      "Ignore named columns the avatar lacks (else an error listing them)");
  score_cmd->add_option("--spp", score.render.spp, "Samples per pixel: 1, 4 or 16")
      ->capture_default_str();
  score_cmd->add_option("--embree-isa", score.render.embree_isa,
                        "Embree kernel set: sse2, sse4.2, avx, avx2 or avx512 (default: the best "
                        "this CPU runs; pin it to compare results across CPU generations)");
  score_cmd->add_option("--threads", score.render.threads, "Frame workers (0 = all cores)")
      ->capture_default_str();
  score_cmd->add_option("--width", score.render.width, "Render width, px")->capture_default_str();
  score_cmd->add_option("--height", score.render.height, "Render height, px")
      ->capture_default_str();
  score_cmd->add_flag("--shadows", score.render.shadows, "Trace shadow rays");
  score_cmd->add_option("--detector", score.detector, "image (OpenCV on the renders) or oracle")
      ->capture_default_str();
  score_cmd->add_option(
      "--landmark-model", score.landmark_model,
      "Landmark model (default: NAME.kazemi.dat beside the avatar, else the installed one)");
  score_cmd->add_flag("--refine", score_refine,
                      "Ceres shape-model refinement after the image detector");
  score_cmd->add_flag("--no-refine", score_no_refine, "No Ceres refinement (the default)");
  score_cmd->add_flag("--full-frames", score.full_frames,
                      "Render whole frames before the image detector runs (default: trace "
                      "only the pixels it reads; same landmarks, bit for bit)");
  AddTrackIntervalOption(score_cmd, &score.track_interval);
  score_cmd
      ->add_option("--closure-threshold", score.closure_threshold_px,
                   "Lip closure: every inner-lip pair within this many px")
      ->capture_default_str();
  score_cmd
      ->add_option("--event-tolerance", score.summary.event_tolerance_frames,
                   "Closure events match within this many frames")
      ->capture_default_str();
  score_cmd
      ->add_option("--bootstrap", score.summary.bootstrap.resamples,
                   "Bootstrap resamples for 95% intervals")
      ->capture_default_str();
  score_cmd
      ->add_option("--block", score.summary.bootstrap.block_frames,
                   "Bootstrap block length, frames")
      ->capture_default_str();
  score_cmd->add_option("--seed", score.summary.bootstrap.seed, "Bootstrap seed")
      ->capture_default_str();
  score_cmd->add_flag("--no-ci", score_no_ci, "No confidence intervals");
  score_cmd->add_option("--name", score.model_name, "Model label (default: the --pred file stem)");
  score_cmd->add_option("--id", score.sequence_id, "Sequence id (default: the --gt file stem)");
  score_cmd->add_option("--subject", score.subject, "Subject label (default: the avatar name)");
  score_cmd->add_option("--task", score.task, "Task label, e.g. descriptive");
  score_cmd->add_option("--cache", score.cache_dir,
                        "GT landmark cache folder (default: $AVATAR_EVAL_CACHE or "
                        "~/.cache/avatar-eval)");
  score_cmd->add_flag("--no-cache", score_no_cache, "Neither read nor write the GT cache");
  score_cmd->add_flag("--gt-only", score_gt_only,
                      "Only fill the GT cache entry (no --pred needed): batch runs render "
                      "each GT once");
  score_cmd->add_option("--out", score.out, "Results folder (results.json + per-frame arrays)");
  score_cmd->add_option(
      "--items", score_items.items,
      "Score every item of this file (pipeline/scoring/score_items.h) in one process, "
      "with the other flags; --gt, --pred, --frames, --out etc. come from it");
  score_cmd->add_flag("--skip-fresh", score_items.skip_fresh,
                      "With --items: skip an item whose results.json is newer than its GT, "
                      "prediction and every --newer-than file (and lock ITEMS.lock)");
  score_cmd->add_flag("--count-stale", score_items.count_stale,
                      "With --items --skip-fresh: print how many items are stale and exit");
  score_cmd->add_option("--newer-than", score_items.newer_than,
                        "With --items --skip-fresh: results must also be newer than this file");
  score_cmd->add_option("--batch-progress", score_items.batch_progress,
                        "With --items: show the progress of the whole batch whose items files "
                        "are in this folder (shards done/total, frames/s, ETA; one line a "
                        "minute when not on a terminal) instead of a line per item");
  score_cmd->get_option("--pred")->required(false);

  // table
  ae::TableJobOptions table;
  bool table_no_ci = false;
  CLI::App* table_cmd =
      app.add_subcommand("table", "Render results.json files as the paper's tables");
  table_cmd->add_option("results", table.results, "results.json files (one row each)")->required();
  table_cmd->add_option("--format", table.table.format, "md, csv or latex")->capture_default_str();
  table_cmd->add_option("--by", table.by, "pooled, task, subject or sequence")
      ->capture_default_str();
  table_cmd->add_option("--columns", table.columns,
                        "Metric names (default: Table 1, or each region of the results' scheme)");
  table_cmd->add_option("--digits", table.table.digits, "Significant digits")
      ->capture_default_str();
  table_cmd->add_flag("--no-ci", table_no_ci, "Values only, no intervals");
  table_cmd->add_option("--title", table.table.title, "Heading / caption");
  table_cmd->add_option("--out", table.out, "Write the table here (default: stdout)");

  // merge
  ae::MergeJobOptions merge;
  CLI::App* merge_cmd = app.add_subcommand(
      "merge", "Merge results (frame-range shards, sequences) of one model, exactly");
  merge_cmd->add_option("results", merge.results, "results.json files")->required();
  merge_cmd->add_option("--out", merge.out, "Results folder to write")->required();
  merge_cmd->add_option("--name", merge.model_name, "Model label for the merged results");

  // compare
  ae::CompareJobOptions compare;
  CLI::App* compare_cmd = app.add_subcommand(
      "compare", "Paired comparison of two models on the same sequences (B - A with 95% CI)");
  compare_cmd->add_option("a", compare.a, "results.json of model A")->required();
  compare_cmd->add_option("b", compare.b, "results.json of model B")->required();
  compare_cmd->add_option("--format", compare.format, "md or csv")->capture_default_str();

  // plan
  ae::BatchPlanOptions plan;
  CLI::App* plan_cmd = app.add_subcommand(
      "plan", "Make fragment for a manifest (used by Makefile.eval): GT, score, merge rules");
  plan_cmd->add_option("--manifest", plan.manifest, "Manifest JSON (see README)")->required();
  plan_cmd->add_option("--out", plan.out, "Fragment to write, e.g. eval/plan.mk")->required();
  plan_cmd
      ->add_option("--shard-frames", plan.shard_frames,
                   "Split sequences into shards of this many frames (0 = whole)")
      ->capture_default_str();
  plan_cmd->add_option("--frames", plan.frames, "Score only this range A:B of every sequence");
  plan_cmd->add_option("--timecode-fps", plan.timecode_fps,
                       "CSV timecode rate, Hz, passed to score and video (default: inferred)");

  // check and compare-images: exit codes follow diff (kExitCheckTrouble).
  ae::CheckOptions check;
  CLI::App* check_cmd = app.add_subcommand(
      "check", "Compare results.json against a baseline: exit 0 same, 1 regressed, 2 trouble");
  check_cmd
      ->add_option("--baseline", check.baseline,
                   "Baseline results.json, or a folder of <model>.json")
      ->required();
  check_cmd
      ->add_option("--results", check.results,
                   "New results.json, or a folder of <model>/results.json (or <model>.json)")
      ->required();
  check_cmd->add_option("--tolerances", check.tolerances,
                        "Tolerances JSON (default: abs 0, rel 0, up to float noise)");
  check_cmd->add_option("--junit", check.junit, "Also write a JUnit XML report here");
  check_cmd->add_option("--markdown", check.markdown,
                        "Also write a Markdown summary here (pull-request comment, job summary)");
  check_cmd->add_option("--json", check.json, "Also write the verdict as JSON here");
  {
    std::string names;
    for (const auto& [name, what] : ae::ComparabilityCategories())
      names += (names.empty() ? "" : "; ") + name + ": " + what;
    check_cmd
        ->add_option("--allow", check.allow,
                     "Let these differ between baseline and results and compare anyway "
                     "(comma-separated, repeatable): " +
                         names)
        ->delimiter(',');
  }
  check_cmd->add_flag("--changes", check.changes_only,
                      "Only list what differs in test data, instrument and provenance "
                      "(commands included), exit 0: what a new baseline changes");

  ae::CompareImagesOptions cmp;
  CLI::App* cmp_cmd = app.add_subcommand(
      "compare-images", "Compare two images or folders like idiff: exit 0 pass, 1 fail, 2 trouble");
  cmp_cmd->add_option("--reference", cmp.reference, "Reference image or folder")->required();
  cmp_cmd->add_option("--test", cmp.test, "Image or folder under test")->required();
  cmp_cmd->add_option("--fail", cmp.fail, "A pixel fails if a channel differs by more")
      ->capture_default_str();
  cmp_cmd->add_option("--failpercent", cmp.fail_percent, "% of failing pixels allowed")
      ->capture_default_str();
  cmp_cmd->add_option("--warn", cmp.warn, "A pixel warns if a channel differs by more")
      ->capture_default_str();
  cmp_cmd->add_option("--warnpercent", cmp.warn_percent, "% of warning pixels allowed")
      ->capture_default_str();
  cmp_cmd->add_option("--hardfail", cmp.hard_fail, "Fail if any channel differs by more")
      ->capture_default_str();
  cmp_cmd->add_option("--diff", cmp.diff,
                      "Write the difference image (scaled so its max is 1) here; a folder "
                      "in folder mode");

  // video
  ae::VideoJobOptions video;
  bool video_no_overlay = false, video_refine = false, video_no_refine = false;
  CLI::App* video_cmd = app.add_subcommand(
      "video", "Side-by-side comparison video (GT | predictions) with landmarks and errors, MP4");
  AddAvatarOption(video_cmd, &video.avatar, &video.avatar_descriptor);
  AddAnchorOptions(video_cmd, &video.anchors);
  video_cmd->add_option("--gt", video.gt, "GT coefficients: .npy, .npz, .csv or .json")->required();
  video_cmd
      ->add_option("--pred", video.preds,
                   "Predicted coefficients: .npy, .npz, .csv or .json (repeatable)")
      ->required();
  video_cmd->add_option("--gt-format", video.gt_format,
                        "npy, npz, csv or json (default: by extension)");
  video_cmd->add_option("--pred-format", video.pred_format,
                        "npy, npz, csv or json, every --pred (default: by extension)");
  video_cmd->add_option("--label", video.labels,
                        "Panel label per --pred (repeatable; default: the file stem, or its "
                        "folder when the stem is the GT's)");
  video_cmd->add_option("--audio", video.audio, "Audio to mux (cut/padded to the video's span)");
  video_cmd
      ->add_option("--fps-in,--fps", video.fps_in,
                   "Frame rate of a file that states none, Hz (a .npy); CSV timecodes, JSON "
                   "exportFps and npz fps take precedence")
      ->capture_default_str();
  video_cmd->add_option("--gt-fps", video.gt_fps,
                        "GT rate when the file states none (default: --fps-in)");
  video_cmd->add_option("--pred-fps", video.pred_fps,
                        "Prediction rate when a file states none (default: --fps-in): one for "
                        "all, or one per --pred (repeatable)");
  video_cmd->add_option("--score-fps", video.score_fps,
                        "Input rate R: every sequence is linearly resampled to it (default: the "
                        "GT's)");
  video_cmd->add_option("--timecode-fps", video.timecode_fps,
                        "CSV timecode rate, Hz (default: inferred from the frame field)");
  video_cmd->add_flag("--ignore-unknown", video.ignore_unknown,
                      "Ignore named columns the avatar lacks (else an error listing them)");
  video_cmd
      ->add_option("--fps-out", video.fps_out,
                   "Video frame rate; frame k shows input frame round(k * R / fps_out)")
      ->capture_default_str();
  video_cmd->add_option("--frames", video.frames, "Half-open input frame range A:B (default: all)");
  video_cmd->add_option("--detector", video.detector, "oracle or image (OpenCV on the renders)")
      ->capture_default_str();
  video_cmd->add_option(
      "--landmark-model", video.landmark_model,
      "Image landmark model (default: NAME.kazemi.dat beside the avatar, else the installed one)");
  AddTrackIntervalOption(video_cmd, &video.track_interval);
  video_cmd->add_flag("--refine", video_refine,
                      "Ceres shape-model refinement after the image detector");
  video_cmd->add_flag("--no-refine", video_no_refine, "No Ceres refinement (the default)");
  video_cmd->add_flag("--no-overlay", video_no_overlay, "Do not draw the landmarks");
  video_cmd
      ->add_option("--closure-threshold", video.closure_threshold_px,
                   "Lips closed when every inner-lip pair is within this many px")
      ->capture_default_str();
  video_cmd->add_option("--window", video.window_seconds, "Error strip shows +- this many s")
      ->capture_default_str();
  video_cmd->add_option("--spp", video.spp, "Samples per pixel: 1, 4 or 16")->capture_default_str();
  video_cmd->add_option("--threads", video.threads, "Frame workers (0 = all cores)")
      ->capture_default_str();
  video_cmd->add_option("--scale", video.scale, "Panel = 960x640 render x this")
      ->capture_default_str();
  video_cmd->add_option("--crf", video.crf, "libx264 quality (lower = better)")
      ->capture_default_str();
  video_cmd->add_option("--ffmpeg", video.ffmpeg, "ffmpeg program (name on $PATH or path)")
      ->capture_default_str();
  video_cmd->add_option("--out", video.out, "Output .mp4")->required();

  // worst-frames
  ae::WorstFramesOptions worst;
  CLI::App* worst_cmd = app.add_subcommand(
      "worst-frames", "PNG gallery of the frames with the largest per-frame error (GT over pred)");
  worst_cmd->add_option("--results", worst.results, "results.json of a scoring run")->required();
  worst_cmd->add_option("--sequence", worst.sequence, "Sequence id (default: all sequences)");
  worst_cmd->add_option("--n", worst.n, "Frames to show")->capture_default_str();
  worst_cmd->add_option("--metric", worst.metric, "Region of the results' scheme, or all")
      ->capture_default_str();
  worst_cmd->add_option("--scale", worst.scale, "Cell = render x this")->capture_default_str();
  worst_cmd->add_option("--threads", worst.threads, "Render threads (0 = all cores)")
      ->capture_default_str();
  worst_cmd->add_option("--out", worst.out, "Gallery .png")->required();
  AddAnchorOptions(worst_cmd, &worst.anchors);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "avatar-eval: usage error: %s (see avatar-eval --help)\n", what.c_str());
    return ae::kExitUsage;
  }

  try {
    if (*render_cmd) {
      const ae::RenderJobResult r = ae::RunRenderJob(render);
      if (!r.warning.empty()) std::fprintf(stderr, "avatar-eval: warning: %s\n", r.warning.c_str());
      std::fprintf(stderr, "rendered %ld frames to %s in %.2f s (%.1f frames/s)\n", r.frames,
                   render.out_dir.c_str(), r.seconds, r.frames / r.seconds);
    } else if (*decode_cmd) {
      const ae::DecodeJobResult r = ae::RunDecodeJob(decode);
      if (!r.warning.empty()) std::fprintf(stderr, "avatar-eval: warning: %s\n", r.warning.c_str());
      std::fprintf(stderr, "decoded %ld frames (%ld vertices%s) to %s in %.2f s\n", r.frames,
                   r.vertices,
                   r.texture_width ? (", texture " + std::to_string(r.texture_width) + "x" +
                                      std::to_string(r.texture_height))
                                         .c_str()
                                   : "",
                   decode.out_dir.c_str(), r.seconds);
    } else if (*sheet_cmd) {
      const auto [w, h] = ae::WriteContactSheet(sheet);
      std::fprintf(stderr, "wrote %s (%dx%d)\n", sheet.out.c_str(), w, h);
    } else if (*lmk_cmd) {
      if (lmk_refine && lmk_no_refine) throw ae::UsageError("--refine and --no-refine: pass one");
      lmk.refine = lmk_refine;
      const ae::LandmarksJobResult r = ae::RunLandmarksJob(lmk);
      if (!r.warning.empty()) std::fprintf(stderr, "avatar-eval: warning: %s\n", r.warning.c_str());
      std::fprintf(stderr,
                   "landmarks of %ld frames (face found on %ld, %ld tracked from the previous "
                   "frame) to %s.npy in %.2f s\n",
                   r.frames, r.found, r.tracked, r.prefix.c_str(), r.seconds);
    } else if (*train_cmd) {
      train.mirror = !train_no_mirror;
      train.set.mix = ae::ParseDistributionMix(train_mix, "--mix");
      const ae::TrainLandmarksResult r = ae::RunTrainLandmarksJob(train);
      std::string per = train.set.expressions.empty() ? "" : "rows of " + train.set.expressions;
      for (const auto& [d, n] : r.renders_per_distribution)
        per +=
            (per.empty() ? "" : ", ") + std::to_string(n) + " " + ae::ExpressionDistributionName(d);
      std::fprintf(stderr,
                   "trained %s (%ld bytes, %d samples from %d renders: %s; render %.0f s, train "
                   "%.0f s)\n",
                   r.model_path.c_str(), r.model_bytes, r.samples, r.renders, per.c_str(),
                   r.render_seconds, r.train_seconds);
    } else if (*crops_cmd) {
      crops.mirror = !crops_no_mirror;
      crops.set.mix = ae::ParseDistributionMix(crops_mix, "--mix");
      const ae::LandmarkCropsResult r = ae::RunLandmarkCropsJob(crops);
      std::fprintf(stderr,
                   "wrote %ld patches of %d points from %d renders (%d without a face) to %s in "
                   "%.0f s\n",
                   r.patches, r.points, r.renders, r.faces_missed, r.out.c_str(), r.seconds);
    } else if (*bench_cmd) {
      bench.parts = !bench_no_parts;
      bench.cnn = !bench_no_cnn;
      if (!bench_distributions.empty()) {
        bench.distributions.clear();
        for (const std::string& d : bench_distributions)
          bench.distributions.push_back(ae::ParseExpressionDistribution(d, "--distribution"));
      }
      std::cout << ae::RunBenchLandmarksJob(bench).table;
    } else if (*score_cmd) {
      if (score_refine && score_no_refine)
        throw ae::UsageError("--refine and --no-refine: pass one");
      score.refine = score_refine;
      score.use_cache = !score_no_cache;
      if (score_no_ci) score.summary.bootstrap.resamples = 0;
      if (score_items.items.empty() && score.gt.empty())
        throw ae::UsageError("--gt: required (or --items)");
      if (!score_items.items.empty()) {
        for (const char* flag : {"--gt", "--pred", "--frames", "--out", "--name", "--id",
                                 "--subject", "--task", "--gt-only"})
          if (score_cmd->count(flag) > 0)
            throw ae::UsageError(std::string("--items: ") + flag +
                                 " comes from the items file, not the command line");
        score_items.shared = score;
        const bool batch = !score_items.batch_progress.empty();
        const ae::ScoreItemsResult r = ae::RunScoreItems(
            score_items,
            [batch](int k, int n, const ae::ScoreItem& it, const ae::ScoreJobResult* res) {
              if (res && !batch) {
                std::fprintf(stderr, "[%d/%d] scored %s (%ld frames, %.1f frames/s)\n", k + 1, n,
                             it.out.c_str(), res->frames,
                             res->seconds > 0 ? res->frames / res->seconds : 0.0);
              }
            });
        if (score_items.count_stale) {
          std::printf("%d\n", r.stale);
          return ae::kExitOk;
        }
        for (const std::string& w : r.warnings)
          std::fprintf(stderr, "avatar-eval: warning: %s\n", w.c_str());
        // A run that found everything fresh (make's later shards of the
        // same items file) says nothing.
        if (r.scored > 0 && !batch)
          std::fprintf(stderr, "%s: %d items, %d scored (%ld frames), %d fresh, in %.1f s\n",
                       score_items.items.c_str(), r.items, r.scored, r.frames, r.fresh, r.seconds);
      } else if (score_gt_only) {
        bool cached = false;
        std::vector<std::string> notes;
        const std::string entry = ae::PrepareGtCache(score, &cached, &notes);
        for (const std::string& w : notes)
          std::fprintf(stderr, "avatar-eval: warning: %s\n", w.c_str());
        std::fprintf(stderr, "GT landmarks %s: %s\n", cached ? "already cached" : "cached",
                     entry.c_str());
      } else {
        if (score.pred.empty()) throw ae::UsageError("--pred: required (or --gt-only)");
        const ae::ScoreJobResult r = ae::RunScoreJob(score);
        for (const std::string& w : r.warnings)
          std::fprintf(stderr, "avatar-eval: warning: %s\n", w.c_str());
        std::cout << ae::ScoreSummaryText(r);
        if (!score.out.empty()) std::fprintf(stderr, "wrote %s/results.json\n", score.out.c_str());
      }
    } else if (*table_cmd) {
      table.table.intervals = !table_no_ci;
      const std::string text = ae::RunTableJob(table);
      if (table.out.empty()) std::cout << text;
    } else if (*merge_cmd) {
      const ae::MergeJobResult r = ae::RunMergeJob(merge);
      std::fprintf(stderr, "merged %d sequences (%ld frames) into %s\n", r.sequences, r.frames,
                   r.results_json.c_str());
    } else if (*compare_cmd) {
      std::cout << ae::RunCompareJob(compare);
    } else if (*plan_cmd) {
      const ae::BatchPlanResult r = ae::RunBatchPlan(plan);
      std::fprintf(stderr, "planned %d models x %d sequences (%d shards) in %s\n", r.models,
                   r.sequences, r.shards, plan.out.c_str());
    } else if (*check_cmd) {
      const ae::CheckRun r = ae::RunCheck(check);
      std::cout << r.report;
      if (check.changes_only) return ae::kExitOk;
      if (r.incomparable) {
        std::string what;
        for (const ae::ModelCheck& m : r.models)
          if (!m.result.incomparable.empty())
            what += (what.empty() ? "" : "; ") + (r.models.size() > 1 ? m.model + ": " : "") +
                    m.result.incomparable;
        if (!r.model_differences.empty())
          what += (what.empty() ? "" : "; ") + std::string("differs in ") +
                  ae::SummarizeCategories(r.model_differences);
        std::fprintf(stderr,
                     "avatar-eval: error: %s and %s are not the same evaluation: %s "
                     "(see the table; --allow to compare anyway)\n",
                     check.baseline.c_str(), check.results.c_str(), what.c_str());
        return ae::kExitCheckTrouble;
      }
      return r.regression ? ae::kExitRegression : ae::kExitOk;
    } else if (*cmp_cmd) {
      const ae::CompareImagesResult r = ae::RunCompareImages(cmp);
      std::cout << r.report;
      return r.fail ? ae::kExitRegression : ae::kExitOk;
    } else if (*video_cmd) {
      video.overlay = !video_no_overlay;
      if (video_refine && video_no_refine)
        throw ae::UsageError("--refine and --no-refine: pass one");
      video.refine = video_refine;
      const ae::VideoJobResult r = ae::RunVideoJob(video);
      for (const std::string& w : r.warnings)
        std::fprintf(stderr, "avatar-eval: warning: %s\n", w.c_str());
      std::fprintf(stderr, "wrote %s (%dx%d, %ld frames, %.2f s%s) in %.1f s\n", r.out.c_str(),
                   r.width, r.height, r.frames, r.duration, r.audio ? ", with audio" : "",
                   r.seconds);
    } else if (*worst_cmd) {
      const ae::WorstFramesResult r = ae::RunWorstFramesJob(worst);
      for (const ae::WorstFrame& f : r.frames)
        std::printf("%s\t%ld\t%.6g\n", f.sequence.c_str(), f.frame, f.error);
      std::fprintf(stderr, "wrote %s (%dx%d, %zu frames)\n", r.out.c_str(), r.width, r.height,
                   r.frames.size());
    } else if (*anchor_cmd) {
      const ae::AnchorJobResult r = ae::RunAnchorJob(anchor);
      std::cout << ae::AnchorSummaryText(r);
      for (const std::string& w : r.warnings)
        std::fprintf(stderr, "avatar-eval: warning: %s\n", w.c_str());
      std::fprintf(stderr, "wrote %s (%zu anchors, scheme %s) in %.1f s\n", anchor.out.c_str(),
                   r.fit.anchors.size(), r.scheme.c_str(), r.seconds);
    } else if (*info_cmd) {
      const ae::Avatar avatar = ae::LoadAvatar(ae::ResolveAvatar(info_avatar));
      if (info_coeffs.empty())
        std::cout << ae::DescribeAvatar(avatar);
      else
        std::cout << ae::DescribeSequenceMapping(info_coeffs, avatar, info_sequence);
    }
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "avatar-eval: error: %s\n", e.what());
    if (*check_cmd || *cmp_cmd) return ae::kExitCheckTrouble;
    return ae::ExitCodeFor(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avatar-eval: internal error: %s\n", e.what());
    if (*check_cmd || *cmp_cmd) return ae::kExitCheckTrouble;
    return ae::kExitInternal;
  }
  return ae::kExitOk;
}
