// The skin texture of one identity (base colour) and its texture basis
// (per-coefficient linear-RGB deltas), painted in the head's UV space using
// the skin grid's base points to place features.
#pragma once

#include <string>
#include <vector>

#include "assets/generator/avatar_builder.h"
#include "decoder/avatar.h"

namespace ae::assets {

constexpr int kTextureSize = 1024;

struct PaintedTextures {
  int width = kTextureSize, height = kTextureSize;
  std::vector<float> albedo;                 // linear RGB, top row first
  std::vector<ae::TextureBasisLayer> basis;  // coefficient = ARKit index
};

PaintedTextures PaintTextures(const BuiltAvatar& avatar);

// Writes the albedo as 8-bit sRGB PNG (OpenImageIO), atomically.
void WriteAlbedoPng(const std::string& path, const PaintedTextures& t);

}  // namespace ae::assets
