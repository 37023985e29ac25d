#include "decoder/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "decoder/error.h"

namespace ae {

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  // Hidden and per process, so concurrent writers of one target never share it.
  const fs::path tmp =
      p.parent_path() / ("." + p.filename().string() + ".tmp." + std::to_string(::getpid()));
  std::error_code ignored;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw IoError(path + ": cannot open a temporary for writing: " + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      const int err = errno;
      fs::remove(tmp, ignored);
      throw IoError(path + ": write failed" + (err ? std::string(": ") + std::strerror(err) : ""));
    }
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp, ignored);
    throw IoError(path + ": cannot rename the temporary file into place: " + ec.message());
  }
}

}  // namespace ae
