// Hostile input for LineReader / CsvReader (issue 6) beyond csv_table_test:
// streaming a 50 MB file in constant memory, very long lines, NUL bytes and
// garbage in header names (a fuzz finding), truncated last lines.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/text/csv_table.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

using testutil::Bytes;

using testutil::PeakRssKb;

using testutil::ResetPeakRss;

class CsvHostileTest : public testutil::TempDirTest {
 protected:
};

TEST_F(CsvHostileTest, FiftyMegabyteFileIsStreamedInConstantMemory) {
  // A dense can.csv as the ppc-nagoya one (25 Hz rows, ~25 bytes each),
  // written in 1 MB chunks so that writing it does not raise the peak.
  const std::string path = (dir_ / "can.csv").string();
  constexpr size_t kFileBytes = 50u << 20;
  const size_t rows = testutil::WriteGeneratedFile(
      path, "# generated\nt,speed,yaw_rate\n", kFileBytes,
      [](size_t r, std::string* chunk) {
        char row[64];
        const int n =
            std::snprintf(row, sizeof(row), "%.2f,%.2f,%.5f\n",
                          553950.0 + 0.04 * static_cast<double>(r),
                          10.0 + static_cast<double>(r % 500) / 100, 0.00258);
        chunk->append(row, static_cast<size_t>(n));
      });
  ASSERT_GE(fs::file_size(path), kFileBytes);

  const bool reset = ResetPeakRss();
  const long before_kb = PeakRssKb();
  if (before_kb < 0) GTEST_SKIP() << "no VmHWM in /proc/self/status";

  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok()) << csv.status().message();
  Status status;
  size_t n = 0;
  double sum = 0.0;
  while (csv->Next(&status)) {
    StatusOr<double> t = csv->Double(0);
    ASSERT_TRUE(t.ok()) << t.status().message();
    sum += *t;
    ++n;
  }
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(n, rows);
  EXPECT_GT(sum, 0.0);

  const long growth_kb = PeakRssKb() - before_kb;
  std::printf("peak RSS growth %ld kB (VmHWM reset: %s)\n", growth_kb,
              reset ? "yes" : "no");
  // A 64 kB buffer and one line: a few MB at most, against a 50 MB file.
  EXPECT_LT(growth_kb, 4 * 1024)
      << "peak RSS grew by " << growth_kb << " kB reading a "
      << (fs::file_size(path) >> 20) << " MB file (VmHWM reset: " << reset
      << ")";
}

TEST_F(CsvHostileTest, LineOfExactlyTheLimitIsReadAndOneByteMoreIsRefused) {
  const size_t limit = LineReader::kDefaultMaxLineBytes;
  // The last field carries the length; the line is exactly `limit` bytes.
  const std::string at_limit = "1," + std::string(limit - 2, '7');
  const std::string path =
      Write("long.csv", "t,v\n" + at_limit + "\n" + at_limit + "7\n");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok());
  Status status;
  ASSERT_TRUE(csv->Next(&status)) << status.message();
  EXPECT_EQ(csv->Field(1).size(), limit - 2);
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_EQ(status.code(), StatusCode::kDataError);
  EXPECT_EQ(status.message(),
            path +
                ":3: line longer than 1048576 bytes (binary or corrupt "
                "file?)");
}

TEST_F(CsvHostileTest, HugeFileWithoutLineEndsFailsAfterTheLimit) {
  // 20 MB without '\n' (a binary file): refused at 1 MB, never read whole.
  const std::string path = (dir_ / "blob.csv").string();
  {
    std::ofstream out(path, std::ios::binary);
    const std::string chunk(1u << 20, '\x7f');
    for (int i = 0; i < 20; ++i) out << chunk;
  }
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.status().message(),
            path +
                ":1: line longer than 1048576 bytes (binary or corrupt "
                "file?)");
}

// Fuzz finding (tests/fuzz/corpus/csv_table_fuzz/
// regress-unprintable-column-name): header names went into messages as they
// were, so garbage in a header made an unprintable, unbounded message. They
// are now escaped and cut like values.
TEST_F(CsvHostileTest, GarbageHeaderNamesAreEscapedInMessages) {
  const std::string path =
      Write("garbage.csv", "t," + std::string(116, '\xff') + "speed\n" +
                               Bytes("\x01\x00\xff\xfe,\x00\x00\n\x89PNG\r\n"));
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok());
  Status status;
  ASSERT_TRUE(csv->Next(&status));
  StatusOr<double> speed = csv->Double(1);
  ASSERT_FALSE(speed.ok());
  // QuoteForMessage shows 40 bytes, each 0xff as "\xff", then "...".
  std::string shown;
  for (int i = 0; i < 40; ++i) shown += "\\xff";
  shown += "...";
  EXPECT_EQ(speed.status().message(),
            path + ":2: column '" + shown + "': not a number: '\\x00\\x00'");
  // The missing-field message names the header column escaped as well.
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_EQ(status.message(),
            path + ":3: column '" + shown +
                "': missing field (row has 1 fields, header has 2)");
}

TEST_F(CsvHostileTest, NulBytesInHeaderAndFieldsAreEscaped) {
  const std::string dup = Write("dup.csv", Bytes("t,a\x00 b,a\x00 b\n1,2,3\n"));
  StatusOr<CsvReader> csv = CsvReader::Open(dup);
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.status().message(),
            dup + ":1: column 'a\\x00 b': duplicated column in header");

  const std::string nul = Write("nul.csv", Bytes("t,v\x00\n1,2\x00\n"));
  csv = CsvReader::Open(nul);
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(csv->ColumnIndex(Bytes("v\x00")), 1);
  Status status;
  ASSERT_TRUE(csv->Next(&status));
  StatusOr<double> v = csv->Double(1);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.status().message(),
            nul + ":2: column 'v\\x00': not a number: '2\\x00'");
}

// A last line without '\n' is read like any other: a reader cannot tell
// "3.5" from a cut "3.51", and a cut that leaves a row short or a number
// malformed is an error naming that line.
TEST_F(CsvHostileTest, TruncatedLastLine) {
  const std::string whole = Write("whole.csv", "t,v\n1,2\n3,4.5");
  StatusOr<CsvReader> csv = CsvReader::Open(whole);
  ASSERT_TRUE(csv.ok());
  Status status;
  ASSERT_TRUE(csv->Next(&status));
  ASSERT_TRUE(csv->Next(&status));
  EXPECT_EQ(csv->line(), 3);
  EXPECT_DOUBLE_EQ(*csv->Double(1), 4.5);
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_TRUE(status.ok());

  const std::string short_row = Write("short.csv", "t,v\n1,2\n3");
  csv = CsvReader::Open(short_row);
  ASSERT_TRUE(csv.ok());
  ASSERT_TRUE(csv->Next(&status));
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_EQ(status.message(),
            short_row +
                ":3: column 'v': missing field (row has 1 fields, header has "
                "2)");

  const std::string cut_number = Write("cut.csv", "t,v\n1,2\n3,4.5e");
  csv = CsvReader::Open(cut_number);
  ASSERT_TRUE(csv.ok());
  status = Status();
  ASSERT_TRUE(csv->Next(&status));
  ASSERT_TRUE(csv->Next(&status));
  StatusOr<double> v = csv->Double(1);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.status().message(),
            cut_number + ":3: column 'v': not a number: '4.5e'");

  // A header cut before its line end is still the header.
  const std::string header_only = Write("header.csv", "t,v");
  csv = CsvReader::Open(header_only);
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(csv->header().size(), 2u);
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_EQ(csv->rows_read(), 0);
}

}  // namespace
}  // namespace pgloc
