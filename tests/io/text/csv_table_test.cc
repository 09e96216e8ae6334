#include "io/text/csv_table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

class CsvTableTest : public testutil::TempDirTest {
 protected:
};

TEST_F(CsvTableTest, ReadsHeaderCommentsBlankLinesAndEmptyFields) {
  const std::string path = Write("a.csv",
                                 "# comment\n"
                                 "\n"
                                 "b, a ,unknown\n"
                                 "1.5, -2 ,x\n"
                                 "   \n"
                                 "  # indented comment\n"
                                 ",3e2,\n"
                                 "4,5,z");  // last line without '\n'
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok()) << csv.status().message();
  EXPECT_EQ(csv->header_line(), 3);
  EXPECT_EQ(csv->ColumnIndex("a"), 1);
  EXPECT_EQ(csv->ColumnIndex("b"), 0);
  EXPECT_EQ(csv->ColumnIndex("missing"), -1);
  const int a = csv->ColumnIndex("a");
  const int b = csv->ColumnIndex("b");

  Status status;
  ASSERT_TRUE(csv->Next(&status));
  EXPECT_EQ(csv->line(), 4);
  EXPECT_DOUBLE_EQ(*csv->Double(b), 1.5);
  EXPECT_DOUBLE_EQ(*csv->Double(a), -2.0);
  EXPECT_EQ(csv->Field(2), "x");

  ASSERT_TRUE(csv->Next(&status));
  EXPECT_EQ(csv->line(), 7);
  EXPECT_TRUE(csv->IsEmpty(b));
  EXPECT_FALSE(csv->OptionalDouble(b)->has_value());
  EXPECT_FALSE(csv->OptionalDouble(-1)->has_value());  // absent column
  EXPECT_DOUBLE_EQ(csv->OptionalDouble(a)->value(), 300.0);
  StatusOr<double> required = csv->Double(b);
  ASSERT_FALSE(required.ok());
  EXPECT_EQ(required.status().message(),
            path + ":7: column 'b': required value is empty");

  ASSERT_TRUE(csv->Next(&status));
  EXPECT_EQ(csv->line(), 8);
  EXPECT_EQ(*csv->Int(b), 4);
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_TRUE(status.ok());
  EXPECT_EQ(csv->rows_read(), 3);
}

TEST_F(CsvTableTest, BomAndCrlfAreStripped) {
  const std::string path =
      Write("bom.csv", "\xEF\xBB\xBFt,v\r\n# c\r\n1.25,2\r\n\r\n3,4.5\r\n");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok()) << csv.status().message();
  EXPECT_EQ(csv->ColumnIndex("t"), 0);  // not "\xEF\xBB\xBFt"
  EXPECT_EQ(csv->ColumnIndex("v"), 1);  // not "v\r"
  Status status;
  ASSERT_TRUE(csv->Next(&status));
  EXPECT_DOUBLE_EQ(*csv->Double(0), 1.25);
  EXPECT_DOUBLE_EQ(*csv->Double(1), 2.0);
  ASSERT_TRUE(csv->Next(&status));
  EXPECT_EQ(csv->line(), 5);
  EXPECT_DOUBLE_EQ(*csv->Double(1), 4.5);
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_TRUE(status.ok());
}

TEST(ParseFiniteDoubleTest, AcceptsDecimalNumbersWithSpaces) {
  double v = 0.0;
  std::string reason;
  ASSERT_TRUE(ParseFiniteDouble("  2.5 ", &v, &reason));
  EXPECT_DOUBLE_EQ(v, 2.5);
  ASSERT_TRUE(ParseFiniteDouble("\t-1e-3", &v, &reason));
  EXPECT_DOUBLE_EQ(v, -0.001);
  ASSERT_TRUE(ParseFiniteDouble("+7", &v, &reason));
  EXPECT_DOUBLE_EQ(v, 7.0);
  ASSERT_TRUE(ParseFiniteDouble(".5", &v, &reason));
  EXPECT_DOUBLE_EQ(v, 0.5);
  ASSERT_TRUE(ParseFiniteDouble("553950.000", &v, &reason));
  EXPECT_DOUBLE_EQ(v, 553950.0);
}

TEST(ParseFiniteDoubleTest, RejectsEverythingElse) {
  double v = 0.0;
  std::string reason;
  EXPECT_FALSE(ParseFiniteDouble("1.5x", &v, &reason));
  EXPECT_EQ(reason, "not a number: '1.5x'");
  EXPECT_FALSE(ParseFiniteDouble("1.5 2", &v, &reason));
  EXPECT_EQ(reason, "not a number: '1.5 2'");
  EXPECT_FALSE(ParseFiniteDouble("0x10", &v, &reason));
  EXPECT_EQ(reason, "not a number: '0x10'");
  EXPECT_FALSE(ParseFiniteDouble("1,5", &v, &reason));
  EXPECT_FALSE(ParseFiniteDouble("--1", &v, &reason));
  EXPECT_FALSE(ParseFiniteDouble("1e", &v, &reason));
  EXPECT_FALSE(ParseFiniteDouble(".", &v, &reason));
  EXPECT_FALSE(ParseFiniteDouble("", &v, &reason));
  EXPECT_EQ(reason, "empty field");
  for (const char* s : {"nan", "NaN", "-nan", "inf", "-Inf", "Infinity"}) {
    EXPECT_FALSE(ParseFiniteDouble(s, &v, &reason)) << s;
    EXPECT_EQ(reason, std::string("not a finite number: '") + s + "'");
  }
  EXPECT_FALSE(ParseFiniteDouble("1e999", &v, &reason));
  EXPECT_EQ(reason, "not a finite number (out of range): '1e999'");
  EXPECT_FALSE(ParseFiniteDouble(std::string("1\0", 2), &v, &reason));
  EXPECT_EQ(reason, "not a number: '1\\x00'");
}

TEST(ParseIntTest, ParsesAndRejects) {
  int v = 0;
  std::string reason;
  ASSERT_TRUE(ParseInt(" -12 ", &v, &reason));
  EXPECT_EQ(v, -12);
  EXPECT_FALSE(ParseInt("3.0", &v, &reason));
  EXPECT_EQ(reason, "not an integer: '3.0'");
  EXPECT_FALSE(ParseInt("-", &v, &reason));
  EXPECT_FALSE(ParseInt("99999999999", &v, &reason));
  EXPECT_EQ(reason, "integer out of range: '99999999999'");
}

TEST(QuoteForMessageTest, EscapesAndTruncates) {
  EXPECT_EQ(QuoteForMessage("abc"), "'abc'");
  EXPECT_EQ(QuoteForMessage(std::string("a\0\xff", 3)), "'a\\x00\\xff'");
  EXPECT_EQ(QuoteForMessage(std::string(50, 'x')),
            "'" + std::string(40, 'x') + "...'");
}

TEST_F(CsvTableTest, ErrorsNameFileLineAndColumn) {
  const std::string path = Write("can.csv",
                                 "# c\n"
                                 "t,speed\n"
                                 "1,2\n"
                                 "2,abc\n");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok());
  StatusOr<int> missing = csv->RequireColumn("yaw_rate");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kDataError);
  EXPECT_EQ(
      missing.status().message(),
      path + ":2: column 'yaw_rate': required column missing from header");
  Status status;
  ASSERT_TRUE(csv->Next(&status));
  ASSERT_TRUE(csv->Next(&status));
  StatusOr<double> speed = csv->Double(1);
  ASSERT_FALSE(speed.ok());
  EXPECT_EQ(speed.status().message(),
            path + ":4: column 'speed': not a number: 'abc'");
}

TEST_F(CsvTableTest, RowWithWrongFieldCountIsAnError) {
  const std::string few = Write("few.csv", "t,lat,lon\n1,2,3\n4,5\n");
  StatusOr<CsvReader> csv = CsvReader::Open(few);
  ASSERT_TRUE(csv.ok());
  Status status;
  ASSERT_TRUE(csv->Next(&status));
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_EQ(status.message(), few +
                                  ":3: column 'lon': missing field (row has "
                                  "2 fields, header has 3)");

  const std::string many = Write("many.csv", "t,lat\n1,2,3\n");
  csv = CsvReader::Open(many);
  ASSERT_TRUE(csv.ok());
  status = Status::Ok();
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_EQ(status.message(),
            many + ":2: too many fields (row has 3 fields, header has 2)");
}

TEST_F(CsvTableTest, Rfc4180QuotedFieldsAreRead) {
  // R's write.csv quotes the header and strings; Python's
  // csv.QUOTE_NONNUMERIC quotes every string field.
  const std::string path =
      Write("r.csv",
            "\"\",\"t\",\"speed\",\"note\"\n"
            "\"1\",1.5,\"2.25\",\"a, \"\"quoted\"\" note\"\n"
            " \"2\" , 2.5 , \" 3 \" ,\"\"\n");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok()) << csv.status().message();
  EXPECT_EQ(csv->header(),
            (std::vector<std::string>{"", "t", "speed", "note"}));
  Status status;
  ASSERT_TRUE(csv->Next(&status)) << status.message();
  EXPECT_EQ(*csv->Double(1), 1.5);
  EXPECT_EQ(*csv->Double(2), 2.25);  // a quoted number is a number
  EXPECT_EQ(csv->Field(3), "a, \"quoted\" note");
  ASSERT_TRUE(csv->Next(&status)) << status.message();
  EXPECT_EQ(*csv->Int(0), 2);
  EXPECT_EQ(*csv->Double(2), 3.0);
  EXPECT_TRUE(csv->IsEmpty(3));
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_TRUE(status.ok());
}

TEST_F(CsvTableTest, BadQuotingIsALocatedError) {
  const std::string header = Write("h.csv", "\"t\",\"speed\n1,2\n");
  StatusOr<CsvReader> csv = CsvReader::Open(header);
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.status().message(),
            header + ":1: quoted field not closed on this line");

  const std::string rows = Write("rows.csv",
                                 "t,speed,note\n"
                                 "1,2,\"ok\"x\n"
                                 "2,3\"4,\n"
                                 "3,4,\"no end\n"
                                 "4,5,\"fine\"\n");
  csv = CsvReader::Open(rows);
  ASSERT_TRUE(csv.ok());
  Status status;
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_EQ(status.message(),
            rows +
                ":2: column 'note': text after the closing quote of a "
                "quoted field: 'x'");
  // Under --bad_rows=skip each is a bad row and the good row is read.
  csv = CsvReader::Open(rows);
  ASSERT_TRUE(csv.ok());
  BadRowPolicy skip;
  skip.skip = true;
  SkippedRows skipped;
  BadRowSink sink(skip, &skipped);
  status = Status::Ok();
  ASSERT_TRUE(csv->Next(&status, &sink)) << status.message();
  EXPECT_EQ(*csv->Int(0), 4);
  EXPECT_EQ(csv->Field(2), "fine");
  ASSERT_EQ(skipped.listed.size(), 3u);
  EXPECT_EQ(skipped.listed[1],
            rows +
                ":3: column 'speed': quote inside an unquoted field: "
                "'3\"4'");
  EXPECT_EQ(skipped.listed[2],
            rows + ":4: column 'note': quoted field not closed on this line");
}

TEST_F(CsvTableTest, EmptyAndCommentOnlyFilesHaveNoDataRows) {
  for (const std::string contents : {"", "# only a comment\n\n", "\r\n"}) {
    const std::string path = Write("empty.csv", contents);
    StatusOr<CsvReader> csv = CsvReader::Open(path);
    ASSERT_FALSE(csv.ok());
    EXPECT_EQ(csv.status().code(), StatusCode::kDataError);
    EXPECT_EQ(csv.status().message(),
              path + ": file has no data rows (no header line found)");
  }
  // Header only: Open succeeds, Next finds nothing; the caller reports it.
  const std::string path = Write("header.csv", "t,speed\n");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok());
  Status status;
  EXPECT_FALSE(csv->Next(&status));
  EXPECT_TRUE(status.ok());
  EXPECT_EQ(csv->rows_read(), 0);
}

TEST_F(CsvTableTest, DuplicatedHeaderColumnIsAnError) {
  const std::string path = Write("dup.csv", "t,lat,t\n1,2,3\n");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.status().message(),
            path + ":1: column 't': duplicated column in header");
}

TEST_F(CsvTableTest, MissingFileIsNotFound) {
  StatusOr<CsvReader> csv = CsvReader::Open((dir_ / "nope.csv").string());
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.status().code(), StatusCode::kNotFound);
  EXPECT_NE(csv.status().message().find("nope.csv"), std::string::npos);
  csv = CsvReader::Open(dir_.string());
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.status().code(), StatusCode::kIoError);
}

TEST_F(CsvTableTest, BinaryGarbageGivesErrorsNotCrashes) {
  // Deterministic random bytes, NULs included; whatever the split into
  // lines, reading the numbers must fail cleanly.
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    std::string bytes = "t,v\n";
    for (int i = 0; i < 2000; ++i) {
      bytes += static_cast<char>(rng() & 0xff);
    }
    bytes[10] = '\0';
    const std::string path = Write("garbage.csv", bytes);
    StatusOr<CsvReader> csv = CsvReader::Open(path);
    ASSERT_TRUE(csv.ok());
    Status status;
    Status first_error;
    while (first_error.ok() && csv->Next(&status)) {
      StatusOr<double> t = csv->Double(0);
      if (!t.ok()) first_error = t.status();
    }
    if (first_error.ok()) first_error = status;
    ASSERT_FALSE(first_error.ok()) << "trial " << trial;
    EXPECT_EQ(first_error.message().rfind(path + ":", 0), 0u)
        << first_error.message();
    // Messages stay printable ASCII.
    for (char c : first_error.message()) {
      EXPECT_TRUE(c >= 0x20 && c < 0x7f) << first_error.message();
    }
  }
}

TEST_F(CsvTableTest, OverlongLineIsAnError) {
  const std::string path = Write("long.txt", "ok\n" + std::string(100, 'x'));
  StatusOr<LineReader> reader = LineReader::Open(path, 64);
  ASSERT_TRUE(reader.ok());
  std::string line;
  Status status;
  ASSERT_TRUE(reader->Next(&line, &status));
  EXPECT_EQ(line, "ok");
  EXPECT_FALSE(reader->Next(&line, &status));
  EXPECT_EQ(status.message(),
            path + ":2: line longer than 64 bytes (binary or corrupt file?)");
}

TEST_F(CsvTableTest, NextTextRefusesALineWithANulByte) {
  const std::string path =
      Write("bin.txt", testutil::Bytes("key: 1\r\nk\0ey: 2\nkey: 3\n"));
  StatusOr<LineReader> reader = LineReader::Open(path);
  ASSERT_TRUE(reader.ok());
  std::string line;
  Status status;
  ASSERT_TRUE(reader->NextText(&line, &status));
  EXPECT_EQ(line, "key: 1");
  EXPECT_FALSE(reader->NextText(&line, &status));
  EXPECT_EQ(status.code(), StatusCode::kDataError);
  EXPECT_EQ(status.message(), path + ":2: NUL byte: not a text file");
  EXPECT_EQ(reader->line_number(), 2);
  // Next, for formats that handle such bytes themselves, returns the line.
  StatusOr<LineReader> raw = LineReader::Open(path);
  ASSERT_TRUE(raw.ok());
  ASSERT_TRUE(raw->Next(&line, &status));
  ASSERT_TRUE(raw->Next(&line, &status));
  EXPECT_EQ(line, testutil::Bytes("k\0ey: 2"));
}

TEST_F(CsvTableTest, LineReaderHandlesLinesAcrossBufferBoundaries) {
  std::string contents;
  for (int i = 0; i < 20000; ++i) contents += std::to_string(i) + "\n";
  const std::string path = Write("many.txt", contents);
  StatusOr<LineReader> reader = LineReader::Open(path);
  ASSERT_TRUE(reader.ok());
  std::string line;
  Status status;
  int n = 0;
  while (reader->Next(&line, &status)) {
    ASSERT_EQ(line, std::to_string(n));
    ++n;
  }
  EXPECT_TRUE(status.ok());
  EXPECT_EQ(n, 20000);
  EXPECT_EQ(reader->line_number(), 20000);
}

}  // namespace
}  // namespace pgloc
