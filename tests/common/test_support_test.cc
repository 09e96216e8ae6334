// The shared test helpers themselves (tests/support).
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace pgloc {
namespace testutil {
namespace {

namespace fs = std::filesystem;

TEST(TempDir, FreshPerTestAndRemovedAfter) {
  fs::path kept;
  {
    TempDir dir("pgloc_support");
    kept = dir.path();
    EXPECT_TRUE(fs::is_directory(kept));
    EXPECT_TRUE(fs::is_empty(kept));
    // Named after the suite and the test, so parallel tests never share one.
    EXPECT_NE(kept.filename().string().find(
                  "pgloc_support_TempDir_FreshPerTestAndRemovedAfter_"),
              std::string::npos)
        << kept;
    const std::string a = dir.Write("sub/a.bin", Bytes("x\0y\r\n"));
    EXPECT_EQ(a, (kept / "sub" / "a.bin").string());
    EXPECT_EQ(fs::file_size(a), 5u);
  }
  EXPECT_FALSE(fs::exists(kept));
}

TEST(TempDir, LeftoversOfAnEarlierRunAreCleared) {
  const fs::path path = UniqueTempPath("pgloc_support");
  fs::create_directories(path / "old");
  WriteFile((path / "old" / "f").string(), "stale");
  TempDir dir("pgloc_support");
  EXPECT_EQ(dir.path(), path);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

class ParamNames : public ::testing::TestWithParam<int> {};
TEST_P(ParamNames, SlashInTheNameIsSafe) {
  const std::string name = UniqueTempPath("p").filename().string();
  EXPECT_EQ(name.find('/'), std::string::npos);
  EXPECT_NE(name.find("ParamNames_SlashInTheNameIsSafe_"), std::string::npos)
      << name;
}
INSTANTIATE_TEST_SUITE_P(Cases, ParamNames, ::testing::Values(1));

TEST(Files, WriteAndReadAreByteExact) {
  TempDir dir;
  const std::string bytes = Bytes("\x89PNG\r\n\x1a\n\0\0\x01");
  ASSERT_EQ(bytes.size(), 11u);
  WriteFile(dir.Path("f"), bytes);
  EXPECT_EQ(ReadFile(dir.Path("f")), bytes);
  WriteFile(dir.Path("f"), "short");  // truncates
  EXPECT_EQ(ReadFile(dir.Path("f")), "short");
  EXPECT_EQ(ReadFile(dir.Path("missing")), "");
}

TEST(Files, GeneratedFileIsWrittenInWholeChunks) {
  TempDir dir;
  const std::string path = dir.Path("big.csv");
  // 4-byte rows: a chunk is exactly 2^18 of them (1 MiB), three chunks
  // cover 2.5 MiB.
  const size_t rows = WriteGeneratedFile(
      path, "h\n", (5u << 20) / 2, [](size_t r, std::string* chunk) {
        *chunk += static_cast<char>('a' + r % 26);
        *chunk += "bc\n";
      });
  EXPECT_EQ(rows, 3u << 18);
  EXPECT_EQ(fs::file_size(path), 2u + (3u << 20));
  const std::string text = ReadFile(path);
  EXPECT_EQ(text.substr(0, 10), "h\nabc\nbbc\n");
  EXPECT_EQ(text.substr(text.size() - 4),
            "jbc\n");  // row 786431: 786431 % 26 = 9
}

TEST(Rss, PeakGrowsWithTouchedMemory) {
  const long before = PeakRssKb();
  if (before < 0) GTEST_SKIP() << "no VmHWM in /proc/self/status";
  ResetPeakRss();
  std::vector<char> block(32u << 20, 1);  // 32 MiB, every page written
  const long after = PeakRssKb();
  EXPECT_GE(after, 30L * 1024) << "block of " << block.size() << " bytes";
}

}  // namespace
}  // namespace testutil
}  // namespace pgloc
