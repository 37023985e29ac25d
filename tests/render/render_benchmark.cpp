// Renderer throughput on a head-sized procedural avatar at 960x640.
//
//   <build>/tests/render/render_benchmark [--benchmark_filter=...]
//
// Scene: a deformed ellipsoid "head" (16 x 22 x 19 cm) of 31,328 triangles
// (16,107 vertices) seen from 42 cm: it spans the full image height and covers
// about 47% of the pixels (the `coverage` counter). 50 sparse morph targets
// (each moving a 3 cm patch, the `target_vertices` counter is their mean
// size), a 1024x1024 RGB texture, a directional key and a point fill light.
// Every iteration decodes a new coefficient vector with ae::Decoder
// (x0 + sum_c w_c dx_c over the sparse targets, normals renormalised) and
// renders it. Counters, milliseconds per frame (mean over iterations):
//   decode_ms, bvh_ms (vertex copy + refit), trace_shade_ms, frame_ms (sum),
// fps = 1000 / frame_ms and render_fps = 1000 / (bvh_ms + trace_shade_ms).
// Arguments: spp / threads / aovs / shadows. The machine is shared, so run
// with --benchmark_repetitions=N and read the best (least disturbed) run.
// With AE_RENDER_BENCHMARK_PNG=<dir>, each configuration's last frame is
// written there as a PNG (to look at the scene). After Google Benchmark's own
// console rows, a summary table prints one line per configuration (the median
// of repetitions when there are several), for comparing commits.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "decoder/decoder.h"
#include "render/image_io.h"
#include "render/renderer.h"

namespace ae {
namespace {

constexpr int kSegments = 176;
constexpr int kRings = 90;
constexpr int kTargets = 50;

Avatar MakeHead() {
  Avatar a;
  a.source = "procedural_head";
  const double pi = 3.14159265358979323846;
  const glm::vec3 radii(0.080f, 0.110f, 0.095f);
  auto surface = [&](double theta, double phi) {
    glm::dvec3 s(std::sin(theta) * std::sin(phi), std::cos(theta),
                 std::sin(theta) * std::cos(phi));  // phi = 0 faces +Z (camera)
    double r = 1.0;
    // A nose bump, brow ridge and cheeks so the surface is not a plain ellipsoid.
    r += 0.18 * std::exp(-(std::pow(phi / 0.18, 2) + std::pow((theta - 1.55) / 0.25, 2)));
    r += 0.05 * std::exp(-(std::pow(phi / 0.8, 2) + std::pow((theta - 1.15) / 0.08, 2)));
    r += 0.03 * std::sin(7 * phi) * std::sin(5 * theta);
    return glm::dvec3(radii) * (s * r);
  };
  for (int j = 0; j <= kRings; ++j) {
    for (int i = 0; i <= kSegments; ++i) {
      const double theta = pi * j / kRings, phi = 2 * pi * i / kSegments - pi;
      const glm::dvec3 p = surface(theta, phi);
      const double e = 1e-4;
      glm::dvec3 n = glm::cross(surface(theta, phi + e) - surface(theta, phi - e),
                                surface(theta + e, phi) - surface(theta - e, phi));
      if (glm::length(n) < 1e-12 || j == 0 || j == kRings) n = glm::dvec3(0, j == 0 ? 1 : -1, 0);
      n = glm::normalize(n);
      if (glm::dot(n, p) < 0) n = -n;
      a.positions.push_back(glm::vec3(p));
      a.normals.push_back(glm::vec3(n));
      a.uvs.push_back(glm::vec2(float(i) / kSegments, float(j) / kRings));
    }
  }
  const int row = kSegments + 1;
  for (int j = 0; j < kRings; ++j)
    for (int i = 0; i < kSegments; ++i) {
      const uint32_t p = j * row + i, q = p + 1, r = p + row, s = r + 1;
      if (j != 0) a.indices.insert(a.indices.end(), {p, r, q});
      if (j != kRings - 1) a.indices.insert(a.indices.end(), {q, r, s});
    }
  a.triangle_material.assign(a.indices.size() / 3, 0);
  a.triangle_object.assign(a.indices.size() / 3, 0);

  Texture t;
  t.width = t.height = 1024;
  t.channels = 3;
  t.name = "skin";
  t.data.resize(1024 * 1024 * 3);
  for (int y = 0; y < 1024; ++y)
    for (int x = 0; x < 1024; ++x) {
      const float n = 0.5f + 0.25f * std::sin(x * 0.31f) * std::cos(y * 0.27f) +
                      0.25f * std::sin((x + 2 * y) * 0.043f);
      float* c = &t.data[(size_t(y) * 1024 + x) * 3];
      c[0] = 0.55f + 0.2f * n;
      c[1] = 0.35f + 0.15f * n;
      c[2] = 0.28f + 0.1f * n;
    }
  a.textures.push_back(std::move(t));
  Material m;
  m.base_color_texture = 0;
  m.roughness = 0.55f;
  a.materials.push_back(m);

  // 50 sparse targets on the front of the face (golden-angle spiral).
  for (int c = 0; c < kTargets; ++c) {
    const double k = (c + 0.5) / kTargets;
    const double theta = 0.9 + 1.3 * k, phi = std::fmod(c * 2.399963, 2.4) - 1.2;
    const glm::vec3 centre = glm::vec3(surface(theta, phi));
    MorphTarget target;
    for (uint32_t v = 0; v < a.positions.size(); ++v) {
      const float d = glm::length(a.positions[v] - centre);
      if (d > 0.03f) continue;
      const float f = 0.5f + 0.5f * std::cos(3.14159265f * d / 0.03f);
      target.vertices.push_back(v);
      target.d_position.push_back(0.006f * f * a.normals[v] +
                                  0.002f * f * glm::vec3(std::sin(c), std::cos(c), 0.0f));
      target.d_normal.push_back(0.2f * f * glm::vec3(std::cos(c), std::sin(c), 0.0f));
    }
    a.coefficient_names.push_back("target_" + std::to_string(c));
    a.targets.push_back(std::move(target));
  }

  Camera cam;
  cam.yfov = 0.5f;
  cam.camera_to_world[3] = glm::vec4(0.0f, 0.0f, 0.42f, 1.0f);
  a.camera = cam;
  Light key;
  key.direction = glm::normalize(glm::vec3(-0.4f, -0.3f, -1.0f));
  key.intensity = 0.9f;
  Light fill;
  fill.type = Light::Type::kPoint;
  fill.position = {0.4f, 0.2f, 0.5f};
  fill.intensity = 0.12f;
  a.lights = {key, fill};
  return a;
}

const Avatar& Head() {
  static const Avatar head = MakeHead();
  return head;
}

void BM_RenderHead(benchmark::State& state) {
  const Avatar& head = Head();
  RenderOptions o;
  o.spp = static_cast<int>(state.range(0));
  o.threads = static_cast<int>(state.range(1));
  o.aovs = state.range(2) != 0;
  o.shadows = state.range(3) != 0;
  Renderer renderer(head, o);
  const Decoder decoder(head);
  Frame frame;
  Image image;
  std::vector<float> w(kTargets);
  double decode = 0, bvh = 0, trace = 0;
  long t = 0;
  size_t hits = 0;
  for (auto _ : state) {
    for (int c = 0; c < kTargets; ++c)
      w[c] = std::max(0.0f, std::sin(0.05f * float(t) + 0.7f * float(c)));
    ++t;
    const auto t0 = std::chrono::steady_clock::now();
    decoder.Decode(w.data(), w.size(), &frame);
    decode +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    renderer.Render(frame, &image);
    bvh += renderer.last_timings().bvh_update_ms;
    trace += renderer.last_timings().trace_shade_ms;
    benchmark::DoNotOptimize(image.rgb.data());
  }
  if (o.aovs)
    for (uint32_t id : image.prim_id) hits += id != kNoHit;
  const double n = static_cast<double>(state.iterations());
  state.counters["decode_ms"] = decode / n;
  state.counters["bvh_ms"] = bvh / n;
  state.counters["trace_shade_ms"] = trace / n;
  state.counters["frame_ms"] = (decode + bvh + trace) / n;
  state.counters["fps"] = 1000.0 * n / (decode + bvh + trace);
  state.counters["render_fps"] = 1000.0 * n / (bvh + trace);
  double target_vertices = 0;
  for (const MorphTarget& mt : head.targets) target_vertices += mt.vertices.size();
  state.counters["target_vertices"] = target_vertices / head.targets.size();
  if (o.aovs) state.counters["coverage"] = double(hits) / image.pixel_count();
  if (const char* dir = std::getenv("AE_RENDER_BENCHMARK_PNG"))
    WritePng(std::string(dir) + "/head_spp" + std::to_string(o.spp) + ".png", image);
  state.SetLabel(std::to_string(head.triangle_count()) + " tris, " +
                 std::to_string(head.coefficient_count()) + " targets, 960x640");
}

BENCHMARK(BM_RenderHead)
    ->ArgNames({"spp", "threads", "aovs", "shadows"})
    ->Args({1, 1, 1, 0})
    ->Args({1, 2, 1, 0})
    ->Args({4, 1, 1, 0})
    ->Args({4, 2, 1, 0})
    ->Args({1, 2, 0, 0})
    ->Args({4, 2, 0, 0})
    ->Args({1, 2, 1, 1})
    ->Args({16, 2, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// The same frame loop per Embree ISA and packet kernel (1 spp, 1 thread, no
// AOVs): what pinning either costs. Args: embree isa index into kIsas
// (0 = Embree's choice), kernel index into kKernels (0 = auto).
const char* const kIsas[] = {"", "sse4.2", "avx", "avx2", "avx512"};
const RenderKernel kKernels[] = {RenderKernel::kAuto, RenderKernel::kBaseline,
                                 RenderKernel::kX86_64_V3, RenderKernel::kX86_64_V4};

void BM_RenderHeadIsa(benchmark::State& state) {
  const Avatar& head = Head();
  RenderOptions o;
  o.threads = 1;
  o.aovs = false;
  o.embree_isa = kIsas[state.range(0)];
  o.kernel = kKernels[state.range(1)];
  if (!o.Validate().empty()) {
    state.SkipWithError(o.Validate().c_str());
    return;
  }
  Renderer renderer(head, o);
  const Decoder decoder(head);
  Frame frame;
  Image image;
  std::vector<float> w(kTargets);
  double bvh = 0, trace = 0;
  long t = 0;
  for (auto _ : state) {
    for (int c = 0; c < kTargets; ++c)
      w[c] = std::max(0.0f, std::sin(0.05f * float(t) + 0.7f * float(c)));
    ++t;
    decoder.Decode(w.data(), w.size(), &frame);
    renderer.Render(frame, &image);
    bvh += renderer.last_timings().bvh_update_ms;
    trace += renderer.last_timings().trace_shade_ms;
    benchmark::DoNotOptimize(image.rgb.data());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["bvh_ms"] = bvh / n;
  state.counters["trace_shade_ms"] = trace / n;
  state.counters["decode_ms"] = 0.0;
  state.counters["fps"] = 1000.0 * n / (bvh + trace);
  state.SetLabel(std::string("embree ") + (o.embree_isa.empty() ? "auto" : o.embree_isa) +
                 ", kernel " + RenderKernelName(o.kernel));
}

BENCHMARK(BM_RenderHeadIsa)
    ->ArgNames({"embree_isa", "kernel"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({3, 0})
    ->Args({4, 0})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({0, 3})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// Google Benchmark's console output plus a compact per-configuration table.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type == Run::RT_Aggregate && !median) continue;
      if (!rows_.count(r.run_name.args)) order_.push_back(r.run_name.args);
      Row& row = rows_[r.run_name.args];
      if (row.from_median && !median) continue;
      row.from_median = median;
      for (const char* k : {"bvh_ms", "decode_ms", "trace_shade_ms", "fps"}) {
        const auto it = r.counters.find(k);
        row.values[k] = it == r.counters.end() ? 0.0 : it->second.value;
      }
    }
  }

  void Finalize() override {
    std::ostream& out = GetOutputStream();
    out << "\nsummary, ms per frame (960x640; median of repetitions when repeated)\n";
    char line[160];
    std::snprintf(line, sizeof(line), "%-36s %9s %9s %14s %9s\n", "configuration", "bvh_ms",
                  "decode_ms", "trace_shade_ms", "frames/s");
    out << line;
    for (const std::string& args : order_) {
      const Row& row = rows_.at(args);
      std::snprintf(line, sizeof(line), "%-36s %9.2f %9.3f %14.2f %9.1f\n", args.c_str(),
                    row.values.at("bvh_ms"), row.values.at("decode_ms"),
                    row.values.at("trace_shade_ms"), row.values.at("fps"));
      out << line;
    }
  }

 private:
  struct Row {
    bool from_median = false;
    std::map<std::string, double> values;
  };
  std::map<std::string, Row> rows_;  // by "spp:1/threads:2/aovs:1/shadows:0"
  std::vector<std::string> order_;   // in the order the benchmarks ran
};

}  // namespace
}  // namespace ae

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  ae::SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
