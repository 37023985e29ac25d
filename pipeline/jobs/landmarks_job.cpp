#include "pipeline/jobs/landmarks_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/neural/neural_model.h"
#include "landmarks/landmarks.h"
#include "landmarks/oracle.h"
#include "landmarks/overlay.h"
#include "landmarks/scheme.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/sequence.h"
#include "pipeline/io/staged_output.h"
#include "pipeline/scoring/frame_landmarks.h"
#include "pipeline/scoring/model_provenance.h"
#include "render/image_io.h"
#include "render/visibility_scene.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> ImageFiles(const std::string& dir) {
  if (!fs::is_directory(dir)) throw IoError(dir + ": --images: not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".png" || ext == ".PNG" || ext == ".exr"))
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir + ": --images: no .png or .exr files");
  return files;
}

}  // namespace

std::string DefaultLandmarkModelPath() { return AssetDir() + "/landmarks/kazemi100.dat"; }

std::string LandmarkModelFor(const std::string& avatar_path) {
  const std::string beside = LandmarkModelBeside(avatar_path);
  std::error_code ec;
  return std::filesystem::is_regular_file(beside, ec) ? beside : DefaultLandmarkModelPath();
}

std::vector<PartModel> InstalledPartModels(const std::string& model, const LandmarkScheme& scheme) {
  std::vector<PartModel> parts;
  for (const std::string& region : scheme.regions) {
    const std::string path = model + "." + region + ".dat";
    if (fs::exists(path)) parts.push_back(PartModel{path, scheme.Indices(region)});
  }
  return parts;
}

std::vector<PartModel> InstalledCnnPartModels(const std::string& model,
                                              const LandmarkScheme& scheme) {
  std::vector<PartModel> parts;
  for (const std::string& region : scheme.regions)
    for (int stage = 1;; ++stage) {
      const std::string path = model + "." + region + ".cnn" + std::to_string(stage) + ".onnx";
      if (!fs::exists(path)) break;
      parts.push_back(PartModel{path, scheme.Indices(region)});
    }
  return parts;
}

std::string LandmarksJobOptions::Validate() const {
  if (out.empty()) return "--out: the output prefix is required";
  if (detector != "image" && detector != "oracle")
    return "--detector = '" + detector + "': must be image or oracle";
  if (!images.empty()) {
    if (detector == "oracle") return "--images: needs --detector image (no mesh to project)";
    if (!coeffs.empty() || !sets.empty()) return "--images: cannot be combined with --coeffs/--set";
  } else if (coeffs.empty() && sets.empty()) {
    return "--coeffs, --set or --images: one of them is required";
  }
  if (coeffs.empty() && !frames.empty()) return "--frames: needs --coeffs";
  if (std::string p = TrackIntervalProblem(track_interval); !p.empty()) return p;
  if (std::string p = refine_options.Validate(); !p.empty()) return p;
  if (std::string p = face.Validate(); !p.empty()) return p;
  if (evaluator != "native" && evaluator != "opencv")
    return "--evaluator = '" + evaluator + "': must be native or opencv";
  return render.Validate();
}

LandmarksJobResult RunLandmarksJob(const LandmarksJobOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();

  std::unique_ptr<LandmarkDetector> detector;
  ShapeModel shape_model;
  LandmarksInfo info;
  std::string model = o.model.empty() ? DefaultLandmarkModelPath() : o.model;
  // Made once the scheme is known (part models index it).
  // `avatar_path` empty: existing images, no avatar to check the model for.
  std::string model_warning;
  auto make_detector = [&](const LandmarkScheme& sch, const std::string& avatar_path) {
    if (o.detector != "image") {
      info.detector = "oracle";
      return;
    }
    if (o.model.empty() && !avatar_path.empty()) model = LandmarkModelFor(avatar_path);
    if (!avatar_path.empty())
      model_warning = CheckLandmarkModelFor(model, !o.model.empty(), avatar_path, sch.name);
    DetectorOptions d;
    d.model = model;
    d.face = o.face;
    d.evaluator = o.evaluator;
    d.parts = InstalledPartModels(model, sch);
    d.cnn_parts = InstalledCnnPartModels(model, sch);
    detector = std::make_unique<LandmarkDetector>(d);
    if (sch.size() != detector->points())
      throw InputError(model + ": model has " + std::to_string(detector->points()) +
                       " landmarks, scheme " + sch.name + " has " + std::to_string(sch.size()));
    info.detector = detector->id() + (o.refine ? "+ceres" : "") + TrackSuffix(o.track_interval);
    info.model_hash = detector->model_hash();
    if (o.refine) shape_model = ReadShapeModel(model + ".shape.npy");
  };

  Landmarks lm;
  std::unique_ptr<StagedOutput> overlays;
  if (!o.overlay_dir.empty()) overlays = std::make_unique<StagedOutput>(o.overlay_dir);
  LandmarkScheme scheme;
  LandmarksJobResult result;
  Image image;

  // Tracking: frame t from frame t - 1, from scratch at keyframes (t a
  // multiple of the interval), as score does.
  const bool tracking = o.detector == "image" && o.track_interval > 1;
  TrackState track;
  auto process = [&](int t, long frame_index, const Image& img, const float* oracle_xy,
                     const uint8_t* oracle_vis) {
    if (tracking && IsKeyframe(frame_index, o.track_interval)) track.Reset();
    float* xy = lm.frame_xy(t);
    uint8_t* vis = lm.frame_visibility(t);
    if (detector) {
      FullImageSource source(img);
      const bool found = tracking ? detector->Track(source, &track, xy) : detector->Detect(img, xy);
      result.tracked += detector->last_tracked() ? 1 : 0;
      if (found) {
        if (o.refine) RefineShape(shape_model, o.refine_options, xy, lm.points, xy);
        // The image detector reports every point it fits as visible: it has
        // no notion of occlusion.
        std::fill_n(vis, lm.points, 1);
        lm.found[t] = 1;
      } else {
        lm.SetMissing(t);
      }
    } else {
      std::copy_n(oracle_xy, 2 * lm.points, xy);
      std::copy_n(oracle_vis, lm.points, vis);
      lm.found[t] = 1;
    }
    result.found += lm.found[t];
    if (overlays) {
      Image canvas;
      canvas.width = img.width;
      canvas.height = img.height;
      canvas.rgb = img.rgb;
      if (lm.found[t]) DrawLandmarks(scheme, xy, vis, 3.0f, &canvas);
      char name[64];
      std::snprintf(name, sizeof(name), "frame_%06ld.png", frame_index);
      WritePng(overlays->Path(name), canvas);
    }
  };

  if (!o.images.empty()) {
    const std::vector<std::string> files = ImageFiles(o.images);
    scheme = LoadLandmarkScheme(SchemePath(
        o.anchors.scheme.empty() ? "avatar-eval-100" : o.anchors.scheme, o.anchors.scheme_dir));
    make_detector(scheme, "");
    Progress progress("landmarks", static_cast<long>(files.size()));
    for (size_t t = 0; t < files.size(); ++t) {
      image = ReadImage(files[t]);
      if (t == 0) {
        lm.Resize(static_cast<int>(files.size()), scheme.size());
        lm.image_width = image.width;
        lm.image_height = image.height;
      } else if (image.width != lm.image_width || image.height != lm.image_height) {
        throw InputError(files[t] + ": size " + std::to_string(image.width) + "x" +
                         std::to_string(image.height) + " differs from the first image's " +
                         std::to_string(lm.image_width) + "x" + std::to_string(lm.image_height));
      }
      process(static_cast<int>(t), static_cast<long>(t), image, nullptr, nullptr);
      progress.Update(static_cast<long>(t) + 1);
    }
    progress.Finish();
    info.source = "images " + o.images;
  } else {
    const std::string path = ResolveAvatar(o.avatar);
    // The oracle without overlays reads no pixels: as in score, positions
    // only and a visibility scene that refits only what can move (the same
    // points and flags as a render's, render/visibility_scene.h).
    const bool geometry_only = o.detector == "oracle" && !overlays;
    LoadOptions lo;
    lo.avatar_descriptor = o.avatar_descriptor;
    if (geometry_only && !IsNeuralAvatarPath(path)) {
      lo.load_images = false;
      lo.load_texture_basis = false;
    }
    Avatar avatar = LoadAvatar(path, lo);
    scheme = ApplyAvatarLandmarks(path, o.anchors, &avatar).scheme;
    make_detector(scheme, path);
    const CoefficientFrames frames(avatar, o.coeffs, o.frames, o.sets, o.sequence);
    result.warning = frames.warning();
    if (!model_warning.empty())
      result.warning += (result.warning.empty() ? "" : "; ") + model_warning;
    RenderOptions ro = o.render;
    // The detector reads colour only; the oracle's visibility is an occlusion ray.
    ro.aovs = false;
    const Decoder decoder(avatar, geometry_only ? DecodeOutputs::kPositions : DecodeOutputs::kAll);
    std::unique_ptr<Renderer> renderer;
    std::unique_ptr<VisibilityScene> visibility;
    if (geometry_only)
      visibility = std::make_unique<VisibilityScene>(avatar, decoder.MovingVertices(), ro);
    else
      renderer = std::make_unique<Renderer>(avatar, ro);
    Frame frame;
    std::vector<float> weights, oxy(2 * scheme.size());
    std::vector<uint8_t> ovis(scheme.size());
    lm.Resize(static_cast<int>(frames.size()), scheme.size());
    lm.image_width = ro.width;
    lm.image_height = ro.height;
    Progress progress("landmarks", frames.size());
    // Warm-up: the frames of the first track before the range, landmarked
    // into a scratch row and dropped.
    if (tracking) {
      Landmarks scratch;
      scratch.Resize(1, scheme.size());
      for (long t = TrackStart(frames.begin(), o.track_interval); t < frames.begin(); ++t) {
        frames.Weights(t, &weights);
        decoder.Decode(weights.data(), weights.size(), &frame, frames.context(), t);
        renderer->Render(frame, &image);
        if (IsKeyframe(t, o.track_interval)) track.Reset();
        FullImageSource source(image);
        detector->Track(source, &track, scratch.frame_xy(0));
      }
    }
    for (long t = frames.begin(); t < frames.end(); ++t) {
      frames.Weights(t, &weights);
      decoder.Decode(weights.data(), weights.size(), &frame, frames.context(), t);
      if (visibility) {
        visibility->Update(frame.positions);
        ProjectOracle(avatar, frame, *visibility, oxy.data(), ovis.data());
      } else {
        renderer->Render(frame, &image);
        if (!detector) ProjectOracle(avatar, frame, *renderer, oxy.data(), ovis.data());
      }
      process(static_cast<int>(t - frames.begin()), t, image, oxy.data(), ovis.data());
      progress.Update(t - frames.begin() + 1);
    }
    progress.Finish();
    info.source = path + (o.coeffs.empty() ? "" : " " + o.coeffs);
  }
  info.scheme = scheme.name;
  info.scheme_version = scheme.version;
  WriteLandmarks(o.out, lm, info);
  if (overlays) overlays->Commit();
  result.frames = lm.frames;
  result.prefix = o.out;
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace ae
