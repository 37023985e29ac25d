#include "tests/pipeline/bare_kernel.h"

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "decoder/npy.h"
#include "render/renderer.h"

namespace ae {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a) {
  return std::chrono::duration<double, std::milli>(Clock::now() - a).count();
}

struct Worker {
  Worker(const Avatar& avatar) : arena(1) {
    device = rtcNewDevice(nullptr);
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
    geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_REFIT);
    const size_t nv = avatar.positions.size(), nt = avatar.indices.size() / 3;
    vertices.assign(3 * nv + 1, 0.0f);
    std::memcpy(vertices.data(), avatar.positions.data(), nv * sizeof(glm::vec3));
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               vertices.data(), 0, 3 * sizeof(float), nv);
    void* ib = rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                       3 * sizeof(uint32_t), nt);
    std::memcpy(ib, avatar.indices.data(), avatar.indices.size() * sizeof(uint32_t));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    arena.execute([&] { rtcCommitScene(scene); });
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE)
      throw InternalError("bare kernel: embree scene setup failed");
  }
  ~Worker() {
    rtcReleaseGeometry(geometry);
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  tbb::task_arena arena;
  RTCDevice device;
  RTCScene scene;
  RTCGeometry geometry;
  std::vector<float> vertices;
  double refit_ms = 0, trace_ms = 0, sum = 0;
};

// One frame: refit, then every pixel once (4x4 packets in 32x32 tiles).
void TraceFrame(Worker& w, const CameraModel& cam, int width, int height,
                const std::vector<glm::vec3>& positions) {
  auto t0 = Clock::now();
  std::memcpy(w.vertices.data(), positions.data(), positions.size() * sizeof(glm::vec3));
  rtcUpdateGeometryBuffer(w.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(w.geometry);
  w.arena.execute([&] { rtcCommitScene(w.scene); });
  w.refit_ms += Ms(t0);
  t0 = Clock::now();
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const glm::vec3 org = cam.position(), d00 = cam.ray_d0(), dx = cam.ray_dpx(), dy = cam.ray_dpy();
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  double sum = 0;
  for (int ty = 0; ty < height; ty += 32)
    for (int tx = 0; tx < width; tx += 32)
      for (int by = ty; by < std::min(ty + 32, height); by += 4)
        for (int bx = tx; bx < std::min(tx + 32, width); bx += 4) {
          for (int i = 0; i < 16; ++i) {
            const int x = bx + (i & 3), y = by + (i >> 2);
            valid[i] = (x < width && y < height) ? -1 : 0;
            const glm::vec3 d = glm::normalize(d00 + (x + 0.5f) * dx + (y + 0.5f) * dy);
            rh.ray.org_x[i] = org.x;
            rh.ray.org_y[i] = org.y;
            rh.ray.org_z[i] = org.z;
            rh.ray.dir_x[i] = d.x;
            rh.ray.dir_y[i] = d.y;
            rh.ray.dir_z[i] = d.z;
            rh.ray.tnear[i] = 0.0f;
            rh.ray.tfar[i] = INFINITY;
            rh.ray.time[i] = 0.0f;
            rh.ray.mask[i] = 0xFFFFFFFFu;
            rh.ray.id[i] = i;
            rh.ray.flags[i] = 0;
            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          }
          rtcIntersect16(valid, w.scene, &ctx, &rh);
          for (int i = 0; i < 16; ++i) {
            if (!valid[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
            const glm::vec3 n(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
            const glm::vec3 d(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
            const float l = glm::length(n);
            sum += l > 0 ? std::fabs(glm::dot(n, d)) / l : 0.0f;
          }
        }
  w.trace_ms += Ms(t0);
  w.sum += sum;
}

}  // namespace

BareKernelResult RunBareKernel(const std::string& avatar_name, const std::string& coeffs,
                               long begin, long end, int workers) {
  const Avatar avatar = LoadAvatar(ResolveAvatar(avatar_name));
  RenderOptions ro;
  ro.threads = 1;
  const Renderer renderer(avatar, ro);  // for the camera only
  const CameraModel& cam = renderer.camera();
  const NpyArray seq = ReadNpy(coeffs);
  const Decoder decoder(avatar);
  std::vector<std::vector<glm::vec3>> frames;
  Frame f;
  for (long t = begin; t < end && t < static_cast<long>(seq.rows()); ++t) {
    decoder.Decode(seq.data.data() + t * seq.cols(), seq.cols(), &f);
    frames.push_back(f.positions);
  }
  std::vector<std::unique_ptr<Worker>> pool;
  for (int i = 0; i < workers; ++i) pool.push_back(std::make_unique<Worker>(avatar));
  std::atomic<size_t> next{0};
  const auto t0 = Clock::now();
  std::vector<std::thread> threads;
  for (int i = 0; i < workers; ++i)
    threads.emplace_back([&, i] {
      for (size_t k; (k = next.fetch_add(1)) < frames.size();)
        TraceFrame(*pool[i], cam, ro.width, ro.height, frames[k]);
    });
  for (std::thread& t : threads) t.join();
  BareKernelResult r;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.frames = static_cast<long>(frames.size());
  for (const auto& w : pool) {
    r.refit_ms += w->refit_ms / std::max<long>(1, r.frames);
    r.trace_ms += w->trace_ms / std::max<long>(1, r.frames);
    r.checksum += w->sum;
  }
  return r;
}

}  // namespace ae
