// Module-private (render/*.cpp only): the occlusion rays behind
// Renderer::Visible and VisibilityScene::Visible, one function so that both
// ask Embree the same question bit for bit.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "render/camera.h"

namespace ae {

// For each world point, 1 when an Embree occlusion ray from the camera centre
// towards it hits nothing in [0, distance - epsilon] (metres), else 0.
// Points behind the camera, and points within epsilon of it, are 0.
std::vector<uint8_t> VisibleFromCamera(RTCScene scene, const CameraModel& camera,
                                       const std::vector<glm::vec3>& points, float epsilon);

}  // namespace ae
