#include "decoder/texture_basis.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include <Imath/ImathBox.h>
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>

#include "decoder/error.h"
#include "decoder/exr_header_check.h"
#include "decoder/input_limits.h"

namespace ae {
namespace {

std::string BoxString(const Imath::Box2i& b) {
  return "(" + std::to_string(b.min.x) + ", " + std::to_string(b.min.y) + ")..(" +
         std::to_string(b.max.x) + ", " + std::to_string(b.max.y) + ")";
}

}  // namespace

std::vector<TextureBasisLayer> ReadTextureBasis(const std::string& path, const Avatar& avatar,
                                                int texture_index) {
  {
    CheckInputFile(path);
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw IoError(path + ": cannot open texture basis: " + std::strerror(errno));
    // OpenEXR allocates what the headers claim: check them first.
    const std::string bytes((std::istreambuf_iterator<char>(probe)), {});
    CheckExrHeaders(path, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  }
  if (texture_index < 0 || texture_index >= static_cast<int>(avatar.textures.size()))
    throw InputError(path + ": texture basis for texture " + std::to_string(texture_index) +
                     ": the avatar has " + std::to_string(avatar.textures.size()) + " textures");
  const Texture& tex = avatar.textures[texture_index];

  std::vector<TextureBasisLayer> layers;
  try {
    Imf::MultiPartInputFile file(path.c_str());
    const int parts = file.parts();
    for (int p = 0; p < parts; ++p) {
      const Imf::Header& h = file.header(p);
      const std::string pname = h.hasName() ? h.name() : std::string();
      const std::string where = path + ": part " + std::to_string(p) + " '" + pname + "'";
      if (pname.empty())
        throw InputError(where + ": part has no name (expected a coefficient name)");
      if (h.hasType() && h.type() != Imf::SCANLINEIMAGE && h.type() != Imf::TILEDIMAGE)
        throw InputError(where + ": type " + h.type() + ": expected scanlineimage or tiledimage");
      const int coeff = avatar.coefficient_index(pname);
      if (coeff < 0)
        throw InputError(where + ": names no coefficient of the avatar (" +
                         std::to_string(avatar.coefficient_count()) + " coefficients)");
      for (const char* c : {"R", "G", "B"}) {
        if (!h.channels().findChannel(c)) throw InputError(where + ": missing channel " + c);
      }
      const Imath::Box2i disp = h.displayWindow();
      const Imath::Box2i dw = h.dataWindow();
      // 64-bit: a window of the whole int range is 2^32 wide.
      const int64_t tw = tex.width > 0 ? tex.width : int64_t{disp.max.x} - disp.min.x + 1;
      const int64_t th = tex.width > 0 ? tex.height : int64_t{disp.max.y} - disp.min.y + 1;
      if (disp.min.x != 0 || disp.min.y != 0 || disp.max.x != tw - 1 || disp.max.y != th - 1)
        throw InputError(where + ": displayWindow " + BoxString(disp) + ": expected (0, 0)..(" +
                         std::to_string(tw - 1) + ", " + std::to_string(th - 1) +
                         ") to match texture " + std::to_string(texture_index) + " '" + tex.name +
                         "'");
      if (dw.min.x < 0 || dw.min.y < 0 || dw.max.x >= tw || dw.max.y >= th || dw.isEmpty())
        throw InputError(where + ": dataWindow " + BoxString(dw) + ": outside the " +
                         std::to_string(tw) + "x" + std::to_string(th) + " texture");
      // The window is what the header claims; the pixels are read into it.
      CheckImageSize(where, "dataWindow " + BoxString(dw), int64_t{dw.max.x} - dw.min.x + 1,
                     int64_t{dw.max.y} - dw.min.y + 1, 3 * sizeof(float));
      TextureBasisLayer layer;
      layer.coefficient = coeff;
      layer.texture = texture_index;
      layer.x0 = dw.min.x;
      layer.y0 = dw.min.y;
      layer.width = dw.max.x - dw.min.x + 1;
      layer.height = dw.max.y - dw.min.y + 1;
      layer.delta.assign(static_cast<size_t>(layer.width) * layer.height * 3, 0.0f);
      Imf::FrameBuffer fb;
      const size_t xs = 3 * sizeof(float), ys = xs * layer.width;
      fb.insert("R", Imf::Slice::Make(Imf::FLOAT, &layer.delta[0], dw, xs, ys));
      fb.insert("G", Imf::Slice::Make(Imf::FLOAT, &layer.delta[1], dw, xs, ys));
      fb.insert("B", Imf::Slice::Make(Imf::FLOAT, &layer.delta[2], dw, xs, ys));
      Imf::InputPart part(file, p);
      part.setFrameBuffer(fb);
      part.readPixels(dw.min.y, dw.max.y);
      for (size_t i = 0; i < layer.delta.size(); ++i) {
        if (!std::isfinite(layer.delta[i]))
          throw InputError(where + ": texel " + std::to_string(i / 3) + " channel " + "RGB"[i % 3] +
                           " is not finite");
      }
      layers.push_back(std::move(layer));
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n' || c == '\r') c = ' ';
    throw InputError(path + ": not a readable OpenEXR texture basis: " + msg);
  }
  return layers;
}

void WriteTextureBasis(const std::string& path, int texture_width, int texture_height,
                       const std::vector<std::string>& coefficient_names,
                       const std::vector<TextureBasisLayer>& layers) {
  if (layers.empty()) throw UsageError(path + ": WriteTextureBasis: no layers to write");
  if (texture_width <= 0 || texture_height <= 0)
    throw UsageError(path + ": WriteTextureBasis: texture size " + std::to_string(texture_width) +
                     "x" + std::to_string(texture_height) + " must be positive");
  const Imath::Box2i disp(Imath::V2i(0, 0), Imath::V2i(texture_width - 1, texture_height - 1));
  std::vector<Imf::Header> headers;
  std::vector<std::vector<Imath::half>> pixels;
  std::vector<bool> seen(coefficient_names.size(), false);
  for (size_t i = 0; i < layers.size(); ++i) {
    const TextureBasisLayer& l = layers[i];
    const std::string where = path + ": layers[" + std::to_string(i) + "]";
    if (l.coefficient < 0 || l.coefficient >= static_cast<int>(coefficient_names.size()))
      throw UsageError(where + ".coefficient " + std::to_string(l.coefficient) + ": outside [0, " +
                       std::to_string(coefficient_names.size()) + ")");
    // EXR part names are unique, so a coefficient has at most one layer per file.
    if (seen[l.coefficient])
      throw UsageError(where + ".coefficient " + std::to_string(l.coefficient) + " '" +
                       coefficient_names[l.coefficient] + "': a second layer for it");
    seen[l.coefficient] = true;
    if (l.width <= 0 || l.height <= 0 || l.x0 < 0 || l.y0 < 0 || l.x0 + l.width > texture_width ||
        l.y0 + l.height > texture_height)
      throw UsageError(where + ": rectangle x0=" + std::to_string(l.x0) +
                       " y0=" + std::to_string(l.y0) + " " + std::to_string(l.width) + "x" +
                       std::to_string(l.height) + ": outside the " + std::to_string(texture_width) +
                       "x" + std::to_string(texture_height) + " texture");
    if (l.delta.size() != static_cast<size_t>(l.width) * l.height * 3)
      throw UsageError(where + ".delta: size " + std::to_string(l.delta.size()) + ", expected " +
                       std::to_string(static_cast<size_t>(l.width) * l.height * 3));
    const Imath::Box2i dw(Imath::V2i(l.x0, l.y0),
                          Imath::V2i(l.x0 + l.width - 1, l.y0 + l.height - 1));
    Imf::Header h(disp, dw);
    h.setName(coefficient_names[l.coefficient]);
    h.setType(Imf::SCANLINEIMAGE);
    h.compression() = Imf::ZIP_COMPRESSION;
    h.channels().insert("R", Imf::Channel(Imf::HALF));
    h.channels().insert("G", Imf::Channel(Imf::HALF));
    h.channels().insert("B", Imf::Channel(Imf::HALF));
    headers.push_back(h);
    std::vector<Imath::half> px(l.delta.size());
    for (size_t k = 0; k < px.size(); ++k) px[k] = Imath::half(l.delta[k]);
    pixels.push_back(std::move(px));
  }

  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + ".exr";
  try {
    Imf::MultiPartOutputFile file(tmp.c_str(), headers.data(), static_cast<int>(headers.size()));
    for (size_t i = 0; i < layers.size(); ++i) {
      const Imath::Box2i dw = headers[i].dataWindow();
      const size_t xs = 3 * sizeof(Imath::half), ys = xs * layers[i].width;
      Imf::FrameBuffer fb;
      fb.insert("R", Imf::Slice::Make(Imf::HALF, &pixels[i][0], dw, xs, ys));
      fb.insert("G", Imf::Slice::Make(Imf::HALF, &pixels[i][1], dw, xs, ys));
      fb.insert("B", Imf::Slice::Make(Imf::HALF, &pixels[i][2], dw, xs, ys));
      Imf::OutputPart part(file, static_cast<int>(i));
      part.setFrameBuffer(fb);
      part.writePixels(layers[i].height);
    }
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n' || c == '\r') c = ' ';
    throw IoError(path + ": cannot write texture basis: " + msg);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot rename temporary file into place: " + reason);
  }
}

}  // namespace ae
