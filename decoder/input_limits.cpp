#include "decoder/input_limits.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <limits>

#include "decoder/error.h"

namespace ae {
namespace {

uint64_t FromEnvironment(const char* name, uint64_t fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(v, &end, 10);
  if (*v == '-' || *end != '\0' || errno == ERANGE || n == 0)
    throw UsageError(std::string(name) + " = '" + v +
                     "': expected a positive decimal integer (input size limit)");
  return n;
}

}  // namespace

InputLimits CurrentInputLimits() {
  InputLimits l;
  l.max_bytes = FromEnvironment("AE_MAX_INPUT_BYTES", l.max_bytes);
  l.max_pixels = FromEnvironment("AE_MAX_IMAGE_PIXELS", l.max_pixels);
  return l;
}

void CheckInputBytes(const std::string& context, const std::string& field, uint64_t bytes) {
  const uint64_t max = CurrentInputLimits().max_bytes;
  if (bytes > max)
    throw InputError(context + ": " + field + " = " + std::to_string(bytes) +
                     " bytes: over the input limit of " + std::to_string(max) +
                     " bytes (raise AE_MAX_INPUT_BYTES)");
}

void CheckInputElements(const std::string& context, const std::string& field, uint64_t count,
                        uint64_t element_size) {
  const uint64_t max = CurrentInputLimits().max_bytes;
  if (element_size != 0 && count > max / element_size)
    throw InputError(context + ": " + field + " = " + std::to_string(count) + " elements of " +
                     std::to_string(element_size) + " bytes: over the input limit of " +
                     std::to_string(max) + " bytes (raise AE_MAX_INPUT_BYTES)");
}

void CheckImageSize(const std::string& context, const std::string& field, int64_t width,
                    int64_t height, uint64_t bytes_per_pixel) {
  const std::string size = std::to_string(width) + " x " + std::to_string(height);
  if (width <= 0 || height <= 0)
    throw InputError(context + ": " + field + " " + size + ": not a positive size");
  const InputLimits l = CurrentInputLimits();
  const uint64_t w = static_cast<uint64_t>(width), h = static_cast<uint64_t>(height);
  if (w > l.max_pixels / h)
    throw InputError(context + ": " + field + " " + size + ": over the input limit of " +
                     std::to_string(l.max_pixels) + " pixels (raise AE_MAX_IMAGE_PIXELS)");
  CheckInputElements(context, field + " " + size + " pixels", w * h, bytes_per_pixel);
}

void CheckInputFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return;
  const char* kind = S_ISCHR(st.st_mode)    ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                     : S_ISDIR(st.st_mode)  ? "a folder"
                                            : nullptr;
  if (kind) throw InputError(path + ": " + kind + ", not a file");
  if (S_ISREG(st.st_mode)) CheckInputBytes(path, "file size", static_cast<uint64_t>(st.st_size));
}

}  // namespace ae
