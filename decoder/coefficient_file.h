// Coefficient files with or without names: the readers behind every
// `--coeffs`, `--gt` and `--pred`. The format is chosen by extension (.npy,
// .npz, .csv, .json) unless CoefficientFileOptions::format names it.
//
//   .npy   (T, D) float32/float64 (decoder/npy.h); no names: the columns are
//          in the avatar's coefficient order; no frame rate.
//   .npz   np.savez / np.savez_compressed archive (read with libzip). Members:
//          `weights` (T, D) float32/float64, else the only 2-d float member;
//          `names` (D,) strings ('<U..' as np.array(names) writes, or '|S..'),
//          else the only string member (none: columns in avatar order);
//          optional `fps`, a float scalar.
//   .csv   a header row of column names, then one row per frame, comma
//          separated. The Live Link Face layout: `Timecode` (HH:MM:SS:FF.mmm),
//          `BlendshapeCount` (skipped), the ARKit names (`EyeBlinkLeft`, ...),
//          head and eye rotations. Without a `Timecode` column every column is
//          a coefficient and the file has no frame rate.
//   .json  the audio-to-face export layout: {"exportFps": 30, "numPoses": 52,
//          "numFrames": T, "facsNames": [...], "weightMat": [[...], ...]}
//          (numPoses / numFrames, when present, must agree; other keys are
//          ignored).
//
// Live Link Face timecodes: HH:MM:SS is wall-clock time, FF the frame within
// the second at the timecode rate R, .mmm a fraction of a timecode frame. Row
// time = HH*3600 + MM*60 + SS + (FF + .mmm) / R, relative to the first row.
// R is CoefficientFileOptions::timecode_fps when set, else max(FF) + 1 over
// the file rounded up to the next of 24, 25, 30, 48, 50, 60, 100, 120; that
// needs a file whose FF wraps to 0 at least once (>= 1 s long), otherwise it
// is an error asking for the rate. The file's frame rate is R / (median row
// step in timecode frames), snapped to R * k when the step is 1/k within 5%.
// A row whose time does not increase is an error (non-monotonic), and so is a
// step longer than 1.5 median steps (a gap: dropped frames).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ae {

struct CoefficientFileOptions {
  std::string format;       // "npy", "npz", "csv", "json"; empty = by extension
  double timecode_fps = 0;  // CSV timecode rate R (Hz); 0 = inferred (see above)
  // Names of the columns of a file without names (.npy), for error messages
  // ("frame 3, column 1 (mouthClose)"); usually the avatar's. A positional
  // file with another column count is returned unchecked for its caller to
  // report the shape (pipeline/io/sequence.h does, then checks the values).
  std::vector<std::string> positional_names;
  // Vertex positions (a template-mesh avatar): a (T, V, 3) .npy or npz
  // `weights` array is read as (T, V * 3), row-major (vertex-major, x y z).
  bool vertex_positions = false;
};

// A coefficient sequence as a file holds it: named columns (or positional),
// the file's frame rate when it states one, per-frame times when it has them.
struct NamedSequence {
  std::string source;              // the file path, for messages
  std::string format;              // "npy", "npz", "csv" or "json"
  std::vector<std::string> names;  // column names; empty = avatar order (.npy)
  double fps = 0;                  // the file's frame rate, Hz; 0 = it states none
  std::vector<double> times;       // frame times, s from the first (CSV); empty = i / fps
  size_t frames = 0, columns = 0;
  // The array's shape as stored (.npy, .npz), e.g. (T, V, 3); empty for
  // CSV/JSON. For messages about the shape.
  std::vector<size_t> file_shape;
  std::vector<float> data;  // frames x columns, row-major, every value finite
};

// "npy", "npz", "csv" or "json": `format` when not empty (checked), else by
// the extension of `path` (case-insensitive). Throws ae::Error(kUsage).
std::string CoefficientFormatOf(const std::string& path, const std::string& format);

// Reads any of the formats. Every bad value is a one-line ae::Error(kInput)
// naming the file, the row/frame, the column and the value: NaN, Inf, text in
// a number field, ragged rows, an empty file, bad timecodes. A missing or
// unreadable file is kIo.
NamedSequence ReadCoefficientFile(const std::string& path, const CoefficientFileOptions& options);

// A rate or value for messages and keys: "%.9g" ("60", "29.97", "1e-05"),
// locale-free (the programs run in the "C" locale).
std::string FormatNumber(double v);

}  // namespace ae
