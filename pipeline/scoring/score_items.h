// `avatar-eval score --items FILE`: many (sequence, range, prediction) items
// in one process, one ScoreSession per avatar, so a batch pays the avatar's
// and the detector's loading once (~1.2 s) instead of once per shard.
// Makefile.eval's plan (pipeline/batch/batch_plan.h) writes one items file per
// avatar. Each item's results folder is byte-identical to what `score` with
// the same flags writes (pipeline/scoring/score_session.h), and is written
// atomically, so a killed run leaves whole items or none.
//
// Items file (JSON):
//   {"schema": "avatar-eval/score-items", "version": 1,
//    "items": [{"avatar": "amara", "gt": "gt/a.npy", "pred": "p/a.npy",
//               "frames": "600:650", "name": "model", "id": "a",
//               "subject": "amara", "task": "descriptive", "fps": 100,
//               "pred_fps": 30, "out": "eval/shards/model/a.600-650"}, ...]}
// avatar, gt, pred and out are required; the others default as `score`'s
// flags do (frames: all; fps 0 = --fps; pred_fps 0 = none). Relative paths
// are relative to the working folder, as on the command line.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "pipeline/scoring/score_job.h"

namespace ae {

struct ScoreItem {
  std::string avatar, gt, pred, frames, name, id, subject, task, out;
  double fps = 0, pred_fps = 0;
};

// Throws ae::Error (kIo unreadable, kInput naming the file, item and field).
std::vector<ScoreItem> ReadScoreItems(const std::string& path);
// The file ReadScoreItems reads (written atomically).
void WriteScoreItems(const std::string& path, const std::vector<ScoreItem>& items);

struct ScoreItemsOptions {
  std::string items;       // --items FILE
  ScoreJobOptions shared;  // every other `score` flag; its per-item fields are ignored
  // --skip-fresh: an item whose results.json exists and is newer than its GT,
  // its prediction and every `newer_than` file is not scored again (what
  // make decides per shard), and the run holds an exclusive lock on
  // ITEMS.lock, so concurrent runs of one items file score each item once.
  bool skip_fresh = false;
  std::vector<std::string> newer_than;  // --newer-than FILE (repeatable)
  // --count-stale: with skip_fresh, only count the items that would be
  // scored (ScoreItemsResult::scored stays 0; nothing is loaded or written).
  bool count_stale = false;
  // --batch-progress FOLDER: after each scored item, the progress of the
  // whole batch whose items files are in FOLDER (pipeline/batch/
  // batch_progress.h; the run's start from $AE_RUN_START), and no per-frame
  // progress line.
  std::string batch_progress;
  std::string Validate() const;
};

struct ScoreItemsResult {
  int items = 0, scored = 0, fresh = 0;
  int stale = 0;                      // items not fresh (with count_stale: not scored)
  long frames = 0;                    // frames scored
  double seconds = 0;                 // wall clock, loading included
  std::vector<std::string> warnings;  // per item, deduplicated
};

// Scores the items in file order. `on_item(k, n, item, scored, result)` is
// called after each (result is null for a fresh item). Throws ae::Error on
// the first item that fails, prefixed with the items file and the item;
// items done before it keep their results.
ScoreItemsResult RunScoreItems(
    const ScoreItemsOptions& options,
    const std::function<void(int, int, const ScoreItem&, const ScoreJobResult*)>& on_item = {});

}  // namespace ae
