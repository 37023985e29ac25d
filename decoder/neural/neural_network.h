// Runs a neural avatar's ONNX decoder (decoder/neural/neural_model.h) with
// OpenCV dnn and writes its tensors into Frames.
#pragma once

#include <memory>
#include <string>

#include "decoder/avatar.h"
#include "decoder/frame.h"

namespace ae {

struct NeuralModel;

class NeuralNetwork {
 public:
  // Imports the ONNX file into OpenCV dnn (OpenCV's own CPU backend) and
  // runs it once on the neutral code, so that an operator OpenCV 4.6 cannot
  // import or an output of the wrong shape is reported at load. `avatar` is
  // the neural avatar (its template's vertices and textures give the
  // expected shapes) and must outlive this object.
  // Throws ae::Error(kInput) naming the ONNX file, and the operator
  // (`op_type` and node) or the tensor, its shape and the expected one.
  explicit NeuralNetwork(const Avatar& avatar);
  ~NeuralNetwork();
  NeuralNetwork(const NeuralNetwork&) = delete;
  NeuralNetwork& operator=(const NeuralNetwork&) = delete;

  // Decodes `n` frames: codes holds n rows of the model's coefficient count
  // (already checked finite). Runs the network on batches of at most the
  // descriptor's `batch` rows. Every row's outputs depend on that row alone
  // (OpenCV's CPU layers compute batch rows independently; checked by
  // neural_decoder_test at 1 and 2 threads), so the bytes do not depend on
  // the batch size or on which frames share a batch.
  // Positions, normals and the textures the decoder outputs are written as
  // described in neural_model.h; other textures stay empty (the avatar's).
  // Thread-safe (one network, calls serialised); for parallel decoding give
  // each thread its own Decoder. A non-finite output value throws
  // ae::Error(kInput) naming `context`, the frame (first_frame + row), the
  // tensor and the element.
  void Decode(const float* codes, int n, Frame* frames, const std::string& context,
              long first_frame) const;

  // Frames per forward.
  int batch() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ae
