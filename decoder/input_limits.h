// Limits on what one input may make a reader allocate, checked against the
// sizes a file *claims* (an .npy shape, an .npz member's uncompressed size, a
// glTF buffer's byteLength, an image's or EXR part's width x height) before
// anything that size is allocated, so a hostile or corrupt header of a few
// bytes is a one-line ae::Error instead of an out-of-memory kill.
//
// The defaults are far above what avatar-eval reads in practice (a 10 000-
// frame (T, V, 3) float32 sequence of a 5 000-vertex template is 0.6 GB; a
// 16k x 16k texture is 268 M pixels) and can be raised (or lowered, as
// scripts/fuzz.sh does) per process with environment variables:
//
//   AE_MAX_INPUT_BYTES   bytes of one array, archive member, buffer or
//                        decoded image/layer (default 4294967296 = 4 GiB)
//   AE_MAX_IMAGE_PIXELS  width x height of one image or texture-basis layer
//                        (default 268435456 = 16384 x 16384)
//
// Each takes a positive decimal integer; another value is an
// ae::Error(kUsage) naming the variable, raised by the first reader that
// consults it.
#pragma once

#include <cstdint>
#include <string>

namespace ae {

struct InputLimits {
  uint64_t max_bytes = uint64_t{4} << 30;
  uint64_t max_pixels = uint64_t{16384} * 16384;
};

// The defaults above with the environment's overrides (read on every call,
// so a test or a tool may change them at run time).
InputLimits CurrentInputLimits();

// Throws ae::Error(kInput) "<context>: <field> = <bytes> bytes: over the
// input limit of <max> bytes (raise AE_MAX_INPUT_BYTES)" when `bytes` is over
// CurrentInputLimits().max_bytes.
void CheckInputBytes(const std::string& context, const std::string& field, uint64_t bytes);

// `count` elements of `element_size` bytes each (count * element_size may
// overflow: that is over the limit too).
void CheckInputElements(const std::string& context, const std::string& field, uint64_t count,
                        uint64_t element_size);

// Throws ae::Error(kInput) naming the context, field, the size and the limit
// when width or height is not positive, or width * height is over
// max_pixels, or width * height * bytes_per_pixel is over max_bytes.
void CheckImageSize(const std::string& context, const std::string& field, int64_t width,
                    int64_t height, uint64_t bytes_per_pixel);

// Throws ae::Error(kInput) when `path` names something a reader must not read
// to its end: a character or block device (/dev/zero never ends), a socket
// or a folder ("<path>: a character device, not a file"); or a regular file
// of more than max_bytes. Pipes pass (`--gt <(...)` is a pipe). A path that
// cannot be stat'ed passes too, for the caller's own open to report.
void CheckInputFile(const std::string& path);

}  // namespace ae
