#include "decoder/gltf_loader.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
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
#include "decoder/texture_basis.h"

namespace ae {
namespace {

using json = nlohmann::json;

// Extensions whose content we decode (or that change nothing we read).
const char* const kSupportedRequired[] = {"KHR_mesh_quantization", "KHR_lights_punctual"};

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
enum class Use { kPosition, kNormal, kTexcoord, kTargetPosition, kTargetNormal, kIndices };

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

float SrgbToLinear(float s) {
  return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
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
        bool ok = false;
        for (const char* s : kSupportedRequired) ok = ok || name == s;
        if (!ok)
          Fail("extensionsRequired[" + std::to_string(i) + "] '" + name +
               "': extension not supported (supported: KHR_mesh_quantization, "
               "KHR_lights_punctual)");
      }
    }
    if (const json* buffers = Find(doc_, "buffers")) {
      for (size_t i = 0; buffers->is_array() && i < buffers->size(); ++i) {
        const json& b = (*buffers)[i];
        const std::string field = "buffers[" + std::to_string(i) + "]";
        if (!b.is_object() || !Find(b, "byteLength") || !b["byteLength"].is_number_unsigned())
          Fail(field + ".byteLength: missing or not a non-negative integer");
        const unsigned long long want = b["byteLength"].get<unsigned long long>();
        const json* uri = Find(b, "uri");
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
        const json* uri = Find((*images)[i], "uri");
        if (!uri || !uri->is_string() || IsDataUri(uri->get<std::string>())) continue;
        const std::string u = uri->get<std::string>();
        if (FileSize(dir_ + UrlDecode(u)) < 0)
          throw IoError(path_ + ": images[" + std::to_string(i) + "].uri '" + u +
                        "': image file not found (" + dir_ + UrlDecode(u) + ")");
      }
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
    for (size_t t = 0; t < model_.textures.size(); ++t) {
      const int src = model_.textures[t].source;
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
      OIIO::Filesystem::IOMemReader mem(b.data(), b.size());
      auto in = OIIO::ImageInput::open("image.exr", nullptr, &mem);
      if (!in) Fail(field + ": cannot decode EXR: " + OneLine(OIIO::geterror()));
      const OIIO::ImageSpec& spec = in->spec();
      const int nch = spec.nchannels;
      if (spec.width <= 0 || spec.height <= 0 || nch < 1)
        Fail(field + ": EXR has no pixels or channels");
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
      AddMesh(index, node.mesh, world);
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

  void AddMesh(int node_index, int mesh_index, const glm::dmat4& world) {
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
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
      AddPrimitive(node_index, mesh_index, static_cast<int>(p), world, coeff);
  }

  void AddPrimitive(int node_index, int mesh_index, int prim_index, const glm::dmat4& world,
                    const std::vector<int>& coeff) {
    const tinygltf::Primitive& prim = model_.meshes[mesh_index].primitives[prim_index];
    const std::string pfield =
        "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(prim_index) + "]";
    if (prim.mode != TINYGLTF_MODE_TRIANGLES)
      Fail(pfield + ".mode " + std::to_string(prim.mode) + " (" + ModeName(prim.mode) +
           "): only TRIANGLES (4) is supported");
    auto attr = [&](const char* name) -> int {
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
    if (attr("TEXCOORD_0") >= 0) {
      size_t cnt;
      uv = ReadAccessor(attr("TEXCOORD_0"), pfield + ".attributes.TEXCOORD_0", Use::kTexcoord,
                        TINYGLTF_TYPE_VEC2, &cnt);
      if (cnt != n)
        Fail(AccessorField(pfield + ".attributes.TEXCOORD_0", attr("TEXCOORD_0")) + ": count " +
             std::to_string(cnt) + ", expected " + std::to_string(n) + " (POSITION count)");
    }
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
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

    const glm::dmat3 linear(world);
    const glm::dmat3 normal_m = glm::transpose(glm::inverse(linear));
    const bool flipped = glm::determinant(linear) < 0.0;

    for (size_t v = 0; v < n; ++v) {
      const glm::dvec4 w = world * glm::dvec4(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2], 1.0);
      avatar_.positions.emplace_back(w.x, w.y, w.z);
      avatar_.uvs.push_back(
          uv.empty() ? glm::vec2(0.0f)
                     : glm::vec2(static_cast<float>(uv[v * 2]), static_cast<float>(uv[v * 2 + 1])));
    }
    const uint32_t material =
        prim.material >= 0 && prim.material < static_cast<int>(model_.materials.size())
            ? static_cast<uint32_t>(prim.material)
            : DefaultMaterial();
    if (prim.material >= static_cast<int>(model_.materials.size()))
      Fail(pfield + ".material " + std::to_string(prim.material) + " out of range (" +
           std::to_string(model_.materials.size()) + " materials)");
    PrimitiveRange range;
    range.first_triangle = static_cast<uint32_t>(avatar_.indices.size() / 3);
    range.triangle_count = static_cast<uint32_t>(idx.size() / 3);
    range.flipped = flipped;
    for (size_t t = 0; t < idx.size(); t += 3) {
      // glTF: a negative-determinant transform reverses the winding; keep the
      // merged mesh counter-clockwise-front.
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
        out = normal_m * glm::dvec3(nrm[v * 3], nrm[v * 3 + 1], nrm[v * 3 + 2]);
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
          d_pos = glm::vec3(linear * glm::dvec3(dp[v * 3], dp[v * 3 + 1], dp[v * 3 + 2]));
        if (!dn.empty())
          d_nrm = glm::vec3(normal_m * glm::dvec3(dn[v * 3], dn[v * 3 + 1], dn[v * 3 + 2]) /
                            normal_scale[v]);
        if (d_pos == glm::vec3(0.0f) && d_nrm == glm::vec3(0.0f)) continue;
        tb.vertices.push_back(static_cast<uint32_t>(base + v));
        tb.d_position.push_back(d_pos);
        tb.d_normal.push_back(d_nrm);
        tb.any_normal = tb.any_normal || d_nrm != glm::vec3(0.0f);
      }
    }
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
      for (size_t i = 0; i < lms->size(); ++i)
        avatar_.landmarks.push_back(ParseLandmark((*lms)[i], i));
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
};

}  // namespace

Avatar LoadAvatar(const std::string& path, const LoadOptions& options) {
  return Loader(path, options).Load();
}

}  // namespace ae
