#include "decoder/template_mesh.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include <nlohmann/json.hpp>

#include "decoder/coefficient_file.h"
#include "decoder/error.h"
#include "decoder/input_limits.h"
#include "decoder/obj_reader.h"
#include "decoder/ply_reader.h"
#include "decoder/vertex_normals.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The descriptor's fields, defaults as documented in template_mesh.h.
struct Descriptor {
  std::string path;  // empty = none read
  double scale = 1.0;
  glm::dvec3 up{0, 1, 0}, front{0, 0, 1};
  bool has_camera = false;
  bool camera_matrix = false;
  glm::dmat4 matrix{1.0};
  glm::dvec3 position{0.0}, target{0.0};
  double yfov = 0;  // radians; 0 = the framing rule's
  double znear = 0, zfar = 0;
  glm::vec3 albedo{0.5f};
};

class DescriptorParser {
 public:
  DescriptorParser(const std::string& path, const std::string& text) : path_(path) {
    try {
      j_ = json::parse(text);
    } catch (const json::exception& e) {
      std::string m = e.what();
      std::replace(m.begin(), m.end(), '\n', ' ');
      throw InputError(path + ": JSON parse error: " + m);
    }
  }

  Descriptor Parse() {
    Descriptor d;
    d.path = path_;
    if (!j_.is_object()) Fail("(root)", j_, "expected an object");
    for (const auto& [key, value] : j_.items()) {
      if (key == "schema") {
        if (value != "avatar-eval/template")
          Fail("schema", value, "expected \"avatar-eval/template\"");
      } else if (key == "version") {
        if (!value.is_number_integer() || value.get<long>() != 1)
          Fail("version", value, "expected 1");
      } else if (key == "unit") {
        const std::string u = value.is_string() ? value.get<std::string>() : "";
        if (u == "m")
          d.scale = 1.0;
        else if (u == "cm")
          d.scale = 0.01;
        else if (u == "mm")
          d.scale = 0.001;
        else
          Fail("unit", value, "expected \"m\", \"cm\" or \"mm\"");
      } else if (key == "up") {
        d.up = Direction("up", value);
      } else if (key == "front") {
        d.front = Direction("front", value);
      } else if (key == "camera") {
        ParseCamera(value, &d);
      } else if (key == "albedo") {
        const glm::dvec3 a = Vec3("albedo", value);
        for (int c = 0; c < 3; ++c)
          if (!(a[c] >= 0.0 && a[c] <= 1.0))
            Fail("albedo[" + std::to_string(c) + "]", value[c], "must be in [0, 1]");
        d.albedo = glm::vec3(a);
      } else {
        Fail(key, value, "unknown field (known: schema, version, unit, up, front, camera, albedo)");
      }
    }
    if (std::abs(glm::dot(d.up, d.front)) > 1e-3)
      Fail("front", j_.contains("front") ? j_["front"] : json::array({0, 0, 1}),
           "not perpendicular to up (|cos| " + FormatNumber(std::abs(glm::dot(d.up, d.front))) +
               " > 1e-3)");
    return d;
  }

 private:
  [[noreturn]] void Fail(const std::string& field, const json& value, const std::string& rule) {
    throw InputError(path_ + ": " + field + " = " + value.dump() + ": " + rule);
  }

  double Number(const std::string& field, const json& v) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) Fail(field, v, "expected a number");
    return v.get<double>();
  }

  glm::dvec3 Vec3(const std::string& field, const json& v) {
    if (!v.is_array() || v.size() != 3) Fail(field, v, "expected 3 numbers");
    return {Number(field + "[0]", v[0]), Number(field + "[1]", v[1]), Number(field + "[2]", v[2])};
  }

  glm::dvec3 Direction(const std::string& field, const json& v) {
    const glm::dvec3 d = Vec3(field, v);
    if (!(glm::length(d) > 0)) Fail(field, v, "a zero vector has no direction");
    return glm::normalize(d);
  }

  void ParseCamera(const json& c, Descriptor* d) {
    if (!c.is_object()) Fail("camera", c, "expected an object");
    d->has_camera = true;
    bool pos = false, tgt = false;
    for (const auto& [key, value] : c.items()) {
      const std::string f = "camera." + key;
      if (key == "position") {
        d->position = Vec3(f, value);
        pos = true;
      } else if (key == "target") {
        d->target = Vec3(f, value);
        tgt = true;
      } else if (key == "matrix") {
        if (!value.is_array() || value.size() != 16) Fail(f, value, "expected 16 numbers");
        for (int k = 0; k < 16; ++k)
          d->matrix[k / 4][k % 4] = Number(f + "[" + std::to_string(k) + "]", value[k]);
        d->camera_matrix = true;
      } else if (key == "yfov_deg" || key == "yfov") {
        const double y = Number(f, value) * (key == "yfov" ? 1.0 : M_PI / 180.0);
        if (!(y > 0 && y < M_PI)) Fail(f, value, "must be in (0, 180) degrees");
        if (d->yfov > 0) Fail(f, value, "give one of yfov_deg and yfov");
        d->yfov = y;
      } else if (key == "znear" || key == "zfar") {
        const double z = Number(f, value);
        if (!(z > 0)) Fail(f, value, "must be > 0");
        (key == "znear" ? d->znear : d->zfar) = z;
      } else {
        Fail(f, value,
             "unknown field (known: position, target, matrix, yfov_deg, yfov, znear, zfar)");
      }
    }
    if (d->camera_matrix && (pos || tgt))
      Fail("camera", c, "give either matrix or position and target");
    if (!d->camera_matrix && !(pos && tgt))
      Fail("camera", c, "needs position and target (or matrix)");
    if (!d->camera_matrix && !(glm::length(d->target - d->position) > 0))
      Fail("camera.target", c["target"], "equals camera.position");
    if (d->znear > 0 && d->zfar > 0 && !(d->zfar > d->znear))
      Fail("camera.zfar", c["zfar"], "must be > camera.znear");
  }

  std::string path_;
  json j_;
};

Descriptor ReadDescriptor(const std::string& source, const TemplateOptions& o) {
  std::string path = o.descriptor;
  if (path.empty()) {
    const fs::path p(source);
    const fs::path beside = p.parent_path() / (p.stem().string() + ".avatar.json");
    std::error_code ec;
    if (!fs::is_regular_file(beside, ec)) return Descriptor{};
    path = beside.string();
  }
  CheckInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the avatar descriptor: " + std::strerror(errno));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return DescriptorParser(path, text).Parse();
}

// The built-ins' lights (assets/generator/avatar_builder.cpp): a soft key from
// above the camera's left and a fill from the right, directional.
std::vector<Light> DefaultLights() {
  Light key;
  key.direction = glm::normalize(glm::vec3(0.30f, -0.38f, -0.87f));
  key.intensity = 0.62f;
  key.color = {1.0f, 0.97f, 0.93f};
  Light fill;
  fill.direction = glm::normalize(glm::vec3(-0.50f, -0.10f, -0.86f));
  fill.intensity = 0.26f;
  fill.color = {0.93f, 0.96f, 1.0f};
  return {key, fill};
}

// camera_to_world for an eye looking at `target` with +Y up (as the
// built-ins' camera is made).
glm::dmat4 LookAt(const glm::dvec3& eye, const glm::dvec3& target) {
  const glm::dvec3 f = glm::normalize(target - eye);
  glm::dvec3 r = glm::cross(f, glm::dvec3(0, 1, 0));
  if (!(glm::length(r) > 1e-9)) r = glm::cross(f, glm::dvec3(0, 0, -1));  // looking along Y
  r = glm::normalize(r);
  const glm::dvec3 u = glm::cross(r, f);
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(r, 0);
  m[1] = glm::dvec4(u, 0);
  m[2] = glm::dvec4(-f, 0);
  m[3] = glm::dvec4(eye, 1);
  return m;
}

}  // namespace

bool IsTemplateMeshPath(const std::string& path) {
  const std::string ext = Lower(fs::path(path).extension().string());
  return ext == ".obj" || ext == ".ply";
}

Avatar TemplateAvatarFromMesh(const PolygonMesh& mesh, const std::string& source,
                              const TemplateOptions& options) {
  const Descriptor d = ReadDescriptor(source, options);
  const size_t v_count = mesh.vertex_count();
  if (v_count == 0) throw InputError(source + ": template has no vertices");
  if (mesh.face_count() == 0)
    throw InputError(source + ": template has " + std::to_string(v_count) +
                     " vertices but no faces (a point cloud cannot be rendered)");

  Avatar a;
  a.source = source;
  a.coefficient_kind = CoefficientKind::kPositions;
  // Rotation rows: the template's right, up, front become world X, Y, Z.
  const glm::dvec3 up = d.up;
  const glm::dvec3 front = glm::normalize(d.front - glm::dot(d.front, up) * up);
  const glm::dvec3 right = glm::cross(up, front);
  const glm::dmat3 rotation = glm::transpose(glm::dmat3(right, up, front));
  const glm::dmat3 to_world = d.scale * rotation;
  a.template_to_world = glm::mat3(to_world);
  a.template_to_world_is_identity = to_world == glm::dmat3(1.0);

  a.positions.resize(v_count);
  a.template_coefficients.resize(3 * v_count);
  a.coefficient_names.reserve(3 * v_count);
  for (size_t v = 0; v < v_count; ++v) {
    glm::vec3 p;
    for (int k = 0; k < 3; ++k) {
      const double x = mesh.positions[3 * v + k];
      if (!std::isfinite(x) || std::abs(x) > std::numeric_limits<float>::max())
        throw InputError(source + ": vertex " + std::to_string(v) + ", coordinate " + "xyz"[k] +
                         ": value " + FormatNumber(x) + " is not a finite float");
      p[k] = static_cast<float>(x);
      a.template_coefficients[3 * v + k] = p[k];
      a.coefficient_names.push_back("v" + std::to_string(v) + "." + "xyz"[k]);
    }
    a.positions[v] = a.template_to_world_is_identity ? p : a.template_to_world * p;
  }

  for (size_t f = 0; f < mesh.face_count(); ++f) {
    const uint32_t b = mesh.face_start[f], e = mesh.face_start[f + 1];
    if (e - b < 3)
      throw InputError(source + ": face " + std::to_string(f) + ": " + std::to_string(e - b) +
                       " vertices, at least 3 needed");
    for (uint32_t k = b + 1; k + 1 < e; ++k) {
      a.indices.insert(a.indices.end(),
                       {mesh.face_vertices[b], mesh.face_vertices[k], mesh.face_vertices[k + 1]});
    }
  }
  AreaWeightedNormals(a.positions, a.indices, {}, &a.normals);
  a.uvs.assign(v_count, glm::vec2(0.0f));
  Material m;
  m.name = "default";
  m.base_color_factor = glm::vec4(d.albedo, 1.0f);
  m.roughness = 0.6f;
  m.metallic = 0.0f;
  a.materials = {m};
  a.triangle_material.assign(a.triangle_count(), 0);
  a.triangle_object.assign(a.triangle_count(), 0);
  a.lights = DefaultLights();

  Camera cam;
  if (d.has_camera) {
    // position/target looked at in the world frame, whose +Y is the
    // template's up; a matrix is carried into it as a whole.
    const glm::dmat4 m4 =
        d.camera_matrix
            ? (a.template_to_world_is_identity ? d.matrix : glm::dmat4(to_world) * d.matrix)
            : LookAt(to_world * d.position, to_world * d.target);
    cam.camera_to_world = glm::mat4(m4);
  }
  // The framing rule (template_mesh.h) on the world bounding box.
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (const glm::vec3& p : a.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  const double h = hi.y - lo.y, depth = hi.z - lo.z;
  const double yfov = d.yfov > 0 ? d.yfov : 0.3711672746622055;
  const double distance = 0.297 * h / std::tan(yfov / 2);
  if (!d.has_camera) {
    if (!(h > 0))
      throw InputError(source + ": bounding box height " + FormatNumber(h) +
                       " m: the template is flat along up, no camera can frame it (give "
                       "camera in the descriptor)");
    const glm::dvec3 target(0.5 * (lo.x + hi.x), hi.y - 0.42 * h, hi.z - 0.29 * depth);
    cam.camera_to_world = glm::mat4(LookAt(target + glm::dvec3(0, 0, distance), target));
  }
  cam.yfov = static_cast<float>(yfov);
  cam.znear = static_cast<float>(d.znear > 0 ? d.znear * d.scale
                                 : h > 0     ? 0.09 * distance
                                             : cam.znear);
  cam.zfar = static_cast<float>(d.zfar > 0 ? d.zfar * d.scale : h > 0 ? 18 * distance : cam.zfar);
  a.camera = cam;
  return a;
}

Avatar LoadTemplateAvatar(const std::string& path, const TemplateOptions& options) {
  const std::string ext = Lower(fs::path(path).extension().string());
  if (ext == ".obj") return TemplateAvatarFromMesh(ReadObjMesh(path), path, options);
  if (ext == ".ply") return TemplateAvatarFromMesh(ReadPlyMesh(path), path, options);
  throw InputError(path + ": template mesh extension '" + ext + "': expected .obj or .ply");
}

}  // namespace ae
