// FacemarkKazemi .dat models through KazemiModel, and one Fit of every model
// that loads (on a small grey gradient), since a model that loads must be
// safe to evaluate.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "landmarks/kazemi_model.h"
#include "landmarks/pixel_source.h"
#include "render/image.h"
#include "tests/fuzz/only_ae_errors.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ae::fuzz::WriteScratchFile("model.dat", data, size);
  ae::fuzz::OnlyAeErrors([&] {
    const ae::KazemiModel model(path);
    static const ae::Image image = [] {
      ae::Image im;
      im.width = im.height = 48;
      for (int i = 0; i < im.width * im.height; ++i)
        for (int c = 0; c < 3; ++c) im.rgb.push_back(static_cast<float>((i * 7 + c) % 97) / 97);
      return im;
    }();
    ae::FullImageSource source(image);
    std::vector<float> xy(2 * static_cast<size_t>(model.points()));
    model.Fit(source, ae::FaceBox{0, 0, 48, 48}, ae::FaceBox{8, 8, 32, 28}, xy.data());
  });
  return 0;
}
