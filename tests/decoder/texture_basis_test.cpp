#include "decoder/texture_basis.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "tests/decoder/gltf_builder.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

using test::GltfBuilder;

std::string TmpDir() {
  const std::string dir = ae::test::TmpRoot() + "/basis";
  std::filesystem::create_directories(ae::test::TmpRoot());
  ::mkdir(dir.c_str(), 0755);
  return dir;
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

TextureBasisLayer Layer(int coefficient, int x0, int y0, int w, int h, float scale) {
  TextureBasisLayer l;
  l.coefficient = coefficient;
  l.texture = 0;
  l.x0 = x0;
  l.y0 = y0;
  l.width = w;
  l.height = h;
  for (int i = 0; i < w * h * 3; ++i) l.delta.push_back(scale * std::sin(0.37f * i + coefficient));
  return l;
}

Avatar NamesOnly(int tw, int th) {
  Avatar a;
  a.coefficient_names = {"jawOpen", "smile", "blink"};
  Texture t;
  t.width = tw;
  t.height = th;
  t.data.assign(static_cast<size_t>(tw) * th * 3, 0.5f);
  a.textures = {t};
  return a;
}

TEST(TextureBasis, WriteReadRoundTripAtHalfPrecision) {
  const std::string path = TmpDir() + "/roundtrip.exr";
  const Avatar a = NamesOnly(16, 8);
  const std::vector<TextureBasisLayer> layers = {Layer(2, 3, 1, 5, 4, 0.3f),
                                                 Layer(0, 0, 0, 16, 8, 0.05f)};
  WriteTextureBasis(path, 16, 8, a.coefficient_names, layers);
  const std::vector<TextureBasisLayer> back = ReadTextureBasis(path, a, 0);
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].coefficient, layers[i].coefficient);
    EXPECT_EQ(back[i].texture, 0);
    EXPECT_EQ(back[i].x0, layers[i].x0);
    EXPECT_EQ(back[i].y0, layers[i].y0);
    EXPECT_EQ(back[i].width, layers[i].width);
    EXPECT_EQ(back[i].height, layers[i].height);
    ASSERT_EQ(back[i].delta.size(), layers[i].delta.size());
    for (size_t k = 0; k < back[i].delta.size(); ++k) {
      // half: 11 significant bits, relative error <= 2^-11 (normal range).
      EXPECT_NEAR(back[i].delta[k], layers[i].delta[k],
                  std::fabs(layers[i].delta[k]) / 2048 + 1e-7f);
    }
  }
}

TEST(TextureBasis, UnknownCoefficientNamesFileAndPart) {
  const std::string path = TmpDir() + "/unknown.exr";
  WriteTextureBasis(path, 16, 8, {"jawOpen", "tongueOut"}, {Layer(1, 0, 0, 2, 2, 0.1f)});
  try {
    ReadTextureBasis(path, NamesOnly(16, 8), 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_CONTAINS(e.what(), "unknown.exr: part 0 'tongueOut': names no coefficient");
  }
}

TEST(TextureBasis, WindowMustMatchTheTexture) {
  const std::string path = TmpDir() + "/window.exr";
  WriteTextureBasis(path, 32, 8, {"jawOpen"}, {Layer(0, 20, 0, 4, 4, 0.1f)});
  try {
    ReadTextureBasis(path, NamesOnly(16, 8), 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(), "window.exr: part 0 'jawOpen': displayWindow (0, 0)..(31, 7)");
  }
}

TEST(TextureBasis, WriterRejectsBadLayers) {
  const std::string path = TmpDir() + "/bad_layers.exr";
  EXPECT_THROW(WriteTextureBasis(path, 16, 8, {"a"}, {}), Error);
  EXPECT_THROW(WriteTextureBasis(path, 16, 8, {"a"}, {Layer(1, 0, 0, 2, 2, 1)}), Error);
  EXPECT_THROW(WriteTextureBasis(path, 16, 8, {"a"}, {Layer(0, 15, 0, 2, 2, 1)}), Error);
  EXPECT_THROW(
      WriteTextureBasis(path, 16, 8, {"a"}, {Layer(0, 0, 0, 2, 2, 1), Layer(0, 4, 4, 2, 2, 1)}),
      Error);
  struct stat st;
  EXPECT_NE(::stat(path.c_str(), &st), 0);  // nothing half-written
}

TEST(TextureBasis, MissingFileIsIoError) {
  try {
    ReadTextureBasis(TmpDir() + "/absent.exr", NamesOnly(4, 4), 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_CONTAINS(e.what(), "absent.exr");
  }
}

// A textured quad avatar written as .gltf with its base-colour image (PNG via
// tinygltf's writer, or an EXR the test writes) and a texture basis.
std::string WriteTexturedAvatar(const std::string& name, bool exr, const std::string& basis_uri) {
  GltfBuilder b;
  const int pos = b.AddVec3(test::QuadPositions());
  const int uv = b.AddVec2({0, 1, 1, 1, 1, 0, 0, 0});
  const int d = b.AddVec3({0, 0, 0.5f, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  tinygltf::Material mat;
  mat.pbrMetallicRoughness.baseColorTexture.index = 0;
  mat.pbrMetallicRoughness.baseColorFactor = {1, 0.5, 1, 1};
  mat.pbrMetallicRoughness.roughnessFactor = 0.25;
  mat.pbrMetallicRoughness.metallicFactor = 0;
  b.model().materials = {mat};
  tinygltf::Texture tex;
  tex.source = 0;
  b.model().textures = {tex};
  tinygltf::Image img;
  img.uri = name + (exr ? ".exr" : ".png");
  // The test writes the image file itself (tinygltf's writer needs fs
  // callbacks for that); the glTF only refers to it by uri.
  auto out = OIIO::ImageOutput::create(TmpDir() + "/" + img.uri);
  EXPECT_TRUE(out != nullptr);
  if (!exr) {
    std::vector<unsigned char> px;
    for (int i = 0; i < 8 * 4 * 3; ++i) px.push_back(i % 3 == 0 ? 128 : (i % 3 == 1 ? 255 : 0));
    EXPECT_TRUE(
        out->open(TmpDir() + "/" + img.uri, OIIO::ImageSpec(8, 4, 3, OIIO::TypeDesc::UINT8)));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
  } else {
    std::vector<float> px(8 * 4 * 4);
    for (size_t i = 0; i < px.size(); ++i) px[i] = (i % 4 == 3) ? 0.5f : 0.125f * (i % 4);
    EXPECT_TRUE(
        out->open(TmpDir() + "/" + img.uri, OIIO::ImageSpec(8, 4, 4, OIIO::TypeDesc::FLOAT)));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  }
  out->close();
  b.model().images = {img};
  auto p = GltfBuilder::Primitive(pos, b.AddIndices(test::QuadIndices()), -1, uv, 0);
  p.targets = {{{"POSITION", d}}};
  b.AddNode(b.AddMesh({p}, "face", {"jawOpen"}));
  if (!basis_uri.empty())
    b.model().extras =
        test::ToValue({{"avatar_eval",
                        {{"version", 1}, {"textureBasis", {{"uri", basis_uri}, {"texture", 0}}}}}});
  const std::string path = TmpDir() + "/" + name + ".gltf";
  EXPECT_TRUE(b.Write(path, false, /*keep_image_uris=*/true));
  return path;
}

TEST(TextureBasis, LoaderDecodesPngToLinearRgb) {
  const Avatar a = LoadAvatar(WriteTexturedAvatar("png_avatar", false, ""));
  ASSERT_EQ(a.textures.size(), 1u);
  const Texture& t = a.textures[0];
  EXPECT_EQ(t.width, 8);
  EXPECT_EQ(t.height, 4);
  EXPECT_EQ(t.channels, 3);
  EXPECT_NEAR(t.data[0], std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-6);
  EXPECT_EQ(t.data[1], 1.0f);
  EXPECT_EQ(t.data[2], 0.0f);
  ASSERT_EQ(a.materials.size(), 1u);
  EXPECT_EQ(a.materials[0].base_color_texture, 0);
  EXPECT_EQ(a.materials[0].base_color_factor, glm::vec4(1, 0.5f, 1, 1));
  EXPECT_FLOAT_EQ(a.materials[0].roughness, 0.25f);
  EXPECT_EQ(a.uvs[2], glm::vec2(1, 0));

  LoadOptions no_images;
  no_images.load_images = false;
  const Avatar b = LoadAvatar(WriteTexturedAvatar("png_avatar", false, ""), no_images);
  EXPECT_EQ(b.textures[0].width, 0);
  EXPECT_EQ(b.materials[0].base_color_texture, -1);
}

TEST(TextureBasis, LoaderReadsExrTexturesAsLinear) {
  const Avatar a = LoadAvatar(WriteTexturedAvatar("exr_avatar", true, ""));
  const Texture& t = a.textures[0];
  EXPECT_EQ(t.width, 8);
  EXPECT_EQ(t.channels, 4);
  EXPECT_EQ(t.data[0], 0.0f);
  EXPECT_EQ(t.data[1], 0.125f);
  EXPECT_EQ(t.data[2], 0.25f);
  EXPECT_EQ(t.data[3], 0.5f);
}

TEST(TextureBasis, LoadedBasisDecodesAndUndoesToTheBase) {
  // The basis is written first, against the avatar's names and texture size.
  const std::string basis = TmpDir() + "/face_basis.exr";
  TextureBasisLayer l = Layer(0, 2, 1, 3, 2, 0.0f);
  for (size_t i = 0; i < l.delta.size(); ++i) l.delta[i] = (i % 3 == 0) ? 0.25f : -0.5f;
  WriteTextureBasis(basis, 8, 4, {"jawOpen"}, {l});
  const Avatar a = LoadAvatar(WriteTexturedAvatar("basis_avatar", false, "face_basis.exr"));
  ASSERT_EQ(a.texture_basis.size(), 1u);
  EXPECT_EQ(a.texture_basis[0].coefficient, 0);
  EXPECT_EQ(a.texture_basis[0].x0, 2);
  EXPECT_EQ(a.texture_basis[0].delta[0], 0.25f);  // exact in half

  const Decoder d(a);
  const Texture& base = a.textures[0];
  Frame f;
  std::vector<float> w = {1.0f};
  d.Decode(w.data(), w.size(), &f);
  const Texture& t = f.textures[0];
  auto at = [](const Texture& tx, int x, int y, int c) {
    return tx.data[(y * tx.width + x) * tx.channels + c];
  };
  EXPECT_EQ(at(t, 2, 1, 0), at(base, 2, 1, 0) + 0.25f);
  EXPECT_EQ(at(t, 2, 1, 1), 0.5f);               // 1.0 - 0.5
  EXPECT_EQ(at(t, 4, 2, 2), 0.0f);               // 0.0 - 0.5, clamped
  EXPECT_EQ(at(t, 1, 1, 0), at(base, 1, 1, 0));  // outside the rectangle
  EXPECT_EQ(f.positions[0], glm::vec3(0, 0, 0.5f));
  w = {0.0f};
  d.Decode(w.data(), w.size(), &f);
  EXPECT_EQ(
      std::memcmp(f.textures[0].data.data(), base.data.data(), base.data.size() * sizeof(float)),
      0);
}

TEST(TextureBasis, BasisIsSkippedWhenNotRequested) {
  LoadOptions options;
  options.load_texture_basis = false;
  const Avatar a =
      LoadAvatar(WriteTexturedAvatar("skip_avatar", false, "missing_basis.exr"), options);
  EXPECT_TRUE(a.texture_basis.empty());
  EXPECT_EQ(a.textures[0].width, 8);
}

TEST(TextureBasis, LoaderNamesAMissingImageFile) {
  const std::string path = WriteTexturedAvatar("noimage_avatar", false, "");
  ASSERT_EQ(std::remove((TmpDir() + "/noimage_avatar.png").c_str()), 0);
  try {
    LoadAvatar(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_CONTAINS(
        e.what(), "noimage_avatar.gltf: images[0].uri 'noimage_avatar.png': image file not found");
  }
  LoadOptions no_images;  // without images the file is not needed
  no_images.load_images = false;
  EXPECT_EQ(LoadAvatar(path, no_images).vertex_count(), 4);
}

TEST(TextureBasis, LoaderNamesAMissingBasisFile) {
  try {
    LoadAvatar(WriteTexturedAvatar("nobasis_avatar", false, "missing_basis.exr"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_CONTAINS(e.what(), "missing_basis.exr");
  }
}

}  // namespace
}  // namespace ae
