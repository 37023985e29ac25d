#include "pipeline/io/staged_output.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "decoder/error.h"
#include "tests/test_dirs.h"

namespace fs = std::filesystem;

namespace ae {
namespace {

fs::path Fresh(const std::string& name) {
  fs::path p = fs::path(ae::test::TmpRoot()) / name;
  fs::remove_all(p);
  return p;
}

size_t CountEntries(const fs::path& dir) {
  size_t n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

TEST(StagedOutput, FilesAppearOnlyOnCommit) {
  const fs::path dir = Fresh("staged_commit");
  {
    StagedOutput out(dir.string());
    std::ofstream(out.Path("a.txt")) << "a";
    std::ofstream(out.Path("b.txt")) << "b";
    EXPECT_FALSE(fs::exists(dir / "a.txt"));
    out.Commit();
  }
  EXPECT_TRUE(fs::exists(dir / "a.txt"));
  EXPECT_TRUE(fs::exists(dir / "b.txt"));
  EXPECT_EQ(CountEntries(dir), 2u);  // staging folder removed
}

TEST(StagedOutput, AbandonedRunLeavesFolderUntouched) {
  const fs::path dir = Fresh("staged_abandon");
  fs::create_directories(dir);
  std::ofstream(dir / "old.txt") << "old";
  try {
    StagedOutput out(dir.string());
    std::ofstream(out.Path("old.txt")) << "new";
    throw InputError("frame 3: bad");
  } catch (const Error&) {
  }
  EXPECT_EQ(CountEntries(dir), 1u);
  std::ifstream in(dir / "old.txt");
  std::string s;
  in >> s;
  EXPECT_EQ(s, "old");
}

TEST(StagedOutput, AFolderItMadeAndDidNotFillIsRemoved) {
  const fs::path dir = Fresh("staged_made") / "out";
  try {
    StagedOutput out(dir.string());
    std::ofstream(out.Path("a.txt")) << "a";
    throw IoError("disk full");
  } catch (const Error&) {
  }
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_TRUE(fs::exists(dir.parent_path()));  // not what it did not make
}

TEST(StagedOutput, StagingFoldersOfKilledRunsAreRemovedByTheNextRun) {
  const fs::path dir = Fresh("staged_stale");
  fs::create_directories(dir);
  char host[256] = {};
  ASSERT_EQ(gethostname(host, sizeof host - 1), 0);
  std::string h = host;
  for (char& c : h)
    if (c == '/' || c == '-') c = '_';
  // A dead process: a child that has exited and been reaped.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  const fs::path stale = dir / (".partial-" + h + "-" + std::to_string(child));
  const fs::path alive = dir / (".partial-" + h + "-" + std::to_string(getppid()));
  const fs::path other_host = dir / (".partial-elsewhere-" + std::to_string(child));
  for (const fs::path& p : {stale, alive, other_host}) {
    fs::create_directories(p);
    std::ofstream(p / "results.json") << "{";
  }
  {
    StagedOutput out(dir.string());
    std::ofstream(out.Path("a.txt")) << "a";
    out.Commit();
  }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(alive));       // a live process's
  EXPECT_TRUE(fs::exists(other_host));  // maybe alive on its host
}

TEST(StagedOutput, UncreatableFolderIsAnIoError) {
  const fs::path file = Fresh("staged_blocker");
  fs::create_directories(file.parent_path());
  std::ofstream(file) << "x";  // a file where a folder should go
  try {
    StagedOutput out((file / "sub").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kIo);
    EXPECT_NE(std::string(e.what()).find("staged_blocker/sub"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ae
