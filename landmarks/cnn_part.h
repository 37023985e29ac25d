// A CNN part model: a small convolutional network (trained with PyTorch by
// landmarks/cnn/train_part_cnn.py, exported to ONNX, run by OpenCV dnn) that
// refines one region's landmarks (the mouth, in the shipped model) from
// patches of the render around the detector's current estimate. It is the
// detector's last stage (landmarks/detector.h): the FacemarkKazemi cascades
// place the points, the network corrects each from the pixels around it.
//
// Why patches: shape-indexed regression trees do not follow lips driven far
// outside the shapes they were trained on (random ARKit combinations,
// landmarks/README.md), and a network on a whole mouth crop small enough to
// train on two CPU cores reads it at ~5 image pixels per input pixel (measured
// 6.1 px RMSE on random renders against the cascades' 3.3). A patch at the
// render's own resolution sees the lip edge itself.
//
// Per point i, the patch covers the sP x sP block of image pixels (s = the
// integer `scale`) whose centre is the pixel corner nearest the estimate
// (block corner (lround(x) - sP/2, lround(y) - sP/2)), sRGB-encoded BGR bytes
// (outside the image 0), shrunk to P x P by averaging s x s byte blocks
// (OpenCV INTER_AREA). The network maps a (K, 3, P, P) float batch (bytes /
// 255, point i's patch in row i) to (K, 2K): row i, columns 2i and 2i+1, is
// point i's offset from its patch centre in units of sP / 2 pixels (one output
// head per point over a shared trunk). `passes` repeats the correction from
// the corrected points. Several models of one region run in order, each
// trained on what the ones before it hand it (the shipped mouth: two scale-1
// stages; a scale-2 stage reaches twice as far on the mean of 2x2 pixels).
//
// A stage may have a shape head (landmarks/cnn/train_shape_head.py): a patch
// shows a lip edge but not where along the edge its point sits (on random
// renders most of the lower lips' error is along the lip), so a second,
// small network sees the whole region. Inputs "offsets" (1, 2K), the point
// heads' offsets (point i's, in columns 2i and 2i+1, units of sP / 2), and
// "points" (1, 2K), the K points the patches are cut at (image px) minus
// their mean, divided by their RMS distance from the mean (computed in
// double, stored as float); output (1, 2K): the corrected offsets, used in
// their place. Points that coincide (RMS distance 0) are left as they are.
//
// Files: MODEL.REGION.onnx and its description MODEL.REGION.onnx.json:
//   {"format": "avatar-eval-cnn-part", "version": 1, "region": "mouth",
//    "points": 32, "patchSize": 32, "scale": 1, "passes": 1,
//    "shapeHead": {"file": "MODEL.REGION.shape.onnx", ...}}
// `shapeHead` is optional; its `file` is a file name beside the description.
// Other keys (the recipe, validation errors) are informational.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "landmarks/detector.h"
#include "landmarks/pixel_source.h"
#include "render/image.h"

namespace ae {

struct CnnPartInfo {
  std::string region;
  int points = 0;      // K
  int patch_size = 0;  // P (even)
  int scale = 1;       // s: image pixels per patch pixel, per axis
  int passes = 1;
  std::string shape_head;  // the shape head's path ("" = none)
};

// Reads MODEL.onnx.json; throws ae::Error (kIo missing, kInput bad field,
// naming the file, field and value).
CnnPartInfo ReadCnnPartInfo(const std::string& json_path);

// The patch of point (x, y): its top-left pixel, and its centre in image
// coordinates (render/image.h: pixel centres at +0.5), as defined above.
// False for a non-finite point or one more than 1e6 px outside.
// `block` = sP, the patch's side in image pixels.
bool CnnPatchCorner(float x, float y, int block, int* x0, int* y0);

// P x P x 3 bytes, row-major BGR, of the patch whose block has corner
// (x0, y0), appended to `out`. Training patches
// (pipeline/jobs/landmark_crops_job.h) and fitting both use it.
void AppendCnnPatch(const Image& image, int x0, int y0, int patch_size, int scale,
                    std::vector<uint8_t>* out);

// One loaded model. Not thread-safe (one per detector).
class CnnPartModel {
 public:
  // `model` = MODEL.REGION.onnx; its .json beside it. `indices` are the
  // region's landmark indices in the model's point order. Throws ae::Error
  // (kIo missing file, kInput a model OpenCV cannot import (with OpenCV's
  // message, which names the node and operator) or one whose output is not
  // (K, 2K)).
  CnnPartModel(const std::string& model, const std::vector<int>& indices);
  ~CnnPartModel();
  CnnPartModel(const CnnPartModel&) = delete;
  CnnPartModel& operator=(const CnnPartModel&) = delete;

  // Refines the part's points of `xy` (L (x, y) pairs, image pixels). A pass
  // whose input point or output is not finite changes nothing and ends the
  // fit: false when that is the first pass (`xy` untouched), else true with
  // the last complete pass's points.
  bool Fit(const Image& image, float* xy);
  // The same, requesting every patch's pixels from `source` first.
  bool Fit(PixelSource& source, float* xy);

  const CnnPartInfo& info() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ae
