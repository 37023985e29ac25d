#include "assets/builtin.h"

#include <cstdlib>
#include <filesystem>

#include "decoder/error.h"

namespace ae {

std::vector<std::string> BuiltinAvatarNames() { return {"amara", "kenji", "lukas"}; }

std::vector<std::string> BuiltinNeuralAvatarNames() { return {"amara_dam"}; }

std::string AssetDir() {
  const char* env = std::getenv("AVATAR_EVAL_ASSET_DIR");
  if (env != nullptr && env[0] != '\0') return env;
  return AE_ASSET_BUILD_DIR;
}

std::string ResolveAvatar(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  const std::vector<std::string> names = BuiltinAvatarNames();
  const std::string wanted = name_or_path.empty() ? names.front() : name_or_path;
  for (const std::string& n : names) {
    if (n != wanted) continue;
    const fs::path p = fs::path(AssetDir()) / "avatars" / n / (n + ".gltf");
    if (!fs::is_regular_file(p))
      throw IoError("built-in avatar '" + n + "': " + p.string() +
                    " not found: build the `avatars` target (cmake --build <build> --target "
                    "avatars) or set AVATAR_EVAL_ASSET_DIR to a folder holding avatars/" +
                    n + "/");
    return p.string();
  }
  for (const std::string& n : BuiltinNeuralAvatarNames()) {
    if (n != wanted) continue;
    const fs::path p = fs::path(AssetDir()) / "neural" / n / (n + ".json");
    if (!fs::is_regular_file(p))
      throw IoError("built-in neural avatar '" + n + "': " + p.string() +
                    " not found: build the `neural_avatar` target (cmake --build <build> "
                    "--target neural_avatar) or set AVATAR_EVAL_ASSET_DIR to a folder holding "
                    "neural/" +
                    n + "/");
    return p.string();
  }
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
  const std::string ext = fs::path(name_or_path).extension().string();
  if (name_or_path.find('/') != std::string::npos || ext == ".gltf" || ext == ".glb")
    throw IoError(name_or_path + ": avatar file not found");
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  for (const std::string& n : BuiltinNeuralAvatarNames()) list += ", " + n + " (neural)";
  throw InputError("avatar '" + name_or_path + "': not a built-in avatar (" + list +
                   ") and no such file");
}

}  // namespace ae
