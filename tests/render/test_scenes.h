// In-memory avatars for the render tests (deterministic, no files).
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "decoder/avatar.h"
#include "decoder/frame.h"

namespace ae::test {

// A UV sphere (pole axis +Y): `segments` around, `rings` from pole to pole,
// 2 * segments * (rings - 1) triangles, outward unit normals, UVs (u around,
// v from the +Y pole). Material 0 (white), object `object`.
void AddSphere(Avatar* avatar, const glm::vec3& centre, float radius, int segments, int rings,
               uint32_t object = 0, uint32_t material = 0);

// An axis-aligned quad in the plane z = `z`, facing +Z, spanning
// [x0, x1] x [y0, y1]; UV (u0, v0) at the top-left corner (x0, y1) and
// (u1, v1) at the bottom-right (x1, y0) (glTF: v grows downwards). Two
// triangles, appended in order (top-left triangle first).
void AddQuad(Avatar* avatar, float x0, float y0, float x1, float y1, float z, uint32_t object = 0,
             uint32_t material = 0, float u0 = 0.0f, float v0 = 0.0f, float u1 = 1.0f,
             float v1 = 1.0f);

// A camera at `eye` looking at `target`, +Y up.
Camera LookAt(const glm::vec3& eye, const glm::vec3& target, float yfov, int width, int height);

// A `size` x `size` texel checker of two linear colours, `cells` x `cells`
// squares, 3 channels.
Texture Checker(int size, int cells, const glm::vec3& a, const glm::vec3& b);

// The avatar's rest pose as a frame (positions and normals copied).
Frame RestFrame(const Avatar& avatar);

// Pixel index helpers.
inline size_t PixelIndex(int width, int x, int y) { return static_cast<size_t>(y) * width + x; }

}  // namespace ae::test
