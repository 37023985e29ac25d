#include "decoder/decoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "decoder/error.h"
#include "decoder/neural/neural_model.h"
#include "decoder/neural/neural_network.h"
#include "decoder/vertex_normals.h"

namespace ae {
namespace {

// Copies layer `l`'s rectangle of `base` into `dst` (same size and channels).
void RestoreRect(const TextureBasisLayer& l, const Texture& base, Texture* dst) {
  const size_t ch = static_cast<size_t>(base.channels);
  for (int y = l.y0; y < l.y0 + l.height; ++y) {
    const size_t off = (static_cast<size_t>(y) * base.width + l.x0) * ch;
    std::memcpy(dst->data.data() + off, base.data.data() + off, l.width * ch * sizeof(float));
  }
}

void AddRect(const TextureBasisLayer& l, float w, Texture* dst) {
  const size_t ch = static_cast<size_t>(dst->channels);
  for (int y = 0; y < l.height; ++y) {
    float* row = dst->data.data() + (static_cast<size_t>(y + l.y0) * dst->width + l.x0) * ch;
    const float* d = l.delta.data() + static_cast<size_t>(y) * l.width * 3;
    for (int x = 0; x < l.width; ++x) {
      for (int c = 0; c < 3; ++c) row[x * ch + c] += w * d[x * 3 + c];
    }
  }
}

void ClampRect(const TextureBasisLayer& l, Texture* dst) {
  const size_t ch = static_cast<size_t>(dst->channels);
  for (int y = 0; y < l.height; ++y) {
    float* row = dst->data.data() + (static_cast<size_t>(y + l.y0) * dst->width + l.x0) * ch;
    for (int x = 0; x < l.width; ++x) {
      for (int c = 0; c < 3; ++c) row[x * ch + c] = std::min(1.0f, std::max(0.0f, row[x * ch + c]));
    }
  }
}

}  // namespace

Decoder::Decoder(const Avatar& avatar, DecodeOutputs outputs) : avatar_(avatar), outputs_(outputs) {
  layers_of_coefficient_.resize(avatar.coefficient_names.size());
  std::vector<bool> used(avatar.textures.size(), false);
  for (size_t i = 0; i < avatar.texture_basis.size(); ++i) {
    const TextureBasisLayer& l = avatar.texture_basis[i];
    if (l.coefficient < 0 || l.coefficient >= avatar.coefficient_count() || l.texture < 0 ||
        l.texture >= static_cast<int>(avatar.textures.size()))
      throw InternalError(avatar.source + ": texture_basis[" + std::to_string(i) +
                          "]: coefficient " + std::to_string(l.coefficient) + " or texture " +
                          std::to_string(l.texture) + " out of range");
    const Texture& t = avatar.textures[l.texture];
    if (t.width == 0) continue;  // images not loaded: nothing to change
    if (l.x0 < 0 || l.y0 < 0 || l.x0 + l.width > t.width || l.y0 + l.height > t.height ||
        l.delta.size() != static_cast<size_t>(l.width) * l.height * 3 || t.channels < 3)
      throw InternalError(avatar.source + ": texture_basis[" + std::to_string(i) +
                          "]: rectangle or delta size does not fit texture " +
                          std::to_string(l.texture));
    layers_of_coefficient_[l.coefficient].push_back(static_cast<int>(i));
    used[l.texture] = true;
  }
  for (size_t t = 0; t < used.size(); ++t)
    if (used[t]) basis_textures_.push_back(static_cast<int>(t));
  target_runs_.resize(avatar.targets.size());
  for (size_t c = 0; c < avatar.targets.size(); ++c) {
    const std::vector<uint32_t>& v = avatar.targets[c].vertices;
    std::vector<TargetRun>& runs = target_runs_[c];
    for (size_t i = 0; i < v.size(); ++i) {
      if (!runs.empty() && runs.back().vertex + runs.back().count == v[i])
        ++runs.back().count;
      else
        runs.push_back({v[i], 1, static_cast<uint32_t>(i)});
    }
  }
  if (avatar.lip_contact)
    lip_contact_.emplace(*avatar.lip_contact, avatar.positions, avatar.indices);
  if (avatar.coefficient_kind == CoefficientKind::kNeural)
    network_ = std::make_shared<const NeuralNetwork>(avatar);
}

void Decoder::CheckCoefficients(const float* weights, size_t count, const std::string& context,
                                long frame_index) const {
  const size_t d = avatar_.coefficient_names.size();
  if (count != d)
    throw InputError(FramePrefix(context, frame_index) + ": " + std::to_string(count) +
                     " coefficients, but avatar " + avatar_.source + " has " + std::to_string(d));
  for (size_t c = 0; c < d; ++c) {
    if (!std::isfinite(weights[c]))
      throw InputError(FramePrefix(context, frame_index) + ", column " + std::to_string(c) + " ('" +
                       avatar_.coefficient_names[c] + "'): value " + std::to_string(weights[c]) +
                       " is not finite");
  }
}

void Decoder::Decode(const float* weights, size_t count, Frame* frame, const std::string& context,
                     long frame_index) const {
  if (network_) {
    DecodeBatch(weights, count, 1, frame, context, frame_index);
    return;
  }
  CheckCoefficients(weights, count, context, frame_index);
  const size_t d = count;
  if (avatar_.coefficient_kind == CoefficientKind::kPositions) {
    DecodePositions(weights, frame);
    return;
  }

  frame->positions.assign(avatar_.positions.begin(), avatar_.positions.end());
  const bool normals = outputs_ == DecodeOutputs::kAll;
  if (normals) {
    frame->normals.assign(avatar_.normals.begin(), avatar_.normals.end());
    if (frame->normal_dirty.size() != avatar_.positions.size())
      frame->normal_dirty.assign(avatar_.positions.size(), 0);
  } else {
    frame->normals.clear();
  }

  // Each component gets a + w * d, one rounded product and one rounded sum
  // (no contraction to FMA: decoder/CMakeLists.txt), target by target in
  // coefficient order: the same floats whatever the vector width.
  bool any_normal = false;
  for (size_t c = 0; c < d; ++c) {
    const float w = weights[c];
    if (w == 0.0f) continue;
    const MorphTarget& t = avatar_.targets[c];
    const bool with_normals = normals && !t.d_normal.empty();
    any_normal |= with_normals;
    for (const TargetRun& r : target_runs_[c]) {
      const size_t n = 3 * static_cast<size_t>(r.count);
      float* p = &frame->positions[r.vertex].x;
      const float* dp = &t.d_position[r.entry].x;
      for (size_t j = 0; j < n; ++j) p[j] += w * dp[j];
      if (!with_normals) continue;
      float* nr = &frame->normals[r.vertex].x;
      const float* dn = &t.d_normal[r.entry].x;
      for (size_t j = 0; j < n; ++j) nr[j] += w * dn[j];
      std::fill_n(frame->normal_dirty.begin() + r.vertex, r.count, uint8_t{1});
    }
  }
  if (any_normal) {
    for (size_t c = 0; c < d; ++c) {
      const MorphTarget& t = avatar_.targets[c];
      if (weights[c] == 0.0f || t.d_normal.empty()) continue;
      for (const TargetRun& r : target_runs_[c])
        for (uint32_t v = r.vertex; v < r.vertex + r.count; ++v) {
          if (!frame->normal_dirty[v]) continue;
          frame->normal_dirty[v] = 0;
          const float len = glm::length(frame->normals[v]);
          // A normal cancelled to zero keeps the rest normal rather than NaN.
          frame->normals[v] = len > 0.0f ? frame->normals[v] / len : avatar_.normals[v];
        }
    }
  }

  if (lip_contact_) lip_contact_->Apply(&frame->positions, normals ? &frame->normals : nullptr);

  if (!normals || basis_textures_.empty()) return;  // kPositions leaves textures untouched
  if (frame->textures.size() != avatar_.textures.size()) {
    frame->textures.assign(avatar_.textures.size(), Texture{});
    frame->applied_layers.clear();
  }
  for (int t : basis_textures_) {
    if (frame->textures[t].width == 0) frame->textures[t] = avatar_.textures[t];
  }
  std::vector<std::pair<int, float>> now;
  for (size_t c = 0; c < d; ++c) {
    if (weights[c] == 0.0f) continue;
    for (int l : layers_of_coefficient_[c]) now.emplace_back(l, weights[c]);
  }
  if (now == frame->applied_layers) return;  // same layers, same weights: texture is current
  for (const auto& lw : frame->applied_layers) {
    const TextureBasisLayer& l = avatar_.texture_basis[lw.first];
    RestoreRect(l, avatar_.textures[l.texture], &frame->textures[l.texture]);
  }
  for (const auto& lw : now) {
    const TextureBasisLayer& l = avatar_.texture_basis[lw.first];
    RestoreRect(l, avatar_.textures[l.texture], &frame->textures[l.texture]);
  }
  for (const auto& lw : now) {
    const TextureBasisLayer& l = avatar_.texture_basis[lw.first];
    AddRect(l, lw.second, &frame->textures[l.texture]);
  }
  for (const auto& lw : now) {
    const TextureBasisLayer& l = avatar_.texture_basis[lw.first];
    ClampRect(l, &frame->textures[l.texture]);
  }
  frame->applied_layers = std::move(now);
}

void Decoder::DecodePositions(const float* coords, Frame* frame) const {
  const size_t v_count = avatar_.positions.size();
  frame->positions.resize(v_count);
  const glm::mat3& m = avatar_.template_to_world;
  for (size_t v = 0; v < v_count; ++v) {
    const glm::vec3 p(coords[3 * v], coords[3 * v + 1], coords[3 * v + 2]);
    frame->positions[v] = avatar_.template_to_world_is_identity ? p : m * p;
  }
  if (outputs_ == DecodeOutputs::kPositions) {
    frame->normals.clear();
    return;
  }
  AreaWeightedNormals(frame->positions, avatar_.indices, avatar_.normals, &frame->normals);
}

void Decoder::DecodeBatch(const float* weights, size_t count, int n, Frame* frames,
                          const std::string& context, long first_frame) const {
  auto index = [&](int i) { return first_frame < 0 ? -1L : first_frame + i; };
  if (!network_) {
    for (int i = 0; i < n; ++i) Decode(weights + i * count, count, &frames[i], context, index(i));
    return;
  }
  for (int i = 0; i < n; ++i) CheckCoefficients(weights + i * count, count, context, index(i));
  network_->Decode(weights, n, frames, context, first_frame);
  if (lip_contact_)
    for (int i = 0; i < n; ++i) lip_contact_->Apply(&frames[i].positions, &frames[i].normals);
}

std::vector<uint8_t> Decoder::MovingVertices() const {
  const size_t n = avatar_.positions.size();
  if (avatar_.coefficient_kind == CoefficientKind::kPositions) return std::vector<uint8_t>(n, 1);
  std::vector<uint8_t> moving(n, 0);
  if (network_) {
    const std::vector<int64_t>& listed = avatar_.neural->vertex_indices;
    if (listed.empty()) return std::vector<uint8_t>(n, 1);
    for (int64_t v : listed) moving[static_cast<size_t>(v)] = 1;
  } else {
    for (const MorphTarget& t : avatar_.targets)
      for (uint32_t v : t.vertices) moving[v] = 1;
  }
  if (lip_contact_)
    for (uint32_t v : lip_contact_->moved()) moving[v] = 1;
  return moving;
}

int Decoder::preferred_batch() const { return network_ ? network_->batch() : 1; }

Frame Decoder::Decode(const std::vector<float>& weights) const {
  Frame f;
  Decode(weights.data(), weights.size(), &f);
  return f;
}

}  // namespace ae
