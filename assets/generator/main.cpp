// ae_make_avatars --out DIR [--only NAME]
//
// Generates the built-in avatars into DIR/avatars/NAME/ (NAME.gltf, NAME.bin,
// NAME_albedo.png, NAME_basis.exr) plus DIR/avatars/landmark_scheme.json.
// Deterministic: the same generator writes the same bytes.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "assets/arkit.h"
#include "assets/generator/avatar_builder.h"
#include "assets/generator/gltf_export.h"
#include "assets/generator/identity.h"
#include "assets/generator/landmark_scheme.h"
#include "assets/generator/texture_painter.h"
#include "decoder/error.h"
#include "decoder/texture_basis.h"

namespace fs = std::filesystem;

namespace {

int Usage() {
  std::fprintf(stderr, "usage: ae_make_avatars --out DIR [--only NAME]\n");
  return 2;
}

void WriteText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    if (!f) throw ae::IoError(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out = argv[++i];
    else if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else
      return Usage();
  }
  if (out.empty()) return Usage();
  try {
    const auto& ids = ae::assets::BuiltinIdentities();
    bool found = only.empty();
    for (const auto& id : ids) found = found || id.name == only;
    if (!found) {
      std::string list;
      for (const auto& id : ids) list += (list.empty() ? "" : ", ") + id.name;
      throw ae::UsageError("--only " + only + ": not a built-in avatar (" + list + ")");
    }
    const fs::path root = fs::path(out) / "avatars";
    fs::create_directories(root);
    WriteText(root / "landmark_scheme.json", ae::assets::LandmarkSchemeJson());
    for (const auto& id : ids) {
      if (!only.empty() && id.name != only) continue;
      const auto t0 = std::chrono::steady_clock::now();
      const fs::path partial = root / ("." + id.name + ".partial");
      fs::remove_all(partial);
      fs::create_directories(partial);
      const ae::assets::BuiltAvatar avatar = ae::assets::BuildAvatar(id);
      const ae::assets::ExportStats stats = ae::assets::WriteAvatarGltf(partial.string(), avatar);
      const ae::assets::PaintedTextures tex = ae::assets::PaintTextures(avatar);
      ae::assets::WriteAlbedoPng((partial / (id.name + "_albedo.png")).string(), tex);
      ae::WriteTextureBasis((partial / (id.name + "_basis.exr")).string(), tex.width, tex.height,
                            ae::assets::ArkitNames(), tex.basis);
      const fs::path final_dir = root / id.name;
      fs::remove_all(final_dir);
      fs::rename(partial, final_dir);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      uintmax_t bytes = 0;
      std::string sizes;
      for (const char* suffix : {".gltf", ".bin", "_albedo.png", "_basis.exr"}) {
        const uintmax_t b = fs::file_size(final_dir / (id.name + suffix));
        bytes += b;
        sizes += " " + id.name + suffix + "=" + std::to_string(b / 1024) + "KiB";
      }
      std::printf("%s: %.2f s, %d triangles, %d vertices, %zu basis layers, %.1f MiB:%s\n",
                  id.name.c_str(), secs, stats.triangles, stats.vertices, tex.basis.size(),
                  bytes / 1048576.0, sizes.c_str());
    }
  } catch (const ae::Error& e) {
    std::fprintf(stderr, "ae_make_avatars: %s\n", e.what());
    return e.kind() == ae::Error::Kind::kUsage ? 2 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ae_make_avatars: %s\n", e.what());
    return 1;
  }
  return 0;
}
