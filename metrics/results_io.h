// results.json and its per-frame arrays: the stored form of a scoring run,
// from which every table, merge and check is made (never recomputed from
// renders).
//
// Layout of a results folder DIR:
//   DIR/results.json                      schema "avatar-eval/results", version 1
//   DIR/<id>.landmark_sq_px2.npy          (T, R) float64, per region (settings.regions + all)
//   DIR/<id>.landmark_dist_px.npy         (T, R) float64
//   DIR/<id>.landmark_counts.npy          (T, 2, R) int64: [count, excluded] per region
//   DIR/<id>.closure.npy                  (T, 4) uint8: gt_found, pred_found, gt_closed,
//                                         pred_closed
//   DIR/<id>.lip_gap_px.npy               (T, 2) float32: GT, prediction (NaN = undetermined)
//   DIR/<id>.geometry_mm.npy              (T, 4) float64: lve_max_sq_mm2, lve_max_mm,
//                                         lve_centred_max_mm, mve_mm
//   DIR/<id>.upper_face_vertices.npy      (V,) int64
//   DIR/<id>.upper_face_moments.npy       (V, 4, 2) int64: ExactSum halves (high, low) of
//                                         sum d_gt, sum d_gt^2, sum d_pred, sum d_pred^2
// for every sequence id; T = the sequence's scored frames, R = the number of
// regions including "all" (settings.summary.regions: the landmark scheme's
// regions in report order, then "all"; 6 for the paper's regions). The
// per-frame values are stored exactly, so `merge` reproduces what scoring
// the whole would have written, bit for bit.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "metrics/sequence_score.h"
#include "metrics/summary.h"

namespace ae {

// What produced the scores. Two results merge only when these agree.
struct ScoreSettings {
  std::string detector;     // "image" or "oracle"
  std::string detector_id;  // LandmarkDetector::id() (+ "+ceres") or "oracle"
  std::string model_hash;   // landmark model hash; empty for the oracle
  std::string scheme;       // landmark scheme name
  int width = 960, height = 640, spp = 1;
  bool shadows = false;
  // The Embree kernel set the renders were traced with (render/renderer.h
  // ResolvedEmbreeIsa): sets differ in the last bits of hits, so results
  // from CPUs that run different sets are not bit-comparable. "" = not
  // recorded (files written before it was).
  std::string embree_isa;
  double fps = 100;  // the scoring rate: both sequences' frames are at it
  double closure_threshold_px = 2.0;
  // summary.closure_measured is written as "lip_closure": "measured" or
  // "not measured: scheme S has no inner-lip pairs" (absent in older files =
  // measured). summary.regions is written as "regions" (without the final
  // "all") only when it is not the paper's five (PaperRegionsWithAll());
  // absent, as in older files, it reads as them.
  SummaryOptions summary;
  // Where the LVE/MVE/FDD vertex sets came from (metrics/geometry.h
  // GeometryRegions::source): "materials", "sidecar" or "anchors"; "" = not
  // recorded (files written before it was).
  std::string vertex_sets;
  // The anchors' origin (landmarks/anchors.h AvatarLandmarks::origin):
  // "extras", "sidecar" or "anchors"; "" = not recorded.
  std::string landmark_anchors;
  // The anchors sidecar read (as the job named it), when landmark_anchors is
  // "sidecar" or "anchors"; worst-frames re-reads it.
  std::string anchors_file;
};

// How one input coefficient file was read (pipeline/io/sequence.h): recorded
// per sequence as "gt_input" / "pred_input".
struct SequenceInput {
  std::string format = "npy";        // npy, npz, csv, json
  double fps = 100;                  // the file's frame rate, Hz
  bool fps_from_file = false;        // stated by the file (else the --fps options)
  bool resampled = false;            // linearly resampled to settings.fps
  bool named = false;                // columns mapped by name (else avatar order)
  std::vector<std::string> missing;  // avatar coefficients the file lacks (0)
  std::vector<std::string> ignored;  // file columns the avatar lacks (--ignore-unknown)
  // When named: (avatar coefficient, the file's name for it), avatar order.
  std::vector<std::pair<std::string, std::string>> columns;
  // CSV only: the --timecode-fps the file was read with, Hz; 0 = inferred
  // from its frame field (decoder/coefficient_file.h). Written for CSV inputs
  // only; absent (older results, other formats) reads as 0.
  double timecode_fps = 0;
};

// Where one scored sequence came from.
struct SequenceSource {
  std::string avatar;   // as given (built-in name or path)
  std::string gt;       // GT coefficient file
  std::string pred;     // prediction coefficient file
  std::string gt_hash;  // FNV-1a 64 of the files' bytes, 16 hex digits
  std::string pred_hash;
  long total_frames = 0;  // GT frames at the scoring rate (the range scored is in the score)
  SequenceInput gt_input, pred_input;
  // Provenance (empty = not recorded, files written before it was). The
  // avatar's content hash (every file of its folder, the scheme, the anchors
  // sidecar, a template's descriptor: pipeline/scoring/score_session.cpp
  // AvatarHash), and the `score` command that reproduces this sequence's
  // scores: the flags that change results, without --frames (see "frames"),
  // --out, --cache and --threads.
  std::string avatar_hash;
  std::string command;
};

// The program that wrote a results file: "tool": {"name", "version", "commit"}.
struct ToolInfo {
  std::string version;
  std::string commit;  // git commit of the build; "" = not recorded
};

struct Results {
  std::string model;  // model name (a label; free text)
  ScoreSettings settings;
  std::vector<SequenceScore> sequences;
  std::vector<SequenceSource> sources;  // parallel to `sequences`
};

// Writes results.json and the per-frame arrays of every sequence into `dir`
// through `path_of(name)`, which maps a file name to the path to write it to
// (a staging folder; results.json is requested last, so a folder whose
// results.json exists is complete). JSON: model, tool version, settings, the
// pooled metrics, groups by task and by subject, per-sequence metrics, each
// metric as {value, unit, better[, ci95]}. Throws ae::Error(kIo).
void WriteResults(const Results& results, const ToolInfo& tool,
                  const std::function<std::string(const std::string&)>& path_of);

// The JSON document alone (for printing and tests).
std::string ResultsJson(const Results& results, const ToolInfo& tool);

// Reads results.json and the arrays beside it. Every field is checked: a
// wrong schema, version, shape or missing file is an ae::Error(kInput or
// kIo) naming the file and the field.
Results ReadResults(const std::string& results_json);

// Merges results of one model: shards of a sequence are concatenated
// (MergeAll), different sequences are pooled. Settings must agree (the error
// names the field and both values; region lists first), and so must the
// sources of shards (files, hashes, avatar content).
Results MergeResults(const std::vector<Results>& parts);

}  // namespace ae
