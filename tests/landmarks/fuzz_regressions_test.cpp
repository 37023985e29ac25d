// Inputs the landmark readers' fuzz harnesses (tests/fuzz/landmarks/) found bugs
// with, and hostile model files made after them: refused with ae::Error.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "landmarks/cnn_part.h"
#include "landmarks/kazemi_model.h"
#include "tests/fuzz_inputs.h"
#include "tests/test_dirs.h"

namespace ae {
namespace {

using test::FuzzInputs;
using test::ReadRefusingOnlyWithAeError;

TEST(LandmarksFuzzRegressions, KazemiSplitWhoseChildrenArePastTheTreeIsRefused) {
  // The seed model (tests/fuzz/corpus/kazemi_model/tiny.dat) with its second tree
  // made of two splits and one leaf: node 1's children (3, 4) are past the
  // tree's 3 nodes, and Fit walked into them (out of bounds, SEGV).
  const std::string path =
      std::string(AE_TEST_DATA_DIR) + "/fuzz/kazemi_model/split_children_past_tree.dat";
  const std::string e = ReadRefusingOnlyWithAeError(path, [&] { KazemiModel m(path); });
  EXPECT_EQ(e, path +
                   ": not a FacemarkKazemi model: cascade 0 tree 1 node 1: a split whose "
                   "children are past num_nodes 3");
}

TEST(LandmarksFuzzRegressions, TheSeedKazemiModelLoads) {
  const std::string path = std::string(AE_SOURCE_DIR) + "/tests/fuzz/corpus/kazemi_model/tiny.dat";
  EXPECT_EQ(KazemiModel(path).points(), 3);
}

TEST(LandmarksFuzzRegressions, CnnPartFormatThatIsNotAStringIsRefused) {
  // j.value("format", std::string()) threw json::type_error for a number.
  const std::string path = test::FreshTmpDir("fuzz_cnn_part") + "/m.onnx.json";
  std::ofstream(path) << R"({"format": 5, "version": 1})";
  EXPECT_EQ(ReadRefusingOnlyWithAeError(path, [&] { ReadCnnPartInfo(path); }),
            path + ": format: expected \"avatar-eval-cnn-part\"");
}

TEST(LandmarksFuzzRegressions, EveryKeptKazemiModelIsRefusedWithAnAeError) {
  for (const std::string& path : FuzzInputs("kazemi_model"))
    EXPECT_NE(ReadRefusingOnlyWithAeError(path, [&] { KazemiModel m(path); }), "") << path;
}

}  // namespace
}  // namespace ae
