// The one error type of avatar-eval. Library code throws it; `main` catches it
// in one place and maps the kind to an exit code (pipeline/cli/exit_codes.h).
//
// Messages are one line and carry their context: the file, the field or frame,
// the offending value and the broken constraint, e.g.
//   "seq.npy: shape (120, 51): column count 51 != avatar coefficient count 52"
#pragma once

#include <stdexcept>
#include <string>

namespace ae {

class Error : public std::runtime_error {
 public:
  enum class Kind {
    kUsage,     // a bad command line or option value
    kInput,     // malformed or inconsistent input data (shape, NaN, bad glTF)
    kIo,        // a file that cannot be found, read or written
    kInternal,  // a bug or a library failure we did not expect
  };
  Error(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

inline Error UsageError(const std::string& m) { return Error(Error::Kind::kUsage, m); }
inline Error InputError(const std::string& m) { return Error(Error::Kind::kInput, m); }
inline Error IoError(const std::string& m) { return Error(Error::Kind::kIo, m); }
inline Error InternalError(const std::string& m) { return Error(Error::Kind::kInternal, m); }

// "<context>: frame <i>" (or just the context for frame_index < 0), the
// prefix of a per-frame message.
inline std::string FramePrefix(const std::string& context, long frame_index) {
  return frame_index >= 0 ? context + ": frame " + std::to_string(frame_index) : context;
}

// A library's message (OpenImageIO, OpenCV, tinyobjloader, ...) made fit for
// one of ours: CR and LF become spaces, trailing spaces are dropped.
inline std::string OneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

}  // namespace ae
