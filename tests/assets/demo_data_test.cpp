// The demo data the build generated into <build>/assets/demo (ae_make_demo):
// shapes, ranges, audio, phoneme records, closures and the manifest.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "assets/arkit.h"
#include "decoder/npy.h"

namespace {

namespace fs = std::filesystem;
using namespace ae::assets;  // NOLINT: the ARKit indices

const fs::path kDemo = fs::path(AE_ASSET_DIR) / "demo";

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

nlohmann::json Manifest() { return nlohmann::json::parse(Slurp(kDemo / "manifest.json")); }

struct Wav {
  uint16_t format = 0, channels = 0, bits = 0;
  uint32_t rate = 0;
  std::vector<int16_t> samples;
};

Wav ReadWav(const fs::path& p) {
  const std::string b = Slurp(p);
  Wav w;
  auto u16 = [&](size_t o) { return uint16_t(uint8_t(b[o]) | uint8_t(b[o + 1]) << 8); };
  auto u32 = [&](size_t o) { return uint32_t(u16(o)) | uint32_t(u16(o + 2)) << 16; };
  if (b.size() < 44 || b.compare(0, 4, "RIFF") != 0 || b.compare(8, 4, "WAVE") != 0) return w;
  for (size_t o = 12; o + 8 <= b.size();) {
    const std::string id = b.substr(o, 4);
    const uint32_t len = u32(o + 4);
    if (id == "fmt ") {
      w.format = u16(o + 8);
      w.channels = u16(o + 10);
      w.rate = u32(o + 12);
      w.bits = u16(o + 22);
    } else if (id == "data") {
      for (size_t i = 0; i + 1 < len && o + 8 + i + 1 < b.size(); i += 2)
        w.samples.push_back(int16_t(u16(o + 8 + i)));
    }
    o += 8 + len + (len & 1);
  }
  return w;
}

TEST(DemoData, ManifestListsSixSequencesAndTwelveModels) {
  const nlohmann::json m = Manifest();
  EXPECT_EQ(m["schema"], "avatar-eval/manifest");
  EXPECT_EQ(m["version"], 1);
  ASSERT_EQ(m["sequences"].size(), 6u);
  ASSERT_EQ(m["models"].size(), 12u);
  std::vector<std::string> ids;
  for (const auto& s : m["sequences"]) {
    ids.push_back(s["id"]);
    EXPECT_EQ(s["id"], s["avatar"].get<std::string>() + "_" + s["task"].get<std::string>());
    EXPECT_EQ(s["subject"], s["avatar"]);
    EXPECT_EQ(s["fps"], 100);
    EXPECT_TRUE(fs::is_regular_file(kDemo / s["gt"].get<std::string>())) << s["gt"];
    EXPECT_TRUE(fs::is_regular_file(kDemo / s["audio"].get<std::string>())) << s["audio"];
    EXPECT_TRUE(fs::is_regular_file(kDemo / "phonemes" / (ids.back() + ".json")));
    for (const auto& model : m["models"]) {
      const fs::path p = kDemo / model["predictions"].get<std::string>() / (ids.back() + ".npy");
      EXPECT_TRUE(fs::is_regular_file(p)) << p;
    }
  }
  EXPECT_EQ(ids, (std::vector<std::string>{"amara_descriptive", "amara_conversation",
                                           "kenji_descriptive", "kenji_conversation",
                                           "lukas_descriptive", "lukas_conversation"}));
  EXPECT_EQ(m["models"][0]["name"], "copy");
  EXPECT_EQ(m["models"][11]["name"], "mean_face");
}

TEST(DemoData, SequencesAreLongFiniteAndInRange) {
  const nlohmann::json manifest = Manifest();
  for (const auto& s : manifest["sequences"]) {
    const std::string id = s["id"];
    const ae::NpyArray gt =
        ae::ReadCoefficientSequence((kDemo / s["gt"].get<std::string>()).string());
    EXPECT_GE(gt.rows(), 3000u) << id;
    EXPECT_LE(gt.rows(), 3200u) << id;
    ASSERT_EQ(gt.cols(), 52u) << id;
    for (float v : gt.data) {
      ASSERT_TRUE(std::isfinite(v)) << id;
      ASSERT_GE(v, 0.0f) << id;
      ASSERT_LE(v, 1.0f) << id;
    }
    for (const auto& model : manifest["models"]) {
      const ae::NpyArray p = ae::ReadCoefficientSequence(
          (kDemo / model["predictions"].get<std::string>() / (id + ".npy")).string());
      EXPECT_EQ(p.shape, gt.shape) << id << " " << model["name"];
      for (float v : p.data) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f) << id;
      if (model["name"] == "copy") {
        EXPECT_EQ(p.data, gt.data) << id;
      }
    }
  }
}

// Issue 18: the GT carries the small activations real captures always have,
// not clean curves over a neutral face.
TEST(DemoData, GroundTruthCarriesCaptureLikeBackground) {
  const nlohmann::json manifest = Manifest();
  for (const auto& s : manifest["sequences"]) {
    const std::string id = s["id"];
    const ae::NpyArray gt =
        ae::ReadCoefficientSequence((kDemo / s["gt"].get<std::string>()).string());
    const size_t rows = gt.rows();
    std::vector<float> shrug(rows);
    long active = 0;
    for (size_t f = 0; f < rows; ++f) {
      const float* row = &gt.data[f * kArkitCount];
      shrug[f] = row[kMouthShrugUpper];
      for (int k = 0; k < kArkitCount; ++k) active += row[k] > 0.2f;
    }
    std::nth_element(shrug.begin(), shrug.begin() + rows / 2, shrug.end());
    EXPECT_GE(shrug[rows / 2], 0.3f) << id << ": mouthShrugUpper median";
    EXPECT_GE(static_cast<double>(active) / rows, 8.0) << id << ": channels above 0.2 per frame";
  }
}

TEST(DemoData, AudioIs16kHzMonoAsLongAsTheSequence) {
  const nlohmann::json manifest = Manifest();
  for (const auto& s : manifest["sequences"]) {
    const std::string id = s["id"];
    const Wav w = ReadWav(kDemo / s["audio"].get<std::string>());
    EXPECT_EQ(w.format, 1) << id;
    EXPECT_EQ(w.channels, 1) << id;
    EXPECT_EQ(w.rate, 16000u) << id;
    EXPECT_EQ(w.bits, 16) << id;
    const ae::NpyArray gt =
        ae::ReadCoefficientSequence((kDemo / s["gt"].get<std::string>()).string());
    EXPECT_NEAR(w.samples.size() / 16000.0, gt.rows() / 100.0, 0.01) << id;
    double sum2 = 0.0;
    for (int16_t x : w.samples) sum2 += double(x) * x;
    EXPECT_GT(std::sqrt(sum2 / std::max<size_t>(w.samples.size(), 1)), 300.0) << id << ": silent";
  }
}

TEST(DemoData, PhonemeRecordsAndClosures) {
  const nlohmann::json manifest = Manifest();
  for (const auto& s : manifest["sequences"]) {
    const std::string id = s["id"];
    const nlohmann::json j = nlohmann::json::parse(Slurp(kDemo / "phonemes" / (id + ".json")));
    const ae::NpyArray gt =
        ae::ReadCoefficientSequence((kDemo / s["gt"].get<std::string>()).string());
    EXPECT_EQ(j["frames"], gt.rows());
    ASSERT_GT(j["phonemes"].size(), 100u) << id;
    int last = 0, bilabials = 0;
    for (const auto& p : j["phonemes"]) {
      EXPECT_GE(p["start_ms"].get<int>(), last) << id;
      EXPECT_GE(p["end_ms"].get<int>(), p["start_ms"].get<int>()) << id;
      last = p["start_ms"];
      const std::string ph = p["phoneme"];
      bilabials += ph == "p" || ph == "b" || ph == "m";
    }
    EXPECT_LE(last, 10 * static_cast<int>(gt.rows())) << id;
    EXPECT_GT(bilabials, 10) << id;
    const nlohmann::json& c = j["closures"];
    const double fraction = c["fraction_of_speech"];
    EXPECT_GE(fraction, 0.05) << id;
    EXPECT_LE(fraction, 0.15) << id;
    // Intended closures: mouthClose == jawOpen and no lip opener, which keeps
    // every inner-lip pair of the built-in avatars 0 px apart.
    int frames = 0;
    for (const auto& r : c["frames"])
      for (int f = r[0].get<int>(); f < r[1].get<int>(); ++f, ++frames) {
        const float* row = &gt.data[size_t(f) * 52];
        ASSERT_EQ(row[kMouthClose], row[kJawOpen]) << id << " frame " << f;
        for (int k : {kMouthLowerDownLeft, kMouthLowerDownRight, kMouthUpperUpLeft,
                      kMouthUpperUpRight, kMouthFunnel, kTongueOut, kJawLeft, kJawRight})
          ASSERT_EQ(row[k], 0.0f) << id << " frame " << f << " " << ArkitNames()[k];
      }
    EXPECT_EQ(frames, c["closure_frames"].get<int>()) << id;
  }
}

TEST(DemoData, ConversationsHaveTheirBehaviours) {
  const nlohmann::json manifest = Manifest();
  for (const auto& s : manifest["sequences"]) {
    const std::string id = s["id"];
    const nlohmann::json j = nlohmann::json::parse(Slurp(kDemo / "phonemes" / (id + ".json")));
    std::set<std::string> types;
    for (const auto& b : j["behaviours"]) types.insert(b["type"].get<std::string>());
    EXPECT_TRUE(types.count("blink")) << id;
    if (s["task"] != "conversation") continue;
    for (const char* t :
         {"smile", "laugh", "brow_raise", "silent_pucker", "silent_funnel", "silent_press"}) {
      EXPECT_TRUE(types.count(t)) << id << " has no " << t;
    }
  }
}

}  // namespace
