// A landmark model records what it was trained for (pipeline/scoring/model_provenance.h):
// the avatars' content hashes and the scheme; a model made for other avatars
// is refused unless named explicitly.
#include "pipeline/scoring/model_provenance.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "assets/builtin.h"
#include "decoder/error.h"
#include "pipeline/jobs/landmarks_job.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {
namespace fs = std::filesystem;

// A copy of a built-in avatar's folder elsewhere; `tweak` flips one byte of
// its buffer.
std::string CopyAvatar(const std::string& name, const std::string& dir, bool tweak) {
  const fs::path src = fs::path(ResolveAvatar(name)).parent_path();
  const fs::path dst = fs::path(test::FreshTmpDir(dir)) / name;
  fs::create_directories(dst);
  for (const auto& e : fs::directory_iterator(src))
    if (e.is_regular_file()) fs::copy_file(e.path(), dst / e.path().filename());
  if (tweak) {
    std::fstream f(dst / (name + ".bin"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(1000);
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 1);
    f.seekp(1000);
    f.write(&c, 1);
  }
  return (dst / (name + ".gltf")).string();
}

TEST(ModelProvenance, ContentHashFollowsTheContentNotTheFolder) {
  const std::string amara = ResolveAvatar("amara");
  const std::string hash = AvatarContentHash(amara);
  EXPECT_EQ(hash.size(), 16u);
  EXPECT_EQ(AvatarContentHash(CopyAvatar("amara", "moved", false)), hash);
  EXPECT_NE(AvatarContentHash(CopyAvatar("amara", "tweaked", true)), hash);
  EXPECT_NE(AvatarContentHash(ResolveAvatar("kenji")), hash);
  EXPECT_THROW(AvatarContentHash(test::FreshTmpDir("none") + "/x.gltf"), Error);
}

TEST(ModelProvenance, WritesAndReadsBackAndNamesBadFields) {
  const std::string dir = test::FreshTmpDir("prov");
  const std::string model = dir + "/m.dat";
  EXPECT_FALSE(ReadLandmarkModelProvenance(model).has_value());
  LandmarkModelProvenance p;
  p.scheme = "avatar-eval-100";
  p.points = 100;
  p.avatars = {{"amara", "0123456789abcdef"}, {"kenji", "fedcba9876543210"}};
  p.recipe = "avatar-eval train-landmarks --avatars amara --avatars kenji";
  WriteLandmarkModelProvenance(model, p);
  const auto back = ReadLandmarkModelProvenance(model);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->scheme, p.scheme);
  EXPECT_EQ(back->points, 100);
  ASSERT_EQ(back->avatars.size(), 2u);
  EXPECT_EQ(back->avatars[1].name, "kenji");
  EXPECT_EQ(back->avatars[1].content_hash, "fedcba9876543210");
  EXPECT_EQ(back->recipe, p.recipe);

  std::ofstream(ProvenancePath(model)) << R"({"schema": "avatar-eval/landmark-model",
      "version": 1, "scheme": "s", "points": 3, "avatars": [{"name": "a"}]})";
  try {
    ReadLandmarkModelProvenance(model);
    FAIL() << "accepted an avatar without content_hash";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("m.dat.json: avatars[0]"), std::string::npos) << e.what();
  }
}

// The shipped model's provenance lists exactly the built-in avatars as built
// now: a changed avatar generator without a retrain fails here.
TEST(ModelProvenance, ShippedModelIsForTheBuiltInAvatars) {
  const auto p = ReadLandmarkModelProvenance(DefaultLandmarkModelPath());
  ASSERT_TRUE(p.has_value()) << ProvenancePath(DefaultLandmarkModelPath());
  EXPECT_EQ(p->scheme, "avatar-eval-100");
  EXPECT_EQ(p->points, 100);
  ASSERT_EQ(p->avatars.size(), BuiltinAvatarNames().size());
  for (size_t i = 0; i < p->avatars.size(); ++i) {
    EXPECT_EQ(p->avatars[i].name, BuiltinAvatarNames()[i]);
    EXPECT_EQ(p->avatars[i].content_hash, AvatarContentHash(ResolveAvatar(p->avatars[i].name)))
        << p->avatars[i].name << ": the avatar changed since the model was trained: retrain it "
        << "(README: the image landmark model)";
  }
}

TEST(ModelProvenance, RefusesAModelMadeForOtherAvatarsUnlessNamed) {
  const std::string model = DefaultLandmarkModelPath();
  EXPECT_EQ(CheckLandmarkModelFor(model, false, ResolveAvatar("lukas"), "avatar-eval-100"), "");
  // The same content elsewhere is the same avatar.
  EXPECT_EQ(CheckLandmarkModelFor(model, false, CopyAvatar("kenji", "elsewhere", false),
                                  "avatar-eval-100"),
            "");
  const std::string other = CopyAvatar("kenji", "other", true);
  try {
    CheckLandmarkModelFor(model, false, other, "avatar-eval-100");
    FAIL() << "accepted a model made for other avatars";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    const std::string m = e.what();
    EXPECT_NE(m.find("was trained for amara, kenji, lukas, not for " + other), std::string::npos)
        << m;
    EXPECT_NE(m.find("avatar-eval train-landmarks --avatars " + other), std::string::npos) << m;
  }
  const std::string warning = CheckLandmarkModelFor(model, true, other, "avatar-eval-100");
  EXPECT_NE(warning.find("its landmarks may be off"), std::string::npos) << warning;
  // Another scheme is refused even when named.
  EXPECT_THROW(CheckLandmarkModelFor(model, true, ResolveAvatar("amara"), "ibug-68"), Error);
  // A model without provenance: refused by default, a warning when named.
  const std::string bare = test::FreshTmpDir("bare") + "/bare.dat";
  EXPECT_THROW(CheckLandmarkModelFor(bare, false, ResolveAvatar("amara"), "avatar-eval-100"),
               Error);
  EXPECT_NE(CheckLandmarkModelFor(bare, true, ResolveAvatar("amara"), "avatar-eval-100"), "");
}

// A model named NAME.kazemi.dat beside the avatar is its default (the neural
// demo avatar's is installed so); otherwise the installed one.
TEST(ModelProvenance, AModelBesideTheAvatarIsItsDefault) {
  const std::string gltf = CopyAvatar("kenji", "beside", false);
  EXPECT_EQ(LandmarkModelFor(gltf), DefaultLandmarkModelPath());
  const fs::path beside = fs::path(gltf).parent_path() / "kenji.kazemi.dat";
  std::ofstream(beside) << "x";
  EXPECT_EQ(LandmarkModelFor(gltf), beside.string());
  EXPECT_EQ(LandmarkModelFor(ResolveAvatar("amara_dam")),
            (fs::path(ResolveAvatar("amara_dam")).parent_path() / "amara_dam.kazemi.dat").string());
  EXPECT_EQ(CheckLandmarkModelFor(LandmarkModelFor(ResolveAvatar("amara_dam")), false,
                                  ResolveAvatar("amara_dam"), "avatar-eval-100"),
            "");
}

}  // namespace
}  // namespace ae
