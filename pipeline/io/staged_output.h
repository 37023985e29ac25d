// All-or-nothing output of a command that writes several files into a folder:
// files are written into a hidden staging folder inside it and moved into
// place only by Commit(). A run that throws leaves the folder as it was.
#pragma once

#include <string>
#include <vector>

namespace ae {

class StagedOutput {
 public:
  // Creates `dir` (and parents) if needed, and a fresh staging folder in it.
  // Throws ae::Error(kIo) naming the folder when it cannot.
  explicit StagedOutput(const std::string& dir);
  // Removes the staging folder and everything in it unless committed.
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  // Path to write `name` to (inside the staging folder); remembered for Commit.
  std::string Path(const std::string& name);
  // Renames every staged file to `dir`/name, replacing older files there.
  void Commit();

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string staging_;
  std::vector<std::string> names_;
  bool committed_ = false;
};

}  // namespace ae
