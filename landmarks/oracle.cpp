#include "landmarks/oracle.h"

#include <cmath>
#include <limits>

#include "decoder/error.h"

namespace ae {
namespace {

// Moller-Trumbore; returns the ray parameter of a hit in (t_min, t_max), or
// +inf.
float RayTriangle(const glm::vec3& o, const glm::vec3& d, const glm::vec3& a, const glm::vec3& b,
                  const glm::vec3& c, float t_min, float t_max) {
  const glm::vec3 e1 = b - a, e2 = c - a;
  const glm::vec3 p = glm::cross(d, e2);
  const float det = glm::dot(e1, p);
  if (std::fabs(det) < 1e-20f) return std::numeric_limits<float>::infinity();
  const float inv = 1.0f / det;
  const glm::vec3 s = o - a;
  const float u = glm::dot(s, p) * inv;
  if (u < 0.0f || u > 1.0f) return std::numeric_limits<float>::infinity();
  const glm::vec3 q = glm::cross(s, e1);
  const float v = glm::dot(d, q) * inv;
  if (v < 0.0f || u + v > 1.0f) return std::numeric_limits<float>::infinity();
  const float t = glm::dot(e2, q) * inv;
  return (t > t_min && t < t_max) ? t : std::numeric_limits<float>::infinity();
}

bool OccludedExact(const Avatar& avatar, const Frame& frame, const glm::vec3& origin,
                   const glm::vec3& target, uint32_t own_triangle) {
  const glm::vec3 delta = target - origin;
  const float dist = glm::length(delta);
  const glm::vec3 dir = delta / dist;
  // Hits within 0.5 mm of the point are the point's own surface (or a
  // neighbour sharing its edge), not an occluder.
  const float t_max = dist - 5e-4f;
  const int n = avatar.triangle_count();
  for (int k = 0; k < n; ++k) {
    if (static_cast<uint32_t>(k) == own_triangle) continue;
    const uint32_t* idx = &avatar.indices[3 * static_cast<size_t>(k)];
    if (RayTriangle(origin, dir, frame.positions[idx[0]], frame.positions[idx[1]],
                    frame.positions[idx[2]], 0.0f, t_max) < t_max)
      return true;
  }
  return false;
}

}  // namespace

std::vector<glm::vec3> AnchorPositions(const Avatar& avatar, const Frame& frame) {
  std::vector<glm::vec3> out(avatar.landmarks.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const LandmarkAnchor& a = avatar.landmarks[i];
    if (a.triangle >= static_cast<uint32_t>(avatar.triangle_count()))
      throw InputError(avatar.source + ": landmarks[" + std::to_string(i) +
                       "].triangle = " + std::to_string(a.triangle) + ": mesh has " +
                       std::to_string(avatar.triangle_count()) + " triangles");
    const uint32_t* idx = &avatar.indices[3 * static_cast<size_t>(a.triangle)];
    out[i] = a.barycentric.x * frame.positions[idx[0]] + a.barycentric.y * frame.positions[idx[1]] +
             a.barycentric.z * frame.positions[idx[2]];
  }
  return out;
}

void ProjectOracle(const Avatar& avatar, const Frame& frame, const CameraModel& camera,
                   const Image* image, const OracleOptions& options, float* xy,
                   uint8_t* visibility) {
  if (frame.positions.size() != avatar.positions.size())
    throw InputError(avatar.source + ": frame has " + std::to_string(frame.positions.size()) +
                     " vertices, avatar " + std::to_string(avatar.positions.size()));
  const bool use_aov = image && !options.exact_occlusion;
  if (use_aov && (image->width != camera.width() || image->height != camera.height() ||
                  image->depth.size() != image->pixel_count() ||
                  image->prim_id.size() != image->pixel_count()))
    throw InputError("oracle visibility: image " + std::to_string(image->width) + "x" +
                     std::to_string(image->height) +
                     " needs depth and prim_id AOVs at the camera size " +
                     std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
  const std::vector<glm::vec3> world = AnchorPositions(avatar, frame);
  const int w = camera.width(), h = camera.height();
  for (size_t i = 0; i < world.size(); ++i) {
    glm::vec2 px;
    float depth = 0;
    if (!camera.Project(world[i], &px, &depth)) {
      xy[2 * i] = xy[2 * i + 1] = std::numeric_limits<float>::quiet_NaN();
      visibility[i] = 0;
      continue;
    }
    xy[2 * i] = px.x;
    xy[2 * i + 1] = px.y;
    bool vis = px.x >= 0 && px.y >= 0 && px.x < w && px.y < h;
    if (vis && options.exact_occlusion) {
      vis =
          !OccludedExact(avatar, frame, camera.position(), world[i], avatar.landmarks[i].triangle);
    } else if (vis && use_aov) {
      const int cx = static_cast<int>(px.x), cy = static_cast<int>(px.y);
      bool seen = false;
      const int rad = options.aov_radius;
      for (int dy = -rad; dy <= rad && !seen; ++dy)
        for (int dx = -rad; dx <= rad && !seen; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const size_t p = static_cast<size_t>(y) * w + x;
          seen = image->prim_id[p] == avatar.landmarks[i].triangle ||
                 image->depth[p] >= depth - options.depth_tolerance;
        }
      vis = seen;
    }
    visibility[i] = vis ? 1 : 0;
  }
}

void ProjectOracle(const Avatar& avatar, const Frame& frame, const Renderer& renderer, float* xy,
                   uint8_t* visibility) {
  ProjectOracle(avatar, frame, renderer.camera(), nullptr, OracleOptions{}, xy, visibility);
  const std::vector<uint8_t> unoccluded = renderer.Visible(AnchorPositions(avatar, frame));
  for (size_t i = 0; i < unoccluded.size(); ++i) visibility[i] &= unoccluded[i];
}

void ProjectOracle(const Avatar& avatar, const Frame& frame, const VisibilityScene& scene,
                   float* xy, uint8_t* visibility) {
  ProjectOracle(avatar, frame, scene.camera(), nullptr, OracleOptions{}, xy, visibility);
  const std::vector<uint8_t> unoccluded = scene.Visible(AnchorPositions(avatar, frame));
  for (size_t i = 0; i < unoccluded.size(); ++i) visibility[i] &= unoccluded[i];
}

}  // namespace ae
