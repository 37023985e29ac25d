// Drawing landmarks on a render, coloured by region, for people to look at.
#pragma once

#include <cstdint>

#include "landmarks/scheme.h"
#include "render/image.h"

namespace ae {

// Linear-RGB colour of a region's dots: jaw yellow, eyebrows orange, eyes
// cyan, nose magenta, mouth green; unknown regions white.
void RegionColor(const std::string& region, float rgb[3]);

// Draws a filled disc of `radius` pixels at every landmark with a finite
// position onto image.rgb (in place). Invisible landmarks (visibility 0, when
// `visibility` is given) are drawn as a ring instead. Points index `scheme`.
void DrawLandmarks(const LandmarkScheme& scheme, const float* xy, const uint8_t* visibility,
                   float radius, Image* image);

}  // namespace ae
