// PCA shape model and the robust Ceres fit.
#include "landmarks/shape_model.h"

#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "decoder/error.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

// Shapes from a known 2-mode model under random similarities.
std::vector<float> Synthetic(int count, int L, uint64_t seed) {
  std::mt19937_64 g(seed);
  auto u = [&] { return static_cast<double>(g() >> 11) / 9007199254740992.0 * 2 - 1; };
  std::vector<float> out;
  for (int n = 0; n < count; ++n) {
    const double a = u(), b = u();
    const double s = 100 + 20 * u(), th = 0.1 * u(), tx = 480 + 10 * u(), ty = 320 + 10 * u();
    for (int i = 0; i < L; ++i) {
      const double ang = 2 * M_PI * i / L;
      const double x = std::cos(ang) * (1 + 0.2 * a),
                   y = std::sin(ang) * (1 + 0.1 * b * std::cos(ang));
      out.push_back(static_cast<float>(s * (std::cos(th) * x - std::sin(th) * y) + tx));
      out.push_back(static_cast<float>(s * (std::sin(th) * x + std::cos(th) * y) + ty));
    }
  }
  return out;
}

TEST(ShapeModelTest, RefineRemovesAnOutlier) {
  const int L = 20;
  const std::vector<float> shapes = Synthetic(200, L, 3);
  const ShapeModel m = LearnShapeModel(shapes, 200, L, 4);
  EXPECT_EQ(m.modes_count(), 4);
  EXPECT_GT(m.sigma[0], m.sigma[3]);
  const std::vector<float> truth = Synthetic(1, L, 99);
  std::vector<float> noisy = truth;
  noisy[2 * 5] += 30.0f;  // one gross outlier
  std::vector<float> refined(2 * L);
  RefineShape(m, RefineOptions{}, noisy.data(), L, refined.data());
  EXPECT_LT(std::fabs(refined[2 * 5] - truth[2 * 5]), 3.0f);
  double err = 0;
  for (int i = 0; i < 2 * L; ++i) err = std::max(err, std::fabs(double(refined[i]) - truth[i]));
  EXPECT_LT(err, 3.0);
}

TEST(ShapeModelTest, WriteReadRoundTrip) {
  const std::vector<float> shapes = Synthetic(50, 10, 4);
  const ShapeModel m = LearnShapeModel(shapes, 50, 10, 3);
  std::filesystem::create_directories(ae::test::TmpRoot());
  const std::string path = ae::test::TmpRoot() + "/shape.npy";
  WriteShapeModel(path, m);
  const ShapeModel b = ReadShapeModel(path);
  EXPECT_EQ(b.points, 10);
  EXPECT_EQ(b.mean, m.mean);
  EXPECT_EQ(b.modes, m.modes);
  EXPECT_EQ(b.sigma, m.sigma);
  std::vector<float> xy(20), out(20);
  EXPECT_THROW(RefineShape(b, RefineOptions{}, xy.data(), 9, out.data()), Error);
}

TEST(ShapeModelTest, BadArguments) {
  const std::vector<float> shapes = Synthetic(5, 10, 4);
  EXPECT_THROW(LearnShapeModel(shapes, 5, 10, 5), Error);  // modes > count - 1
  EXPECT_THROW(LearnShapeModel(shapes, 1, 10, 1), Error);
  RefineOptions r;
  r.huber_px = 0;
  EXPECT_NE(r.Validate().find("huber_px"), std::string::npos);
}

}  // namespace
}  // namespace ae
