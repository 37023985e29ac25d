#include "landmarks/cnn_part.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "landmarks/cv_image.h"

namespace ae {

namespace {

using json = nlohmann::json;

int IntField(const json& j, const std::string& path, const char* key, int lo, int hi) {
  if (!j.contains(key) || !j[key].is_number_integer())
    throw InputError(path + ": " + key + ": expected an integer");
  const long v = j[key].get<long>();
  if (v < lo || v > hi)
    throw InputError(path + ": " + key + " = " + std::to_string(v) + ": must be in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

}  // namespace

CnnPartInfo ReadCnnPartInfo(const std::string& path) {
  CheckInputFile(path);
  std::ifstream f(path);
  if (!f) throw IoError(path + ": cannot open the CNN part model description");
  json j;
  try {
    j = json::parse(f);
  } catch (const json::exception& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  // Not j.value("format", std::string()): it throws json::type_error for a
  // "format" that is not a string.
  if (!j.is_object() || !j.contains("format") || j["format"] != "avatar-eval-cnn-part")
    throw InputError(path + ": format: expected \"avatar-eval-cnn-part\"");
  if (IntField(j, path, "version", 1, 1000) != 1)
    throw InputError(path + ": version = " + j["version"].dump() + ": only version 1 is known");
  CnnPartInfo info;
  if (!j.contains("region") || !j["region"].is_string())
    throw InputError(path + ": region: expected a string");
  info.region = j["region"].get<std::string>();
  info.points = IntField(j, path, "points", 1, 1000);
  info.patch_size = IntField(j, path, "patchSize", 8, 256);
  if (info.patch_size % 2 != 0)
    throw InputError(path + ": patchSize = " + std::to_string(info.patch_size) + ": must be even");
  info.scale = j.contains("scale") ? IntField(j, path, "scale", 1, 8) : 1;
  info.passes = IntField(j, path, "passes", 1, 4);
  if (j.contains("shapeHead")) {
    const json& h = j["shapeHead"];
    if (!h.is_object() || !h.contains("file") || !h["file"].is_string())
      throw InputError(path + ": shapeHead.file: expected a string");
    const std::string file = h["file"].get<std::string>();
    if (file.empty() || file.find('/') != std::string::npos || file == "." || file == "..")
      throw InputError(path + ": shapeHead.file = \"" + file +
                       "\": must be a file name beside the description");
    info.shape_head = (std::filesystem::path(path).parent_path() / file).string();
  }
  return info;
}

bool CnnPatchCorner(float x, float y, int block, int* x0, int* y0) {
  if (!std::isfinite(x) || !std::isfinite(y) || std::fabs(x) > 1e6f || std::fabs(y) > 1e6f)
    return false;
  // The pixel containing (x, y) is (floor(x), floor(y)); the patch's centre
  // is the corner shared by its four middle pixels, the one nearest (x, y).
  *x0 = static_cast<int>(std::lround(x)) - block / 2;
  *y0 = static_cast<int>(std::lround(y)) - block / 2;
  return true;
}

namespace {

// AppendCnnPatch from `encoded`, the sRGB BGR8 encoding (EncodeBgr8) of the
// image's pixels in `encoded_rect`, which holds the block's part inside the
// image. EncodeBgr8 is per pixel, so a larger encoded region gives the same
// bytes: fitting encodes the union of a frame's blocks once.
void AppendPatchFrom(const cv::Mat& encoded, const cv::Rect& encoded_rect, int image_width,
                     int image_height, int x0, int y0, int p, int scale,
                     std::vector<uint8_t>* out) {
  const size_t base = out->size();
  const int block = p * scale;
  out->resize(base + static_cast<size_t>(p) * p * 3, 0);
  const cv::Rect inside =
      cv::Rect(x0, y0, block, block) & cv::Rect(0, 0, image_width, image_height);
  if (inside.area() <= 0) return;
  cv::Mat full = cv::Mat::zeros(block, block, CV_8UC3);
  encoded(
      cv::Rect(inside.x - encoded_rect.x, inside.y - encoded_rect.y, inside.width, inside.height))
      .copyTo(full(cv::Rect(inside.x - x0, inside.y - y0, inside.width, inside.height)));
  cv::Mat small = full;
  if (scale > 1) cv::resize(full, small, cv::Size(p, p), 0, 0, cv::INTER_AREA);
  for (int y = 0; y < p; ++y)
    std::copy_n(small.ptr<uint8_t>(y), static_cast<size_t>(p) * 3,
                out->data() + base + static_cast<size_t>(y) * p * 3);
}

}  // namespace

void AppendCnnPatch(const Image& image, int x0, int y0, int p, int scale,
                    std::vector<uint8_t>* out) {
  const int block = p * scale;
  const cv::Rect inside =
      cv::Rect(x0, y0, block, block) & cv::Rect(0, 0, image.width, image.height);
  const cv::Mat encoded = inside.area() > 0 ? EncodeBgr8(image, inside) : cv::Mat();
  AppendPatchFrom(encoded, inside, image.width, image.height, x0, y0, p, scale, out);
}

struct CnnPartModel::Impl {
  CnnPartInfo info;
  std::vector<int> indices;
  cv::dnn::Net net;
  std::vector<uint8_t> patches;
  std::vector<int> corners;
  std::vector<PixelRect> rects;  // the patches' pixels, requested before they are read
  cv::Mat blob;                  // (K, 3, P, P) float input, reused by every Fit
  cv::Mat offsets;               // (1, 2K) float: point i's offset in columns 2i, 2i+1
  cv::dnn::Net shape;            // the shape head, when info.shape_head is set
  cv::Mat points;                // (1, 2K) float, its second input
};

namespace {

// The shape head's "points" input (cnn_part.h): the region's points minus
// their mean over their RMS distance from it. False when they coincide.
bool NormalisedPoints(const float* xy, const std::vector<int>& indices, float* out) {
  const size_t k = indices.size();
  double mx = 0, my = 0;
  for (int l : indices) {
    mx += xy[2 * l];
    my += xy[2 * l + 1];
  }
  mx /= static_cast<double>(k);
  my /= static_cast<double>(k);
  double ss = 0;
  for (int l : indices)
    ss += (xy[2 * l] - mx) * (xy[2 * l] - mx) + (xy[2 * l + 1] - my) * (xy[2 * l + 1] - my);
  const double r = std::sqrt(ss / static_cast<double>(k));
  if (!(r > 0) || !std::isfinite(r)) return false;
  for (size_t i = 0; i < k; ++i) {
    out[2 * i] = static_cast<float>((xy[2 * indices[i]] - mx) / r);
    out[2 * i + 1] = static_cast<float>((xy[2 * indices[i] + 1] - my) / r);
  }
  return true;
}

// An ONNX network for OpenCV's own CPU backend; errors name the file.
cv::dnn::Net ReadNet(const std::string& path, const std::string& what) {
  if (!std::filesystem::exists(path)) throw IoError(path + ": cannot open the " + what);
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": OpenCV dnn cannot import the network: " + OneLine(e.msg));
  }
  if (net.empty()) throw InputError(path + ": OpenCV dnn read an empty network");
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

}  // namespace

CnnPartModel::CnnPartModel(const std::string& model, const std::vector<int>& indices)
    : impl_(new Impl) {
  if (!std::filesystem::exists(model)) throw IoError(model + ": cannot open the CNN part model");
  impl_->info = ReadCnnPartInfo(model + ".json");
  impl_->indices = indices;
  const int k = static_cast<int>(indices.size());
  if (k != impl_->info.points)
    throw InputError(model + ".json: points = " + std::to_string(impl_->info.points) +
                     ": the scheme's region " + impl_->info.region + " has " + std::to_string(k));
  impl_->net = ReadNet(model, "CNN part model");
  // Probe once so a wrong output shape is reported at load, not per frame.
  const int p = impl_->info.patch_size;
  cv::Mat blob(std::vector<int>{k, 3, p, p}, CV_32F, cv::Scalar(0.5));
  cv::Mat out;
  try {
    impl_->net.setInput(blob);
    out = impl_->net.forward();
  } catch (const cv::Exception& e) {
    throw InputError(model + ": the network does not run on a (" + std::to_string(k) + ", 3, " +
                     std::to_string(p) + ", " + std::to_string(p) + ") input: " + OneLine(e.msg));
  }
  impl_->blob.create(std::vector<int>{k, 3, p, p}, CV_32F);
  if (out.dims != 2 || out.size[0] != k || out.size[1] != 2 * k)
    throw InputError(model + ": output has " + std::to_string(out.total()) + " values, expected (" +
                     std::to_string(k) + ", " + std::to_string(2 * k) + ") for region " +
                     impl_->info.region);
  impl_->offsets = cv::Mat(1, 2 * k, CV_32F, cv::Scalar(0.0));
  const std::string& head = impl_->info.shape_head;
  if (head.empty()) return;
  impl_->shape = ReadNet(head, "shape head (" + model + ".json shapeHead.file)");
  impl_->points = cv::Mat(1, 2 * k, CV_32F, cv::Scalar(0.1));
  try {
    impl_->shape.setInput(impl_->offsets, "offsets");
    impl_->shape.setInput(impl_->points, "points");
    out = impl_->shape.forward();
  } catch (const cv::Exception& e) {
    throw InputError(head +
                     ": the shape head does not run on inputs \"offsets\" and \"points\" (1, " +
                     std::to_string(2 * k) + "): " + OneLine(e.msg));
  }
  if (out.total() != static_cast<size_t>(2 * k))
    throw InputError(head + ": output has " + std::to_string(out.total()) +
                     " values, expected (1, " + std::to_string(2 * k) + ") for region " +
                     impl_->info.region);
}

CnnPartModel::~CnnPartModel() = default;

const CnnPartInfo& CnnPartModel::info() const { return impl_->info; }

bool CnnPartModel::Fit(const Image& image, float* xy) {
  FullImageSource source(image);
  return Fit(source, xy);
}

bool CnnPartModel::Fit(PixelSource& source, float* xy) {
  const Image& image = source.image();
  const int p = impl_->info.patch_size, scale = impl_->info.scale, block = p * scale;
  const int k = static_cast<int>(impl_->indices.size());
  std::vector<int>& corner = impl_->corners;
  corner.resize(2 * k);
  bool any = false;
  for (int pass = 0; pass < impl_->info.passes; ++pass) {
    impl_->patches.clear();
    impl_->rects.clear();
    for (int i = 0; i < k; ++i) {
      const int l = impl_->indices[i];
      if (!CnnPatchCorner(xy[2 * l], xy[2 * l + 1], block, &corner[2 * i], &corner[2 * i + 1]))
        return any;
      impl_->rects.push_back(
          {corner[2 * i], corner[2 * i + 1], corner[2 * i] + block, corner[2 * i + 1] + block});
    }
    source.Need(impl_->rects.data(), impl_->rects.size());
    // The blocks overlap (a region's points are close): encode their union
    // once, ~a third of the pixels of encoding each block.
    cv::Rect all;
    for (const PixelRect& r : impl_->rects)
      all |= cv::Rect(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0) &
             cv::Rect(0, 0, image.width, image.height);
    const cv::Mat encoded = all.area() > 0 ? EncodeBgr8(image, all) : cv::Mat();
    for (int i = 0; i < k; ++i)
      AppendPatchFrom(encoded, all, image.width, image.height, corner[2 * i], corner[2 * i + 1], p,
                      scale, &impl_->patches);
    cv::Mat& blob = impl_->blob;
    float* b = blob.ptr<float>();
    const size_t plane = static_cast<size_t>(p) * p;
    for (int i = 0; i < k; ++i) {
      const uint8_t* px = impl_->patches.data() + i * plane * 3;
      float* dst = b + i * plane * 3;
      for (size_t q = 0; q < plane; ++q)
        for (int c = 0; c < 3; ++c) dst[c * plane + q] = static_cast<float>(px[3 * q + c]) / 255.0f;
    }
    impl_->net.setInput(blob);
    const cv::Mat heads = impl_->net.forward();
    const float half = 0.5f * static_cast<float>(block);
    // Point i's offset: row i of the point heads, columns 2i and 2i+1.
    float* off = impl_->offsets.ptr<float>();
    for (int i = 0; i < k; ++i) {
      off[2 * i] = heads.ptr<float>(i)[2 * i];
      off[2 * i + 1] = heads.ptr<float>(i)[2 * i + 1];
    }
    cv::Mat corrected;
    if (!impl_->shape.empty()) {
      if (!NormalisedPoints(xy, impl_->indices, impl_->points.ptr<float>())) return any;
      impl_->shape.setInput(impl_->offsets, "offsets");
      impl_->shape.setInput(impl_->points, "points");
      corrected = impl_->shape.forward();
      off = corrected.ptr<float>();
    }
    for (int i = 0; i < 2 * k; ++i)
      if (!std::isfinite(off[i])) return any;
    for (int i = 0; i < k; ++i) {
      const int l = impl_->indices[i];
      xy[2 * l] = static_cast<float>(corner[2 * i]) + half + off[2 * i] * half;
      xy[2 * l + 1] = static_cast<float>(corner[2 * i + 1]) + half + off[2 * i + 1] * half;
    }
    any = true;
  }
  return any;
}

}  // namespace ae
