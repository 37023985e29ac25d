// `avatar-eval info`: a human-readable description of an avatar.
#pragma once

#include <string>

#include "decoder/avatar.h"
#include "decoder/neural/neural_model.h"

namespace ae {

// Coefficient names, vertex/triangle counts, materials, texture sizes, texture
// basis layers, the landmark anchors score would use (a sidecar beside the
// file, else the glTF extras; ResolveAvatarLandmarks) with their scheme,
// source and region counts, camera and lights; for a neural avatar its
// decoder (DescribeNeuralModel). Multi-line, ends with a newline.
std::string DescribeAvatar(const Avatar& avatar);

// A neural avatar's decoder: file, size, parameters, opset, IR version,
// producer, operators, and each input and output with its element type,
// declared shape and what the descriptor makes of it.
std::string DescribeNeuralModel(const NeuralModel& model);

}  // namespace ae
