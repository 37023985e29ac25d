// Writing and reading images. PNG (8-bit sRGB) is for people, via OpenImageIO;
// EXR (half linear RGB + Z + N + ids + barycentrics) is for tools, via OpenEXR.
// Writes are atomic: a temporary file in the same folder, then rename.
#pragma once

#include <string>

#include "render/image.h"

namespace ae {

void WritePng(const std::string& path, const Image& image);
void WriteExr(const std::string& path, const Image& image);

// Reads a PNG/JPEG/EXR into image.rgb (linear; sRGB-decoded for 8-bit files).
// AOVs are left empty.
Image ReadImage(const std::string& path);

// 8-bit sRGB encoding used for PNG output (exact, table-free; IEC 61966-2-1).
unsigned char LinearToSrgb8(float linear);
float Srgb8ToLinear(unsigned char srgb);

}  // namespace ae
