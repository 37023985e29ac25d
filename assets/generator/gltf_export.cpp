#include "assets/generator/gltf_export.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>

#include <tiny_gltf.h>

#include "assets/arkit.h"
#include "assets/generator/landmark_scheme.h"
#include "decoder/error.h"

namespace ae::assets {
namespace {

using tinygltf::Value;

struct Writer {
  tinygltf::Model m;

  Writer() {
    m.buffers.emplace_back();
    m.asset.version = "2.0";
    m.asset.generator = "avatar-eval ae_make_avatars";
  }

  int View(const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& buf = m.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.target = target;
    const unsigned char* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    m.bufferViews.push_back(v);
    return static_cast<int>(m.bufferViews.size() - 1);
  }

  template <int N>
  static void MinMax(const std::vector<float>& v, tinygltf::Accessor* a) {
    a->minValues.assign(N, std::numeric_limits<double>::max());
    a->maxValues.assign(N, -std::numeric_limits<double>::max());
    for (size_t i = 0; i < v.size(); ++i) {
      a->minValues[i % N] = std::min(a->minValues[i % N], static_cast<double>(v[i]));
      a->maxValues[i % N] = std::max(a->maxValues[i % N], static_cast<double>(v[i]));
    }
  }

  int FloatAccessor(const std::vector<float>& v, int type, int comps, bool minmax) {
    tinygltf::Accessor a;
    a.bufferView = View(v.data(), v.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = v.size() / comps;
    a.type = type;
    if (minmax) {
      if (comps == 3)
        MinMax<3>(v, &a);
      else
        MinMax<2>(v, &a);
    }
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  }

  int IndexAccessor(const std::vector<uint32_t>& v) {
    tinygltf::Accessor a;
    a.bufferView = View(v.data(), v.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.count = v.size();
    a.type = TINYGLTF_TYPE_SCALAR;
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  }

  // A sparse VEC3 accessor over `count` elements (zeros elsewhere).
  int SparseVec3(size_t count, const std::vector<uint32_t>& idx, const std::vector<float>& values) {
    tinygltf::Accessor a;
    a.bufferView = -1;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = count;
    a.type = TINYGLTF_TYPE_VEC3;
    std::vector<float> with_zero = values;
    with_zero.insert(with_zero.end(), {0.0f, 0.0f, 0.0f});
    MinMax<3>(with_zero, &a);
    a.sparse.isSparse = true;
    a.sparse.count = static_cast<int>(idx.size());
    a.sparse.indices.bufferView = View(idx.data(), idx.size() * 4, 0);
    a.sparse.indices.byteOffset = 0;
    a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.sparse.values.bufferView = View(values.data(), values.size() * 4, 0);
    a.sparse.values.byteOffset = 0;
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  }
};

std::vector<double> Vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
std::vector<double> Quat(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }

Value Arr(const std::vector<double>& v) {
  Value::Array a;
  for (double x : v) a.emplace_back(x);
  return Value(std::move(a));
}

struct MaterialLook {
  glm::dvec4 factor{1.0};
  bool textured = false;
  double roughness = 0.5;
};

MaterialLook Look(int m, const Identity& id) {
  MaterialLook l;
  switch (m) {
    case kSkin:
      l.textured = true;
      l.roughness = 0.34;
      break;
    case kLips:
      l.textured = true;
      l.roughness = 0.34;
      break;  // = skin: no seam in the highlight
    case kSclera:
      l.factor = {0.46, 0.43, 0.40, 1.0};
      l.roughness = 0.15;
      break;
    case kIris:
      l.factor = glm::dvec4(id.iris, 1.0);
      l.roughness = 0.20;
      break;
    case kPupil:
      l.factor = {0.008, 0.007, 0.007, 1.0};
      l.roughness = 0.10;
      break;
    case kTeeth:
      l.factor = {0.40, 0.37, 0.31, 1.0};
      l.roughness = 0.30;
      break;
    case kTongue:
      l.factor = {0.42, 0.11, 0.11, 1.0};
      l.roughness = 0.35;
      break;
    default:  // mouth cavity: wet and dark; a low roughness keeps the white
              // Blinn-Phong highlight small instead of a grey sheen
      l.factor = {0.05, 0.010, 0.010, 1.0};
      l.roughness = 0.22;
      break;
  }
  return l;
}

}  // namespace

ExportStats WriteAvatarGltf(const std::string& dir, const BuiltAvatar& avatar) {
  const std::string& name = avatar.identity.name;
  Writer w;
  tinygltf::Model& m = w.m;
  ExportStats stats;
  const auto& names = ArkitNames();

  m.images.emplace_back();
  m.images[0].uri = name + "_albedo.png";
  m.images[0].mimeType = "image/png";
  m.images[0].name = name + "_albedo";
  tinygltf::Sampler smp;
  smp.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  smp.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  m.samplers.push_back(smp);
  tinygltf::Texture tex;
  tex.source = 0;
  tex.sampler = 0;
  m.textures.push_back(tex);

  // landmark (surface, triangle) -> (node, local triangle)
  std::map<std::pair<int, uint32_t>, std::pair<int, uint32_t>> tri_map;

  // surface 0 vertex -> its copies in the merged vertex order the loader
  // builds (nodes 0..kMaterialCount-1 in scene order, one primitive each).
  std::vector<std::vector<uint32_t>> copies(avatar.surfaces[0].positions.size());

  tinygltf::Scene scene;
  scene.name = name;
  for (int mat = 0; mat < kMaterialCount; ++mat) {
    const MaterialLook look = Look(mat, avatar.identity);
    tinygltf::Material gm;
    gm.name = MaterialName(mat);
    gm.pbrMetallicRoughness.baseColorFactor = {look.factor.x, look.factor.y, look.factor.z,
                                               look.factor.w};
    if (look.textured) gm.pbrMetallicRoughness.baseColorTexture.index = 0;
    gm.pbrMetallicRoughness.metallicFactor = 0.0;
    gm.pbrMetallicRoughness.roughnessFactor = look.roughness;
    m.materials.push_back(gm);

    std::vector<float> pos, nrm, uv;
    std::vector<uint32_t> idx;
    std::vector<std::vector<uint32_t>> t_idx(kArkitCount);
    std::vector<std::vector<float>> t_dp(kArkitCount), t_dn(kArkitCount);
    uint32_t local_tri = 0;
    for (size_t si = 0; si < avatar.surfaces.size(); ++si) {
      const Surface& s = avatar.surfaces[si];
      std::vector<int64_t> remap(s.positions.size(), -1);
      std::vector<uint32_t> used;
      for (size_t t = 0; t < s.triangle_count(); ++t) {
        if (s.triangle_material[t] != mat) continue;
        for (int k = 0; k < 3; ++k) {
          const uint32_t v = s.indices[3 * t + k];
          if (remap[v] < 0) {
            remap[v] = 0;
            used.push_back(v);
          }
        }
      }
      std::sort(used.begin(), used.end());
      const uint32_t base = static_cast<uint32_t>(pos.size() / 3);
      for (size_t k = 0; k < used.size(); ++k) {
        const uint32_t v = used[k];
        remap[v] = base + static_cast<int64_t>(k);
        if (si == 0) copies[v].push_back(static_cast<uint32_t>(stats.vertices + base + k));
        for (int c = 0; c < 3; ++c) {
          pos.push_back(static_cast<float>(s.positions[v][c]));
          nrm.push_back(static_cast<float>(s.normals[v][c]));
        }
        uv.push_back(static_cast<float>(s.uvs[v].x));
        uv.push_back(static_cast<float>(s.uvs[v].y));
      }
      for (size_t t = 0; t < s.triangle_count(); ++t) {
        if (s.triangle_material[t] != mat) continue;
        for (int k = 0; k < 3; ++k)
          idx.push_back(static_cast<uint32_t>(remap[s.indices[3 * t + k]]));
        tri_map[{static_cast<int>(si), static_cast<uint32_t>(t)}] = {mat, local_tri++};
      }
      for (int c = 0; c < kArkitCount; ++c) {
        const SparseTarget& st = s.targets[c];
        for (size_t k = 0; k < st.vertices.size(); ++k) {
          const int64_t nv = remap[st.vertices[k]];
          if (nv < 0) continue;
          t_idx[c].push_back(static_cast<uint32_t>(nv));
          for (int q = 0; q < 3; ++q) {
            t_dp[c].push_back(st.d_position[k][q]);
            t_dn[c].push_back(st.d_normal[k][q]);
          }
        }
      }
    }
    if (idx.empty()) throw ae::InternalError(name + ": material " + gm.name + " has no triangles");
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = mat;
    const size_t nv = pos.size() / 3;
    prim.attributes["POSITION"] = w.FloatAccessor(pos, TINYGLTF_TYPE_VEC3, 3, true);
    prim.attributes["NORMAL"] = w.FloatAccessor(nrm, TINYGLTF_TYPE_VEC3, 3, false);
    prim.attributes["TEXCOORD_0"] = w.FloatAccessor(uv, TINYGLTF_TYPE_VEC2, 2, false);
    prim.indices = w.IndexAccessor(idx);
    Value::Array target_names;
    for (int c = 0; c < kArkitCount; ++c) {
      if (t_idx[c].empty()) continue;
      std::map<std::string, int> target;
      target["POSITION"] = w.SparseVec3(nv, t_idx[c], t_dp[c]);
      target["NORMAL"] = w.SparseVec3(nv, t_idx[c], t_dn[c]);
      prim.targets.push_back(target);
      target_names.emplace_back(names[c]);
    }
    if (mat == kSkin && static_cast<int>(target_names.size()) != kArkitCount)
      throw ae::InternalError(name + ": skin mesh carries " + std::to_string(target_names.size()) +
                              " targets, not all 52 (coefficient order would change)");
    tinygltf::Mesh mesh;
    mesh.name = gm.name;
    mesh.primitives.push_back(prim);
    Value::Object extras;
    extras["targetNames"] = Value(std::move(target_names));
    mesh.extras = Value(std::move(extras));
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = gm.name;
    node.mesh = mat;
    m.nodes.push_back(node);
    scene.nodes.push_back(mat);
    stats.triangles += static_cast<int>(idx.size() / 3);
    stats.vertices += static_cast<int>(nv);
    ++stats.meshes;
  }

  // Camera.
  {
    tinygltf::Camera cam;
    cam.type = "perspective";
    cam.name = "frontal";
    cam.perspective.aspectRatio = 1.5;
    cam.perspective.yfov = avatar.yfov;
    cam.perspective.znear = 0.05;
    cam.perspective.zfar = 10.0;
    m.cameras.push_back(cam);
    tinygltf::Node node;
    node.name = "camera";
    node.camera = 0;
    node.translation = Vec(avatar.camera.translation);
    node.rotation = Quat(avatar.camera.rotation);
    m.nodes.push_back(node);
    scene.nodes.push_back(static_cast<int>(m.nodes.size() - 1));
  }
  // Lights (KHR_lights_punctual).
  {
    Value::Array lights;
    for (size_t i = 0; i < avatar.lights.size(); ++i) {
      const BuiltLight& l = avatar.lights[i];
      Value::Object o;
      o["name"] = Value(l.name);
      o["type"] = Value(std::string("directional"));
      o["color"] = Arr(Vec(l.color));
      o["intensity"] = Value(l.intensity);
      lights.emplace_back(std::move(o));
      tinygltf::Node node;
      node.name = "light_" + l.name;
      node.translation = Vec(l.pose.translation);
      node.rotation = Quat(l.pose.rotation);
      Value::Object ext;
      ext["light"] = Value(static_cast<int>(i));
      node.extensions["KHR_lights_punctual"] = Value(std::move(ext));
      m.nodes.push_back(node);
      scene.nodes.push_back(static_cast<int>(m.nodes.size() - 1));
    }
    Value::Object ext;
    ext["lights"] = Value(std::move(lights));
    m.extensions["KHR_lights_punctual"] = Value(std::move(ext));
    m.extensionsUsed.push_back("KHR_lights_punctual");
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  // avatar_eval extras.
  {
    Value::Object ae;
    ae["version"] = Value(1);
    Value::Object basis;
    basis["uri"] = Value(name + "_basis.exr");
    basis["texture"] = Value(0);
    ae["textureBasis"] = Value(std::move(basis));
    ae["landmarkScheme"] = Value(std::string("../landmark_scheme.json"));
    Value::Array lms;
    for (const Anchor& a : avatar.landmarks) {
      const auto it = tri_map.find({a.surface, a.triangle});
      if (it == tri_map.end()) throw ae::InternalError(name + ": landmark " + a.name + " lost");
      Value::Object o;
      o["name"] = Value(a.name);
      o["region"] = Value(a.region);
      o["node"] = Value(it->second.first);
      o["primitive"] = Value(0);
      o["triangle"] = Value(static_cast<int>(it->second.second));
      o["barycentric"] = Arr(Vec(a.barycentric));
      lms.emplace_back(std::move(o));
    }
    ae["landmarks"] = Value(std::move(lms));
    {
      const LipSeam& ls = avatar.lip_seam;
      Value::Object lc;
      lc["direction"] = Arr(Vec(ls.direction));
      lc["sealGap"] = Value(ls.seal_gap);
      lc["openGap"] = Value(ls.open_gap);
      // A seam vertex may be in the skin and the lips meshes (near the
      // corners); its copies move alike, the pair names the first.
      auto first = [&](uint32_t v) {
        if (copies[v].empty())
          throw ae::InternalError(name + ": lip seam vertex " + std::to_string(v) +
                                  " is in no mesh");
        return static_cast<int>(copies[v][0]);
      };
      Value::Array pairs;
      for (const auto& p : ls.pairs)
        pairs.emplace_back(Value::Array{Value(first(p.first)), Value(first(p.second))});
      lc["pairs"] = Value(std::move(pairs));
      // Every copy of an influenced vertex moves (skin and lips meshes share
      // the vermilion border), so no crack opens between them. Weights are
      // rounded to 1e-6 to keep the file small.
      Value::Array inf;
      for (const auto& e : ls.influence)
        for (uint32_t g : copies[e.vertex])
          inf.emplace_back(Value::Array{Value(static_cast<int>(g)), Value(e.pair), Value(e.side),
                                        Value(std::round(e.weight * 1e6) / 1e6)});
      lc["influence"] = Value(std::move(inf));
      ae["lipContact"] = Value(std::move(lc));
    }
    Value::Object identity;
    identity["name"] = Value(name);
    identity["sex"] = Value(std::string(avatar.identity.female ? "female" : "male"));
    ae["identity"] = Value(std::move(identity));
    Value::Object root;
    root["avatar_eval"] = Value(std::move(ae));
    m.extras = Value(std::move(root));
  }

  // The iBUG anchors sidecar (landmarks/anchors.h): triangles in the merged
  // order the loader builds (nodes 0..kMaterialCount-1, one primitive each).
  if (!avatar.ibug_landmarks.empty()) {
    std::vector<uint32_t> offset(kMaterialCount + 1, 0);
    for (const auto& [key, value] : tri_map)
      offset[value.first + 1] = std::max(offset[value.first + 1], value.second + 1);
    for (int k = 0; k < kMaterialCount; ++k) offset[k + 1] += offset[k];
    std::vector<SidecarAnchor> anchors;
    for (const Anchor& a : avatar.ibug_landmarks) {
      const auto it = tri_map.find({a.surface, a.triangle});
      if (it == tri_map.end())
        throw ae::InternalError(name + ": iBUG landmark " + a.name + " lost");
      anchors.push_back({a.name, offset[it->second.first] + it->second.second, a.barycentric});
    }
    const std::string sidecar_path = dir + "/" + name + ".ibug-68.anchors.json";
    std::ofstream f(sidecar_path, std::ios::binary);
    f << AnchorsSidecarJson("ibug-68", anchors);
    if (!f) throw ae::IoError(sidecar_path + ": cannot write the iBUG anchors");
  }

  m.buffers[0].uri = name + ".bin";
  tinygltf::TinyGLTF gltf;
  gltf.SetImageWriter(nullptr, nullptr);  // the PNG is written separately
  const std::string path = dir + "/" + name + ".gltf";
  if (!gltf.WriteGltfSceneToFile(&m, path, false, false, true, false))
    throw ae::IoError(path + ": tinygltf could not write the file");
  return stats;
}

}  // namespace ae::assets
