#include "render/renderer.h"

#include <embree3/rtcore.h>
#include <emmintrin.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "decoder/error.h"
#include "render/embree_device.h"
#include "render/occlusion_rays.h"

namespace ae {
namespace {

constexpr int kBlock = 4;  // 4x4 pixel blocks = one 16-ray packet
constexpr int kTile = 32;  // image tiles (multiple of kBlock), one TBB task each
constexpr int kLanes = 16;

// The packet kernel is compiled for x86-64-v4 (AVX-512), x86-64-v3 (AVX2)
// and baseline x86-64: RenderTileBody and its helpers are forced inline into
// one wrapper per ISA, so each gets its own vectorised copy, and
// RenderOptions::kernel picks one (auto = the best the CPU runs).
// renderer.cpp is built with -ffp-contract=off (render/CMakeLists.txt): no
// FMA contraction, so every variant computes bit-identical images
// (renderer_test, KernelVariantsGiveIdenticalImages).
#define AE_KERNEL_INLINE __attribute__((always_inline)) inline

struct SampleOffset {
  float x, y;  // within the pixel, [0, 1)
};

// Fixed stratified patterns: cell (i, j) of an n x n grid holds the sample
// ((i + jx) / n, (j + jy) / n) with the jitter (jx, jy) below (fixed values,
// so renders are reproducible).
constexpr SampleOffset kPattern1[1] = {{0.5f, 0.5f}};
constexpr float kJitter4[4][2] = {{0.62f, 0.70f}, {0.28f, 0.55f}, {0.45f, 0.30f}, {0.35f, 0.41f}};
constexpr float kJitter16[16][2] = {{0.53f, 0.27f}, {0.19f, 0.66f}, {0.81f, 0.44f}, {0.37f, 0.88f},
                                    {0.72f, 0.13f}, {0.46f, 0.58f}, {0.08f, 0.35f}, {0.64f, 0.79f},
                                    {0.29f, 0.51f}, {0.91f, 0.22f}, {0.57f, 0.69f}, {0.14f, 0.06f},
                                    {0.42f, 0.94f}, {0.76f, 0.61f}, {0.25f, 0.17f}, {0.85f, 0.84f}};

std::vector<SampleOffset> Pattern(int spp) {
  std::vector<SampleOffset> out;
  if (spp == 1) return {kPattern1[0]};
  const int n = spp == 4 ? 2 : 4;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const float* jit = spp == 4 ? kJitter4[j * n + i] : kJitter16[j * n + i];
      out.push_back({(static_cast<float>(i) + jit[0]) / static_cast<float>(n),
                     (static_cast<float>(j) + jit[1]) / static_cast<float>(n)});
    }
  }
  return out;
}

// Index of the sample nearest the pixel centre (the AOV sample).
int NearestCentre(const std::vector<SampleOffset>& pattern) {
  int best = 0;
  float best_d = std::numeric_limits<float>::max();
  for (size_t s = 0; s < pattern.size(); ++s) {
    const float dx = pattern[s].x - 0.5f, dy = pattern[s].y - 0.5f;
    const float d = dx * dx + dy * dy;
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(s);
    }
  }
  return best;
}

struct MaterialShade {
  float base[3];  // base_color_factor.rgb
  float metallic;
  float shininess;  // Blinn-Phong exponent n
  int texture;      // index into Avatar::textures, or -1
};

struct TextureView {
  const float* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 3;
};

struct LightShade {
  enum Kind { kDirectional, kPoint, kSpot };
  Kind kind = kDirectional;
  float radiance[3];  // colour * intensity
  float position[3];  // point/spot
  float to_light[3];  // directional: unit vector towards the light
  float travel[3];    // spot: unit direction the light travels
  float inv_range;    // 0 = infinite
  float spot_scale;   // 1 / max(1e-3, cos inner - cos outer)
  float spot_offset;  // -cos outer * spot_scale
};

// Everything a tile task reads; plain pointers so the hot loop has no
// indirection through std::vector or the Avatar.
struct ShadeContext {
  RTCScene scene;
  const CameraModel* camera;
  const uint32_t* indices;
  // Per-triangle constants, one array per component so hits gather them with
  // plain indexed loads: tri_uv[k * triangle_count + t] for k = u0, v0, u1,
  // v1, u2, v2 (TEXCOORD_0 of the triangle's vertices).
  const float* tri_uv;
  int32_t triangle_count;
  const int32_t* tri_material;
  const uint32_t* tri_object;
  const MaterialShade* materials;
  const TextureView* textures;  // per material, for this frame (data == nullptr: none)
  const LightShade* lights;
  int light_count;
  const glm::vec3* normals;  // Frame::normals
  const SampleOffset* pattern;
  int spp;
  int aov_sample;
  float ambient;
  float specular;
  float background[3];
  float shadow_epsilon;  // metres, shadow ray tnear
  bool shadows;
  bool aovs;
  int width;
  int height;
  float* rgb;
  float* depth;
  float* normal;
  uint32_t* object_id;
  uint32_t* prim_id;
  float* barycentric;
};

// The four texels (element offsets into TextureView::data) and weights of a
// bilinear REPEAT lookup at (u, v); texel centres at ((i + 0.5) / W, (j + 0.5) / H).
struct Footprint {
  int32_t o00, o10, o01, o11;
  float w00, w10, w01, w11;
};

AE_KERNEL_INLINE Footprint BilinearFootprint(float u, float v, int width, int height,
                                             int channels) {
  u -= std::floor(u);  // REPEAT; u may round to 1.0, handled by the wrap below
  v -= std::floor(v);
  const float x = u * static_cast<float>(width) - 0.5f;
  const float y = v * static_cast<float>(height) - 0.5f;
  const float x0f = std::floor(x), y0f = std::floor(y);
  const float fx = x - x0f, fy = y - y0f;
  int32_t x0 = static_cast<int32_t>(x0f), y0 = static_cast<int32_t>(y0f);  // in [-1, size - 1]
  x0 = x0 < 0 ? width - 1 : x0;
  y0 = y0 < 0 ? height - 1 : y0;
  const int32_t x1 = x0 + 1 == width ? 0 : x0 + 1;
  const int32_t y1 = y0 + 1 == height ? 0 : y0 + 1;
  Footprint f;
  f.o00 = (y0 * width + x0) * channels;
  f.o10 = (y0 * width + x1) * channels;
  f.o01 = (y1 * width + x0) * channels;
  f.o11 = (y1 * width + x1) * channels;
  f.w00 = (1.0f - fx) * (1.0f - fy);
  f.w10 = fx * (1.0f - fy);
  f.w01 = (1.0f - fx) * fy;
  f.w11 = fx * fy;
  return f;
}

AE_KERNEL_INLINE float BilinearChannel(const float* data, const Footprint& f, int c) {
  return f.w00 * data[f.o00 + c] + f.w10 * data[f.o10 + c] + f.w01 * data[f.o01 + c] +
         f.w11 * data[f.o11 + c];
}

// x^n for x in (0, 1] (slightly above 1 from rounding is fine) and n >= 0,
// as exp2(n log2 x) with series for log2 of the mantissa and exp2 of the
// fraction. Plain arithmetic, so it vectorises and gives the same bits in
// every clone; absolute error < 2e-7, relative < 2e-5 (measured against
// double pow over x in (0, 1], n in [0, 19998]). Results below 2^-126 are 0.
AE_KERNEL_INLINE float PowUnit(float x, float n) {
  int32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  int32_t e = ((bits >> 23) & 0xFF) - 127;
  const int32_t mantissa_bits = (bits & 0x7FFFFF) | 0x3F800000;
  float m;  // x = m 2^e, m in [sqrt(1/2), sqrt(2))
  std::memcpy(&m, &mantissa_bits, sizeof m);
  const bool big = m > 1.41421356f;
  m = big ? 0.5f * m : m;
  e = big ? e + 1 : e;
  // ln m = 2 atanh(t), t = (m - 1) / (m + 1), |t| <= 0.172.
  const float t = (m - 1.0f) / (m + 1.0f);
  const float t2 = t * t;
  const float ln_m =
      2.0f * t *
      (1.0f + t2 * (1.0f / 3.0f + t2 * (1.0f / 5.0f + t2 * (1.0f / 7.0f + t2 * (1.0f / 9.0f)))));
  const float y = n * (static_cast<float>(e) + 1.44269504f * ln_m);
  // 2^y = 2^k * sqrt(2) * e^z, z = ln2 (y - k - 1/2) in [-0.347, 0.347).
  const float yc = std::min(std::max(y, -126.0f), 0.0f);
  const float k = std::floor(yc);
  const float z = 0.693147181f * (yc - k - 0.5f);
  const float ez =
      1.0f + z * (1.0f + z * (0.5f + z * (1.0f / 6.0f +
                                          z * (1.0f / 24.0f +
                                               z * (1.0f / 120.0f +
                                                    z * (1.0f / 720.0f + z * (1.0f / 5040.0f)))))));
  const int32_t scale_bits = (static_cast<int32_t>(k) + 127) << 23;
  float scale;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  return y < -126.0f ? 0.0f : 1.41421356f * ez * scale;
}

// One packet's surface data, structure-of-arrays over the 16 lanes so the
// per-lane arithmetic passes below vectorise. Lanes that missed hold harmless
// finite values and are masked out at the end.
struct alignas(64) Surface {
  float p[3][kLanes];     // hit point, world
  float n[3][kLanes];     // unit shading normal facing the camera
  float v[3][kLanes];     // unit vector to the camera
  float base[3][kLanes];  // base colour
  float metallic[kLanes];
  float shininess[kLanes];
  float diffuse[3][kLanes];  // sum_l E_l max(0, N.L)
  float spec[3][kLanes];     // sum_l E_l max(0, N.L) max(0, N.H)^n
  int hit[kLanes];           // 1 = the lane hit the mesh
  int count;                 // number of hit lanes
};

// Per-light pass over all lanes: unit L, irradiance E (0 where the light does
// not reach) and N.L. The light kind is uniform, so the branch is hoisted.
struct alignas(64) LightSample {
  float l[3][kLanes];
  float e[3][kLanes];
  float ndotl[kLanes];
  float distance[kLanes];
};

template <LightShade::Kind kKind>
AE_KERNEL_INLINE void EvaluateLight(const LightShade& light, const Surface& s,
                                    LightSample* __restrict ls) {
  // Uniforms in locals, so the vectoriser does not reload them through `ls`.
  const float tx = light.to_light[0], ty = light.to_light[1], tz = light.to_light[2];
  const float qx = light.position[0], qy = light.position[1], qz = light.position[2];
  const float sx = light.travel[0], sy = light.travel[1], sz = light.travel[2];
  const float inv_range = light.inv_range;
  const float spot_scale = light.spot_scale, spot_offset = light.spot_offset;
  const float er = light.radiance[0], eg = light.radiance[1], eb = light.radiance[2];
  const float inf = std::numeric_limits<float>::infinity();
#pragma omp simd
  for (int i = 0; i < kLanes; ++i) {
    float lx = tx, ly = ty, lz = tz, atten = 1.0f, dist = inf;
    if (kKind != LightShade::kDirectional) {
      const float dx = qx - s.p[0][i];
      const float dy = qy - s.p[1][i];
      const float dz = qz - s.p[2][i];
      const float d2 = std::max(dx * dx + dy * dy + dz * dz, 1e-12f);
      dist = std::sqrt(d2);
      const float inv_d = 1.0f / dist;
      lx = dx * inv_d;
      ly = dy * inv_d;
      lz = dz * inv_d;
      // Range window (inv_range = 0 for an infinite range gives 1).
      const float r = dist * inv_range;
      const float r2 = r * r;
      atten = std::min(std::max(1.0f - r2 * r2, 0.0f), 1.0f) / d2;
      if (kKind == LightShade::kSpot) {
        const float cd = -(lx * sx + ly * sy + lz * sz);
        const float a = std::min(std::max(cd * spot_scale + spot_offset, 0.0f), 1.0f);
        atten *= a * a;
      }
    }
    const float ndotl = s.n[0][i] * lx + s.n[1][i] * ly + s.n[2][i] * lz;
    const bool lit = (ndotl > 0.0f) & (atten > 0.0f);
    const float scale = lit ? atten : 0.0f;
    ls->l[0][i] = lx;
    ls->l[1][i] = ly;
    ls->l[2][i] = lz;
    ls->e[0][i] = er * scale;
    ls->e[1][i] = eg * scale;
    ls->e[2][i] = eb * scale;
    ls->ndotl[i] = lit ? ndotl : 0.0f;
    ls->distance[i] = dist;
  }
}

// Adds the Lambert and Blinn-Phong terms of one light (E already 0 where it
// is shadowed or does not reach).
AE_KERNEL_INLINE void AccumulateLight(const LightSample& ls, Surface* __restrict s) {
  alignas(64) float nh[kLanes];
#pragma omp simd
  for (int i = 0; i < kLanes; ++i) {
    const float hx = ls.l[0][i] + s->v[0][i];
    const float hy = ls.l[1][i] + s->v[1][i];
    const float hz = ls.l[2][i] + s->v[2][i];
    const float hl2 = std::max(hx * hx + hy * hy + hz * hz, 1e-30f);
    nh[i] = (s->n[0][i] * hx + s->n[1][i] * hy + s->n[2][i] * hz) / std::sqrt(hl2);
  }
#pragma omp simd
  for (int i = 0; i < kLanes; ++i) {
    const bool on = (ls.ndotl[i] > 0.0f) & (nh[i] > 0.0f);
    const float k = on ? ls.ndotl[i] * PowUnit(std::max(nh[i], 1e-30f), s->shininess[i]) : 0.0f;
    for (int c = 0; c < 3; ++c) {
      s->diffuse[c][i] += ls.e[c][i] * ls.ndotl[i];
      s->spec[c][i] += ls.e[c][i] * k;
    }
  }
}

// Shades one traced packet: color for all 16 lanes (misses get the
// background); `s` keeps the surface for the AOVs.
AE_KERNEL_INLINE void ShadePacket(const ShadeContext& ctx, RTCIntersectContext* ictx,
                                  const RTCRayHit16& rh, const int* valid, Surface* sp,
                                  float color[3][kLanes]) {
  Surface& s = *sp;
  alignas(64) int32_t prim[kLanes];
  alignas(64) float bu[kLanes], bv[kLanes];
  int count = 0;
  const float bg_r = ctx.background[0], bg_g = ctx.background[1], bg_b = ctx.background[2];
#pragma omp simd reduction(+ : count)
  for (int i = 0; i < kLanes; ++i) {
    const bool hit = (valid[i] != 0) & (rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID);
    s.hit[i] = hit;
    count += hit;
    // Lanes that missed read triangle 0 at its first vertex: finite and
    // harmless, so the passes below need no branches.
    prim[i] = hit ? static_cast<int32_t>(rh.hit.primID[i]) : 0;
    bu[i] = hit ? rh.hit.u[i] : 0.0f;
    bv[i] = hit ? rh.hit.v[i] : 0.0f;
    color[0][i] = bg_r;  // hit lanes are overwritten at the end
    color[1][i] = bg_g;
    color[2][i] = bg_b;
  }
  s.count = count;
  if (count == 0) return;

  // Gather: interpolated (unnormalised) normal, UV and material.
  alignas(64) float tu[kLanes], tv[kLanes];
  alignas(64) int32_t material[kLanes];
  const float* normals = &ctx.normals[0].x;
  const int32_t* indices = reinterpret_cast<const int32_t*>(ctx.indices);
  const int32_t nt = ctx.triangle_count;
  const float* u0 = ctx.tri_uv;
  const float* v0 = u0 + nt;
  const float* u1 = v0 + nt;
  const float* v1 = u1 + nt;
  const float* u2 = v1 + nt;
  const float* v2 = u2 + nt;
  const int32_t* tri_material = ctx.tri_material;
#pragma omp simd
  for (int i = 0; i < kLanes; ++i) {
    const float u = bu[i], v = bv[i], w = 1.0f - u - v;
    const int32_t p = prim[i];
    const int32_t i0 = 3 * indices[3 * p];
    const int32_t i1 = 3 * indices[3 * p + 1];
    const int32_t i2 = 3 * indices[3 * p + 2];
    for (int c = 0; c < 3; ++c)
      s.n[c][i] = w * normals[i0 + c] + u * normals[i1 + c] + v * normals[i2 + c];
    tu[i] = w * u0[p] + u * u1[p] + v * u2[p];
    tv[i] = w * v0[p] + u * v1[p] + v * v2[p];
    material[i] = tri_material[p];
  }

  // Normalise and face the camera; hit point and view vector.
#pragma omp simd
  for (int i = 0; i < kLanes; ++i) {
    float nx = s.n[0][i], ny = s.n[1][i], nz = s.n[2][i];
    float nl2 = nx * nx + ny * ny + nz * nz;
    const bool degenerate = !(nl2 > 0.0f);  // fall back to the geometric normal
    nx = degenerate ? rh.hit.Ng_x[i] : nx;
    ny = degenerate ? rh.hit.Ng_y[i] : ny;
    nz = degenerate ? rh.hit.Ng_z[i] : nz;
    nl2 = degenerate ? std::max(nx * nx + ny * ny + nz * nz, 1e-30f) : nl2;
    const float dx = rh.ray.dir_x[i], dy = rh.ray.dir_y[i], dz = rh.ray.dir_z[i];
    float inv = 1.0f / std::sqrt(nl2);
    inv = nx * dx + ny * dy + nz * dz > 0.0f ? -inv : inv;
    s.n[0][i] = nx * inv;
    s.n[1][i] = ny * inv;
    s.n[2][i] = nz * inv;
    s.v[0][i] = -dx;
    s.v[1][i] = -dy;
    s.v[2][i] = -dz;
    const float t = s.hit[i] ? rh.ray.tfar[i] : 0.0f;
    s.p[0][i] = rh.ray.org_x[i] + t * dx;
    s.p[1][i] = rh.ray.org_y[i] + t * dy;
    s.p[2][i] = rh.ray.org_z[i] + t * dz;
    for (int c = 0; c < 3; ++c) s.diffuse[c][i] = s.spec[c][i] = 0.0f;
  }

  // Base colour: material factor times the bilinear texel.
  bool uniform = true;  // every hit lane on the same material (the common case)
  int32_t first = -1;
  for (int i = 0; i < kLanes; ++i) {
    first = (first < 0) & s.hit[i] ? material[i] : first;
    uniform = uniform & (!s.hit[i] | (first < 0) | (material[i] == first));
  }
  for (int i = 0; i < kLanes; ++i) {
    const MaterialShade& m = ctx.materials[material[i]];
    s.base[0][i] = m.base[0];
    s.base[1][i] = m.base[1];
    s.base[2][i] = m.base[2];
    s.metallic[i] = m.metallic;
    s.shininess[i] = m.shininess;
  }
  const TextureView& t0 = ctx.textures[first];
  if (uniform && t0.data) {
    const float* data = t0.data;
    const int w = t0.width, h = t0.height, c = t0.channels;
    // Footprints first, then one gather pass per channel (the same operations
    // in the same order as BilinearChannel).
    alignas(64) int32_t o00[kLanes], o10[kLanes], o01[kLanes], o11[kLanes];
    alignas(64) float w00[kLanes], w10[kLanes], w01[kLanes], w11[kLanes];
#pragma omp simd
    for (int i = 0; i < kLanes; ++i) {
      const Footprint f = BilinearFootprint(tu[i], tv[i], w, h, c);
      o00[i] = f.o00;
      o10[i] = f.o10;
      o01[i] = f.o01;
      o11[i] = f.o11;
      w00[i] = f.w00;
      w10[i] = f.w10;
      w01[i] = f.w01;
      w11[i] = f.w11;
    }
    for (int k = 0; k < 3; ++k) {
      const float* d = data + k;
#pragma omp simd
      for (int i = 0; i < kLanes; ++i)
        s.base[k][i] *=
            w00[i] * d[o00[i]] + w10[i] * d[o10[i]] + w01[i] * d[o01[i]] + w11[i] * d[o11[i]];
    }
  } else if (!uniform) {
    for (int i = 0; i < kLanes; ++i) {
      const TextureView& t = ctx.textures[material[i]];
      if (!s.hit[i] || !t.data) continue;
      const Footprint f = BilinearFootprint(tu[i], tv[i], t.width, t.height, t.channels);
      s.base[0][i] *= BilinearChannel(t.data, f, 0);
      s.base[1][i] *= BilinearChannel(t.data, f, 1);
      s.base[2][i] *= BilinearChannel(t.data, f, 2);
    }
  }

  LightSample ls;
  for (int li = 0; li < ctx.light_count; ++li) {
    const LightShade& light = ctx.lights[li];
    switch (light.kind) {
      case LightShade::kDirectional:
        EvaluateLight<LightShade::kDirectional>(light, s, &ls);
        break;
      case LightShade::kPoint:
        EvaluateLight<LightShade::kPoint>(light, s, &ls);
        break;
      case LightShade::kSpot:
        EvaluateLight<LightShade::kSpot>(light, s, &ls);
        break;
    }
    if (ctx.shadows) {
      // One occlusion packet for the lit hit lanes.
      alignas(64) RTCRay16 shadow;
      alignas(64) int svalid[kLanes];
      bool any = false;
      for (int i = 0; i < kLanes; ++i) {
        svalid[i] = s.hit[i] && ls.ndotl[i] > 0.0f ? -1 : 0;
        any = any || svalid[i];
        shadow.org_x[i] = s.p[0][i];
        shadow.org_y[i] = s.p[1][i];
        shadow.org_z[i] = s.p[2][i];
        shadow.dir_x[i] = ls.l[0][i];
        shadow.dir_y[i] = ls.l[1][i];
        shadow.dir_z[i] = ls.l[2][i];
        shadow.tnear[i] = ctx.shadow_epsilon;
        shadow.tfar[i] = ls.distance[i];
        shadow.time[i] = 0.0f;
        shadow.mask[i] = 0xFFFFFFFFu;
        shadow.id[i] = 0;
        shadow.flags[i] = 0;
      }
      if (!any) continue;
      rtcOccluded16(svalid, ctx.scene, ictx, &shadow);
      for (int i = 0; i < kLanes; ++i) {
        // Embree sets tfar to -inf for occluded rays.
        const bool occluded = svalid[i] && shadow.tfar[i] < 0.0f;
        ls.ndotl[i] = occluded ? 0.0f : ls.ndotl[i];
        for (int c = 0; c < 3; ++c) ls.e[c][i] = occluded ? 0.0f : ls.e[c][i];
      }
    }
    AccumulateLight(ls, &s);
  }

  for (int c = 0; c < 3; ++c) {
#pragma omp simd
    for (int i = 0; i < kLanes; ++i) {
      const float b = s.base[c][i];
      const float kd = 1.0f - s.metallic[i];
      const float ks = ctx.specular + s.metallic[i] * (b - ctx.specular);
      const float shaded = b * (ctx.ambient + kd * s.diffuse[c][i]) + ks * s.spec[c][i];
      color[c][i] = s.hit[i] ? shaded : color[c][i];
    }
  }
}

// memcpy with non-temporal 16-byte stores (the destination is not read back
// while rendering); `bytes` and both pointers are multiples of 4 bytes.
AE_KERNEL_INLINE void StreamCopy(void* dst, const void* src, size_t bytes) {
  char* d = static_cast<char*>(dst);
  const char* s = static_cast<const char*>(src);
  while (bytes >= 4 && (reinterpret_cast<uintptr_t>(d) & 15) != 0) {
    std::memcpy(d, s, 4);
    d += 4;
    s += 4;
    bytes -= 4;
  }
  for (; bytes >= 16; bytes -= 16, d += 16, s += 16)
    _mm_stream_si128(reinterpret_cast<__m128i*>(d),
                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(s)));
  if (bytes) std::memcpy(d, s, bytes);
}

// Lane i of a packet is pixel (bx + (i & 3), by + (i >> 2)) of its 4x4 block.
constexpr int kLaneX[kLanes] = {0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3};
constexpr int kLaneY[kLanes] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3};

// Primary rays: the arithmetic of CameraModel::Ray, lane by lane. Both the
// block kernel and the pixel kernel set their lanes with it, so a pixel's
// sample gets the same ray bits whichever packet carries it.
struct PrimaryRays {
  explicit PrimaryRays(const CameraModel& cam)
      : org(cam.position()),
        fwd(cam.forward()),
        d00(cam.ray_d0()),
        ddx(cam.ray_dpx()),
        ddy(cam.ray_dpy()),
        znear(cam.znear()),
        zfar(cam.zfar()) {}
  // Lane i through image point (px, py); returns the cosine to the view axis
  // (> 0 in the field of view).
  AE_KERNEL_INLINE float Set(RTCRayHit16& rh, int i, float px, float py) const {
    const float dx = (d00.x + px * ddx.x) + py * ddy.x;
    const float dy = (d00.y + px * ddx.y) + py * ddy.y;
    const float dz = (d00.z + px * ddx.z) + py * ddy.z;
    const float inv = 1.0f / std::sqrt((dx * dx + dy * dy) + dz * dz);
    const float ux = dx * inv, uy = dy * inv, uz = dz * inv;
    const float cs = (ux * fwd.x + uy * fwd.y) + uz * fwd.z;
    rh.ray.org_x[i] = org.x;
    rh.ray.org_y[i] = org.y;
    rh.ray.org_z[i] = org.z;
    rh.ray.dir_x[i] = ux;
    rh.ray.dir_y[i] = uy;
    rh.ray.dir_z[i] = uz;
    rh.ray.tnear[i] = znear / cs;  // clip planes are along the view axis
    const float tfar = zfar / cs;
    rh.ray.tfar[i] = zfar > 0.0f ? tfar : std::numeric_limits<float>::infinity();
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    return cs;
  }
  glm::vec3 org, fwd, d00, ddx, ddy;
  float znear, zfar;
};

// kStream: the tile's rows go to the image with non-temporal stores (whole
// frames); else with plain copies (single blocks on demand, where partial
// write-combining lines would stall).
template <bool kStream>
AE_KERNEL_INLINE void RenderTileBody(const ShadeContext& ctx, int x_begin, int y_begin, int x_end,
                                     int y_end) {
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  ictx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const PrimaryRays rays(*ctx.camera);
  const float inf = std::numeric_limits<float>::infinity();
  const float inv_spp = 1.0f / static_cast<float>(ctx.spp);
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kLanes];
  alignas(64) float color[3][kLanes];
  alignas(64) float sum[3][kLanes];
  alignas(64) float cosine[kLanes];
  Surface surface;
  // The tile's outputs are assembled here (cache resident) and streamed to the
  // image rows at the end with non-temporal stores, which saves the
  // read-for-ownership traffic of writing ~28 MB of image per frame.
  constexpr int kTilePixels = kTile * kTile;
  alignas(64) float t_rgb[3 * kTilePixels];
  alignas(64) float t_depth[kTilePixels];
  alignas(64) float t_normal[3 * kTilePixels];
  alignas(64) uint32_t t_object[kTilePixels];
  alignas(64) uint32_t t_prim[kTilePixels];
  alignas(64) float t_bary[2 * kTilePixels];

  for (int by = y_begin; by < y_end; by += kBlock) {
    for (int bx = x_begin; bx < x_end; bx += kBlock) {
      for (int s = 0; s < ctx.spp; ++s) {
        const SampleOffset off = ctx.pattern[s];
#pragma omp simd
        for (int i = 0; i < kLanes; ++i) {
          const int x = bx + kLaneX[i], y = by + kLaneY[i];
          valid[i] = -static_cast<int>((x < ctx.width) & (y < ctx.height));
          cosine[i] = rays.Set(rh, i, static_cast<float>(x) + off.x, static_cast<float>(y) + off.y);
        }
        rtcIntersect16(valid, ctx.scene, &ictx, &rh);
        ShadePacket(ctx, &ictx, rh, valid, &surface, ctx.spp == 1 ? sum : color);
        if (ctx.spp > 1) {
          for (int c = 0; c < 3; ++c) {
#pragma omp simd
            for (int i = 0; i < kLanes; ++i)
              sum[c][i] = s == 0 ? color[c][i] : sum[c][i] + color[c][i];
          }
        }
        if (ctx.aovs && s == ctx.aov_sample) {
          // AOV values per lane (branch-free), then rows of 4 pixels.
          alignas(64) float depth[kLanes], bary_u[kLanes], bary_v[kLanes];
          alignas(64) uint32_t object[kLanes], primitive[kLanes];
#pragma omp simd
          for (int i = 0; i < kLanes; ++i) {
            const bool hit = surface.hit[i];
            const uint32_t prim = hit ? rh.hit.primID[i] : 0;
            depth[i] = hit ? rh.ray.tfar[i] * cosine[i] : inf;
            object[i] = hit ? ctx.tri_object[prim] : kNoHit;
            primitive[i] = hit ? prim : kNoHit;
            bary_u[i] = hit ? rh.hit.u[i] : 0.0f;
            bary_v[i] = hit ? rh.hit.v[i] : 0.0f;
            for (int c = 0; c < 3; ++c) surface.n[c][i] = hit ? surface.n[c][i] : 0.0f;
          }
          for (int r = 0; r < kBlock; ++r) {
            const int row = (by - y_begin + r) * kTile + (bx - x_begin);
            for (int k = 0; k < kBlock; ++k) {
              const int i = kBlock * r + k;
              const int p = row + k;
              t_depth[p] = depth[i];
              t_normal[3 * p] = surface.n[0][i];
              t_normal[3 * p + 1] = surface.n[1][i];
              t_normal[3 * p + 2] = surface.n[2][i];
              t_object[p] = object[i];
              t_prim[p] = primitive[i];
              t_bary[2 * p] = bary_u[i];
              t_bary[2 * p + 1] = bary_v[i];
            }
          }
        }
      }
      for (int r = 0; r < kBlock; ++r) {
        float* out = t_rgb + 3 * ((by - y_begin + r) * kTile + (bx - x_begin));
        for (int k = 0; k < kBlock; ++k) {
          const int i = kBlock * r + k;
          out[3 * k] = sum[0][i] * inv_spp;
          out[3 * k + 1] = sum[1][i] * inv_spp;
          out[3 * k + 2] = sum[2][i] * inv_spp;
        }
      }
    }
  }
  // Stream the tile's rows (only the pixels inside the image) to the image.
  const int n = x_end - x_begin;
  auto copy = [](void* dst, const void* src, size_t bytes) {
    if (kStream)
      StreamCopy(dst, src, bytes);
    else
      std::memcpy(dst, src, bytes);
  };
  for (int y = y_begin; y < y_end; ++y) {
    const int t = (y - y_begin) * kTile;
    const size_t p = static_cast<size_t>(y) * ctx.width + x_begin;
    copy(ctx.rgb + 3 * p, t_rgb + 3 * t, 3 * n * sizeof(float));
    if (!ctx.aovs) continue;
    copy(ctx.depth + p, t_depth + t, n * sizeof(float));
    copy(ctx.normal + 3 * p, t_normal + 3 * t, 3 * n * sizeof(float));
    copy(ctx.object_id + p, t_object + t, n * sizeof(uint32_t));
    copy(ctx.prim_id + p, t_prim + t, n * sizeof(uint32_t));
    copy(ctx.barycentric + 2 * p, t_bary + 2 * t, 2 * n * sizeof(float));
  }
  if (kStream) _mm_sfence();  // non-temporal stores are visible before the task completes
}

// The listed 4x4 blocks (index by * blocks_x + bx, checked by the caller).
AE_KERNEL_INLINE void RenderBlocksBody(const ShadeContext& ctx, const uint32_t* blocks,
                                       size_t count, int blocks_x) {
  for (size_t i = 0; i < count; ++i) {
    const int x = static_cast<int>(blocks[i] % static_cast<uint32_t>(blocks_x)) * kBlock;
    const int y = static_cast<int>(blocks[i] / static_cast<uint32_t>(blocks_x)) * kBlock;
    RenderTileBody<false>(ctx, x, y, std::min(x + kBlock, ctx.width),
                          std::min(y + kBlock, ctx.height));
  }
}

// The listed pixels (index y * width + x, checked by the caller), each with
// all its samples: 16 / spp pixels per packet, lane i sample i % spp of pixel
// i / spp. A lane's ray, shading and sample sum are RenderTileBody's
// arithmetic on the same pixel and sample (no FMA contraction in this
// module, shading lane by lane), so every pixel is the full render's pixel.
// Colour only (the caller checks that the context has no AOVs).
AE_KERNEL_INLINE void RenderPixelsBody(const ShadeContext& ctx, const uint32_t* pixels,
                                       size_t count) {
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  ictx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  const PrimaryRays rays(*ctx.camera);
  const int spp = ctx.spp;
  const float inv_spp = 1.0f / static_cast<float>(spp);
  const int per_packet = kLanes / spp;
  const uint32_t width = static_cast<uint32_t>(ctx.width);
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kLanes];
  alignas(64) float color[3][kLanes];
  alignas(64) int lane_x[kLanes], lane_y[kLanes], lane_used[kLanes];
  alignas(64) float off_x[kLanes], off_y[kLanes];
  Surface surface;
  for (size_t p0 = 0; p0 < count; p0 += static_cast<size_t>(per_packet)) {
    const int n = static_cast<int>(std::min<size_t>(per_packet, count - p0));
    for (int i = 0; i < kLanes; ++i) {
      const int q = i / spp;
      const uint32_t pixel = pixels[p0 + static_cast<size_t>(q < n ? q : 0)];
      lane_x[i] = static_cast<int>(pixel % width);
      lane_y[i] = static_cast<int>(pixel / width);
      lane_used[i] = q < n;
      const SampleOffset off = ctx.pattern[i % spp];
      off_x[i] = off.x;
      off_y[i] = off.y;
    }
#pragma omp simd
    for (int i = 0; i < kLanes; ++i) {
      valid[i] = -lane_used[i];
      rays.Set(rh, i, static_cast<float>(lane_x[i]) + off_x[i],
               static_cast<float>(lane_y[i]) + off_y[i]);
    }
    rtcIntersect16(valid, ctx.scene, &ictx, &rh);
    ShadePacket(ctx, &ictx, rh, valid, &surface, color);
    // RenderTileBody's sum: sample 0, then + each further sample in order,
    // then the scale by 1 / spp.
    for (int q = 0; q < n; ++q) {
      float* out = ctx.rgb + 3 * static_cast<size_t>(pixels[p0 + static_cast<size_t>(q)]);
      for (int c = 0; c < 3; ++c) {
        float sum = color[c][q * spp];
        for (int k = 1; k < spp; ++k) sum = sum + color[c][q * spp + k];
        out[c] = sum * inv_spp;
      }
    }
  }
}

using TileKernel = void (*)(const ShadeContext&, int, int, int, int);
using BlocksKernel = void (*)(const ShadeContext&, const uint32_t*, size_t, int);
using PixelsKernel = void (*)(const ShadeContext&, const uint32_t*, size_t);

__attribute__((target("arch=x86-64-v4"))) void RenderTileV4(const ShadeContext& ctx, int x0, int y0,
                                                            int x1, int y1) {
  RenderTileBody<true>(ctx, x0, y0, x1, y1);
}
__attribute__((target("arch=x86-64-v3"))) void RenderTileV3(const ShadeContext& ctx, int x0, int y0,
                                                            int x1, int y1) {
  RenderTileBody<true>(ctx, x0, y0, x1, y1);
}
void RenderTileBaseline(const ShadeContext& ctx, int x0, int y0, int x1, int y1) {
  RenderTileBody<true>(ctx, x0, y0, x1, y1);
}
__attribute__((target("arch=x86-64-v4"))) void RenderBlocksV4(const ShadeContext& ctx,
                                                              const uint32_t* b, size_t n, int bx) {
  RenderBlocksBody(ctx, b, n, bx);
}
__attribute__((target("arch=x86-64-v3"))) void RenderBlocksV3(const ShadeContext& ctx,
                                                              const uint32_t* b, size_t n, int bx) {
  RenderBlocksBody(ctx, b, n, bx);
}
void RenderBlocksBaseline(const ShadeContext& ctx, const uint32_t* b, size_t n, int bx) {
  RenderBlocksBody(ctx, b, n, bx);
}
__attribute__((target("arch=x86-64-v4"))) void RenderPixelsV4(const ShadeContext& ctx,
                                                              const uint32_t* p, size_t n) {
  RenderPixelsBody(ctx, p, n);
}
__attribute__((target("arch=x86-64-v3"))) void RenderPixelsV3(const ShadeContext& ctx,
                                                              const uint32_t* p, size_t n) {
  RenderPixelsBody(ctx, p, n);
}
void RenderPixelsBaseline(const ShadeContext& ctx, const uint32_t* p, size_t n) {
  RenderPixelsBody(ctx, p, n);
}

TileKernel KernelFor(RenderKernel k) {
  switch (k) {
    case RenderKernel::kX86_64_V4:
      return RenderTileV4;
    case RenderKernel::kX86_64_V3:
      return RenderTileV3;
    case RenderKernel::kBaseline:
      return RenderTileBaseline;
    case RenderKernel::kAuto:
      break;
  }
  return KernelFor(BestRenderKernel());
}

BlocksKernel BlocksKernelFor(RenderKernel k) {
  switch (k) {
    case RenderKernel::kX86_64_V4:
      return RenderBlocksV4;
    case RenderKernel::kX86_64_V3:
      return RenderBlocksV3;
    case RenderKernel::kBaseline:
      return RenderBlocksBaseline;
    case RenderKernel::kAuto:
      break;
  }
  return BlocksKernelFor(BestRenderKernel());
}

PixelsKernel PixelsKernelFor(RenderKernel k) {
  switch (k) {
    case RenderKernel::kX86_64_V4:
      return RenderPixelsV4;
    case RenderKernel::kX86_64_V3:
      return RenderPixelsV3;
    case RenderKernel::kBaseline:
      return RenderPixelsBaseline;
    case RenderKernel::kAuto:
      break;
  }
  return PixelsKernelFor(BestRenderKernel());
}

bool Finite(float v) { return std::isfinite(v); }

// Texel offsets are 32-bit in the kernel.
bool TextureOk(const Texture& t) {
  return t.width > 0 && t.height > 0 && (t.channels == 3 || t.channels == 4) &&
         t.data.size() == static_cast<size_t>(t.width) * t.height * t.channels &&
         t.data.size() < (size_t{1} << 31);
}

// Shortest readable form for messages ("0.25", "nan", "inf").
std::string Num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string RenderOptions::Validate() const {
  if (width <= 0 || width > 32768)
    return "RenderOptions.width = " + std::to_string(width) + ": must be in [1, 32768]";
  if (height <= 0 || height > 32768)
    return "RenderOptions.height = " + std::to_string(height) + ": must be in [1, 32768]";
  if (spp != 1 && spp != 4 && spp != 16)
    return "RenderOptions.spp = " + std::to_string(spp) + ": must be 1, 4 or 16";
  if (threads < 0)
    return "RenderOptions.threads = " + std::to_string(threads) + ": must be >= 0 (0 = all)";
  if (!embree_isa.empty() && embree_isa != "sse2" && embree_isa != "sse4.2" &&
      embree_isa != "avx" && embree_isa != "avx2" && embree_isa != "avx512")
    return "RenderOptions.embree_isa = \"" + embree_isa +
           "\": must be empty, sse2, sse4.2, avx, avx2 or avx512";
  if (!KernelSupported(kernel))
    return "RenderOptions.kernel = " + std::string(RenderKernelName(kernel)) +
           ": this CPU cannot run it (best: " + RenderKernelName(BestRenderKernel()) + ")";
  if (!Finite(ambient) || ambient < 0.0f)
    return "RenderOptions.ambient = " + Num(ambient) + ": must be finite and >= 0";
  if (!Finite(specular) || specular < 0.0f)
    return "RenderOptions.specular = " + Num(specular) + ": must be finite and >= 0";
  for (int c = 0; c < 3; ++c)
    if (!Finite(background[c]))
      return "RenderOptions.background[" + std::to_string(c) + "] = " + Num(background[c]) +
             ": must be finite";
  return "";
}

const char* RenderKernelName(RenderKernel k) {
  switch (k) {
    case RenderKernel::kAuto:
      return "auto";
    case RenderKernel::kBaseline:
      return "x86-64";
    case RenderKernel::kX86_64_V3:
      return "x86-64-v3";
    case RenderKernel::kX86_64_V4:
      return "x86-64-v4";
  }
  return "?";
}

// Whether the CPU has every feature of x86-64 microarchitecture level
// `level` (3 or 4). GCC names the levels in __builtin_cpu_supports; clang 14
// (the fuzz build, scripts/fuzz.sh) knows only single features and not
// F16C, LZCNT or MOVBE, so there the test is AVX2 + BMI1/2 + FMA (every CPU
// with those has the other three), plus AVX-512 F/BW/CD/DQ/VL for level 4.
static bool CpuHasLevel(int level) {
  __builtin_cpu_init();
#if defined(__clang__)
  const bool v3 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi") &&
                  __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("fma");
  if (level == 3) return v3;
  return v3 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl");
#else
  return level == 3 ? __builtin_cpu_supports("x86-64-v3") : __builtin_cpu_supports("x86-64-v4");
#endif
}

bool KernelSupported(RenderKernel k) {
  __builtin_cpu_init();
  switch (k) {
    case RenderKernel::kX86_64_V4:
      return CpuHasLevel(4);
    case RenderKernel::kX86_64_V3:
      return CpuHasLevel(3);
    case RenderKernel::kAuto:
    case RenderKernel::kBaseline:
      return true;
  }
  return false;
}

RenderKernel BestRenderKernel() {
  for (RenderKernel k : {RenderKernel::kX86_64_V4, RenderKernel::kX86_64_V3})
    if (KernelSupported(k)) return k;
  return RenderKernel::kBaseline;
}

std::string ResolvedEmbreeIsa(const RenderOptions& o) {
  if (!o.embree_isa.empty()) return o.embree_isa;
  // Embree's own rule: its best kernel set whose instructions the CPU has
  // (avx512 = AVX-512 F/CD/DQ/BW/VL, avx2 = AVX2 + FMA + BMI1/2 + LZCNT).
  __builtin_cpu_init();
  if (CpuHasLevel(4)) return "avx512";
  if (CpuHasLevel(3)) return "avx2";
  if (__builtin_cpu_supports("avx")) return "avx";
  if (__builtin_cpu_supports("sse4.2")) return "sse4.2";
  return "sse2";
}

std::vector<glm::vec2> SamplePattern(int spp) {
  if (spp != 1 && spp != 4 && spp != 16)
    throw UsageError("SamplePattern: spp = " + std::to_string(spp) + ": must be 1, 4 or 16");
  std::vector<glm::vec2> out;
  for (const SampleOffset& o : Pattern(spp)) out.emplace_back(o.x, o.y);
  return out;
}

int AovSampleIndex(int spp) {
  SamplePattern(spp);  // validates
  return NearestCentre(Pattern(spp));
}

struct Renderer::Impl {
  Impl(const Avatar& a, const RenderOptions& o)
      : avatar(a),
        options(o),
        camera(a.camera ? *a.camera : DefaultCamera(a, o.width, o.height), o.width, o.height),
        arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic) {}

  // The device (a member) is released after the scene and geometry.
  ~Impl() {
    if (geometry) rtcReleaseGeometry(geometry);
    if (scene) rtcReleaseScene(scene);
  }

  void CheckEmbree(const char* what) { device->Check(what); }

  const Avatar& avatar;
  RenderOptions options;
  std::string embree_isa = ResolvedEmbreeIsa(options);
  CameraModel camera;
  tbb::task_arena arena;
  std::unique_ptr<EmbreeDevice> device;
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;

  // Embree reads vertices with 16-byte loads: 3 floats per vertex + 1 pad.
  std::vector<float> vertices;
  std::vector<float> tri_uv;  // 6 * triangle count, see ShadeContext::tri_uv
  std::vector<int32_t> tri_material;
  std::vector<uint32_t> tri_object;
  std::vector<MaterialShade> materials;
  std::vector<int> material_textures;       // Avatar texture index per material, or -1
  std::vector<TextureView> frame_textures;  // per material, resolved per frame
  std::vector<LightShade> lights;
  std::vector<SampleOffset> pattern;
  int aov_sample = 0;
  float shadow_epsilon = 1e-4f;
  RenderTimings timings;
  // The frame and image the tile kernel writes (Render, BeginBlocks).
  void Bind(const Frame& frame, Image* image);
  ShadeContext ctx{};
  bool bound = false;  // ctx is valid for RenderBlocks
};

Renderer::Renderer(const Avatar& avatar, const RenderOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw UsageError(invalid);
  const std::string& src = avatar.source.empty() ? std::string("avatar") : avatar.source;
  const size_t nv = avatar.positions.size();
  if (avatar.indices.empty() || avatar.indices.size() % 3 != 0)
    throw InputError(src + ": indices.size() = " + std::to_string(avatar.indices.size()) +
                     ": must be a positive multiple of 3");
  const size_t nt = avatar.indices.size() / 3;
  // The kernel indexes vertices and triangles with 32-bit offsets.
  if (nv >= (size_t{1} << 29) || nt >= (size_t{1} << 28))
    throw InputError(src + ": " + std::to_string(nv) + " vertices, " + std::to_string(nt) +
                     " triangles: at most 2^29 vertices and 2^28 triangles are supported");
  if (avatar.normals.size() != nv)
    throw InputError(src + ": normals.size() = " + std::to_string(avatar.normals.size()) +
                     ": != vertex count " + std::to_string(nv));
  if (!avatar.uvs.empty() && avatar.uvs.size() != nv)
    throw InputError(src + ": uvs.size() = " + std::to_string(avatar.uvs.size()) +
                     ": != vertex count " + std::to_string(nv) + " (or 0)");
  if (!avatar.triangle_material.empty() && avatar.triangle_material.size() != nt)
    throw InputError(
        src + ": triangle_material.size() = " + std::to_string(avatar.triangle_material.size()) +
        ": != triangle count " + std::to_string(nt) + " (or 0)");
  if (!avatar.triangle_object.empty() && avatar.triangle_object.size() != nt)
    throw InputError(src +
                     ": triangle_object.size() = " + std::to_string(avatar.triangle_object.size()) +
                     ": != triangle count " + std::to_string(nt) + " (or 0)");
  for (size_t k = 0; k < avatar.indices.size(); ++k)
    if (avatar.indices[k] >= nv)
      throw InputError(src + ": indices[" + std::to_string(k) +
                       "] = " + std::to_string(avatar.indices[k]) + ": >= vertex count " +
                       std::to_string(nv));
  for (size_t k = 0; k < avatar.uvs.size(); ++k)
    if (!Finite(avatar.uvs[k].x) || !Finite(avatar.uvs[k].y))
      throw InputError(src + ": uvs[" + std::to_string(k) + "] is not finite");

  impl_ = std::make_unique<Impl>(avatar, options);
  Impl& im = *impl_;

  // Materials (a white default when the avatar has none).
  const size_t nm = std::max<size_t>(avatar.materials.size(), 1);
  im.materials.resize(nm);
  im.material_textures.assign(nm, -1);
  for (size_t k = 0; k < nm; ++k) {
    const Material m = k < avatar.materials.size() ? avatar.materials[k] : Material();
    MaterialShade& ms = im.materials[k];
    for (int c = 0; c < 3; ++c) ms.base[c] = m.base_color_factor[c];
    ms.metallic = std::min(std::max(m.metallic, 0.0f), 1.0f);
    const float r = std::min(std::max(m.roughness, 0.0f), 1.0f);
    const float alpha = std::max(r * r, 0.01f);
    ms.shininess = 2.0f / (alpha * alpha) - 2.0f;
    ms.texture = m.base_color_texture;
    if (m.base_color_texture >= 0) {
      if (m.base_color_texture >= static_cast<int>(avatar.textures.size()))
        throw InputError(src + ": materials[" + std::to_string(k) +
                         "].base_color_texture = " + std::to_string(m.base_color_texture) +
                         ": >= texture count " + std::to_string(avatar.textures.size()));
      const Texture& t = avatar.textures[m.base_color_texture];
      if (!TextureOk(t))
        throw InputError(
            src + ": texture " + std::to_string(m.base_color_texture) + " (" + t.name +
            "): " + std::to_string(t.width) + "x" + std::to_string(t.height) + "x" +
            std::to_string(t.channels) + " with " + std::to_string(t.data.size()) +
            " floats: needs positive size, 3 or 4 channels, matching data, < 2^31 floats");
      im.material_textures[k] = m.base_color_texture;
    }
  }
  im.frame_textures.resize(nm);

  im.tri_uv.resize(6 * nt);
  im.tri_material.resize(nt);
  im.tri_object.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv =
          avatar.uvs.empty() ? glm::vec2(0.0f) : avatar.uvs[avatar.indices[3 * t + k]];
      im.tri_uv[(2 * k) * nt + t] = uv.x;
      im.tri_uv[(2 * k + 1) * nt + t] = uv.y;
    }
    const uint32_t material = avatar.triangle_material.empty() ? 0 : avatar.triangle_material[t];
    if (material >= nm)
      throw InputError(src + ": triangle_material[" + std::to_string(t) + "] = " +
                       std::to_string(material) + ": >= material count " + std::to_string(nm));
    im.tri_material[t] = static_cast<int32_t>(material);
    im.tri_object[t] = avatar.triangle_object.empty() ? 0 : avatar.triangle_object[t];
  }

  for (size_t k = 0; k < avatar.lights.size(); ++k) {
    const Light& l = avatar.lights[k];
    LightShade ls;
    ls.kind = l.type == Light::Type::kDirectional ? LightShade::kDirectional
              : l.type == Light::Type::kPoint     ? LightShade::kPoint
                                                  : LightShade::kSpot;
    for (int c = 0; c < 3; ++c) {
      ls.radiance[c] = l.color[c] * l.intensity;
      ls.position[c] = l.position[c];
    }
    const float dl = glm::length(l.direction);
    if (ls.kind != LightShade::kPoint && !(dl > 0.0f && Finite(dl)))
      throw InputError(src + ": lights[" + std::to_string(k) +
                       "].direction has zero or non-finite length");
    const glm::vec3 dir = ls.kind == LightShade::kPoint ? glm::vec3(0, 0, -1) : l.direction / dl;
    for (int c = 0; c < 3; ++c) {
      ls.to_light[c] = -dir[c];
      ls.travel[c] = dir[c];
    }
    ls.inv_range = l.range > 0.0f ? 1.0f / l.range : 0.0f;
    const float cos_inner = std::cos(l.inner_cone), cos_outer = std::cos(l.outer_cone);
    ls.spot_scale = 1.0f / std::max(1e-3f, cos_inner - cos_outer);
    ls.spot_offset = -cos_outer * ls.spot_scale;
    im.lights.push_back(ls);
  }

  im.pattern = Pattern(options.spp);
  im.aov_sample = NearestCentre(im.pattern);

  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const glm::vec3& p : avatar.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  im.shadow_epsilon = std::max(1e-5f * glm::length(hi - lo), 1e-7f);

  im.device = std::make_unique<EmbreeDevice>(ResolvedEmbreeIsa(options));
  im.scene = rtcNewScene(im.device->get());
  // DYNAMIC + REFIT: commits refit the BVH instead of rebuilding it.
  rtcSetSceneFlags(im.scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(im.scene, RTC_BUILD_QUALITY_LOW);
  im.geometry = rtcNewGeometry(im.device->get(), RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(im.geometry, RTC_BUILD_QUALITY_REFIT);
  im.vertices.assign(3 * nv + 1, 0.0f);
  std::memcpy(im.vertices.data(), avatar.positions.data(), nv * sizeof(glm::vec3));
  rtcSetSharedGeometryBuffer(im.geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             im.vertices.data(), 0, 3 * sizeof(float), nv);
  void* ib = rtcSetNewGeometryBuffer(im.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                     3 * sizeof(uint32_t), nt);
  im.CheckEmbree("creating the triangle geometry");
  std::memcpy(ib, avatar.indices.data(), avatar.indices.size() * sizeof(uint32_t));
  rtcCommitGeometry(im.geometry);
  rtcAttachGeometry(im.scene, im.geometry);
  im.arena.execute([&] { rtcCommitScene(im.scene); });
  im.CheckEmbree("building the scene");
}

Renderer::~Renderer() = default;

void Renderer::Update(const Frame& frame) {
  Impl& im = *impl_;
  const size_t nv = im.avatar.positions.size();
  if (frame.positions.size() != nv)
    throw InputError("frame: positions.size() = " + std::to_string(frame.positions.size()) +
                     ": != avatar vertex count " + std::to_string(nv));
  if (frame.normals.size() != nv)
    throw InputError("frame: normals.size() = " + std::to_string(frame.normals.size()) +
                     ": != avatar vertex count " + std::to_string(nv));

  im.bound = false;
  const auto t0 = std::chrono::steady_clock::now();
  std::memcpy(im.vertices.data(), frame.positions.data(), nv * sizeof(glm::vec3));
  rtcUpdateGeometryBuffer(im.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(im.geometry);
  im.arena.execute([&] { rtcCommitScene(im.scene); });
  im.CheckEmbree("refitting the scene");
  im.timings.bvh_update_ms = MsSince(t0);
  im.timings.trace_shade_ms = 0;
}

// Binds `frame`'s textures and normals and `image` (sized, AOVs per the
// options) into im.ctx for the tile kernel.
void Renderer::Impl::Bind(const Frame& frame, Image* image) {
  for (size_t k = 0; k < materials.size(); ++k) {
    TextureView& view = frame_textures[k];
    view = TextureView();
    const int ti = material_textures[k];
    if (ti < 0) continue;
    const Texture& t = FrameTexture(avatar, frame, ti);
    if (!TextureOk(t))
      throw InputError("frame: textures[" + std::to_string(ti) + "] is " + std::to_string(t.width) +
                       "x" + std::to_string(t.height) + "x" + std::to_string(t.channels) +
                       " with " + std::to_string(t.data.size()) + " floats: inconsistent");
    view.data = t.data.data();
    view.width = t.width;
    view.height = t.height;
    view.channels = t.channels;
  }

  const RenderOptions& o = options;
  const size_t np = static_cast<size_t>(o.width) * o.height;
  image->width = o.width;
  image->height = o.height;
  image->rgb.resize(3 * np);
  if (o.aovs) {
    image->depth.resize(np);
    image->normal.resize(3 * np);
    image->object_id.resize(np);
    image->prim_id.resize(np);
    image->barycentric.resize(2 * np);
  } else {
    image->depth.clear();
    image->normal.clear();
    image->object_id.clear();
    image->prim_id.clear();
    image->barycentric.clear();
  }

  ShadeContext& c = ctx;
  c = ShadeContext();
  c.scene = scene;
  c.camera = &camera;
  c.indices = avatar.indices.data();
  c.tri_uv = tri_uv.data();
  c.triangle_count = static_cast<int32_t>(tri_material.size());
  c.tri_material = tri_material.data();
  c.tri_object = tri_object.data();
  c.materials = materials.data();
  c.textures = frame_textures.data();
  c.lights = lights.data();
  c.light_count = static_cast<int>(lights.size());
  c.normals = frame.normals.data();
  c.pattern = pattern.data();
  c.spp = o.spp;
  c.aov_sample = aov_sample;
  c.ambient = o.ambient;
  c.specular = o.specular;
  for (int k = 0; k < 3; ++k) c.background[k] = o.background[k];
  c.shadow_epsilon = shadow_epsilon;
  c.shadows = o.shadows && !lights.empty();
  c.aovs = o.aovs;
  c.width = o.width;
  c.height = o.height;
  c.rgb = image->rgb.data();
  c.depth = image->depth.data();
  c.normal = image->normal.data();
  c.object_id = image->object_id.data();
  c.prim_id = image->prim_id.data();
  c.barycentric = image->barycentric.data();
  bound = true;
}

void Renderer::Render(const Frame& frame, Image* image) {
  Impl& im = *impl_;
  Update(frame);
  auto t0 = std::chrono::steady_clock::now();
  im.Bind(frame, image);
  const ShadeContext& ctx = im.ctx;
  const RenderOptions& o = im.options;
  const int tiles_x = (o.width + kTile - 1) / kTile;
  const int tiles_y = (o.height + kTile - 1) / kTile;
  const TileKernel kernel = KernelFor(o.kernel);
  im.arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, tiles_y, 1, 0, tiles_x, 1),
        [&](const tbb::blocked_range2d<int>& r) {
          for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
            for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx)
              kernel(ctx, tx * kTile, ty * kTile, std::min((tx + 1) * kTile, o.width),
                     std::min((ty + 1) * kTile, o.height));
        },
        tbb::simple_partitioner());
  });
  im.bound = false;
  im.timings.trace_shade_ms = MsSince(t0);
}

int Renderer::BlocksX() const { return (impl_->options.width + kBlock - 1) / kBlock; }
int Renderer::BlocksY() const { return (impl_->options.height + kBlock - 1) / kBlock; }

void Renderer::BeginBlocks(const Frame& frame, Image* image) {
  Impl& im = *impl_;
  Update(frame);
  const auto t0 = std::chrono::steady_clock::now();
  im.Bind(frame, image);
  im.timings.trace_shade_ms = MsSince(t0);
}

void Renderer::RenderBlocks(const uint32_t* blocks, size_t count) {
  Impl& im = *impl_;
  if (!im.bound) throw InternalError("Renderer::RenderBlocks without BeginBlocks");
  const auto t0 = std::chrono::steady_clock::now();
  const RenderOptions& o = im.options;
  const int bx_count = BlocksX();
  const uint32_t total = static_cast<uint32_t>(bx_count) * static_cast<uint32_t>(BlocksY());
  for (size_t i = 0; i < count; ++i)
    if (blocks[i] >= total)
      throw InternalError("Renderer::RenderBlocks: block " + std::to_string(blocks[i]) +
                          " outside the image's " + std::to_string(total));
  BlocksKernelFor(o.kernel)(im.ctx, blocks, count, bx_count);
  im.timings.trace_shade_ms += MsSince(t0);
}

void Renderer::RenderPixels(const uint32_t* pixels, size_t count) {
  Impl& im = *impl_;
  if (!im.bound) throw InternalError("Renderer::RenderPixels without BeginBlocks");
  if (im.ctx.aovs) throw InternalError("Renderer::RenderPixels: AOVs are not supported");
  const auto t0 = std::chrono::steady_clock::now();
  const RenderOptions& o = im.options;
  const uint32_t total = static_cast<uint32_t>(o.width) * static_cast<uint32_t>(o.height);
  for (size_t i = 0; i < count; ++i)
    if (pixels[i] >= total)
      throw InternalError("Renderer::RenderPixels: pixel " + std::to_string(pixels[i]) +
                          " outside the image's " + std::to_string(total));
  PixelsKernelFor(o.kernel)(im.ctx, pixels, count);
  im.timings.trace_shade_ms += MsSince(t0);
}

const RenderTimings& Renderer::last_timings() const { return impl_->timings; }
const RenderOptions& Renderer::options() const { return impl_->options; }
const std::string& Renderer::embree_isa() const { return impl_->embree_isa; }
const CameraModel& Renderer::camera() const { return impl_->camera; }

std::vector<uint8_t> Renderer::Visible(const std::vector<glm::vec3>& points, float epsilon) const {
  return VisibleFromCamera(impl_->scene, impl_->camera, points, epsilon);
}

}  // namespace ae
