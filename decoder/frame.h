// One decoded frame: the avatar's mesh and textures at a coefficient vector.
#pragma once

#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "decoder/avatar.h"

namespace ae {

// Same vertex order and world frame as Avatar::positions. Topology, UVs and
// materials are not copied: they never change and stay in the Avatar.
struct Frame {
  std::vector<glm::vec3> positions;  // metres, world space
  std::vector<glm::vec3> normals;    // unit length
  // One entry per Avatar::textures. Textures no basis layer touches are left
  // empty (width == 0): use the Avatar's. See Decoder for how they are kept.
  std::vector<Texture> textures;

  // Decoder bookkeeping so the next decode into this frame only undoes and
  // redoes what changed: basis layers applied with their weights.
  std::vector<std::pair<int, float>> applied_layers;
  // Decoder scratch, one flag per vertex, all zero between decodes: marks
  // vertices whose normal must be renormalised.
  std::vector<unsigned char> normal_dirty;
};

// The texture to shade with: the frame's when the basis touched it, else the
// avatar's.
inline const Texture& FrameTexture(const Avatar& avatar, const Frame& frame, int index) {
  if (index < static_cast<int>(frame.textures.size()) && frame.textures[index].width > 0)
    return frame.textures[index];
  return avatar.textures[index];
}

}  // namespace ae
