// Inputs the results reader's fuzz harness (tests/fuzz/metrics/) found bugs with.
#include <gtest/gtest.h>

#include <string>

#include "metrics/results_io.h"
#include "tests/fuzz_inputs.h"

namespace ae {
namespace {

TEST(MetricsFuzzRegressions, ResultsWithANumberBeyondDoubleIsNotValidJson) {
  // "1e1111": nlohmann throws out_of_range.406, not parse_error, and it
  // escaped ReadResults.
  const std::string path = std::string(AE_TEST_DATA_DIR) + "/fuzz/results/number_overflow.json";
  const std::string e = test::ReadRefusingOnlyWithAeError(path, [&] { ReadResults(path); });
  EXPECT_EQ(e, path +
                   ": not valid JSON: [json.exception.out_of_range.406] number overflow "
                   "parsing '1e1111'");
}

TEST(MetricsFuzzRegressions, EveryKeptResultsFileIsRefusedWithAnAeError) {
  for (const std::string& path : test::FuzzInputs("results"))
    EXPECT_NE(test::ReadRefusingOnlyWithAeError(path, [&] { ReadResults(path); }), "") << path;
}

}  // namespace
}  // namespace ae
