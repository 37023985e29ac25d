// Coefficient files written by NumPy and Python (tests/decoder/
// write_coefficient_files.py) into a scratch folder, once per test binary.
// Tests skip when /usr/bin/python3 has no NumPy (Debian python3-numpy, which
// scripts/install-deps.sh installs).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace ae::test {

inline bool HavePythonNumpy() {
  static const bool have = std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0;
  return have;
}

// The folder with the files of `kind` ("basic" or "motion"); empty when
// Python with NumPy is missing or the script failed.
inline std::string PythonFiles(const std::string& kind) {
  if (!HavePythonNumpy()) return "";
  namespace fs = std::filesystem;
  const std::string dir = std::string(AE_TEST_TMP_DIR) + "/python_" + kind;
  if (fs::exists(dir)) return dir;
  // Written into a private folder and renamed into place: ctest runs the
  // cases of a binary as parallel processes.
  const std::string tmp = dir + ".tmp." + std::to_string(::getpid());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string cmd = "/usr/bin/python3 " + std::string(AE_SOURCE_DIR) +
                          "/tests/decoder/write_coefficient_files.py " + tmp + " " + kind;
  if (std::system(cmd.c_str()) != 0) return "";
  std::error_code ec;
  fs::rename(tmp, dir, ec);
  if (ec) fs::remove_all(tmp);  // another process was first
  return fs::exists(dir) ? dir : "";
}

}  // namespace ae::test

// In a test body: `dir` = PythonFiles(kind), or skip the test when Python
// with NumPy is missing.
#define AE_NEED_PYTHON_FILES(dir, kind)                                      \
  const std::string dir = ::ae::test::PythonFiles(kind);                     \
  if (dir.empty()) GTEST_SKIP() << "/usr/bin/python3 with numpy is missing"; \
  static_assert(true, "")
