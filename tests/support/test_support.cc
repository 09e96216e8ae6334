#include "support/test_support.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <system_error>

namespace pgloc {
namespace testutil {

namespace fs = std::filesystem;

fs::path UniqueTempPath(const std::string& prefix) {
  std::string name = prefix;
  const ::testing::TestInfo* info =
      ::testing::UnitTest::GetInstance()->current_test_info();
  if (info != nullptr) {
    name += std::string("_") + info->test_suite_name() + "_" + info->name();
  }
  name += "_" + std::to_string(::getpid());
  for (char& c : name) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                      (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!keep) c = '_';
  }
  return fs::temp_directory_path() / name;
}

TempDir::TempDir(const std::string& prefix) : path_(UniqueTempPath(prefix)) {
  std::error_code ec;
  fs::remove_all(path_, ec);  // a crashed earlier run with the same pid
  fs::create_directories(path_, ec);
  if (ec) ADD_FAILURE() << "cannot create " << path_ << ": " << ec.message();
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::Path(const std::string& name) const {
  return (path_ / name).string();
}

std::string TempDir::Write(const std::string& name,
                           std::string_view contents) const {
  const std::string path = Path(name);
  WriteFile(path, contents);
  return path;
}

TempDirTest::TempDirTest(const std::string& subdir)
    : tmp_("pgloc"), dir_(subdir.empty() ? tmp_.path() : tmp_.path() / subdir) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) ADD_FAILURE() << "cannot create " << dir_ << ": " << ec.message();
}

std::string TempDirTest::Write(const std::string& name,
                               std::string_view contents) {
  const std::string path = Path(name);
  WriteFile(path, contents);
  return path;
}

void WriteFile(const std::string& path, std::string_view contents) {
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  out.close();
  if (!out) ADD_FAILURE() << "cannot write " << path;
}

size_t WriteGeneratedFile(
    const std::string& path, const std::string& header, size_t min_bytes,
    const std::function<void(size_t row, std::string* chunk)>& append_row) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << header;
  std::string chunk;
  size_t written = 0, rows = 0;
  while (written < min_bytes) {
    chunk.clear();
    while (chunk.size() < (1u << 20)) append_row(rows++, &chunk);
    out << chunk;
    written += chunk.size();
  }
  out.close();
  if (!out) ADD_FAILURE() << "cannot write " << path;
  return rows;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

long PeakRssKb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      long kb = -1;
      status >> kb;
      return kb;
    }
    std::getline(status, key);
  }
  return -1;
}

bool ResetPeakRss() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return clear.good();
}

}  // namespace testutil
}  // namespace pgloc
