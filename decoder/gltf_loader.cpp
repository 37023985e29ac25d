#include "decoder/gltf_loader.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <unordered_map>
#include <utility>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "decoder/error.h"
#include "decoder/exr_header_check.h"
#include "decoder/gltf_draco.h"
#include "decoder/gltf_meshopt.h"
#include "decoder/input_limits.h"
#include "decoder/neural/neural_avatar.h"
#include "decoder/neural/neural_model.h"
#include "decoder/srgb.h"
#include "decoder/template_mesh.h"
#include "decoder/texture_basis.h"
#include "decoder/texture_transform.h"

namespace ae {
namespace {

using json = nlohmann::json;

// What the loader does with an extension named in extensionsUsed or
// extensionsRequired (glTF 2.0 section 3.12: a loader must refuse a file that
// requires what it does not support; "used" alone means the file can be read
// without it, but it may draw differently, so we say so).
enum class Support {
  kDecoded,   // read and applied
  kNoEffect,  // ignored: changes nothing the renderer draws
  kFallback,  // ignored: the file must carry a fallback, checked where it is used
  kWarn,      // ignored with a warning: the renderer draws something different
  kRefuse,    // an error even when only used: ignoring it would draw the wrong geometry
};

struct ExtensionRule {
  const char* name;
  Support support;
  const char* why;  // for kWarn and kRefuse messages
};

const char kNotShaded[] =
    "not rendered (the renderer shades base colour, roughness and metallic only)";

const ExtensionRule kExtensions[] = {
    {"KHR_mesh_quantization", Support::kDecoded, ""},
    {"KHR_lights_punctual", Support::kDecoded, ""},
    {"KHR_texture_transform", Support::kDecoded, ""},
    {"EXT_meshopt_compression", Support::kDecoded, ""},
    {"KHR_draco_mesh_compression", Support::kDecoded, ""},
    {"KHR_xmp_json_ld", Support::kNoEffect, ""},
    {"KHR_xmp", Support::kNoEffect, ""},
    {"KHR_animation_pointer", Support::kNoEffect, ""},   // animations are not read
    {"KHR_materials_variants", Support::kNoEffect, ""},  // primitive.material is the default
    {"KHR_texture_basisu", Support::kFallback, ""},
    {"EXT_texture_webp", Support::kFallback, ""},
    {"EXT_texture_avif", Support::kFallback, ""},
    {"MSFT_texture_dds", Support::kFallback, ""},
    {"KHR_materials_clearcoat", Support::kWarn, kNotShaded},
    {"KHR_materials_sheen", Support::kWarn, kNotShaded},
    {"KHR_materials_specular", Support::kWarn, kNotShaded},
    {"KHR_materials_ior", Support::kWarn, kNotShaded},
    {"KHR_materials_transmission", Support::kWarn, kNotShaded},
    {"KHR_materials_volume", Support::kWarn, kNotShaded},
    {"KHR_materials_iridescence", Support::kWarn, kNotShaded},
    {"KHR_materials_anisotropy", Support::kWarn, kNotShaded},
    {"KHR_materials_dispersion", Support::kWarn, kNotShaded},
    {"KHR_materials_emissive_strength", Support::kWarn, kNotShaded},
    {"KHR_materials_unlit", Support::kWarn, "not rendered (unlit materials are shaded as lit)"},
    {"KHR_materials_pbrSpecularGlossiness", Support::kWarn,
     "not read (the metallic-roughness base colour is drawn, or white)"},
    {"MSFT_lod", Support::kWarn, "not read (the full-detail mesh is drawn)"},
    {"EXT_mesh_gpu_instancing", Support::kRefuse,
     "not supported: its instances would be missing (re-export with instances expanded, e.g. "
     "gltfpack without -mi)"},
    {"KHR_mesh_gpu_instancing", Support::kRefuse,
     "not supported: its instances would be missing (re-export with instances expanded)"},
};

const ExtensionRule* FindExtension(const std::string& name) {
  for (const ExtensionRule& r : kExtensions)
    if (name == r.name) return &r;
  return nullptr;
}

// KTX2 / Basis Universal textures: no Debian library decodes them.
const char kBasisuHint[] =
    "KTX2/Basis Universal textures cannot be decoded; convert them to PNG or JPEG (e.g. "
    "`ktx extract --transcode rgba8` from KTX-Software, or re-run gltfpack without -tc on the "
    "source asset)";

std::string OneLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::string out;
  for (char c : s) {
    if (c == '\r') continue;
    if (c == '\n') {
      out += "; ";
    } else {
      out += c;
    }
  }
  return out;
}

std::string DirOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string UrlDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

bool IsDataUri(const std::string& uri) { return uri.compare(0, 5, "data:") == 0; }

// Size of a regular file, or -1 when it does not exist.
long long FileSize(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return -1;
  return static_cast<long long>(st.st_size);
}

uint32_t Le32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

const char* ComponentName(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return "DOUBLE";
    default:
      return "unknown";
  }
}

int ComponentSize(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return 8;
    default:
      return 0;
  }
}

const char* TypeName(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "unknown";
  }
}

int TypeComponents(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

const char* ModeName(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "POINTS";
    case TINYGLTF_MODE_LINE:
      return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
      return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
      return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES:
      return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN:
      return "TRIANGLE_FAN";
    default:
      return "unknown";
  }
}

// What an accessor may hold for one use (glTF 2.0 + KHR_mesh_quantization).
enum class Use {
  kPosition,
  kNormal,
  kTexcoord,
  kTargetPosition,
  kTargetNormal,
  kIndices,
  kJoints,
  kWeights,
  kInverseBind,
};

struct Allowed {
  std::vector<int> any;         // allowed normalized or not
  std::vector<int> normalized;  // allowed only when normalized
  std::string text;
};

Allowed AllowedFor(Use use) {
  constexpr int B = TINYGLTF_COMPONENT_TYPE_BYTE, UB = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                S = TINYGLTF_COMPONENT_TYPE_SHORT, US = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                UI = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, F = TINYGLTF_COMPONENT_TYPE_FLOAT;
  switch (use) {
    case Use::kPosition:
    case Use::kTexcoord:
      return {{F, B, UB, S, US}, {}, "FLOAT, BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT"};
    case Use::kNormal:
    case Use::kTargetNormal:
      return {{F}, {B, S}, "FLOAT, normalized BYTE or normalized SHORT"};
    case Use::kTargetPosition:
      return {{F, B, S}, {}, "FLOAT, BYTE or SHORT"};
    case Use::kIndices:
      return {{UB, US, UI}, {}, "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"};
    case Use::kJoints:
      return {{UB, US}, {}, "UNSIGNED_BYTE or UNSIGNED_SHORT"};
    case Use::kWeights:
      return {{F}, {UB, US}, "FLOAT, normalized UNSIGNED_BYTE or normalized UNSIGNED_SHORT"};
    case Use::kInverseBind:
      return {{F}, {}, "FLOAT"};
  }
  return {};
}

double ComponentValue(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default:
      return 0.0;
  }
}

// glTF 2.0 section 3.11 "normalized" mapping of an integer component value.
double NormalizedValue(double v, int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return std::max(v / 127.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return v / 255.0;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return std::max(v / 32767.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return v / 65535.0;
    default:
      return v;
  }
}

// Keeps encoded image bytes for decoding after the parse (tinygltf's stb path
// cannot read EXR and always expands to RGBA).
bool KeepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void* user) {
  if (!*static_cast<bool*>(user)) return true;
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

struct PrimitiveRange {
  uint32_t first_triangle = 0;
  uint32_t triangle_count = 0;
  bool flipped = false;  // winding reversed (negative-determinant node transform)
};

// The UV set a material's base-colour texture samples (textureInfo.texCoord,
// or the KHR_texture_transform override) and the transform applied to it.
struct UvSet {
  int tex_coord = 0;
  TextureTransform transform;
};

struct TargetBuild {
  std::vector<uint32_t> vertices;
  std::vector<glm::vec3> d_position;
  std::vector<glm::vec3> d_normal;
  bool any_normal = false;
};

class Loader {
 public:
  Loader(const std::string& path, const LoadOptions& options)
      : path_(path), dir_(DirOf(path)), options_(options) {}

  Avatar Load() {
    ReadFileAndJson();
    CheckJson();
    ParseWithTinyGltf();
    DecodeMeshoptViews();
    avatar_.source = path_;
    LoadMaterialsAndTextures();
    TraverseScene();
    FinishTargets();
    LoadExtras();
    return std::move(avatar_);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(path_ + ": " + what); }

  void ReadFileAndJson() {
    CheckInputFile(path_);
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw IoError(path_ + ": cannot open glTF file: " + std::strerror(errno));
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    const auto* u = reinterpret_cast<const unsigned char*>(bytes_.data());
    const bool ends_glb = path_.size() >= 4 && path_.compare(path_.size() - 4, 4, ".glb") == 0;
    binary_ = bytes_.size() >= 4 && std::memcmp(u, "glTF", 4) == 0;
    std::string text;
    if (ends_glb && !binary_)
      Fail("GLB magic: expected 'glTF' in the first 4 bytes (file has " +
           std::to_string(bytes_.size()) + " bytes)");
    if (binary_) {
      if (bytes_.size() < 20)
        Fail("GLB header: file has " + std::to_string(bytes_.size()) +
             " bytes, need at least 20 (truncated)");
      const uint32_t version = Le32(u + 4), length = Le32(u + 8);
      if (version != 2) Fail("GLB header version " + std::to_string(version) + ": expected 2");
      if (length > bytes_.size())
        Fail("GLB header length " + std::to_string(length) + " exceeds the file size " +
             std::to_string(bytes_.size()) + " (truncated)");
      const uint32_t json_len = Le32(u + 12), json_type = Le32(u + 16);
      if (json_type != 0x4E4F534Au) Fail("GLB chunk 0: type is not JSON");
      if (20ull + json_len > length)
        Fail("GLB JSON chunk length " + std::to_string(json_len) + " exceeds the file (" +
             std::to_string(length) + " bytes, truncated)");
      text.assign(bytes_.data() + 20, json_len);
      const size_t bin_at = 20 + ((json_len + 3u) & ~3u);
      if (bin_at + 8 <= length) {
        const uint32_t bin_len = Le32(u + bin_at), bin_type = Le32(u + bin_at + 4);
        if (bin_type == 0x004E4942u) {
          if (bin_at + 8 + bin_len > length)
            Fail("GLB BIN chunk length " + std::to_string(bin_len) + " exceeds the file (" +
                 std::to_string(length) + " bytes, truncated)");
          glb_bin_size_ = bin_len;
        }
      }
    } else {
      text = bytes_;
    }
    try {
      doc_ = json::parse(text);
    } catch (const json::exception& e) {
      Fail(std::string("invalid JSON (truncated or corrupt file?): ") + OneLine(e.what()));
    }
    if (!doc_.is_object()) Fail("top level JSON value is not an object");
  }

  // Checks the tinygltf parse would report badly or not at all.
  void CheckJson() {
    const json* asset = Find(doc_, "asset");
    if (!asset || !asset->is_object() || !Find(*asset, "version") ||
        !(*asset)["version"].is_string())
      Fail("asset.version: missing (required by glTF 2.0)");
    const std::string version = (*asset)["version"].get<std::string>();
    if (version.empty() || version[0] != '2')
      Fail("asset.version '" + version + "': only glTF 2.x is supported");
    if (const json* req = Find(doc_, "extensionsRequired")) {
      if (!req->is_array()) Fail("extensionsRequired: not an array");
      for (size_t i = 0; i < req->size(); ++i) {
        const std::string name = (*req)[i].is_string() ? (*req)[i].get<std::string>() : "?";
        const std::string field = "extensionsRequired[" + std::to_string(i) + "] '" + name + "'";
        const ExtensionRule* rule = FindExtension(name);
        if (name == "KHR_texture_basisu") Fail(field + ": " + kBasisuHint);
        if (!rule || (rule->support != Support::kDecoded && rule->support != Support::kNoEffect))
          Fail(field +
               ": extension not supported (supported: KHR_mesh_quantization, KHR_lights_punctual, "
               "KHR_texture_transform, EXT_meshopt_compression, KHR_draco_mesh_compression)");
      }
    }
    if (const json* used = Find(doc_, "extensionsUsed")) {
      if (!used->is_array()) Fail("extensionsUsed: not an array");
      for (size_t i = 0; i < used->size(); ++i) {
        const std::string name = (*used)[i].is_string() ? (*used)[i].get<std::string>() : "?";
        const std::string field = "extensionsUsed[" + std::to_string(i) + "] '" + name + "'";
        const ExtensionRule* rule = FindExtension(name);
        if (!rule) {
          Warn(field + ": unknown extension, ignored (the file may render differently)");
        } else if (rule->support == Support::kWarn) {
          Warn(field + ": " + rule->why);
        } else if (rule->support == Support::kRefuse) {
          Fail(field + ": " + rule->why);
        }
      }
    }
    if (const json* buffers = Find(doc_, "buffers")) {
      for (size_t i = 0; buffers->is_array() && i < buffers->size(); ++i) {
        const json& b = (*buffers)[i];
        const std::string field = "buffers[" + std::to_string(i) + "]";
        if (!b.is_object() || !Find(b, "byteLength") || !b["byteLength"].is_number_unsigned())
          Fail(field + ".byteLength: missing or not a non-negative integer");
        const unsigned long long want = b["byteLength"].get<unsigned long long>();
        CheckInputBytes(path_, field + ".byteLength", want);
        const json* uri = Find(b, "uri");
        if (!uri && IsMeshoptFallback(b)) {
          fallback_buffers_.insert(static_cast<int>(i));
          continue;
        }
        if (!uri) {
          if (!binary_ || i != 0)
            Fail(field + ": no uri (only the first buffer of a .glb may omit it)");
          if (glb_bin_size_ < want)
            Fail(field + ": GLB BIN chunk has " + std::to_string(glb_bin_size_) +
                 " bytes, byteLength " + std::to_string(want) + " (truncated)");
          continue;
        }
        if (!uri->is_string()) Fail(field + ".uri: not a string");
        const std::string u = uri->get<std::string>();
        if (IsDataUri(u)) continue;
        const std::string file = dir_ + UrlDecode(u);
        const long long size = FileSize(file);
        if (size < 0)
          throw IoError(path_ + ": " + field + ".uri '" + u + "': buffer file not found (" + file +
                        ")");
        if (static_cast<unsigned long long>(size) != want)
          Fail(
              field + ".uri '" + u + "': file has " + std::to_string(size) + " bytes, byteLength " +
              std::to_string(want) +
              (static_cast<unsigned long long>(size) < want ? " (truncated)" : " (size mismatch)"));
      }
    }
    if (const json* images = Find(doc_, "images"); images && options_.load_images) {
      for (size_t i = 0; images->is_array() && i < images->size(); ++i) {
        CheckImageBufferView((*images)[i], i);
        const json* uri = Find((*images)[i], "uri");
        if (!uri || !uri->is_string() || IsDataUri(uri->get<std::string>())) continue;
        const std::string u = uri->get<std::string>();
        if (FileSize(dir_ + UrlDecode(u)) < 0)
          throw IoError(path_ + ": images[" + std::to_string(i) + "].uri '" + u +
                        "': image file not found (" + dir_ + UrlDecode(u) + ")");
      }
    }
  }

  // An image stored in a bufferView must lie inside its buffer's byteLength
  // (checked against the data above): tinygltf hands the view's bytes to the
  // image loader without checking, reading past the buffer otherwise.
  void CheckImageBufferView(const json& image, size_t i) const {
    const json* view = Find(image, "bufferView");
    if (!view) return;
    const std::string field = "images[" + std::to_string(i) + "].bufferView";
    const json* views = Find(doc_, "bufferViews");
    if (!view->is_number_unsigned() || !views || !views->is_array() ||
        view->get<unsigned long long>() >= views->size())
      Fail(field + " " + view->dump() + ": not a bufferViews index");
    const json& bv = (*views)[view->get<size_t>()];
    const std::string vf = "bufferViews[" + view->dump() + "]";
    auto number = [&](const char* key, bool required) -> unsigned long long {
      const json* v = Find(bv, key);
      if (!v && !required) return 0;
      if (!v || !v->is_number_unsigned())
        Fail(vf + "." + key + ": missing or not a non-negative integer (" + field + ")");
      return v->get<unsigned long long>();
    };
    const unsigned long long buffer = number("buffer", true);
    const unsigned long long offset = number("byteOffset", false);
    const unsigned long long length = number("byteLength", true);
    const json* buffers = Find(doc_, "buffers");
    if (!buffers || !buffers->is_array() || buffer >= buffers->size())
      Fail(vf + ".buffer " + std::to_string(buffer) + ": no such buffer (" + field + ")");
    const json* have = Find((*buffers)[buffer], "byteLength");
    const unsigned long long size =
        have && have->is_number_unsigned() ? have->get<unsigned long long>() : 0;
    if (offset > size || length > size - offset)
      Fail(vf + ": byteOffset " + std::to_string(offset) + " + byteLength " +
           std::to_string(length) + " exceeds buffers[" + std::to_string(buffer) + "].byteLength " +
           std::to_string(size) + " (" + field + ")");
  }

  // EXT_meshopt_compression: a buffer with `fallback: true` holds no data
  // (every bufferView into it is compressed elsewhere) and may have no uri.
  static bool IsMeshoptFallback(const json& buffer) {
    const json* ext = Find(buffer, "extensions");
    const json* mo = ext ? Find(*ext, "EXT_meshopt_compression") : nullptr;
    const json* fb = mo ? Find(*mo, "fallback") : nullptr;
    return fb && fb->is_boolean() && fb->get<bool>();
  }

  void Warn(const std::string& what) const {
    const std::string line = path_ + ": " + what;
    if (options_.warnings) {
      options_.warnings->push_back(line);
    } else {
      std::cerr << "warning: " << line << "\n";
    }
  }

  static const json* Find(const json& o, const char* key) {
    if (!o.is_object()) return nullptr;
    auto it = o.find(key);
    return it == o.end() ? nullptr : &*it;
  }

  void ParseWithTinyGltf() {
    tinygltf::TinyGLTF gltf;
    bool load_images = options_.load_images;
    gltf.SetImageLoader(&KeepImageBytes, &load_images);
    std::string err, warn;
    const std::string base = dir_.empty() ? "." : dir_.substr(0, dir_.size() - 1);
    PatchForTinyGltf();
    bool ok;
    if (binary_) {
      ok = gltf.LoadBinaryFromMemory(&model_, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes_.data()),
                                     static_cast<unsigned int>(bytes_.size()), base);
    } else {
      ok = gltf.LoadASCIIFromString(&model_, &err, &warn, bytes_.data(),
                                    static_cast<unsigned int>(bytes_.size()), base);
    }
    if (!ok) Fail("glTF parse error: " + OneLine(err.empty() ? "unknown tinygltf failure" : err));
    bytes_.clear();
    bytes_.shrink_to_fit();
  }

  // Works around what tinygltf 2.7 refuses in valid files, in the JSON it
  // parses (doc_ keeps the original):
  //  - a meshopt fallback buffer has no data: it becomes a 4-byte data uri
  //    (nothing reads it: ViewBytes serves its bufferViews decoded);
  //  - a Draco primitive's indices accessor has no bufferView (the spec says
  //    so), which tinygltf rejects: it gets the Draco data's bufferView (never
  //    read: DecodeDraco supplies the values).
  // Returns false when nothing needed patching.
  bool PatchForTinyGltf() {
    json patched = doc_;
    bool changed = false;
    for (int i : fallback_buffers_) {
      patched["buffers"][i] =
          json{{"byteLength", 4}, {"uri", "data:application/octet-stream;base64,AAAAAA=="}};
      changed = true;
    }
    json* accessors = patched.contains("accessors") ? &patched["accessors"] : nullptr;
    const json* meshes = Find(doc_, "meshes");
    for (size_t m = 0;
         accessors && accessors->is_array() && meshes && meshes->is_array() && m < meshes->size();
         ++m) {
      const json* prims = Find((*meshes)[m], "primitives");
      for (size_t p = 0; prims && prims->is_array() && p < prims->size(); ++p) {
        const json& prim = (*prims)[p];
        const json* ext = Find(prim, "extensions");
        const json* dr = ext ? Find(*ext, "KHR_draco_mesh_compression") : nullptr;
        const json* view = dr ? Find(*dr, "bufferView") : nullptr;
        const json* ind = Find(prim, "indices");
        if (!view || !view->is_number_integer() || !ind || !ind->is_number_integer()) continue;
        const size_t a = ind->get<size_t>();
        if (a < accessors->size() && (*accessors)[a].is_object() &&
            !(*accessors)[a].contains("bufferView")) {
          (*accessors)[a]["bufferView"] = *view;
          changed = true;
        }
      }
    }
    if (!changed) return false;
    const std::string text = patched.dump();
    if (!binary_) {
      bytes_ = text;
      return true;
    }
    // GLB 2.0: 12-byte header, JSON chunk padded with spaces to 4 bytes, then
    // the original BIN chunk (if any) as is.
    const auto* u = reinterpret_cast<const unsigned char*>(bytes_.data());
    const uint32_t json_len = Le32(u + 12);
    const size_t bin_at = 20 + ((json_len + 3u) & ~3u);
    const std::string rest = bin_at < bytes_.size() ? bytes_.substr(bin_at) : std::string();
    std::string chunk = text;
    while (chunk.size() % 4) chunk += ' ';
    std::string out(20, '\0');
    auto put32 = [&](size_t at, uint32_t v) {
      for (int k = 0; k < 4; ++k) out[at + k] = static_cast<char>((v >> (8 * k)) & 0xFF);
    };
    out.replace(0, 4, "glTF");
    put32(4, 2);
    put32(8, static_cast<uint32_t>(20 + chunk.size() + rest.size()));
    put32(12, static_cast<uint32_t>(chunk.size()));
    put32(16, 0x4E4F534Au);
    bytes_ = out + chunk + rest;
    return true;
  }

  // EXT_meshopt_compression: decodes every compressed bufferView once, before
  // any accessor is read (ViewBytes then serves the decoded bytes).
  void DecodeMeshoptViews() {
    const json* views = Find(doc_, "bufferViews");
    for (size_t i = 0; views && views->is_array() && i < views->size(); ++i) {
      const json* ext = Find((*views)[i], "extensions");
      const json* mo = ext ? Find(*ext, "EXT_meshopt_compression") : nullptr;
      if (!mo) continue;
      const std::string field =
          "bufferViews[" + std::to_string(i) + "].extensions.EXT_meshopt_compression";
      auto number = [&](const char* key, bool required, size_t def) -> size_t {
        const json* v = Find(*mo, key);
        if (!v) {
          if (required) Fail(field + "." + key + ": missing");
          return def;
        }
        if (!v->is_number_unsigned())
          Fail(field + "." + key + " " + v->dump() + ": not a non-negative integer");
        return v->get<size_t>();
      };
      auto text = [&](const char* key, const char* def) -> std::string {
        const json* v = Find(*mo, key);
        if (!v) return def;
        if (!v->is_string()) Fail(field + "." + key + " " + v->dump() + ": not a string");
        return v->get<std::string>();
      };
      MeshoptView view;
      const size_t buffer = number("buffer", true, 0);
      const size_t offset = number("byteOffset", false, 0);
      const size_t length = number("byteLength", true, 0);
      view.byte_stride = number("byteStride", true, 0);
      view.count = number("count", true, 0);
      view.mode = text("mode", "");
      if (view.mode.empty()) Fail(field + ".mode: missing");
      view.filter = text("filter", "NONE");
      if (buffer >= model_.buffers.size())
        Fail(field + ".buffer " + std::to_string(buffer) + ": out of range (" +
             std::to_string(model_.buffers.size()) + " buffers)");
      if (fallback_buffers_.count(static_cast<int>(buffer)))
        Fail(field + ".buffer " + std::to_string(buffer) +
             ": is a fallback buffer without data (the compressed data must be elsewhere)");
      const auto& data = model_.buffers[buffer].data;
      if (offset + length > data.size())
        Fail(field + ": byteOffset " + std::to_string(offset) + " + byteLength " +
             std::to_string(length) + " exceeds buffers[" + std::to_string(buffer) + "] size " +
             std::to_string(data.size()) + " (out of buffer bounds)");
      std::vector<unsigned char> decoded =
          DecodeMeshoptView(view, data.data() + offset, length, path_ + ": " + field);
      const size_t view_length = model_.bufferViews[i].byteLength;
      if (decoded.size() != view_length)
        Fail(field + ": count " + std::to_string(view.count) + " x byteStride " +
             std::to_string(view.byte_stride) + " = " + std::to_string(decoded.size()) +
             " bytes, but bufferViews[" + std::to_string(i) + "].byteLength is " +
             std::to_string(view_length));
      decoded_views_.emplace(static_cast<int>(i), std::move(decoded));
    }
  }

  // ---- accessors ---------------------------------------------------------

  std::string AccessorField(const std::string& field, int index) const {
    return field + " (accessors[" + std::to_string(index) + "])";
  }

  // Reads accessor `index` used as `use`, checking its type is `want_type`.
  // Returns count * components values (normalized values already mapped).
  std::vector<double> ReadAccessor(int index, const std::string& field, Use use, int want_type,
                                   size_t* count_out) const {
    if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
      Fail(field + ": accessor index " + std::to_string(index) + " out of range (" +
           std::to_string(model_.accessors.size()) + " accessors)");
    const tinygltf::Accessor& a = model_.accessors[index];
    const std::string where = AccessorField(field, index);
    if (a.type != want_type)
      Fail(where + ": type " + TypeName(a.type) + ", expected " + TypeName(want_type));
    const Allowed allowed = AllowedFor(use);
    const bool in_any =
        std::find(allowed.any.begin(), allowed.any.end(), a.componentType) != allowed.any.end();
    const bool in_norm = std::find(allowed.normalized.begin(), allowed.normalized.end(),
                                   a.componentType) != allowed.normalized.end();
    if (!in_any && !in_norm)
      Fail(where + ": componentType " + std::to_string(a.componentType) + " (" +
           ComponentName(a.componentType) + "), expected " + allowed.text);
    if (in_norm && !a.normalized)
      Fail(where + ": componentType " + std::to_string(a.componentType) + " (" +
           ComponentName(a.componentType) + ") must be normalized here, expected " + allowed.text);
    const bool normalized = a.normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;
    if (use == Use::kIndices && a.normalized) Fail(where + ": indices must not be normalized");
    if (auto it = draco_accessors_.find(index); it != draco_accessors_.end()) {
      *count_out = a.count;  // DecodeDraco checked the count and the component count
      return it->second;
    }

    const int nc = TypeComponents(a.type);
    const int cs = ComponentSize(a.componentType);
    const size_t elem = static_cast<size_t>(nc) * cs;
    std::vector<double> out(a.count * nc, 0.0);
    if (a.bufferView >= 0) {
      const unsigned char* data;
      size_t stride, available;
      ViewBytes(a.bufferView, where, &data, &available);
      const tinygltf::BufferView& bv = model_.bufferViews[a.bufferView];
      stride = bv.byteStride ? bv.byteStride : elem;
      if (stride < elem)
        Fail(where + ": bufferViews[" + std::to_string(a.bufferView) + "].byteStride " +
             std::to_string(stride) + " is smaller than the element size " + std::to_string(elem));
      if (a.count > 0) {
        const size_t need = a.byteOffset + stride * (a.count - 1) + elem;
        if (need > available)
          Fail(where + ": count " + std::to_string(a.count) + " at byteOffset " +
               std::to_string(a.byteOffset) + " with stride " + std::to_string(stride) + " needs " +
               std::to_string(need) + " bytes, bufferViews[" + std::to_string(a.bufferView) +
               "].byteLength is " + std::to_string(available) + " (accessor out of buffer bounds)");
      }
      for (size_t e = 0; e < a.count; ++e) {
        const unsigned char* p = data + a.byteOffset + e * stride;
        for (int c = 0; c < nc; ++c)
          out[e * nc + c] = ComponentValue(p + c * cs, a.componentType, normalized);
      }
    } else if (!a.sparse.isSparse) {
      Fail(where + ": no bufferView and not sparse");
    }
    if (a.sparse.isSparse) {
      const std::string sw = where + ".sparse";
      const size_t n = static_cast<size_t>(std::max(a.sparse.count, 0));
      if (a.sparse.count < 1 || n > a.count)
        Fail(sw + ".count " + std::to_string(a.sparse.count) + ": must be in [1, " +
             std::to_string(a.count) + "]");
      const int ict = a.sparse.indices.componentType;
      if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        Fail(sw + ".indices.componentType " + std::to_string(ict) + " (" + ComponentName(ict) +
             "), expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
      const unsigned char *idata, *vdata;
      size_t iavail, vavail;
      ViewBytes(a.sparse.indices.bufferView, sw + ".indices", &idata, &iavail);
      ViewBytes(a.sparse.values.bufferView, sw + ".values", &vdata, &vavail);
      const size_t ioff = static_cast<size_t>(std::max(a.sparse.indices.byteOffset, 0));
      const size_t voff = static_cast<size_t>(std::max(a.sparse.values.byteOffset, 0));
      if (ioff + n * ComponentSize(ict) > iavail)
        Fail(sw + ".indices: " + std::to_string(n) + " indices at byteOffset " +
             std::to_string(ioff) + " exceed bufferViews[" +
             std::to_string(a.sparse.indices.bufferView) + "].byteLength " +
             std::to_string(iavail) + " (out of buffer bounds)");
      if (voff + n * elem > vavail)
        Fail(sw + ".values: " + std::to_string(n) + " values at byteOffset " +
             std::to_string(voff) + " exceed bufferViews[" +
             std::to_string(a.sparse.values.bufferView) + "].byteLength " + std::to_string(vavail) +
             " (out of buffer bounds)");
      for (size_t j = 0; j < n; ++j) {
        const size_t target =
            static_cast<size_t>(ComponentValue(idata + ioff + j * ComponentSize(ict), ict, false));
        if (target >= a.count)
          Fail(sw + ".indices[" + std::to_string(j) + "] = " + std::to_string(target) +
               ": out of range for count " + std::to_string(a.count));
        const unsigned char* p = vdata + voff + j * elem;
        for (int c = 0; c < nc; ++c)
          out[target * nc + c] = ComponentValue(p + c * cs, a.componentType, normalized);
      }
    }
    for (size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(out[i]))
        Fail(where + ": element " + std::to_string(i / nc) + " component " +
             std::to_string(i % nc) + " is not finite");
    }
    *count_out = a.count;
    return out;
  }

  void ViewBytes(int view, const std::string& where, const unsigned char** data,
                 size_t* length) const {
    if (view < 0 || view >= static_cast<int>(model_.bufferViews.size()))
      Fail(where + ": bufferView " + std::to_string(view) + " out of range (" +
           std::to_string(model_.bufferViews.size()) + " bufferViews)");
    const tinygltf::BufferView& bv = model_.bufferViews[view];
    if (auto it = decoded_views_.find(view); it != decoded_views_.end()) {
      *data = it->second.data();
      *length = it->second.size();
      return;
    }
    if (fallback_buffers_.count(bv.buffer))
      Fail("bufferViews[" + std::to_string(view) + "]: points into buffers[" +
           std::to_string(bv.buffer) +
           "], an EXT_meshopt_compression fallback buffer without data, but is not compressed");
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model_.buffers.size()))
      Fail("bufferViews[" + std::to_string(view) + "].buffer " + std::to_string(bv.buffer) +
           " out of range (" + std::to_string(model_.buffers.size()) + " buffers)");
    const tinygltf::Buffer& b = model_.buffers[bv.buffer];
    if (bv.byteOffset + bv.byteLength > b.data.size())
      Fail("bufferViews[" + std::to_string(view) + "]: byteOffset " +
           std::to_string(bv.byteOffset) + " + byteLength " + std::to_string(bv.byteLength) +
           " exceeds buffers[" + std::to_string(bv.buffer) + "] size " +
           std::to_string(b.data.size()) + " (out of buffer bounds)");
    *data = b.data.data() + bv.byteOffset;
    *length = bv.byteLength;
  }

  // ---- materials and textures -------------------------------------------

  void LoadMaterialsAndTextures() {
    std::map<int, Texture> decoded;  // by image index
    avatar_.textures.resize(model_.textures.size());
    const json* textures = Find(doc_, "textures");
    for (size_t t = 0; t < model_.textures.size(); ++t) {
      const int src = model_.textures[t].source;
      if (src < 0 && options_.load_images && textures && textures->is_array() &&
          t < textures->size()) {
        // An image format only an extension names, without a PNG/JPEG fallback.
        const json* ext = Find((*textures)[t], "extensions");
        for (auto it = ext && ext->is_object() ? ext->begin() : json::const_iterator();
             ext && ext->is_object() && it != ext->end(); ++it) {
          const std::string field = "textures[" + std::to_string(t) + "].extensions." + it.key();
          if (it.key() == "KHR_texture_basisu")
            Fail(field + ": no fallback source; " + kBasisuHint);
          Fail(field + ": no fallback source (PNG or JPEG) and " + it.key() +
               " images cannot be decoded");
        }
      }
      if (src < 0) continue;
      if (src >= static_cast<int>(model_.images.size()))
        Fail("textures[" + std::to_string(t) + "].source " + std::to_string(src) +
             " out of range (" + std::to_string(model_.images.size()) + " images)");
      const tinygltf::Image& img = model_.images[src];
      std::string name = !img.name.empty() ? img.name
                         : (!img.uri.empty() && !IsDataUri(img.uri))
                             ? img.uri
                             : "images[" + std::to_string(src) + "]";
      if (!options_.load_images) {
        avatar_.textures[t].width = avatar_.textures[t].height = 0;
        avatar_.textures[t].name = name;
        continue;
      }
      auto it = decoded.find(src);
      if (it == decoded.end()) it = decoded.emplace(src, DecodeImage(src, name)).first;
      avatar_.textures[t] = it->second;
    }
    for (size_t m = 0; m < model_.materials.size(); ++m) {
      const tinygltf::Material& gm = model_.materials[m];
      Material mat;
      mat.name = gm.name;
      const auto& pbr = gm.pbrMetallicRoughness;
      for (int k = 0; k < 4 && k < static_cast<int>(pbr.baseColorFactor.size()); ++k)
        mat.base_color_factor[k] = static_cast<float>(pbr.baseColorFactor[k]);
      mat.metallic = static_cast<float>(pbr.metallicFactor);
      mat.roughness = static_cast<float>(pbr.roughnessFactor);
      const int ti = pbr.baseColorTexture.index;
      if (ti >= static_cast<int>(avatar_.textures.size()))
        Fail("materials[" + std::to_string(m) + "].pbrMetallicRoughness.baseColorTexture.index " +
             std::to_string(ti) + " out of range (" + std::to_string(avatar_.textures.size()) +
             " textures)");
      if (ti >= 0 && avatar_.textures[ti].width > 0) mat.base_color_texture = ti;
      avatar_.materials.push_back(mat);
      material_uv_.push_back(ParseUvSet(static_cast<int>(m)));
    }
  }

  // materials[m].pbrMetallicRoughness.baseColorTexture's texCoord and
  // KHR_texture_transform (offset, rotation, scale, texCoord).
  UvSet ParseUvSet(int m) const {
    UvSet out;
    const json* materials = Find(doc_, "materials");
    if (!materials || !materials->is_array() || m >= static_cast<int>(materials->size()))
      return out;
    const json* pbr = Find((*materials)[m], "pbrMetallicRoughness");
    const json* info = pbr ? Find(*pbr, "baseColorTexture") : nullptr;
    if (!info) return out;
    const std::string field =
        "materials[" + std::to_string(m) + "].pbrMetallicRoughness.baseColorTexture";
    auto tex_coord = [&](const json& o, const std::string& f) -> int {
      const json* v = Find(o, "texCoord");
      if (!v) return -1;
      if (!v->is_number_integer() || v->get<long long>() < 0 || v->get<long long>() > 255)
        Fail(f + ".texCoord " + v->dump() + ": not an integer in [0, 255]");
      return v->get<int>();
    };
    out.tex_coord = std::max(tex_coord(*info, field), 0);
    const json* ext = Find(*info, "extensions");
    const json* tt = ext ? Find(*ext, "KHR_texture_transform") : nullptr;
    if (!tt) return out;
    const std::string tf = field + ".extensions.KHR_texture_transform";
    if (!tt->is_object()) Fail(tf + ": not an object");
    auto vec2 = [&](const char* key, glm::dvec2* v) {
      const json* a = Find(*tt, key);
      if (!a) return;
      if (!a->is_array() || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
        Fail(tf + "." + key + " " + a->dump() + ": expected an array of 2 numbers");
      *v = glm::dvec2((*a)[0].get<double>(), (*a)[1].get<double>());
      if (!std::isfinite(v->x) || !std::isfinite(v->y)) Fail(tf + "." + key + ": not finite");
    };
    vec2("offset", &out.transform.offset);
    vec2("scale", &out.transform.scale);
    if (const json* r = Find(*tt, "rotation")) {
      if (!r->is_number() || !std::isfinite(r->get<double>()))
        Fail(tf + ".rotation " + r->dump() + ": not a finite number");
      out.transform.rotation = r->get<double>();
    }
    const int override_tc = tex_coord(*tt, tf);
    if (override_tc >= 0) out.tex_coord = override_tc;
    out.transform.tex_coord = override_tc;
    return out;
  }

  // The size a PNG or JPEG header claims, checked before stb_image (inside
  // tinygltf) allocates 4 bytes per pixel of it. Only the header is read
  // (PNG: IHDR; JPEG: the first SOFn segment); anything else is left for
  // stb_image to decode or refuse.
  void CheckEncodedImageSize(const std::vector<unsigned char>& b, const std::string& field) const {
    auto be = [&](size_t at, int n) {
      uint32_t v = 0;
      for (int k = 0; k < n; ++k) v = v << 8 | b[at + k];
      return v;
    };
    if (b.size() >= 24 && std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8) == 0 &&
        std::memcmp(b.data() + 12, "IHDR", 4) == 0) {
      CheckImageSize(path_, field + ": PNG IHDR", be(16, 4), be(20, 4), 4 * sizeof(float));
      return;
    }
    if (b.size() < 4 || b[0] != 0xFF || b[1] != 0xD8) return;
    for (size_t at = 2; at + 9 <= b.size() && b[at] == 0xFF;) {
      const unsigned char marker = b[at + 1];
      const bool sof =
          marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (sof) {
        CheckImageSize(path_, field + ": JPEG SOF", be(at + 7, 2), be(at + 5, 2),
                       4 * sizeof(float));
        return;
      }
      at += 2 + be(at + 2, 2);  // marker, then the segment's length (itself included)
    }
  }

  Texture DecodeImage(int index, const std::string& name) const {
    const tinygltf::Image& img = model_.images[index];
    const std::string field = "images[" + std::to_string(index) + "] '" + name + "'";
    const std::vector<unsigned char>& b = img.image;
    if (b.empty()) Fail(field + ": no image data (missing or unreadable image)");
    Texture tex;
    tex.name = name;
    static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (b.size() >= 4 && std::memcmp(b.data(), kExrMagic, 4) == 0) {
      CheckExrHeaders(path_ + ": " + field, b.data(), b.size());  // before OpenEXR allocates
      OIIO::Filesystem::IOMemReader mem(b.data(), b.size());
      auto in = OIIO::ImageInput::open("image.exr", nullptr, &mem);
      if (!in) Fail(field + ": cannot decode EXR: " + OneLine(OIIO::geterror()));
      const OIIO::ImageSpec& spec = in->spec();
      const int nch = spec.nchannels;
      if (spec.width <= 0 || spec.height <= 0 || nch < 1)
        Fail(field + ": EXR has no pixels or channels");
      CheckImageSize(path_, field + ": EXR", spec.width, spec.height,
                     static_cast<uint64_t>(nch) * sizeof(float));
      std::vector<float> px(static_cast<size_t>(spec.width) * spec.height * nch);
      if (!in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, px.data()))
        Fail(field + ": cannot read EXR pixels: " + OneLine(in->geterror()));
      tex.width = spec.width;
      tex.height = spec.height;
      tex.channels = nch >= 4 ? 4 : 3;
      tex.data.resize(static_cast<size_t>(tex.width) * tex.height * tex.channels);
      for (size_t p = 0; p < static_cast<size_t>(tex.width) * tex.height; ++p) {
        for (int c = 0; c < tex.channels; ++c)
          tex.data[p * tex.channels + c] = px[p * nch + (nch >= 3 ? c : 0)];
      }
      return tex;
    }
    CheckEncodedImageSize(b, field);
    tinygltf::Image rgba;
    std::string err, warn;
    if (!tinygltf::LoadImageData(&rgba, index, &err, &warn, 0, 0, b.data(),
                                 static_cast<int>(b.size()), nullptr))
      Fail(field + ": cannot decode image (PNG, JPEG or EXR expected): " + OneLine(err));
    if (rgba.component != 4 || rgba.width <= 0 || rgba.height <= 0)
      Fail(field + ": unexpected decoded layout");
    const size_t n = static_cast<size_t>(rgba.width) * rgba.height;
    auto value = [&](size_t i) -> float {
      if (rgba.bits == 16) {
        uint16_t v;
        std::memcpy(&v, rgba.image.data() + i * 2, 2);
        return v / 65535.0f;
      }
      return rgba.image[i] / 255.0f;
    };
    // PNG colour types 4 and 6 carry alpha; a tRNS chunk makes any PNG have
    // one. JPEG has none.
    bool alpha = false;
    if (b.size() > 26 && std::memcmp(b.data(), "\x89PNG", 4) == 0) {
      alpha = b[25] == 4 || b[25] == 6;
      static const char kTrns[] = "tRNS";
      alpha = alpha || std::search(b.begin(), b.end(), kTrns, kTrns + 4) != b.end();
    }
    tex.width = rgba.width;
    tex.height = rgba.height;
    tex.channels = alpha ? 4 : 3;
    tex.data.resize(n * tex.channels);
    // sRGB decode is per 8/16-bit code; a table keeps 8-bit images fast.
    float table[256];
    for (int i = 0; i < 256; ++i) table[i] = SrgbToLinear(i / 255.0f);
    for (size_t p = 0; p < n; ++p) {
      for (int c = 0; c < 3; ++c) {
        tex.data[p * tex.channels + c] =
            rgba.bits == 16 ? SrgbToLinear(value(p * 4 + c)) : table[rgba.image[p * 4 + c]];
      }
      if (alpha) tex.data[p * 4 + 3] = value(p * 4 + 3);
    }
    return tex;
  }

  uint32_t DefaultMaterial() {
    if (default_material_ < 0) {
      Material m;
      m.name = "default";
      default_material_ = static_cast<int>(avatar_.materials.size());
      avatar_.materials.push_back(m);
    }
    return static_cast<uint32_t>(default_material_);
  }

  // ---- scene graph -------------------------------------------------------

  glm::dmat4 LocalMatrix(const tinygltf::Node& n, int index) const {
    if (!n.matrix.empty()) {
      if (n.matrix.size() != 16)
        Fail("nodes[" + std::to_string(index) + "].matrix: " + std::to_string(n.matrix.size()) +
             " numbers, expected 16");
      return glm::make_mat4(n.matrix.data());
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (!n.translation.empty()) {
      if (n.translation.size() != 3)
        Fail("nodes[" + std::to_string(index) + "].translation: expected 3 numbers");
      t = glm::translate(glm::dmat4(1.0),
                         glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    }
    if (!n.rotation.empty()) {
      if (n.rotation.size() != 4)
        Fail("nodes[" + std::to_string(index) + "].rotation: expected 4 numbers");
      glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
      r = glm::mat4_cast(glm::normalize(q));
    }
    if (!n.scale.empty()) {
      if (n.scale.size() != 3)
        Fail("nodes[" + std::to_string(index) + "].scale: expected 3 numbers");
      s = glm::scale(glm::dmat4(1.0), glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    }
    return t * r * s;
  }

  void TraverseScene() {
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      const int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
      if (s >= static_cast<int>(model_.scenes.size()))
        Fail("scene " + std::to_string(s) + " out of range (" +
             std::to_string(model_.scenes.size()) + " scenes)");
      roots = model_.scenes[s].nodes;
    } else {
      std::vector<bool> child(model_.nodes.size(), false);
      for (const auto& n : model_.nodes)
        for (int c : n.children)
          if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
      for (size_t i = 0; i < child.size(); ++i)
        if (!child[i]) roots.push_back(static_cast<int>(i));
    }
    visited_.assign(model_.nodes.size(), false);
    for (int r : roots) Visit(r, glm::dmat4(1.0), "scene.nodes");
    if (avatar_.positions.empty()) Fail("the scene has no mesh with triangles");
  }

  void Visit(int index, const glm::dmat4& parent, const std::string& from) {
    if (index < 0 || index >= static_cast<int>(model_.nodes.size()))
      Fail(from + ": node index " + std::to_string(index) + " out of range (" +
           std::to_string(model_.nodes.size()) + " nodes)");
    if (visited_[index])
      Fail("nodes[" + std::to_string(index) + "]: reached twice (a cycle or a shared child)");
    visited_[index] = true;
    const tinygltf::Node& node = model_.nodes[index];
    const glm::dmat4 world = parent * LocalMatrix(node, index);
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model_.meshes.size()))
        Fail("nodes[" + std::to_string(index) + "].mesh " + std::to_string(node.mesh) +
             " out of range (" + std::to_string(model_.meshes.size()) + " meshes)");
      AddMesh(index, node.mesh, world, node.skin);
    }
    if (node.camera >= 0 && !avatar_.camera) {
      if (node.camera >= static_cast<int>(model_.cameras.size()))
        Fail("nodes[" + std::to_string(index) + "].camera " + std::to_string(node.camera) +
             " out of range");
      const tinygltf::Camera& c = model_.cameras[node.camera];
      if (c.type == "perspective") {
        Camera cam;
        cam.camera_to_world = glm::mat4(world);
        cam.yfov = static_cast<float>(c.perspective.yfov);
        cam.znear = static_cast<float>(c.perspective.znear);
        cam.zfar = static_cast<float>(c.perspective.zfar);
        if (!(cam.yfov > 0.0f && cam.yfov < 3.14159f))
          Fail("cameras[" + std::to_string(node.camera) + "].perspective.yfov " +
               std::to_string(cam.yfov) + ": must be in (0, pi)");
        avatar_.camera = cam;
      }
    }
    AddLight(index, world);
    for (int c : node.children) Visit(c, world, "nodes[" + std::to_string(index) + "].children");
  }

  void AddLight(int index, const glm::dmat4& world) {
    const json* nodes = Find(doc_, "nodes");
    if (!nodes || !nodes->is_array() || index >= static_cast<int>(nodes->size())) return;
    const json* ext = Find((*nodes)[index], "extensions");
    const json* lp = ext ? Find(*ext, "KHR_lights_punctual") : nullptr;
    const json* li = lp ? Find(*lp, "light") : nullptr;
    if (!li) return;
    const std::string field =
        "nodes[" + std::to_string(index) + "].extensions.KHR_lights_punctual.light";
    if (!li->is_number_integer() || li->get<long long>() < 0 ||
        li->get<long long>() >= static_cast<long long>(model_.lights.size()))
      Fail(field + " " + li->dump() + ": out of range (" + std::to_string(model_.lights.size()) +
           " lights)");
    const tinygltf::Light& gl = model_.lights[li->get<size_t>()];
    Light l;
    if (gl.type == "directional") {
      l.type = Light::Type::kDirectional;
    } else if (gl.type == "point") {
      l.type = Light::Type::kPoint;
    } else if (gl.type == "spot") {
      l.type = Light::Type::kSpot;
    } else {
      Fail("extensions.KHR_lights_punctual.lights[" + li->dump() + "].type '" + gl.type +
           "': expected directional, point or spot");
    }
    if (gl.color.size() == 3) l.color = glm::vec3(gl.color[0], gl.color[1], gl.color[2]);
    l.intensity = static_cast<float>(gl.intensity);
    l.range = static_cast<float>(gl.range);
    l.inner_cone = static_cast<float>(gl.spot.innerConeAngle);
    l.outer_cone = static_cast<float>(gl.spot.outerConeAngle);
    l.position = glm::vec3(world * glm::dvec4(0, 0, 0, 1));
    const glm::dvec3 dir = glm::dmat3(world) * glm::dvec3(0, 0, -1);
    if (glm::length(dir) > 0) l.direction = glm::vec3(glm::normalize(dir));
    avatar_.lights.push_back(l);
  }

  std::vector<std::string> TargetNames(int mesh_index, size_t target_count) const {
    const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
    const std::string field = "meshes[" + std::to_string(mesh_index) + "].extras.targetNames";
    std::vector<std::string> names;
    const json* meshes = Find(doc_, "meshes");
    const json* extras =
        meshes && meshes->is_array() && mesh_index < static_cast<int>(meshes->size())
            ? Find((*meshes)[mesh_index], "extras")
            : nullptr;
    const json* tn = extras ? Find(*extras, "targetNames") : nullptr;
    if (tn) {
      if (!tn->is_array()) Fail(field + ": not an array of strings");
      for (size_t i = 0; i < tn->size(); ++i) {
        if (!(*tn)[i].is_string()) Fail(field + "[" + std::to_string(i) + "]: not a string");
        names.push_back((*tn)[i].get<std::string>());
      }
      if (names.size() != target_count)
        Fail(field + ": " + std::to_string(names.size()) + " names, but the mesh has " +
             std::to_string(target_count) + " morph targets");
      std::set<std::string> seen;
      for (const auto& n : names)
        if (!seen.insert(n).second) Fail(field + ": name '" + n + "' appears twice");
    } else {
      const std::string base = mesh.name.empty() ? "mesh_" + std::to_string(mesh_index) : mesh.name;
      for (size_t k = 0; k < target_count; ++k)
        names.push_back(base + "/target_" + std::to_string(k));
    }
    return names;
  }

  // Joint matrices of skin `skin_index` (glTF 2.0 section 3.7.3): the joint
  // node's world transform times its inverse bind matrix, in joint order.
  std::vector<glm::dmat4> JointMatrices(int skin_index) {
    const std::string sfield = "skins[" + std::to_string(skin_index) + "]";
    if (skin_index >= static_cast<int>(model_.skins.size()))
      Fail(sfield + ": out of range (" + std::to_string(model_.skins.size()) + " skins)");
    const tinygltf::Skin& skin = model_.skins[skin_index];
    std::vector<double> ibm;
    if (skin.inverseBindMatrices >= 0) {
      size_t cnt;
      ibm = ReadAccessor(skin.inverseBindMatrices, sfield + ".inverseBindMatrices",
                         Use::kInverseBind, TINYGLTF_TYPE_MAT4, &cnt);
      if (cnt < skin.joints.size())
        Fail(AccessorField(sfield + ".inverseBindMatrices", skin.inverseBindMatrices) + ": count " +
             std::to_string(cnt) + ", expected " + std::to_string(skin.joints.size()) +
             " (one per joint)");
    }
    std::vector<glm::dmat4> out;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const int node = skin.joints[j];
      if (node < 0 || node >= static_cast<int>(model_.nodes.size()))
        Fail(sfield + ".joints[" + std::to_string(j) + "] " + std::to_string(node) +
             ": out of range (" + std::to_string(model_.nodes.size()) + " nodes)");
      const glm::dmat4 inverse_bind = ibm.empty() ? glm::dmat4(1.0) : glm::make_mat4(&ibm[j * 16]);
      out.push_back(NodeWorld(node) * inverse_bind);
    }
    return out;
  }

  // World matrix of any node (also one outside the scene, e.g. a joint).
  glm::dmat4 NodeWorld(int index) {
    if (node_world_.empty()) {
      std::vector<int> parent(model_.nodes.size(), -1);
      for (size_t i = 0; i < model_.nodes.size(); ++i)
        for (int c : model_.nodes[i].children)
          if (c >= 0 && c < static_cast<int>(parent.size())) parent[c] = static_cast<int>(i);
      node_world_.resize(model_.nodes.size());
      for (size_t i = 0; i < model_.nodes.size(); ++i) {
        glm::dmat4 m = LocalMatrix(model_.nodes[i], static_cast<int>(i));
        size_t depth = 0;
        for (int p = parent[i]; p >= 0; p = parent[p]) {
          if (++depth > model_.nodes.size())
            Fail("nodes[" + std::to_string(i) + "]: its parents form a cycle");
          m = LocalMatrix(model_.nodes[p], p) * m;
        }
        node_world_[i] = m;
      }
    }
    return node_world_[index];
  }

  void AddMesh(int node_index, int mesh_index, const glm::dmat4& world, int skin) {
    const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
    const std::string mfield = "meshes[" + std::to_string(mesh_index) + "]";
    size_t target_count = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      if (mesh.primitives[p].targets.size() != target_count)
        Fail(mfield + ".primitives[" + std::to_string(p) +
             "].targets: " + std::to_string(mesh.primitives[p].targets.size()) +
             " morph targets, but primitives[0] has " + std::to_string(target_count) +
             " (glTF requires the same count)");
    }
    const std::vector<std::string> names = TargetNames(mesh_index, target_count);
    std::vector<int> coeff(names.size());
    for (size_t k = 0; k < names.size(); ++k) {
      auto it = coefficient_of_.find(names[k]);
      if (it == coefficient_of_.end()) {
        it = coefficient_of_.emplace(names[k], static_cast<int>(avatar_.coefficient_names.size()))
                 .first;
        avatar_.coefficient_names.push_back(names[k]);
        builds_.emplace_back();
      }
      coeff[k] = it->second;
    }
    const std::vector<glm::dmat4> joints =
        skin >= 0 ? JointMatrices(skin) : std::vector<glm::dmat4>();
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      AddPrimitive(node_index, mesh_index, static_cast<int>(p), world, skin, joints, coeff);
  }

  const json* PrimitiveJson(int mesh_index, int prim_index) const {
    const json* meshes = Find(doc_, "meshes");
    if (!meshes || !meshes->is_array() || mesh_index >= static_cast<int>(meshes->size()))
      return nullptr;
    const json* prims = Find((*meshes)[mesh_index], "primitives");
    if (!prims || !prims->is_array() || prim_index >= static_cast<int>(prims->size()))
      return nullptr;
    return &(*prims)[prim_index];
  }

  // KHR_draco_mesh_compression on one primitive: decodes the Draco mesh and
  // makes its attributes the values of the accessors the primitive names for
  // them (the spec: loaders ignore those accessors' bufferView and use the
  // decoded data; the accessors' type, componentType, normalized and count
  // must match it). Returns the decoded triangle indices.
  std::vector<uint32_t> DecodeDraco(const tinygltf::Primitive& prim, const json& ext,
                                    const std::string& pfield) {
    const std::string field = pfield + ".extensions.KHR_draco_mesh_compression";
    const json* view = Find(ext, "bufferView");
    if (!view || !view->is_number_integer()) Fail(field + ".bufferView: missing or not an integer");
    const json* attrs = Find(ext, "attributes");
    if (!attrs || !attrs->is_object()) Fail(field + ".attributes: missing or not an object");
    std::map<int, std::string> names;
    for (auto it = attrs->begin(); it != attrs->end(); ++it) {
      if (!it.value().is_number_integer() || it.value().get<long long>() < 0)
        Fail(field + ".attributes." + it.key() + " " + it.value().dump() +
             ": not a non-negative integer");
      if (!prim.attributes.count(it.key()))
        Fail(field + ".attributes." + it.key() +
             ": not among the primitive's attributes (the spec requires a subset)");
      names[it.value().get<int>()] = it.key();
    }
    const unsigned char* data;
    size_t size;
    ViewBytes(view->get<int>(), field + ".bufferView", &data, &size);
    const DracoPrimitive decoded = DecodeDracoPrimitive(data, size, names, path_ + ": " + field);
    for (const auto& [id, name] : names) {
      const int acc = prim.attributes.at(name);
      const std::string where = AccessorField(pfield + ".attributes." + name, acc);
      if (acc < 0 || acc >= static_cast<int>(model_.accessors.size()))
        Fail(where + ": accessor index out of range");
      const tinygltf::Accessor& a = model_.accessors[acc];
      const DracoAttribute& da = decoded.attributes.at(id);
      if (da.components != TypeComponents(a.type))
        Fail(where + ": type " + TypeName(a.type) + ", but Draco attribute " + std::to_string(id) +
             " has " + std::to_string(da.components) + " components");
      if (a.count != decoded.point_count)
        Fail(where + ": count " + std::to_string(a.count) + ", but the Draco mesh has " +
             std::to_string(decoded.point_count) + " points");
      std::vector<double> values = da.values;
      if (a.normalized && da.is_integer)
        for (double& v : values) v = NormalizedValue(v, a.componentType);
      for (size_t i = 0; i < values.size(); ++i)
        if (!std::isfinite(values[i]))
          Fail(where + ": Draco element " + std::to_string(i / da.components) + " is not finite");
      draco_accessors_[acc] = std::move(values);
    }
    if (prim.indices >= 0) {
      if (prim.indices >= static_cast<int>(model_.accessors.size()))
        Fail(pfield + ".indices: accessor index out of range");
      const size_t count = model_.accessors[prim.indices].count;
      if (count != decoded.indices.size())
        Fail(AccessorField(pfield + ".indices", prim.indices) + ": count " + std::to_string(count) +
             ", but the Draco mesh has " + std::to_string(decoded.indices.size()) + " indices");
      draco_accessors_[prim.indices] =
          std::vector<double>(decoded.indices.begin(), decoded.indices.end());
    }
    return decoded.indices;
  }

  // Per-vertex skinning matrices sum_k w_k * joints[j_k] over every
  // JOINTS_n/WEIGHTS_n set (weights renormalised to sum 1).
  std::vector<glm::dmat4> SkinMatrices(const tinygltf::Primitive& prim, const std::string& pfield,
                                       int skin, const std::vector<glm::dmat4>& joints, size_t n) {
    std::vector<glm::dmat4> m(n, glm::dmat4(0.0));
    std::vector<double> sum(n, 0.0);
    for (int set = 0;; ++set) {
      const std::string jn = "JOINTS_" + std::to_string(set), wn = "WEIGHTS_" + std::to_string(set);
      auto ji = prim.attributes.find(jn), wi = prim.attributes.find(wn);
      if (ji == prim.attributes.end() && wi == prim.attributes.end()) {
        if (set == 0)
          Fail(pfield + ".attributes: the node has skins[" + std::to_string(skin) +
               "] but the primitive has no JOINTS_0/WEIGHTS_0");
        break;
      }
      if (ji == prim.attributes.end() || wi == prim.attributes.end())
        Fail(pfield + ".attributes." + (ji == prim.attributes.end() ? jn : wn) + ": missing (" +
             (ji == prim.attributes.end() ? wn : jn) + " is present)");
      size_t jc, wc;
      const std::vector<double> jv = ReadAccessor(ji->second, pfield + ".attributes." + jn,
                                                  Use::kJoints, TINYGLTF_TYPE_VEC4, &jc);
      const std::vector<double> wv = ReadAccessor(wi->second, pfield + ".attributes." + wn,
                                                  Use::kWeights, TINYGLTF_TYPE_VEC4, &wc);
      if (jc != n || wc != n)
        Fail(AccessorField(pfield + ".attributes." + (jc != n ? jn : wn),
                           jc != n ? ji->second : wi->second) +
             ": count " + std::to_string(jc != n ? jc : wc) + ", expected " + std::to_string(n) +
             " (POSITION count)");
      for (size_t v = 0; v < n; ++v) {
        for (int k = 0; k < 4; ++k) {
          const double w = wv[v * 4 + k];
          if (w == 0.0) continue;
          if (w < 0.0)
            Fail(AccessorField(pfield + ".attributes." + wn, wi->second) + ": vertex " +
                 std::to_string(v) + " weight " + std::to_string(w) + " is negative");
          const double j = jv[v * 4 + k];
          if (j >= static_cast<double>(joints.size()))
            Fail(AccessorField(pfield + ".attributes." + jn, ji->second) + ": vertex " +
                 std::to_string(v) + " joint " + std::to_string(static_cast<long long>(j)) +
                 " out of range (skins[" + std::to_string(skin) + "] has " +
                 std::to_string(joints.size()) + " joints)");
          m[v] += w * joints[static_cast<size_t>(j)];
          sum[v] += w;
        }
      }
    }
    for (size_t v = 0; v < n; ++v) {
      if (!(sum[v] > 0.0))
        Fail(pfield + ".attributes.WEIGHTS_0: vertex " + std::to_string(v) +
             " has no non-zero weight (glTF requires weights summing to 1)");
      m[v] /= sum[v];
    }
    return m;
  }

  void AddPrimitive(int node_index, int mesh_index, int prim_index, const glm::dmat4& world,
                    int skin, const std::vector<glm::dmat4>& joints,
                    const std::vector<int>& coeff) {
    const tinygltf::Primitive& prim = model_.meshes[mesh_index].primitives[prim_index];
    const std::string pfield =
        "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(prim_index) + "]";
    draco_accessors_.clear();
    std::vector<uint32_t> draco_indices;
    bool draco = false;
    if (const json* pj = PrimitiveJson(mesh_index, prim_index)) {
      const json* ext = Find(*pj, "extensions");
      if (const json* dr = ext ? Find(*ext, "KHR_draco_mesh_compression") : nullptr) {
        // Draco decodes TRIANGLE_STRIP primitives to triangles (spec:
        // "Restrictions on geometry type").
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP)
          Fail(pfield + ".mode " + std::to_string(prim.mode) + " (" + ModeName(prim.mode) +
               "): KHR_draco_mesh_compression allows TRIANGLES (4) or TRIANGLE_STRIP (5)");
        draco_indices = DecodeDraco(prim, *dr, pfield);
        draco = true;
      }
    }
    if (!draco && prim.mode != TINYGLTF_MODE_TRIANGLES)
      Fail(pfield + ".mode " + std::to_string(prim.mode) + " (" + ModeName(prim.mode) +
           "): only TRIANGLES (4) is supported");
    auto attr = [&](const std::string& name) -> int {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int pos_acc = attr("POSITION");
    if (pos_acc < 0) Fail(pfield + ".attributes.POSITION: missing");
    size_t n = 0;
    const std::vector<double> pos = ReadAccessor(pos_acc, pfield + ".attributes.POSITION",
                                                 Use::kPosition, TINYGLTF_TYPE_VEC3, &n);
    std::vector<double> nrm, uv;
    if (attr("NORMAL") >= 0) {
      size_t cnt;
      nrm = ReadAccessor(attr("NORMAL"), pfield + ".attributes.NORMAL", Use::kNormal,
                         TINYGLTF_TYPE_VEC3, &cnt);
      if (cnt != n)
        Fail(AccessorField(pfield + ".attributes.NORMAL", attr("NORMAL")) + ": count " +
             std::to_string(cnt) + ", expected " + std::to_string(n) + " (POSITION count)");
    }
    if (prim.material >= static_cast<int>(model_.materials.size()))
      Fail(pfield + ".material " + std::to_string(prim.material) + " out of range (" +
           std::to_string(model_.materials.size()) + " materials)");
    // The UV set the base-colour texture samples, with its KHR_texture_transform.
    const UvSet uvset = prim.material >= 0 ? material_uv_[prim.material] : UvSet();
    const std::string uv_name = "TEXCOORD_" + std::to_string(uvset.tex_coord);
    if (attr(uv_name) >= 0) {
      size_t cnt;
      uv = ReadAccessor(attr(uv_name), pfield + ".attributes." + uv_name, Use::kTexcoord,
                        TINYGLTF_TYPE_VEC2, &cnt);
      if (cnt != n)
        Fail(AccessorField(pfield + ".attributes." + uv_name, attr(uv_name)) + ": count " +
             std::to_string(cnt) + ", expected " + std::to_string(n) + " (POSITION count)");
    } else if (uvset.tex_coord != 0) {
      Fail(pfield + ".attributes." + uv_name + ": missing (materials[" +
           std::to_string(prim.material) + "] samples its base-colour texture with texCoord " +
           std::to_string(uvset.tex_coord) + ")");
    }
    std::vector<uint32_t> idx;
    if (draco) {
      idx = std::move(draco_indices);
      if (idx.size() % 3 != 0)
        Fail(pfield + ".extensions.KHR_draco_mesh_compression: " + std::to_string(idx.size()) +
             " indices, not a multiple of 3");
      for (size_t i = 0; i < idx.size(); ++i)
        if (idx[i] >= n)
          Fail(pfield + ".extensions.KHR_draco_mesh_compression: index " + std::to_string(i) +
               " = " + std::to_string(idx[i]) + " out of range (" + std::to_string(n) +
               " vertices)");
    } else if (prim.indices >= 0) {
      size_t cnt;
      const std::vector<double> raw = ReadAccessor(prim.indices, pfield + ".indices", Use::kIndices,
                                                   TINYGLTF_TYPE_SCALAR, &cnt);
      if (cnt % 3 != 0)
        Fail(AccessorField(pfield + ".indices", prim.indices) + ": count " + std::to_string(cnt) +
             " is not a multiple of 3 (TRIANGLES)");
      idx.resize(cnt);
      for (size_t i = 0; i < cnt; ++i) {
        if (raw[i] >= static_cast<double>(n))
          Fail(AccessorField(pfield + ".indices", prim.indices) + ": index " + std::to_string(i) +
               " = " + std::to_string(static_cast<uint64_t>(raw[i])) + " out of range (" +
               std::to_string(n) + " vertices)");
        idx[i] = static_cast<uint32_t>(raw[i]);
      }
    } else {
      if (n % 3 != 0)
        Fail(AccessorField(pfield + ".attributes.POSITION", pos_acc) + ": non-indexed count " +
             std::to_string(n) + " is not a multiple of 3 (TRIANGLES)");
      idx.resize(n);
      for (size_t i = 0; i < n; ++i) idx[i] = static_cast<uint32_t>(i);
    }
    const size_t base = avatar_.positions.size();
    if (base + n > 0xFFFFFFF0ull) Fail(pfield + ": merged vertex count exceeds 32-bit indices");

    // Vertex transforms. Unskinned: the node's world matrix. Skinned (glTF
    // 2.0 section 3.7.3): the node's own transform is ignored and each vertex
    // gets sum_k w_k * world(joint_k) * inverseBind_k, i.e. the mesh is placed
    // in the pose the file's nodes describe (its rest pose; animations are not
    // read). Morph deltas are applied before skinning (section 3.7.2.2), so
    // they take the same matrix's linear part.
    const std::vector<glm::dmat4> skinned =
        skin >= 0 ? SkinMatrices(prim, pfield, skin, joints, n) : std::vector<glm::dmat4>();
    auto matrix = [&](size_t v) -> const glm::dmat4& {
      return skinned.empty() ? world : skinned[v];
    };
    std::vector<glm::dmat3> normal_ms;  // per vertex when skinned
    const glm::dmat3 world_normal_m = glm::transpose(glm::inverse(glm::dmat3(world)));
    size_t negative = 0;
    if (skinned.empty()) {
      negative = glm::determinant(glm::dmat3(world)) < 0.0 ? n : 0;
    } else {
      normal_ms.resize(n);
      for (size_t v = 0; v < n; ++v) {
        const glm::dmat3 l(skinned[v]);
        normal_ms[v] = glm::transpose(glm::inverse(l));
        negative += glm::determinant(l) < 0.0 ? 1 : 0;
      }
    }
    auto normal_m = [&](size_t v) -> const glm::dmat3& {
      return normal_ms.empty() ? world_normal_m : normal_ms[v];
    };
    // glTF: a negative-determinant transform reverses the winding (for a
    // skinned primitive, when most vertices' matrices are mirrored).
    const bool flipped = n > 0 && 2 * negative > n;

    for (size_t v = 0; v < n; ++v) {
      const glm::dvec4 w = matrix(v) * glm::dvec4(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2], 1.0);
      avatar_.positions.emplace_back(w.x, w.y, w.z);
      if (uv.empty()) {
        avatar_.uvs.emplace_back(0.0f);
      } else {
        const glm::dvec2 t = uvset.transform.Apply(glm::dvec2(uv[v * 2], uv[v * 2 + 1]));
        avatar_.uvs.emplace_back(static_cast<float>(t.x), static_cast<float>(t.y));
      }
    }
    const uint32_t material =
        prim.material >= 0 ? static_cast<uint32_t>(prim.material) : DefaultMaterial();
    PrimitiveRange range;
    range.first_triangle = static_cast<uint32_t>(avatar_.indices.size() / 3);
    range.triangle_count = static_cast<uint32_t>(idx.size() / 3);
    range.flipped = flipped;
    for (size_t t = 0; t < idx.size(); t += 3) {
      // Keep the merged mesh counter-clockwise-front.
      avatar_.indices.push_back(static_cast<uint32_t>(base + idx[t]));
      avatar_.indices.push_back(static_cast<uint32_t>(base + idx[t + (flipped ? 2 : 1)]));
      avatar_.indices.push_back(static_cast<uint32_t>(base + idx[t + (flipped ? 1 : 2)]));
      avatar_.triangle_material.push_back(material);
      avatar_.triangle_object.push_back(static_cast<uint32_t>(node_index));
    }
    ranges_[{node_index, prim_index}] = range;

    // Smooth area-weighted normals from the world-space triangles, used where
    // NORMAL is missing or degenerate.
    std::vector<glm::dvec3> smooth(n, glm::dvec3(0.0));
    for (size_t t = range.first_triangle * 3; t < avatar_.indices.size(); t += 3) {
      const uint32_t a = avatar_.indices[t], b = avatar_.indices[t + 1], c = avatar_.indices[t + 2];
      const glm::dvec3 pa(avatar_.positions[a]), pb(avatar_.positions[b]), pc(avatar_.positions[c]);
      const glm::dvec3 fn = glm::cross(pb - pa, pc - pa);  // length = 2 * area
      smooth[a - base] += fn;
      smooth[b - base] += fn;
      smooth[c - base] += fn;
    }
    // |normal_m * n| per vertex: morph normal deltas are divided by it so that
    // normalize(n0_world + sum w dn_world) == normalize(N (n0 + sum w dn)).
    std::vector<double> normal_scale(n, 1.0);
    for (size_t v = 0; v < n; ++v) {
      glm::dvec3 out(0.0);
      if (!nrm.empty()) {
        out = normal_m(v) * glm::dvec3(nrm[v * 3], nrm[v * 3 + 1], nrm[v * 3 + 2]);
        normal_scale[v] = glm::length(out);
      }
      if (nrm.empty() || !(normal_scale[v] > 0.0)) {
        out = smooth[v];
        normal_scale[v] = 1.0;
      }
      const double len = glm::length(out);
      avatar_.normals.push_back(len > 0.0 ? glm::vec3(out / len) : glm::vec3(0, 0, 1));
    }

    for (size_t k = 0; k < prim.targets.size(); ++k) {
      const std::string tfield = pfield + ".targets[" + std::to_string(k) + "]";
      const auto& target = prim.targets[k];
      std::vector<double> dp, dn;
      for (const auto& kv : target) {
        if (kv.first != "POSITION" && kv.first != "NORMAL") continue;  // TANGENT etc. unused
        size_t cnt;
        std::vector<double> data =
            ReadAccessor(kv.second, tfield + "." + kv.first,
                         kv.first == "POSITION" ? Use::kTargetPosition : Use::kTargetNormal,
                         TINYGLTF_TYPE_VEC3, &cnt);
        if (cnt != n)
          Fail(AccessorField(tfield + "." + kv.first, kv.second) + ": count " +
               std::to_string(cnt) + ", expected " + std::to_string(n) +
               " (the primitive's POSITION count)");
        (kv.first == "POSITION" ? dp : dn) = std::move(data);
      }
      TargetBuild& tb = builds_[coeff[k]];
      for (size_t v = 0; v < n; ++v) {
        glm::vec3 d_pos(0.0f), d_nrm(0.0f);
        if (!dp.empty())
          d_pos = glm::vec3(glm::dmat3(matrix(v)) *
                            glm::dvec3(dp[v * 3], dp[v * 3 + 1], dp[v * 3 + 2]));
        if (!dn.empty())
          d_nrm = glm::vec3(normal_m(v) * glm::dvec3(dn[v * 3], dn[v * 3 + 1], dn[v * 3 + 2]) /
                            normal_scale[v]);
        if (d_pos == glm::vec3(0.0f) && d_nrm == glm::vec3(0.0f)) continue;
        tb.vertices.push_back(static_cast<uint32_t>(base + v));
        tb.d_position.push_back(d_pos);
        tb.d_normal.push_back(d_nrm);
        tb.any_normal = tb.any_normal || d_nrm != glm::vec3(0.0f);
      }
    }
    draco_accessors_.clear();
  }

  void FinishTargets() {
    avatar_.targets.resize(builds_.size());
    for (size_t c = 0; c < builds_.size(); ++c) {
      MorphTarget& t = avatar_.targets[c];
      t.vertices = std::move(builds_[c].vertices);
      t.d_position = std::move(builds_[c].d_position);
      if (builds_[c].any_normal) t.d_normal = std::move(builds_[c].d_normal);
    }
    builds_.clear();
  }

  // ---- avatar_eval extras ------------------------------------------------

  void LoadExtras() {
    const json* extras = Find(doc_, "extras");
    const json* ae = extras ? Find(*extras, "avatar_eval") : nullptr;
    if (!ae) return;
    const std::string root = "extras.avatar_eval";
    if (!ae->is_object()) Fail(root + ": not an object");
    if (const json* v = Find(*ae, "version")) {
      if (!v->is_number_integer() || v->get<long long>() != 1)
        Fail(root + ".version " + v->dump() + ": only version 1 is supported");
    }
    if (const json* lms = Find(*ae, "landmarks")) {
      if (!lms->is_array()) Fail(root + ".landmarks: not an array");
      const std::string& generator = model_.asset.generator;
      if (generator.rfind("gltfpack", 0) == 0 && !lms->empty()) {
        // gltfpack reorders (and may merge) triangles and nodes, so the
        // anchors' node/primitive/triangle indices name other triangles.
        Warn(root + ".landmarks: " + std::to_string(lms->size()) +
             " anchors dropped: asset.generator '" + generator +
             "' reorders triangles, so their triangle indices are no longer valid (anchor this "
             "mesh again, e.g. with a landmark sidecar)");
      } else {
        for (size_t i = 0; i < lms->size(); ++i)
          avatar_.landmarks.push_back(ParseLandmark((*lms)[i], i));
        CheckAnchorPositions(*lms);
      }
    }
    if (const json* lc = Find(*ae, "lipContact")) {
      if (model_.asset.generator.rfind("gltfpack", 0) == 0)
        Warn(root + ".lipContact: dropped: asset.generator '" + model_.asset.generator +
             "' reorders vertices, so its vertex indices are no longer valid");
      else
        avatar_.lip_contact = ParseLipContact(*lc, root + ".lipContact");
    }
    if (const json* tb = Find(*ae, "textureBasis"); tb && options_.load_texture_basis) {
      const std::string field = root + ".textureBasis";
      const json* uri = Find(*tb, "uri");
      if (!uri || !uri->is_string()) Fail(field + ".uri: missing or not a string");
      int texture = 0;
      if (const json* t = Find(*tb, "texture")) {
        if (!t->is_number_integer()) Fail(field + ".texture " + t->dump() + ": not an integer");
        texture = t->get<int>();
      }
      if (texture < 0 || texture >= static_cast<int>(avatar_.textures.size()))
        Fail(field + ".texture " + std::to_string(texture) + ": out of range (" +
             std::to_string(avatar_.textures.size()) + " textures)");
      avatar_.texture_basis =
          ReadTextureBasis(dir_ + UrlDecode(uri->get<std::string>()), avatar_, texture);
    }
  }

  // lipContact: vertex indices into the merged vertex list (Avatar::positions:
  // scene nodes depth-first, each node's primitives in order, accessor order).
  LipContact ParseLipContact(const json& j, const std::string& field) const {
    if (!j.is_object()) Fail(field + ": not an object");
    LipContact lc;
    const long long nv = static_cast<long long>(avatar_.positions.size());
    auto number = [&](const json* v, const std::string& f) -> double {
      if (!v) Fail(f + ": missing");
      if (!v->is_number() || !std::isfinite(v->get<double>()))
        Fail(f + " " + v->dump() + ": not a finite number");
      return v->get<double>();
    };
    auto integer = [&](const json& v, const std::string& f, long long lo, long long hi,
                       const char* what) -> long long {
      if (!v.is_number_integer()) Fail(f + " " + v.dump() + ": not an integer");
      const long long x = v.get<long long>();
      if (x < lo || x >= hi)
        Fail(f + ": " + what + " " + std::to_string(x) + " outside [" + std::to_string(lo) + ", " +
             std::to_string(hi) + ")");
      return x;
    };

    const json* dir = Find(j, "direction");
    if (!dir || !dir->is_array() || dir->size() != 3)
      Fail(field + ".direction: expected an array of 3 numbers");
    glm::dvec3 d;
    for (int k = 0; k < 3; ++k)
      d[k] = number(&(*dir)[k], field + ".direction[" + std::to_string(k) + "]");
    const double len = glm::length(d);
    if (std::abs(len - 1.0) > 1e-4)
      Fail(field + ".direction " + dir->dump() + ": length " + std::to_string(len) +
           ", expected a unit vector (within 1e-4)");
    lc.direction = glm::vec3(d / len);

    const double g0 = number(Find(j, "sealGap"), field + ".sealGap");
    const double g1 = number(Find(j, "openGap"), field + ".openGap");
    if (g0 < 0.0) Fail(field + ".sealGap " + std::to_string(g0) + ": must be >= 0 (metres)");
    if (!(g0 < g1))
      Fail(field + ".openGap " + std::to_string(g1) + ": must be greater than sealGap " +
           std::to_string(g0));
    lc.seal_gap = static_cast<float>(g0);
    lc.open_gap = static_cast<float>(g1);

    const json* pairs = Find(j, "pairs");
    if (!pairs || !pairs->is_array() || pairs->empty())
      Fail(field + ".pairs: missing, not an array or empty");
    for (size_t i = 0; i < pairs->size(); ++i) {
      const std::string f = field + ".pairs[" + std::to_string(i) + "]";
      const json& e = (*pairs)[i];
      if (!e.is_array() || e.size() != 2)
        Fail(f + " " + e.dump() + ": expected [upper, lower] vertex indices");
      std::array<uint32_t, 2> pr;
      for (int k = 0; k < 2; ++k)
        pr[k] = static_cast<uint32_t>(
            integer(e[k], f + "[" + std::to_string(k) + "]", 0, nv, "vertex"));
      if (pr[0] == pr[1])
        Fail(f + ": upper and lower are the same vertex " + std::to_string(pr[0]));
      lc.pairs.push_back(pr);
    }

    const json* inf = Find(j, "influence");
    if (!inf || !inf->is_array()) Fail(field + ".influence: missing or not an array");
    const long long np = static_cast<long long>(lc.pairs.size());
    for (size_t i = 0; i < inf->size(); ++i) {
      const std::string f = field + ".influence[" + std::to_string(i) + "]";
      const json& e = (*inf)[i];
      if (!e.is_array() || e.size() != 4)
        Fail(f + " " + e.dump() + ": expected [vertex, pair, side, weight]");
      LipInfluence in;
      in.vertex = static_cast<uint32_t>(integer(e[0], f + "[0]", 0, nv, "vertex"));
      in.pair = static_cast<uint32_t>(integer(e[1], f + "[1]", 0, np, "pair"));
      in.side = static_cast<uint8_t>(integer(e[2], f + "[2]", 0, 2, "side (0 upper, 1 lower)"));
      const double w = number(&e[3], f + "[3]");
      if (w < 0.0 || w > 1.0) Fail(f + "[3]: weight " + std::to_string(w) + " outside [0, 1]");
      in.weight = static_cast<float>(w);
      lc.influence.push_back(in);
    }
    return lc;
  }

  // A landmark may carry `position`: its neutral world point in metres when
  // the anchors were made. If any anchor now lands more than 0.5 mm from it
  // (far beyond 14-bit quantization of a head, ~0.04 mm) the mesh was changed
  // under the anchors (e.g. triangles reordered by a tool) and all anchors are
  // dropped with a warning rather than kept wrong.
  void CheckAnchorPositions(const json& lms) {
    const double kTolerance = 5e-4;
    for (size_t i = 0; i < lms.size() && i < avatar_.landmarks.size(); ++i) {
      const json* p = Find(lms[i], "position");
      if (!p) continue;
      const std::string field = "extras.avatar_eval.landmarks[" + std::to_string(i) + "].position";
      if (!p->is_array() || p->size() != 3 || !(*p)[0].is_number() || !(*p)[1].is_number() ||
          !(*p)[2].is_number())
        Fail(field + " " + p->dump() + ": expected an array of 3 numbers");
      const glm::dvec3 want((*p)[0].get<double>(), (*p)[1].get<double>(), (*p)[2].get<double>());
      const LandmarkAnchor& a = avatar_.landmarks[i];
      glm::dvec3 got(0.0);
      for (int k = 0; k < 3; ++k)
        got += static_cast<double>(a.barycentric[k]) *
               glm::dvec3(avatar_.positions[avatar_.indices[a.triangle * 3 + k]]);
      const double d = glm::length(got - want);
      if (d > kTolerance) {
        Warn(field + ": the anchor lies " + std::to_string(d * 1000.0) +
             " mm from it (more than 0.5 mm): the mesh changed under the anchors (reordered "
             "triangles?); all " +
             std::to_string(avatar_.landmarks.size()) + " anchors dropped");
        avatar_.landmarks.clear();
        return;
      }
    }
  }

  LandmarkAnchor ParseLandmark(const json& j, size_t i) const {
    const std::string field = "extras.avatar_eval.landmarks[" + std::to_string(i) + "]";
    if (!j.is_object()) Fail(field + ": not an object");
    auto get_int = [&](const char* key, int def, bool required) -> int {
      const json* v = Find(j, key);
      if (!v) {
        if (required) Fail(field + "." + key + ": missing");
        return def;
      }
      if (!v->is_number_integer()) Fail(field + "." + key + " " + v->dump() + ": not an integer");
      return v->get<int>();
    };
    const int node = get_int("node", 0, true);
    const int prim = get_int("primitive", 0, false);
    const int tri = get_int("triangle", 0, true);
    auto it = ranges_.find({node, prim});
    if (it == ranges_.end())
      Fail(field + ": node " + std::to_string(node) + " primitive " + std::to_string(prim) +
           ": no such mesh primitive in the scene");
    if (tri < 0 || static_cast<uint32_t>(tri) >= it->second.triangle_count)
      Fail(field + ".triangle " + std::to_string(tri) + ": out of range (the primitive has " +
           std::to_string(it->second.triangle_count) + " triangles)");
    LandmarkAnchor a;
    a.triangle = it->second.first_triangle + static_cast<uint32_t>(tri);
    const json* b = Find(j, "barycentric");
    if (!b || !b->is_array() || b->size() != 3)
      Fail(field + ".barycentric: expected an array of 3 numbers");
    for (int k = 0; k < 3; ++k) {
      if (!(*b)[k].is_number())
        Fail(field + ".barycentric[" + std::to_string(k) + "]: not a number");
      a.barycentric[k] = (*b)[k].get<float>();
    }
    if (it->second.flipped) std::swap(a.barycentric[1], a.barycentric[2]);
    if (const json* r = Find(j, "region"); r && r->is_string()) a.region = r->get<std::string>();
    if (const json* nm = Find(j, "name"); nm && nm->is_string()) a.name = nm->get<std::string>();
    return a;
  }

  const std::string path_;
  const std::string dir_;  // with trailing '/', or empty
  const LoadOptions options_;
  std::string bytes_;
  bool binary_ = false;
  uint64_t glb_bin_size_ = 0;
  json doc_;
  tinygltf::Model model_;
  Avatar avatar_;
  int default_material_ = -1;
  std::vector<bool> visited_;
  std::unordered_map<std::string, int> coefficient_of_;
  std::vector<TargetBuild> builds_;
  std::map<std::pair<int, int>, PrimitiveRange> ranges_;
  std::vector<glm::dmat4> node_world_;                       // NodeWorld's cache
  std::vector<UvSet> material_uv_;                           // by material
  std::set<int> fallback_buffers_;                           // EXT_meshopt_compression, no data
  std::map<int, std::vector<unsigned char>> decoded_views_;  // by bufferView
  // KHR_draco_mesh_compression: the current primitive's decoded accessors
  // (values already normalized as the accessor says), by accessor index.
  std::map<int, std::vector<double>> draco_accessors_;
};

}  // namespace

Avatar LoadAvatar(const std::string& path, const LoadOptions& options) {
  if (IsNeuralAvatarPath(path)) return LoadNeuralAvatar(path, options);
  if (IsTemplateMeshPath(path)) {
    TemplateOptions t;
    t.descriptor = options.avatar_descriptor;
    return LoadTemplateAvatar(path, t);
  }
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".gltf" && ext != ".glb")
    throw InputError(path + ": avatar file extension '" + ext +
                     "': expected .gltf, .glb (glTF 2.0), .obj, .ply (template mesh) or .json "
                     "(neural avatar)");
  return Loader(path, options).Load();
}

}  // namespace ae
