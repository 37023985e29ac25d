// The neural demo avatar as the build installs it (assets/neural/README.md):
// the built-in name resolves to the descriptor, the template gltfpack made
// keeps amara's positions, and the committed decoder on the committed demo
// codes gives back amara's meshes of the demo window (the GT it encodes)
// within the training report's accuracy.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"

namespace ae {
namespace {

TEST(NeuralDemoAvatar, ResolvesByNameToTheInstalledDescriptor) {
  const std::string path = ResolveAvatar("amara_dam");
  EXPECT_EQ(std::filesystem::path(path).filename(), "amara_dam.json");
  const Avatar a = LoadAvatar(path);
  EXPECT_EQ(a.coefficient_kind, CoefficientKind::kNeural);
  EXPECT_EQ(a.coefficient_count(), 256u);
}

// Every template vertex is a copy of one amara vertex (gltfpack -noq keeps
// position and UV bit for bit); the decoded neural mesh of each demo code is
// compared with amara's decoded mesh of the ARKit frame it encodes, vertex by
// vertex. Position alone would not do: at rest the upper and lower inner lip
// vertices coincide (their UVs differ).
TEST(NeuralDemoAvatar, ReconstructsAmaraOnTheDemoWindow) {
  const Avatar amara = LoadAvatar(ResolveAvatar("amara"));
  const Avatar dam = LoadAvatar(ResolveAvatar("amara_dam"));
  using Key = std::tuple<float, float, float>;
  std::map<Key, std::vector<size_t>> at;
  for (size_t i = 0; i < amara.positions.size(); ++i)
    at[{amara.positions[i].x, amara.positions[i].y, amara.positions[i].z}].push_back(i);
  // Among the amara vertices at a template vertex's position, the ones with
  // its UV; gltfpack drops the UVs of untextured parts (the eyes), whose
  // vertices keep every candidate. A few seam vertices of two primitives
  // share both (make_dam_data.py matches within the primitive): those take
  // the nearer of the two.
  std::vector<std::vector<size_t>> same(dam.positions.size());
  for (size_t i = 0; i < dam.positions.size(); ++i) {
    const auto it = at.find({dam.positions[i].x, dam.positions[i].y, dam.positions[i].z});
    ASSERT_NE(it, at.end()) << "template vertex " << i << " is not an amara vertex";
    for (size_t j : it->second)
      if (amara.uvs[j] == dam.uvs[i]) same[i].push_back(j);
    if (same[i].empty() && dam.uvs[i] == glm::vec2(0.0f)) same[i] = it->second;
    ASSERT_FALSE(same[i].empty()) << "template vertex " << i << ": no amara vertex with its UV";
    ASSERT_LE(same[i].size(), 2u) << "template vertex " << i;
  }
  const NpyArray gt = ReadNpy(std::string(AE_ASSET_DIR) + "/demo/gt/amara_conversation.npy");
  const NpyArray codes =
      ReadNpy(std::string(AE_SOURCE_DIR) + "/assets/neural/amara_dam/amara_dam.window_codes.npy");
  ASSERT_EQ(codes.shape, (std::vector<size_t>{360, 256}));
  const Decoder da(amara), dd(dam);
  Frame fa, fd;
  double sum = 0, worst = 0;
  long n = 0;
  for (size_t t = 0; t < 360; t += 12) {
    da.Decode(&gt.data[(570 + t) * gt.cols()], gt.cols(), &fa);
    dd.Decode(&codes.data[t * 256], 256, &fd);
    for (size_t i = 0; i < same.size(); ++i) {
      double e = 1e9;
      for (size_t j : same[i])
        e = std::min(e, static_cast<double>(glm::distance(fa.positions[j], fd.positions[i])));
      sum += e;
      worst = std::max(worst, e);
      ++n;
    }
  }
  const double mean_mm = 1e3 * sum / n;
  std::printf("demo window, every 12th frame: %.3f mm mean, %.2f mm max\n", mean_mm, 1e3 * worst);
  EXPECT_LT(mean_mm, 0.2);
  EXPECT_LT(1e3 * worst, 5.0);
}

}  // namespace
}  // namespace ae
