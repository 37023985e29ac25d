// The rigid or jaw-driven parts inside and beside the head: eyeballs,
// teeth, tongue, mouth cavity and ears. Each is a Surface with its targets.
#pragma once

#include "assets/generator/head_shape.h"
#include "assets/generator/skin_rig.h"
#include "assets/generator/surface.h"

namespace ae::assets {

// Gaze: eyeLook* at weight 1 rotates the eyeball by this much.
constexpr double kGazeAngleDeg = 27.0;

// Both eyeballs (sclera / iris / pupil materials), rotating with eyeLook*.
Surface MakeEyes(const HeadShape& head);

// Upper and lower teeth, tongue and the mouth cavity, behind the lip seam.
// The lower teeth, tongue and the lower cavity follow the jaw.
Surface MakeMouthInterior(const HeadShape& head, const SkinRig& skin);

// Two simple ears (static, skin material; UVs on a plain skin texel).
Surface MakeEars(const HeadShape& head, const glm::dvec2& skin_uv);

// Jaw motion shared by the skin and the mouth interior: jawOpen rotates about
// this pivot (X axis) by kJawAngle; jawLeft/Right/Forward translate.
glm::dvec3 JawPivot();

}  // namespace ae::assets
