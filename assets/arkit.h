// The 52 ARKit blendshape coefficients (Apple ARFaceAnchor.BlendShapeLocation),
// in the order the built-in avatars use. Each is a weight in [0, 1]; "Left"
// is the subject's own left, +X in the avatar frame (the face looks +Z).
#pragma once

#include <string>
#include <vector>

namespace ae::assets {

enum Arkit : int {
  kEyeBlinkLeft = 0,
  kEyeLookDownLeft = 1,
  kEyeLookInLeft = 2,
  kEyeLookOutLeft = 3,
  kEyeLookUpLeft = 4,
  kEyeSquintLeft = 5,
  kEyeWideLeft = 6,
  kEyeBlinkRight = 7,
  kEyeLookDownRight = 8,
  kEyeLookInRight = 9,
  kEyeLookOutRight = 10,
  kEyeLookUpRight = 11,
  kEyeSquintRight = 12,
  kEyeWideRight = 13,
  kJawForward = 14,
  kJawLeft = 15,
  kJawRight = 16,
  kJawOpen = 17,
  kMouthClose = 18,
  kMouthFunnel = 19,
  kMouthPucker = 20,
  kMouthLeft = 21,
  kMouthRight = 22,
  kMouthSmileLeft = 23,
  kMouthSmileRight = 24,
  kMouthFrownLeft = 25,
  kMouthFrownRight = 26,
  kMouthDimpleLeft = 27,
  kMouthDimpleRight = 28,
  kMouthStretchLeft = 29,
  kMouthStretchRight = 30,
  kMouthRollLower = 31,
  kMouthRollUpper = 32,
  kMouthShrugLower = 33,
  kMouthShrugUpper = 34,
  kMouthPressLeft = 35,
  kMouthPressRight = 36,
  kMouthLowerDownLeft = 37,
  kMouthLowerDownRight = 38,
  kMouthUpperUpLeft = 39,
  kMouthUpperUpRight = 40,
  kBrowDownLeft = 41,
  kBrowDownRight = 42,
  kBrowInnerUp = 43,
  kBrowOuterUpLeft = 44,
  kBrowOuterUpRight = 45,
  kCheekPuff = 46,
  kCheekSquintLeft = 47,
  kCheekSquintRight = 48,
  kNoseSneerLeft = 49,
  kNoseSneerRight = 50,
  kTongueOut = 51,
  kArkitCount = 52,
};

// The names, index = enum value (e.g. names[kJawOpen] == "jawOpen").
const std::vector<std::string>& ArkitNames();

}  // namespace ae::assets
