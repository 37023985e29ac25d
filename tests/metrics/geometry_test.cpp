#include "metrics/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "decoder/error.h"
#include "metrics_test_util.h"

namespace ae {
namespace {

using test::kStep;
using test::TinyAvatar;

constexpr double kStepMm = 1000.0 / 1024.0;  // one step in millimetres

TEST(GeometryRegions, SelectsLipsFaceAndUpperFace) {
  const GeometryRegions g = SelectGeometryRegions(TinyAvatar());
  EXPECT_EQ(g.lips, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(g.face, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));  // not the teeth
  EXPECT_EQ(g.upper_face, (std::vector<uint32_t>{4, 5, 6}));
}

TEST(GeometryRegions, RejectsAvatarsWithoutTheSets) {
  Avatar a = TinyAvatar();
  a.materials[1].name = "skin";  // no lips
  try {
    SelectGeometryRegions(a);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("tiny.gltf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lips"), std::string::npos) << e.what();
  }
  a = TinyAvatar();
  a.landmarks.resize(2);  // eyes only, no nose
  EXPECT_THROW(SelectGeometryRegions(a), Error);
  a = TinyAvatar();
  for (glm::vec3& p : a.positions) p.y = 0;  // nothing above the split
  EXPECT_THROW(SelectGeometryRegions(a), Error);
  a = TinyAvatar();
  a.triangle_material[0] = 7;
  EXPECT_THROW(SelectGeometryRegions(a), Error);
}

TEST(ScoreGeometryFrame, LipAndMeanVertexErrorsExact) {
  const Avatar a = TinyAvatar();
  const GeometryRegions g = SelectGeometryRegions(a);
  std::vector<glm::vec3> gt = a.positions, pred = a.positions;
  pred[0] += glm::vec3(3 * kStep, 4 * kStep, 0);  // 5 steps
  pred[1] += glm::vec3(0, 0, kStep);              // 1 step
  pred[8] += glm::vec3(100 * kStep, 0, 0);        // teeth: not in any set
  FrameRecord r;
  ScoreGeometryFrame(g, gt, pred, &r);
  EXPECT_EQ(r.lve_max_sq_mm2, 25 * kStepMm * kStepMm);
  EXPECT_EQ(r.lve_max_mm, 5 * kStepMm);
  EXPECT_EQ(r.mve_mm, 6 * kStepMm / 8);
  // Centred on the lip centroids: the centroid moves by (3, 4, 1) / 4 steps,
  // so vertex 0's centred error is (9, 12, -1) / 4 steps.
  EXPECT_DOUBLE_EQ(r.lve_centred_max_mm, std::sqrt(81.0 + 144.0 + 1.0) / 4 * kStepMm);
}

TEST(ScoreGeometryFrame, CentringRemovesAPureTranslation) {
  const Avatar a = TinyAvatar();
  const GeometryRegions g = SelectGeometryRegions(a);
  std::vector<glm::vec3> pred = a.positions;
  for (glm::vec3& p : pred) p += glm::vec3(2 * kStep, -kStep, 3 * kStep);
  FrameRecord r;
  ScoreGeometryFrame(g, a.positions, pred, &r);
  EXPECT_EQ(r.lve_centred_max_mm, 0.0);
  EXPECT_EQ(r.lve_max_sq_mm2, 14 * kStepMm * kStepMm);
  EXPECT_DOUBLE_EQ(r.mve_mm, std::sqrt(14.0) * kStepMm);
}

TEST(ScoreGeometryFrame, IdenticalMeshesScoreZero) {
  const Avatar a = TinyAvatar();
  FrameRecord r;
  r.mve_mm = 7;
  ScoreGeometryFrame(SelectGeometryRegions(a), a.positions, a.positions, &r);
  EXPECT_EQ(r.lve_max_sq_mm2, 0.0);
  EXPECT_EQ(r.lve_max_mm, 0.0);
  EXPECT_EQ(r.lve_centred_max_mm, 0.0);
  EXPECT_EQ(r.mve_mm, 0.0);
}

TEST(ScoreGeometryFrame, RejectsMismatchedMeshes) {
  const Avatar a = TinyAvatar();
  const GeometryRegions g = SelectGeometryRegions(a);
  std::vector<glm::vec3> shorter(a.positions.begin(), a.positions.begin() + 5);
  FrameRecord r;
  EXPECT_THROW(ScoreGeometryFrame(g, a.positions, shorter, &r), Error);
  EXPECT_THROW(ScoreGeometryFrame(g, shorter, shorter, &r), Error);
}

// The upper face moves by a(t) = t % 2 steps in z in the GT, by 2 a(t) in
// the prediction: per vertex std_gt = 1/2 step, std_pred = 1 step.
UpperFaceDynamics ScaledMotion(const Avatar& a, const GeometryRegions& g, long begin, long end,
                               float scale) {
  UpperFaceDynamics d(g.upper_face);
  for (long t = begin; t < end; ++t) {
    std::vector<glm::vec3> gt = a.positions, pred = a.positions;
    for (uint32_t v : g.upper_face) {
      gt[v].z += static_cast<float>(t % 2) * kStep;
      pred[v].z += scale * static_cast<float>(t % 2) * kStep;
    }
    d.AddFrame(a.positions, gt, pred);
  }
  return d;
}

TEST(UpperFaceDynamics, ZeroForIdenticalMotionAndKnownForScaledMotion) {
  const Avatar a = TinyAvatar();
  const GeometryRegions g = SelectGeometryRegions(a);
  UpperFaceDynamics none(g.upper_face);
  EXPECT_TRUE(std::isnan(none.Signed()));
  EXPECT_TRUE(std::isnan(none.Absolute()));

  const UpperFaceDynamics same = ScaledMotion(a, g, 0, 10, 1.0f);
  EXPECT_EQ(same.frames(), 10);
  EXPECT_EQ(same.Signed(), 0.0);
  EXPECT_EQ(same.Absolute(), 0.0);

  const UpperFaceDynamics doubled = ScaledMotion(a, g, 0, 10, 2.0f);
  EXPECT_DOUBLE_EQ(doubled.Signed(), 0.5 * kStepMm);
  EXPECT_DOUBLE_EQ(doubled.Absolute(), 0.5 * kStepMm);
  const UpperFaceDynamics still = ScaledMotion(a, g, 0, 10, 0.0f);
  EXPECT_DOUBLE_EQ(still.Signed(), -0.5 * kStepMm);
  EXPECT_DOUBLE_EQ(still.Absolute(), 0.5 * kStepMm);
}

TEST(UpperFaceDynamics, MergeAndFromSumsAreExact) {
  const Avatar a = TinyAvatar();
  const GeometryRegions g = SelectGeometryRegions(a);
  const UpperFaceDynamics whole = ScaledMotion(a, g, 0, 11, 1.5f);
  UpperFaceDynamics first = ScaledMotion(a, g, 0, 4, 1.5f);
  first.Merge(ScaledMotion(a, g, 4, 11, 1.5f));
  EXPECT_EQ(first.frames(), 11);
  EXPECT_EQ(first.sums(), whole.sums());
  EXPECT_EQ(first.Signed(), whole.Signed());

  const UpperFaceDynamics rebuilt =
      UpperFaceDynamics::FromSums(whole.vertices(), whole.sums(), whole.frames());
  EXPECT_EQ(rebuilt.Signed(), whole.Signed());
  EXPECT_EQ(rebuilt.Absolute(), whole.Absolute());

  EXPECT_THROW(UpperFaceDynamics::FromSums({1, 2}, std::vector<ExactSum>(7), 3), Error);
  UpperFaceDynamics other({4, 5});
  EXPECT_THROW(first.Merge(other), Error);
}

}  // namespace
}  // namespace ae
