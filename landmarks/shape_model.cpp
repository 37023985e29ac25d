#include "landmarks/shape_model.h"

#include <cmath>

#include <ceres/ceres.h>
#include <opencv2/core.hpp>

#include "decoder/error.h"
#include "decoder/npy.h"

namespace ae {
namespace {

// Normalises a shape in place (centroid 0, RMS radius 1).
void Normalise(double* s, int L) {
  double cx = 0, cy = 0;
  for (int i = 0; i < L; ++i) cx += s[2 * i], cy += s[2 * i + 1];
  cx /= L, cy /= L;
  double r = 0;
  for (int i = 0; i < L; ++i) {
    s[2 * i] -= cx, s[2 * i + 1] -= cy;
    r += s[2 * i] * s[2 * i] + s[2 * i + 1] * s[2 * i + 1];
  }
  r = std::sqrt(r / L);
  if (r > 0)
    for (int i = 0; i < 2 * L; ++i) s[i] /= r;
}

// Least-squares similarity (a, b, tx, ty) with dst ~ [a -b; b a] src + t.
void FitSimilarity(const double* src, const double* dst, int L, double p[4]) {
  double sx = 0, sy = 0, dx = 0, dy = 0;
  for (int i = 0; i < L; ++i)
    sx += src[2 * i], sy += src[2 * i + 1], dx += dst[2 * i], dy += dst[2 * i + 1];
  sx /= L, sy /= L, dx /= L, dy /= L;
  double num_a = 0, num_b = 0, den = 0;
  for (int i = 0; i < L; ++i) {
    const double u = src[2 * i] - sx, v = src[2 * i + 1] - sy;
    const double x = dst[2 * i] - dx, y = dst[2 * i + 1] - dy;
    num_a += u * x + v * y;
    num_b += u * y - v * x;
    den += u * u + v * v;
  }
  p[0] = den > 0 ? num_a / den : 1;
  p[1] = den > 0 ? num_b / den : 0;
  p[2] = dx - (p[0] * sx - p[1] * sy);
  p[3] = dy - (p[1] * sx + p[0] * sy);
}

class PointCost : public ceres::CostFunction {
 public:
  PointCost(const ShapeModel& m, int i, double dx, double dy) : m_(m), i_(i), dx_(dx), dy_(dy) {
    set_num_residuals(2);
    mutable_parameter_block_sizes()->push_back(4);
    mutable_parameter_block_sizes()->push_back(m.modes_count());
  }
  bool Evaluate(double const* const* params, double* res, double** jac) const override {
    const double* p = params[0];
    const double* c = params[1];
    const int K = m_.modes_count(), L2 = 2 * m_.points;
    double u = m_.mean[2 * i_], v = m_.mean[2 * i_ + 1];
    for (int k = 0; k < K; ++k) {
      u += c[k] * m_.modes[static_cast<size_t>(k) * L2 + 2 * i_];
      v += c[k] * m_.modes[static_cast<size_t>(k) * L2 + 2 * i_ + 1];
    }
    res[0] = p[0] * u - p[1] * v + p[2] - dx_;
    res[1] = p[1] * u + p[0] * v + p[3] - dy_;
    if (jac) {
      if (jac[0]) {
        double* j = jac[0];
        j[0] = u, j[1] = -v, j[2] = 1, j[3] = 0;
        j[4] = v, j[5] = u, j[6] = 0, j[7] = 1;
      }
      if (jac[1]) {
        double* j = jac[1];
        for (int k = 0; k < K; ++k) {
          const double pu = m_.modes[static_cast<size_t>(k) * L2 + 2 * i_];
          const double pv = m_.modes[static_cast<size_t>(k) * L2 + 2 * i_ + 1];
          j[k] = p[0] * pu - p[1] * pv;
          j[K + k] = p[1] * pu + p[0] * pv;
        }
      }
    }
    return true;
  }

 private:
  const ShapeModel& m_;
  int i_;
  double dx_, dy_;
};

class PriorCost : public ceres::CostFunction {
 public:
  PriorCost(const ShapeModel& m, double w) : m_(m), w_(w) {
    set_num_residuals(m.modes_count());
    mutable_parameter_block_sizes()->push_back(m.modes_count());
  }
  bool Evaluate(double const* const* params, double* res, double** jac) const override {
    const int K = m_.modes_count();
    for (int k = 0; k < K; ++k) res[k] = w_ * params[0][k] / m_.sigma[k];
    if (jac && jac[0]) {
      for (int r = 0; r < K; ++r)
        for (int k = 0; k < K; ++k) jac[0][r * K + k] = r == k ? w_ / m_.sigma[k] : 0.0;
    }
    return true;
  }

 private:
  const ShapeModel& m_;
  double w_;
};

}  // namespace

ShapeModel LearnShapeModel(const std::vector<float>& shapes, int count, int points, int modes) {
  const int L2 = 2 * points;
  if (count < 2 || points < 3 || shapes.size() != static_cast<size_t>(count) * L2)
    throw UsageError("LearnShapeModel: " + std::to_string(count) + " shapes of " +
                     std::to_string(points) + " points: need >= 2 shapes and " +
                     std::to_string(static_cast<size_t>(count) * L2) + " values");
  if (modes < 1 || modes > std::min(count - 1, L2 - 4))
    throw UsageError("LearnShapeModel: modes = " + std::to_string(modes) + ": must be in [1, " +
                     std::to_string(std::min(count - 1, L2 - 4)) + "]");
  std::vector<double> s(shapes.begin(), shapes.end());
  for (int n = 0; n < count; ++n) Normalise(&s[static_cast<size_t>(n) * L2], points);
  std::vector<double> mean(s.begin(), s.begin() + L2);
  for (int iter = 0; iter < 5; ++iter) {
    std::vector<double> acc(L2, 0.0);
    for (int n = 0; n < count; ++n) {
      double* x = &s[static_cast<size_t>(n) * L2];
      double p[4];
      FitSimilarity(x, mean.data(), points, p);
      for (int i = 0; i < points; ++i) {
        const double u = x[2 * i], v = x[2 * i + 1];
        x[2 * i] = p[0] * u - p[1] * v + p[2];
        x[2 * i + 1] = p[1] * u + p[0] * v + p[3];
      }
      for (int d = 0; d < L2; ++d) acc[d] += x[d];
    }
    for (int d = 0; d < L2; ++d) mean[d] = acc[d] / count;
    Normalise(mean.data(), points);
  }
  cv::Mat data(count, L2, CV_64F, s.data());
  cv::Mat mean_row(1, L2, CV_64F, mean.data());
  cv::PCA pca(data, mean_row, cv::PCA::DATA_AS_ROW, modes);
  ShapeModel m;
  m.points = points;
  m.mean.assign(mean.begin(), mean.end());
  m.modes.resize(static_cast<size_t>(modes) * L2);
  m.sigma.resize(modes);
  for (int k = 0; k < modes; ++k) {
    // Sign convention (so the model is stable across eigen solvers): the
    // largest-magnitude entry of each mode is positive.
    int arg = 0;
    for (int d = 1; d < L2; ++d)
      if (std::fabs(pca.eigenvectors.at<double>(k, d)) >
          std::fabs(pca.eigenvectors.at<double>(k, arg)))
        arg = d;
    const double sign = pca.eigenvectors.at<double>(k, arg) < 0 ? -1.0 : 1.0;
    for (int d = 0; d < L2; ++d)
      m.modes[static_cast<size_t>(k) * L2 + d] =
          static_cast<float>(sign * pca.eigenvectors.at<double>(k, d));
    m.sigma[k] = static_cast<float>(std::sqrt(std::max(1e-12, pca.eigenvalues.at<double>(k))));
  }
  return m;
}

void WriteShapeModel(const std::string& path, const ShapeModel& m) {
  const int K = m.modes_count(), L2 = 2 * m.points;
  std::vector<float> data(static_cast<size_t>(K + 2) * L2, 0.0f);
  std::copy(m.mean.begin(), m.mean.end(), data.begin());
  std::copy(m.sigma.begin(), m.sigma.end(), data.begin() + L2);
  std::copy(m.modes.begin(), m.modes.end(), data.begin() + 2 * L2);
  WriteNpy(path, {static_cast<size_t>(K + 2), static_cast<size_t>(L2)}, data.data());
}

ShapeModel ReadShapeModel(const std::string& path) {
  const NpyArray a = ReadNpy(path);
  if (a.shape.size() != 2 || a.shape[0] < 3 || a.shape[1] < 6 || a.shape[1] % 2)
    throw InputError(path + ": shape model: expected a (K + 2, 2L) float array");
  ShapeModel m;
  const size_t L2 = a.shape[1];
  const int K = static_cast<int>(a.shape[0]) - 2;
  m.points = static_cast<int>(L2 / 2);
  m.mean.assign(a.data.begin(), a.data.begin() + L2);
  m.sigma.assign(a.data.begin() + L2, a.data.begin() + L2 + K);
  m.modes.assign(a.data.begin() + 2 * L2, a.data.end());
  for (int k = 0; k < K; ++k)
    if (!(m.sigma[k] > 0))
      throw InputError(path + ": shape model: sigma[" + std::to_string(k) +
                       "] = " + std::to_string(m.sigma[k]) + ": must be > 0");
  return m;
}

std::string RefineOptions::Validate() const {
  if (!(huber_px > 0)) return "refine.huber_px = " + std::to_string(huber_px) + ": must be > 0";
  if (!(prior_weight >= 0))
    return "refine.prior_weight = " + std::to_string(prior_weight) + ": must be >= 0";
  if (max_iterations < 1) return "refine.max_iterations: must be >= 1";
  return "";
}

void RefineShape(const ShapeModel& model, const RefineOptions& options, const float* detected,
                 int points, float* refined) {
  if (points != model.points)
    throw InputError("shape refinement: detection has " + std::to_string(points) +
                     " points, shape model " + std::to_string(model.points));
  const int K = model.modes_count();
  std::vector<double> det(detected, detected + 2 * points);
  std::vector<double> mean(model.mean.begin(), model.mean.end());
  double pose[4];
  FitSimilarity(mean.data(), det.data(), points, pose);
  std::vector<double> c(K, 0.0);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (int i = 0; i < points; ++i)
    problem.AddResidualBlock(new PointCost(model, i, det[2 * i], det[2 * i + 1]),
                             new ceres::HuberLoss(options.huber_px), pose, c.data());
  if (options.prior_weight > 0)
    problem.AddResidualBlock(new PriorCost(model, options.prior_weight), nullptr, c.data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  const int L2 = 2 * points;
  for (int i = 0; i < points; ++i) {
    double u = mean[2 * i], v = mean[2 * i + 1];
    for (int k = 0; k < K; ++k) {
      u += c[k] * model.modes[static_cast<size_t>(k) * L2 + 2 * i];
      v += c[k] * model.modes[static_cast<size_t>(k) * L2 + 2 * i + 1];
    }
    refined[2 * i] = static_cast<float>(pose[0] * u - pose[1] * v + pose[2]);
    refined[2 * i + 1] = static_cast<float>(pose[1] * u + pose[0] * v + pose[3]);
  }
}

}  // namespace ae
