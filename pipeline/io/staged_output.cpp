#include "pipeline/io/staged_output.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "decoder/error.h"

namespace fs = std::filesystem;

namespace ae {

StagedOutput::StagedOutput(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw IoError(dir_ + ": cannot create output folder" + (ec ? ": " + ec.message() : ""));
  staging_ = (fs::path(dir_) / (".partial-" + std::to_string(getpid()))).string();
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw IoError(staging_ + ": cannot create staging folder" + (ec ? ": " + ec.message() : ""));
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string StagedOutput::Path(const std::string& name) {
  names_.push_back(name);
  return (fs::path(staging_) / name).string();
}

void StagedOutput::Commit() {
  for (const std::string& name : names_) {
    std::error_code ec;
    const fs::path from = fs::path(staging_) / name, to = fs::path(dir_) / name;
    if (!fs::exists(from)) continue;  // a Path() that was never written
    fs::rename(from, to, ec);
    if (ec) throw IoError(to.string() + ": cannot move output into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace ae
