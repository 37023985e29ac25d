#include "pipeline/io/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace ae {

bool Progress::ShouldShow() {
  const char* ci = std::getenv("CI");
  if (ci != nullptr && ci[0] != '\0') return false;
  return isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, long total, bool allowed)
    : label_(std::move(label)),
      total_(total),
      enabled_(allowed && ShouldShow()),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(long done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double s = std::chrono::duration<double>(now - start_).count();
  const double fps = s > 0 ? done / s : 0.0;
  const double eta = fps > 0 ? (total_ - done) / fps : 0.0;
  std::fprintf(stderr, "\r%s %ld/%ld frames  %.1f frames/s  ETA %.0f s   ", label_.c_str(), done,
               total_, fps, eta);
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::Finish() {
  if (!enabled_ || !drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace ae
