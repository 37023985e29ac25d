#include "landmarks/kazemi_model.h"

#include <climits>
#include <cmath>
#include <fstream>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "landmarks/srgb8.h"

namespace ae {

struct KazemiModel::Impl {
  int cascades = 0, pixels = 0, points = 0, trees = 0, nodes = 0;
  std::vector<cv::Point2f> mean;
  std::vector<std::vector<cv::Point2f>> pixel_coords;  // per cascade
  std::vector<std::vector<int>> nearest;               // per cascade, per pixel
  // Per cascade, per tree, per node: split (a, b, thresh) or leaf offset (-1 = split).
  std::vector<uint32_t> split_a, split_b;
  std::vector<float> thresh;
  std::vector<int> leaf_of;         // index into leaves / points, or -1
  std::vector<cv::Point2f> leaves;  // leaf vectors, points() each
};

KazemiModel::KazemiModel(const std::string& path) : impl_(new Impl) {
  CheckInputFile(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open the landmark model");
  auto fail = [&](const std::string& what) {
    throw InputError(path + ": not a FacemarkKazemi model: " + what);
  };
  auto u64 = [&] {
    uint64_t v = 0;
    f.read(reinterpret_cast<char*>(&v), 8);
    if (!f) fail("truncated");
    return v;
  };
  auto tag = [&]() {
    const uint64_t len = u64();
    if (len > 64) fail("tag length " + std::to_string(len));
    std::string s(len, '\0');
    f.read(s.data(), static_cast<std::streamsize>(len));
    if (!f) fail("truncated");
    return s;
  };
  Impl& m = *impl_;
  if (tag() != "cascade_depth") fail("no cascade_depth");
  m.cascades = static_cast<int>(u64());
  if (tag() != "pixel_coordinates") fail("no pixel_coordinates");
  m.pixels = static_cast<int>(u64());
  if (m.cascades < 1 || m.cascades > 100 || m.pixels < 1 || m.pixels > 100000)
    fail("cascade_depth / pixel count out of range");
  m.pixel_coords.resize(m.cascades);
  for (auto& p : m.pixel_coords) {
    p.resize(m.pixels);
    f.read(reinterpret_cast<char*>(p.data()), static_cast<std::streamsize>(8 * p.size()));
  }
  if (tag() != "mean_shape") fail("no mean_shape");
  m.points = static_cast<int>(u64());
  if (m.points < 1 || m.points > 10000) fail("mean_shape size out of range");
  m.mean.resize(m.points);
  f.read(reinterpret_cast<char*>(m.mean.data()), static_cast<std::streamsize>(8 * m.points));
  if (tag() != "num_trees") fail("no num_trees");
  m.trees = static_cast<int>(u64());
  for (int c = 0; c < m.cascades; ++c) {
    for (int t = 0; t < m.trees; ++t) {
      if (tag() != "num_nodes") fail("no num_nodes");
      const int n = static_cast<int>(u64());
      if (m.nodes == 0) m.nodes = n;
      if (n != m.nodes || n < 1) fail("trees of different sizes");
      for (int k = 0; k < n; ++k) {
        const std::string kind = tag();
        if (kind == "split") {
          const uint64_t a = u64(), b = u64();
          float th = 0;
          uint32_t pad = 0;
          f.read(reinterpret_cast<char*>(&th), 4);
          f.read(reinterpret_cast<char*>(&pad), 4);
          if (a >= static_cast<uint64_t>(m.pixels) || b >= static_cast<uint64_t>(m.pixels))
            fail("split pixel index out of range");
          // Fit walks from a split at k to node 2k+1 or 2k+2: both must be
          // nodes of this tree, so every walk ends on one of its leaves.
          if (2 * static_cast<long>(k) + 2 >= n)
            fail("cascade " + std::to_string(c) + " tree " + std::to_string(t) + " node " +
                 std::to_string(k) + ": a split whose children are past num_nodes " +
                 std::to_string(n));
          m.split_a.push_back(static_cast<uint32_t>(a));
          m.split_b.push_back(static_cast<uint32_t>(b));
          m.thresh.push_back(th);
          m.leaf_of.push_back(-1);
        } else if (kind == "leaf") {
          if (u64() != static_cast<uint64_t>(m.points)) fail("leaf size != mean shape size");
          m.leaf_of.push_back(static_cast<int>(m.leaves.size() / m.points));
          const size_t at = m.leaves.size();
          m.leaves.resize(at + m.points);
          f.read(reinterpret_cast<char*>(&m.leaves[at]),
                 static_cast<std::streamsize>(8 * m.points));
          m.split_a.push_back(0);
          m.split_b.push_back(0);
          m.thresh.push_back(0);
        } else {
          fail("node kind '" + kind + "'");
        }
        if (!f) fail("truncated");
      }
    }
  }
  // Nearest mean-shape landmark of every pixel: first minimum of the float
  // distance, as FacemarkKazemiImpl::getNearestLandmark.
  m.nearest.resize(m.cascades);
  for (int c = 0; c < m.cascades; ++c) {
    m.nearest[c].resize(m.pixels);
    for (int j = 0; j < m.pixels; ++j) {
      float best = static_cast<float>(INT_MAX);
      int idx = 0;
      for (int i = 0; i < m.points; ++i) {
        const cv::Point2f d = m.mean[i] - m.pixel_coords[c][j];
        const float dist = std::sqrt(d.x * d.x + d.y * d.y);
        if (dist < best) best = dist, idx = i;
      }
      m.nearest[c][j] = idx;
    }
  }
}

KazemiModel::~KazemiModel() = default;

int KazemiModel::points() const { return impl_->points; }

void KazemiModel::Fit(PixelSource& source, const FaceBox& crop, const FaceBox& box, float* xy,
                      std::vector<int>* first_level) const {
  const Impl& m = *impl_;
  const Image& image = source.image();
  const Srgb8Encoder& enc = Srgb8Encoder::Get();
  // convertToActual(face) of the box in crop coordinates.
  const float bx = static_cast<float>(box.x - crop.x), by = static_cast<float>(box.y - crop.y);
  const cv::Point2f src[3] = {{0, 0}, {1, 0}, {0, 1}};
  const cv::Point2f dst[3] = {{bx, by},
                              {bx + static_cast<float>(box.width), by},
                              {bx, by + 1.3f * static_cast<float>(box.height)}};
  const cv::Mat warp = cv::getAffineTransform(src, dst);
  const double* w = warp.ptr<double>();
  std::vector<cv::Point2f> shape = m.mean;
  std::vector<int> intensity(m.pixels);
  std::vector<long> offset(m.pixels);  // pixel index of sample j, or -1 (outside the crop)
  std::vector<PixelRect> rects;
  rects.reserve(m.pixels);
  const int n_per_tree = m.nodes;
  for (int c = 0; c < m.cascades; ++c) {
    const cv::Mat t = cv::estimateAffinePartial2D(m.mean, shape);
    const double* a = t.empty() ? nullptr : t.ptr<double>();
    // The cascade's sample positions first, so the source gets them in one
    // request; then their intensities.
    for (int j = 0; j < m.pixels; ++j) {
      const int k = m.nearest[c][j];
      cv::Point2f p = m.pixel_coords[c][j] - m.mean[k];
      if (a) {
        const double px = p.x, py = p.y;
        p.x = static_cast<float>(a[0] * px + a[1] * py + a[2] * 0.0);
        p.y = static_cast<float>(a[3] * px + a[4] * py + a[5] * 0.0);
      }
      p = p + shape[k];
      const float x = static_cast<float>(w[0] * p.x + w[1] * p.y + w[2]);
      const float y = static_cast<float>(w[3] * p.x + w[4] * p.y + w[5]);
      if (x > 0 && x < crop.width && y > 0 && y < crop.height) {
        const int ix = crop.x + static_cast<int>(x), iy = crop.y + static_cast<int>(y);
        offset[j] = static_cast<long>(iy) * image.width + ix;
        rects.push_back({ix, iy, ix + 1, iy + 1});
      } else {
        offset[j] = -1;
      }
    }
    source.Need(rects.data(), rects.size());
    rects.clear();
    for (int j = 0; j < m.pixels; ++j) {
      int v = 0;
      if (offset[j] >= 0) {
        const float* rgb = &image.rgb[static_cast<size_t>(offset[j]) * 3];
        v = (enc(rgb[2]) + enc(rgb[1]) + enc(rgb[0])) / 3;
      }
      intensity[j] = v;
    }
    if (c == 0 && first_level) *first_level = intensity;
    for (int tr = 0; tr < m.trees; ++tr) {
      const size_t base = (static_cast<size_t>(c) * m.trees + tr) * n_per_tree;
      size_t node = 0;
      while (m.leaf_of[base + node] < 0) {
        const size_t g = base + node;
        node = static_cast<float>(intensity[m.split_a[g]]) -
                           static_cast<float>(intensity[m.split_b[g]]) >
                       m.thresh[g]
                   ? 2 * node + 1
                   : 2 * node + 2;
      }
      const cv::Point2f* leaf = &m.leaves[static_cast<size_t>(m.leaf_of[base + node]) * m.points];
      for (int i = 0; i < m.points; ++i) shape[i] = shape[i] + leaf[i];
    }
  }
  for (int i = 0; i < m.points; ++i) {
    xy[2 * i] = static_cast<float>(w[0] * shape[i].x + w[1] * shape[i].y + w[2]) + crop.x;
    xy[2 * i + 1] = static_cast<float>(w[3] * shape[i].x + w[4] * shape[i].y + w[5]) + crop.y;
  }
}

}  // namespace ae
