// The built-in avatars and where their generated files live.
#pragma once

#include <string>
#include <vector>

namespace ae {

// "amara", "kenji", "lukas": the three generated identities, in this order.
std::vector<std::string> BuiltinAvatarNames();

// "amara_dam": the neural demo avatar (assets/neural/README.md), a latent
// code decoded by an ONNX network onto amara simplified.
std::vector<std::string> BuiltinNeuralAvatarNames();

// The generated asset directory: $AVATAR_EVAL_ASSET_DIR when set (and not
// empty), else the build tree's assets folder (<build>/assets).
std::string AssetDir();

// A built-in name (empty = the first built-in) -> the path of its .gltf under
// AssetDir()/avatars/NAME/, a built-in neural name -> its descriptor under
// AssetDir()/neural/NAME/; anything else is a path that must exist and is
// returned unchanged.
// Throws ae::Error: kIo when a built-in's generated file is missing (the
// message says to build the `avatars` target) or for a missing path (a name
// with a '/' or a .gltf/.glb extension), kInput for any other name that is
// not built in (the message lists the built-ins).
std::string ResolveAvatar(const std::string& name_or_path);

}  // namespace ae
