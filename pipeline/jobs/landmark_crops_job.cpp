#include "pipeline/jobs/landmark_crops_job.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "assets/expression_sampler.h"
#include "decoder/atomic_file.h"
#include "decoder/error.h"
#include "decoder/npy.h"
#include "landmarks/cnn_part.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/staged_output.h"
#include "pipeline/jobs/landmarks_job.h"

namespace ae {

std::string LandmarkCropsOptions::Validate() const {
  if (out.empty()) return "--out: the output folder is required";
  if (region.empty()) return "--region: required";
  if (patch_size < 8 || patch_size > 256 || patch_size % 2 != 0)
    return "--patch-size = " + std::to_string(patch_size) + ": must be even, in [8, 256]";
  if (scale < 1 || scale > 8) return "--scale = " + std::to_string(scale) + ": must be in [1, 8]";
  if (cnn_stages < 0 || cnn_stages > 8)
    return "--cnn-stages = " + std::to_string(cnn_stages) + ": must be in [0, 8]";
  if (jitter_copies < 0 || jitter_copies > 16)
    return "--jitter-copies = " + std::to_string(jitter_copies) + ": must be in [0, 16]";
  if (!(jitter_px >= 0 && jitter_px <= 64))
    return "--jitter-px = " + std::to_string(jitter_px) + ": must be in [0, 64]";
  return set.Validate();
}

LandmarkCropsResult RunLandmarkCropsJob(const LandmarkCropsOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::string model = o.model.empty() ? DefaultLandmarkModelPath() : o.model;

  LandmarkCropsResult result;
  std::unique_ptr<LandmarkDetector> detector;
  std::vector<int> indices, mirror_map;
  std::string scheme_name;
  const int p = o.patch_size;
  const int block = p * o.scale;
  const float half = 0.5f * static_cast<float>(block);
  std::vector<uint8_t> patches;
  std::vector<float> offsets, initial, points;
  std::vector<int64_t> samples;
  ExpressionSampler jitter(o.set.jitter_seed * 0x9E3779B97F4A7C15ull + 77);
  Image flipped;
  std::vector<float> xy, flipped_oracle;
  std::vector<uint8_t> flipped_vis;

  auto add = [&](const LabelledRender& r, const Image& image, const float* oracle,
                 const uint8_t* vis, int mirrored) {
    xy.assign(2 * r.points, 0.0f);
    if (!detector->Detect(image, xy.data())) {
      ++result.faces_missed;
      return;
    }
    for (int c = 0; c <= o.jitter_copies; ++c) {
      for (size_t k = 0; k < indices.size(); ++k) {
        const int i = indices[k];
        float x = xy[2 * i], y = xy[2 * i + 1];
        if (c > 0) {
          x += static_cast<float>(o.jitter_px * jitter.Normal());
          y += static_cast<float>(o.jitter_px * jitter.Normal());
        }
        int x0 = 0, y0 = 0;
        if (!CnnPatchCorner(x, y, block, &x0, &y0))
          throw InternalError("landmark-crops: non-finite estimate of point " + std::to_string(i) +
                              " in frame " + std::to_string(r.frame));
        AppendCnnPatch(image, x0, y0, p, o.scale, &patches);
        const float cx = static_cast<float>(x0) + half, cy = static_cast<float>(y0) + half;
        offsets.push_back((oracle[2 * i] - cx) / half);
        offsets.push_back((oracle[2 * i + 1] - cy) / half);
        initial.push_back((xy[2 * i] - cx) / half);
        initial.push_back((xy[2 * i + 1] - cy) / half);
        points.push_back(x);
        points.push_back(y);
        const int64_t row[7] = {r.avatar, r.frame, static_cast<int64_t>(r.distribution),
                                mirrored, c,       static_cast<int64_t>(k),
                                vis[i]};
        samples.insert(samples.end(), row, row + 7);
        ++result.patches;
      }
    }
    ++result.samples;
  };

  const long total = static_cast<long>(o.set.frames_per_avatar) * o.set.avatars.size();
  std::unique_ptr<Progress> progress;
  if (!o.quiet) progress = std::make_unique<Progress>("landmark-crops", total);
  ForEachLabelledRender(o.set, [&](const LabelledRender& r) {
    if (!detector) {
      const LandmarkScheme& scheme = *r.scheme;
      scheme_name = scheme.name;
      indices = scheme.Indices(o.region);
      if (indices.empty())
        throw UsageError("--region = '" + o.region + "': scheme " + scheme.name +
                         " has no such region");
      mirror_map = scheme.MirrorMap();
      DetectorOptions d;
      d.model = model;
      d.parts = InstalledPartModels(model, scheme);
      if (o.cnn_stages > 0) {
        // The installed stages' naming (InstalledCnnPartModels).
        for (int stage = 1; stage <= o.cnn_stages; ++stage) {
          const std::string path =
              model + "." + o.region + ".cnn" + std::to_string(stage) + ".onnx";
          if (!std::filesystem::exists(path))
            throw UsageError("--cnn-stages = " + std::to_string(o.cnn_stages) + ": " + path +
                             " does not exist");
          d.cnn_parts.push_back(PartModel{path, indices});
        }
      }
      detector = std::make_unique<LandmarkDetector>(d);
      if (detector->points() != r.points)
        throw InputError(model + ": model has " + std::to_string(detector->points()) +
                         " landmarks, scheme " + scheme.name + " has " + std::to_string(r.points));
      result.points = static_cast<int>(indices.size());
    } else if (r.scheme->name != scheme_name) {
      throw InputError("landmark-crops: " + o.set.avatars[r.avatar] + ": scheme " + r.scheme->name +
                       ", the first avatar's is " + scheme_name);
    }
    add(r, *r.image, r.oracle_xy, r.oracle_visibility, 0);
    if (o.mirror) {
      MirrorImage(*r.image, &flipped);
      MirrorLandmarks(r.oracle_xy, r.oracle_visibility, r.points, mirror_map, r.image->width,
                      &flipped_oracle, &flipped_vis);
      add(r, flipped, flipped_oracle.data(), flipped_vis.data(), 1);
    }
    ++result.renders;
    if (progress) progress->Update(result.renders);
  });
  if (progress) progress->Finish();

  const size_t n = static_cast<size_t>(result.patches);
  StagedOutput staged(o.out);
  WriteNpyU8(staged.Path("patches.npy"), {n, static_cast<size_t>(p), static_cast<size_t>(p), 3},
             patches.data());
  WriteNpy(staged.Path("offsets.npy"), {n, 2}, offsets.data());
  WriteNpy(staged.Path("initial.npy"), {n, 2}, initial.data());
  WriteNpy(staged.Path("points.npy"), {n, 2}, points.data());
  WriteNpyI64(staged.Path("samples.npy"), {n, 7}, samples.data());
  nlohmann::json j;
  j["format"] = "avatar-eval-landmark-crops";
  j["version"] = 1;
  j["model"] = model;
  j["modelHash"] = detector ? detector->model_hash() : "";
  j["cnnStages"] = o.cnn_stages;
  j["scheme"] = scheme_name;
  j["region"] = o.region;
  j["indices"] = indices;
  j["patchSize"] = p;
  j["scale"] = o.scale;
  j["jitterCopies"] = o.jitter_copies;
  j["jitterPx"] = o.jitter_px;
  j["mirror"] = o.mirror;
  j["avatars"] = o.set.avatars;
  j["framesPerAvatar"] = o.set.frames_per_avatar;
  j["mix"] = FormatDistributionMix(o.set.mix);
  j["expressionSeed"] = o.set.expression_seed;
  j["jitterSeed"] = o.set.jitter_seed;
  j["renders"] = result.renders;
  j["samples"] = result.samples;
  j["patches"] = result.patches;
  j["facesMissed"] = result.faces_missed;
  WriteFileAtomic(staged.Path("crops.json"), j.dump(1) + "\n");
  staged.Commit();
  result.out = o.out;
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace ae
