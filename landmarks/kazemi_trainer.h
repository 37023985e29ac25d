// Training the FacemarkKazemi model of landmarks/detector.h: an ensemble of
// regression trees (Kazemi & Sullivan, CVPR 2014) fitted by gradient boosting
// on (image, face box, oracle landmarks) samples, written in the binary format
// cv::face::FacemarkKazemi::loadModel reads.
//
// Why not OpenCV's own trainers: FacemarkKazemi::training seeds its split
// candidates with time(0) and accumulates sums from parallel_for_ bodies
// without synchronisation, and FacemarkLBF::training seeds its trees with
// getTickCount() and mirror-augments every sample with the 68-point iBUG
// left/right swap (for any other landmark count it flips the image without
// swapping labels). Neither gives a reproducible or a correct 100-point model.
// This trainer is deterministic: the same samples, options and seed give the
// same model bytes at any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "landmarks/detector.h"
#include "render/image.h"

namespace ae {

struct KazemiTrainOptions {
  int cascades = 10;     // cascade levels (each re-samples pixels around the current shape)
  int trees = 60;        // trees per cascade level
  int depth = 4;         // split levels per tree (2^depth leaves)
  int oversampling = 8;  // initial shapes per training image
  int pixels = 400;      // candidate pixel coordinates per cascade level
  int splits = 20;       // random split candidates per node
  float lambda = 0.1f;   // pixel-pair prior exp(-distance / lambda), unit-box units
  float learning_rate = 0.1f;
  uint64_t seed = 1;
  int threads = 1;  // worker threads for split search; the model does not depend on it

  std::string Validate() const;
};

class KazemiTrainer {
 public:
  // `points` landmarks per sample. Throws ae::Error(kUsage) on bad options.
  KazemiTrainer(const KazemiTrainOptions& options, int points);
  ~KazemiTrainer();
  KazemiTrainer(const KazemiTrainer&) = delete;
  KazemiTrainer& operator=(const KazemiTrainer&) = delete;

  // Adds one image with the face box FaceFinder found on it and its oracle
  // landmarks (points() (x, y) pairs, image pixels, all finite). Keeps only
  // the facemark's crop of the image (8-bit intensities), ~0.3 MB.
  void AddSample(const Image& image, const FaceBox& box, const float* xy);
  int samples() const;

  // Trains and writes the model to `model_path` (temporary file + rename).
  // `progress(done, total)` is called after each cascade level when set.
  // Throws ae::Error(kUsage) with fewer than 2 samples, kIo on write errors.
  void Train(const std::string& model_path,
             const std::function<void(int, int)>& progress = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ae
