// The oracle: the avatar's landmark anchors on a decoded frame, projected
// through the render camera. Exact up to float rounding; no image needed for
// positions.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/avatar.h"
#include "decoder/frame.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/visibility_scene.h"

namespace ae {

// World positions (metres) of every anchor on `frame`: the barycentric mix of
// its triangle's three vertices.
std::vector<glm::vec3> AnchorPositions(const Avatar& avatar, const Frame& frame);

struct OracleOptions {
  // Occlusion test against the render's AOVs (depth + prim_id of `image`):
  // a landmark is occluded when, at its pixel (and the 8 around it with
  // aov_radius 1), no sample
  // sees its triangle and every sample's depth is nearer than the landmark's
  // by more than `depth_tolerance` metres. This is the interim visibility until
  // the renderer offers an exact per-point ray cast.
  float depth_tolerance = 0.003f;
  // Neighbourhood of the AOV test: 0 = the landmark's pixel only, 1 = 3x3.
  int aov_radius = 0;
  // Exact visibility by a brute-force ray cast from the camera to each point
  // against every triangle of the frame (O(L x triangles), ~0.1 s per frame):
  // for tests and for checking the AOV test. Ignores `image`.
  bool exact_occlusion = false;
};

// Projects the anchors of one frame. `xy` receives L (x, y) pixel pairs
// (render/image.h coordinates), `visibility` L flags: 1 when the point is in
// front of the camera, inside the image and not occluded. With `image`
// (AOVs of this very frame, same size as the camera) the occlusion test above
// is applied; without it (and without exact_occlusion) only front/inside is
// checked. Points behind the camera get NaN positions.
void ProjectOracle(const Avatar& avatar, const Frame& frame, const CameraModel& camera,
                   const Image* image, const OracleOptions& options, float* xy,
                   uint8_t* visibility);

// The oracle as the pipeline uses it: projection as above, visibility by one
// Embree occlusion ray per landmark (Renderer::Visible) against the frame
// `renderer` last rendered, which must be `frame`.
void ProjectOracle(const Avatar& avatar, const Frame& frame, const Renderer& renderer, float* xy,
                   uint8_t* visibility);

// The same, with visibility from a VisibilityScene last updated to `frame`:
// the same points and flags as with a Renderer of the same options.
void ProjectOracle(const Avatar& avatar, const Frame& frame, const VisibilityScene& scene,
                   float* xy, uint8_t* visibility);

}  // namespace ae
