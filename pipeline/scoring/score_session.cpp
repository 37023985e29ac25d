#include "pipeline/scoring/score_session.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/neural/neural_model.h"
#include "landmarks/detector.h"
#include "landmarks/landmarks.h"
#include "landmarks/oracle.h"
#include "landmarks/scheme.h"
#include "metrics/frame_record.h"
#include "metrics/geometry.h"
#include "metrics/table.h"
#include "pipeline/io/frame_range.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/sequence.h"
#include "pipeline/io/staged_output.h"
#include "pipeline/io/version.h"
#include "pipeline/jobs/landmarks_job.h"
#include "pipeline/scoring/frame_landmarks.h"
#include "pipeline/scoring/model_provenance.h"
#include "pipeline/scoring/score_command.h"
#include "render/visibility_scene.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string Hex16(uint64_t h) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// FNV-1a 64 of an in-memory input: "array", its shape, its float32 bytes.
std::string ArrayHash(const NpyArray& a) {
  uint64_t h = Fnv1a("array");
  auto mix = [&h](const void* p, size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  };
  for (size_t d : a.shape) mix(&d, sizeof(d));
  mix(a.data.data(), a.data.size() * sizeof(float));
  return Hex16(h);
}

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

std::string DefaultCacheDir() {
  if (const char* e = std::getenv("AVATAR_EVAL_CACHE"); e && *e) return e;
  if (const char* e = std::getenv("XDG_CACHE_HOME"); e && *e)
    return std::string(e) + "/avatar-eval";
  if (const char* e = std::getenv("HOME"); e && *e) return std::string(e) + "/.cache/avatar-eval";
  return ".avatar-eval-cache";
}

// Content hash of an avatar: every regular file of its folder (glTF, buffer,
// textures, texture basis), by name and bytes, plus the scheme file and the
// anchors sidecar (when the anchors come from one outside that folder) and a
// template's --avatar-descriptor.
std::string AvatarHash(const std::string& gltf_path, const AvatarLandmarks& landmarks,
                       const std::string& descriptor) {
  std::vector<std::string> files;
  const fs::path dir = fs::path(gltf_path).parent_path();
  for (const auto& e : fs::directory_iterator(dir.empty() ? fs::path(".") : dir))
    if (e.is_regular_file()) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  std::string all;
  for (const std::string& f : files)
    all += fs::path(f).filename().string() + ":" + HashFile(f) + ";";
  all += "scheme:" + HashFile(landmarks.scheme_path);
  if (!landmarks.anchors_path.empty()) all += ";anchors:" + HashFile(landmarks.anchors_path);
  if (!descriptor.empty()) all += ";descriptor:" + HashFile(descriptor);
  // A neural avatar's template and decoder may live in other folders.
  if (IsNeuralAvatarPath(gltf_path)) all += ";neural:" + AvatarContentHash(gltf_path);
  return Hex16(Fnv1a(all));
}

SequenceInput InputOf(const AvatarSequence& a, const std::vector<std::string>& avatar_names) {
  SequenceInput in;
  in.format = a.format;
  in.fps = a.fps;
  in.fps_from_file = a.fps_from_file;
  in.named = a.named;
  in.missing = a.mapping.missing;
  in.ignored = a.mapping.unknown;
  for (size_t c = 0; c < a.mapping.file_name.size(); ++c)
    if (a.mapping.column_of[c] >= 0)
      in.columns.emplace_back(avatar_names[c], a.mapping.file_name[c]);
  return in;
}

// Reads one scored input (GT or prediction) and resamples it to *score_fps;
// a *score_fps <= 0 becomes the file's own rate. `input` is what results.json
// records of it; a name-mapping warning is appended to `warnings`.
NpyArray ReadScoredInput(const std::string& path, const NpyArray* data, const Avatar& avatar,
                         const SequenceOptions& so, double* score_fps, SequenceInput* input,
                         std::vector<std::string>* warnings) {
  AvatarSequence a = data ? AvatarSequenceFromArray(path, *data, avatar, so.fps)
                          : LoadAvatarSequence(path, avatar, so);
  if (*score_fps <= 0) *score_fps = a.fps;
  *input = InputOf(a, avatar.coefficient_names);
  input->timecode_fps = a.format == "csv" ? so.timecode_fps : 0;
  input->resampled = ResampleSequence(&a, *score_fps);
  if (const std::string w = a.Warning(); !w.empty()) warnings->push_back(w);
  return std::move(a.seq);
}

// The session half: the avatar and the instrument, loaded once and shared
// read-only by the workers.
struct AvatarSetup {
  std::string avatar_path;
  Avatar avatar;
  LandmarkScheme scheme;
  AvatarLandmarks landmarks;
  LandmarkRegions regions;
  GeometryRegions geometry;
  RenderOptions render;
  LandmarkMethod method;  // detector (or oracle), its id and model hash
  std::string avatar_hash;
};

AvatarSetup LoadAvatarSetup(const ScoreJobOptions& o) {
  AvatarSetup s;
  s.avatar_path = ResolveAvatar(o.avatar);
  LoadOptions lo;
  lo.avatar_descriptor = o.avatar_descriptor;
  // The oracle reads no pixels (projection and VisibilityScene::Visible are
  // geometry): a glTF avatar's images and texture basis are not loaded. A
  // neural avatar's decoder writes into its template's textures: loaded.
  if (o.detector == "oracle" && !IsNeuralAvatarPath(s.avatar_path)) {
    lo.load_images = false;
    lo.load_texture_basis = false;
  }
  s.avatar = LoadAvatar(s.avatar_path, lo);
  const std::vector<LandmarkAnchor> own_anchors = s.avatar.landmarks;  // the glTF's extras
  s.landmarks = ApplyAvatarLandmarks(s.avatar_path, o.anchors, &s.avatar);
  s.scheme = s.landmarks.scheme;
  s.regions = MetricRegionsOf(s.scheme);
  s.geometry = LoadGeometryRegions(s.avatar_path, o.vertex_sets, s.avatar, own_anchors);
  s.render = o.render;
  s.render.aovs = false;  // the detector reads colour only; the oracle uses Visible()
  s.render.threads = 1;   // parallelism is over frames (one renderer per worker)
  s.method = MakeLandmarkMethod(o.detector, o.landmark_model, o.refine, s.scheme, s.avatar_path,
                                o.refine_options);
  SetTracking(o.track_interval, &s.method);
  s.avatar_hash = AvatarHash(s.avatar_path, s.landmarks, o.avatar_descriptor);
  return s;
}

// The item half: one GT (and prediction) on its frame range.
struct Setup {
  NpyArray gt, pred;  // at score_fps
  double score_fps = 100;
  SequenceInput gt_input, pred_input;
  std::vector<std::string> warnings;
  long begin = 0, end = 0;
  long total_frames = 0;
  std::string gt_hash, pred_hash;
  std::string cache_key_text;
};

Setup LoadItem(const AvatarSetup& a, const ScoreJobOptions& o, bool need_pred) {
  Setup s;
  SequenceOptions so;
  so.timecode_fps = o.timecode_fps;
  so.ignore_unknown = o.ignore_unknown;
  so.format = o.gt_format;
  so.fps = o.gt_fps > 0 ? o.gt_fps : o.fps;
  s.score_fps = o.score_fps;
  s.gt =
      ReadScoredInput(o.gt, o.gt_data.get(), a.avatar, so, &s.score_fps, &s.gt_input, &s.warnings);
  long t = static_cast<long>(s.gt.rows());
  if (need_pred) {
    so.format = o.pred_format;
    so.fps = o.pred_fps > 0 ? o.pred_fps : o.fps;
    s.pred = ReadScoredInput(o.pred, o.pred_data.get(), a.avatar, so, &s.score_fps, &s.pred_input,
                             &s.warnings);
    const long tp = static_cast<long>(s.pred.rows());
    const std::string at = s.gt_input.resampled || s.pred_input.resampled
                               ? " at " + FormatNumber(s.score_fps) + " Hz"
                               : "";
    if (tp != t && !o.trim)
      throw InputError(o.pred + ": " + std::to_string(tp) + " frames" + at + ", but the GT " +
                       o.gt + " has " + std::to_string(t) +
                       " (pass --trim to score the common length)");
    t = std::min(t, tp);
    s.pred_hash = o.pred_data ? ArrayHash(*o.pred_data) : HashFile(o.pred);
  }
  s.total_frames = t;
  const FrameRange r =
      (o.frames.empty() ? FrameRange{} : FrameRange::Parse(o.frames)).Resolve(t, o.gt);
  s.begin = r.begin;
  s.end = r.end;
  s.gt_hash = o.gt_data ? ArrayHash(*o.gt_data) : HashFile(o.gt);
  if (!a.method.warning.empty()) s.warnings.push_back(a.method.warning);

  // The cache key: every input the GT landmarks depend on. v2: the face
  // pass reads one 4x4 block per cell (CoarseGray8), so v1 entries are stale.
  char range[64];
  std::snprintf(range, sizeof(range), "%ld:%ld", s.begin, s.end);
  s.cache_key_text =
      std::string("avatar-eval gt landmarks v2\n") + "avatar " + a.avatar_hash + "\n" + "gt " +
      s.gt_hash + " frames " + range + "\n" + "detector " + a.method.id + " " +
      a.method.model_hash + "\n" + "render " + std::to_string(a.render.width) + "x" +
      std::to_string(a.render.height) + " spp " + std::to_string(a.render.spp) + " shadows " +
      std::to_string(a.render.shadows) + " embree " + ResolvedEmbreeIsa(a.render) + "\n";
  // How the GT was read changes its frames only through the timecode rate and
  // resampling; plain files keep the key they always had.
  if (s.gt_input.format == "csv" || s.gt_input.resampled)
    s.cache_key_text += "gt input " + s.gt_input.format + " " + FormatNumber(s.gt_input.fps) +
                        " Hz -> " + FormatNumber(s.score_fps) + " Hz\n";
  return s;
}

// One frame worker: its own decoder, frames, renderer and detector (none is
// thread-safe), sharing the read-only AvatarSetup. It decodes preferred_batch()
// frames at a time (a neural avatar's network runs on batches; 1 for the
// others). The image detector's worker has a renderer; the oracle's reads no
// pixels, so it decodes positions only and tests visibility on a
// VisibilityScene that refits only the triangles that can move.
struct Worker {
  explicit Worker(AvatarSetup& s)
      : decoder(s.avatar, s.method.image ? DecodeOutputs::kAll : DecodeOutputs::kPositions),
        landmarker(s.method),
        gt_frames(decoder.preferred_batch()),
        pred_frames(decoder.preferred_batch()),
        dynamics(s.geometry.upper_face) {
    if (s.method.image) {
      renderer = std::make_unique<Renderer>(s.avatar, s.render);
      pixels = std::make_unique<OnDemandPixels>(*renderer);
      // A network computes all its outputs anyway (DecodeOutputs).
      if (s.avatar.coefficient_kind != CoefficientKind::kNeural)
        geometry_decoder = std::make_unique<Decoder>(s.avatar, DecodeOutputs::kPositions);
    } else {
      visibility = std::make_unique<VisibilityScene>(s.avatar, decoder.MovingVertices(), s.render);
    }
  }
  Decoder decoder;
  // The image detector's decoder for frames only the geometry metrics read
  // (a cached GT): positions only. Null: `decoder` serves.
  std::unique_ptr<Decoder> geometry_decoder;
  std::unique_ptr<Renderer> renderer;           // image detector
  std::unique_ptr<OnDemandPixels> pixels;       // its pixels, traced as it reads them
  std::unique_ptr<VisibilityScene> visibility;  // oracle
  FrameLandmarker landmarker;
  std::vector<Frame> gt_frames, pred_frames;
  Image image;
  UpperFaceDynamics dynamics;
  ScoreTimings time;         // sums, ms
  double traced_pixels = 0;  // pixels the image detector had traced, summed over frames
  long tracked_frames = 0;   // frames whose tracked fit was kept
  long detected_frames = 0;  // frames the image detector ran on (warm-up included)
  TrackState gt_track, pred_track;
};

// Decodes frames t .. t + n - 1 of `seq` into frames[0 .. n); with
// `geometry_only`, the positions are all that will be read.
void DecodeInto(Worker& w, const NpyArray& seq, const std::string& context, long t, int n,
                Frame* frames, bool geometry_only = false) {
  const size_t d = seq.cols();
  const Decoder& decoder = geometry_only && w.geometry_decoder ? *w.geometry_decoder : w.decoder;
  decoder.DecodeBatch(seq.data.data() + static_cast<size_t>(t) * d, d, n, frames, context, t);
}

std::string CacheEntryDir(const ScoreJobOptions& o, const Setup& s) {
  const std::string dir = o.cache_dir.empty() ? DefaultCacheDir() : o.cache_dir;
  return dir + "/gt-" + Hex16(Fnv1a(s.cache_key_text));
}

// The entry's file list with content hashes, "name hash bytes" per line in
// name order; key.txt and contents.txt itself are not listed.
std::string EntryContents(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "contents.txt" &&
        e.path().filename() != "key.txt")
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string out;
  for (const std::string& n : names)
    out += n + " " + HashFile(dir + "/" + n) + " " + std::to_string(fs::file_size(dir + "/" + n)) +
           "\n";
  return out;
}

// Reads a cache entry. An entry whose files do not match the content hashes
// it was stored with (a truncated copy, a disk error, an edit), or that has
// none (made before they were recorded), is removed and `*problem` says
// why: the caller recomputes it. A different key (a hash collision) is
// recomputed silently; the entry stays for its own key.
bool ReadCachedGt(const AvatarSetup& a, const Setup& s, const std::string& entry, Landmarks* lm,
                  std::string* problem) {
  problem->clear();
  if (!fs::exists(entry + "/gt.json")) return false;
  std::ifstream key(entry + "/key.txt", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(key)), std::istreambuf_iterator<char>());
  if (text != s.cache_key_text) return false;  // a hash collision: recompute
  std::ifstream listed(entry + "/contents.txt", std::ios::binary);
  const std::string recorded((std::istreambuf_iterator<char>(listed)),
                             std::istreambuf_iterator<char>());
  std::string actual;
  try {
    actual = EntryContents(entry);
  } catch (const std::exception& e) {
    actual = std::string("unreadable: ") + e.what();
  }
  if (!listed) {
    *problem =
        "GT cache entry " + entry + ": no content hashes (made by an older version); recomputed";
  } else if (recorded != actual) {
    *problem = "GT cache entry " + entry +
               ": its files do not match the content hashes they were stored with (truncated "
               "or corrupt); recomputed";
  } else {
    try {
      *lm = ReadLandmarks(entry + "/gt");
      if (lm->frames == s.end - s.begin && lm->points == a.scheme.size()) return true;
      *problem = "GT cache entry " + entry + ": " + std::to_string(lm->frames) + " frames of " +
                 std::to_string(lm->points) + " points, expected " +
                 std::to_string(s.end - s.begin) + " of " + std::to_string(a.scheme.size()) +
                 "; recomputed";
    } catch (const Error& e) {
      *problem = "GT cache entry " + entry + ": " + e.what() + "; recomputed";
    }
  }
  // Out of the way (renamed first, so a concurrent reader sees it whole or
  // not at all), then gone; WriteCachedGt stores the recomputed one.
  std::error_code ec;
  const std::string gone = entry + ".bad." + std::to_string(::getpid());
  fs::rename(entry, gone, ec);
  if (!ec) fs::remove_all(gone, ec);
  return false;
}

// Stores GT landmarks as a cache entry: written into a private folder and
// renamed into place, so a reader sees a whole entry or none.
void WriteCachedGt(const AvatarSetup& a, const Setup& s, const std::string& entry,
                   const Landmarks& lm) {
  std::error_code ec;
  fs::create_directories(fs::path(entry).parent_path(), ec);
  const std::string tmp = entry + ".tmp." + std::to_string(::getpid());
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) throw IoError(tmp + ": cannot create the cache entry: " + ec.message());
  // A failed write (a full disk) leaves no private folder behind.
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code e;
      if (!dir.empty()) fs::remove_all(dir, e);
    }
  } cleanup{tmp};
  LandmarksInfo info;
  info.scheme = a.scheme.name;
  info.scheme_version = a.scheme.version;
  info.detector = a.method.id;
  info.model_hash = a.method.model_hash;
  info.source = a.avatar_path + " gt " + s.gt_hash;
  WriteLandmarks(tmp + "/gt", lm, info);
  for (const auto& [name, text] : {std::pair<const char*, std::string>{"key.txt", s.cache_key_text},
                                   {"contents.txt", EntryContents(tmp)}}) {
    std::ofstream out(tmp + "/" + name, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw IoError(tmp + "/" + name + ": write failed");
  }
  fs::rename(tmp, entry, ec);
  if (!ec) cleanup.dir.clear();  // else another run stored the same entry first
}

// Landmarks of one frame into xy / vis (L points); false when no face was
// found. The image detector traces only the pixels it reads unless `full`.
// `track`: the sequence's tracking state (null: from scratch).
bool Landmark(Worker& w, const AvatarSetup& a, const Frame& frame, bool full, int L, float* xy,
              uint8_t* vis, TrackState* track) {
  const auto t0 = Clock::now();
  if (w.visibility) {
    w.visibility->Update(frame.positions);
    const double refit_ms = w.visibility->last_update_ms();
    ProjectOracle(a.avatar, frame, *w.visibility, xy, vis);
    w.time.render_ms += refit_ms;
    w.time.refit_ms += refit_ms;
    w.time.detect_ms += MsSince(t0) - refit_ms;
    return true;
  }
  bool found;
  double render_ms;
  if (full) {
    w.renderer->Render(frame, &w.image);
    render_ms = MsSince(t0);
    found = w.landmarker.Run(a.avatar, frame, *w.renderer, w.image, L, xy, vis, track);
    w.traced_pixels += static_cast<double>(w.pixels->pixels_total());
  } else {
    found = w.landmarker.RunOnDemand(a.avatar, frame, *w.pixels, L, xy, vis, track);
    const RenderTimings& rt = w.renderer->last_timings();
    render_ms = rt.bvh_update_ms + rt.trace_shade_ms;
    w.traced_pixels += static_cast<double>(w.pixels->pixels_traced());
  }
  const double all_ms = MsSince(t0);
  w.time.render_ms += render_ms;
  w.time.refit_ms += w.renderer->last_timings().bvh_update_ms;
  w.time.detect_ms += all_ms - render_ms;
  if (w.landmarker.last_tracked()) ++w.tracked_frames;
  ++w.detected_frames;
  return found;
}

// The frame loop: `workers` threads take chunks of frames in order; every
// frame's results go to its own slot, so the output does not depend on the
// thread count or the scheduling. `gt_cached` = GT landmarks given in `gt_lm`;
// else they are computed into it. Without `pred`, only GT landmarks.
struct LoopResult {
  std::vector<FrameRecord> records;
  UpperFaceDynamics dynamics;
  ScoreTimings timings;  // per frame
  int workers = 0;
  double seconds = 0;
};

// `pool` holds the session's workers; more are made as needed (they are
// kept for the next item).
LoopResult RunFrames(AvatarSetup& a, std::vector<std::unique_ptr<Worker>>& pool, const Setup& s,
                     const ScoreJobOptions& o, bool score_pred, bool gt_cached, Landmarks* gt_lm) {
  const long n = s.end - s.begin;
  const int L = a.scheme.size();
  int workers = o.render.threads > 0 ? o.render.threads
                                     : static_cast<int>(std::thread::hardware_concurrency());
  workers = static_cast<int>(std::max<long>(1, std::min<long>(std::max(1, workers), n)));
  LoopResult out;
  out.workers = workers;
  FrameRecord blank;  // sized once here: the frame loop fills records in place
  blank.ResizeRegions(a.regions.size());
  out.records.assign(score_pred ? n : 0, blank);
  const bool full = a.method.image && o.full_frames;

  while (static_cast<int>(pool.size()) < workers) pool.push_back(std::make_unique<Worker>(a));
  for (int i = 0; i < workers; ++i) {
    pool[i]->dynamics = UpperFaceDynamics(a.geometry.upper_face);
    pool[i]->time = {};
    pool[i]->traced_pixels = 0;
    pool[i]->tracked_frames = 0;
    pool[i]->detected_frames = 0;
  }

  // Chunks of frames, cut at multiples of the chunk size counted from frame
  // 0 of the sequence whatever the thread count or range; decode batches
  // within them likewise. A chunk is whole tracks (a multiple of the track
  // interval K), so only a range that starts inside a track has one to
  // warm up: its frames before the range are landmarked and dropped, and
  // frame t's landmarks are those of any range holding t.
  const int batch = pool[0]->decoder.preferred_batch();
  const int K = a.method.track_interval;
  const bool tracking = K > 1;
  const long chunk = K * ((std::max(4, batch) + K - 1) / K);
  const long first_chunk = s.begin / chunk;
  std::atomic<long> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  long error_frame = -1;
  std::exception_ptr error;

  auto work = [&](Worker& w) {
    std::vector<float> pxy(2 * L), wxy(2 * L);
    std::vector<uint8_t> pvis(L), wvis(L);
    TrackState* gt_track = tracking ? &w.gt_track : nullptr;
    TrackState* pred_track = tracking ? &w.pred_track : nullptr;
    while (!failed.load()) {
      const long j = first_chunk + next.fetch_add(1);
      const long c0 = std::max(s.begin, j * chunk) - s.begin;
      if (c0 >= n) break;
      const long c1 = std::min(n, (j + 1) * chunk - s.begin);
      long t = s.begin + c0;  // the frame an error is ordered by
      try {
        if (tracking) {
          w.gt_track.Reset();
          w.pred_track.Reset();
          // Warm-up: the frames of the first track before the range.
          for (long u = TrackStart(t, K); u < s.begin + c0; u += batch) {
            const int k = static_cast<int>(std::min<long>(batch, s.begin + c0 - u));
            t = u;
            auto t0 = Clock::now();
            if (!gt_cached) DecodeInto(w, s.gt, o.gt, u, k, w.gt_frames.data());
            if (score_pred) DecodeInto(w, s.pred, o.pred, u, k, w.pred_frames.data());
            w.time.decode_ms += MsSince(t0);
            for (int q = 0; q < k; ++q) {
              t = u + q;
              if (!gt_cached)
                Landmark(w, a, w.gt_frames[q], full, L, wxy.data(), wvis.data(), gt_track);
              if (score_pred)
                Landmark(w, a, w.pred_frames[q], full, L, wxy.data(), wvis.data(), pred_track);
            }
          }
        }
        for (long b0 = c0; b0 < c1; b0 += batch) {
          const int k = static_cast<int>(std::min<long>(batch, c1 - b0));
          t = s.begin + b0;
          auto t0 = Clock::now();
          DecodeInto(w, s.gt, o.gt, t, k, w.gt_frames.data(), gt_cached);
          if (score_pred) DecodeInto(w, s.pred, o.pred, t, k, w.pred_frames.data());
          w.time.decode_ms += MsSince(t0);
          for (int q = 0; q < k; ++q) {
            const long i = b0 + q;
            t = s.begin + i;
            if (tracking && IsKeyframe(t, K)) {
              w.gt_track.Reset();
              w.pred_track.Reset();
            }
            Frame& gt_frame = w.gt_frames[q];
            Frame& pred_frame = w.pred_frames[q];
            float* gxy = gt_lm->frame_xy(static_cast<int>(i));
            uint8_t* gvis = gt_lm->frame_visibility(static_cast<int>(i));
            if (!gt_cached)
              gt_lm->found[i] = Landmark(w, a, gt_frame, full, L, gxy, gvis, gt_track) ? 1 : 0;
            if (score_pred) {
              const bool found =
                  Landmark(w, a, pred_frame, full, L, pxy.data(), pvis.data(), pred_track);
              t0 = Clock::now();
              FrameRecord& r = out.records[i];
              LandmarkFrame g{gxy, gvis, gt_lm->found[i] != 0};
              LandmarkFrame p{pxy.data(), pvis.data(), found};
              ScoreLandmarkFrame(a.regions, g, p, o.closure_threshold_px, &r);
              ScoreGeometryFrame(a.geometry, gt_frame.positions, pred_frame.positions, &r);
              w.dynamics.AddFrame(a.avatar.positions, gt_frame.positions, pred_frame.positions);
              w.time.metrics_ms += MsSince(t0);
            }
            done.fetch_add(1);
          }
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error_frame < 0 || t < error_frame) {
          error_frame = t;
          error = std::current_exception();
        }
        failed = true;
        return;
      }
    }
  };

  const auto t0 = Clock::now();
  Progress progress(score_pred ? "score" : "gt landmarks", n, o.frame_progress);
  std::vector<std::thread> threads;
  for (int i = 1; i < workers; ++i) threads.emplace_back(work, std::ref(*pool[i]));
  if (progress.enabled()) {
    // Worker 0 runs on its own thread so this one can draw the progress line.
    threads.emplace_back(work, std::ref(*pool[0]));
    while (done.load() < n && !failed.load()) {
      progress.Update(done.load());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  } else {
    work(*pool[0]);
  }
  for (std::thread& th : threads) th.join();
  progress.Finish();
  if (error) std::rethrow_exception(error);
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();

  out.dynamics = UpperFaceDynamics(a.geometry.upper_face);
  double traced = 0, tracked = 0, detected = 0;
  for (int i = 0; i < workers; ++i) {
    const Worker* w = pool[i].get();
    if (score_pred) out.dynamics.Merge(w->dynamics);
    out.timings.decode_ms += w->time.decode_ms / n;
    out.timings.render_ms += w->time.render_ms / n;
    out.timings.refit_ms += w->time.refit_ms / n;
    out.timings.detect_ms += w->time.detect_ms / n;
    out.timings.metrics_ms += w->time.metrics_ms / n;
    traced += w->traced_pixels;
    tracked += static_cast<double>(w->tracked_frames);
    detected += static_cast<double>(w->detected_frames);
  }
  if (a.method.image && detected > 0) {
    out.timings.traced_fraction =
        traced / (detected * static_cast<double>(pool[0]->pixels->pixels_total()));
    out.timings.tracked_fraction = tracked / detected;
  }
  return out;
}

std::string ScoreValidate(const ScoreJobOptions& o, bool need_pred) {
  if (o.gt.empty()) return "--gt: the GT coefficient file is required";
  if (need_pred && o.pred.empty()) return "--pred: the prediction file is required";
  if (o.detector != "image" && o.detector != "oracle")
    return "--detector = '" + o.detector + "': must be image or oracle";
  if (!(o.fps > 0 && std::isfinite(o.fps)))
    return "--fps = " + FormatNumber(o.fps) + ": must be > 0";
  for (const auto& [name, v] : {std::pair<const char*, double>{"--gt-fps", o.gt_fps},
                                {"--pred-fps", o.pred_fps},
                                {"--score-fps", o.score_fps},
                                {"--timecode-fps", o.timecode_fps}})
    if (!(v >= 0 && std::isfinite(v)))
      return std::string(name) + " = " + FormatNumber(v) + ": must be > 0 (or 0 = default)";
  if (!(o.closure_threshold_px > 0 && std::isfinite(o.closure_threshold_px)))
    return "--closure-threshold = " + std::to_string(o.closure_threshold_px) + ": must be > 0";
  if (o.render.threads < 0)
    return "--threads = " + std::to_string(o.render.threads) + ": must be >= 0";
  if (std::string p = TrackIntervalProblem(o.track_interval); !p.empty()) return p;
  if (std::string p = o.refine_options.Validate(); !p.empty()) return p;
  if (std::string p = o.summary.Validate(); !p.empty()) return p;
  RenderOptions r = o.render;
  r.threads = 0;
  return r.Validate();
}

// GT landmarks of the item's range, from the cache or computed (and stored).
// A cache entry that failed verification is recomputed and `warnings` says so.
Landmarks GtLandmarks(const AvatarSetup& a, const Setup& s, const ScoreJobOptions& o, bool* cached,
                      std::string* entry, std::vector<std::string>* warnings) {
  Landmarks lm;
  *cached = false;
  entry->clear();
  if (o.use_cache) {
    *entry = CacheEntryDir(o, s);
    std::string problem;
    *cached = ReadCachedGt(a, s, *entry, &lm, &problem);
    if (!problem.empty()) warnings->push_back(problem);
  }
  if (!*cached) {
    lm.Resize(static_cast<int>(s.end - s.begin), a.scheme.size());
    lm.image_width = a.render.width;
    lm.image_height = a.render.height;
  }
  return lm;
}

// The session fields of ScoreJobOptions, each as (flag, printed value).
std::vector<std::pair<std::string, std::string>> SessionFields(const ScoreJobOptions& o) {
  const RenderOptions& r = o.render;
  const RefineOptions& f = o.refine_options;
  auto num = [](double v) { return FormatNumber(v); };
  return {{"--avatar", o.avatar},
          {"--avatar-descriptor", o.avatar_descriptor},
          {"--anchors", o.anchors.anchors},
          {"--scheme", o.anchors.scheme},
          {"scheme folder", o.anchors.scheme_dir},
          {"--vertex-sets", o.vertex_sets},
          {"--detector", o.detector},
          {"--landmark-model", o.landmark_model},
          {"--track-interval", std::to_string(o.track_interval)},
          {"--refine", o.refine ? "on" : "off"},
          {"refine huber", num(f.huber_px)},
          {"refine prior weight", num(f.prior_weight)},
          {"refine iterations", std::to_string(f.max_iterations)},
          {"--width", std::to_string(r.width)},
          {"--height", std::to_string(r.height)},
          {"--spp", std::to_string(r.spp)},
          {"--threads", std::to_string(r.threads)},
          {"render kernel", RenderKernelName(r.kernel)},
          {"--embree-isa", r.embree_isa},
          {"--shadows", r.shadows ? "on" : "off"},
          {"ambient", num(r.ambient)},
          {"specular", num(r.specular)},
          {"background",
           num(r.background[0]) + "," + num(r.background[1]) + "," + num(r.background[2])}};
}

}  // namespace

std::string ScoreJobOptions::Validate() const { return ScoreValidate(*this, true); }

struct ScoreSession::Impl {
  ScoreJobOptions opened;
  AvatarSetup a;
  std::vector<std::unique_ptr<Worker>> pool;  // made on first use, kept between items
};

ScoreSession::ScoreSession(const ScoreJobOptions& options) : impl_(new Impl) {
  // The session fields are validated with a stand-in item.
  ScoreJobOptions check = options;
  if (check.gt.empty()) check.gt = "-";
  if (std::string p = ScoreValidate(check, false); !p.empty()) throw UsageError(p);
  impl_->opened = options;
  impl_->a = LoadAvatarSetup(options);
}

ScoreSession::~ScoreSession() = default;

std::string ScoreSession::Mismatch(const ScoreJobOptions& item) const {
  const auto want = SessionFields(impl_->opened), got = SessionFields(item);
  for (size_t i = 0; i < want.size(); ++i)
    if (want[i].second != got[i].second)
      return want[i].first + ": '" + got[i].second + "' vs the session's '" + want[i].second + "'";
  return "";
}

std::string ScoreSession::PrepareGtCache(const ScoreJobOptions& o, bool* was_cached,
                                         std::vector<std::string>* warnings) {
  if (std::string p = ScoreValidate(o, false); !p.empty()) throw UsageError(p);
  if (!o.use_cache) throw UsageError("--no-cache: nothing to prepare without a cache");
  if (std::string m = Mismatch(o); !m.empty())
    throw UsageError("score session: the item differs in " + m);
  AvatarSetup& a = impl_->a;
  const Setup s = LoadItem(a, o, false);
  std::string entry;
  std::vector<std::string> notes;
  Landmarks lm = GtLandmarks(a, s, o, was_cached, &entry, &notes);
  if (warnings) warnings->insert(warnings->end(), notes.begin(), notes.end());
  if (!*was_cached) {
    RunFrames(a, impl_->pool, s, o, false, false, &lm);
    WriteCachedGt(a, s, entry, lm);
  }
  return entry;
}

Landmarks ScoreSession::Landmark(const ScoreJobOptions& o) {
  if (std::string p = ScoreValidate(o, false); !p.empty()) throw UsageError(p);
  if (std::string m = Mismatch(o); !m.empty())
    throw UsageError("score session: the item differs in " + m);
  AvatarSetup& a = impl_->a;
  const Setup s = LoadItem(a, o, false);
  Landmarks lm;
  lm.Resize(static_cast<int>(s.end - s.begin), a.scheme.size());
  lm.image_width = a.render.width;
  lm.image_height = a.render.height;
  RunFrames(a, impl_->pool, s, o, false, false, &lm);
  return lm;
}

NpyArray ScoreSession::Coefficients(const ScoreJobOptions& o) {
  if (std::string p = ScoreValidate(o, false); !p.empty()) throw UsageError(p);
  const Setup s = LoadItem(impl_->a, o, false);
  const size_t d = s.gt.cols();
  NpyArray out;
  out.shape = {static_cast<size_t>(s.end - s.begin), d};
  out.data.assign(s.gt.data.begin() + s.begin * d, s.gt.data.begin() + s.end * d);
  return out;
}

const Avatar& ScoreSession::avatar() const { return impl_->a.avatar; }

ScoreJobResult ScoreSession::Score(const ScoreJobOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  if (std::string m = Mismatch(o); !m.empty())
    throw UsageError("score session: the item differs in " + m);
  AvatarSetup& a = impl_->a;
  const Setup s = LoadItem(a, o, true);
  ScoreJobResult result;
  std::vector<std::string> cache_notes;
  Landmarks gt_lm =
      GtLandmarks(a, s, o, &result.gt_from_cache, &result.gt_cache_entry, &cache_notes);
  LoopResult loop = RunFrames(a, impl_->pool, s, o, true, result.gt_from_cache, &gt_lm);
  if (o.use_cache && !result.gt_from_cache) WriteCachedGt(a, s, result.gt_cache_entry, gt_lm);

  SequenceScore seq;
  seq.id = o.sequence_id.empty() ? Stem(o.gt) : o.sequence_id;
  seq.subject = o.subject.empty() ? Stem(a.avatar_path) : o.subject;
  seq.task = o.task;
  seq.begin = s.begin;
  seq.end = s.end;
  seq.frames = std::move(loop.records);
  seq.dynamics = std::move(loop.dynamics);

  SequenceSource src;
  src.avatar = o.avatar.empty() ? Stem(a.avatar_path) : o.avatar;
  src.gt = o.gt;
  src.pred = o.pred;
  src.gt_hash = s.gt_hash;
  src.pred_hash = s.pred_hash;
  src.total_frames = s.total_frames;
  src.gt_input = s.gt_input;
  src.pred_input = s.pred_input;
  src.avatar_hash = a.avatar_hash;
  src.command = ScoreCommand(o);

  Results& r = result.results;
  r.model = o.model_name.empty() ? Stem(o.pred) : o.model_name;
  r.settings.detector = o.detector;
  r.settings.detector_id = a.method.id;
  r.settings.model_hash = a.method.model_hash;
  r.settings.scheme = a.scheme.name;
  r.settings.width = a.render.width;
  r.settings.height = a.render.height;
  r.settings.spp = a.render.spp;
  r.settings.shadows = a.render.shadows;
  r.settings.embree_isa = ResolvedEmbreeIsa(a.render);
  r.settings.fps = s.score_fps;
  r.settings.closure_threshold_px = o.closure_threshold_px;
  r.settings.summary = o.summary;
  r.settings.summary.closure_measured = !a.scheme.inner_lip_pairs.empty();
  r.settings.summary.regions = a.regions.names;
  r.settings.vertex_sets = a.geometry.source;
  r.settings.landmark_anchors = a.landmarks.origin;
  r.settings.anchors_file = a.landmarks.anchors_path;
  r.sequences.push_back(std::move(seq));
  r.sources.push_back(src);

  result.pooled = Summarize({&r.sequences[0]}, r.settings.summary);
  result.frames = s.end - s.begin;
  result.workers = loop.workers;
  result.seconds = loop.seconds;
  result.timings = loop.timings;
  result.warnings = s.warnings;
  result.warnings.insert(result.warnings.end(), cache_notes.begin(), cache_notes.end());

  if (!o.out.empty()) {
    StagedOutput staged(o.out);
    WriteResults(r, {kToolVersion, ToolCommit()},
                 [&](const std::string& name) { return staged.Path(name); });
    staged.Commit();
  }
  return result;
}

ScoreJobResult RunScoreJob(const ScoreJobOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  return ScoreSession(o).Score(o);
}

std::string PrepareGtCache(const ScoreJobOptions& o, bool* was_cached,
                           std::vector<std::string>* warnings) {
  if (std::string p = ScoreValidate(o, false); !p.empty()) throw UsageError(p);
  if (!o.use_cache) throw UsageError("--no-cache: nothing to prepare without a cache");
  return ScoreSession(o).PrepareGtCache(o, was_cached, warnings);
}

}  // namespace ae
