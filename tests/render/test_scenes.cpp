#include "tests/render/test_scenes.h"

#include <cmath>

namespace ae::test {

void AddSphere(Avatar* avatar, const glm::vec3& centre, float radius, int segments, int rings,
               uint32_t object, uint32_t material) {
  const uint32_t base = static_cast<uint32_t>(avatar->positions.size());
  const double pi = 3.14159265358979323846;
  // Vertex grid (rings + 1) x (segments + 1); the seam column is duplicated
  // so UVs are continuous.
  for (int r = 0; r <= rings; ++r) {
    const double theta = pi * r / rings;  // from +Y
    for (int s = 0; s <= segments; ++s) {
      const double phi = 2.0 * pi * s / segments;
      const glm::vec3 n(static_cast<float>(std::sin(theta) * std::cos(phi)),
                        static_cast<float>(std::cos(theta)),
                        static_cast<float>(-std::sin(theta) * std::sin(phi)));
      avatar->positions.push_back(centre + radius * n);
      avatar->normals.push_back(n);
      avatar->uvs.push_back(
          glm::vec2(static_cast<float>(s) / segments, static_cast<float>(r) / rings));
    }
  }
  const int row = segments + 1;
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = base + r * row + s, b = a + 1, c = a + row, d = c + 1;
      // Counter-clockwise seen from outside.
      if (r != 0) {
        avatar->indices.insert(avatar->indices.end(), {a, c, b});
        avatar->triangle_material.push_back(material);
        avatar->triangle_object.push_back(object);
      }
      if (r != rings - 1) {
        avatar->indices.insert(avatar->indices.end(), {b, c, d});
        avatar->triangle_material.push_back(material);
        avatar->triangle_object.push_back(object);
      }
    }
  }
  if (avatar->materials.size() <= material) avatar->materials.resize(material + 1);
}

void AddQuad(Avatar* avatar, float x0, float y0, float x1, float y1, float z, uint32_t object,
             uint32_t material, float u0, float v0, float u1, float v1) {
  const uint32_t base = static_cast<uint32_t>(avatar->positions.size());
  const glm::vec3 n(0, 0, 1);
  avatar->positions.insert(avatar->positions.end(),
                           {{x0, y1, z}, {x1, y1, z}, {x0, y0, z}, {x1, y0, z}});
  avatar->normals.insert(avatar->normals.end(), {n, n, n, n});
  avatar->uvs.insert(avatar->uvs.end(), {{u0, v0}, {u1, v0}, {u0, v1}, {u1, v1}});
  avatar->indices.insert(avatar->indices.end(),
                         {base, base + 2, base + 1, base + 1, base + 2, base + 3});
  for (int k = 0; k < 2; ++k) {
    avatar->triangle_material.push_back(material);
    avatar->triangle_object.push_back(object);
  }
  if (avatar->materials.size() <= material) avatar->materials.resize(material + 1);
}

Camera LookAt(const glm::vec3& eye, const glm::vec3& target, float yfov, int width, int height) {
  const glm::vec3 back = glm::normalize(eye - target);  // camera +Z
  const glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), back));
  const glm::vec3 up = glm::cross(back, right);
  Camera camera;
  camera.camera_to_world =
      glm::mat4(glm::vec4(right, 0), glm::vec4(up, 0), glm::vec4(back, 0), glm::vec4(eye, 1));
  camera.yfov = yfov;
  camera.width = width;
  camera.height = height;
  return camera;
}

Texture Checker(int size, int cells, const glm::vec3& a, const glm::vec3& b) {
  Texture t;
  t.width = t.height = size;
  t.channels = 3;
  t.name = "checker";
  t.data.resize(static_cast<size_t>(size) * size * 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const bool odd = ((x * cells / size) + (y * cells / size)) % 2 == 1;
      const glm::vec3 c = odd ? b : a;
      for (int k = 0; k < 3; ++k) t.data[(static_cast<size_t>(y) * size + x) * 3 + k] = c[k];
    }
  return t;
}

Frame RestFrame(const Avatar& avatar) {
  Frame frame;
  frame.positions = avatar.positions;
  frame.normals = avatar.normals;
  return frame;
}

}  // namespace ae::test
