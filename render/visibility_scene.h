// Which points the render camera sees on a deforming mesh, without a
// renderer: the oracle's visibility (landmarks/oracle.h) at the cost of a
// refit of only the part of the mesh that can move.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/avatar.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace ae {

// The avatar's triangles in two Embree geometries of one two-level scene:
// the triangles with a vertex flagged in `moving` (Decoder::MovingVertices),
// refit on every Update, and the others, built once at their rest positions.
// Visible() casts Renderer::Visible's rays (render/occlusion_rays.h): an
// occlusion ray asks whether any triangle is hit, and each triangle is tested
// with the same leaf intersector as in the Renderer's one-geometry scene, so
// the answers equal Renderer::Visible's on the same frame
// (tests/render/visibility_scene_test.cpp checks it on moving frames of every
// built-in avatar). Not thread-safe; one per worker.
class VisibilityScene {
 public:
  // `avatar` must outlive the scene; `moving` has one flag per vertex. The
  // camera is the Renderer's for `options` (width, height; embree_isa picks
  // the kernels). Throws ae::Error(kInput) on a flag count that is not the
  // vertex count, ae::Error(kUsage) on invalid options.
  VisibilityScene(const Avatar& avatar, const std::vector<uint8_t>& moving,
                  const RenderOptions& options);
  ~VisibilityScene();
  VisibilityScene(const VisibilityScene&) = delete;
  VisibilityScene& operator=(const VisibilityScene&) = delete;

  // Refits the moving part to a frame's positions (metres, the avatar's
  // vertex order). Vertices not flagged moving must be at their rest
  // positions, which the Decoder guarantees. Throws ae::Error(kInput) on a
  // size mismatch.
  void Update(const std::vector<glm::vec3>& positions);

  // As Renderer::Visible, against the last Update (the rest mesh before one).
  std::vector<uint8_t> Visible(const std::vector<glm::vec3>& points, float epsilon = 5e-4f) const;

  const CameraModel& camera() const;
  double last_update_ms() const;  // vertex gather + commit (the refit)
  size_t moving_triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ae
