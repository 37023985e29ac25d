// A linear (PCA) model of 2-D landmark shapes, learnt from oracle shapes, and
// the Ceres refinement that fits it robustly to detected points.
//
// Shape frame: a shape is L (x, y) points; the model lives in a normalised
// frame (centroid 0, RMS distance to the centroid 1) and an image shape is
// s R (mean + modes^T c) + t, a similarity of the model shape.
#pragma once

#include <string>
#include <vector>

namespace ae {

struct ShapeModel {
  int points = 0;
  std::vector<float> mean;   // 2L, normalised frame
  std::vector<float> modes;  // K x 2L, orthonormal rows
  std::vector<float> sigma;  // K, standard deviation of each mode's coefficient
  int modes_count() const { return static_cast<int>(sigma.size()); }
};

// Learns a K-mode model from `count` shapes of `points` landmarks (pixels,
// count * points * 2 floats): generalised Procrustes alignment (similarity),
// then PCA. Deterministic. Throws ae::Error(kUsage) when count < 2 or K is not
// in [1, min(count - 1, 2L - 4)].
ShapeModel LearnShapeModel(const std::vector<float>& shapes, int count, int points, int modes);

// Stored as one float32 .npy of shape (K + 2, 2L): row 0 the mean, row 1 the
// sigmas (first K entries, then zeros), rows 2.. the modes. Atomic write.
void WriteShapeModel(const std::string& path, const ShapeModel& model);
ShapeModel ReadShapeModel(const std::string& path);

struct RefineOptions {
  float huber_px = 2.0f;      // Huber loss scale on point residuals, pixels
  float prior_weight = 1.0f;  // weight of the Gaussian prior on mode coefficients
  int max_iterations = 15;
  std::string Validate() const;
};

// Fits the model to `detected` (L (x, y) pixels) with a Huber loss and a prior
// on the coefficients (Ceres, one thread, deterministic); writes the model's
// shape to `refined` (may alias `detected`). Throws ae::Error(kInput) when the
// model's point count is not the detection's.
void RefineShape(const ShapeModel& model, const RefineOptions& options, const float* detected,
                 int points, float* refined);

}  // namespace ae
