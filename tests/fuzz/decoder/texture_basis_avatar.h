// The avatar the texture-basis harness reads its inputs for, shared with the
// regression test that replays the kept inputs: ARKit coefficient names,
// texture 0 not loaded (a file's display window is its size), texture 1 16 x 16.
#pragma once

#include "assets/arkit.h"
#include "decoder/avatar.h"

namespace ae::fuzz {

inline Avatar TextureBasisAvatar() {
  Avatar a;
  a.coefficient_names = assets::ArkitNames();
  a.textures.resize(2);
  a.textures[0].name = "unloaded";
  a.textures[1].name = "loaded";
  a.textures[1].width = a.textures[1].height = 16;
  a.textures[1].data.assign(16 * 16 * 3, 0.5f);
  return a;
}

}  // namespace ae::fuzz
