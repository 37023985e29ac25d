// Test helper: builds small glTF models in memory with tinygltf and writes
// them with tinygltf's own writer (.gltf + .bin, or .glb).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

namespace ae::test {

// nlohmann::json -> tinygltf::Value (for extras and extensions).
inline tinygltf::Value ToValue(const nlohmann::json& j) {
  if (j.is_object()) {
    tinygltf::Value::Object o;
    for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = ToValue(it.value());
    return tinygltf::Value(o);
  }
  if (j.is_array()) {
    tinygltf::Value::Array a;
    for (const auto& e : j) a.push_back(ToValue(e));
    return tinygltf::Value(a);
  }
  if (j.is_string()) return tinygltf::Value(j.get<std::string>());
  if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
  if (j.is_number_integer()) return tinygltf::Value(j.get<int>());
  if (j.is_number()) return tinygltf::Value(j.get<double>());
  return tinygltf::Value();
}

class GltfBuilder {
 public:
  GltfBuilder() {
    model_.asset.version = "2.0";
    model_.buffers.emplace_back();
    model_.scenes.emplace_back();
    model_.defaultScene = 0;
  }

  tinygltf::Model& model() { return model_; }

  // Appends raw bytes as a new bufferView (4-byte aligned) and returns it.
  int AddView(const void* data, size_t bytes, size_t stride = 0) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.byteStride = stride;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  int AddAccessor(int view, int component_type, int type, size_t count, bool normalized = false,
                  size_t byte_offset = 0) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = byte_offset;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.normalized = normalized;
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  template <typename T>
  int Add(const std::vector<T>& values, int component_type, int type, bool normalized = false) {
    const int nc = type == TINYGLTF_TYPE_SCALAR ? 1 : type;  // VEC2/3/4 codes are 2/3/4
    const int view = AddView(values.data(), values.size() * sizeof(T));
    return AddAccessor(view, component_type, type, values.size() / nc, normalized);
  }
  int AddVec3(const std::vector<float>& v) {
    return Add(v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
  }
  int AddVec2(const std::vector<float>& v) {
    return Add(v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2);
  }
  int AddIndices(const std::vector<uint16_t>& v) {
    return Add(v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR);
  }

  static tinygltf::Primitive Primitive(int position, int indices = -1, int normal = -1,
                                       int texcoord = -1, int material = -1) {
    tinygltf::Primitive p;
    p.attributes["POSITION"] = position;
    if (normal >= 0) p.attributes["NORMAL"] = normal;
    if (texcoord >= 0) p.attributes["TEXCOORD_0"] = texcoord;
    p.indices = indices;
    p.material = material;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    return p;
  }

  int AddMesh(const std::vector<tinygltf::Primitive>& prims, const std::string& name = "",
              const std::vector<std::string>& target_names = {}) {
    tinygltf::Mesh m;
    m.name = name;
    m.primitives = prims;
    if (!target_names.empty()) m.extras = ToValue({{"targetNames", target_names}});
    model_.meshes.push_back(m);
    return static_cast<int>(model_.meshes.size()) - 1;
  }

  // Adds a node; a root node (parent < 0) joins the default scene.
  int AddNode(int mesh, int parent = -1) {
    tinygltf::Node n;
    n.mesh = mesh;
    model_.nodes.push_back(n);
    const int index = static_cast<int>(model_.nodes.size()) - 1;
    if (parent < 0) {
      model_.scenes[0].nodes.push_back(index);
    } else {
      model_.nodes[parent].children.push_back(index);
    }
    return index;
  }

  // With `keep_image_uris`, images are not encoded: their uri is written as
  // is (the test writes the image file itself, e.g. an EXR).
  bool Write(const std::string& path, bool binary, bool keep_image_uris = false) {
    tinygltf::TinyGLTF gltf;
    if (keep_image_uris) gltf.SetImageWriter(&KeepUri, nullptr);
    return gltf.WriteGltfSceneToFile(&model_, path, /*embedImages=*/false,
                                     /*embedBuffers=*/binary, /*prettyPrint=*/true, binary);
  }

 private:
  static bool KeepUri(const std::string*, const std::string*, const tinygltf::Image* image, bool,
                      std::string* out_uri, void*) {
    *out_uri = image->uri;
    return true;
  }

  tinygltf::Model model_;
};

// A unit quad in the z = 0 plane: 4 vertices, 2 triangles, normals +Z.
inline const std::vector<float>& QuadPositions() {
  static const std::vector<float> p = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  return p;
}
inline const std::vector<uint16_t>& QuadIndices() {
  static const std::vector<uint16_t> i = {0, 1, 2, 0, 2, 3};
  return i;
}

}  // namespace ae::test
