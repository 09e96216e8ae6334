// Helpers shared by the libFuzzer targets: a scratch folder per process for
// readers that only take paths, input splitting, and invariant checks that
// abort (so libFuzzer saves the input) when a reader returns something it
// promises never to return.
#ifndef PGLOC_TESTS_FUZZ_FUZZ_UTIL_H_
#define PGLOC_TESTS_FUZZ_FUZZ_UTIL_H_

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "common/status.h"

namespace pgloc::fuzz {

// Aborts with a message; libFuzzer reports it as a crash and saves the input.
[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "pgloc fuzz invariant violated: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

#define PGLOC_FUZZ_CHECK(cond, what)                                   \
  do {                                                                 \
    if (!(cond)) ::pgloc::fuzz::Fail(std::string(#cond " :: ") + (what)); \
  } while (0)

// A fresh folder under $TMPDIR (else /tmp), one per process so that parallel
// libFuzzer jobs (-jobs, -fork) do not share files; removed at normal exit.
inline const std::string& ScratchDir() {
  // Leaked on purpose: the atexit handler runs after static destructors of
  // objects constructed later, and a global pointer is no leak for LSan.
  static const std::string* dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string pattern =
        std::string(base != nullptr && *base != '\0' ? base : "/tmp") +
        "/pgloc_fuzz_XXXXXX";
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (::mkdtemp(buf.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    auto* d = new std::string(buf.data());
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return *dir;
}

inline void WriteFile(const std::string& path, std::string_view contents) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) Fail("cannot create " + path);
  if (!contents.empty() &&
      std::fwrite(contents.data(), 1, contents.size(), f) != contents.size()) {
    Fail("cannot write " + path);
  }
  if (std::fclose(f) != 0) Fail("cannot close " + path);
}

inline void RemoveFile(const std::string& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
}

// Splits at every `separator` byte (at most max_parts parts; the last part
// keeps the rest, separators included).
inline std::vector<std::string_view> Split(std::string_view data,
                                           char separator, size_t max_parts) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const size_t at = data.find(separator);
    if (at == std::string_view::npos) break;
    parts.push_back(data.substr(0, at));
    data.remove_prefix(at + 1);
  }
  parts.push_back(data);
  return parts;
}

// Reader messages are for people: printable ASCII only (garbage is quoted as
// \xNN by QuoteForMessage), and bounded (a 1 MB field must not become a 1 MB
// message). `allowance` is what the fixed paths of the target may add.
inline void CheckText(const std::string& text, size_t allowance,
                      const char* what) {
  for (unsigned char c : text) {
    if (c < 0x20 || c >= 0x7f) {
      Fail(std::string(what) + " has an unprintable byte: " + text);
    }
  }
  if (text.size() > 1024 + allowance) {
    Fail(std::string(what) + " longer than 1024 bytes + paths: " +
         text.substr(0, 300) + "...");
  }
}

// An error from a reader: a data, not-found or I/O error, never Ok with a
// message or an internal error, and a readable message naming `file`.
inline void CheckReaderError(const Status& status, size_t allowance) {
  PGLOC_FUZZ_CHECK(!status.ok(), "error expected");
  PGLOC_FUZZ_CHECK(status.code() == StatusCode::kDataError ||
                       status.code() == StatusCode::kNotFound ||
                       status.code() == StatusCode::kIoError,
                   status.ToString());
  PGLOC_FUZZ_CHECK(!status.message().empty(), "empty error message");
  CheckText(status.message(), allowance, "error message");
}

}  // namespace pgloc::fuzz

#endif  // PGLOC_TESTS_FUZZ_FUZZ_UTIL_H_
