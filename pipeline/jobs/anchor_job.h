// `avatar-eval anchor`: landmark anchors for a new head, placed by
// registering a built-in head to it (landmarks/anchor_fit.h), written as an
// anchors sidecar (landmarks/anchors.h) with an overlay PNG.
#pragma once

#include <string>
#include <vector>

#include "landmarks/anchor_fit.h"

namespace ae {

struct AnchorJobOptions {
  std::string avatar;             // --avatar: the head to anchor (path or built-in name)
  std::string avatar_descriptor;  // --avatar-descriptor of a template mesh
  std::string out;                // --out: the sidecar JSON to write
  std::string scheme;             // --scheme: the source's anchor set; empty = its first
  std::string source;             // --source: built-in to register; empty = the first
  std::string overlay;            // --overlay: PNG of the result; empty = none
  int threads = 0;                // render threads for the overlay (image does not depend on it)
  AnchorFitOptions fit;

  // Empty when valid, else one line naming the field, value and rule.
  std::string Validate() const;
};

struct AnchorJobResult {
  AnchorFitResult fit;
  std::string scheme;  // scheme name of the anchors written
  // Metres per target unit at the source head's scale (1 / fit.scale: the
  // source is a metre-unit built-in), so distances can be read in mm
  // whatever the target's unit.
  double source_metres_per_unit = 1;
  // Per inner-lip pair (upper, lower names): the gap between the placed
  // anchors on the target at neutral and at jawOpen = 1 (target units; the
  // latter NaN when the avatar has no jawOpen).
  std::vector<std::string> lip_names;
  std::vector<double> lip_rest, lip_open;
  // One line per inner-lip pair that does not separate at jawOpen = 1 (its
  // gap under a tenth of the pairs' median opening): both anchors on one
  // point or one lip, so closure cannot be read from that pair.
  std::vector<std::string> warnings;
  double seconds = 0;
};

// Loads both heads (neutral = NeutralCoefficients, decoded), fits, writes
// `out` atomically (and `overlay`). Throws ae::Error: kUsage for bad options,
// kIo for an --out / --overlay whose folder does not exist, kInput for a head
// without triangles.
AnchorJobResult RunAnchorJob(const AnchorJobOptions& options);

// AnchorJobResult::warnings of a result's lip gaps.
std::vector<std::string> LipPairWarnings(const AnchorJobResult& result);

// The lines `anchor` prints: fit residuals, transfer distances and lip gaps,
// each in target units and in mm at the source head's scale.
std::string AnchorSummaryText(const AnchorJobResult& result);

}  // namespace ae
