#include "pipeline/jobs/train_landmarks_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "assets/builtin.h"
#include "assets/expression_distribution.h"
#include "assets/expression_sampler.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/detector.h"
#include "landmarks/oracle.h"
#include "landmarks/scheme.h"
#include "landmarks/shape_model.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/sequence.h"
#include "pipeline/scoring/model_provenance.h"

namespace ae {
namespace {

constexpr double kPi = 3.14159265358979323846;

uint64_t Mix(uint64_t seed, uint64_t k) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (k + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The expression stream of distribution d for avatar a: plausible keeps the
// seed the plausible-only sets always used, the others derive their own.
uint64_t DistributionSeed(uint64_t expression_seed, size_t avatar, ExpressionDistribution d) {
  const uint64_t s = Mix(expression_seed, avatar);
  return d == ExpressionDistribution::kPlausible ? s : Mix(s, 1 + static_cast<uint64_t>(d));
}

glm::mat3 SmallRotation(ExpressionSampler& rng, double max_deg) {
  const float r = static_cast<float>(max_deg * kPi / 180.0);
  const float ax = static_cast<float>(rng.Uniform(-r, r));
  const float ay = static_cast<float>(rng.Uniform(-r, r));
  const float az = static_cast<float>(rng.Uniform(-r, r));
  glm::mat4 m(1.0f);
  m = glm::rotate(m, ay, glm::vec3(0, 1, 0));
  m = glm::rotate(m, ax, glm::vec3(1, 0, 0));
  m = glm::rotate(m, az, glm::vec3(0, 0, 1));
  return glm::mat3(m);
}

}  // namespace

std::string JitterOptions::Validate() const {
  if (!(rotation_deg >= 0 && rotation_deg <= 30))
    return "jitter.rotation_deg = " + std::to_string(rotation_deg) + ": must be in [0, 30]";
  if (!(translation_mm >= 0 && translation_mm <= 50))
    return "jitter.translation_mm = " + std::to_string(translation_mm) + ": must be in [0, 50]";
  if (light_variants < 1 || light_variants > 16)
    return "jitter.light_variants = " + std::to_string(light_variants) + ": must be in [1, 16]";
  if (!(light_intensity >= 0 && light_intensity < 1))
    return "jitter.light_intensity = " + std::to_string(light_intensity) + ": must be in [0, 1)";
  if (!(light_rotation_deg >= 0 && light_rotation_deg <= 90))
    return "jitter.light_rotation_deg = " + std::to_string(light_rotation_deg) +
           ": must be in [0, 90]";
  return "";
}

void MirrorImage(const Image& im, Image* out) {
  out->width = im.width;
  out->height = im.height;
  out->rgb.resize(im.rgb.size());
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      std::copy_n(&im.rgb[(static_cast<size_t>(y) * im.width + x) * 3], 3,
                  &out->rgb[(static_cast<size_t>(y) * im.width + (im.width - 1 - x)) * 3]);
}

void MirrorLandmarks(const float* xy, const uint8_t* vis, int points,
                     const std::vector<int>& mirror_map, int width, std::vector<float>* xy_out,
                     std::vector<uint8_t>* vis_out) {
  xy_out->resize(2 * static_cast<size_t>(points));
  if (vis && vis_out) vis_out->resize(points);
  for (int i = 0; i < points; ++i) {
    const int m = mirror_map[i];
    (*xy_out)[2 * m] = static_cast<float>(width) - xy[2 * i];
    (*xy_out)[2 * m + 1] = xy[2 * i + 1];
    if (vis && vis_out) (*vis_out)[m] = vis[i];
  }
}

std::string RenderSetOptions::Validate() const {
  if (avatars.empty()) return "avatars: at least one avatar is required";
  if (!anchors.anchors.empty() && avatars.size() != 1)
    return "anchors = " + anchors.anchors + ": one anchors file needs exactly one avatar, got " +
           std::to_string(avatars.size());
  if (frames_per_avatar < 1)
    return "frames_per_avatar = " + std::to_string(frames_per_avatar) + ": must be >= 1";
  if (std::string p = ValidateDistributionMix(mix, "mix"); !p.empty()) return p;
  if (std::string p = jitter.Validate(); !p.empty()) return p;
  return render.Validate();
}

void ForEachLabelledRender(const RenderSetOptions& o,
                           const std::function<void(const LabelledRender&)>& fn) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  for (size_t a = 0; a < o.avatars.size(); ++a) {
    const std::string path = ResolveAvatar(o.avatars[a]);
    Avatar avatar = LoadAvatar(path);
    if (avatar.coefficient_kind == CoefficientKind::kPositions)
      throw UsageError(path +
                       ": a template mesh (coefficients are vertex positions) cannot be "
                       "sampled: training and bench renders drive morph-target weights");
    if (avatar.coefficient_kind == CoefficientKind::kNeural && o.expressions.empty())
      throw UsageError(path +
                       ": a neural avatar's latent codes cannot be sampled from the ARKit "
                       "expression distributions; pass --expressions with codes to render "
                       "(ARKit expressions encoded into its code space, "
                       "assets/neural/README.md)");
    NpyArray rows;
    if (!o.expressions.empty()) {
      rows = LoadSequenceFor(o.expressions, avatar);
      if (rows.shape[0] < static_cast<size_t>(o.frames_per_avatar))
        throw UsageError("--frames-per-avatar = " + std::to_string(o.frames_per_avatar) + ": " +
                         o.expressions + " has only " + std::to_string(rows.shape[0]) + " frames");
    }
    const LandmarkScheme scheme = ApplyAvatarLandmarks(path, o.anchors, &avatar).scheme;
    const int L = scheme.size();
    ExpressionSampler jitter(Mix(o.jitter_seed, a));
    // Light variants: the renderer copies the lights when it is built.
    const std::vector<Light> base_lights = avatar.lights;
    std::vector<std::unique_ptr<Renderer>> renderers;
    for (int v = 0; v < o.jitter.light_variants; ++v) {
      RenderOptions ro = o.render;
      if (v > 0) {
        const double k = o.jitter.light_intensity;
        for (size_t li = 0; li < avatar.lights.size(); ++li) {
          Light& l = avatar.lights[li];
          l = base_lights[li];
          l.intensity *= static_cast<float>(jitter.Uniform(1 - k, 1 + k));
          const glm::mat3 r = SmallRotation(jitter, o.jitter.light_rotation_deg);
          l.direction = glm::normalize(r * l.direction);
          l.position = r * l.position;
        }
        ro.ambient *= static_cast<float>(jitter.Uniform(1 - k, 1 + k));
      }
      renderers.push_back(std::make_unique<Renderer>(avatar, ro));
    }
    avatar.lights = base_lights;

    const Decoder decoder(avatar);
    glm::vec3 pivot(0.0f);
    {
      Frame neutral;
      neutral.positions = avatar.positions;
      for (const glm::vec3& p : AnchorPositions(avatar, neutral)) pivot += p;
      pivot /= static_cast<float>(L);
    }
    const std::vector<ExpressionDistribution> plan =
        AssignDistributions(o.mix, o.frames_per_avatar);
    std::vector<DistributionSampler> samplers;
    for (const auto& m : o.mix)
      samplers.emplace_back(m.first, DistributionSeed(o.expression_seed, a, m.first));
    Frame frame;
    Image image;
    std::vector<float> weights(avatar.coefficient_count(), 0.0f);
    std::vector<float> xy(2 * L);
    std::vector<uint8_t> vis(L);
    for (int f = 0; f < o.frames_per_avatar; ++f) {
      if (!rows.data.empty()) {
        std::copy_n(&rows.data[static_cast<size_t>(f) * weights.size()], weights.size(),
                    weights.begin());
      } else {
        size_t which = 0;
        while (o.mix[which].first != plan[f]) ++which;
        const std::vector<float> e = samplers[which].Next();
        // Expressions name the 52 ARKit coefficients; an avatar with other
        // coefficients gets those that match by position.
        std::fill(weights.begin(), weights.end(), 0.0f);
        for (size_t c = 0; c < e.size() && c < weights.size(); ++c) weights[c] = e[c];
      }
      decoder.Decode(weights.data(), weights.size(), &frame, path, f);
      const glm::mat3 r = SmallRotation(jitter, o.jitter.rotation_deg);
      const float tm = static_cast<float>(o.jitter.translation_mm * 1e-3);
      const glm::vec3 t(static_cast<float>(jitter.Uniform(-tm, tm)),
                        static_cast<float>(jitter.Uniform(-tm, tm)),
                        static_cast<float>(jitter.Uniform(-tm, tm)));
      for (glm::vec3& p : frame.positions) p = r * (p - pivot) + pivot + t;
      for (glm::vec3& n : frame.normals) n = r * n;
      Renderer& renderer = *renderers[f % renderers.size()];
      renderer.Render(frame, &image);
      ProjectOracle(avatar, frame, renderer, xy.data(), vis.data());
      LabelledRender lr{static_cast<int>(a), f, plan[f], &image, xy.data(), vis.data(), L, &scheme};
      fn(lr);
    }
  }
}

std::string TrainLandmarksOptions::Validate() const {
  if (out.empty()) return "--out: the model path is required";
  if (std::string p = set.Validate(); !p.empty()) return p;
  if (std::string p = train.Validate(); !p.empty()) return p;
  if (std::string p = face.Validate(); !p.empty()) return p;
  for (size_t i = 0; i < part_regions.size(); ++i) {
    if (const std::string why = RegionNameProblem(part_regions[i]); !why.empty())
      return "--parts = '" + part_regions[i] + "': " + why;
    for (size_t k = 0; k < i; ++k)
      if (part_regions[k] == part_regions[i])
        return "--parts = '" + part_regions[i] + "': given twice";
  }
  if (shape_modes < 1 || shape_modes > 100)
    return "shape_modes = " + std::to_string(shape_modes) + ": must be in [1, 100]";
  return "";
}

std::string TrainLandmarksRecipe(const TrainLandmarksOptions& o) {
  std::string r = "avatar-eval train-landmarks";
  for (const std::string& a : o.set.avatars) r += " --avatars " + a;
  if (!o.set.anchors.anchors.empty()) r += " --anchors " + o.set.anchors.anchors;
  if (!o.set.anchors.scheme.empty()) r += " --scheme " + o.set.anchors.scheme;
  r += " --frames-per-avatar " + std::to_string(o.set.frames_per_avatar);
  if (!o.set.expressions.empty()) {
    r += " --expressions " + o.set.expressions;
  } else {
    r += " --mix " + FormatDistributionMix(o.set.mix);
    r += " --expression-seed " + std::to_string(o.set.expression_seed);
  }
  r += " --jitter-seed " + std::to_string(o.set.jitter_seed);
  r += " --trees " + std::to_string(o.train.trees);
  r += " --cascades " + std::to_string(o.train.cascades);
  r += " --oversampling " + std::to_string(o.train.oversampling);
  if (!o.mirror) r += " --no-mirror";
  for (const std::string& p : o.part_regions) r += " --parts " + p;
  r += " --shape-modes " + std::to_string(o.shape_modes);
  return r;
}

TrainLandmarksResult RunTrainLandmarksJob(const TrainLandmarksOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::filesystem::path out_dir = std::filesystem::path(o.out).parent_path();
  if (!out_dir.empty()) std::filesystem::create_directories(out_dir);

  FaceFinder finder(o.face);
  std::unique_ptr<KazemiTrainer> trainer;
  std::vector<float> shapes;
  std::vector<int> mirror_map;
  LandmarkScheme scheme;
  std::vector<std::unique_ptr<KazemiTrainer>> part_trainers;
  std::vector<std::vector<int>> part_indices;
  ExpressionSampler part_jitter(Mix(o.set.jitter_seed, 1000));
  std::vector<float> part_xy;
  auto add_parts = [&](const Image& im, const float* xy) {
    for (size_t p = 0; p < part_trainers.size(); ++p) {
      FaceBox box;
      if (!PartBox(xy, part_indices[p], &box)) continue;
      const double scale = part_jitter.Uniform(0.94, 1.06);
      const int side = static_cast<int>(std::lround(box.width * scale));
      box.x += static_cast<int>(std::lround(part_jitter.Uniform(-0.04, 0.04) * box.width)) +
               (box.width - side) / 2;
      box.y += static_cast<int>(std::lround(part_jitter.Uniform(-0.04, 0.04) * box.width)) +
               (box.width - side) / 2;
      box.width = box.height = side;
      part_xy.resize(2 * part_indices[p].size());
      for (size_t k = 0; k < part_indices[p].size(); ++k) {
        part_xy[2 * k] = xy[2 * part_indices[p][k]];
        part_xy[2 * k + 1] = xy[2 * part_indices[p][k] + 1];
      }
      part_trainers[p]->AddSample(im, box, part_xy.data());
    }
  };
  Image flipped;
  std::vector<float> flipped_xy;
  TrainLandmarksResult result;
  if (o.set.expressions.empty())
    for (const auto& m : o.set.mix) result.renders_per_distribution.emplace_back(m.first, 0);
  const long total = static_cast<long>(o.set.frames_per_avatar) * o.set.avatars.size();
  {
    std::unique_ptr<Progress> progress;
    if (!o.quiet) progress = std::make_unique<Progress>("train-landmarks: render", total);
    ForEachLabelledRender(o.set, [&](const LabelledRender& r) {
      if (!trainer) {
        trainer = std::make_unique<KazemiTrainer>(o.train, r.points);
        scheme = *r.scheme;
        if (scheme.size() != r.points)
          throw InputError("train-landmarks: scheme has " + std::to_string(scheme.size()) +
                           " landmarks, renders " + std::to_string(r.points));
        mirror_map = scheme.MirrorMap();
        for (const std::string& region : o.part_regions) {
          if (std::find(scheme.regions.begin(), scheme.regions.end(), region) ==
              scheme.regions.end()) {
            std::string regions;
            for (const std::string& r : scheme.regions)
              regions += (regions.empty() ? "" : ", ") + r;
            throw UsageError("--parts = '" + region + "': scheme " + scheme.name +
                             " has no such region (its regions: " + regions +
                             "; pass --parts with one of them)");
          }
          part_indices.push_back(scheme.Indices(region));
          part_trainers.push_back(std::make_unique<KazemiTrainer>(
              o.train, static_cast<int>(part_indices.back().size())));
        }
      } else if (r.scheme->name != scheme.name) {
        throw InputError("train-landmarks: " + o.set.avatars[r.avatar] + ": scheme " +
                         r.scheme->name + ", the first avatar's is " + scheme.name +
                         " (one model has one scheme: pass --scheme)");
      }
      add_parts(*r.image, r.oracle_xy);
      shapes.insert(shapes.end(), r.oracle_xy, r.oracle_xy + 2 * r.points);
      FaceBox box;
      if (finder.Find(*r.image, &box)) {
        trainer->AddSample(*r.image, box, r.oracle_xy);
        ++result.samples;
      } else {
        ++result.faces_missed;
      }
      if (o.mirror) {
        MirrorImage(*r.image, &flipped);
        MirrorLandmarks(r.oracle_xy, nullptr, r.points, mirror_map, r.image->width, &flipped_xy,
                        nullptr);
        add_parts(flipped, flipped_xy.data());
        if (finder.Find(flipped, &box)) {
          trainer->AddSample(flipped, box, flipped_xy.data());
          ++result.samples;
        } else {
          ++result.faces_missed;
        }
      }
      for (auto& [d, n] : result.renders_per_distribution)
        if (d == r.distribution) n += 1;
      ++result.renders;
      if (progress) progress->Update(result.renders);
    });
    if (progress) progress->Finish();
  }
  const auto t1 = Clock::now();
  {
    std::unique_ptr<Progress> progress;
    if (!o.quiet) progress = std::make_unique<Progress>("train-landmarks: fit", o.train.cascades);
    trainer->Train(o.out, [&](int done, int) {
      if (progress) progress->Update(done);
    });
    for (size_t p = 0; p < part_trainers.size(); ++p) {
      const std::string path = o.out + "." + o.part_regions[p] + ".dat";
      part_trainers[p]->Train(path);
      result.part_model_paths.push_back(path);
    }
    if (progress) progress->Finish();
  }
  const int points = static_cast<int>(shapes.size() / (2 * static_cast<size_t>(result.renders)));
  const ShapeModel model = LearnShapeModel(shapes, result.renders, points, o.shape_modes);
  result.shape_model_path = o.out + ".shape.npy";
  WriteShapeModel(result.shape_model_path, model);
  result.train_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  result.render_seconds = std::chrono::duration<double>(t1 - t0).count();
  result.model_path = o.out;
  result.model_hash = HashFile(o.out);
  result.model_bytes = static_cast<long>(std::filesystem::file_size(o.out));

  // What the model is for (pipeline/scoring/model_provenance.h).
  LandmarkModelProvenance prov;
  prov.scheme = scheme.name;
  prov.points = points;
  for (const std::string& a : o.set.avatars)
    prov.avatars.push_back({a, AvatarContentHash(ResolveAvatar(a))});
  prov.recipe = TrainLandmarksRecipe(o);
  WriteLandmarkModelProvenance(o.out, prov);
  result.provenance_path = ProvenancePath(o.out);
  return result;
}

}  // namespace ae
