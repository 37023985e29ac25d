#include "decoder/neural/neural_avatar.h"

#include <filesystem>
#include <memory>

#include "decoder/error.h"
#include "decoder/neural/neural_model.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string TextureNames(const Avatar& a) {
  std::string s;
  for (size_t i = 0; i < a.textures.size(); ++i)
    s += (i ? ", " : "") + std::to_string(i) + " '" + a.textures[i].name + "'";
  return s.empty() ? "none" : s;
}

// Resolves t.texture and the rectangle against the template's textures.
void ResolveTexture(const NeuralModel& m, const Avatar& a, size_t i, NeuralTextureOutput* t) {
  const std::string field = m.descriptor_path + ": outputs.textures[" + std::to_string(i) + "]";
  if (!t->texture_name.empty()) {
    for (size_t k = 0; k < a.textures.size() && t->texture < 0; ++k) {
      const std::string& n = a.textures[k].name;
      if (n == t->texture_name || fs::path(n).filename().string() == t->texture_name)
        t->texture = static_cast<int>(k);
    }
    if (t->texture < 0)
      throw InputError(field + ".texture = \"" + t->texture_name + "\": the template " +
                       m.template_path + " has no such texture (textures: " + TextureNames(a) +
                       ")");
  }
  if (t->texture >= static_cast<int>(a.textures.size()))
    throw InputError(field + ".texture = " + std::to_string(t->texture) + ": the template " +
                     m.template_path + " has " + std::to_string(a.textures.size()) + " textures (" +
                     TextureNames(a) + ")");
  for (size_t k = 0; k < i; ++k)
    if (m.textures[k].texture == t->texture)
      throw InputError(field + ".texture: texture " + std::to_string(t->texture) +
                       " is already written by outputs.textures[" + std::to_string(k) + "]");
  const Texture& tex = a.textures[t->texture];
  if (tex.width == 0) {  // images not loaded: keep the rect as given, or none
    if (!t->has_rect) t->width = t->height = 0;
    return;
  }
  if (tex.channels < 3)
    throw InputError(field + ".texture: texture '" + tex.name + "' has " +
                     std::to_string(tex.channels) + " channels, a decoder writes RGB");
  if (!t->has_rect) {
    t->x0 = t->y0 = 0;
    t->width = tex.width;
    t->height = tex.height;
  } else if (t->x0 + t->width > tex.width || t->y0 + t->height > tex.height) {
    throw InputError(field + ".rect = [" + std::to_string(t->x0) + ", " + std::to_string(t->y0) +
                     ", " + std::to_string(t->width) + ", " + std::to_string(t->height) +
                     "]: outside texture '" + tex.name + "' (" + std::to_string(tex.width) + "x" +
                     std::to_string(tex.height) + ")");
  }
}

}  // namespace

Avatar LoadNeuralAvatar(const std::string& descriptor_path, const LoadOptions& options) {
  auto model = std::make_shared<NeuralModel>(ReadNeuralModel(descriptor_path));
  if (IsNeuralAvatarPath(model->template_path))
    throw InputError(descriptor_path + ": template = " + model->template_path +
                     ": expected a glTF (.gltf, .glb) or template mesh, not another descriptor");
  Avatar a = LoadAvatar(model->template_path, options);
  if (a.coefficient_kind != CoefficientKind::kWeights)
    throw InputError(descriptor_path + ": template = " + model->template_path +
                     ": expected a glTF avatar (a template mesh has no UVs or textures)");
  for (size_t i = 0; i < model->textures.size(); ++i)
    ResolveTexture(*model, a, i, &model->textures[i]);
  if (!model->vertex_indices.empty()) {
    std::vector<bool> seen(a.positions.size(), false);
    for (size_t i = 0; i < model->vertex_indices.size(); ++i) {
      const int64_t v = model->vertex_indices[i];
      if (v < 0 || v >= a.vertex_count() || seen[v])
        throw InputError(model->indices_path + ": outputs.vertices.indices[" + std::to_string(i) +
                         "] = " + std::to_string(v) +
                         (v >= 0 && v < a.vertex_count()
                              ? ": listed twice"
                              : ": not a vertex of the template (0 .. " +
                                    std::to_string(a.vertex_count() - 1) + ")"));
      seen[v] = true;
    }
  }
  a.source = descriptor_path;
  a.coefficient_kind = CoefficientKind::kNeural;
  a.targets.clear();
  a.texture_basis.clear();
  if (!model->lip_contact) a.lip_contact.reset();
  a.coefficient_names = model->coefficient_names;
  if (a.coefficient_names.empty())
    for (int i = 0; i < model->coefficient_count; ++i)
      a.coefficient_names.push_back("code_" + std::to_string(i));
  a.neural = std::move(model);
  return a;
}

}  // namespace ae
