#include "pipeline/reports/compare_images_job.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>

#include "decoder/atomic_file.h"
#include "decoder/error.h"
#include "pipeline/io/staged_output.h"

namespace ae {
namespace {

namespace fs = std::filesystem;

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Percent(long long n, long long of) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g%%", of > 0 ? 100.0 * n / of : 0.0);
  return buf;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// File extensions (lower case, no dot) some OpenImageIO plugin reads:
// "extension_list" is "tiff:tif,tiff;png:png;openexr:exr;...".
const std::set<std::string>& ImageExtensions() {
  static const std::set<std::string> exts = [] {
    std::set<std::string> s;
    const std::string list = OIIO::get_string_attribute("extension_list");
    std::stringstream formats(list);
    std::string format;
    while (std::getline(formats, format, ';')) {
      const size_t colon = format.find(':');
      std::stringstream es(colon == std::string::npos ? "" : format.substr(colon + 1));
      std::string e;
      while (std::getline(es, e, ',')) s.insert(Lower(e));
    }
    return s;
  }();
  return exts;
}

bool IsImageName(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.empty() || name[0] == '.') return false;  // hidden, e.g. a staging folder
  std::string ext = p.extension().string();
  if (ext.size() < 2) return false;
  return ImageExtensions().count(Lower(ext.substr(1))) > 0;
}

// Image files directly in `dir`, by name.
std::set<std::string> ListImages(const std::string& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e2;
    if (it->is_regular_file(e2) && IsImageName(it->path()))
      names.insert(it->path().filename().string());
  }
  if (ec) throw IoError(dir + ": cannot list folder: " + ec.message());
  return names;
}

std::unique_ptr<OIIO::ImageBuf> Read(const std::string& path) {
  auto buf = std::make_unique<OIIO::ImageBuf>(path);
  if (!buf->read(0, 0, true, OIIO::TypeDesc::FLOAT))
    throw IoError(path + ": cannot read image: " + OneLine(buf->geterror()));
  if (buf->deep()) throw InputError(path + ": deep images are not supported");
  return buf;
}

std::string ChannelList(const OIIO::ImageSpec& spec) {
  std::string s;
  for (int c = 0; c < spec.nchannels; ++c) s += (c ? "," : "") + std::string(spec.channel_name(c));
  return s;
}

bool IsExr(const std::string& path) { return Lower(fs::path(path).extension().string()) == ".exr"; }

// |a - b| scaled so the largest finite difference is 1; see the header.
void WriteDiff(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const std::string& path,
               const std::string& final_path) {
  const OIIO::ImageSpec& spec = a.spec();
  const size_t n = static_cast<size_t>(spec.width) * spec.height * spec.nchannels;
  std::vector<float> pa(n), pb(n), d(n);
  if (!a.get_pixels(a.roi(), OIIO::TypeDesc::FLOAT, pa.data()) ||
      !b.get_pixels(b.roi(), OIIO::TypeDesc::FLOAT, pb.data()))
    throw InternalError(final_path + ": cannot fetch pixels for the difference image");
  float peak = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    const float x = pa[i], y = pb[i];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      const bool same = std::isnan(x) == std::isnan(y) && (std::isnan(x) || x == y);
      d[i] = same ? 0.0f : -1.0f;  // -1 marks a non-finite mismatch
      continue;
    }
    d[i] = std::fabs(x - y);
    peak = std::max(peak, d[i]);
  }
  for (float& v : d) v = v < 0.0f ? 1.0f : (peak > 0.0f ? v / peak : 0.0f);

  const bool exr = IsExr(final_path);
  int channels = spec.nchannels;
  if (!exr && channels > 4) {
    // Keep the first 3 channels (OpenImageIO orders R, G, B first).
    std::vector<float> rgb(static_cast<size_t>(spec.width) * spec.height * 3);
    for (size_t p = 0; p < rgb.size() / 3; ++p)
      for (int c = 0; c < 3; ++c) rgb[p * 3 + c] = d[p * spec.nchannels + c];
    d.swap(rgb);
    channels = 3;
  }
  OIIO::ImageSpec out_spec(spec.width, spec.height, channels,
                           exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  for (int c = 0; c < channels; ++c) out_spec.channelnames[c] = std::string(spec.channel_name(c));
  auto out = OIIO::ImageOutput::create(final_path);
  if (!out)
    throw IoError(final_path +
                  ": no image writer for this extension: " + OneLine(OIIO::geterror()));
  // Encoded in memory where the writer can, then written with checked writes:
  // OIIO's PNG writer reports success when the file system refused the bytes
  // (a full disk).
  std::vector<unsigned char> file;
  OIIO::Filesystem::IOVecOutput proxy(file);
  OIIO::Filesystem::IOProxy* proxy_ptr = &proxy;
  const bool in_memory = out->supports("ioproxy");
  if (in_memory) out_spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_ptr);
  if (!out->open(path, out_spec))
    throw IoError(final_path + ": cannot open for writing: " + OneLine(out->geterror()));
  const bool ok = out->write_image(OIIO::TypeDesc::FLOAT, d.data());
  const bool closed = out->close();
  if (!ok || !closed)
    throw IoError(final_path + ": cannot write difference image: " + OneLine(out->geterror()));
  if (in_memory) WriteFileAtomic(path, std::string(file.begin(), file.end()));
}

// Compares one pair; fills everything but the diff output. Returns the two
// buffers through `a` and `b` when they were comparable.
ImageComparison CompareFiles(const std::string& name, const std::string& ref,
                             const std::string& test, const CompareImagesOptions& o,
                             std::unique_ptr<OIIO::ImageBuf>* a_out,
                             std::unique_ptr<OIIO::ImageBuf>* b_out) {
  ImageComparison r;
  r.name = name;
  r.reference_path = ref;
  r.test_path = test;
  std::unique_ptr<OIIO::ImageBuf> a = Read(ref), b = Read(test);
  const OIIO::ImageSpec &sa = a->spec(), &sb = b->spec();
  r.width = sa.width;
  r.height = sa.height;
  r.channels = sa.nchannels;
  r.verdict = ImageVerdict::kFail;
  if (sa.width != sb.width || sa.height != sb.height || sa.depth != sb.depth) {
    r.reason = "size mismatch: reference " + std::to_string(sa.width) + "x" +
               std::to_string(sa.height) + ", test " + std::to_string(sb.width) + "x" +
               std::to_string(sb.height);
    return r;
  }
  if (sa.nchannels != sb.nchannels) {
    r.reason = "channel mismatch: reference " + std::to_string(sa.nchannels) + " (" +
               ChannelList(sa) + "), test " + std::to_string(sb.nchannels) + " (" +
               ChannelList(sb) + ")";
    return r;
  }
  r.compared = true;
  const OIIO::ImageBufAlgo::CompareResults cr = OIIO::ImageBufAlgo::compare(
      *a, *b, static_cast<float>(o.fail), static_cast<float>(o.warn), OIIO::ROI(), 0);
  // OpenImageIO 2.4 also sets `error` when pixels fail; a real error leaves
  // no failing pixels counted or a message on a buffer.
  if (cr.error && (cr.nfail == 0 || a->has_error() || b->has_error()))
    throw InputError(test + ": cannot compare with " + ref + ": " +
                     OneLine(a->geterror() + " " + b->geterror() + " " + OIIO::geterror()));
  r.mean_error = cr.meanerror;
  r.rms_error = cr.rms_error;
  r.psnr = cr.PSNR;
  r.max_error = cr.maxerror;
  r.max_x = cr.maxx;
  r.max_y = cr.maxy;
  r.max_channel = std::string(sa.channel_name(cr.maxc));
  r.pixels = static_cast<long long>(sa.image_pixels());
  r.failing = static_cast<long long>(cr.nfail);
  r.warning = static_cast<long long>(cr.nwarn);
  const double npix = static_cast<double>(std::max<long long>(1, r.pixels));

  std::vector<std::string> why;
  if (r.failing > o.fail_percent / 100.0 * npix)
    why.push_back(std::to_string(r.failing) + " pixels (" + Percent(r.failing, r.pixels) +
                  ") differ by more than --fail " + Num(o.fail) + " (--failpercent " +
                  Num(o.fail_percent) + ")");
  if (!std::isfinite(r.max_error))
    why.push_back("non-finite mismatch at (" + std::to_string(r.max_x) + ", " +
                  std::to_string(r.max_y) + ") channel " + r.max_channel);
  else if (r.max_error > o.hard_fail)
    why.push_back("max error " + Num(r.max_error) + " > --hardfail " + Num(o.hard_fail));
  if (!why.empty()) {
    for (size_t i = 0; i < why.size(); ++i) r.reason += (i ? "; " : "") + why[i];
  } else if (r.warning > o.warn_percent / 100.0 * npix) {
    r.verdict = ImageVerdict::kWarn;
    r.reason = std::to_string(r.warning) + " pixels (" + Percent(r.warning, r.pixels) +
               ") differ by more than --warn " + Num(o.warn) + " (--warnpercent " +
               Num(o.warn_percent) + ")";
  } else {
    r.verdict = ImageVerdict::kPass;
  }
  *a_out = std::move(a);
  *b_out = std::move(b);
  return r;
}

std::string ReportLine(const ImageComparison& r) {
  std::string s = std::string(VerdictName(r.verdict)) + "  " + r.name;
  if (!r.compared) return s + ": " + r.reason;
  s += "  " + std::to_string(r.width) + "x" + std::to_string(r.height) + "x" +
       std::to_string(r.channels) + "  mean " + Num(r.mean_error) + "  max " + Num(r.max_error);
  if (r.max_error > 0)
    s += " at (" + std::to_string(r.max_x) + ", " + std::to_string(r.max_y) + ") " + r.max_channel;
  s += "  PSNR " + (std::isfinite(r.psnr) ? Num(r.psnr) + " dB" : std::string("inf"));
  s += "  failing " + std::to_string(r.failing) + " (" + Percent(r.failing, r.pixels) + ")";
  s += "  warning " + std::to_string(r.warning) + " (" + Percent(r.warning, r.pixels) + ")";
  if (!r.reason.empty()) s += ": " + r.reason;
  return s;
}

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace

const char* VerdictName(ImageVerdict verdict) {
  switch (verdict) {
    case ImageVerdict::kPass:
      return "PASS";
    case ImageVerdict::kWarn:
      return "WARN";
    case ImageVerdict::kFail:
      return "FAIL";
  }
  return "?";
}

std::string CompareImagesOptions::Validate() const {
  if (reference.empty()) return "--reference: required";
  if (test.empty()) return "--test: required";
  auto nonneg = [](const char* flag, double v) -> std::string {
    if (!(v >= 0)) return std::string(flag) + " = " + Num(v) + ": must be >= 0";
    return "";
  };
  auto percent = [](const char* flag, double v) -> std::string {
    if (!(v >= 0 && v <= 100)) return std::string(flag) + " = " + Num(v) + ": must be in [0, 100]";
    return "";
  };
  for (const std::string& p :
       {nonneg("--fail", fail), percent("--failpercent", fail_percent), nonneg("--warn", warn),
        percent("--warnpercent", warn_percent), nonneg("--hardfail", hard_fail)})
    if (!p.empty()) return p;
  if (!diff.empty() && (diff == reference || diff == test))
    return "--diff = " + diff + ": must not be one of the inputs";
  return "";
}

CompareImagesResult RunCompareImages(const CompareImagesOptions& options) {
  if (std::string problem = options.Validate(); !problem.empty()) throw UsageError(problem);
  std::error_code ec;
  for (const std::string* p : {&options.reference, &options.test})
    if (!fs::exists(*p, ec)) throw IoError(*p + ": no such file or folder");
  const bool ref_dir = fs::is_directory(options.reference, ec);
  const bool test_dir = fs::is_directory(options.test, ec);
  if (ref_dir != test_dir)
    throw UsageError("--reference " + options.reference + " and --test " + options.test +
                     ": must both be files or both be folders");
  if (!options.diff.empty() &&
      (SameFile(options.diff, options.reference) || SameFile(options.diff, options.test)))
    throw UsageError("--diff = " + options.diff + ": must not be one of the inputs");

  CompareImagesResult result;
  result.folders = ref_dir;

  std::optional<StagedOutput> staged;
  std::string diff_name;  // file mode: the diff file's name inside its folder
  if (!options.diff.empty()) {
    if (ref_dir) {
      staged.emplace(options.diff);
    } else {
      const fs::path p(options.diff);
      if (p.filename().empty()) throw UsageError("--diff = " + options.diff + ": not a file name");
      if (std::unique_ptr<OIIO::ImageOutput> probe = OIIO::ImageOutput::create(options.diff);
          !probe)
        throw UsageError("--diff = " + options.diff +
                         ": no image writer for this extension (use .png or .exr)");
      diff_name = p.filename().string();
      staged.emplace(p.parent_path().empty() ? "." : p.parent_path().string());
    }
  }

  auto compare = [&](const std::string& name, const std::string& ref, const std::string& test) {
    std::unique_ptr<OIIO::ImageBuf> a, b;
    ImageComparison r = CompareFiles(name, ref, test, options, &a, &b);
    if (staged && a && b) {
      const std::string out_name = ref_dir ? name : diff_name;
      WriteDiff(*a, *b, staged->Path(out_name), (fs::path(staged->dir()) / out_name).string());
      r.diff_path = (fs::path(staged->dir()) / out_name).string();
    }
    result.images.push_back(std::move(r));
  };

  if (!ref_dir) {
    compare(options.test, options.reference, options.test);
  } else {
    const std::set<std::string> ref = ListImages(options.reference);
    const std::set<std::string> test = ListImages(options.test);
    std::set<std::string> all = ref;
    all.insert(test.begin(), test.end());
    if (all.empty())
      throw InputError(options.reference + ", " + options.test +
                       ": no image files in either folder");
    for (const std::string& name : all) {
      const std::string rp = (fs::path(options.reference) / name).string();
      const std::string tp = (fs::path(options.test) / name).string();
      if (!ref.count(name) || !test.count(name)) {
        ImageComparison r;
        r.name = name;
        r.reference_path = rp;
        r.test_path = tp;
        r.verdict = ImageVerdict::kFail;
        r.reason = ref.count(name) ? "missing in the test folder " + options.test
                                   : "missing in the reference folder " + options.reference;
        result.images.push_back(std::move(r));
        continue;
      }
      compare(name, rp, tp);
    }
  }
  if (staged) staged->Commit();

  std::ostringstream os;
  for (const ImageComparison& r : result.images) {
    result.passed += r.verdict == ImageVerdict::kPass;
    result.warned += r.verdict == ImageVerdict::kWarn;
    result.failed += r.verdict == ImageVerdict::kFail;
    os << ReportLine(r) << "\n";
  }
  result.fail = result.failed > 0;
  if (!options.diff.empty()) os << "difference images: " << options.diff << "\n";
  os << "compare-images: "
     << (result.fail     ? "FAIL"
         : result.warned ? "PASS with warnings"
                         : "PASS")
     << ": " << result.failed << " failed, " << result.warned << " warned, " << result.passed
     << " passed (of " << result.images.size() << ")\n";
  result.report = os.str();
  return result;
}

}  // namespace ae
