#include "pipeline/batch/batch_progress.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "decoder/atomic_file.h"
#include "pipeline/scoring/score_items.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string Duration(double s) {
  const long t = std::lround(std::max(0.0, s));
  char buf[64];
  if (t < 60)
    std::snprintf(buf, sizeof buf, "%ld s", t);
  else if (t < 3600)
    std::snprintf(buf, sizeof buf, "%ld min %ld s", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", t / 3600, (t % 3600) / 60);
  return buf;
}

std::time_t MTime(const fs::path& p, bool* exists) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  *exists = !ec;
  if (ec) return 0;
  const auto sys = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
      t - fs::file_time_type::clock::now() + std::chrono::system_clock::now());
  return std::chrono::system_clock::to_time_t(sys);
}

// Frames of a range "A:B"; -1 when open-ended or absent.
long RangeFrames(const std::string& frames) {
  const size_t colon = frames.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == frames.size()) return -1;
  try {
    return std::stol(frames.substr(colon + 1)) - std::stol(frames.substr(0, colon));
  } catch (const std::exception&) {
    return -1;
  }
}

// The pooled frame count of a results.json; 0 when unreadable.
long ResultsFrames(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  try {
    const nlohmann::json doc = nlohmann::json::parse(in);
    return doc.at("pooled").at("frames").get<long>();
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace

std::string FormatBatchSnapshot(const BatchSnapshot& s) {
  char buf[256];
  const int pct = s.total > 0 ? static_cast<int>(100.0 * s.done / s.total) : 100;
  const double fps = s.elapsed_s > 0 ? s.frames_this_run / s.elapsed_s : 0.0;
  std::snprintf(buf, sizeof buf, "batch: %d/%d shards (%d%%), %ld frames in %s (%.1f frames/s)",
                s.done, s.total, pct, s.frames_this_run, Duration(s.elapsed_s).c_str(), fps);
  std::string out = buf;
  if (s.done >= s.total)
    out += ", done";
  else
    out += ", ETA " + (s.eta_s < 0 ? std::string("-") : Duration(s.eta_s));
  if (s.done > s.done_this_run) out += " (" + std::to_string(s.done - s.done_this_run) + " fresh)";
  return out;
}

BatchProgress::BatchProgress(std::string folder, std::time_t start, bool terminal,
                             double interval_s)
    : folder_(std::move(folder)),
      start_(start > 0 ? start : std::time(nullptr)),
      terminal_(terminal),
      interval_s_(interval_s) {}

BatchProgress::~BatchProgress() {
  if (terminal_ && drawn_) std::fprintf(stderr, "\n");
}

BatchSnapshot BatchProgress::Measure(std::time_t now) const {
  BatchSnapshot s;
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::directory_iterator it(folder_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() > 11 && name.compare(name.size() - 11, 11, ".items.json") == 0)
      files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  std::set<std::string> seen;
  for (const std::string& f : files) {
    std::vector<ScoreItem> items;
    try {
      items = ReadScoreItems(f);
    } catch (const std::exception&) {
      continue;  // being rewritten by a plan: counted at the next report
    }
    for (const ScoreItem& it : items) {
      if (!seen.insert(it.out).second) continue;
      ++s.total;
      bool exists = false;
      const std::string results = it.out + "/results.json";
      const std::time_t t = MTime(results, &exists);
      if (!exists) continue;
      ++s.done;
      if (t < start_) continue;
      ++s.done_this_run;
      auto cached = frames_.find(it.out);
      if (cached == frames_.end()) {
        const long n = RangeFrames(it.frames);
        cached = frames_.emplace(it.out, n >= 0 ? n : ResultsFrames(results)).first;
      }
      s.frames_this_run += cached->second;
    }
  }
  s.elapsed_s = std::max(0.0, static_cast<double>(now - start_));
  if (s.done_this_run > 0)
    s.eta_s = s.elapsed_s / s.done_this_run * static_cast<double>(s.total - s.done);
  return s;
}

bool BatchProgress::TakeLogTurn(std::time_t now, bool final) {
  const std::string lock_path = folder_ + "/.progress.lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return final;  // a read-only folder: the last line only
  ::flock(fd, LOCK_EX);
  long start = 0, last = 0, final_done = 0;
  if (FILE* f = std::fopen((folder_ + "/.progress").c_str(), "r")) {
    if (std::fscanf(f, "%ld %ld %ld", &start, &last, &final_done) != 3) start = 0;
    std::fclose(f);
  }
  const bool same_run = start == static_cast<long>(start_);
  bool due;
  if (final)
    due = !(same_run && final_done);
  else
    due = !same_run || static_cast<double>(now - last) >= interval_s_;
  if (due) {
    try {
      WriteFileAtomic(folder_ + "/.progress", std::to_string(static_cast<long>(start_)) + " " +
                                                  std::to_string(static_cast<long>(now)) + " " +
                                                  (final ? "1" : "0") + "\n");
    } catch (const std::exception&) {
      // Progress is a courtesy: a folder we cannot write only prints more often.
    }
  }
  ::flock(fd, LOCK_UN);
  ::close(fd);
  return due;
}

std::string BatchProgress::Report(std::time_t now) {
  const BatchSnapshot s = Measure(now);
  const std::string line = FormatBatchSnapshot(s);
  const bool final = s.done >= s.total;
  if (terminal_) {
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
    if (final) {
      std::fprintf(stderr, "\n");
      drawn_ = false;
    } else {
      drawn_ = true;
    }
    std::fflush(stderr);
    return line;
  }
  if (!TakeLogTurn(now, final)) return "";
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  return line;
}

}  // namespace ae
