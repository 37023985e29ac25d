#include "pipeline/io/sequence.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "decoder/error.h"
#include "decoder/resample.h"
#include "pipeline/io/frame_range.h"

namespace ae {
namespace {

std::string CheckOptions(const SequenceOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps))
    return "--fps = " + FormatNumber(o.fps) + ": must be > 0";
  return "";
}

}  // namespace

std::string AvatarSequence::Warning() const {
  if (!named || (mapping.missing.empty() && mapping.unknown.empty())) return "";
  std::string w = path + ":";
  if (!mapping.missing.empty())
    w += " " + std::to_string(mapping.missing.size()) +
         " avatar coefficients not in the file are 0 (" + JoinNames(mapping.missing) + ")";
  if (!mapping.unknown.empty())
    w += std::string(mapping.missing.empty() ? "" : ";") + " ignored " +
         std::to_string(mapping.unknown.size()) + " columns the avatar lacks (" +
         JoinNames(mapping.unknown) + ")";
  return w;
}

namespace {

// A positional (T, columns) input of `avatar` (file_shape as stored).
void CheckPositionalShape(const std::string& path, const std::vector<size_t>& file_shape,
                          size_t t_count, size_t columns, const Avatar& avatar) {
  const size_t d = static_cast<size_t>(avatar.coefficient_count());
  if (avatar.coefficient_kind == CoefficientKind::kPositions && columns != d) {
    std::string shape;
    for (size_t k = 0; k < file_shape.size(); ++k)
      shape += (k ? ", " : "") + std::to_string(file_shape[k]);
    if (file_shape.empty()) shape = std::to_string(t_count) + ", " + std::to_string(columns);
    const std::string v = std::to_string(avatar.vertex_count());
    throw InputError(path + ": shape (" + shape + "): expected (T, V*3) = (T, " +
                     std::to_string(d) + ") or (T, " + v + ", 3) vertex positions of template " +
                     avatar.source + " (V = " + v + ")");
  }
  if (columns != d)
    throw InputError(path + ": shape (" + std::to_string(t_count) + ", " + std::to_string(columns) +
                     "): " + std::to_string(columns) + " columns, but avatar " + avatar.source +
                     " has " + std::to_string(d) + " coefficients");
}

// At least one frame, every value finite (the error names frame and column).
void CheckFramesFinite(const std::string& path, const NpyArray& seq, const Avatar& avatar) {
  const size_t d = seq.cols(), t_count = seq.rows();
  if (t_count == 0) throw InputError(path + ": shape (0, " + std::to_string(d) + "): no frames");
  for (size_t t = 0; t < t_count; ++t)
    for (size_t c = 0; c < d; ++c) {
      const float v = seq.data[t * d + c];
      if (!std::isfinite(v))
        throw InputError(path + ": frame " + std::to_string(t) + ", column " + std::to_string(c) +
                         " (" + avatar.coefficient_names[c] + "): value " + std::to_string(v) +
                         " is not finite");
    }
}

}  // namespace

AvatarSequence LoadAvatarSequence(const std::string& path, const Avatar& avatar,
                                  const SequenceOptions& o) {
  if (std::string p = CheckOptions(o); !p.empty()) throw UsageError(p);
  CoefficientFileOptions fo;
  fo.format = o.format;
  fo.timecode_fps = o.timecode_fps;
  fo.positional_names = avatar.coefficient_names;
  const bool positions = avatar.coefficient_kind == CoefficientKind::kPositions;
  fo.vertex_positions = positions;
  NamedSequence file = ReadCoefficientFile(path, fo);
  AvatarSequence s;
  s.path = path;
  s.format = file.format;
  s.fps_from_file = file.fps > 0;
  s.fps = s.fps_from_file ? file.fps : o.fps;
  s.times = std::move(file.times);
  const size_t d = static_cast<size_t>(avatar.coefficient_count());
  const size_t t_count = file.frames;
  if (file.names.empty()) {
    CheckPositionalShape(path, file.file_shape, t_count, file.columns, avatar);
    s.seq.shape = {t_count, d};
    s.seq.data = std::move(file.data);
  } else {
    s.named = true;
    s.mapping = MapCoefficientNames(file.names, avatar.coefficient_names, path);
    if (!s.mapping.unknown.empty() && !o.ignore_unknown)
      throw InputError(path + ": " + std::to_string(s.mapping.unknown.size()) +
                       " columns that avatar " + avatar.source +
                       " does not have: " + JoinNames(s.mapping.unknown, 1000) +
                       " (pass --ignore-unknown to ignore them)");
    if (s.mapping.missing.size() == d)
      throw InputError(path + ": no column matches a coefficient of avatar " + avatar.source +
                       " (file columns: " + JoinNames(file.names) + ")");
    s.seq.shape = {t_count, d};
    s.seq.data.assign(t_count * d, 0.0f);
    for (size_t t = 0; t < t_count; ++t)
      for (size_t c = 0; c < d; ++c)
        if (const int j = s.mapping.column_of[c]; j >= 0)
          s.seq.data[t * d + c] = file.data[t * file.columns + j];
  }
  CheckFramesFinite(path, s.seq, avatar);
  return s;
}

AvatarSequence AvatarSequenceFromArray(const std::string& label, const NpyArray& array,
                                       const Avatar& avatar, double fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw UsageError(label + ": fps = " + FormatNumber(fps) + ": must be > 0");
  const size_t t_count = array.shape.empty() ? 0 : array.shape[0];
  size_t columns = 1;
  for (size_t k = 1; k < array.shape.size(); ++k) columns *= array.shape[k];
  const bool positions = avatar.coefficient_kind == CoefficientKind::kPositions;
  if (array.shape.size() != 2 && !(positions && array.shape.size() == 3)) {
    std::string shape;
    for (size_t k = 0; k < array.shape.size(); ++k)
      shape += (k ? ", " : "") + std::to_string(array.shape[k]);
    throw InputError(label + ": shape (" + shape + "): expected (T, D)");
  }
  CheckPositionalShape(label, array.shape, t_count, columns, avatar);
  AvatarSequence s;
  s.path = label;
  s.format = "array";
  s.fps = fps;
  s.seq.shape = {t_count, columns};
  s.seq.data = array.data;
  CheckFramesFinite(label, s.seq, avatar);
  return s;
}

NpyArray LoadSequenceFor(const std::string& path, const Avatar& avatar) {
  return LoadAvatarSequence(path, avatar, SequenceOptions{}).seq;
}

bool ResampleSequence(AvatarSequence* s, double fps) {
  bool uniform = true;
  for (size_t i = 0; i < s->times.size() && uniform; ++i) uniform = s->times[i] == i / s->fps;
  if (s->fps == fps && uniform) {
    s->times.clear();
    return false;
  }
  size_t k = 0;
  s->seq.data =
      ResampleLinear(s->seq.data, s->seq.rows(), s->seq.cols(), s->times, s->fps, fps, &k);
  s->seq.shape[0] = k;
  s->resampled_from = s->fps;
  s->fps = fps;
  s->times.clear();
  return true;
}

NpyArray LoadScoredSequence(const std::string& path, const Avatar& avatar,
                            const SequenceInput& input, double score_fps) {
  SequenceOptions o;
  o.format = input.format;
  o.fps = input.fps;
  o.timecode_fps = input.timecode_fps;
  o.ignore_unknown = true;
  AvatarSequence s = LoadAvatarSequence(path, avatar, o);
  ResampleSequence(&s, score_fps);
  return std::move(s.seq);
}

std::string DescribeSequenceMapping(const std::string& path, const Avatar& avatar,
                                    const SequenceOptions& o) {
  SequenceOptions lenient = o;
  lenient.ignore_unknown = true;
  const AvatarSequence s = LoadAvatarSequence(path, avatar, lenient);
  std::ostringstream out;
  out << "coefficients " << path << "\n";
  out << "format       " << s.format << (s.named ? ", named columns" : ", columns in avatar order")
      << "\n";
  out << "frames       " << s.seq.rows() << "\n";
  out << "frame rate   " << FormatNumber(s.fps) << " Hz ("
      << (s.fps_from_file ? (s.format == "csv" ? "from the timecodes" : "from the file")
                          : "--fps, the file states none")
      << ")\n";
  out << "avatar       " << avatar.source << " (" << avatar.coefficient_count()
      << " coefficients)\n";
  if (!s.named) return out.str();
  out << "mapping      " << (avatar.coefficient_count() - s.mapping.missing.size()) << " of "
      << avatar.coefficient_count() << " coefficients from the file\n";
  for (int c = 0; c < avatar.coefficient_count(); ++c) {
    char line[200];
    const int j = s.mapping.column_of[c];
    if (j >= 0)
      std::snprintf(line, sizeof(line), "  %3d  %-22s <- name %d '%s'", c,
                    avatar.coefficient_names[c].c_str(), j, s.mapping.file_name[c].c_str());
    else
      std::snprintf(line, sizeof(line), "  %3d  %-22s missing: 0 in every frame", c,
                    avatar.coefficient_names[c].c_str());
    out << line << "\n";
  }
  out << "unknown      " << s.mapping.unknown.size()
      << " columns the avatar lacks (an error unless --ignore-unknown)";
  for (const std::string& u : s.mapping.unknown) out << "\n  " << u;
  out << "\n";
  return out.str();
}

std::pair<int, float> ParseCoefficientSetting(const std::string& text, const Avatar& avatar) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError("--set '" + text + "': expected NAME=VALUE, e.g. jawOpen=0.5");
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  const int index = avatar.coefficient_index(name);
  if (index < 0)
    throw UsageError("--set '" + text + "': no coefficient named '" + name + "' in " +
                     avatar.source + " (see `avatar-eval info`)");
  char* end = nullptr;
  const float v = std::strtof(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(v))
    throw UsageError("--set '" + text + "': value '" + value + "' is not a finite number");
  return {index, v};
}

CoefficientFrames::CoefficientFrames(const Avatar& avatar, const std::string& coeffs,
                                     const std::string& frames,
                                     const std::vector<std::string>& sets,
                                     const SequenceOptions& options)
    : context_(!coeffs.empty() ? coeffs
               : sets.empty()  ? "neutral"
                               : "--set") {
  for (const std::string& s : sets) overrides_.push_back(ParseCoefficientSetting(s, avatar));
  if (coeffs.empty()) {
    if (!frames.empty()) throw UsageError("--frames " + frames + ": needs --coeffs");
    seq_.shape = {1, static_cast<size_t>(avatar.coefficient_count())};
    seq_.data = avatar.NeutralCoefficients();
    return;
  }
  AvatarSequence s = LoadAvatarSequence(coeffs, avatar, options);
  warning_ = s.Warning();
  seq_ = std::move(s.seq);
  const FrameRange r = (frames.empty() ? FrameRange{} : FrameRange::Parse(frames))
                           .Resolve(static_cast<long>(seq_.rows()), coeffs);
  begin_ = r.begin;
  end_ = r.end;
}

void CoefficientFrames::Weights(long t, std::vector<float>* weights) const {
  const size_t d = seq_.cols();
  weights->assign(seq_.data.begin() + t * d, seq_.data.begin() + (t + 1) * d);
  for (const auto& [c, v] : overrides_) (*weights)[c] = v;
}

}  // namespace ae
