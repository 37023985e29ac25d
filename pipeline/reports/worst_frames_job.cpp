#include "pipeline/reports/worst_frames_job.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/detector.h"
#include "landmarks/overlay.h"
#include "landmarks/scheme.h"
#include "metrics/frame_record.h"
#include "metrics/results_io.h"
#include "pipeline/io/sequence.h"
#include "pipeline/reports/frame_canvas.h"
#include "pipeline/scoring/frame_landmarks.h"
#include "render/image_io.h"
#include "render/renderer.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

const cv::Scalar kBackground(22, 22, 26), kText(235, 235, 235), kAccent(255, 160, 40);

std::string Num(double v, const char* format = "%g") {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

// A source path as stored in the results: as is when it exists (relative to
// the working folder, as `score` was given it), else relative to the results
// folder.
std::string LocateSource(const std::string& path, const std::string& results_json) {
  std::error_code ec;
  if (path.empty() || fs::exists(path, ec) || fs::path(path).is_absolute()) return path;
  const fs::path beside = fs::path(results_json).parent_path() / path;
  return fs::exists(beside, ec) ? beside.string() : path;
}

void CheckHash(const std::string& path, const std::string& hash, const std::string& what) {
  if (hash.empty()) return;
  const std::string now = HashFile(path);
  if (now != hash)
    throw InputError(path + ": " + what + " file changed since scoring (hash " + now +
                     ", results recorded " + hash + ")");
}

struct Candidate {
  int seq = 0;
  long frame = 0;
  double error = 0;
};

std::vector<Candidate> Select(const Results& r, const WorstFramesOptions& o) {
  const std::vector<std::string>& regions = r.settings.summary.regions;
  const auto it = std::find(regions.begin(), regions.end(), o.metric);
  if (it == regions.end())
    throw UsageError("--metric = '" + o.metric + "': not a region of " + o.results + " (" +
                     RegionListText(regions) + ")");
  const size_t region = static_cast<size_t>(it - regions.begin());
  bool seen = o.sequence.empty();
  std::vector<Candidate> all;
  for (size_t q = 0; q < r.sequences.size(); ++q) {
    const SequenceScore& s = r.sequences[q];
    if (!o.sequence.empty() && s.id != o.sequence) continue;
    seen = true;
    for (size_t j = 0; j < s.frames.size(); ++j) {
      const FrameRecord& f = s.frames[j];
      if (f.count[region] <= 0) continue;
      all.push_back(Candidate{static_cast<int>(q), s.begin + static_cast<long>(j),
                              f.sq_px2[region] / f.count[region]});
    }
  }
  if (!seen) {
    std::string ids;
    for (const SequenceScore& s : r.sequences) ids += (ids.empty() ? "" : ", ") + s.id;
    throw UsageError("--sequence '" + o.sequence + "': not in " + o.results + " (it has " + ids +
                     ")");
  }
  if (all.empty())
    throw InputError(o.results + ": no scored frame has a visible " + o.metric + " landmark");
  // Candidates are in (sequence, frame) order already, so a stable sort by
  // error keeps ties in that order.
  std::stable_sort(all.begin(), all.end(),
                   [](const Candidate& a, const Candidate& b) { return a.error > b.error; });
  if (all.size() > static_cast<size_t>(o.n)) all.resize(o.n);
  return all;
}

// An avatar with what drawing its landmarks needs.
struct AvatarKit {
  Avatar avatar;
  LandmarkScheme scheme;
  std::unique_ptr<Decoder> decoder;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<LandmarkMethod> method;
  std::unique_ptr<FrameLandmarker> landmarker;
};

// Renders frame `t` of `seq` and draws it, scaled, with its landmarks, at (x, y).
void DrawCell(AvatarKit& kit, const NpyArray& seq, const std::string& context, long t, int cw,
              int ch, int x, int y, cv::Mat* canvas) {
  const size_t d = seq.cols();
  Frame frame;
  Image image;
  const int L = kit.scheme.size();
  std::vector<float> xy(2 * L);
  std::vector<uint8_t> vis(L);
  // A tracked detector landmarks the frames of t's track up to t, as score did.
  const int K = kit.method->track_interval;
  TrackState track;
  bool found = false;
  for (long u = TrackStart(t, K); u <= t; ++u) {
    kit.decoder->Decode(seq.data.data() + u * d, d, &frame, context, u);
    kit.renderer->Render(frame, &image);
    found = kit.landmarker->Run(kit.avatar, frame, *kit.renderer, image, L, xy.data(), vis.data(),
                                K > 1 ? &track : nullptr);
  }
  Image cell = ScaleLinear(image, cw, ch);
  if (found) {
    const float sx = static_cast<float>(cw) / image.width,
                sy = static_cast<float>(ch) / image.height;
    for (int p = 0; p < L; ++p) {
      xy[2 * p] *= sx;
      xy[2 * p + 1] *= sy;
    }
    DrawLandmarks(kit.scheme, xy.data(), vis.data(), std::max(1.5f, 3.0f * sx), &cell);
  }
  PutLinear(cell, x, y, canvas);
  if (!found) DrawText(canvas, "no face found", x + 8, y + ch - 10, 0.45, kAccent);
}

}  // namespace

std::string WorstFramesOptions::Validate() const {
  if (results.empty()) return "--results: the results.json of a scoring run is required";
  if (out.empty()) return "--out: the gallery .png is required";
  if (n < 1 || n > 64) return "--n = " + std::to_string(n) + ": must be in [1, 64]";
  if (metric.empty()) return "--metric = '': must name a region of the results (e.g. mouth, all)";
  if (!(scale >= 0.1 && scale <= 2)) return "--scale = " + Num(scale) + ": must be in [0.1, 2]";
  if (threads < 0) return "--threads = " + std::to_string(threads) + ": must be >= 0";
  return "";
}

std::vector<WorstFrame> SelectWorstFrames(const WorstFramesOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  const Results r = ReadResults(o.results);
  std::vector<WorstFrame> out;
  for (const Candidate& c : Select(r, o))
    out.push_back(WorstFrame{r.sequences[c.seq].id, c.frame, c.error});
  return out;
}

WorstFramesResult RunWorstFramesJob(const WorstFramesOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  const Results r = ReadResults(o.results);
  const std::vector<Candidate> chosen = Select(r, o);

  RenderOptions ro;
  ro.width = r.settings.width;
  ro.height = r.settings.height;
  ro.spp = r.settings.spp;
  ro.shadows = r.settings.shadows;
  ro.embree_isa = r.settings.embree_isa;  // "" (older results): this CPU's best
  ro.threads = o.threads;
  ro.aovs = false;
  if (std::string p = ro.Validate(); !p.empty()) throw InputError(o.results + ": settings: " + p);
  // The detector the results name: "+ceres" refinement, "+trackK" tracking
  // (the frames drawn are landmarked as score landmarked them).
  const bool refine = r.settings.detector_id.find("+ceres") != std::string::npos;
  const int track_interval = TrackIntervalOf(r.settings.detector_id);

  // Load each avatar and each source sequence once, checking the hashes.
  std::map<std::string, std::unique_ptr<AvatarKit>> kits;
  std::map<int, std::pair<NpyArray, NpyArray>> seqs;
  std::map<int, std::pair<std::string, std::string>> paths;
  for (const Candidate& c : chosen) {
    if (seqs.count(c.seq)) continue;
    const SequenceSource& src = r.sources[c.seq];
    std::unique_ptr<AvatarKit>& kit = kits[src.avatar];
    if (!kit) {
      kit = std::make_unique<AvatarKit>();
      const std::string path = ResolveAvatar(LocateSource(src.avatar, o.results));
      kit->avatar = LoadAvatar(path);
      AnchorOptions ao = o.anchors;
      if (ao.scheme.empty()) ao.scheme = r.settings.scheme;
      if (ao.anchors.empty() && r.settings.landmark_anchors == "anchors")
        ao.anchors = LocateSource(r.settings.anchors_file, o.results);
      kit->scheme = ApplyAvatarLandmarks(path, ao, &kit->avatar).scheme;
      kit->decoder = std::make_unique<Decoder>(kit->avatar);
      kit->renderer = std::make_unique<Renderer>(kit->avatar, ro);
      kit->method = std::make_unique<LandmarkMethod>(
          MakeLandmarkMethod(r.settings.detector, "", refine, kit->scheme, path));
      SetTracking(track_interval, kit->method.get());
      kit->landmarker = std::make_unique<FrameLandmarker>(*kit->method);
    }
    const std::string gt = LocateSource(src.gt, o.results);
    const std::string pred = LocateSource(src.pred, o.results);
    CheckHash(gt, src.gt_hash, "GT");
    CheckHash(pred, src.pred_hash, "prediction");
    seqs[c.seq] = {LoadScoredSequence(gt, kit->avatar, src.gt_input, r.settings.fps),
                   LoadScoredSequence(pred, kit->avatar, src.pred_input, r.settings.fps)};
    paths[c.seq] = {gt, pred};
    for (const NpyArray* a : {&seqs[c.seq].first, &seqs[c.seq].second})
      if (static_cast<long>(a->rows()) < r.sequences[c.seq].end)
        throw InputError((a == &seqs[c.seq].first ? gt : pred) + ": " + std::to_string(a->rows()) +
                         " frames, but results scored frames up to " +
                         std::to_string(r.sequences[c.seq].end));
  }

  WorstFramesResult result;
  result.cell_width = std::max(1, static_cast<int>(std::lround(ro.width * o.scale)));
  result.cell_height = std::max(1, static_cast<int>(std::lround(ro.height * o.scale)));
  const int cw = result.cell_width, ch = result.cell_height;
  const int cols = static_cast<int>(chosen.size());
  result.width = cols * cw;
  result.height = kWorstFramesCaptionHeight + 2 * ch;
  cv::Mat canvas(result.height, result.width, CV_8UC3, kBackground);

  const std::string region = o.metric;
  for (int col = 0; col < cols; ++col) {
    const Candidate& c = chosen[col];
    const SequenceScore& s = r.sequences[c.seq];
    AvatarKit& kit = *kits[r.sources[c.seq].avatar];
    const int x0 = col * cw;
    DrawCell(kit, seqs[c.seq].first, paths[c.seq].first, c.frame, cw, ch, x0,
             kWorstFramesCaptionHeight, &canvas);
    DrawCell(kit, seqs[c.seq].second, paths[c.seq].second, c.frame, cw, ch, x0,
             kWorstFramesCaptionHeight + ch, &canvas);
    const std::string lines[3] = {"#" + std::to_string(col + 1) + "  " + s.id,
                                  "frame " + std::to_string(c.frame) +
                                      ", t = " + Num(c.frame / r.settings.fps, "%.2f") + " s",
                                  region + " MSE " + Num(c.error, "%.3g") + " px^2"};
    for (int k = 0; k < 3; ++k) {
      // Shrunk to fit narrow cells.
      const int room = cw - 12;
      double font = 0.5;
      while (font > 0.25 && TextWidth(lines[k], font) > room) font -= 0.05;
      DrawText(&canvas, lines[k], x0 + 6, 17 + 20 * k, font, k == 2 ? kAccent : kText);
    }
    const std::string model = r.model.empty() || r.model == s.id ? "" : ": " + r.model;
    DrawText(&canvas, "GT", x0 + 6, kWorstFramesCaptionHeight + 18, 0.5, kText);
    DrawText(&canvas, "prediction" + model, x0 + 6, kWorstFramesCaptionHeight + ch + 18, 0.5,
             kText);
    if (col > 0) cv::line(canvas, {x0, 0}, {x0, result.height - 1}, cv::Scalar(55, 55, 62), 1);
    result.frames.push_back(WorstFrame{s.id, c.frame, c.error});
  }

  const fs::path out(o.out);
  std::error_code ec;
  if (out.has_parent_path()) fs::create_directories(out.parent_path(), ec);
  WritePng(o.out, CanvasToLinear(canvas));
  result.out = o.out;
  return result;
}

}  // namespace ae
