#include "landmarks/detector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/face.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "landmarks/cnn_part.h"
#include "landmarks/cv_image.h"
#include "landmarks/kazemi_model.h"

namespace ae {
namespace {

double Ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Reads the mean shape (unit frame) of a FacemarkKazemi model file and checks
// the header tags, so a wrong file is a clean error and never
// reaches OpenCV's loader (which calls exit() on some malformed files).
std::vector<cv::Point2f> KazemiMeanShape(const std::string& path) {
  CheckInputFile(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open the landmark model");
  auto tag = [&](const char* expected) {
    uint64_t len = 0;
    f.read(reinterpret_cast<char*>(&len), 8);
    if (!f || len > 64) throw InputError(path + ": not a FacemarkKazemi model (bad tag length)");
    std::string s(len, '\0');
    f.read(s.data(), static_cast<std::streamsize>(len));
    if (!f || s != expected)
      throw InputError(path + ": not a FacemarkKazemi model: tag '" + s + "', expected '" +
                       expected + "'");
  };
  uint64_t cascades = 0, pixels = 0, points = 0;
  tag("cascade_depth");
  f.read(reinterpret_cast<char*>(&cascades), 8);
  tag("pixel_coordinates");
  f.read(reinterpret_cast<char*>(&pixels), 8);
  if (!f || cascades == 0 || cascades > 100 || pixels == 0 || pixels > 100000)
    throw InputError(path + ": FacemarkKazemi model: cascade_depth " + std::to_string(cascades) +
                     " / pixel count " + std::to_string(pixels) + " out of range");
  f.seekg(static_cast<std::streamoff>(cascades * pixels * 8), std::ios::cur);
  tag("mean_shape");
  f.read(reinterpret_cast<char*>(&points), 8);
  if (!f || points == 0 || points > 10000)
    throw InputError(path + ": FacemarkKazemi model: mean_shape size " + std::to_string(points) +
                     " out of range");
  std::vector<cv::Point2f> mean(points);
  f.read(reinterpret_cast<char*>(mean.data()), static_cast<std::streamsize>(points * 8));
  if (!f) throw InputError(path + ": FacemarkKazemi model: truncated mean_shape");
  return mean;
}

// The square box (integer corners) that best places `mean` (unit frame) on the
// points `xy`: least squares over x0, y0, s in x = x0 + s u, y = y0 + 1.3 s v.
bool BoxFromShape(const std::vector<cv::Point2f>& mean, const float* xy, int w, int h,
                  FaceBox* box) {
  const size_t n = mean.size();
  double su = 0, sv = 0, sx = 0, sy = 0;
  for (size_t i = 0; i < n; ++i)
    su += mean[i].x, sv += 1.3 * mean[i].y, sx += xy[2 * i], sy += xy[2 * i + 1];
  su /= n, sv /= n, sx /= n, sy /= n;
  double num = 0, den = 0;
  for (size_t i = 0; i < n; ++i) {
    const double du = mean[i].x - su, dv = 1.3 * mean[i].y - sv;
    num += du * (xy[2 * i] - sx) + dv * (xy[2 * i + 1] - sy);
    den += du * du + dv * dv;
  }
  if (!(den > 0)) return false;
  const double s = num / den;
  if (!(s > 8 && s < 4.0 * std::max(w, h))) return false;
  box->width = box->height = static_cast<int>(std::lround(s));
  box->x = static_cast<int>(std::lround(sx - s * su));
  box->y = static_cast<int>(std::lround(sy - s * sv));
  return true;
}

}  // namespace

std::string HashFile(const std::string& path) {
  CheckInputFile(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open");
  uint64_t h = 1469598103934665603ull;
  char buf[1 << 16];
  while (f) {
    f.read(buf, sizeof(buf));
    const std::streamsize n = f.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ull;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string TrackIntervalProblem(int interval) {
  if (interval >= 1 && interval <= kMaxTrackInterval) return "";
  return "--track-interval = " + std::to_string(interval) + ": must be in [1, " +
         std::to_string(kMaxTrackInterval) + "] (1 = every frame from scratch)";
}

std::string FaceFinderOptions::Validate() const {
  if (downscale != 8 && downscale != 16)
    return "face.downscale = " + std::to_string(downscale) + ": must be 8 or 16";
  if (!(scale_factor > 1.0 && scale_factor < 2.0))
    return "face.scale_factor = " + std::to_string(scale_factor) + ": must be in (1, 2)";
  if (min_neighbors < 0) return "face.min_neighbors = " + std::to_string(min_neighbors) + ": < 0";
  if (!(min_face > 0 && min_face < max_face && max_face <= 2))
    return "face.min_face/max_face = " + std::to_string(min_face) + "/" + std::to_string(max_face) +
           ": need 0 < min_face < max_face <= 2";
  return "";
}

struct FaceFinder::Impl {
  FaceFinderOptions options;
  cv::CascadeClassifier cascade;
};

FaceFinder::FaceFinder(const FaceFinderOptions& options) : impl_(new Impl) {
  if (std::string p = options.Validate(); !p.empty()) throw UsageError(p);
  impl_->options = options;
  if (!std::filesystem::exists(options.cascade))
    throw IoError(options.cascade + ": Haar cascade file not found");
  if (!impl_->cascade.load(options.cascade))
    throw InputError(options.cascade + ": not a loadable OpenCV cascade");
}

FaceFinder::~FaceFinder() = default;

bool FaceFinder::Find(const Image& image, FaceBox* box) {
  FullImageSource source(image);
  return Find(source, box);
}

bool FaceFinder::Find(PixelSource& source, FaceBox* box) {
  const FaceFinderOptions& o = impl_->options;
  const Image& image = source.image();
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != image.pixel_count() * 3)
    throw InputError("face finder: image " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " has " + std::to_string(image.rgb.size()) +
                     " rgb values, expected 3 per pixel");
  const cv::Mat small = CoarseGray8(source, o.downscale);
  if (small.rows < 8 || small.cols < 8) return false;
  cv::Mat eq;
  cv::equalizeHist(small, eq);
  const int min_side = std::max(8, static_cast<int>(o.min_face * small.rows));
  const int max_side = std::max(min_side + 1, static_cast<int>(o.max_face * small.rows));
  std::vector<cv::Rect> faces;
  impl_->cascade.detectMultiScale(eq, faces, o.scale_factor, o.min_neighbors, 0,
                                  cv::Size(min_side, min_side), cv::Size(max_side, max_side));
  if (faces.empty()) return false;
  // Largest face; ties by position, so the choice does not depend on the
  // order OpenCV's parallel cascade reports its clusters in.
  auto key = [](const cv::Rect& r) { return std::make_tuple(r.area(), -r.y, -r.x, r.width); };
  size_t best = 0;
  for (size_t i = 1; i < faces.size(); ++i)
    if (key(faces[i]) > key(faces[best])) best = i;
  const cv::Rect& r = faces[best];
  box->x = r.x * o.downscale;
  box->y = r.y * o.downscale;
  box->width = r.width * o.downscale;
  box->height = r.height * o.downscale;
  return true;
}

std::string DetectorOptions::Validate() const {
  if (model.empty()) return "model: a landmark model file is required (train-landmarks makes one)";
  if (passes != 1 && passes != 2) return "passes = " + std::to_string(passes) + ": must be 1 or 2";
  if (evaluator != "opencv" && evaluator != "native")
    return "evaluator = '" + evaluator + "': must be opencv or native";
  if (!(track_tolerance > 0 && track_tolerance <= 1))
    return "track_tolerance = " + std::to_string(track_tolerance) + ": must be in (0, 1]";
  if (!(track_min_correlation >= -1 && track_min_correlation <= 1))
    return "track_min_correlation = " + std::to_string(track_min_correlation) +
           ": must be in [-1, 1]";
  return face.Validate();
}

namespace {

struct Facemark {
  cv::Ptr<cv::face::FacemarkKazemi> model;
  std::unique_ptr<KazemiModel> native;  // set for evaluator "native"
  std::vector<cv::Point2f> mean;        // unit frame of the box: x / w, y / (1.3 h)
  std::vector<int> indices;             // parts: landmark indices the model fits
};

Facemark LoadFacemark(const std::string& path, bool native) {
  Facemark f;
  f.mean = KazemiMeanShape(path);
  if (native) {
    f.native = std::make_unique<KazemiModel>(path);
    return f;
  }
  f.model = cv::face::FacemarkKazemi::create();
  try {
    f.model->loadModel(path);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": FacemarkKazemi cannot load it: " + e.msg);
  }
  return f;
}

// Fits `f` in `box`; writes f.mean.size() points to `xy`. False when the
// facemark crop is empty.
// `first_level` (optional): the native model's first-level intensities
// (KazemiModel::Fit); left empty by the "opencv" evaluator.
bool Fit(PixelSource& source, const FaceBox& box, Facemark& f, float* xy, DetectorTimings* t,
         std::vector<int>* first_level = nullptr) {
  using Clock = std::chrono::steady_clock;
  const auto ta = Clock::now();
  const Image& image = source.image();
  const cv::Rect crop =
      FacemarkCrop(box.x, box.y, box.width, box.height, image.width, image.height);
  if (crop.width <= 0 || crop.height <= 0) return false;
  if (f.native) {
    f.native->Fit(source, FaceBox{crop.x, crop.y, crop.width, crop.height}, box, xy, first_level);
    t->fit_ms += Ms(ta, Clock::now());
    return true;
  }
  if (first_level) first_level->clear();
  const PixelRect all{crop.x, crop.y, crop.x + crop.width, crop.y + crop.height};
  source.Need(&all, 1);
  const cv::Mat bgr = EncodeBgr8(image, crop);
  const auto tb = Clock::now();
  t->convert_ms += Ms(ta, tb);
  // The facemark sees the crop; the box moves with it (integer offsets, so
  // every sampled pixel is the same pixel as in the full image).
  std::vector<cv::Rect> faces = {cv::Rect(box.x - crop.x, box.y - crop.y, box.width, box.height)};
  // Fit into Mats: OpenCV 4.6's OutputArrayOfArrays path for
  // vector<vector<Point2f>> hands back 68 points for models of other sizes.
  std::vector<cv::Mat> shapes;
  bool ok = false;
  try {
    ok = f.model->fit(bgr, faces, shapes);
  } catch (const cv::Exception& e) {
    throw InternalError("FacemarkKazemi::fit failed: " + e.msg);
  }
  t->fit_ms += Ms(tb, Clock::now());
  const size_t n = f.mean.size();
  if (!ok || shapes.size() != 1 || shapes[0].total() != n || shapes[0].type() != CV_32FC2)
    throw InternalError("FacemarkKazemi::fit returned " +
                        std::to_string(shapes.empty() ? 0 : shapes[0].total()) +
                        " points, model has " + std::to_string(n));
  const cv::Mat pts = shapes[0].isContinuous() ? shapes[0] : shapes[0].clone();
  const cv::Point2f* p = pts.ptr<cv::Point2f>();
  for (size_t i = 0; i < n; ++i) {
    xy[2 * i] = p[i].x + static_cast<float>(crop.x);
    xy[2 * i + 1] = p[i].y + static_cast<float>(crop.y);
  }
  return true;
}

}  // namespace

bool PartBox(const float* xy, const std::vector<int>& indices, FaceBox* box) {
  if (indices.empty()) return false;
  float x0 = xy[2 * indices[0]], x1 = x0, y0 = xy[2 * indices[0] + 1], y1 = y0;
  double cx = 0, cy = 0;
  for (int i : indices) {
    const float x = xy[2 * i], y = xy[2 * i + 1];
    if (!std::isfinite(x) || !std::isfinite(y)) return false;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    cx += x, cy += y;
  }
  cx /= indices.size(), cy /= indices.size();
  const int side = static_cast<int>(std::lround(1.5 * std::max(x1 - x0, y1 - y0) + 8.0));
  box->width = box->height = side;
  box->x = static_cast<int>(std::lround(cx - 0.5 * side));
  box->y = static_cast<int>(std::lround(cy - 0.5 * side));
  return true;
}

struct LandmarkDetector::Impl {
  std::unique_ptr<FaceFinder> finder;
  Facemark face;
  std::vector<Facemark> parts;
  std::vector<std::unique_ptr<CnnPartModel>> cnn_parts;
  int passes = 1;
  float track_tolerance = 0.1f;
  float track_min_correlation = 0.5f;
  bool tracked = false;
  std::vector<int> appearance;
  std::string hash;
  DetectorTimings timings;
  std::vector<float> part_xy;
};

LandmarkDetector::LandmarkDetector(const DetectorOptions& options) : impl_(new Impl) {
  if (std::string p = options.Validate(); !p.empty()) throw UsageError(p);
  const bool native = options.evaluator == "native";
  impl_->face = LoadFacemark(options.model, native);
  impl_->passes = options.passes;
  impl_->track_tolerance = options.track_tolerance;
  impl_->track_min_correlation = options.track_min_correlation;
  impl_->hash = HashFile(options.model);
  const int n = static_cast<int>(impl_->face.mean.size());
  for (const PartModel& pm : options.parts) {
    Facemark f = LoadFacemark(pm.model, native);
    if (f.mean.size() != pm.indices.size())
      throw InputError(pm.model + ": part model has " + std::to_string(f.mean.size()) +
                       " landmarks, its part lists " + std::to_string(pm.indices.size()));
    for (int i : pm.indices)
      if (i < 0 || i >= n)
        throw UsageError(pm.model + ": part index " + std::to_string(i) + " outside [0, " +
                         std::to_string(n) + ")");
    f.indices = pm.indices;
    impl_->hash += "+" + HashFile(pm.model);
    impl_->parts.push_back(std::move(f));
  }
  for (const PartModel& pm : options.cnn_parts) {
    for (int i : pm.indices)
      if (i < 0 || i >= n)
        throw UsageError(pm.model + ": part index " + std::to_string(i) + " outside [0, " +
                         std::to_string(n) + ")");
    impl_->cnn_parts.push_back(std::make_unique<CnnPartModel>(pm.model, pm.indices));
    impl_->hash += "+" + HashFile(pm.model) + "." + HashFile(pm.model + ".json");
    const std::string& shape = impl_->cnn_parts.back()->info().shape_head;
    if (!shape.empty()) impl_->hash += "." + HashFile(shape);
  }
  impl_->finder = std::make_unique<FaceFinder>(options.face);
}

LandmarkDetector::~LandmarkDetector() = default;

std::string LandmarkDetector::id() const {
  std::string id = impl_->parts.empty() ? "haar+kazemi" : "haar+kazemi+parts";
  if (!impl_->cnn_parts.empty()) id += "+cnn";
  return id;
}

int LandmarkDetector::points() const { return static_cast<int>(impl_->face.mean.size()); }
const std::string& LandmarkDetector::model_hash() const { return impl_->hash; }
const DetectorTimings& LandmarkDetector::last_timings() const { return impl_->timings; }
bool LandmarkDetector::last_tracked() const { return impl_->tracked; }

bool LandmarkDetector::Detect(const Image& image, float* xy, FaceBox* box_out) {
  FullImageSource source(image);
  return Detect(source, xy, box_out);
}

bool LandmarkDetector::Detect(PixelSource& source, float* xy, FaceBox* box_out) {
  impl_->timings = {};
  impl_->tracked = false;
  FaceBox box;
  if (!FitFace(source, xy, &box, nullptr)) return false;
  FitParts(source, xy);
  if (box_out) *box_out = box;
  return true;
}

bool LandmarkDetector::FitFace(PixelSource& source, float* xy, FaceBox* box,
                               std::vector<int>* first_level) {
  using Clock = std::chrono::steady_clock;
  const Image& image = source.image();
  const auto t0 = Clock::now();
  const bool found = impl_->finder->Find(source, box);
  impl_->timings.face_ms = Ms(t0, Clock::now());
  if (!found) return false;
  if (!Fit(source, *box, impl_->face, xy, &impl_->timings, first_level)) return false;
  if (impl_->passes == 2) {
    FaceBox second;
    if (BoxFromShape(impl_->face.mean, xy, image.width, image.height, &second) &&
        Fit(source, second, impl_->face, xy, &impl_->timings, first_level))
      *box = second;
  }
  return true;
}

namespace {

// Pearson correlation of two equally long intensity lists; 0 when either
// is constant or they differ in length.
double Correlation(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size() || a.empty()) return 0;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= a.size(), mb /= b.size();
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double x = a[i] - ma, y = b[i] - mb;
    ab += x * y, aa += x * x, bb += y * y;
  }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0;
}

}  // namespace

bool LandmarkDetector::Track(PixelSource& source, TrackState* state, float* xy, FaceBox* box_out) {
  const Image& image = source.image();
  const size_t n = impl_->face.mean.size();
  impl_->timings = {};
  impl_->tracked = false;
  FaceBox box;
  std::vector<int>& appearance = impl_->appearance;
  if (state->face_xy.size() == 2 * n &&
      BoxFromShape(impl_->face.mean, state->face_xy.data(), image.width, image.height, &box) &&
      Fit(source, box, impl_->face, xy, &impl_->timings, &appearance)) {
    // Kept when the face is still where the state puts it and the fit stays
    // there: the first cascade level's samples (placed by the box alone)
    // look like the previous frame's, and the fit's own box lies within the
    // tolerance of the box it was placed in. A face that moved away, or a
    // fit that drifted, is found again from scratch.
    FaceBox own;
    const double tol = impl_->track_tolerance * box.width;
    impl_->tracked = (appearance.empty() ||
                      Correlation(appearance, state->appearance) >= impl_->track_min_correlation) &&
                     BoxFromShape(impl_->face.mean, xy, image.width, image.height, &own) &&
                     std::abs(own.x - box.x) <= tol && std::abs(own.y - box.y) <= tol &&
                     std::abs(own.width - box.width) <= tol;
  }
  if (!impl_->tracked && !FitFace(source, xy, &box, &appearance)) {
    state->Reset();
    return false;
  }
  state->face_xy.assign(xy, xy + 2 * n);
  state->appearance = appearance;
  FitParts(source, xy);
  if (box_out) *box_out = box;
  return true;
}

void LandmarkDetector::FitParts(PixelSource& source, float* xy) {
  using Clock = std::chrono::steady_clock;
  for (Facemark& part : impl_->parts) {
    FaceBox pb;
    if (!PartBox(xy, part.indices, &pb)) continue;
    impl_->part_xy.resize(2 * part.indices.size());
    if (!Fit(source, pb, part, impl_->part_xy.data(), &impl_->timings)) continue;
    for (size_t k = 0; k < part.indices.size(); ++k) {
      xy[2 * part.indices[k]] = impl_->part_xy[2 * k];
      xy[2 * part.indices[k] + 1] = impl_->part_xy[2 * k + 1];
    }
  }
  if (!impl_->cnn_parts.empty()) {
    const auto tc = Clock::now();
    for (auto& cnn : impl_->cnn_parts) cnn->Fit(source, xy);
    impl_->timings.cnn_ms = Ms(tc, Clock::now());
  }
}

}  // namespace ae
