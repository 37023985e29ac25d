// A long-running scorer: the avatar, its landmarks, vertex sets, the
// detector and the frame workers (decoder, renderer, landmarker each) are
// loaded once and then score any number of (GT, prediction, frame range)
// items. `score` is one session scoring one item; `score-batch` and the
// Makefile.eval batch rules use one session per (avatar, settings) group, so
// a batch pays the ~1.2 s of loading once instead of once per shard.
//
// Every item's results are byte-identical to RunScoreJob on the same
// options: nothing a worker keeps between items changes a frame's result
// (the BVH is refit to each frame, the detector keeps no state between
// frames; tests/pipeline/score_session_test.cpp checks it).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "decoder/avatar.h"
#include "landmarks/landmarks.h"
#include "pipeline/scoring/score_job.h"

namespace ae {

class ScoreSession {
 public:
  // Loads what `options` names of the avatar and the instrument: avatar,
  // avatar_descriptor, anchors, vertex_sets, detector, landmark_model,
  // refine, refine_options, render. The other fields are per item. Throws
  // ae::Error as RunScoreJob does.
  explicit ScoreSession(const ScoreJobOptions& options);
  ~ScoreSession();
  ScoreSession(const ScoreSession&) = delete;
  ScoreSession& operator=(const ScoreSession&) = delete;

  // Scores one item. Its session fields must equal the ones the session was
  // opened with, else ae::Error(kUsage) naming the first that differs.
  ScoreJobResult Score(const ScoreJobOptions& item);

  // Fills the GT landmark cache entry of `item` (no prediction needed);
  // returns the entry's folder.
  std::string PrepareGtCache(const ScoreJobOptions& item, bool* was_cached,
                             std::vector<std::string>* warnings = nullptr);

  // The session detector's landmarks of item.gt's frames (item.pred is not
  // read; no cache): what `score` computes for a GT. NaN points and found 0
  // where the image detector finds no face.
  Landmarks Landmark(const ScoreJobOptions& item);

  // The (T, D) coefficient frames of item.gt that Score and Landmark work
  // on: read, checked, put on the scoring rate and cut to item.frames.
  NpyArray Coefficients(const ScoreJobOptions& item);

  const Avatar& avatar() const;

  // "" when `item` can be scored by this session, else the first session
  // field that differs, as "--flag: A vs B".
  std::string Mismatch(const ScoreJobOptions& item) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ae
