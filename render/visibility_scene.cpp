#include "render/visibility_scene.h"

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <string>

#include "decoder/error.h"
#include "render/embree_device.h"
#include "render/occlusion_rays.h"

namespace ae {

struct VisibilityScene::Impl {
  Impl(const Avatar& a, const RenderOptions& o)
      : avatar(a),
        camera(a.camera ? *a.camera : DefaultCamera(a, o.width, o.height), o.width, o.height),
        arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic) {}
  // The device (a member) is released after the scene and geometries.
  ~Impl() {
    for (RTCGeometry g : {moving_geometry, rest_geometry})
      if (g) rtcReleaseGeometry(g);
    if (scene) rtcReleaseScene(scene);
  }

  void CheckEmbree(const char* what) { device->Check(std::string("visibility scene: ") + what); }

  // A triangle geometry over `vertices` (3 floats each, plus the pad Embree's
  // 16-byte loads need) with local indices; REFIT as in the Renderer, so its
  // leaves are the Renderer's kind.
  RTCGeometry Geometry(const std::vector<float>& vertices, const std::vector<uint32_t>& indices) {
    RTCGeometry g = rtcNewGeometry(device->get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_REFIT);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices.data(), 0,
                               3 * sizeof(float), (vertices.size() - 1) / 3);
    void* ib = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                       3 * sizeof(uint32_t), indices.size() / 3);
    CheckEmbree("creating a triangle geometry");
    std::memcpy(ib, indices.data(), indices.size() * sizeof(uint32_t));
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    return g;
  }

  const Avatar& avatar;
  CameraModel camera;
  tbb::task_arena arena;
  std::unique_ptr<EmbreeDevice> device;
  RTCScene scene = nullptr;
  RTCGeometry moving_geometry = nullptr, rest_geometry = nullptr;
  // The moving geometry's vertices (the avatar's index of each) and their
  // positions; the rest geometry's positions, never changed.
  std::vector<uint32_t> moving_source;
  std::vector<float> moving_vertices, rest_vertices;
  size_t moving_triangles = 0;
  double update_ms = 0;
};

VisibilityScene::VisibilityScene(const Avatar& avatar, const std::vector<uint8_t>& moving,
                                 const RenderOptions& options) {
  if (std::string p = options.Validate(); !p.empty()) throw UsageError(p);
  const size_t nv = avatar.positions.size(), nt = avatar.indices.size() / 3;
  if (moving.size() != nv)
    throw InputError(avatar.source + ": visibility scene: " + std::to_string(moving.size()) +
                     " moving-vertex flags for " + std::to_string(nv) + " vertices");
  for (size_t i = 0; i < avatar.indices.size(); ++i)
    if (avatar.indices[i] >= nv)
      throw InputError(avatar.source + ": indices[" + std::to_string(i) +
                       "] = " + std::to_string(avatar.indices[i]) + ": >= vertex count " +
                       std::to_string(nv));
  impl_ = std::make_unique<Impl>(avatar, options);
  Impl& im = *impl_;

  // Split the triangles, in order, renumbering each part's vertices in order
  // of first use.
  std::vector<uint32_t> local_moving(nv, UINT32_MAX), local_rest(nv, UINT32_MAX);
  std::vector<uint32_t> moving_indices, rest_indices;
  std::vector<uint32_t> rest_source;
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t* v = &avatar.indices[3 * t];
    const bool moves = moving[v[0]] || moving[v[1]] || moving[v[2]];
    std::vector<uint32_t>& local = moves ? local_moving : local_rest;
    std::vector<uint32_t>& source = moves ? im.moving_source : rest_source;
    std::vector<uint32_t>& out = moves ? moving_indices : rest_indices;
    for (int k = 0; k < 3; ++k) {
      if (local[v[k]] == UINT32_MAX) {
        local[v[k]] = static_cast<uint32_t>(source.size());
        source.push_back(v[k]);
      }
      out.push_back(local[v[k]]);
    }
  }
  im.moving_triangles = moving_indices.size() / 3;
  auto gather = [&](const std::vector<uint32_t>& source, std::vector<float>* dst) {
    dst->assign(3 * source.size() + 1, 0.0f);
    for (size_t i = 0; i < source.size(); ++i)
      std::memcpy(dst->data() + 3 * i, &avatar.positions[source[i]], sizeof(glm::vec3));
  };
  gather(im.moving_source, &im.moving_vertices);
  gather(rest_source, &im.rest_vertices);

  im.device = std::make_unique<EmbreeDevice>(ResolvedEmbreeIsa(options));
  im.scene = rtcNewScene(im.device->get());
  // DYNAMIC + LOW: a two-level BVH, so a commit refits the geometries that
  // changed and rebuilds only the top level over (at most) two objects.
  rtcSetSceneFlags(im.scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(im.scene, RTC_BUILD_QUALITY_LOW);
  if (!moving_indices.empty()) im.moving_geometry = im.Geometry(im.moving_vertices, moving_indices);
  if (!rest_indices.empty()) im.rest_geometry = im.Geometry(im.rest_vertices, rest_indices);
  im.arena.execute([&] { rtcCommitScene(im.scene); });
  im.CheckEmbree("building the scene");
}

VisibilityScene::~VisibilityScene() = default;

void VisibilityScene::Update(const std::vector<glm::vec3>& positions) {
  Impl& im = *impl_;
  if (positions.size() != im.avatar.positions.size())
    throw InputError("frame: positions.size() = " + std::to_string(positions.size()) +
                     ": != avatar vertex count " + std::to_string(im.avatar.positions.size()));
  const auto t0 = std::chrono::steady_clock::now();
  if (im.moving_geometry) {
    float* dst = im.moving_vertices.data();
    for (size_t i = 0; i < im.moving_source.size(); ++i)
      std::memcpy(dst + 3 * i, &positions[im.moving_source[i]], sizeof(glm::vec3));
    rtcUpdateGeometryBuffer(im.moving_geometry, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(im.moving_geometry);
    im.arena.execute([&] { rtcCommitScene(im.scene); });
    im.CheckEmbree("refitting the scene");
  }
  im.update_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<uint8_t> VisibilityScene::Visible(const std::vector<glm::vec3>& points,
                                              float epsilon) const {
  return VisibleFromCamera(impl_->scene, impl_->camera, points, epsilon);
}

const CameraModel& VisibilityScene::camera() const { return impl_->camera; }
double VisibilityScene::last_update_ms() const { return impl_->update_ms; }
size_t VisibilityScene::moving_triangles() const { return impl_->moving_triangles; }

}  // namespace ae
