// Hostile input for ReadGpsdJson (issue 6) beyond gpsd_reader_test: very
// long lines, NUL bytes, a truncated last line, duplicated timestamps and
// clock jumps.
//
// Decisions documented here:
// - Duplicated timestamps are how gpsd reports one epoch (one TPV per NMEA
//   sentence): consecutive TPVs with the same time are merged, later fields
//   winning, and the merge is counted in a note.
// - Clock jumps (a large forward step in time) are accepted without a note:
//   gaps are judged by the front end, which knows the expected rates.
// - A last line without '\n' is read if it is a complete object; a cut object
//   is "malformed JSON ... (line ends early)" (gpsd_reader_test, Truncated).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io/gnss/gpsd_reader.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

using testutil::Bytes;

std::string Tpv(const std::string& members) {
  return "{\"class\":\"TPV\",\"device\":\"/dev/ttyACM0\"," + members + "}";
}

class GpsdHostileTest : public testutil::TempDirTest {
 protected:
  std::string Write(const std::string& contents) {
    return TempDirTest::Write("gnss.json", contents);
  }
};

const std::string kFix1 =
    Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:01Z\",\"lat\":1,\"lon\":2");

TEST_F(GpsdHostileTest, VeryLongLineIsRefused) {
  // A SKY report with a 2 MB string: refused at 1 MB, not parsed.
  const std::string path = Write(kFix1 + "\n{\"class\":\"SKY\",\"x\":\"" +
                                 std::string(2u << 20, 'a') + "\"}\n");
  std::vector<GnssFix> fixes;
  const Status status = ReadGpsdJson(path, &fixes, nullptr);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kDataError);
  EXPECT_EQ(status.message(),
            path +
                ":2: line longer than 1048576 bytes (binary or corrupt "
                "file?)");
}

TEST_F(GpsdHostileTest, NulByteInAStringIsAControlCharacter) {
  const std::string path =
      Write(kFix1 + "\n" + Bytes("{\"class\":\"TP\x00V\"}\n"));
  std::vector<GnssFix> fixes;
  const Status status = ReadGpsdJson(path, &fixes, nullptr);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            path +
                ":2: malformed JSON at byte 13: control character in "
                "string, found '\\x00'");
}

TEST_F(GpsdHostileTest, CompleteLastLineWithoutNewlineIsRead) {
  const std::string path =
      Write(kFix1 + "\n" +
            Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\",\"lat\":1.5,"
                "\"lon\":2.5"));
  std::vector<GnssFix> fixes;
  const Status status = ReadGpsdJson(path, &fixes, nullptr);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_DOUBLE_EQ(fixes[1].lat_deg, 1.5);
}

TEST_F(GpsdHostileTest, DuplicatedTimestampsAreMergedLaterFieldsWinning) {
  const std::string path = Write(
      Tpv("\"mode\":2,\"time\":\"2023-01-01T00:00:01Z\",\"lat\":1,\"lon\":2,"
          "\"epx\":9") +
      "\n" +
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:01Z\",\"lat\":1.1,"
          "\"lon\":2.1,\"alt\":30") +
      "\n" +
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:01.000Z\",\"lat\":1.2,"
          "\"lon\":2.2,\"epx\":4,\"epy\":5") +
      "\n");
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_EQ(fixes[0].mode, 3);
  EXPECT_DOUBLE_EQ(fixes[0].lat_deg, 1.2);
  EXPECT_DOUBLE_EQ(fixes[0].lon_deg, 2.2);
  EXPECT_DOUBLE_EQ(fixes[0].alt_m, 30.0);  // kept from the second report
  EXPECT_DOUBLE_EQ(fixes[0].epx_m, 4.0);   // the third overrides the first
  EXPECT_DOUBLE_EQ(fixes[0].epy_m, 5.0);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            path +
                ": merged 3 TPV reports into 1 fix (gpsd reports each "
                "epoch incrementally with the same time)");
}

TEST_F(GpsdHostileTest, ClockJumpIsAcceptedWithoutNote) {
  const std::string path = Write(
      kFix1 + "\n" +
      Tpv("\"mode\":3,\"time\":\"2023-01-02T00:00:01Z\",\"lat\":1,\"lon\":2") +
      "\n");
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_DOUBLE_EQ(fixes[1].t_s - fixes[0].t_s, 86400.0);
  EXPECT_TRUE(notes.empty());
}

}  // namespace
}  // namespace pgloc
