// The JSON sidecars of a landmark model: MODEL.dat.json (what it was trained
// for, ReadLandmarkModelProvenance) and MODEL.REGION.onnx.json (a CNN part
// model's description, ReadCnnPartInfo), on the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "landmarks/cnn_part.h"
#include "pipeline/scoring/model_provenance.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string provenance = ae::fuzz::WriteScratchFile("model.dat.json", data, size);
  const std::string part = ae::fuzz::WriteScratchFile("model.dat.mouth.onnx.json", data, size);
  ae::fuzz::OnlyAeErrors(
      [&] { ae::ReadLandmarkModelProvenance(provenance.substr(0, provenance.size() - 5)); });
  ae::fuzz::OnlyAeErrors([&] { ae::ReadCnnPartInfo(part); });
  return 0;
}
