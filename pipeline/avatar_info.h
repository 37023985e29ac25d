// `avatar-eval info`: a human-readable description of an avatar.
#pragma once

#include <string>

#include "decoder/avatar.h"

namespace ae {

// Coefficient names, vertex/triangle counts, materials, texture sizes, texture
// basis layers, landmark regions with counts, camera and lights. Multi-line,
// ends with a newline.
std::string DescribeAvatar(const Avatar& avatar);

}  // namespace ae
