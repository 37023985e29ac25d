// Throughput of `score` with the GT landmarks cached (the batch case: many
// models against one GT), 960x640, 2 frame workers, at 1 and 4 spp, for the
// image detector (pixels traced on demand, and full frames for reference)
// and the oracle. Prints one row per configuration with frames/s and ms per
// stage; compare rows between commits on a quiet machine.
//
//   <build>/tests/pipeline/score_benchmark [frames (default 400)] [workers (default 2)]
//                                          [track interval (default: score's)]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "decoder/error.h"
#include "pipeline/scoring/score_job.h"
#include "tests/pipeline/bare_kernel.h"

int main(int argc, char** argv) {
  const long frames = argc > 1 ? std::atol(argv[1]) : 400;
  const int workers = argc > 2 ? std::atoi(argv[2]) : 2;
  const int track_interval = argc > 3 ? std::atoi(argv[3]) : ae::ScoreJobOptions{}.track_interval;
  const std::string demo = std::string(AE_ASSET_DIR) + "/demo/";
  const std::string cache = std::string(AE_TEST_TMP_DIR) + "/score_benchmark_cache";
  std::printf(
      "score throughput, GT cached: amara_descriptive frames 1000:%ld vs delay_80ms, "
      "960x640, %d workers, track interval %d\n\n",
      1000 + frames, workers, track_interval);
  try {
    // The reference first: a bare full-frame kernel on the same mesh and
    // frames (tests/pipeline/bare_kernel.h), in this run.
    const ae::BareKernelResult bare =
        ae::RunBareKernel("amara", demo + "predictions/delay_80ms/amara_descriptive.npy", 1000,
                          1000 + frames, workers);
    const double bare_fps = bare.frames / bare.seconds;
    std::printf(
        "| detector | pixels | spp | frames | seconds | frames/s | x bare kernel | traced | "
        "tracked | decode ms | render ms | landmarks ms | metrics ms |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::printf(
        "| bare kernel | every pixel, shading \\|N.D\\| | 1 | %ld | %.2f | %.1f | 1.00 | "
        "100.0%% | - | - | %.2f (refit %.2f) | - | - |\n",
        bare.frames, bare.seconds, bare_fps, bare.refit_ms + bare.trace_ms, bare.refit_ms);
    std::fflush(stdout);
    struct Row {
      const char* detector;
      bool full;
      int spp;
    };
    for (const Row& row : {Row{"image", false, 1}, Row{"image", true, 1}, Row{"image", false, 4},
                           Row{"image", true, 4}, Row{"oracle", false, 1}}) {
      ae::ScoreJobOptions o;
      o.avatar = "amara";
      o.gt = demo + "gt/amara_descriptive.npy";
      o.pred = demo + "predictions/delay_80ms/amara_descriptive.npy";
      o.frames = "1000:" + std::to_string(1000 + frames);
      o.detector = row.detector;
      o.full_frames = row.full;
      o.render.spp = row.spp;
      o.render.threads = workers;
      o.track_interval = track_interval;
      o.cache_dir = cache;
      o.summary.bootstrap.resamples = 0;
      bool cached = false;
      ae::PrepareGtCache(o, &cached);
      const auto t0 = std::chrono::steady_clock::now();
      const ae::ScoreJobResult r = ae::RunScoreJob(o);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const ae::ScoreTimings& t = r.timings;
      const bool image = std::string(row.detector) == "image";
      const double fps = r.frames / r.seconds;
      std::printf(
          "| %s | %s | %d | %ld | %.2f | %.1f | %.2f | %.1f%% | %.1f%% | %.2f | %.2f (refit %.2f) "
          "| "
          "%.2f | %.2f |\n",
          row.detector,
          !image     ? "-"
          : row.full ? "full frames"
                     : "on demand",
          row.spp, r.frames, wall, fps, fps / bare_fps, 100 * t.traced_fraction,
          100 * t.tracked_fraction, t.decode_ms, t.render_ms, t.refit_ms, t.detect_ms,
          t.metrics_ms);
      std::fflush(stdout);
    }
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "score_benchmark: %s\n", e.what());
    return 1;
  }
  std::printf(
      "\nframes/s = frames / frame-loop wall time (setup and loading excluded; the "
      "seconds column includes them). Stage times are ms per frame and worker; render = BVH "
      "refit + tracing (on demand: of the blocks the detector read; traced = their share of the "
      "frame's pixels; tracked = the share of frames tracked from the previous one, "
      "score --track-interval; oracle: the refit of the triangles that can move, "
      "render/visibility_scene.h), "
      "landmarks = the detector without the tracing (oracle: projection and occlusion rays).\n");
  return 0;
}
