#include "pipeline/reports/contact_sheet.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "assets/builtin.h"
#include "decoder/decoder.h"
#include "decoder/error.h"
#include "decoder/gltf_loader.h"
#include "render/image_io.h"
#include "render/renderer.h"

namespace ae {
namespace {

constexpr int kLabelBand = 28;  // px above each cell for the column label
constexpr int kNameBand = 110;  // px left of each row for the avatar name

// Draws white text with its baseline starting at (x, y) into a linear-RGB
// image: OpenCV rasterises it into a small coverage mask, which is blended.
void DrawText(Image* img, const std::string& text, int x, int y, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  const int pad = 2, top = y - size.height - pad;
  cv::Mat mask(size.height + baseline + 2 * pad, size.width + 2 * pad, CV_8UC1, cv::Scalar(0));
  cv::putText(mask, text, cv::Point(pad, size.height + pad), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(255), 1, cv::LINE_AA);
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c) {
      const int px = x - pad + c, py = top + r;
      const float a = mask.at<unsigned char>(r, c) / 255.0f;
      if (a == 0.0f || px < 0 || py < 0 || px >= img->width || py >= img->height) continue;
      float* p = &img->rgb[(static_cast<size_t>(py) * img->width + px) * 3];
      for (int k = 0; k < 3; ++k) p[k] = p[k] * (1 - a) + a;
    }
}

}  // namespace

std::vector<ContactSheetColumn> DefaultContactSheetColumns() {
  return {
      {"neutral", {}},
      {"jawOpen", {{"jawOpen", 1.0f}}},
      {"mouthSmile", {{"mouthSmileLeft", 1.0f}, {"mouthSmileRight", 1.0f}}},
      {"eyeBlink", {{"eyeBlinkLeft", 1.0f}, {"eyeBlinkRight", 1.0f}}},
      {"browInnerUp", {{"browInnerUp", 1.0f}}},
      {"mouthPucker", {{"mouthPucker", 1.0f}}},
      {"eyeLookUp", {{"eyeLookUpLeft", 1.0f}, {"eyeLookUpRight", 1.0f}}},
  };
}

std::string ContactSheetOptions::Validate() const {
  if (out.empty()) return "--out: required";
  if (columns.empty()) return "columns: at least one expression is required";
  if (downscale < 1 || downscale > 16)
    return "--downscale = " + std::to_string(downscale) + ": must be in [1, 16]";
  RenderOptions r;
  r.spp = spp;
  r.threads = threads;
  return r.Validate();
}

std::pair<int, int> WriteContactSheet(const ContactSheetOptions& options) {
  if (std::string problem = options.Validate(); !problem.empty()) throw UsageError(problem);
  const std::vector<std::string> avatars =
      options.avatars.empty() ? BuiltinAvatarNames() : options.avatars;

  RenderOptions ro;
  ro.spp = options.spp;
  ro.threads = options.threads;
  const int f = options.downscale;
  const int cw = ro.width / f, ch = ro.height / f;
  const int cols = static_cast<int>(options.columns.size());
  const int rows = static_cast<int>(avatars.size());

  Image sheet;
  sheet.width = kNameBand + cols * cw;
  sheet.height = rows * (kLabelBand + ch);
  sheet.rgb.assign(sheet.pixel_count() * 3, 0.08f);

  for (int row = 0; row < rows; ++row) {
    const Avatar avatar = LoadAvatar(ResolveAvatar(avatars[row]));
    Decoder decoder(avatar);
    Renderer renderer(avatar, ro);
    Frame frame;
    Image img;
    const int y0 = row * (kLabelBand + ch) + kLabelBand;
    for (int col = 0; col < cols; ++col) {
      std::vector<float> w(avatar.coefficient_count(), 0.0f);
      for (const auto& [name, value] : options.columns[col].weights) {
        const int c = avatar.coefficient_index(name);
        if (c < 0)
          throw InputError(avatar.source + ": contact sheet column '" + options.columns[col].label +
                           "': no coefficient '" + name + "'");
        w[c] = value;
      }
      decoder.Decode(w.data(), w.size(), &frame, "contact sheet");
      renderer.Render(frame, &img);
      const int x0 = kNameBand + col * cw;
      // Box filter f x f: exact average of the render's linear pixels.
      for (int y = 0; y < ch; ++y)
        for (int x = 0; x < cw; ++x)
          for (int k = 0; k < 3; ++k) {
            float sum = 0;
            for (int dy = 0; dy < f; ++dy)
              for (int dx = 0; dx < f; ++dx)
                sum +=
                    img.rgb[((static_cast<size_t>(y) * f + dy) * img.width + x * f + dx) * 3 + k];
            sheet.rgb[((static_cast<size_t>(y0) + y) * sheet.width + x0 + x) * 3 + k] =
                sum / (f * f);
          }
      DrawText(&sheet, options.columns[col].label, x0 + 6, y0 - 8, 0.6);
    }
    const std::string name = avatars[row].find('/') == std::string::npos
                                 ? avatars[row]
                                 : avatar.source.substr(avatar.source.find_last_of('/') + 1);
    DrawText(&sheet, name, 8, y0 + ch / 2, 0.7);
  }
  WritePng(options.out, sheet);
  return {sheet.width, sheet.height};
}

}  // namespace ae
