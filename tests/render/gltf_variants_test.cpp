// The glTF that real tools write renders like the original: gltfpack variants
// of the default avatar (quantized with KHR_mesh_quantization +
// KHR_texture_transform, normalized-position quantization, EXT_meshopt_compression
// with and without quantization, -cc with the octahedral filter, plain
// rewrite) and a KHR_draco_mesh_compression file written with libdraco's
// encoder each render within PSNR >= 45 dB of the uncompressed original, at
// 960x640, 1 spp, at neutral and three expressions. Prints the dB table.
//
// No Debian tool writes Draco glTF with morph targets (draco_transcoder
// 1.5.5 drops morph targets, sparse accessors and KHR_lights_punctual), so the
// Draco file is built here with the draco library's encoder the way Blender's
// exporter does it for meshes with morph targets: POSITION, NORMAL,
// TEXCOORD_0 and indices in Draco with sequential encoding (point and
// triangle order kept), the targets as the original accessors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "decoder/decoder.h"
#include "decoder/gltf_loader.h"
#include "render/image_io.h"
#include "render/renderer.h"
#include "tests/render/draco_writer.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const std::string kAvatarDir = std::string(AE_ASSET_DIR) + "/avatars/amara";
const std::string kAvatar = kAvatarDir + "/amara.gltf";

bool HaveTool(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The four expressions of the bar: neutral, jawOpen, smile + blink, brow
// raise + pucker (ARKit names; weights by name, since a tool may reorder
// meshes and so the coefficient order).
const std::vector<std::pair<std::string, std::map<std::string, float>>>& Expressions() {
  static const std::vector<std::pair<std::string, std::map<std::string, float>>> e = {
      {"neutral", {}},
      {"jawOpen", {{"jawOpen", 0.8f}}},
      {"smile+blink",
       {{"mouthSmileLeft", 0.8f},
        {"mouthSmileRight", 0.8f},
        {"eyeBlinkLeft", 1.0f},
        {"eyeBlinkRight", 1.0f}}},
      {"brow+pucker",
       {{"browInnerUp", 0.8f},
        {"browOuterUpLeft", 0.6f},
        {"browOuterUpRight", 0.6f},
        {"mouthPucker", 0.7f}}},
  };
  return e;
}

std::vector<Image> RenderExpressions(const Avatar& avatar) {
  RenderOptions options;
  options.aovs = false;
  Renderer renderer(avatar, options);
  Decoder decoder(avatar);
  std::vector<Image> images;
  for (const auto& [name, weights] : Expressions()) {
    std::vector<float> w(avatar.coefficient_count(), 0.0f);
    for (const auto& [coefficient, value] : weights) {
      const int c = avatar.coefficient_index(coefficient);
      EXPECT_GE(c, 0) << avatar.source << " has no coefficient " << coefficient;
      if (c >= 0) w[c] = value;
    }
    Frame frame = decoder.Decode(w);
    images.emplace_back();
    renderer.Render(frame, &images.back());
  }
  return images;
}

// PSNR in dB of the 8-bit sRGB images a PNG would store (peak 255).
double Psnr(const Image& a, const Image& b) {
  EXPECT_EQ(a.rgb.size(), b.rgb.size());
  double se = 0.0;
  for (size_t i = 0; i < a.rgb.size() && i < b.rgb.size(); ++i) {
    const double d = double(LinearToSrgb8(a.rgb[i])) - double(LinearToSrgb8(b.rgb[i]));
    se += d * d;
  }
  const double mse = se / static_cast<double>(a.rgb.size());
  return mse == 0.0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / mse);
}

// A gltfpack output gets the original's root extras back (gltfpack drops
// them): the texture basis then loads, and the landmark anchors must be
// dropped with a warning, since gltfpack reorders triangles.
void ReattachExtras(const std::string& path) {
  json j = ReadJson(path);
  j["extras"] = ReadJson(kAvatar)["extras"];
  WriteText(path, j.dump());
}

// Reads a tightly packed or strided FLOAT/UNSIGNED_INT accessor of the
// original file as floats/uint32 (the generator writes only those).
template <typename T>
std::vector<T> ReadAccessor(const json& doc, const std::string& bin, int index, int components) {
  const json& a = doc["accessors"][index];
  const json& v = doc["bufferViews"][a["bufferView"].get<int>()];
  const size_t count = a["count"].get<size_t>();
  const size_t elem = sizeof(T) * components;
  const size_t stride = v.value("byteStride", elem);
  const size_t at = v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
  std::vector<T> out(count * components);
  for (size_t e = 0; e < count; ++e) std::memcpy(&out[e * components], &bin[at + e * stride], elem);
  return out;
}

// Writes dir/amara_draco.gltf (+ .bin): see the file comment.
void WriteDracoVariant(const std::string& dir) {
  json doc = ReadJson(kAvatar);
  const std::string bin_uri = doc["buffers"][0]["uri"].get<std::string>();
  std::string bin = ReadBytes(kAvatarDir + "/" + bin_uri);
  // Quantization bits: position 16, normal 12, UV 14 (Draco's defaults are
  // 11/8/10, too coarse for a 45 dB render of a 1024^2 texture).
  const std::map<std::string, std::pair<int, int>> kinds = {
      {"POSITION", {3, 16}}, {"NORMAL", {3, 12}}, {"TEXCOORD_0", {2, 14}}};
  for (json& mesh : doc["meshes"]) {
    for (json& prim : mesh["primitives"]) {
      const size_t n = doc["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"];
      std::map<std::string, test::DracoAttributeInput> attributes;
      for (const auto& [name, kind] : kinds) {
        if (!prim["attributes"].contains(name)) continue;
        const int acc = prim["attributes"][name].get<int>();
        attributes[name] = {kind.first, ReadAccessor<float>(doc, bin, acc, kind.first),
                            kind.second};
        doc["accessors"][acc].erase("bufferView");
        doc["accessors"][acc].erase("byteOffset");
      }
      const int ind = prim["indices"].get<int>();
      const std::vector<uint32_t> idx = ReadAccessor<uint32_t>(doc, bin, ind, 1);
      doc["accessors"][ind].erase("bufferView");
      doc["accessors"][ind].erase("byteOffset");
      std::map<std::string, int> ids;
      const std::string out = test::EncodeDracoMesh(attributes, n, idx, &ids);
      while (bin.size() % 4) bin.push_back('\0');
      doc["bufferViews"].push_back(
          {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", out.size()}});
      bin += out;
      prim["extensions"]["KHR_draco_mesh_compression"] = {
          {"bufferView", doc["bufferViews"].size() - 1}, {"attributes", ids}};
    }
  }
  doc["buffers"][0] = {{"uri", "amara_draco.bin"}, {"byteLength", bin.size()}};
  doc["extensionsUsed"].push_back("KHR_draco_mesh_compression");
  doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  WriteText(dir + "/amara_draco.bin", bin);
  WriteText(dir + "/amara_draco.gltf", doc.dump());
}

TEST(GltfVariants, RenderLikeTheOriginal) {
  if (!HaveTool("gltfpack")) GTEST_SKIP() << "gltfpack not installed (scripts/install-deps.sh)";
  const std::string dir = test::FreshTmpDir("gltf_variants");
  for (const char* f : {"amara_albedo.png", "amara_basis.exr"})
    fs::copy_file(kAvatarDir + "/" + f, dir + "/" + f);

  // name, gltfpack flags, whether it must carry KHR_texture_transform.
  struct Variant {
    std::string name, flags;
    bool texture_transform;
  };
  const std::vector<Variant> packs = {
      {"plain", "-noq", false},          {"quantized", "", true},
      {"quantized_vpn", "-vpn", true},   {"meshopt", "-noq -c", false},
      {"quantized_meshopt", "-c", true}, {"quantized_meshopt_cc", "-cc", true},
  };
  std::vector<std::string> files;
  for (const Variant& v : packs) {
    const std::string out = dir + "/amara_" + v.name + ".gltf";
    const std::string cmd =
        "gltfpack -i '" + kAvatar + "' -o '" + out + "' " + v.flags + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const json j = ReadJson(out);
    const std::string text = j.dump();
    EXPECT_EQ(text.find("KHR_texture_transform") != std::string::npos, v.texture_transform)
        << v.name;
    EXPECT_EQ(text.find("EXT_meshopt_compression") != std::string::npos,
              v.flags.find("-c") != std::string::npos)
        << v.name;
    ReattachExtras(out);
    files.push_back(out);
  }
  WriteDracoVariant(dir);
  files.push_back(dir + "/amara_draco.gltf");

  // Negative control: the quantized file with KHR_texture_transform removed
  // (what a loader that ignores it draws) must fail the bar.
  {
    json j = ReadJson(dir + "/amara_quantized.gltf");
    for (json& m : j["materials"])
      if (m.contains("pbrMetallicRoughness") &&
          m["pbrMetallicRoughness"].contains("baseColorTexture"))
        m["pbrMetallicRoughness"]["baseColorTexture"].erase("extensions");
    WriteText(dir + "/amara_no_transform.gltf", j.dump());
  }

  const Avatar original = LoadAvatar(kAvatar);
  const std::vector<Image> reference = RenderExpressions(original);

  std::printf("%-22s", "variant (PSNR dB)");
  for (const auto& e : Expressions()) std::printf(" %12s", e.first.c_str());
  std::printf("\n");
  auto row = [&](const std::string& file, std::vector<std::string>* warnings) {
    LoadOptions lo;
    lo.warnings = warnings;
    const Avatar avatar = LoadAvatar(file, lo);
    EXPECT_EQ(avatar.coefficient_count(), original.coefficient_count()) << file;
    EXPECT_EQ(avatar.texture_basis.size(), original.texture_basis.size()) << file;
    const std::vector<Image> images = RenderExpressions(avatar);
    std::vector<double> db;
    std::printf("%-22s", fs::path(file).stem().string().substr(6).c_str());
    for (size_t i = 0; i < images.size(); ++i) {
      db.push_back(Psnr(reference[i], images[i]));
      std::printf(" %12.2f", db.back());
    }
    std::printf("\n");
    return std::make_pair(avatar.landmarks.size(), db);
  };
  for (const std::string& file : files) {
    std::vector<std::string> warnings;
    const auto [landmarks, db] = row(file, &warnings);
    for (size_t i = 0; i < db.size(); ++i)
      EXPECT_GE(db[i], 45.0) << file << " at " << Expressions()[i].first;
    if (file.find("draco") != std::string::npos) {
      // Sequential Draco keeps the triangle order: the anchors stay.
      EXPECT_EQ(landmarks, original.landmarks.size());
      EXPECT_TRUE(warnings.empty()) << warnings.front();
    } else {
      // gltfpack reorders triangles and vertices: the anchors and the lip
      // contact pairs (vertex indices) are dropped, each with a warning.
      EXPECT_EQ(landmarks, 0u) << file;
      ASSERT_EQ(warnings.size(), 2u) << file;
      std::string all;
      for (const std::string& w : warnings) all += w + "\n";
      EXPECT_NE(all.find("extras.avatar_eval.landmarks: 100 anchors dropped: "
                         "asset.generator 'gltfpack 0.18' reorders triangles"),
                std::string::npos)
          << all;
      EXPECT_NE(all.find("extras.avatar_eval.lipContact: dropped: asset.generator 'gltfpack"),
                std::string::npos)
          << all;
    }
  }
  std::vector<std::string> warnings;
  const auto control = row(dir + "/amara_no_transform.gltf", &warnings);
  for (double d : control.second)
    EXPECT_LT(d, 30.0) << "the control should show a scrambled texture";
}

}  // namespace
}  // namespace ae
