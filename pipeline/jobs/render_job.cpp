#include "pipeline/jobs/render_job.h"

#include <chrono>
#include <cstdio>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/sequence.h"
#include "pipeline/io/staged_output.h"
#include "render/image_io.h"

namespace ae {

std::string RenderJobOptions::Validate() const {
  if (format != "png" && format != "exr") return "--format = '" + format + "': must be png or exr";
  if (out_dir.empty()) return "--out: required";
  if (coeffs.empty() && !frames.empty()) return "--frames: needs --coeffs";
  return render.Validate();
}

RenderJobResult RunRenderJob(const RenderJobOptions& options) {
  if (std::string problem = options.Validate(); !problem.empty()) throw UsageError(problem);
  const auto t0 = std::chrono::steady_clock::now();

  LoadOptions lo;
  lo.avatar_descriptor = options.avatar_descriptor;
  const Avatar avatar = LoadAvatar(ResolveAvatar(options.avatar), lo);
  const CoefficientFrames frames(avatar, options.coeffs, options.frames, options.sets,
                                 options.sequence);

  StagedOutput out(options.out_dir);
  Decoder decoder(avatar);
  RenderOptions ro = options.render;
  ro.aovs = options.format == "exr";  // only EXR files carry depth, normals and ids
  Renderer renderer(avatar, ro);
  Frame frame;
  Image image;
  std::vector<float> weights;
  RenderJobResult result;
  Progress progress("render", frames.size());
  for (long t = frames.begin(); t < frames.end(); ++t) {
    frames.Weights(t, &weights);
    decoder.Decode(weights.data(), weights.size(), &frame, frames.context(), t);
    renderer.Render(frame, &image);
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%06ld.%s", t, options.format.c_str());
    const std::string path = out.Path(name);
    if (options.format == "png")
      WritePng(path, image);
    else
      WriteExr(path, image);
    result.files.push_back(options.out_dir + "/" + name);
    progress.Update(t - frames.begin() + 1);
  }
  progress.Finish();
  out.Commit();
  result.frames = frames.size();
  result.warning = frames.warning();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace ae
