#include "decoder/exr_header_check.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "decoder/error.h"
#include "decoder/input_limits.h"

namespace ae {
namespace {

int32_t Le32(const unsigned char* p) {
  uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = v << 8 | p[k];
  int32_t s;
  std::memcpy(&s, &v, 4);
  return s;
}

// Scanlines per chunk of each OpenEXR compression (ImfCompression.h order).
int LinesPerChunk(unsigned char compression) {
  switch (compression) {
    case 3:  // ZIP
    case 5:  // PXR24
      return 16;
    case 4:  // PIZ
    case 6:  // B44
    case 7:  // B44A
    case 8:  // DWAA
      return 32;
    case 9:  // DWAB
      return 256;
    default:  // NONE, RLE, ZIPS
      return 1;
  }
}

// The bytes OpenEXR 3.1 reads for the value of an attribute of a fixed-size
// type, whatever size the header declares (TypedAttribute<T>::readValueFrom
// reads sizeof the value, not the declared size); 0 for other types. A
// declared size that differs would leave OpenEXR reading the rest of the
// header from the wrong byte.
size_t FixedValueBytes(const std::string& type) {
  static const struct {
    const char* type;
    size_t bytes;
  } kFixed[] = {
      {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
      {"compression", 1}, {"double", 8},   {"envmap", 1},
      {"float", 4},       {"int", 4},      {"keycode", 28},
      {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
      {"m44f", 64},       {"m44d", 128},   {"rational", 8},
      {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
      {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
      {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1},
  };
  for (const auto& f : kFixed)
    if (type == f.type) return f.bytes;
  return 0;
}

}  // namespace

void CheckExrHeaders(const std::string& context, const unsigned char* data, size_t size) {
  static const unsigned char kMagic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (size < 8 || std::memcmp(data, kMagic, 4) != 0) return;
  const uint32_t flags = static_cast<uint32_t>(Le32(data + 4));
  const bool multipart = flags & 0x1000, tiled = flags & 0x200;
  const size_t max_name = (flags & 0x400) ? 255 : 31;
  size_t at = 8;
  auto fail = [&](int part, const std::string& what) {
    throw InputError(context + ": EXR header " + std::to_string(part) + ": " + what);
  };
  // A NUL-terminated name of at most max_name characters at `at`.
  auto name = [&](int part, const char* what) {
    const size_t end = at + max_name + 1 < size ? at + max_name + 1 : size;
    const void* nul = std::memchr(data + at, 0, end - at);
    if (!nul) fail(part, std::string(what) + " at byte " + std::to_string(at) + ": unterminated");
    std::string s(reinterpret_cast<const char*>(data + at),
                  static_cast<const unsigned char*>(nul) - (data + at));
    at += s.size() + 1;
    return s;
  };
  for (int part = 0;; ++part) {
    if (at >= size) fail(part, "truncated (no end of header)");
    if (part > 0 && data[at] == 0) return;  // the empty header ending a multi-part list
    bool have_window = false;
    int32_t box[4] = {0, 0, 0, 0};
    unsigned char compression = 0;
    bool have_chunks = false;
    int32_t chunks = 0;
    while (true) {
      if (at >= size) fail(part, "truncated (no end of header)");
      if (data[at] == 0) {
        ++at;
        break;
      }
      const std::string attr = name(part, "attribute name");
      const std::string type = name(part, "attribute type");
      if (at + 4 > size) fail(part, "attribute '" + attr + "': truncated size");
      const int32_t n = Le32(data + at);
      at += 4;
      if (n < 0 || static_cast<size_t>(n) > size - at)
        fail(part, "attribute '" + attr + "' (" + type + ") size " + std::to_string(n) +
                       ": the file has " + std::to_string(size - at) + " bytes after it");
      const size_t fixed = FixedValueBytes(type);
      if (fixed != 0 && static_cast<size_t>(n) != fixed)
        fail(part, "attribute '" + attr + "' (" + type + ") size " + std::to_string(n) + ": a " +
                       type + " is " + std::to_string(fixed) + " bytes");
      if (type == "chlist") {
        // OpenEXR reads channels up to the empty name, not the declared
        // size: each is a name of at most 255 characters and 16 bytes.
        size_t c = at;
        const size_t end = at + static_cast<size_t>(n);
        while (c < end && data[c] != 0) {
          const void* nul = std::memchr(data + c, 0, std::min<size_t>(end - c, 256));
          if (!nul) break;
          c = static_cast<size_t>(static_cast<const unsigned char*>(nul) - data) + 1 + 16;
        }
        if (c >= end || data[c] != 0 || c + 1 != end)
          fail(part, "attribute '" + attr + "' (chlist) size " + std::to_string(n) +
                         ": its channel list does not end with the attribute's last byte");
      }
      if (attr == "dataWindow" && type == "box2i" && n == 16) {
        for (int k = 0; k < 4; ++k) box[k] = Le32(data + at + 4 * k);
        have_window = true;
      } else if (attr == "compression" && n == 1) {
        compression = data[at];
      } else if (attr == "chunkCount" && type == "int" && n == 4) {
        chunks = Le32(data + at);
        have_chunks = true;
      }
      at += static_cast<size_t>(n);
    }
    if (have_window)
      CheckImageSize(context,
                     "EXR header " + std::to_string(part) + ": dataWindow (" +
                         std::to_string(box[0]) + ", " + std::to_string(box[1]) + ")..(" +
                         std::to_string(box[2]) + ", " + std::to_string(box[3]) + ")",
                     int64_t{box[2]} - box[0] + 1, int64_t{box[3]} - box[1] + 1, 1);
    // The offset table (8 bytes per chunk) follows the headers: a claim of
    // more chunks than the file has room for is refused before OpenEXR
    // sizes the table by it.
    if (have_chunks && chunks < 0)
      fail(part, "chunkCount " + std::to_string(chunks) + ": negative");
    const int64_t rows = have_window ? int64_t{box[3]} - box[1] + 1 : 0;
    const int64_t table = have_chunks ? chunks : tiled ? 0 : rows / LinesPerChunk(compression);
    if (static_cast<uint64_t>(table) > size / 8)
      fail(part, std::to_string(table) + " chunks (" +
                     (have_chunks ? "chunkCount" : "dataWindow rows / lines per chunk") +
                     "): the file has room for " + std::to_string(size / 8) + " offsets");
    if (!multipart) return;
  }
}

}  // namespace ae
