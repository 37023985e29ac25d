#include "pipeline/jobs/decode_job.h"

#include <chrono>
#include <cstdint>
#include <cstdio>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/staged_output.h"

namespace ae {
namespace {

bool ParseRect(const std::string& s, int r[4]) {
  return std::sscanf(s.c_str(), "%d,%d,%d,%d", &r[0], &r[1], &r[2], &r[3]) == 4 && r[0] >= 0 &&
         r[1] >= 0 && r[2] > 0 && r[3] > 0;
}

}  // namespace

std::string DecodeJobOptions::Validate() const {
  if (coeffs.empty()) return "--coeffs: required";
  if (out_dir.empty()) return "--out: required";
  if (texture_scale < 1)
    return "--texture-scale = " + std::to_string(texture_scale) + ": must be >= 1";
  if (!texture_rect.empty()) {
    int r[4];
    if (!ParseRect(texture_rect, r))
      return "--texture-rect = '" + texture_rect + "': expected X,Y,W,H (X, Y >= 0; W, H > 0)";
    if (r[2] % texture_scale || r[3] % texture_scale)
      return "--texture-rect = '" + texture_rect + "': W and H must be multiples of " +
             "--texture-scale " + std::to_string(texture_scale);
  }
  return "";
}

DecodeJobResult RunDecodeJob(const DecodeJobOptions& o) {
  if (std::string problem = o.Validate(); !problem.empty()) throw UsageError(problem);
  const auto t0 = std::chrono::steady_clock::now();
  LoadOptions lo;
  lo.avatar_descriptor = o.avatar_descriptor;
  lo.load_images = !o.texture_rect.empty();
  lo.load_texture_basis = !o.texture_rect.empty();
  const Avatar avatar = LoadAvatar(ResolveAvatar(o.avatar), lo);
  const CoefficientFrames frames(avatar, o.coeffs, o.frames, {}, o.sequence);

  std::vector<long> list;
  if (!o.vertex_list.empty()) {
    std::vector<size_t> shape;
    const std::vector<int64_t> v = ReadNpyI64(o.vertex_list, &shape);
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] < 0 || v[i] >= avatar.vertex_count())
        throw InputError(o.vertex_list + ": element " + std::to_string(i) + " = " +
                         std::to_string(v[i]) + ": not a vertex index of " + avatar.source +
                         " (0 .. " + std::to_string(avatar.vertex_count() - 1) + ")");
      list.push_back(static_cast<long>(v[i]));
    }
  } else {
    for (long i = 0; i < avatar.vertex_count(); ++i) list.push_back(i);
  }
  int r[4] = {0, 0, 0, 0};
  const bool tex = !o.texture_rect.empty();
  if (tex) {
    ParseRect(o.texture_rect, r);
    if (o.texture < 0 || o.texture >= static_cast<int>(avatar.textures.size()))
      throw UsageError("--texture = " + std::to_string(o.texture) + ": " + avatar.source + " has " +
                       std::to_string(avatar.textures.size()) + " textures");
    const Texture& t = avatar.textures[o.texture];
    if (r[0] + r[2] > t.width || r[1] + r[3] > t.height)
      throw UsageError("--texture-rect = '" + o.texture_rect + "': outside texture " +
                       std::to_string(o.texture) + " '" + t.name + "' (" + std::to_string(t.width) +
                       "x" + std::to_string(t.height) + ")");
  }
  const int s = o.texture_scale, tw = r[2] / s, th = r[3] / s;
  const size_t T = static_cast<size_t>(frames.size()), K = list.size();
  std::vector<float> vertices(T * K * 3), texture(tex ? T * tw * th * 3 : 0);

  Decoder decoder(avatar);
  Frame frame;
  std::vector<float> weights;
  Progress progress("decode", frames.size());
  for (long t = frames.begin(); t < frames.end(); ++t) {
    const size_t f = static_cast<size_t>(t - frames.begin());
    frames.Weights(t, &weights);
    decoder.Decode(weights.data(), weights.size(), &frame, frames.context(), t);
    for (size_t k = 0; k < K; ++k)
      for (int c = 0; c < 3; ++c) vertices[(f * K + k) * 3 + c] = frame.positions[list[k]][c];
    if (tex) {
      const Texture& src = FrameTexture(avatar, frame, o.texture);
      const size_t ch = static_cast<size_t>(src.channels);
      float* dst = texture.data() + f * tw * th * 3;
      for (int y = 0; y < th; ++y)
        for (int x = 0; x < tw; ++x)
          for (int c = 0; c < 3; ++c) {
            double sum = 0;
            for (int dy = 0; dy < s; ++dy)
              for (int dx = 0; dx < s; ++dx)
                sum += src.data[(static_cast<size_t>(r[1] + y * s + dy) * src.width + r[0] + x * s +
                                 dx) *
                                    ch +
                                c];
            dst[(static_cast<size_t>(y) * tw + x) * 3 + c] = static_cast<float>(sum / (s * s));
          }
    }
    progress.Update(t - frames.begin() + 1);
  }
  progress.Finish();
  StagedOutput out(o.out_dir);
  WriteNpy(out.Path("vertices.npy"), {T, K, 3}, vertices.data());
  if (tex)
    WriteNpy(out.Path("texture.npy"), {T, static_cast<size_t>(th), static_cast<size_t>(tw), 3},
             texture.data());
  out.Commit();
  DecodeJobResult res;
  res.frames = frames.size();
  res.vertices = static_cast<long>(K);
  res.texture_width = tex ? tw : 0;
  res.texture_height = tex ? th : 0;
  res.warning = frames.warning();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace ae
