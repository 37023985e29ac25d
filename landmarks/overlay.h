// Drawing landmarks on a render, coloured by region, for people to look at.
#pragma once

#include <cstdint>

#include "landmarks/scheme.h"
#include "render/image.h"

namespace ae {

// Linear-RGB colour of a region's dots: jaw yellow, eyebrows orange, eyes
// cyan, nose magenta, mouth green, as always; any other region of `scheme`
// the k-th colour of a fixed 8-colour palette (blue, red, violet, pale green,
// white, teal, pink, brown; repeating), k its place among the scheme's other
// regions in report order. A region the scheme lacks is white.
void RegionColor(const LandmarkScheme& scheme, const std::string& region, float rgb[3]);

// Draws a filled disc of `radius` pixels at every landmark with a finite
// position onto image.rgb (in place). Invisible landmarks (visibility 0, when
// `visibility` is given) are drawn as a ring instead. Points index `scheme`.
void DrawLandmarks(const LandmarkScheme& scheme, const float* xy, const uint8_t* visibility,
                   float radius, Image* image);

}  // namespace ae
