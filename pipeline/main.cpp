// avatar-eval: the command-line front end. Parses arguments into the options
// struct of one library function, calls it, and maps errors to exit codes
// (pipeline/exit_codes.h). No logic lives here.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "assets/builtin.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "pipeline/avatar_info.h"
#include "pipeline/bench_landmarks_job.h"
#include "pipeline/contact_sheet.h"
#include "pipeline/exit_codes.h"
#include "pipeline/landmarks_job.h"
#include "pipeline/render_job.h"
#include "pipeline/train_landmarks_job.h"

namespace {

constexpr const char* kVersion = "0.1.0";

std::string BuiltinList() {
  std::string s;
  for (const std::string& n : ae::BuiltinAvatarNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void AddAvatarOption(CLI::App* app, std::string* avatar) {
  app->add_option("--avatar", *avatar,
                  "Built-in avatar name (" + BuiltinList() +
                      ") or path to a .gltf/.glb; default: the first built-in");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avatar-eval: render-based scoring of facial-animation models"};
  app.set_version_flag("--version", kVersion);
  app.require_subcommand(1);

  // render
  ae::RenderJobOptions render;
  CLI::App* render_cmd =
      app.add_subcommand("render", "Render a coefficient sequence (or named coefficients)");
  AddAvatarOption(render_cmd, &render.avatar);
  render_cmd->add_option("--coeffs", render.coeffs, "(T, D) coefficient sequence, .npy");
  render_cmd->add_option("--frames", render.frames, "Half-open frame range A:B (default: all)");
  render_cmd->add_option("--set", render.sets,
                         "NAME=VALUE coefficient setting (repeatable); without --coeffs renders "
                         "one frame from these alone");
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

  // info
  std::string info_avatar;
  CLI::App* info_cmd = app.add_subcommand("info", "Describe an avatar");
  AddAvatarOption(info_cmd, &info_avatar);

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
  bool lmk_no_refine = false;
  CLI::App* lmk_cmd =
      app.add_subcommand("landmarks", "Landmarks of a rendered sequence (or of existing renders)");
  AddAvatarOption(lmk_cmd, &lmk.avatar);
  lmk_cmd->add_option("--coeffs", lmk.coeffs, "(T, D) coefficient sequence, .npy");
  lmk_cmd->add_option("--frames", lmk.frames, "Half-open frame range A:B (default: all)");
  lmk_cmd->add_option("--set", lmk.sets, "NAME=VALUE coefficient setting (repeatable)");
  lmk_cmd->add_option("--images", lmk.images,
                      "Folder of PNG/EXR renders to run the image detector on, in name order");
  lmk_cmd->add_option("--detector", lmk.detector, "image (OpenCV, from pixels) or oracle")
      ->capture_default_str();
  lmk_cmd->add_option("--model", lmk.model, "Image landmark model (default: the installed one)");
  lmk_cmd->add_flag("--no-refine", lmk_no_refine, "Skip the Ceres shape-model refinement");
  lmk_cmd->add_option("--evaluator", lmk.evaluator, "native or opencv (same model, same points)")
      ->capture_default_str();
  lmk_cmd->add_option("--scheme", lmk.scheme, "Landmark scheme JSON (default: the avatar's)");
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
  train_cmd->add_option("--avatars", train.set.avatars, "Avatars to render (repeatable)")
      ->capture_default_str();
  train_cmd->add_option("--frames-per-avatar", train.set.frames_per_avatar, "Renders per avatar")
      ->capture_default_str();
  train_cmd->add_option("--expression-seed", train.set.expression_seed, "Expression sampler seed")
      ->capture_default_str();
  train_cmd->add_option("--jitter-seed", train.set.jitter_seed, "Pose/lighting jitter seed")
      ->capture_default_str();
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

  // bench-landmarks
  ae::BenchLandmarksOptions bench;
  bool bench_no_parts = false;
  CLI::App* bench_cmd = app.add_subcommand(
      "bench-landmarks", "Image landmarks vs the oracle on held-out renders: the issue-4 table");
  bench_cmd->add_option("--model", bench.model, "Model (default: the installed one)");
  bench_cmd->add_option("--frames-per-avatar", bench.set.frames_per_avatar, "Renders per avatar")
      ->capture_default_str();
  bench_cmd->add_option("--expression-seed", bench.set.expression_seed, "Expression sampler seed")
      ->capture_default_str();
  bench_cmd->add_option("--jitter-seed", bench.set.jitter_seed, "Pose/lighting jitter seed")
      ->capture_default_str();
  bench_cmd->add_option("--passes", bench.passes, "Facemark passes (1 or 2)")
      ->capture_default_str();
  bench_cmd->add_flag("--no-parts", bench_no_parts, "Without the second-stage part models");
  bench_cmd->add_option("--evaluator", bench.evaluator, "native or opencv")->capture_default_str();
  bench_cmd->add_flag("--quiet", bench.quiet, "No progress line");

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
      std::fprintf(stderr, "rendered %ld frames to %s in %.2f s (%.1f frames/s)\n", r.frames,
                   render.out_dir.c_str(), r.seconds, r.frames / r.seconds);
    } else if (*sheet_cmd) {
      const auto [w, h] = ae::WriteContactSheet(sheet);
      std::fprintf(stderr, "wrote %s (%dx%d)\n", sheet.out.c_str(), w, h);
    } else if (*lmk_cmd) {
      lmk.refine = !lmk_no_refine;
      const ae::LandmarksJobResult r = ae::RunLandmarksJob(lmk);
      std::fprintf(stderr, "landmarks of %ld frames (face found on %ld) to %s.npy in %.2f s\n",
                   r.frames, r.found, r.prefix.c_str(), r.seconds);
    } else if (*train_cmd) {
      train.mirror = !train_no_mirror;
      const ae::TrainLandmarksResult r = ae::RunTrainLandmarksJob(train);
      std::fprintf(stderr,
                   "trained %s (%ld bytes, %d samples from %d renders; render %.0f s, train "
                   "%.0f s)\n",
                   r.model_path.c_str(), r.model_bytes, r.samples, r.renders, r.render_seconds,
                   r.train_seconds);
    } else if (*bench_cmd) {
      bench.parts = !bench_no_parts;
      std::cout << ae::RunBenchLandmarksJob(bench).table;
    } else if (*info_cmd) {
      std::cout << ae::DescribeAvatar(ae::LoadAvatar(ae::ResolveAvatar(info_avatar)));
    }
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "avatar-eval: error: %s\n", e.what());
    return ae::ExitCodeFor(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avatar-eval: internal error: %s\n", e.what());
    return ae::kExitInternal;
  }
  return ae::kExitOk;
}
