#include "pipeline/sequence.h"

#include <cmath>
#include <cstdlib>

#include "decoder/error.h"
#include "pipeline/frame_range.h"

namespace ae {

NpyArray LoadSequenceFor(const std::string& path, const Avatar& avatar) {
  NpyArray seq = ReadCoefficientSequence(path);
  const size_t d = seq.cols();
  if (static_cast<int>(d) != avatar.coefficient_count())
    throw InputError(path + ": shape (" + std::to_string(seq.rows()) + ", " + std::to_string(d) +
                     "): " + std::to_string(d) + " columns, but avatar " + avatar.source + " has " +
                     std::to_string(avatar.coefficient_count()) + " coefficients");
  if (seq.rows() == 0) throw InputError(path + ": shape (0, " + std::to_string(d) + "): no frames");
  for (size_t t = 0; t < seq.rows(); ++t)
    for (size_t c = 0; c < d; ++c) {
      const float v = seq.data[t * d + c];
      if (!std::isfinite(v))
        throw InputError(path + ": frame " + std::to_string(t) + ", column " + std::to_string(c) +
                         " (" + avatar.coefficient_names[c] + "): value " + std::to_string(v) +
                         " is not finite");
    }
  return seq;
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
                                     const std::vector<std::string>& sets)
    : context_(coeffs.empty() ? "--set" : coeffs) {
  for (const std::string& s : sets) overrides_.push_back(ParseCoefficientSetting(s, avatar));
  if (coeffs.empty()) {
    if (!frames.empty()) throw UsageError("--frames " + frames + ": needs --coeffs");
    seq_.shape = {1, static_cast<size_t>(avatar.coefficient_count())};
    seq_.data.assign(avatar.coefficient_count(), 0.0f);
    return;
  }
  seq_ = LoadSequenceFor(coeffs, avatar);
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
