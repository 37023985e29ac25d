#include "pipeline/io/staged_output.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>

#include <filesystem>
#include <system_error>

#include "decoder/error.h"

namespace fs = std::filesystem;

namespace ae {

namespace {

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "host";
  std::string s = name;
  for (char& c : s)
    if (c == '/' || c == '-') c = '_';
  return s;
}

// Staging folders of processes of this host that are gone (killed runs):
// ".partial-HOST-PID" with no process PID. Those of other hosts (a shared
// file system) are left alone.
void RemoveStaleStaging(const fs::path& dir, const std::string& host) {
  std::error_code ec;
  const std::string prefix = ".partial-" + host + "-";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

}  // namespace

StagedOutput::StagedOutput(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  created_ = !fs::exists(dir_, ec);
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw IoError(dir_ + ": cannot create output folder" + (ec ? ": " + ec.message() : ""));
  const std::string host = HostName();
  RemoveStaleStaging(dir_, host);
  staging_ = (fs::path(dir_) / (".partial-" + host + "-" + std::to_string(getpid()))).string();
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw IoError(staging_ + ": cannot create staging folder" + (ec ? ": " + ec.message() : ""));
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  // A folder this run made and did not fill goes too (fs::remove only
  // removes an empty one).
  if (!committed_ && created_) fs::remove(dir_, ec);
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
