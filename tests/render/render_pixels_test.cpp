// Renderer::RenderPixels (the scoring path's single pixels, issue 14): every
// pixel of a frame, traced in packets of pixels from all over the image in a
// shuffled order, is bit-identical to the full render's pixel, with and
// without shadows, at 1 and 4 spp, under each Embree kernel set this CPU
// runs and each of our packet kernels.
#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "render/renderer.h"
#include "tests/render/amara_expression.h"
#include "tests/render/embree_isa_support.h"

namespace ae {
namespace {

using test::Amara;

size_t DifferingPixels(const Image& a, const Image& b) {
  size_t n = 0;
  for (size_t p = 0; p < a.pixel_count(); ++p)
    n += std::memcmp(&a.rgb[3 * p], &b.rgb[3 * p], 3 * sizeof(float)) != 0;
  return n;
}

using Param = std::tuple<int, bool, const char*>;  // spp, shadows, Embree isa ("" = best)

class RenderPixelsTest : public ::testing::TestWithParam<Param> {};

TEST_P(RenderPixelsTest, EveryPixelIsTheFullRendersPixel) {
  const auto [spp, shadows, isa] = GetParam();
  if (!test::CpuRunsEmbreeIsa(isa))
    GTEST_SKIP() << "embree isa " << isa << ": not supported by this CPU";
  const Frame frame = test::AmaraExpression();
  for (RenderKernel kernel : {RenderKernel::kAuto, RenderKernel::kBaseline}) {
    RenderOptions o;
    o.spp = spp;
    o.shadows = shadows;
    o.threads = 1;
    o.aovs = false;
    o.kernel = kernel;
    o.embree_isa = isa;
    Renderer full(Amara(), o), lazy(Amara(), o);
    Image ref, image;
    full.Render(frame, &ref);
    lazy.BeginBlocks(frame, &image);
    std::fill(image.rgb.begin(), image.rgb.end(), -1.0f);
    std::vector<uint32_t> order(ref.pixel_count());
    std::iota(order.begin(), order.end(), 0u);
    std::mt19937 rng(7);
    std::shuffle(order.begin(), order.end(), rng);
    // Requests of 1 to 700 pixels, so packets mix pixels of every part of
    // the image and partial packets occur.
    std::uniform_int_distribution<size_t> size(1, 700);
    for (size_t i = 0; i < order.size();) {
      const size_t n = std::min(size(rng), order.size() - i);
      lazy.RenderPixels(order.data() + i, n);
      i += n;
    }
    size_t face = 0;
    for (size_t p = 0; p < ref.pixel_count(); ++p)
      face += std::memcmp(&ref.rgb[3 * p], &o.background[0], 3 * sizeof(float)) != 0;
    ASSERT_GT(face, 100000u) << "the face covers much of the frame";
    EXPECT_EQ(DifferingPixels(ref, image), 0u)
        << "kernel " << RenderKernelName(kernel) << ", embree '" << isa << "'";
  }
}

INSTANTIATE_TEST_SUITE_P(Settings, RenderPixelsTest,
                         ::testing::Combine(::testing::Values(1, 4), ::testing::Bool(),
                                            ::testing::Values("", "sse2", "avx2")));

TEST(RenderPixels, NeedsBoundFrameAndNoAovs) {
  RenderOptions o;
  o.threads = 1;
  o.aovs = false;
  Renderer r(Amara(), o);
  const uint32_t p = 0;
  EXPECT_THROW(r.RenderPixels(&p, 1), Error);  // no BeginBlocks
  Image image;
  r.BeginBlocks(test::AmaraExpression(), &image);
  const uint32_t outside = static_cast<uint32_t>(o.width * o.height);
  EXPECT_THROW(r.RenderPixels(&outside, 1), Error);
  o.aovs = true;
  Renderer with_aovs(Amara(), o);
  with_aovs.BeginBlocks(test::AmaraExpression(), &image);
  EXPECT_THROW(with_aovs.RenderPixels(&p, 1), Error);
}

}  // namespace
}  // namespace ae
