// `avatar-eval compare-images`: numeric image comparison for CI, with the
// semantics of OpenImageIO's idiff (ImageBufAlgo::compare underneath).
//
// Values are compared as the files store them, read as float: 8-bit PNG
// values / 255 (sRGB-encoded, not linearised), EXR values as they are (linear),
// every channel (so AOV channels of EXR renders too).
//   - a pixel fails when any channel differs by more than `fail`, and warns
//     when any differs by more than `warn`;
//   - an image fails when more than `fail_percent` % of its pixels fail, or
//     when any channel differs by more than `hard_fail`, or on a non-finite
//     mismatch (Inf or NaN against a number: idiff ignores those unless a hard
//     limit is set; we always fail). It warns when more than `warn_percent` %
//     of its pixels warn (and it did not fail). Equal Infs / NaNs match.
//   - a size or channel-count mismatch, or a file on only one side (folder
//     mode), fails that image (it is not an input error).
// PSNR is OpenImageIO's: 20 log10(peak / RMS error), peak = max(1, largest
// value in either image); +inf for identical images.
//
// The difference image is |reference - test| per channel, divided by the
// largest finite difference of that image so it maps to 1 (all 0 when the
// images are equal; a non-finite mismatch is 1). It is written via
// OpenImageIO in the format of its extension (8-bit for PNG; float for EXR;
// formats other than EXR get the first 3 channels when there are more than 4),
// atomically, also when the comparison fails.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace ae {

struct CompareImagesOptions {
  std::string reference;      // an image file (PNG, EXR, any OpenImageIO format) or a folder
  std::string test;           // the same kind as `reference`
  double fail = 0.02;         // --fail: per-channel difference that makes a pixel fail
  double fail_percent = 0.0;  // --failpercent: % of failing pixels allowed
  double warn = 0.01;         // --warn: per-channel difference that makes a pixel warn
  double warn_percent = 0.0;  // --warnpercent: % of warning pixels allowed
  double hard_fail = std::numeric_limits<double>::infinity();  // --hardfail
  // --diff: difference image path (file mode) or folder (folder mode: one
  // image per compared pair, named like the inputs). Empty = none.
  std::string diff;

  // Empty when valid, else one line naming the flag, value and constraint.
  std::string Validate() const;
};

enum class ImageVerdict { kPass, kWarn, kFail };
const char* VerdictName(ImageVerdict verdict);  // "PASS", "WARN", "FAIL"

struct ImageComparison {
  std::string name;  // the file name (folder mode) or the test path
  std::string reference_path, test_path;
  ImageVerdict verdict = ImageVerdict::kPass;
  bool compared = false;  // false: missing on one side, or size/channel mismatch
  std::string reason;     // why it failed or warned (or could not be compared)

  int width = 0, height = 0, channels = 0;
  double mean_error = 0.0;  // mean |difference| over every channel value
  double rms_error = 0.0;
  double psnr = 0.0;  // dB
  double max_error = 0.0;
  int max_x = 0, max_y = 0;  // pixel of the largest difference
  std::string max_channel;   // its channel name
  long long pixels = 0, failing = 0, warning = 0;
  std::string diff_path;  // the written difference image, if any
};

struct CompareImagesResult {
  bool folders = false;
  std::vector<ImageComparison> images;  // in name order
  int passed = 0, warned = 0, failed = 0;
  bool fail = false;   // any image failed -> exit 1
  std::string report;  // one line per image + one summary line
};

// Throws ae::Error for bad options and for unreadable inputs (a missing path,
// a file that is not an image, an empty folder pair); the CLI maps those to 2.
CompareImagesResult RunCompareImages(const CompareImagesOptions& options);

}  // namespace ae
