// Embree ray tracer for decoded avatar frames.
//
// Shading model (linear RGB out, per sample; see renderer.cpp for the code):
//   base     = material.base_color_factor.rgb * texture(uv)   (bilinear, REPEAT,
//              linear texels, glTF UV origin = top-left texel; 1 without texture)
//   N        = normalize(barycentric mix of Frame::normals), flipped to face the
//              camera;  V = unit vector to the camera
//   per light l, unit L towards it, "irradiance" E_l (colour * intensity):
//     directional: E = colour * intensity
//     point:       E = colour * intensity / d^2 * clamp(1 - (d / range)^4, 0, 1)
//     spot:        point * a^2, a = clamp((dot(-L, dir) - cos outer) /
//                  max(1e-3, cos inner - cos outer), 0, 1)   (KHR_lights_punctual)
//   rgb = base * (ambient + (1 - metallic) * sum_l E_l max(0, N.L))
//       + ks * sum_l E_l max(0, N.L) max(0, N.H)^n
//   with H = normalize(L + V), ks = mix(RenderOptions::specular, base, metallic),
//   n = 2 / alpha^2 - 2, alpha = max(roughness^2, 0.01) (Blinn-Phong exponent
//   matching a GGX/Beckmann width alpha; x^n is evaluated as exp2(n log2 x)
//   with polynomials, absolute error < 2e-7). The 1/pi of the Lambert BRDF is folded
//   into the light units: a white surface facing a directional light of
//   intensity 1 reaches 1 + ambient. With `shadows`, E_l is 0 where a shadow
//   ray towards the light hits the mesh. Rays that miss get `background`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "decoder/avatar.h"
#include "decoder/frame.h"
#include "render/camera.h"
#include "render/image.h"

namespace ae {

// The packet kernel's instruction set. Every variant computes bit-identical
// images (the shading code is compiled without FMA contraction); forcing one
// is for testing that and for benchmarks. Embree's own traversal kernels are
// chosen by Embree (RenderOptions::embree_isa).
enum class RenderKernel {
  kAuto,       // the best this CPU runs
  kBaseline,   // x86-64 (SSE2)
  kX86_64_V3,  // AVX2, FMA, BMI2 (x86-64-v3)
  kX86_64_V4,  // AVX-512 F/BW/CD/DQ/VL (x86-64-v4)
};
const char* RenderKernelName(RenderKernel k);  // "auto", "x86-64", "x86-64-v3", "x86-64-v4"
bool KernelSupported(RenderKernel k);          // can this CPU run it
RenderKernel BestRenderKernel();               // what kAuto runs here

struct RenderOptions {
  int width = 960;  // the paper's evaluation resolution (section 4)
  int height = 640;
  // Samples per pixel: 1, 4 or 16 on a fixed stratified pattern (1: the pixel
  // centre; 4: a 2x2 grid, 16: a 4x4 grid, each cell with a fixed jitter).
  int spp = 1;
  int threads = 0;  // 0 = all hardware threads; the image does not depend on it
  RenderKernel kernel = RenderKernel::kAuto;  // must be supported by this CPU
  // Embree's kernel set ("" = the best this CPU runs, as Embree would pick;
  // else "sse2", "sse4.2", "avx", "avx2" or "avx512"). Unlike ours, Embree's
  // kernels do not all give the same hits: sse2, sse4.2 and avx agree, avx2
  // and avx512 each differ from them and from each other in the last bits of
  // most barycentrics (render_kernel_dispatch_test). Machines of one kind pick
  // the same one; pin it to compare renders across CPU generations.
  std::string embree_isa;
  bool shadows = false;                      // shadow rays towards every light
  bool aovs = true;                          // fill depth/normal/ids/barycentric
  float ambient = 0.25f;                     // ambient term, times base colour
  float specular = 0.25f;                    // Blinn-Phong specular weight for dielectrics
  float background[3] = {0.0f, 0.0f, 0.0f};  // linear RGB

  // Empty when valid, else one line naming the field, e.g.
  // "RenderOptions.spp = 3: must be 1, 4 or 16".
  std::string Validate() const;
};

// The Embree kernel set a renderer with `options` uses: options.embree_isa,
// or for "" the best this CPU runs.
std::string ResolvedEmbreeIsa(const RenderOptions& options);

// The fixed sub-pixel sample positions for `spp` (1, 4 or 16) in the order
// they are traced: offsets in [0, 1)^2 from the pixel's top-left corner
// (sample k of pixel (x, y) is at (x + o.x, y + o.y)). Throws
// ae::Error(kUsage) for other counts.
std::vector<glm::vec2> SamplePattern(int spp);

// Index into SamplePattern(spp) of the sample the AOVs come from: the one
// nearest the pixel centre.
int AovSampleIndex(int spp);

// Per-frame cost, milliseconds (wall clock).
struct RenderTimings {
  double bvh_update_ms = 0;   // vertex copy + geometry/scene commit (BVH refit)
  double trace_shade_ms = 0;  // primary (+ shadow) rays, shading, image writes
};

class Renderer {
 public:
  // Builds the Embree scene once (dynamic scene, low build quality, refit
  // geometry). `avatar` must outlive the renderer. The camera is the avatar's,
  // or DefaultCamera(avatar, width, height) when it has none. Throws
  // ae::Error(kUsage) on invalid options and ae::Error(kInput) on an avatar
  // whose indices, per-triangle arrays, materials, textures or UVs are
  // inconsistent (empty triangle_material / triangle_object mean material 0 /
  // object 0; no materials means one white default material).
  Renderer(const Avatar& avatar, const RenderOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Refits the BVH to the frame's positions and renders it (parallel inside;
  // one Render at a time per Renderer). `image` is reused
  // (resized to the render size; AOV arrays emptied when options.aovs is off).
  // Throws ae::Error(kInput) when the frame's positions or normals do not have
  // the avatar's vertex count.
  void Render(const Frame& frame, Image* image);

  // On-demand rendering (the scoring path traces only the pixels its
  // detector reads). BeginBlocks refits the BVH to `frame` and binds it and
  // `image` (sized to the render size; its pixels are left as they are)
  // without tracing; RenderBlocks then traces the listed 4x4 pixel blocks
  // (index by * BlocksX() + bx, for pixels [4 bx, 4 bx + 4) x [4 by, 4 by + 4)
  // clipped to the image) into it. A block's pixels are bit-identical to the
  // same pixels of Render(frame): the same packet kernel traces the same
  // 16-ray packet. `frame` and `image` must outlive the RenderBlocks calls,
  // until the next BeginBlocks, Render or Update. last_timings() sums the
  // RenderBlocks calls since BeginBlocks.
  static constexpr int kBlockSize = 4;
  int BlocksX() const;
  int BlocksY() const;
  void BeginBlocks(const Frame& frame, Image* image);
  void RenderBlocks(const uint32_t* blocks, size_t count);
  // Traces the listed pixels (index y * width + x), each with all its
  // samples, into the bound image: 16 / spp pixels of any place per 16-ray
  // packet, for pixels read one by one (a regression tree's samples), where a
  // block would trace 16 pixels for one. Bit-identical to the same pixels of
  // Render(frame): each lane's ray, shading and sample sum is the block
  // kernel's arithmetic (tests/render/render_pixels_test.cpp checks every
  // pixel of a frame). Colour only: options.aovs must be off.
  void RenderPixels(const uint32_t* pixels, size_t count);

  // The geometry half of Render: refits the BVH to the frame's positions
  // without tracing, so Visible() tests this frame (the landmark oracle needs
  // no pixels). Same errors as Render.
  void Update(const Frame& frame);

  // Visibility from the camera against the last rendered frame's geometry: for
  // each world point, 1 when an Embree occlusion ray from the camera centre
  // hits nothing before the point minus `epsilon` metres (so the surface the
  // point lies on does not hide it), else 0. Points behind the camera are 0.
  // Call after Render or Update; before either it tests the neutral mesh.
  std::vector<uint8_t> Visible(const std::vector<glm::vec3>& points, float epsilon = 5e-4f) const;

  const RenderTimings& last_timings() const;
  const RenderOptions& options() const;
  const std::string& embree_isa() const;  // ResolvedEmbreeIsa(options())
  // The camera rays are generated with (bound to the render size).
  const CameraModel& camera() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ae
