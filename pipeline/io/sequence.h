// Coefficient sequences as the pipeline uses them: a (T, D) float32 array in
// the avatar's coefficient order, read from any coefficient file
// (decoder/coefficient_file.h), mapped by name (decoder/coefficient_names.h)
// and checked against the avatar before any work starts.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "decoder/avatar.h"
#include "decoder/coefficient_file.h"
#include "decoder/coefficient_names.h"
#include "decoder/npy.h"
#include "metrics/results_io.h"

namespace ae {

struct SequenceOptions {
  std::string format;           // npy, npz, csv, json; empty = by extension
  double fps = 100;             // Hz, the rate of a file that states none
  double timecode_fps = 0;      // CSV timecode rate, Hz; 0 = inferred
  bool ignore_unknown = false;  // named columns the avatar lacks: ignored, else an error
};

// A coefficient file mapped onto an avatar.
struct AvatarSequence {
  std::string path;
  std::string format;          // as read
  NpyArray seq;                // (T, D), D = the avatar's coefficient count, avatar order
  double fps = 100;            // frame rate, Hz: the file's, else SequenceOptions::fps
  bool fps_from_file = false;  // the file states its rate (CSV timecodes, JSON, npz fps)
  std::vector<double> times;   // frame times in s (CSV); empty = uniform, i / fps
  bool named = false;          // columns mapped by name (else positional)
  CoefficientMapping mapping;  // when named
  double resampled_from = 0;   // the file's rate when ResampleSequence changed it, else 0

  // One line listing the avatar coefficients the file lacks (they are 0) and
  // the ignored columns; "" when there are none.
  std::string Warning() const;
};

// Reads `path` and checks it against `avatar`. Positional files (.npy, .npz
// without names): D == coefficient count (the error names both numbers); for
// a template-mesh avatar (CoefficientKind::kPositions) D = 3 V vertex
// positions, (T, V*3) or (T, V, 3) float32/float64 (the error names the
// shape and the expected V).
// Named files: columns mapped by name; columns the avatar lacks are an error
// listing them unless `ignore_unknown`; coefficients the file lacks are 0
// (see Warning()). At least one frame; every value finite (the error names
// the frame, the column and its coefficient name). Throws ae::Error.
AvatarSequence LoadAvatarSequence(const std::string& path, const Avatar& avatar,
                                  const SequenceOptions& options);

// An in-memory (T, D) array (the Python module's input) checked as a
// positional file is: D == the avatar's coefficient count (a template-mesh
// avatar: (T, V*3) or (T, V, 3) positions), at least one frame, every value
// finite; `label` names it in errors; its rate is `fps`. Throws ae::Error.
AvatarSequence AvatarSequenceFromArray(const std::string& label, const NpyArray& array,
                                       const Avatar& avatar, double fps);

// LoadAvatarSequence(path, avatar, {}).seq: any format at its own rate.
NpyArray LoadSequenceFor(const std::string& path, const Avatar& avatar);

// Puts `s` on the uniform axis k / fps (decoder/resample.h, linear): when its
// rate differs from `fps` or its frame times are not exactly i / fps. Sets
// `resampled_from`, `fps` and clears `times`. Returns whether it resampled.
bool ResampleSequence(AvatarSequence* s, double fps);

// A scored input again, as results.json recorded it (SequenceInput): read
// with its format, rate and CSV timecode rate (named columns the avatar
// lacks ignored, as the score accepted them) and resampled to the scoring
// rate `score_fps` as `score` did. For `worst-frames`, which re-renders scored frames.
NpyArray LoadScoredSequence(const std::string& path, const Avatar& avatar,
                            const SequenceInput& input, double score_fps);

// `avatar-eval info --coeffs FILE`: the file's format, frames and rate, then
// per avatar coefficient the column it comes from (or "missing: 0"), then the
// columns the avatar lacks. Multi-line, ends with a newline.
std::string DescribeSequenceMapping(const std::string& path, const Avatar& avatar,
                                    const SequenceOptions& options);

// Named coefficient values ("jawOpen=0.7"); the name must be one of the
// avatar's coefficients and the value finite. Throws ae::Error(kUsage).
std::pair<int, float> ParseCoefficientSetting(const std::string& text, const Avatar& avatar);

// The coefficient frames a job works on: a (T, D) sequence read with
// LoadAvatarSequence at its own rate (or, without one, a single frame of
// Avatar::NeutralCoefficients(): the neutral face), a half-open frame range of it ("A:B", empty =
// all) and NAME=VALUE overrides applied to every frame. Throws ae::Error
// (kUsage for a bad range or setting).
class CoefficientFrames {
 public:
  CoefficientFrames(const Avatar& avatar, const std::string& coeffs, const std::string& frames,
                    const std::vector<std::string>& sets, const SequenceOptions& options = {});

  long begin() const { return begin_; }
  long end() const { return end_; }
  long size() const { return end_ - begin_; }
  // Where the weights come from, for error messages: the file path, "--set"
  // or "neutral".
  const std::string& context() const { return context_; }
  // AvatarSequence::Warning() of the file ("" without one).
  const std::string& warning() const { return warning_; }
  // The weights of frame t (begin() <= t < end()), overrides applied;
  // `weights` is resized to the coefficient count.
  void Weights(long t, std::vector<float>* weights) const;

 private:
  NpyArray seq_;
  std::vector<std::pair<int, float>> overrides_;
  long begin_ = 0, end_ = 1;
  std::string context_, warning_;
};

}  // namespace ae
