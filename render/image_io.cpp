#include "render/image_io.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <Imath/half.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include "decoder/atomic_file.h"
#include "decoder/error.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

// A unique temporary name next to `path` (same directory, so rename is atomic).
std::string TempPath(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const std::string name = "." + p.filename().string() + ".tmp." + std::to_string(getpid()) + "." +
                           std::to_string(counter.fetch_add(1));
  return (p.parent_path() / name).string();
}

// Runs `write(temp)` then renames temp -> path; removes the temp file on any
// failure. `write` throws ae::Error on failure.
void WriteAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  const std::string temp = TempPath(path);
  try {
    write(temp);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw IoError(path + ": cannot rename the temporary file into place: " + ec.message());
  }
}

void CheckImage(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0)
    throw InputError(path + ": image size " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + ": must be positive");
  if (image.rgb.size() != 3 * image.pixel_count())
    throw InputError(path + ": rgb.size() = " + std::to_string(image.rgb.size()) + ": != 3 * " +
                     std::to_string(image.pixel_count()) + " pixels");
}

void CheckAov(const std::string& path, const char* name, size_t size, size_t expected) {
  if (size != 0 && size != expected)
    throw InputError(path + ": " + name + ".size() = " + std::to_string(size) +
                     ": != " + std::to_string(expected) + " (or 0)");
}

double SrgbEncode(double l) {
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

double SrgbDecode(double s) {
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

}  // namespace

unsigned char LinearToSrgb8(float linear) {
  // NaN and negatives -> 0, > 1 -> 255; round half up.
  if (!(linear > 0.0f)) return 0;
  if (linear >= 1.0f) return 255;
  const double v = std::floor(SrgbEncode(linear) * 255.0 + 0.5);
  return static_cast<unsigned char>(std::min(std::max(v, 0.0), 255.0));
}

float Srgb8ToLinear(unsigned char srgb) {
  return static_cast<float>(SrgbDecode(static_cast<double>(srgb) / 255.0));
}

void WritePng(const std::string& path, const Image& image) {
  CheckImage(path, image);
  std::vector<unsigned char> bytes(image.rgb.size());
  for (size_t k = 0; k < bytes.size(); ++k) bytes[k] = LinearToSrgb8(image.rgb[k]);
  // Encoded in memory, then written by WriteFileAtomic, which checks every
  // write: OIIO's PNG writer does not report a failed write to a file (on a
  // full disk it "succeeds" with an empty or cut file).
  std::vector<unsigned char> file;
  OIIO::Filesystem::IOVecOutput proxy(file);
  auto out = OIIO::ImageOutput::create("png");
  if (!out) throw IoError(path + ": cannot create a PNG writer: " + OneLine(OIIO::geterror()));
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  OIIO::Filesystem::IOProxy* proxy_ptr = &proxy;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_ptr);
  if (!out->open(path, spec)) throw IoError(path + ": cannot encode: " + OneLine(out->geterror()));
  if (!out->write_image(OIIO::TypeDesc::UINT8, bytes.data()))
    throw IoError(path + ": encoding failed: " + OneLine(out->geterror()));
  if (!out->close()) throw IoError(path + ": encoding failed: " + OneLine(out->geterror()));
  WriteFileAtomic(path, std::string(file.begin(), file.end()));
}

void WriteExr(const std::string& path, const Image& image) {
  CheckImage(path, image);
  const size_t np = image.pixel_count();
  CheckAov(path, "depth", image.depth.size(), np);
  CheckAov(path, "normal", image.normal.size(), 3 * np);
  CheckAov(path, "object_id", image.object_id.size(), np);
  CheckAov(path, "prim_id", image.prim_id.size(), np);
  CheckAov(path, "barycentric", image.barycentric.size(), 2 * np);
  std::vector<Imath::half> rgb(image.rgb.begin(), image.rgb.end());
  std::vector<Imath::half> normal(image.normal.begin(), image.normal.end());
  WriteAtomically(path, [&](const std::string& temp) {
    try {
      const int w = image.width, h = image.height;
      Imf::Header header(w, h);
      header.compression() = Imf::ZIP_COMPRESSION;
      Imf::FrameBuffer fb;
      auto add = [&](const char* name, Imf::PixelType type, const void* base, size_t elem,
                     size_t count) {
        header.channels().insert(name, Imf::Channel(type));
        fb.insert(name, Imf::Slice(type, const_cast<char*>(static_cast<const char*>(base)),
                                   elem * count, elem * count * w));
      };
      const size_t hs = sizeof(Imath::half);
      add("R", Imf::HALF, rgb.data(), hs, 3);
      add("G", Imf::HALF, rgb.data() + 1, hs, 3);
      add("B", Imf::HALF, rgb.data() + 2, hs, 3);
      if (!image.depth.empty()) add("Z", Imf::FLOAT, image.depth.data(), sizeof(float), 1);
      if (!normal.empty()) {
        add("N.X", Imf::HALF, normal.data(), hs, 3);
        add("N.Y", Imf::HALF, normal.data() + 1, hs, 3);
        add("N.Z", Imf::HALF, normal.data() + 2, hs, 3);
      }
      if (!image.object_id.empty())
        add("objectId", Imf::UINT, image.object_id.data(), sizeof(uint32_t), 1);
      if (!image.prim_id.empty())
        add("primId", Imf::UINT, image.prim_id.data(), sizeof(uint32_t), 1);
      if (!image.barycentric.empty()) {
        add("bary.u", Imf::FLOAT, image.barycentric.data(), sizeof(float), 2);
        add("bary.v", Imf::FLOAT, image.barycentric.data() + 1, sizeof(float), 2);
      }
      Imf::OutputFile file(temp.c_str(), header);
      file.setFrameBuffer(fb);
      file.writePixels(h);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw IoError(path + ": cannot write EXR: " + OneLine(e.what()));
    }
  });
}

Image ReadImage(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw IoError(path + ": cannot open image: " + OneLine(OIIO::geterror()));
  const OIIO::ImageSpec spec = in->spec();
  const int w = spec.width, h = spec.height, nc = spec.nchannels;
  if (w <= 0 || h <= 0 || nc <= 0)
    throw InputError(path + ": image size " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                     std::to_string(nc) + ": must be positive");
  // R, G, B by name when present (EXR channel order is alphabetical), else the
  // first channels; one or two channels are grey.
  int ch[3] = {0, std::min(1, nc - 1), std::min(2, nc - 1)};
  if (nc < 3) ch[1] = ch[2] = 0;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < nc; ++k)
      if (spec.channelnames[k] == names[c]) ch[c] = k;
  }
  const size_t np = static_cast<size_t>(w) * h;
  Image image;
  image.width = w;
  image.height = h;
  image.rgb.resize(3 * np);
  const bool srgb8 = spec.format == OIIO::TypeDesc::UINT8;
  const bool integer = spec.format.basetype != OIIO::TypeDesc::FLOAT &&
                       spec.format.basetype != OIIO::TypeDesc::HALF &&
                       spec.format.basetype != OIIO::TypeDesc::DOUBLE;
  if (srgb8) {
    std::vector<unsigned char> data(np * nc);
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, data.data()))
      throw IoError(path + ": read failed: " + OneLine(in->geterror()));
    float table[256];
    for (int v = 0; v < 256; ++v) table[v] = Srgb8ToLinear(static_cast<unsigned char>(v));
    for (size_t p = 0; p < np; ++p)
      for (int c = 0; c < 3; ++c) image.rgb[3 * p + c] = table[data[p * nc + ch[c]]];
  } else {
    std::vector<float> data(np * nc);
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, data.data()))
      throw IoError(path + ": read failed: " + OneLine(in->geterror()));
    for (size_t p = 0; p < np; ++p)
      for (int c = 0; c < 3; ++c) {
        const float v = data[p * nc + ch[c]];
        // Other integer formats (16-bit PNG, ...) are sRGB-encoded too.
        image.rgb[3 * p + c] = integer ? static_cast<float>(SrgbDecode(v)) : v;
      }
  }
  in->close();
  return image;
}

}  // namespace ae
