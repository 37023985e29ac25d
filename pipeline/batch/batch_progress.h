// Progress of a whole batch (Makefile.eval, Slurm), shown by every `score
// --items` process of it: shards done of all, frames scored in this run,
// frames/s and ETA. On a terminal one rewritten line after each shard; in
// logs (not a terminal, or $CI set) one line a minute across all processes
// of the run, plus the first and the last, instead of a line per shard.
//
// The batch is the items files of one folder (the plan's EVAL/batches/*.items.json,
// pipeline/batch/batch_plan.h); a shard is done when its results.json
// exists. The run started at `start` (Unix seconds; Makefile.eval exports
// AE_RUN_START once per make run, after make re-reads the plan it made, so
// all scoring processes of a run share it): a
// shard whose results.json is older is "done before" and does not count
// towards frames/s or the ETA. The processes agree on when the last line was
// printed through FOLDER/.progress (under an flock of FOLDER/.progress.lock).
#pragma once

#include <ctime>
#include <map>
#include <string>

namespace ae {

struct BatchSnapshot {
  int total = 0;          // shards of the batch
  int done = 0;           // with results.json
  int done_this_run = 0;  // of them, written since the run's start
  long frames_this_run = 0;
  double elapsed_s = 0;  // since the run's start
  double eta_s = -1;     // remaining shards at this run's rate; -1 = unknown yet
};

// "batch: 14/72 shards (19%), 700 frames in 1 min 32 s (7.6 frames/s), ETA 6 min 20 s"
std::string FormatBatchSnapshot(const BatchSnapshot& s);

class BatchProgress {
 public:
  // `folder` holds the batch's *.items.json; `start` <= 0 means now.
  // `terminal`: draw a rewritten line (else log lines, one per `interval_s`).
  BatchProgress(std::string folder, std::time_t start, bool terminal, double interval_s = 60);
  ~BatchProgress();

  // Scans the items files and the shards' results.
  BatchSnapshot Measure(std::time_t now) const;

  // After a shard: prints when due (terminal: always; logs: the run's first
  // line, then once per interval, and the last when every shard is done).
  // Returns what was printed ("" when nothing).
  std::string Report(std::time_t now);

  // The interval's bookkeeping in FOLDER/.progress, exposed for tests:
  // true when a log line is due at `now` (and records it as printed).
  bool TakeLogTurn(std::time_t now, bool final);

 private:
  std::string folder_;
  std::time_t start_;
  bool terminal_;
  double interval_s_;
  bool drawn_ = false;
  mutable std::map<std::string, long> frames_;  // results folder -> frames, once read
};

}  // namespace ae
