// Runs the avatar-eval binary (AE_CLI, defined per test target) with a shell
// argument string and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace ae::test {

struct CliRun {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline CliRun RunCli(const std::string& args) {
  const std::filesystem::path tmp(AE_TEST_TMP_DIR);
  std::filesystem::create_directories(tmp);
  // One file per process: ctest runs the test cases of a binary in parallel.
  const std::string err_path = (tmp / ("cli_stderr_" + std::to_string(getpid()) + ".txt")).string();
  const std::string cmd = std::string(AE_CLI) + " " + args + " 2>" + err_path;
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_path);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

inline int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace ae::test
