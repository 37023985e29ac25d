// Writing and reading images. PNG (8-bit sRGB) is for people, via OpenImageIO;
// EXR is for tools, via OpenEXR (ZIP compressed, scanlines), channels:
//   R, G, B      HALF   linear RGB
//   Z            FLOAT  Image::depth (+inf = background)
//   N.X N.Y N.Z  HALF   Image::normal
//   objectId     UINT   Image::object_id (0xFFFFFFFF = background)
//   primId       UINT   Image::prim_id
//   bary.u bary.v FLOAT Image::barycentric
// AOV channels are written only when the Image has them. Writes are atomic: a
// temporary file in the same folder, then rename; on any error the temporary
// is removed and ae::Error names the path (kIo for file system / library
// failures, kInput for an inconsistent Image).
#pragma once

#include <string>

#include "render/image.h"

namespace ae {

void WritePng(const std::string& path, const Image& image);
void WriteExr(const std::string& path, const Image& image);

// Reads any OpenImageIO format into image.rgb (linear): 8-bit and other
// integer files are sRGB-decoded (8-bit exactly via Srgb8ToLinear), float/half
// files (EXR) are taken as linear. Channels R, G, B by name when present, else
// the first three; 1-2 channel images are grey. AOVs are left empty.
Image ReadImage(const std::string& path);

// 8-bit sRGB encoding used for PNG output (exact IEC 61966-2-1 curve in
// double, round half up; NaN and values <= 0 give 0, >= 1 give 255).
unsigned char LinearToSrgb8(float linear);
float Srgb8ToLinear(unsigned char srgb);

}  // namespace ae
