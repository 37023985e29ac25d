// Inputs the pipeline readers' fuzz harnesses (tests/fuzz/pipeline/,
// tests/fuzz/landmarks/model_json_fuzz.cpp) found bugs with: manifests, score
// items, `check` results and tolerances, landmark model provenance.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "pipeline/batch/manifest.h"
#include "pipeline/reports/check/check_job.h"
#include "pipeline/scoring/model_provenance.h"
#include "pipeline/scoring/score_items.h"
#include "tests/fuzz_inputs.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

using test::FuzzInputs;
using test::ReadRefusingOnlyWithAeError;

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(PipelineFuzzRegressions, ManifestWithANumberBeyondDoubleIsNotValidJson) {
  // nlohmann throws out_of_range.406 for it, which escaped ReadManifest.
  const std::string path = std::string(AE_TEST_DATA_DIR) + "/fuzz/manifest/number_overflow.json";
  const std::string e = ReadRefusingOnlyWithAeError(path, [&] { ReadManifest(path); });
  EXPECT_NE(e.find(path + ": not valid JSON: [json.exception.out_of_range.406] number overflow"),
            std::string::npos)
      << e;
}

TEST(PipelineFuzzRegressions, NumbersBeyondDoubleAreNotValidJsonForEveryJsonReader) {
  const std::string dir = test::FreshTmpDir("fuzz_regressions_overflow");
  const std::string items = Write(dir, "items.json", R"({"schema": 1e1111})");
  EXPECT_NE(ReadRefusingOnlyWithAeError(items, [&] { ReadScoreItems(items); })
                .find(items + ": not valid JSON: "),
            std::string::npos);
  EXPECT_NE(ReadRefusingOnlyWithAeError("r", [] { ParseMetricsFile("[1e1111]", "r.json"); })
                .find("r.json: not valid JSON: "),
            std::string::npos);
  EXPECT_NE(ReadRefusingOnlyWithAeError("t", [] { ParseTolerances("[1e1111]", "t.json"); })
                .find("t.json: not valid JSON: "),
            std::string::npos);
}

TEST(PipelineFuzzRegressions, ScoreItemsSchemaThatIsNotAStringIsRefused) {
  // doc.value("schema", "") threw json::type_error for a number.
  const std::string path =
      Write(test::FreshTmpDir("fuzz_regressions_items"), "items.json", R"({"schema": 5})");
  EXPECT_EQ(ReadRefusingOnlyWithAeError(path, [&] { ReadScoreItems(path); }),
            path + ": schema: expected \"avatar-eval/score-items\"");
}

TEST(PipelineFuzzRegressions, ModelProvenanceFieldsOfTheWrongTypeAreRefused) {
  // "version": "274mixle..." (kept from the fuzzer): j.value("version", 0)
  // threw json::type_error.302.
  const std::string kept =
      std::string(AE_TEST_DATA_DIR) + "/fuzz/model_json/version_is_a_string.json";
  const std::string dir = test::FreshTmpDir("fuzz_regressions_provenance");
  const std::string model = dir + "/m.dat";
  Write(dir, "m.dat.json", test::ReadWholeFile(kept));
  EXPECT_EQ(ReadRefusingOnlyWithAeError(kept, [&] { ReadLandmarkModelProvenance(model); }),
            model + ".json: version = \"274mixle3bd9ukas\": expected 1");
  Write(dir, "m.dat.json",
        R"({"schema": "avatar-eval/landmark-model", "version": 1, "scheme": "s", "points": 3,
            "avatars": [{"name": "a", "content_hash": "0"}], "recipe": 7})");
  EXPECT_EQ(ReadRefusingOnlyWithAeError(model, [&] { ReadLandmarkModelProvenance(model); }),
            model + ".json: recipe = 7: expected a string");
  Write(dir, "m.dat.json", R"({"schema": ["avatar-eval/landmark-model"], "version": 1})");
  EXPECT_NE(ReadRefusingOnlyWithAeError(model, [&] { ReadLandmarkModelProvenance(model); }), "");
}

TEST(PipelineFuzzRegressions, EveryKeptManifestIsRefusedWithAnAeError) {
  for (const std::string& path : FuzzInputs("manifest"))
    EXPECT_NE(ReadRefusingOnlyWithAeError(path, [&] { ReadManifest(path); }), "") << path;
}

}  // namespace
}  // namespace ae
