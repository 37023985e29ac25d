// Progress of a long run on a terminal: frames done, frames/s and ETA on one
// rewritten stderr line. Silent when stderr is not a terminal or CI is set,
// so logs and CI output stay clean.
#pragma once

#include <chrono>
#include <string>

namespace ae {

class Progress {
 public:
  // `allowed` = false keeps it silent whatever the terminal.
  Progress(std::string label, long total, bool allowed = true);
  ~Progress();
  // Reports `done` of `total` frames; redraws at most ~10 times a second.
  void Update(long done);
  // Clears the line.
  void Finish();
  bool enabled() const { return enabled_; }

  // True when progress should be shown: stderr is a TTY and $CI is unset.
  static bool ShouldShow();

 private:
  std::string label_;
  long total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace ae
