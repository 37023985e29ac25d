#include "pipeline/render_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "pipeline/frame_range.h"
#include "pipeline/progress.h"
#include "pipeline/sequence.h"
#include "pipeline/staged_output.h"
#include "render/image_io.h"

namespace ae {

std::string RenderJobOptions::Validate() const {
  if (format != "png" && format != "exr") return "--format = '" + format + "': must be png or exr";
  if (out_dir.empty()) return "--out: required";
  if (coeffs.empty() && sets.empty()) return "--coeffs or --set: one of them is required";
  if (coeffs.empty() && !frames.empty()) return "--frames: needs --coeffs";
  return render.Validate();
}

RenderJobResult RunRenderJob(const RenderJobOptions& options) {
  if (std::string problem = options.Validate(); !problem.empty()) throw UsageError(problem);
  const auto t0 = std::chrono::steady_clock::now();

  const Avatar avatar = LoadAvatar(ResolveAvatar(options.avatar));
  const int d = avatar.coefficient_count();

  std::vector<std::pair<int, float>> overrides;
  for (const std::string& s : options.sets) overrides.push_back(ParseCoefficientSetting(s, avatar));

  NpyArray seq;
  FrameRange range;
  if (!options.coeffs.empty()) {
    seq = LoadSequenceFor(options.coeffs, avatar);
    range = (options.frames.empty() ? FrameRange{} : FrameRange::Parse(options.frames))
                .Resolve(static_cast<long>(seq.rows()), options.coeffs);
  } else {
    seq.shape = {1, static_cast<size_t>(d)};
    seq.data.assign(d, 0.0f);
    range = FrameRange{0, 1};
  }

  StagedOutput out(options.out_dir);
  Decoder decoder(avatar);
  Renderer renderer(avatar, options.render);
  Frame frame;
  Image image;
  std::vector<float> weights(d);
  RenderJobResult result;
  Progress progress("render", range.size());
  for (long t = range.begin; t < range.end; ++t) {
    std::copy_n(seq.data.begin() + t * d, d, weights.begin());
    for (const auto& [c, v] : overrides) weights[c] = v;
    decoder.Decode(weights.data(), weights.size(), &frame,
                   options.coeffs.empty() ? "--set" : options.coeffs, t);
    renderer.Render(frame, &image);
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%06ld.%s", t, options.format.c_str());
    const std::string path = out.Path(name);
    if (options.format == "png")
      WritePng(path, image);
    else
      WriteExr(path, image);
    result.files.push_back(options.out_dir + "/" + name);
    progress.Update(t - range.begin + 1);
  }
  progress.Finish();
  out.Commit();
  result.frames = range.size();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace ae
