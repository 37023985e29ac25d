#include "pipeline/jobs/avatar_info.h"
#include "pipeline/scoring/model_provenance.h"

#include "decoder/coefficient_file.h"
#include "decoder/error.h"
#include "landmarks/anchors.h"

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

std::string DescribeNeuralModel(const NeuralModel& m) {
  std::ostringstream o;
  const OnnxModelInfo& x = m.onnx;
  o << "  latent code of " << m.coefficient_count << " values, input \"" << m.coefficients_input
    << "\"\n";
  o << "neural decoder " << m.decoder_path << "\n";
  char line[200];
  std::snprintf(line, sizeof(line), "  %.2f MB, %lld parameters, %lld nodes, opset %lld, IR %lld",
                x.file_bytes / 1e6, static_cast<long long>(x.parameters),
                static_cast<long long>(x.nodes), static_cast<long long>(x.default_opset()),
                static_cast<long long>(x.ir_version));
  o << line << (x.producer.empty() ? "" : ", made by " + x.producer) << "\n";
  o << "  template " << m.template_path << ", batch " << m.batch
    << (m.lip_contact ? ", lip contact after decoding" : "") << "\n";
  std::string ops;
  for (const auto& [op, count] : x.operators)
    ops += (ops.empty() ? "" : " ") + op + (count > 1 ? "x" + std::to_string(count) : "");
  o << "  operators " << ops << "\n";
  auto role = [&](const std::string& name) -> std::string {
    if (name == m.coefficients_input) return "coefficients";
    if (name == m.view_input) return "view direction";
    if (name == m.vertices_output)
      return std::string("vertex ") + (m.offsets ? "offsets" : "positions") + ", " +
             (m.unit == 1.0    ? "m"
              : m.unit == 0.01 ? "cm"
                               : "mm") +
             (m.matrix_is_identity ? "" : ", own frame (matrix)");
    if (name == m.normals_output) return "normals";
    for (const NeuralTextureOutput& t : m.textures)
      if (name == t.name)
        return "texture " + std::to_string(t.texture) + " " + (t.nchw ? "NCHW" : "NHWC") +
               ", range [" + FormatNumber(t.range_lo) + ", " + FormatNumber(t.range_hi) + "] " +
               (t.srgb ? "sRGB" : "linear") + ", rect " + std::to_string(t.width) + "x" +
               std::to_string(t.height) + " at (" + std::to_string(t.x0) + ", " +
               std::to_string(t.y0) + ")";
    return "not used";
  };
  for (const OnnxTensorInfo& t : x.inputs)
    o << "  input  " << t.name << " " << t.element_type << " " << t.ShapeText() << ": "
      << role(t.name) << "\n";
  for (const OnnxTensorInfo& t : x.outputs)
    o << "  output " << t.name << " " << t.element_type << " " << t.ShapeText() << ": "
      << role(t.name) << "\n";
  return o.str();
}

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
  if (a.coefficient_kind == CoefficientKind::kNeural && a.neural)
    o << DescribeNeuralModel(*a.neural);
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

  // The anchors score would use (landmarks/anchors.h: a sidecar beside the
  // file, else the glTF extras), with their scheme and where they come from.
  std::vector<LandmarkAnchor> anchors = a.landmarks;
  std::string from;
  try {
    if (!a.source.empty()) {
      const AvatarLandmarks lm = ResolveAvatarLandmarks(a.source, a, {});
      anchors = lm.anchors;
      from = " (scheme " + lm.scheme.name + ", " +
             (lm.anchors_path.empty() ? std::string("glTF extras") : lm.anchors_path) + ")";
    }
  } catch (const Error& e) {
    from = " (" + std::string(e.what()) + ")";
  }
  std::map<std::string, int> regions;
  for (const LandmarkAnchor& l : anchors) regions[l.region]++;
  o << "landmarks    " << anchors.size() << from << "\n";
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
