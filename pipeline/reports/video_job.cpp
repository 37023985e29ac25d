#include "pipeline/reports/video_job.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "landmarks/landmarks.h"
#include "landmarks/overlay.h"
#include "landmarks/scheme.h"
#include "metrics/frame_record.h"
#include "pipeline/io/frame_range.h"
#include "pipeline/io/progress.h"
#include "pipeline/io/sequence.h"
#include "pipeline/reports/frame_canvas.h"
#include "pipeline/scoring/frame_landmarks.h"
#include "render/renderer.h"

extern char** environ;

namespace ae {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Error strip geometry inside its kVideoStripHeight band.
constexpr int kPlotLeft = 56, kPlotRight = 14, kPlotTop = 30, kPlotBottom = 24;
const cv::Scalar kBackground(22, 22, 26), kText(235, 235, 235), kGrey(120, 120, 128),
    kGridGrey(55, 55, 62);
// Prediction colours (sRGB), cycled.
const cv::Scalar kPredColors[] = {{255, 160, 40},  {80, 200, 255}, {255, 90, 200},
                                  {170, 255, 90},  {255, 230, 80}, {160, 140, 255},
                                  {255, 120, 120}, {120, 255, 220}};
constexpr int kPredColorCount = sizeof(kPredColors) / sizeof(kPredColors[0]);

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// Even, at least 2: libx264 with yuv420p needs even sizes.
int EvenRound(double v) { return std::max(2, 2 * static_cast<int>(std::lround(v / 2))); }

std::string DefaultLabel(const std::string& pred, const std::string& gt) {
  const fs::path p(pred);
  const std::string stem = p.stem().string();
  if (stem == fs::path(gt).stem().string() && !p.parent_path().filename().empty())
    return p.parent_path().filename().string();
  return stem;
}

// The smallest 1, 2 or 5 times a power of ten >= v (v > 0).
double NiceCeil(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= v * (1 - 1e-9)) return m * p;
  return 10 * p;
}

// `name` as posix_spawnp would find it: a path when it has a '/', else the
// first executable $PATH entry. Empty when there is none.
std::string FindProgram(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
    const std::string candidate = dir + "/" + name;
    struct stat st;
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
    start = end + 1;
  }
  return "";
}

// SIGPIPE is ignored while a job writes to ffmpeg, so a dead encoder shows as
// EPIPE (and its own error message) instead of killing the process.
class IgnoreSigpipe {
 public:
  IgnoreSigpipe() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    active_ = ::sigaction(SIGPIPE, &ignore, &old_) == 0;
  }
  ~IgnoreSigpipe() {
    if (active_) ::sigaction(SIGPIPE, &old_, nullptr);
  }
  IgnoreSigpipe(const IgnoreSigpipe&) = delete;
  IgnoreSigpipe& operator=(const IgnoreSigpipe&) = delete;

 private:
  struct sigaction old_ {};
  bool active_ = false;
};

// A file removed on destruction unless kept.
struct TempFile {
  std::string path;
  bool keep = false;
  ~TempFile() {
    std::error_code ec;
    if (!keep && !path.empty()) fs::remove(path, ec);
  }
};

// The ffmpeg child: raw frames go to its stdin, its stderr to an anonymous
// temporary file (read only for error messages, so a chatty encoder can never
// block on a full pipe).
class Encoder {
 public:
  Encoder(const std::string& program, const std::vector<std::string>& args) : program_(program) {
    err_ = std::tmpfile();
    if (!err_) throw IoError("cannot create a temporary file for " + program + "'s messages");
    ::fcntl(fileno(err_), F_SETFD, FD_CLOEXEC);
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0)
      throw IoError("cannot create a pipe to " + program + ": " + std::strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
    posix_spawn_file_actions_adddup2(&actions, fileno(err_), 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int rc = ::posix_spawnp(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[0]);
    if (rc != 0) {
      ::close(fds[1]);
      pid_ = -1;
      if (rc == ENOENT)
        throw IoError(program + ": program not found (install the Debian package ffmpeg)");
      throw IoError(program + ": cannot start: " + std::strerror(rc));
    }
    in_ = fds[1];
  }

  ~Encoder() {
    if (in_ >= 0) ::close(in_);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
    if (err_) std::fclose(err_);
  }
  Encoder(const Encoder&) = delete;
  Encoder& operator=(const Encoder&) = delete;

  void Write(const uint8_t* data, size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(in_, data, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        const std::string why = std::strerror(errno);
        ::close(in_);
        in_ = -1;
        const int status = Wait();
        throw Failure(status, "stopped reading frames (" + why + ")");
      }
      data += w;
      n -= static_cast<size_t>(w);
    }
  }

  // Closes ffmpeg's input and waits for it; throws unless it exited with 0.
  void Finish() {
    ::close(in_);
    in_ = -1;
    const int status = Wait();
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) throw Failure(status, "failed");
  }

 private:
  int Wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return status;
  }

  std::string LastErrorLine() {
    std::string text;
    std::rewind(err_);
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), err_)) > 0) text.append(buf, n);
    size_t end = text.find_last_not_of(" \r\n\t");
    if (end == std::string::npos) return "";
    const size_t begin = text.find_last_of("\r\n", end);
    return text.substr(begin == std::string::npos ? 0 : begin + 1, end + 1 - (begin + 1));
  }

  Error Failure(int status, const std::string& what) {
    std::string code = WIFEXITED(status)     ? "exit code " + std::to_string(WEXITSTATUS(status))
                       : WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                             : "status " + std::to_string(status);
    const std::string line = LastErrorLine();
    return IoError(program_ + " " + what + " (" + code + ")" + (line.empty() ? "" : ": " + line));
  }

  std::string program_;
  pid_t pid_ = -1;
  int in_ = -1;
  FILE* err_ = nullptr;
};

// Runs produce(worker, i, slot) for i in [0, n) on `workers` threads and
// consume(i, slot) on the calling thread in increasing i. At most `window`
// indices are produced ahead of the consumer; slot = i % window names the
// buffer index i owns until it is consumed. The first error (a producer's at
// the smallest index seen, or the consumer's) stops everything and is rethrown.
template <class Produce, class Consume>
void RunOrdered(long n, int workers, long window, Produce produce, Consume consume) {
  std::mutex m;
  std::condition_variable cv;
  long next = 0, consumed = 0;
  std::vector<char> ready(window, 0);
  bool stop = false;
  long error_index = LONG_MAX;
  std::exception_ptr error;

  auto fail = [&](long i) {
    std::lock_guard<std::mutex> lock(m);
    if (i < error_index) {
      error_index = i;
      error = std::current_exception();
    }
    stop = true;
    cv.notify_all();
  };
  auto work = [&](int w) {
    for (;;) {
      long i;
      {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return stop || next >= n || next < consumed + window; });
        if (stop || next >= n) return;
        i = next++;
      }
      try {
        produce(w, i, i % window);
      } catch (...) {
        fail(i);
        return;
      }
      {
        std::lock_guard<std::mutex> lock(m);
        ready[i % window] = 1;
      }
      cv.notify_all();
    }
  };

  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back(work, w);
  for (long i = 0; i < n; ++i) {
    {
      std::unique_lock<std::mutex> lock(m);
      cv.wait(lock, [&] { return stop || ready[i % window]; });
      if (stop) break;
      ready[i % window] = 0;
    }
    try {
      consume(i, i % window);
    } catch (...) {
      fail(-1);
      break;
    }
    {
      std::lock_guard<std::mutex> lock(m);
      consumed = i + 1;
    }
    cv.notify_all();
  }
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

// Everything loaded once and shared read-only by the workers.
struct Setup {
  Avatar avatar;
  LandmarkScheme scheme;
  LandmarkRegions regions;
  int strip_region = 0;  // index into regions.names: the error strip's region
  LandmarkMethod method;
  std::vector<NpyArray> seqs;          // [0] = GT, then the predictions
  std::vector<std::string> seq_paths;  // parallel to seqs
  std::vector<std::string> labels;     // parallel to seqs
  long begin = 0, n = 0;               // input range [begin, begin + n)
  long frames_out = 0;
  double fps = 100;                   // rate of every sequence after resampling, Hz
  std::vector<std::string> warnings;  // AvatarSequence::Warning() lines
  RenderOptions render;
};

struct Layout {
  int width = 0, height = 0;
  int panel_w = 0, panel_h = 0;
  int strip_y = 0;
  std::vector<VideoPanelRect> panels;
};

Layout MakeLayout(const Setup& s, double scale) {
  Layout l;
  l.panel_w = EvenRound(s.render.width * scale);
  l.panel_h = EvenRound(s.render.height * scale);
  const int count = static_cast<int>(s.seqs.size());
  l.width = count * l.panel_w;
  l.strip_y = kVideoBandHeight + l.panel_h;
  l.height = l.strip_y + kVideoStripHeight;
  for (int i = 0; i < count; ++i)
    l.panels.push_back(VideoPanelRect{i * l.panel_w, kVideoBandHeight, l.panel_w, l.panel_h});
  return l;
}

// Landmarks and what is derived from them, per sequence and input frame.
struct Measures {
  std::vector<Landmarks> lm;                // per sequence, n frames
  std::vector<std::vector<float>> lip_gap;  // per sequence; NaN = undetermined
  std::vector<std::vector<float>> rmse;     // per prediction (index - 1)
  double y_max = 1;                         // error strip axis top, px
};

// One frame worker: its own decoder output, renderer and detector.
struct Worker {
  Decoder decoder;
  Renderer renderer;
  FrameLandmarker landmarker;
  Frame frame;
  Image image;
  std::vector<float> weights;
  std::vector<float> scratch_xy;  // a warm-up frame's landmarks (dropped)
  std::vector<uint8_t> scratch_vis;
  // Non-const: the first worker takes over the method's loaded detector.
  explicit Worker(Setup& s)
      : decoder(s.avatar), renderer(s.avatar, s.render), landmarker(s.method) {}

  void Decode(const Setup& s, int seq, long t) {
    const NpyArray& a = s.seqs[seq];
    const size_t d = a.cols();
    weights.assign(a.data.begin() + t * d, a.data.begin() + (t + 1) * d);
    decoder.Decode(weights.data(), d, &frame, s.seq_paths[seq], t);
  }
};

cv::Scalar SeqColor(int seq) { return seq == 0 ? kText : kPredColors[(seq - 1) % kPredColorCount]; }

long InputOffset(const Setup& s, const VideoJobOptions& o, long k) {
  const long i = std::lround(static_cast<double>(k) * s.fps / o.fps_out);
  return std::min(s.n - 1, std::max(0L, i));
}

void DrawBand(const Setup& s, const Measures& m, const Layout& l, const VideoJobOptions& o, long i,
              cv::Mat* c) {
  for (size_t p = 0; p < s.seqs.size(); ++p) {
    const int x0 = l.panels[p].x;
    const float gap = m.lip_gap[p][i];
    const bool known = std::isfinite(gap);
    const bool closed = known && gap <= o.closure_threshold_px;
    const std::string badge = !known ? "no face" : closed ? "closed" : "open";
    const int tw = TextWidth(badge, 0.5);
    const int tx = x0 + l.panel_w - 8 - tw;
    DrawText(c, badge, tx, 21, 0.5, known ? kText : kGrey, 1);
    // The label gets the room left of the badge, shrunk to fit.
    double font = 0.6;
    while (font > 0.3 && x0 + 8 + TextWidth(s.labels[p], font) > tx - 24) font -= 0.05;
    DrawText(c, s.labels[p], x0 + 8, 22, font, SeqColor(static_cast<int>(p)), 1);
    const cv::Point centre(tx - 12, 16);
    if (closed)
      cv::circle(*c, centre, 7, cv::Scalar(90, 230, 110), cv::FILLED, cv::LINE_AA);
    else
      cv::circle(*c, centre, 7, known ? kText : kGrey, 1, cv::LINE_AA);
    if (p > 0) cv::line(*c, {x0, 0}, {x0, kVideoBandHeight - 1}, kGridGrey, 1);
  }
}

void DrawStrip(const Setup& s, const Measures& m, const Layout& l, const VideoJobOptions& o, long i,
               cv::Mat* c) {
  const int y0 = l.strip_y;
  const int left = kPlotLeft, right = l.width - kPlotRight;
  const int top = y0 + kPlotTop, bottom = y0 + kVideoStripHeight - kPlotBottom;
  cv::line(*c, {0, y0}, {l.width - 1, y0}, kGridGrey, 1);

  const long t = s.begin + i;
  char time[96];
  std::snprintf(time, sizeof(time), "t = %.2f s, frame %ld", t / s.fps, t);
  DrawText(c, time, right - TextWidth(time, 0.5), y0 + 19, 0.5, kText);
  const std::string title = s.regions.names[s.strip_region] + " RMSE (px)";
  DrawText(c, title, 8, y0 + 19, 0.45, kText);
  int lx = 8 + TextWidth(title, 0.45) + 18;
  for (size_t p = 1; p < s.seqs.size(); ++p) {
    cv::line(*c, {lx, y0 + 14}, {lx + 16, y0 + 14}, SeqColor(static_cast<int>(p)), 2, cv::LINE_AA);
    DrawText(c, s.labels[p], lx + 21, y0 + 19, 0.45, SeqColor(static_cast<int>(p)));
    lx += 21 + TextWidth(s.labels[p], 0.45) + 16;
  }

  // Y axis: 0, y_max / 2, y_max px, with grid lines.
  for (int k = 0; k <= 2; ++k) {
    const double v = m.y_max * k / 2;
    const int y = bottom - static_cast<int>(std::lround((bottom - top) * k / 2.0));
    cv::line(*c, {left, y}, {right, y}, kGridGrey, 1);
    const std::string label = Num(v);
    DrawText(c, label, left - 6 - TextWidth(label, 0.4), y + 4, 0.4, kText);
  }
  cv::line(*c, {left, top}, {left, bottom}, kGrey, 1);

  // X: input frames [i - w, i + w] of the range; ticks on whole seconds.
  const long w = std::max(1L, std::lround(o.window_seconds * s.fps));
  const double span = static_cast<double>(right - left);
  constexpr int kShift = 4;  // cv::line sub-pixel bits
  auto fx = [&](double j) { return left + (j - (i - w)) / (2.0 * w) * span; };
  auto fy = [&](double v) {
    return bottom - std::min(1.0, std::max(0.0, v / m.y_max)) * (bottom - top);
  };
  auto pt = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(x * (1 << kShift))),
                     static_cast<int>(std::lround(y * (1 << kShift))));
  };
  const long s0 = static_cast<long>(std::ceil((t - w) / s.fps));
  const long s1 = static_cast<long>(std::floor((t + w) / s.fps));
  for (long sec = s0; sec <= s1; ++sec) {
    const double j = sec * s.fps - s.begin;
    const int x = static_cast<int>(std::lround(fx(j)));
    if (x < left || x > right) continue;
    cv::line(*c, {x, bottom}, {x, bottom + 4}, kGrey, 1);
    const std::string label = std::to_string(sec) + " s";
    DrawText(c, label, x - TextWidth(label, 0.4) / 2, bottom + 17, 0.4, kText);
  }
  const long j0 = std::max(0L, i - w), j1 = std::min(s.n - 1, i + w);
  for (size_t p = 1; p < s.seqs.size(); ++p) {
    const std::vector<float>& r = m.rmse[p - 1];
    const cv::Scalar color = SeqColor(static_cast<int>(p));
    for (long j = j0; j < j1; ++j) {
      if (!std::isfinite(r[j]) || !std::isfinite(r[j + 1])) continue;
      cv::line(*c, pt(fx(j), fy(r[j])), pt(fx(j + 1), fy(r[j + 1])), color, 1, cv::LINE_AA, kShift);
    }
    if (std::isfinite(r[i]))
      cv::circle(*c, pt(fx(i), fy(r[i])), 3 << kShift, color, cv::FILLED, cv::LINE_AA, kShift);
  }
  const int cx = static_cast<int>(std::lround(fx(i)));
  cv::line(*c, {cx, top - 2}, {cx, bottom}, kText, 1);
}

// The strip's region: "mouth" when the scheme has it, else the region of the
// first inner-lip pair's upper landmark, else "all".
int VideoStripRegion(const LandmarkRegions& regions) {
  if (const int mouth = regions.Find("mouth"); mouth >= 0) return mouth;
  if (!regions.inner_lip_pairs.empty()) {
    const int upper = regions.inner_lip_pairs[0].first;
    for (int r = 0; r + 1 < regions.size(); ++r)
      for (int i : regions.indices[r])
        if (i == upper) return r;
  }
  return regions.size() - 1;
}

Setup Load(const VideoJobOptions& o) {
  Setup s;
  const std::string avatar_path = ResolveAvatar(o.avatar);
  LoadOptions lo;
  lo.avatar_descriptor = o.avatar_descriptor;
  s.avatar = LoadAvatar(avatar_path, lo);
  s.scheme = ApplyAvatarLandmarks(avatar_path, o.anchors, &s.avatar).scheme;
  s.regions = MetricRegionsOf(s.scheme);
  s.strip_region = VideoStripRegion(s.regions);

  s.seq_paths.push_back(o.gt);
  s.labels.push_back("GT");
  for (size_t p = 0; p < o.preds.size(); ++p) {
    s.seq_paths.push_back(o.preds[p]);
    s.labels.push_back(o.labels.empty() ? DefaultLabel(o.preds[p], o.gt) : o.labels[p]);
  }
  // As `score` reads them: each at its own rate (else gt_fps / pred_fps,
  // else fps_in), all put on the GT's rate (or score_fps).
  SequenceOptions so;
  so.timecode_fps = o.timecode_fps;
  so.ignore_unknown = o.ignore_unknown;
  bool resampled = false;
  for (size_t p = 0; p < s.seq_paths.size(); ++p) {
    so.format = p == 0 ? o.gt_format : o.pred_format;
    const double fallback = p == 0                   ? o.gt_fps
                            : o.pred_fps.empty()     ? 0
                            : o.pred_fps.size() == 1 ? o.pred_fps[0]
                                                     : o.pred_fps[p - 1];
    so.fps = fallback > 0 ? fallback : o.fps_in;
    AvatarSequence a = LoadAvatarSequence(s.seq_paths[p], s.avatar, so);
    if (p == 0) s.fps = o.score_fps > 0 ? o.score_fps : a.fps;
    resampled = ResampleSequence(&a, s.fps) || resampled;
    if (!a.Warning().empty()) s.warnings.push_back(a.Warning());
    s.seqs.push_back(std::move(a.seq));
  }
  const long t = static_cast<long>(s.seqs[0].rows());
  for (size_t p = 1; p < s.seqs.size(); ++p) {
    const long tp = static_cast<long>(s.seqs[p].rows());
    if (tp != t)
      throw InputError(s.seq_paths[p] + ": " + std::to_string(tp) + " frames" +
                       (resampled ? " at " + Num(s.fps) + " Hz" : "") + ", but the GT " + o.gt +
                       " has " + std::to_string(t) + " (GT and predictions must be equally long)");
  }
  const FrameRange r =
      (o.frames.empty() ? FrameRange{} : FrameRange::Parse(o.frames)).Resolve(t, o.gt);
  s.begin = r.begin;
  s.n = r.size();
  s.frames_out = std::max(1L, std::lround(static_cast<double>(s.n) * o.fps_out / s.fps));

  s.render.spp = o.spp;
  s.render.threads = 1;  // parallelism is over frames
  s.render.aovs = false;
  s.method = MakeLandmarkMethod(o.detector, o.landmark_model, o.refine, s.scheme, avatar_path);
  SetTracking(o.track_interval, &s.method);
  if (!s.method.warning.empty()) s.warnings.push_back(s.method.warning);
  return s;
}

int WorkerCount(const VideoJobOptions& o, long jobs) {
  int w = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  return static_cast<int>(std::max(1L, std::min<long>(std::max(1, w), jobs)));
}

// Pass 1: landmarks of every input frame of every sequence.
Measures Measure(const Setup& s, const VideoJobOptions& o,
                 std::vector<std::unique_ptr<Worker>>& pool) {
  Measures m;
  const int L = s.scheme.size();
  const int count = static_cast<int>(s.seqs.size());
  m.lm.resize(count);
  for (Landmarks& lm : m.lm) lm.Resize(static_cast<int>(s.n), L);
  Progress progress("video: landmarks", s.n);
  // Jobs of whole tracks (frames of one keyframe interval, counted from the
  // sequence's frame 0, as score cuts them), each sequence tracked through
  // its frames; the first track of a range that starts inside one is warmed
  // up on its frames before the range (landmarked and dropped).
  const int K = s.method.track_interval;
  const long first = s.begin / K, jobs = (s.begin + s.n - 1) / K - first + 1;
  RunOrdered(
      jobs, static_cast<int>(pool.size()), jobs,
      [&](int w, long j, long) {
        Worker& k = *pool[w];
        const bool tracking = K > 1 && k.landmarker.needs_pixels();
        const long t0 = (first + j) * K, t1 = std::min(s.begin + s.n, t0 + K);
        for (int q = 0; q < count; ++q) {
          TrackState track;
          for (long t = t0; t < t1; ++t) {
            if (t < s.begin && !tracking) continue;
            k.Decode(s, q, t);
            if (k.landmarker.needs_pixels())
              k.renderer.Render(k.frame, &k.image);
            else
              k.renderer.Update(k.frame);
            const bool warm_up = t < s.begin;
            Landmarks& lm = m.lm[q];
            const int f = warm_up ? 0 : static_cast<int>(t - s.begin);
            std::vector<float>& xy = k.scratch_xy;
            std::vector<uint8_t>& vis = k.scratch_vis;
            xy.resize(2 * L), vis.resize(L);
            const bool found = k.landmarker.Run(
                s.avatar, k.frame, k.renderer, k.image, L, warm_up ? xy.data() : lm.frame_xy(f),
                warm_up ? vis.data() : lm.frame_visibility(f), tracking ? &track : nullptr);
            if (!warm_up) lm.found[f] = found ? 1 : 0;
          }
        }
      },
      [&](long j, long) { progress.Update(std::min(s.n, (first + j + 1) * K - s.begin)); });
  progress.Finish();

  m.lip_gap.assign(count, std::vector<float>(s.n));
  m.rmse.assign(count - 1, std::vector<float>(s.n));
  double top = 0;
  for (long i = 0; i < s.n; ++i) {
    const int f = static_cast<int>(i);
    auto frame_of = [&](int q) {
      return LandmarkFrame{m.lm[q].frame_xy(f), m.lm[q].frame_visibility(f), m.lm[q].found[f] != 0};
    };
    for (int q = 0; q < count; ++q) m.lip_gap[q][i] = LipGap(s.regions, frame_of(q));
    for (int q = 1; q < count; ++q) {
      FrameRecord rec;
      ScoreLandmarkFrame(s.regions, frame_of(0), frame_of(q), o.closure_threshold_px, &rec);
      const int k = s.strip_region;
      const float v = rec.count[k] > 0 ? static_cast<float>(std::sqrt(rec.sq_px2[k] / rec.count[k]))
                                       : std::numeric_limits<float>::quiet_NaN();
      m.rmse[q - 1][i] = v;
      if (std::isfinite(v)) top = std::max(top, static_cast<double>(v));
    }
  }
  // At least 0.5 px: smaller errors are invisible on the renders anyway, and
  // the axis labels stay short.
  m.y_max = NiceCeil(std::max(top, 0.5));
  return m;
}

// One composed video frame into `buffer` (width * height * 3 bytes, rgb24).
void Compose(const Setup& s, const Measures& m, const Layout& l, const VideoJobOptions& o,
             Worker& k, long i, uint8_t* buffer) {
  cv::Mat c(l.height, l.width, CV_8UC3, buffer);
  c.setTo(kBackground);
  const float sx = static_cast<float>(l.panel_w) / s.render.width;
  const float sy = static_cast<float>(l.panel_h) / s.render.height;
  const int L = s.scheme.size();
  std::vector<float> xy(2 * L);
  for (size_t q = 0; q < s.seqs.size(); ++q) {
    k.Decode(s, static_cast<int>(q), s.begin + i);
    k.renderer.Render(k.frame, &k.image);
    Image panel = ScaleLinear(k.image, l.panel_w, l.panel_h);
    const Landmarks& lm = m.lm[q];
    const int f = static_cast<int>(i);
    if (o.overlay && lm.found[f]) {
      const float* src = lm.frame_xy(f);
      for (int p = 0; p < L; ++p) {
        xy[2 * p] = src[2 * p] * sx;
        xy[2 * p + 1] = src[2 * p + 1] * sy;
      }
      DrawLandmarks(s.scheme, xy.data(), lm.frame_visibility(f),
                    std::max(1.5f, static_cast<float>(3.0 * o.scale)), &panel);
    }
    PutLinear(panel, l.panels[q].x, l.panels[q].y, &c);
  }
  DrawBand(s, m, l, o, i, &c);
  DrawStrip(s, m, l, o, i, &c);
}

std::string Fixed(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", v);
  return buf;
}

std::string Rate(double fps) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", fps);
  return buf;
}

std::vector<std::string> FfmpegArgs(const VideoJobOptions& o, const Setup& s, const Layout& l,
                                    double duration, const std::string& temp) {
  std::vector<std::string> a = {"-hide_banner",
                                "-nostats",
                                "-loglevel",
                                "error",
                                "-y",
                                "-f",
                                "rawvideo",
                                "-pix_fmt",
                                "rgb24",
                                "-video_size",
                                std::to_string(l.width) + "x" + std::to_string(l.height),
                                "-framerate",
                                Rate(o.fps_out),
                                "-i",
                                "pipe:0"};
  if (!o.audio.empty()) {
    const double start = s.begin / s.fps;
    if (start > 0) a.insert(a.end(), {"-ss", Fixed(start)});
    a.insert(a.end(), {"-t", Fixed(duration), "-i", o.audio});
  }
  a.insert(a.end(), {"-map", "0:v:0"});
  if (!o.audio.empty()) a.insert(a.end(), {"-map", "1:a:0"});
  // swscale converts rgb24 with the BT.601 matrix to limited range; the tags
  // say so, so players do not guess BT.709 and shift the colours.
  a.insert(a.end(), {"-c:v", "libx264", "-preset", "veryfast", "-crf", std::to_string(o.crf),
                     "-pix_fmt", "yuv420p", "-colorspace", "smpte170m", "-color_range", "tv",
                     "-color_primaries", "bt709", "-color_trc", "iec61966-2-1"});
  if (!o.audio.empty())
    // Pads a short (or exhausted) audio input with silence to the video's
    // duration; the input -t above cuts a long one.
    a.insert(a.end(), {"-af", "apad=whole_dur=" + Fixed(duration), "-c:a", "aac", "-b:a", "160k"});
  a.insert(a.end(), {"-movflags", "+faststart", "-f", "mp4", temp});
  return a;
}

}  // namespace

std::string VideoJobOptions::Validate() const {
  if (gt.empty()) return "--gt: the GT coefficient file is required";
  if (preds.empty()) return "--pred: at least one prediction file is required";
  if (preds.size() > 8)
    return "--pred: " + std::to_string(preds.size()) + " predictions: at most 8 fit a video";
  if (!labels.empty() && labels.size() != preds.size())
    return "--label: " + std::to_string(labels.size()) + " labels for " +
           std::to_string(preds.size()) + " predictions: give one per --pred or none";
  if (out.empty()) return "--out: the output .mp4 is required";
  if (std::string p = TrackIntervalProblem(track_interval); !p.empty()) return p;
  if (!(fps_in > 0 && std::isfinite(fps_in))) return "--fps-in = " + Num(fps_in) + ": must be > 0";
  if (!(gt_fps >= 0 && std::isfinite(gt_fps)))
    return "--gt-fps = " + Num(gt_fps) + ": must be > 0 (or 0 = --fps-in)";
  for (double f : pred_fps)
    if (!(f >= 0 && std::isfinite(f)))
      return "--pred-fps = " + Num(f) + ": must be > 0 (or 0 = --fps-in)";
  if (pred_fps.size() > 1 && pred_fps.size() != preds.size())
    return "--pred-fps: " + std::to_string(pred_fps.size()) + " rates for " +
           std::to_string(preds.size()) + " predictions: give one, one per --pred or none";
  if (!(score_fps >= 0 && std::isfinite(score_fps)))
    return "--score-fps = " + Num(score_fps) + ": must be > 0 (or 0 = the GT's rate)";
  if (!(fps_out > 0 && std::isfinite(fps_out)))
    return "--fps-out = " + Num(fps_out) + ": must be > 0";
  if (detector != "image" && detector != "oracle")
    return "--detector = '" + detector + "': must be image or oracle";
  if (!(scale >= 0.25 && scale <= 2)) return "--scale = " + Num(scale) + ": must be in [0.25, 2]";
  if (threads < 0) return "--threads = " + std::to_string(threads) + ": must be >= 0";
  if (spp != 1 && spp != 4 && spp != 16)
    return "--spp = " + std::to_string(spp) + ": must be 1, 4 or 16";
  if (!(closure_threshold_px > 0 && std::isfinite(closure_threshold_px)))
    return "--closure-threshold = " + Num(closure_threshold_px) + ": must be > 0";
  if (!(window_seconds > 0 && std::isfinite(window_seconds)))
    return "--window = " + Num(window_seconds) + ": must be > 0";
  if (crf < 0 || crf > 51) return "--crf = " + std::to_string(crf) + ": must be in [0, 51]";
  if (ffmpeg.empty()) return "--ffmpeg: must name a program";
  if (!frames.empty()) {
    try {
      FrameRange::Parse(frames);
    } catch (const Error& e) {
      return e.what();
    }
  }
  return "";
}

VideoJobResult RunVideoJob(const VideoJobOptions& o) {
  if (std::string p = o.Validate(); !p.empty()) throw UsageError(p);
  const auto t0 = Clock::now();
  const std::string program = FindProgram(o.ffmpeg);
  if (program.empty())
    throw IoError(o.ffmpeg + ": program not found" +
                  (o.ffmpeg.find('/') == std::string::npos ? " on $PATH" : "") +
                  " (install the Debian package ffmpeg)");
  if (!o.audio.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(o.audio, ec))
      throw IoError(o.audio + ": audio file not found (--audio)");
  }

  Setup s = Load(o);
  const Layout l = MakeLayout(s, o.scale);
  const int workers = WorkerCount(o, std::max(s.n, s.frames_out));
  std::vector<std::unique_ptr<Worker>> pool;
  for (int w = 0; w < workers; ++w) pool.push_back(std::make_unique<Worker>(s));
  const Measures m = Measure(s, o, pool);

  const fs::path out(o.out);
  std::error_code ec;
  if (out.has_parent_path()) fs::create_directories(out.parent_path(), ec);
  TempFile temp;
  temp.path = (out.parent_path() /
               ("." + out.filename().string() + ".partial-" + std::to_string(::getpid())))
                  .string();
  const double duration = s.frames_out / o.fps_out;

  {
    IgnoreSigpipe no_sigpipe;
    Encoder encoder(program, FfmpegArgs(o, s, l, duration, temp.path));
    const long window = 2L * workers + 2;
    const size_t frame_bytes = static_cast<size_t>(l.width) * l.height * 3;
    std::vector<std::vector<uint8_t>> slots(window, std::vector<uint8_t>(frame_bytes));
    Progress progress("video", s.frames_out);
    RunOrdered(
        s.frames_out, workers, window,
        [&](int w, long k, long slot) {
          Compose(s, m, l, o, *pool[w], InputOffset(s, o, k), slots[slot].data());
        },
        [&](long k, long slot) {
          encoder.Write(slots[slot].data(), frame_bytes);
          progress.Update(k + 1);
        });
    progress.Finish();
    encoder.Finish();
  }

  fs::rename(temp.path, out, ec);
  if (ec) throw IoError(o.out + ": cannot move the video into place: " + ec.message());
  temp.keep = true;

  VideoJobResult r;
  r.out = o.out;
  r.width = l.width;
  r.height = l.height;
  r.frames = s.frames_out;
  r.input_begin = s.begin;
  r.input_end = s.begin + s.n;
  r.input_fps = s.fps;
  r.warnings = s.warnings;
  r.duration = duration;
  r.audio = !o.audio.empty();
  r.panels = l.panels;
  r.labels = s.labels;
  r.strip_region = s.regions.names[s.strip_region];
  r.strip_rmse_px = m.rmse;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace ae
