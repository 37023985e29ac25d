// All-or-nothing output of a command that writes several files into a folder:
// files are written into a hidden staging folder inside it
// (".partial-HOST-PID") and moved into place only by Commit(), results.json
// (requested last) last. A run that throws leaves the folder as it was (and
// removes it if it made it and it is empty); staging folders of killed runs
// of this host are removed by the next run into the folder.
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
  bool created_ = false;  // the folder did not exist before this run
};

}  // namespace ae
