// OutputFolder (issue 16 items 2, 3): one command per folder at a time, and a
// run folder replaced as a whole or not at all.
#include "io/text/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

class OutputFolderTest : public testutil::TempDirTest {
 protected:
  static void Write(const std::string& path, const std::string& text) {
    testutil::WriteFile(path, text);
  }
  static std::string Read(const std::string& path) {
    return testutil::ReadFile(path);
  }
  // A pid that is certainly not running: a child that has exited.
  static pid_t DeadPid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    int st = 0;
    ::waitpid(child, &st, 0);
    return child;
  }
  const std::string root_ = dir_.string();
};

TEST_F(OutputFolderTest, SecondOpenFailsNamingFolderAndHolder) {
  const std::string dir = root_ + "/run";
  auto a = OutputFolder::Open(dir, OutputFolder::Mode::kReplace);
  ASSERT_TRUE(a.ok()) << a.status().message();
  auto b = OutputFolder::Open(dir + "/", OutputFolder::Mode::kInPlace);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.status().code(), StatusCode::kIoError);
  EXPECT_EQ(b.status().message(),
            dir + "/: in use by another pgloc command (pid " +
                std::to_string(::getpid()) + ", lock " + dir +
                ".lock); wait for it to finish or choose another --out");
  a->reset();  // releases the lock
  auto c = OutputFolder::Open(dir, OutputFolder::Mode::kInPlace);
  EXPECT_TRUE(c.ok()) << c.status().message();
}

TEST_F(OutputFolderTest, CommitReplacesTheFolderAsAWhole) {
  const std::string dir = root_ + "/run";
  fs::create_directories(dir);
  Write(dir + "/metrics.json", "old");
  Write(dir + "/old_only.txt", "old");
  {
    auto f = OutputFolder::Open(dir, OutputFolder::Mode::kReplace);
    ASSERT_TRUE(f.ok());
    const std::string stage = (*f)->write_dir();
    EXPECT_EQ(stage, dir + ".tmp." + std::to_string(::getpid()));
    ASSERT_TRUE(WriteFileAtomic(stage + "/metrics.json", "new").ok());
    // Until the commit, readers see only the old run.
    EXPECT_EQ(Read(dir + "/metrics.json"), "old");
    ASSERT_TRUE((*f)->Commit().ok());
    EXPECT_FALSE(fs::exists(stage));
  }
  EXPECT_EQ(Read(dir + "/metrics.json"), "new");
  EXPECT_FALSE(fs::exists(dir + "/old_only.txt"));  // no mix of two runs
  for (const auto& e : fs::directory_iterator(root_)) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "run" || n == "run.lock") << n;
  }
}

TEST_F(OutputFolderTest, FailureWithoutCommitKeepsThePreviousRun) {
  const std::string dir = root_ + "/run";
  fs::create_directories(dir);
  Write(dir + "/metrics.json", "old");
  {
    auto f = OutputFolder::Open(dir, OutputFolder::Mode::kReplace);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(
        WriteFileAtomic((*f)->write_dir() + "/metrics.json", "new").ok());
    // An error before the commit: the OutputFolder goes out of scope.
  }
  EXPECT_EQ(Read(dir + "/metrics.json"), "old");
  EXPECT_FALSE(fs::exists(dir + ".tmp." + std::to_string(::getpid())));
}

TEST_F(OutputFolderTest, InjectedFailureAtTheSwapKeepsThePreviousRun) {
  const std::string dir = root_ + "/run";
  fs::create_directories(dir);
  Write(dir + "/metrics.json", "old");
  auto f = OutputFolder::Open(dir, OutputFolder::Mode::kReplace);
  ASSERT_TRUE(f.ok());
  ASSERT_TRUE(WriteFileAtomic((*f)->write_dir() + "/metrics.json", "new").ok());
  ::setenv("PGLOC_TEST_STOP_AT", "staged:error", 1);
  const Status st = (*f)->Commit();
  ::unsetenv("PGLOC_TEST_STOP_AT");
  EXPECT_EQ(st.message(), "injected failure at 'staged' (PGLOC_TEST_STOP_AT)");
  f->reset();
  EXPECT_EQ(Read(dir + "/metrics.json"), "old");
}

TEST_F(OutputFolderTest, StaleFoldersOfDeadProcessesAreCleanedUp) {
  const std::string dir = root_ + "/run";
  const std::string dead = std::to_string(DeadPid());
  // SIGKILL before the swap: a staged folder; between the two renames of
  // the fallback: the old run aside and no run in its place.
  fs::create_directories(dir + ".tmp." + dead + "/sub");
  Write(dir + ".tmp." + dead + "/sub/x", "half");
  fs::create_directories(dir + ".old." + dead);
  Write(dir + ".old." + dead + "/metrics.json", "old");
  // A live process's staging folder is not touched (another user's name).
  fs::create_directories(root_ + "/other.tmp." + dead);
  auto f = OutputFolder::Open(dir, OutputFolder::Mode::kReplace);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_FALSE(fs::exists(dir + ".tmp." + dead));
  EXPECT_FALSE(fs::exists(dir + ".old." + dead));
  EXPECT_EQ(Read(dir + "/metrics.json"), "old");  // put back
  EXPECT_TRUE(fs::exists(root_ + "/other.tmp." + dead));
}

TEST_F(OutputFolderTest, SignalCleanupRemovesTheStagedTree) {
  const std::string dir = root_ + "/eval";
  auto f = OutputFolder::Open(dir, OutputFolder::Mode::kReplace);
  ASSERT_TRUE(f.ok());
  const std::string stage = (*f)->write_dir();
  fs::create_directories(stage + "/drive/GO1");
  for (int i = 0; i < 300; ++i)  // more than one getdents64 buffer
    Write(stage + "/drive/GO1/file_with_a_long_name_" + std::to_string(i), "x");
  Write(stage + "/table.md", "t");
  RemoveStagedOutputsForSignal();
  EXPECT_FALSE(fs::exists(stage));
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(OutputFolderTest, AFileInThePlaceOfTheFolderIsAnError) {
  Write(root_ + "/run", "not a folder");
  auto f = OutputFolder::Open(root_ + "/run", OutputFolder::Mode::kReplace);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().message(), root_ + "/run: exists and is not a folder");
}

}  // namespace
}  // namespace pgloc
