// results.json through ReadResults. The per-frame arrays beside it are those
// of a small valid results folder written once at start-up (sequence "s",
// frames [0, 2), the paper's regions), so an input that names sequence "s"
// with frames [0, 2) gets through to the arrays; the .npy readers themselves
// are fuzzed by decoder_npy_fuzz. That folder's own results.json is kept
// as seed.results.json (the seed corpus's copy of it came from there).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "metrics/results_io.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ae::Results r;
  r.model = "seed";
  ae::SequenceScore s;
  s.id = "s";
  s.subject = "amara";
  s.task = "descriptive";
  s.begin = 0;
  s.end = 2;
  const int regions = static_cast<int>(r.settings.summary.regions.size());
  for (int f = 0; f < 2; ++f) {
    ae::FrameRecord fr;
    fr.ResizeRegions(regions);
    for (int k = 0; k < regions; ++k) {
      fr.sq_px2[k] = 1.5 * (f + 1);
      fr.dist_px[k] = 1.0;
      fr.count[k] = 10;
    }
    fr.gt_found = fr.pred_found = true;
    fr.gt_closed = f == 0;
    s.frames.push_back(fr);
  }
  r.sequences.push_back(s);
  ae::SequenceSource src;
  src.avatar = "amara";
  src.gt = "gt/s.npy";
  src.pred = "pred/s.npy";
  src.gt_hash = src.pred_hash = "0123456789abcdef";
  src.total_frames = 2;
  r.sources.push_back(src);
  const std::string dir = ae::fuzz::ScratchDir();
  ae::WriteResults(r, ae::ToolInfo{"0.1.0", ""}, [&](const std::string& name) {
    return dir + "/" + (name == "results.json" ? "seed.results.json" : name);
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("results.json", data, size);
  ae::fuzz::OnlyAeErrors([&] { ae::ReadResults(path); });
  return 0;
}
