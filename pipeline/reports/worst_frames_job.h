// `avatar-eval worst-frames`: a PNG gallery of the frames a scoring run got
// most wrong. From a results.json (metrics/results_io.h) it takes the N frames
// with the largest per-frame landmark MSE of one region (sq_px2 / count of the
// frame's record; frames without a counted landmark of the region are
// skipped; ties: earlier sequence in the results, then earlier frame), and
// re-renders each from the stored sources (avatar, GT and prediction files,
// checked against the hashes recorded at scoring time) with the results'
// render settings and detector, landmarks drawn.
//
// Gallery: one column per chosen frame, largest error first; a caption band
// (kWorstFramesCaptionHeight px: sequence, frame, time, error with its unit)
// over the GT cell over the prediction cell; cells are the render scaled by
// `scale` (area average, rounded to whole pixels).
#pragma once

#include <string>
#include <vector>

#include "landmarks/anchors.h"

namespace ae {

constexpr int kWorstFramesCaptionHeight = 64;

struct WorstFramesOptions {
  std::string results;           // results.json of a scoring run
  std::string sequence;          // sequence id; empty = every sequence of the results
  int n = 8;                     // frames to show, [1, 64]
  std::string metric = "mouth";  // a region of the results (settings.regions) or "all"
  double scale = 0.5;            // cell = render size x scale, in [0.1, 2]
  int threads = 0;               // render threads; 0 = all hardware threads
  std::string out;               // gallery .png (written atomically)
  // --anchors, --scheme of the scoring run (landmarks/anchors.h); an empty
  // scheme = the results' settings.scheme.
  AnchorOptions anchors;

  // Empty when valid, else one line naming the flag, its value and the constraint.
  std::string Validate() const;
};

struct WorstFrame {
  std::string sequence;  // sequence id
  long frame = 0;        // frame index in the sequence's files
  double error = 0;      // per-frame MSE of the region, px^2
};

struct WorstFramesResult {
  std::string out;
  int width = 0, height = 0;  // gallery size, px
  int cell_width = 0, cell_height = 0;
  std::vector<WorstFrame> frames;  // the columns, left to right (largest error first)
};

// The frames RunWorstFramesJob would show, without rendering anything.
// Throws ae::Error like RunWorstFramesJob.
std::vector<WorstFrame> SelectWorstFrames(const WorstFramesOptions& options);

// Throws ae::Error: kUsage (options, unknown sequence id, a --metric that is
// not a region of the results), kInput (malformed
// results, no frame with the region's landmarks, a source file whose hash no
// longer matches), kIo (missing files). Writes nothing unless it succeeds.
WorstFramesResult RunWorstFramesJob(const WorstFramesOptions& options);

}  // namespace ae
