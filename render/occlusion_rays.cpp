#include "render/occlusion_rays.h"

namespace ae {

std::vector<uint8_t> VisibleFromCamera(RTCScene scene, const CameraModel& camera,
                                       const std::vector<glm::vec3>& points, float epsilon) {
  std::vector<uint8_t> visible(points.size(), 0);
  const glm::vec3 origin = camera.position();
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  for (size_t i = 0; i < points.size(); ++i) {
    glm::vec2 pixel;
    if (!camera.Project(points[i], &pixel)) continue;
    const glm::vec3 d = points[i] - origin;
    const float length = glm::length(d);
    if (!(length > epsilon)) continue;
    RTCRay ray;
    ray.org_x = origin.x;
    ray.org_y = origin.y;
    ray.org_z = origin.z;
    ray.dir_x = d.x / length;
    ray.dir_y = d.y / length;
    ray.dir_z = d.z / length;
    ray.tnear = 0.0f;
    ray.tfar = length - epsilon;
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene, &ictx, &ray);
    // Embree sets tfar to -inf when the ray is occluded.
    visible[i] = ray.tfar >= 0.0f ? 1 : 0;
  }
  return visible;
}

}  // namespace ae
