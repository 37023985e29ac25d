// Decode speed of neural avatars against the other stages of `score`, for
//   - "DAM-sized": a decoder of Deep Appearance Model size
//     (tests/decoder/write_onnx_decoders.py dam: MLP geometry decoder to
//     amara's 84,235 vertices, transposed-conv texture decoder to 256x256;
//     seeded random weights, so only the timings mean anything) on the
//     amara template, codes ~ N(0, 1), amara's landmark model;
//   - "amara_dam": the trained neural demo avatar (assets/neural/) on the
//     neural demo's GT and delay_80ms codes, with its own landmark model.
//   1. decode only: frames/s with 2 threads (one Decoder each), network
//      batch 1 and 8;
//   2. `score` (image detector, 1 spp, GT not cached, 2 workers): frames/s
//      and ms per frame and worker of each stage, batch 1 and 8.
// Compare rows between commits on a quiet machine.
//
//   <build>/tests/pipeline/neural_benchmark [frames (default 160)]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "pipeline/scoring/score_job.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Descriptor(const std::string& dir, int batch) {
  const nlohmann::json j = {{"schema", "avatar-eval/neural-avatar"},
                            {"version", 1},
                            {"template", std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf"},
                            {"decoder", "dam.onnx"},
                            {"batch", batch},
                            {"inputs", {{"coefficients", {{"name", "code"}, {"count", 256}}}}},
                            {"outputs",
                             {{"vertices", {{"name", "offsets"}, {"kind", "offsets"}}},
                              {"textures",
                               {{{"name", "texture"},
                                 {"texture", 0},
                                 {"layout", "NCHW"},
                                 {"rect", {384, 560, 256, 256}}}}}}}};
  const std::string path = dir + "/dam_b" + std::to_string(batch) + ".json";
  std::ofstream(path) << j.dump(1);
  return path;
}

// The installed amara_dam descriptor with another batch, its files by
// absolute path.
std::string DamDescriptor(const std::string& dir, int batch) {
  const std::string src = std::string(AE_ASSET_DIR) + "/neural/amara_dam/";
  nlohmann::json j = nlohmann::json::parse(std::ifstream(src + "amara_dam.json"));
  j["batch"] = batch;
  j["template"] = src + j["template"].get<std::string>();
  j["decoder"] = src + j["decoder"].get<std::string>();
  j["outputs"]["vertices"]["indices"] =
      src + j["outputs"]["vertices"]["indices"].get<std::string>();
  const std::string path = dir + "/amara_dam_b" + std::to_string(batch) + ".json";
  std::ofstream(path) << j.dump(1);
  return path;
}

struct Bench {
  std::string label;
  std::string (*descriptor)(const std::string&, int);
  std::string gt, pred, landmark_model;
};

void DecodeRows(const Bench& b, const std::string& dir, const std::vector<float>& gt, long frames) {
  for (int batch : {1, 8}) {
    const ae::Avatar a = ae::LoadAvatar(b.descriptor(dir, batch));
    const int threads = 2;
    std::vector<ae::Decoder> own;
    for (int t = 0; t < threads; ++t) own.emplace_back(a);  // one network each
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        std::vector<ae::Frame> f(batch);
        for (long i = t * batch; i < frames; i += threads * batch) {
          const int k = static_cast<int>(std::min<long>(batch, frames - i));
          own[t].DecodeBatch(gt.data() + i * 256, 256, k, f.data(), "gt", i);
        }
      });
    for (auto& th : pool) th.join();
    const double s = Seconds(t0);
    std::printf("| %s | %d | %d | %.1f | %.2f |\n", b.label.c_str(), batch, threads, frames / s,
                1000.0 * s * threads / frames);
    std::fflush(stdout);
  }
}

void ScoreRows(const Bench& b, const std::string& dir, long frames) {
  for (int batch : {1, 8}) {
    ae::ScoreJobOptions o;
    o.avatar = b.descriptor(dir, batch);
    o.gt = b.gt;
    o.pred = b.pred;
    o.frames = "0:" + std::to_string(frames);
    o.detector = "image";
    o.landmark_model = b.landmark_model;
    o.render.threads = 2;
    o.cache_dir = dir + "/cache_" + std::to_string(batch);
    fs::remove_all(o.cache_dir);
    o.summary.bootstrap.resamples = 0;
    const ae::ScoreJobResult r = ae::RunScoreJob(o);
    const ae::ScoreTimings& t = r.timings;
    const double stage[4] = {t.decode_ms, t.render_ms, t.detect_ms, t.metrics_ms};
    const char* names[4] = {"decode", "render", "landmarks", "metrics"};
    const int slowest = static_cast<int>(std::max_element(stage, stage + 4) - stage);
    std::printf("| %s | %d | %.1f | %.2f | %.2f | %.2f | %.2f | %s |\n", b.label.c_str(), batch,
                r.frames / r.seconds, t.decode_ms, t.render_ms, t.detect_ms, t.metrics_ms,
                names[slowest]);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const long frames = argc > 1 ? std::atol(argv[1]) : 160;
  const std::string dir = std::string(AE_TEST_TMP_DIR) + "/neural_benchmark";
  fs::create_directories(dir);
  const ae::Avatar amara = ae::LoadAvatar(std::string(AE_ASSET_DIR) + "/avatars/amara/amara.gltf");
  if (!fs::exists(dir + "/dam.onnx") &&
      std::system(("/usr/bin/python3 " + std::string(AE_SOURCE_DIR) +
                   "/tests/decoder/write_onnx_decoders.py dam " + dir + " " +
                   std::to_string(amara.vertex_count()))
                      .c_str()) != 0) {
    std::fprintf(stderr, "neural_benchmark: writing dam.onnx needs /usr/bin/python3 with onnx\n");
    return 1;
  }
  // Codes ~ N(0, 1); the prediction is the GT plus noise.
  std::mt19937 rng(1);
  std::normal_distribution<float> n01(0, 1);
  std::vector<float> gt(frames * 256), pred(frames * 256);
  for (size_t i = 0; i < gt.size(); ++i) {
    gt[i] = n01(rng);
    pred[i] = gt[i] + 0.3f * n01(rng);
  }
  ae::WriteNpy(dir + "/gt.npy", {static_cast<size_t>(frames), 256}, gt.data());
  ae::WriteNpy(dir + "/pred.npy", {static_cast<size_t>(frames), 256}, pred.data());
  const std::string demo = std::string(AE_ASSET_DIR) + "/neural_demo/";
  const std::vector<Bench> benches = {
      {"DAM-sized", Descriptor, dir + "/gt.npy", dir + "/pred.npy",
       std::string(AE_ASSET_DIR) + "/landmarks/kazemi100.dat"},
      {"amara_dam", DamDescriptor, demo + "gt/amara_dam_conversation.npy",
       demo + "predictions/delay_80ms/amara_dam_conversation.npy",
       std::string(AE_ASSET_DIR) + "/neural/amara_dam/amara_dam.kazemi.dat"}};
  const ae::NpyArray dam_gt = ae::ReadNpy(benches[1].gt);
  const long dam_frames = std::min<long>(frames, static_cast<long>(dam_gt.rows()));

  std::printf(
      "neural avatar decode, %ld frames: DAM-sized ONNX (%.1f MB) on amara (%d vertices); "
      "amara_dam (%.1f MB)\n\n",
      frames, fs::file_size(dir + "/dam.onnx") / 1e6, amara.vertex_count(),
      fs::file_size(std::string(AE_ASSET_DIR) + "/neural/amara_dam/amara_dam.onnx") / 1e6);
  std::printf(
      "| avatar | batch | threads | frames/s | ms per frame and thread |\n|---|---|---|---|---|\n");
  try {
    DecodeRows(benches[0], dir, gt, frames);
    DecodeRows(benches[1], dir, dam_gt.data, dam_frames);
    std::printf(
        "\nscore: image detector, 1 spp, GT not cached, 2 workers (ms per frame and worker)\n\n"
        "| avatar | batch | frames/s | decode | render | landmarks | metrics | slowest |\n"
        "|---|---|---|---|---|---|---|---|\n");
    ScoreRows(benches[0], dir, frames);
    ScoreRows(benches[1], dir, dam_frames);
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "neural_benchmark: %s\n", e.what());
    return 1;
  }
  std::printf(
      "\nscore decodes GT and prediction per frame (two decodes); its render and landmark\n"
      "columns include both frames as well.\n");
  return 0;
}
