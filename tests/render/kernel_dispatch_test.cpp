// The renderer's CPU-dispatched packet kernels (x86-64, x86-64-v3 = AVX2,
// x86-64-v4 = AVX-512) give byte-identical images, AOVs included, on the
// default avatar at an expression with shadows, at 1 and 4 spp. Embree's own
// kernels fall into two groups (below). Variants this CPU cannot run are
// reported as skipped, not passed.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "render/renderer.h"
#include "tests/render/amara_expression.h"
#include "tests/render/embree_isa_support.h"

namespace ae {
namespace {

using test::Amara;

Image RenderWith(RenderKernel kernel, const std::string& embree_isa, int spp) {
  RenderOptions o;
  o.spp = spp;
  o.shadows = true;
  o.threads = 2;
  o.kernel = kernel;
  o.embree_isa = embree_isa;
  Renderer r(Amara(), o);
  Image im;
  r.Render(test::AmaraExpression(), &im);
  return im;
}

template <typename T>
size_t DifferingValues(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += std::memcmp(&a[i], &b[i], sizeof(T)) != 0;
  return n;
}

void ExpectIdentical(const Image& ref, const Image& im, const std::string& what) {
  EXPECT_EQ(DifferingValues(ref.rgb, im.rgb), 0u) << what << ": rgb";
  EXPECT_EQ(DifferingValues(ref.depth, im.depth), 0u) << what << ": depth";
  EXPECT_EQ(DifferingValues(ref.normal, im.normal), 0u) << what << ": normal";
  EXPECT_EQ(DifferingValues(ref.object_id, im.object_id), 0u) << what << ": object id";
  EXPECT_EQ(DifferingValues(ref.prim_id, im.prim_id), 0u) << what << ": prim id";
  EXPECT_EQ(DifferingValues(ref.barycentric, im.barycentric), 0u) << what << ": barycentric";
}

class KernelDispatch : public ::testing::TestWithParam<int> {};

TEST_P(KernelDispatch, EveryPacketKernelGivesTheSameBytes) {
  const int spp = GetParam();
  const Image ref = RenderWith(RenderKernel::kBaseline, "", spp);
  size_t face = 0;
  for (uint32_t id : ref.object_id) face += id != 0;
  ASSERT_GT(face, 100000u) << "the face covers much of the frame";
  int compared = 0;
  for (RenderKernel k : {RenderKernel::kX86_64_V3, RenderKernel::kX86_64_V4, RenderKernel::kAuto}) {
    if (!KernelSupported(k)) {
      std::printf("[ SKIPPED  ] kernel %s: not supported by this CPU\n", RenderKernelName(k));
      continue;
    }
    ExpectIdentical(ref, RenderWith(k, "", spp), RenderKernelName(k));
    ++compared;
  }
  std::printf("kernels compared with x86-64 at %d spp: %d (auto = %s)\n", spp, compared,
              RenderKernelName(BestRenderKernel()));
}

// Embree's traversal kernels are not all alike: those without FMA (sse2,
// sse4.2, avx) agree with each other, while avx2 and avx512 each differ from
// them and from each other in the last bits of most hits' barycentrics (and so
// in shading). Machines of one kind run the same set; this test pins down the
// partition (a change in it fails) and that "" is the set ResolvedEmbreeIsa
// names.
TEST_P(KernelDispatch, EmbreeKernelSetsGiveTheirOwnBytes) {
  const int spp = GetParam();
  const Image sse2 = RenderWith(RenderKernel::kAuto, "sse2", spp);
  for (const char* isa : {"sse4.2", "avx"}) {
    if (!test::CpuRunsEmbreeIsa(isa)) {
      std::printf("[ SKIPPED  ] embree isa %s: not supported by this CPU\n", isa);
      continue;
    }
    ExpectIdentical(sse2, RenderWith(RenderKernel::kAuto, isa, spp),
                    std::string("embree ") + isa + " vs sse2");
  }
  std::vector<const Image*> distinct = {&sse2};
  std::vector<Image> fma;
  fma.reserve(2);
  for (const char* isa : {"avx2", "avx512"}) {
    if (!test::CpuRunsEmbreeIsa(isa)) {
      std::printf("[ SKIPPED  ] embree isa %s: not supported by this CPU\n", isa);
      continue;
    }
    fma.push_back(RenderWith(RenderKernel::kAuto, isa, spp));
    for (const Image* other : distinct)
      EXPECT_GT(DifferingValues(other->barycentric, fma.back().barycentric), 0u) << isa;
    distinct.push_back(&fma.back());
  }
  const std::string best = ResolvedEmbreeIsa(RenderOptions());
  ExpectIdentical(RenderWith(RenderKernel::kAuto, best, spp),
                  RenderWith(RenderKernel::kAuto, "", spp), "embree \"\" vs " + best);
  std::printf("embree kernel set in use here: %s\n", best.c_str());
}

INSTANTIATE_TEST_SUITE_P(Spp, KernelDispatch, ::testing::Values(1, 4));

TEST(KernelDispatchOptions, UnsupportedOrUnknownChoicesAreUsageErrors) {
  RenderOptions o;
  o.embree_isa = "neon";
  EXPECT_EQ(
      o.Validate(),
      "RenderOptions.embree_isa = \"neon\": must be empty, sse2, sse4.2, avx, avx2 or avx512");
  o.embree_isa = "";
  for (RenderKernel k : {RenderKernel::kX86_64_V3, RenderKernel::kX86_64_V4}) {
    o.kernel = k;
    EXPECT_EQ(o.Validate().empty(), KernelSupported(k)) << RenderKernelName(k);
  }
}

}  // namespace
}  // namespace ae
