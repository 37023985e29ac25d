#include "tests/fuzz/scratch_file.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

namespace ae::fuzz {
namespace {

void RemoveScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(ScratchDir(), ec);
}

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz harness: %s\n", what.c_str());
  std::abort();
}

}  // namespace

const std::string& ScratchDir() {
  // Never destroyed: RemoveScratchDir runs at exit, after static destructors
  // registered later than it (this one's would be).
  static const std::string& dir = *new std::string([] {
    std::string base = "/dev/shm";
    if (::access(base.c_str(), W_OK) != 0) {
      const char* t = std::getenv("TMPDIR");
      base = t && *t ? t : "/tmp";
    }
    const std::string d = base + "/ae-fuzz-" + std::to_string(::getpid());
    std::error_code ec;
    std::filesystem::create_directories(d, ec);
    if (ec) Fail(d + ": cannot create: " + ec.message());
    return d;
  }());
  static const bool cleanup = std::atexit(RemoveScratchDir) == 0;
  (void)cleanup;
  return dir;
}

std::string WriteScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) Fail(path + ": cannot write");
  return path;
}

std::string WriteScratchFile(const std::string& name, const std::string& bytes) {
  return WriteScratchFile(name, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

std::string ReadSourceFile(const std::string& relative) {
  const std::string path = std::string(AE_SOURCE_DIR) + "/" + relative;
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path + ": cannot read");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace ae::fuzz
