// Helpers every test may use (CMake target pgloc_test_support, linked into
// each test executable): a fresh folder per test, byte-exact file writers and
// readers, string literals with NUL bytes, and the process's peak RSS.
#ifndef PGLOC_TESTS_SUPPORT_TEST_SUPPORT_H_
#define PGLOC_TESTS_SUPPORT_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace pgloc {
namespace testutil {

// "<prefix>_<suite>_<test>_<pid>" below the system temp folder, with
// characters other than [A-Za-z0-9_-] (a parameterised test's '/') as '_':
// unique per test and per process, because ctest runs tests in parallel,
// each in its own process. Not created.
std::filesystem::path UniqueTempPath(const std::string& prefix);

// A folder that exists, empty, from construction to destruction (removed
// with everything in it). Construct it inside a test or a fixture (it reads
// the running test's name).
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "pgloc_test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string str() const { return path_.string(); }
  // path()/name as a string (not created).
  std::string Path(const std::string& name) const;
  // Writes `contents` byte for byte to path()/name (parent folders created);
  // returns that path. A failed write fails the test.
  std::string Write(const std::string& name, std::string_view contents) const;

 private:
  std::filesystem::path path_;
};

// A fixture with a fresh folder per test: dir_ is that folder, or its
// subfolder `subdir` (created) where a test needs a particular folder name
// (a drive called "drive"). Write(name, contents) writes dir_/name.
class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(const std::string& subdir = "");
  std::string Write(const std::string& name, std::string_view contents);
  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }
  std::string folder() const { return dir_.string(); }

  TempDir tmp_;
  const std::filesystem::path dir_;
};

// Writes `contents` byte for byte to `path` (parent folders created); a
// failed write fails the test (ADD_FAILURE naming the path).
void WriteFile(const std::string& path, std::string_view contents);

// A large generated file: `header`, then the lines append_row(0, &chunk),
// append_row(1, &chunk), ... (each appends one line with its '\n') until
// at least min_bytes follow the header, written in chunks of about 1 MiB so
// that writing it does not raise the process's peak RSS. Returns the number
// of rows; a failed write fails the test (ADD_FAILURE naming the path).
size_t WriteGeneratedFile(
    const std::string& path, const std::string& header, size_t min_bytes,
    const std::function<void(size_t row, std::string* chunk)>& append_row);

// The whole file, byte for byte; "" for a file that cannot be opened.
std::string ReadFile(const std::string& path);

// A string literal with embedded NUL bytes, all of them kept:
// Bytes("a\0b") has size 3 (std::string("a\0b") would stop at the NUL).
template <size_t N>
std::string Bytes(const char (&s)[N]) {
  return std::string(s, N - 1);
}

// Peak resident set size of this process in kB (VmHWM of
// /proc/self/status), -1 where unknown (not Linux).
long PeakRssKb();

// Resets VmHWM to the current RSS (Linux >= 4.0, /proc/self/clear_refs);
// false if not permitted, in which case the peak so far stays the baseline.
bool ResetPeakRss();

}  // namespace testutil
}  // namespace pgloc

#endif  // PGLOC_TESTS_SUPPORT_TEST_SUPPORT_H_
