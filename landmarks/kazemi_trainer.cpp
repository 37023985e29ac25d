#include "landmarks/kazemi_trainer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "decoder/error.h"
#include "landmarks/cv_image.h"

namespace ae {
namespace {

// Deterministic on every platform: 53 top bits of one draw.
class Rng {
 public:
  explicit Rng(uint64_t seed) : g_(seed) {}
  double Uniform() { return static_cast<double>(g_() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Index(int n) { return std::min(n - 1, static_cast<int>(Uniform() * n)); }

 private:
  std::mt19937_64 g_;
};

struct Sample {
  cv::Mat crop;  // CV_8UC1 Kazemi intensities of FacemarkCrop(box)
  cv::Rect crop_rect;
  FaceBox box;
  std::vector<cv::Point2f> target;  // unit frame
};

struct Split {
  uint64_t a = 0, b = 0;
  float thresh = 0;
};

// The unit frame of FacemarkKazemi (convertToUnit / convertToActual):
// u = (x - bx) / bw, v = (y - by) / (1.3 bh).
cv::Point2f ToUnit(const FaceBox& b, float x, float y) {
  return {(x - b.x) / static_cast<float>(b.width), (y - b.y) / (1.3f * b.height)};
}

// Linear part of the similarity mean -> shape, as FacemarkKazemi's fit gets it
// (estimateAffinePartial2D, then only the 2x2 part is applied to offsets).
void SimilarityLinear(const std::vector<cv::Point2f>& mean, const std::vector<cv::Point2f>& shape,
                      double m[4]) {
  cv::Mat t = cv::estimateAffinePartial2D(mean, shape);
  if (t.empty()) {
    m[0] = 1, m[1] = 0, m[2] = 0, m[3] = 1;
    return;
  }
  m[0] = t.at<double>(0, 0), m[1] = t.at<double>(0, 1);
  m[2] = t.at<double>(1, 0), m[3] = t.at<double>(1, 1);
}

void WriteTag(std::ofstream& f, const std::string& s) {
  const uint64_t len = s.size();
  f.write(reinterpret_cast<const char*>(&len), 8);
  f.write(s.data(), static_cast<std::streamsize>(len));
}
void WriteU64(std::ofstream& f, uint64_t v) { f.write(reinterpret_cast<const char*>(&v), 8); }
void WritePoints(std::ofstream& f, const std::vector<cv::Point2f>& p) {
  f.write(reinterpret_cast<const char*>(p.data()), static_cast<std::streamsize>(p.size() * 8));
}

}  // namespace

std::string KazemiTrainOptions::Validate() const {
  auto range = [](const char* name, long v, long lo, long hi) -> std::string {
    if (v < lo || v > hi)
      return std::string("train.") + name + " = " + std::to_string(v) + ": must be in [" +
             std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return "";
  };
  for (const std::string& p :
       {range("cascades", cascades, 1, 50), range("trees", trees, 1, 2000),
        range("depth", depth, 1, 10), range("oversampling", oversampling, 1, 100),
        range("pixels", pixels, 2, 5000), range("splits", splits, 1, 1000),
        range("threads", threads, 1, 256)})
    if (!p.empty()) return p;
  if (!(lambda > 0)) return "train.lambda = " + std::to_string(lambda) + ": must be > 0";
  if (!(learning_rate > 0 && learning_rate <= 1))
    return "train.learning_rate = " + std::to_string(learning_rate) + ": must be in (0, 1]";
  return "";
}

struct KazemiTrainer::Impl {
  KazemiTrainOptions o;
  int points = 0;
  std::vector<Sample> samples;
};

KazemiTrainer::KazemiTrainer(const KazemiTrainOptions& options, int points) : impl_(new Impl) {
  if (std::string p = options.Validate(); !p.empty()) throw UsageError(p);
  if (points < 2) throw UsageError("KazemiTrainer: points = " + std::to_string(points) + ": < 2");
  impl_->o = options;
  impl_->points = points;
}

KazemiTrainer::~KazemiTrainer() = default;

int KazemiTrainer::samples() const { return static_cast<int>(impl_->samples.size()); }

void KazemiTrainer::AddSample(const Image& image, const FaceBox& box, const float* xy) {
  if (box.width <= 0 || box.height <= 0)
    throw UsageError("KazemiTrainer::AddSample: empty face box");
  Sample s;
  s.box = box;
  s.crop_rect = FacemarkCrop(box.x, box.y, box.width, box.height, image.width, image.height);
  const cv::Mat bgr = EncodeBgr8(image, s.crop_rect);
  s.crop.create(bgr.rows, bgr.cols, CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      s.crop.at<uint8_t>(y, x) = static_cast<uint8_t>(KazemiIntensity(bgr.at<cv::Vec3b>(y, x)));
  s.target.resize(impl_->points);
  for (int i = 0; i < impl_->points; ++i) {
    if (!std::isfinite(xy[2 * i]) || !std::isfinite(xy[2 * i + 1]))
      throw UsageError("KazemiTrainer::AddSample: landmark " + std::to_string(i) +
                       " is not finite");
    s.target[i] = ToUnit(box, xy[2 * i], xy[2 * i + 1]);
  }
  impl_->samples.push_back(std::move(s));
}

void KazemiTrainer::Train(const std::string& model_path,
                          const std::function<void(int, int)>& progress) {
  const KazemiTrainOptions& o = impl_->o;
  const int L = impl_->points, D = 2 * L;
  const int n_img = samples();
  if (n_img < 2)
    throw UsageError("KazemiTrainer::Train: " + std::to_string(n_img) +
                     " samples, need at least 2");
  Rng rng(o.seed);

  // Mean shape in the unit frame (double sums in sample order).
  std::vector<cv::Point2f> mean(L);
  {
    std::vector<double> acc(D, 0.0);
    for (const Sample& s : impl_->samples)
      for (int i = 0; i < L; ++i) acc[2 * i] += s.target[i].x, acc[2 * i + 1] += s.target[i].y;
    for (int i = 0; i < L; ++i)
      mean[i] = cv::Point2f(static_cast<float>(acc[2 * i] / n_img),
                            static_cast<float>(acc[2 * i + 1] / n_img));
  }
  float min_x = mean[0].x, max_x = mean[0].x, min_y = mean[0].y, max_y = mean[0].y;
  for (const auto& p : mean) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }

  // Training instances: every image with `oversampling` initial shapes (the
  // first the mean shape, which is what fitting starts from).
  const int n = n_img * o.oversampling;
  std::vector<int> image_of(n);
  std::vector<float> current(static_cast<size_t>(n) * D), residual(static_cast<size_t>(n) * D);
  for (int s = 0, k = 0; s < n_img; ++s) {
    for (int r = 0; r < o.oversampling; ++r, ++k) {
      image_of[k] = s;
      const std::vector<cv::Point2f>* init = &mean;
      if (r > 0) {
        int other = rng.Index(n_img - 1);
        if (other >= s) ++other;
        init = &impl_->samples[other].target;
      }
      for (int i = 0; i < L; ++i) {
        current[static_cast<size_t>(k) * D + 2 * i] = (*init)[i].x;
        current[static_cast<size_t>(k) * D + 2 * i + 1] = (*init)[i].y;
      }
    }
  }

  const int P = o.pixels;
  const int nodes = (1 << (o.depth + 1)) - 1, split_nodes = (1 << o.depth) - 1;
  std::vector<std::vector<cv::Point2f>> all_pixels;
  // forests[c][t] = nodes: split or leaf.
  struct Node {
    Split split;
    std::vector<cv::Point2f> leaf;
  };
  std::vector<std::vector<std::vector<Node>>> forests;
  std::vector<uint8_t> intensity(static_cast<size_t>(n) * P);
  std::vector<int> order(n);

  for (int c = 0; c < o.cascades; ++c) {
    std::vector<cv::Point2f> px(P);
    for (int j = 0; j < P; ++j)
      px[j] = cv::Point2f(static_cast<float>(rng.Uniform(min_x, max_x)),
                          static_cast<float>(rng.Uniform(min_y, max_y)));
    // Nearest mean-shape landmark of each pixel (first minimum, as OpenCV).
    std::vector<int> nearest(P);
    for (int j = 0; j < P; ++j) {
      float best = 1e30f;
      for (int i = 0; i < L; ++i) {
        const cv::Point2f d = mean[i] - px[j];
        const float dist = std::sqrt(d.x * d.x + d.y * d.y);
        if (dist < best) best = dist, nearest[j] = i;
      }
    }
    // Intensities of every instance at its shape-indexed pixels.
    std::vector<cv::Point2f> shape(L);
    for (int k = 0; k < n; ++k) {
      const float* cur = &current[static_cast<size_t>(k) * D];
      for (int i = 0; i < L; ++i) shape[i] = cv::Point2f(cur[2 * i], cur[2 * i + 1]);
      double m[4];
      SimilarityLinear(mean, shape, m);
      const Sample& s = impl_->samples[image_of[k]];
      for (int j = 0; j < P; ++j) {
        const cv::Point2f d = px[j] - mean[nearest[j]];
        const double ux = m[0] * d.x + m[1] * d.y + shape[nearest[j]].x;
        const double uy = m[2] * d.x + m[3] * d.y + shape[nearest[j]].y;
        const float x = static_cast<float>(s.box.x + ux * s.box.width) - s.crop_rect.x;
        const float y = static_cast<float>(s.box.y + uy * (1.3f * s.box.height)) - s.crop_rect.y;
        uint8_t v = 0;
        if (x > 0 && x < s.crop.cols && y > 0 && y < s.crop.rows)
          v = s.crop.at<uint8_t>(static_cast<int>(y), static_cast<int>(x));
        intensity[static_cast<size_t>(k) * P + j] = v;
      }
      const Sample& t = s;
      for (int i = 0; i < L; ++i) {
        residual[static_cast<size_t>(k) * D + 2 * i] = t.target[i].x - cur[2 * i];
        residual[static_cast<size_t>(k) * D + 2 * i + 1] = t.target[i].y - cur[2 * i + 1];
      }
    }

    std::vector<std::vector<Node>> forest;
    for (int tree = 0; tree < o.trees; ++tree) {
      std::vector<Node> tn(nodes);
      for (int k = 0; k < n; ++k) order[k] = k;
      // Node k owns order[begin[k], end[k]).
      std::vector<int> begin(nodes, 0), end(nodes, 0);
      end[0] = n;
      std::vector<double> node_sum(static_cast<size_t>(nodes) * D, 0.0);
      for (int k = 0; k < n; ++k)
        for (int d = 0; d < D; ++d) node_sum[d] += residual[static_cast<size_t>(k) * D + d];
      for (int node = 0; node < split_nodes; ++node) {
        // Candidates: pixel pairs with probability exp(-distance / lambda).
        std::vector<Split> cand(o.splits);
        for (Split& sp : cand) {
          while (true) {
            const int a = rng.Index(P), b = rng.Index(P);
            const cv::Point2f d = px[a] - px[b];
            const double p = std::exp(-std::sqrt(d.x * d.x + d.y * d.y) / o.lambda);
            const double u = rng.Uniform();
            if (a != b && u <= p) {
              sp.a = static_cast<uint64_t>(a), sp.b = static_cast<uint64_t>(b);
              break;
            }
          }
          sp.thresh = static_cast<float>((rng.Uniform() * 256.0 - 128.0) / 2.0);
        }
        const int b0 = begin[node], b1 = end[node];
        std::vector<double> left_sum(static_cast<size_t>(o.splits) * D, 0.0);
        std::vector<int> left_n(o.splits, 0);
        auto eval = [&](int c0, int c1) {
          for (int ci = c0; ci < c1; ++ci) {
            const Split& sp = cand[ci];
            double* ls = &left_sum[static_cast<size_t>(ci) * D];
            for (int q = b0; q < b1; ++q) {
              const int k = order[q];
              const uint8_t* I = &intensity[static_cast<size_t>(k) * P];
              if (static_cast<float>(I[sp.a]) - static_cast<float>(I[sp.b]) > sp.thresh) {
                ++left_n[ci];
                const float* r = &residual[static_cast<size_t>(k) * D];
                for (int d = 0; d < D; ++d) ls[d] += r[d];
              }
            }
          }
        };
        const int nt = std::min(o.threads, o.splits);
        if (nt <= 1 || b1 - b0 < 256) {
          eval(0, o.splits);
        } else {
          std::vector<std::thread> pool;
          for (int t = 0; t < nt; ++t)
            pool.emplace_back(eval, o.splits * t / nt, o.splits * (t + 1) / nt);
          for (auto& th : pool) th.join();
        }
        int best = 0;
        double best_score = -1;
        const double* ns = &node_sum[static_cast<size_t>(node) * D];
        for (int ci = 0; ci < o.splits; ++ci) {
          const int nl = left_n[ci], nr = (b1 - b0) - nl;
          const double* ls = &left_sum[static_cast<size_t>(ci) * D];
          double sl = 0, sr = 0;
          for (int d = 0; d < D; ++d) {
            const double r = ns[d] - ls[d];
            sl += ls[d] * ls[d];
            sr += r * r;
          }
          const double score = (nl > 0 ? sl / nl : 0.0) + (nr > 0 ? sr / nr : 0.0);
          if (score > best_score) best_score = score, best = ci;
        }
        const Split& sp = cand[best];
        tn[node].split = sp;
        // Partition: left child (2i+1) first, stable.
        std::vector<int> lhs, rhs;
        for (int q = b0; q < b1; ++q) {
          const int k = order[q];
          const uint8_t* I = &intensity[static_cast<size_t>(k) * P];
          (static_cast<float>(I[sp.a]) - static_cast<float>(I[sp.b]) > sp.thresh ? lhs : rhs)
              .push_back(k);
        }
        std::copy(lhs.begin(), lhs.end(), order.begin() + b0);
        std::copy(rhs.begin(), rhs.end(), order.begin() + b0 + lhs.size());
        const int l = 2 * node + 1, r = 2 * node + 2;
        begin[l] = b0, end[l] = b0 + static_cast<int>(lhs.size());
        begin[r] = end[l], end[r] = b1;
        const double* ls = &left_sum[static_cast<size_t>(best) * D];
        for (int d = 0; d < D; ++d) {
          node_sum[static_cast<size_t>(l) * D + d] = ls[d];
          node_sum[static_cast<size_t>(r) * D + d] = ns[d] - ls[d];
        }
      }
      for (int node = split_nodes; node < nodes; ++node) {
        const int cnt = end[node] - begin[node];
        std::vector<cv::Point2f> leaf(L, cv::Point2f(0, 0));
        if (cnt > 0) {
          const double* ns = &node_sum[static_cast<size_t>(node) * D];
          for (int i = 0; i < L; ++i)
            leaf[i] = cv::Point2f(static_cast<float>(o.learning_rate * ns[2 * i] / cnt),
                                  static_cast<float>(o.learning_rate * ns[2 * i + 1] / cnt));
        }
        for (int q = begin[node]; q < end[node]; ++q) {
          const int k = order[q];
          float* cur = &current[static_cast<size_t>(k) * D];
          float* res = &residual[static_cast<size_t>(k) * D];
          for (int i = 0; i < L; ++i) {
            cur[2 * i] += leaf[i].x, cur[2 * i + 1] += leaf[i].y;
            res[2 * i] -= leaf[i].x, res[2 * i + 1] -= leaf[i].y;
          }
        }
        tn[node].leaf = std::move(leaf);
      }
      forest.push_back(std::move(tn));
    }
    forests.push_back(std::move(forest));
    all_pixels.push_back(std::move(px));
    if (progress) progress(c + 1, o.cascades);
  }

  const std::string tmp = model_path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(tmp + ": cannot write the landmark model");
    WriteTag(f, "cascade_depth");
    WriteU64(f, static_cast<uint64_t>(o.cascades));
    WriteTag(f, "pixel_coordinates");
    WriteU64(f, static_cast<uint64_t>(P));
    for (const auto& px : all_pixels) WritePoints(f, px);
    WriteTag(f, "mean_shape");
    WriteU64(f, static_cast<uint64_t>(L));
    WritePoints(f, mean);
    WriteTag(f, "num_trees");
    WriteU64(f, static_cast<uint64_t>(o.trees));
    for (const auto& forest : forests) {
      for (const auto& tn : forest) {
        WriteTag(f, "num_nodes");
        WriteU64(f, static_cast<uint64_t>(nodes));
        for (int node = 0; node < nodes; ++node) {
          if (node < split_nodes) {
            WriteTag(f, "split");
            WriteU64(f, tn[node].split.a);
            WriteU64(f, tn[node].split.b);
            f.write(reinterpret_cast<const char*>(&tn[node].split.thresh), 4);
            const uint32_t pad = 0;  // OpenCV's on-disk split record is 24 bytes
            f.write(reinterpret_cast<const char*>(&pad), 4);
          } else {
            WriteTag(f, "leaf");
            WriteU64(f, static_cast<uint64_t>(L));
            WritePoints(f, tn[node].leaf);
          }
        }
      }
    }
    f.close();
    if (!f) throw IoError(tmp + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, model_path, ec);
  if (ec) throw IoError(model_path + ": cannot rename from " + tmp + ": " + ec.message());
}

}  // namespace ae
