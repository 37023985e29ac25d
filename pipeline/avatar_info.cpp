#include "pipeline/avatar_info.h"
#include "pipeline/model_provenance.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

namespace ae {
namespace {

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), format, a, b, c);
  return buf;
}

const char* LightTypeName(Light::Type t) {
  switch (t) {
    case Light::Type::kDirectional:
      return "directional";
    case Light::Type::kPoint:
      return "point";
    case Light::Type::kSpot:
      return "spot";
  }
  return "?";
}

}  // namespace

std::string DescribeAvatar(const Avatar& a) {
  std::ostringstream o;
  o << "avatar       " << a.source << "\n";
  if (!a.source.empty())
    o << "content hash " << AvatarContentHash(a.source)
      << " (what a landmark model records it was trained for)\n";
  o << "vertices     " << a.vertex_count() << "\n";
  o << "triangles    " << a.triangle_count() << "\n";

  o << "materials    " << a.materials.size() << ":";
  for (const Material& m : a.materials) o << " " << (m.name.empty() ? "(unnamed)" : m.name);
  o << "\n";
  o << "textures     " << a.textures.size() << "\n";
  for (const Texture& t : a.textures)
    o << "  " << t.width << "x" << t.height << "x" << t.channels << "  " << t.name << "\n";

  o << "coefficients " << a.coefficient_count() << "\n";
  if (a.coefficient_kind == CoefficientKind::kPositions)
    o << "  vertex positions: x, y, z of each of " << a.vertex_count()
      << " vertices (template mesh)\n";
  for (int c = 0; c < a.coefficient_count() && a.coefficient_kind == CoefficientKind::kWeights;
       ++c) {
    char line[160];
    std::snprintf(line, sizeof(line), "  %3d  %-22s %6zu vertices", c,
                  a.coefficient_names[c].c_str(), a.targets[c].vertices.size());
    o << line << "\n";
  }

  o << "texture basis " << a.texture_basis.size() << " layers\n";
  for (const TextureBasisLayer& l : a.texture_basis)
    o << "  " << a.coefficient_names[l.coefficient] << "  texture " << l.texture << "  " << l.width
      << "x" << l.height << " at (" << l.x0 << ", " << l.y0 << ")\n";

  std::map<std::string, int> regions;
  for (const LandmarkAnchor& l : a.landmarks) regions[l.region]++;
  o << "landmarks    " << a.landmarks.size() << "\n";
  for (const auto& [region, count] : regions) o << "  " << region << "  " << count << "\n";

  if (a.camera) {
    const Camera& c = *a.camera;
    const glm::vec3 p(c.camera_to_world[3]);
    const glm::vec3 fwd = -glm::vec3(c.camera_to_world[2]);
    o << "camera       position (" << Fmt("%.4f, %.4f, %.4f", p.x, p.y, p.z) << ") m, looking ("
      << Fmt("%.3f, %.3f, %.3f", fwd.x, fwd.y, fwd.z) << "), yfov "
      << Fmt("%.2f", c.yfov * 180.0 / M_PI) << " deg, framed for " << c.width << "x" << c.height
      << "\n";
  } else {
    o << "camera       none (a default frontal camera frames the mesh)\n";
  }
  o << "lights       " << a.lights.size() << "\n";
  for (const Light& l : a.lights)
    o << "  " << LightTypeName(l.type) << "  intensity " << Fmt("%.3g", l.intensity) << "  colour ("
      << Fmt("%.2f, %.2f, %.2f", l.color.r, l.color.g, l.color.b) << ")\n";
  return o.str();
}

}  // namespace ae
