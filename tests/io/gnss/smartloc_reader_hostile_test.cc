// Hostile input for the smartLoc reader (issue 6) beyond
// smartloc_reader_test: garbage in messages (a fuzz finding), a UTF-8 BOM,
// CRLF, very long lines and files without line ends (now streamed through
// LineReader instead of std::getline), NUL bytes, absurd values, duplicated
// timestamps and satellites, clock jumps, a truncated last line.
//
// Decisions documented here:
// - Duplicated odom3 time stamps are kept in file order; pseudorange3 lines
//   with equal time stamps form one epoch (the format's design), but the same
//   satellite twice in one epoch is an error (it would count twice in the
//   position fix).
// - Clock jumps (a large forward step) are accepted without a note; gaps are
//   judged by the front end.
// - Limits for absurd values: speed in [-20, 100] m/s and |turn rate| <= 5
//   rad/s (as for CAN in pgloc_reader), elevation in [-90, 90] deg,
//   pseudorange <= 100000 km, satellite |ECEF| in [10000, 100000] km, ground
//   truth |ECEF| in [1000, 10000] km.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "io/gnss/smartloc_reader.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

using testutil::Bytes;

const std::string kOdom0 =
    "odom3 0 5.85 0 0 0 0 -0.0059 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n";
const std::string kRange0 =
    "pseudorange3 0 19949087.65 25 14567933.9 2809850.9 21875628.0 12 1 85.1 "
    "49\n";
const std::string kPoint0 =
    "point3 0 3785108 899901 5037234 0 0 0 0 0 0 0 0 0\n";

class SmartLocHostileTest : public testutil::TempDirTest {
 protected:
  // Reads `input` (and `gt` if not empty) and returns the error message, ""
  // if the read succeeded.
  std::string ErrorOf(const std::string& input, const std::string& gt = "") {
    const std::string in = Write("x_Input.txt", input);
    const std::string g = gt.empty() ? "" : Write("x_GT.txt", gt);
    StatusOr<Drive> d = ReadSmartLoc(in, g);
    if (d.ok()) return "";
    EXPECT_EQ(d.status().code(), StatusCode::kDataError);
    return d.status().message();
  }
  std::string in_path() const { return (dir_ / "x_Input.txt").string(); }
  std::string gt_path() const { return (dir_ / "x_GT.txt").string(); }
};

// Fuzz finding (tests/fuzz/corpus/smartloc_reader_fuzz/
// regress-unprintable-record-type): tokens went into messages unescaped and
// uncut, so a line of garbage made an unprintable message.
TEST_F(SmartLocHostileTest, GarbageRecordTypeIsEscapedAndCut) {
  std::string shown;
  for (int i = 0; i < 40; ++i) shown += "\\xff";
  EXPECT_EQ(ErrorOf(kOdom0 + kRange0 + std::string(51, '\xff') + "\n"),
            in_path() + ":3: column 'record type': unknown record type '" +
                shown + "...' (input files hold odom3 and pseudorange3)");
  EXPECT_EQ(ErrorOf(kOdom0, std::string("\x89PNG\x01 1 2\n")),
            gt_path() +
                ":1: column 'record type': unknown record type "
                "'\\x89PNG\\x01' (ground truth files hold point3)");
}

TEST_F(SmartLocHostileTest, NulByteInANumberIsEscaped) {
  EXPECT_EQ(ErrorOf(Bytes("odom3 0 5\x00 0 0 0 0 0 0 0 0 0 0 0\n")),
            in_path() + ":1: column 'velocity X-Axis': not a number: '5\\x00'");
}

TEST_F(SmartLocHostileTest, BomAndCrlfReadFine) {
  // Before LineReader, the BOM made the first record type unknown.
  const std::string crlf = [] {
    std::string s = "\xEF\xBB\xBF" + kOdom0 + kRange0;
    std::string out;
    for (char c : s) {
      if (c == '\n') out += '\r';
      out += c;
    }
    return out;
  }();
  const std::string in = Write("b_Input.txt", crlf);
  const std::string gt = Write("b_GT.txt", "\xEF\xBB\xBF" + kPoint0);
  StatusOr<Drive> d = ReadSmartLoc(in, gt);
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->can.size(), 1u);
  EXPECT_DOUBLE_EQ(d->can[0].speed_mps, 5.85);
  ASSERT_EQ(d->pseudoranges.size(), 1u);
  EXPECT_DOUBLE_EQ(d->pseudoranges[0].ranges[0].cn0_dbhz, 49.0);
  ASSERT_EQ(d->truth.size(), 1u);
}

TEST_F(SmartLocHostileTest, VeryLongLineIsRefused) {
  EXPECT_EQ(ErrorOf(kOdom0 + "odom3 " + std::string(2u << 20, '1') + "\n"),
            in_path() +
                ":2: line longer than 1048576 bytes (binary or corrupt "
                "file?)");
}

TEST_F(SmartLocHostileTest, FileWithoutLineEndsIsNotReadWhole) {
  // 20 MB without '\n': std::getline used to read it into one string.
  const std::string path = (dir_ / "blob_Input.txt").string();
  {
    std::ofstream out(path, std::ios::binary);
    const std::string chunk(1u << 20, 'z');
    for (int i = 0; i < 20; ++i) out << chunk;
  }
  StatusOr<Drive> d = ReadSmartLoc(path, "");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(),
            path +
                ":1: line longer than 1048576 bytes (binary or corrupt "
                "file?)");
}

TEST_F(SmartLocHostileTest, AbsurdValuesAreErrors) {
  EXPECT_EQ(ErrorOf(kOdom0 + "odom3 0.3 500 0 0 0 0 0 0 0 0 0 0 0\n"),
            in_path() +
                ":2: column 'velocity X-Axis': speed (m/s) outside "
                "[-20, 100]: '500'");
  EXPECT_EQ(ErrorOf("odom3 0 -21 0 0 0 0 0 0 0 0 0 0 0\n"),
            in_path() +
                ":1: column 'velocity X-Axis': speed (m/s) outside "
                "[-20, 100]: '-21'");
  EXPECT_EQ(ErrorOf("odom3 0 1 0 0 0 0 -6.5 0 0 0 0 0 0\n"),
            in_path() +
                ":1: column 'turn rate Z-Axis': turn rate (rad/s) "
                "outside [-5, 5]: '-6.5'");
  EXPECT_EQ(ErrorOf("pseudorange3 0 2e7 25 1e7 1e7 1e7 12 1 95 40\n"),
            in_path() +
                ":1: column 'satellite elevation angle': elevation "
                "(deg) outside [-90, 90]: '95'");
  EXPECT_EQ(ErrorOf("pseudorange3 0 1e9 25 1e7 1e7 1e7 12 1 45 40\n"),
            in_path() +
                ":1: column 'pseudorange mean': pseudorange longer "
                "than 100000 km: '1e9'");
  EXPECT_EQ(ErrorOf("pseudorange3 0 2e7 25 0 0 0 12 1 45 40\n"),
            in_path() +
                ":1: column 'satellite position ECEF-X': satellite "
                "is not in a GNSS orbit (|ECEF| outside "
                "10000..100000 km)");
  EXPECT_EQ(ErrorOf("pseudorange3 0 2e7 25 1e300 1e300 1e300 12 1 45 40\n"),
            in_path() +
                ":1: column 'satellite position ECEF-X': satellite "
                "is not in a GNSS orbit (|ECEF| outside "
                "10000..100000 km)");
  EXPECT_EQ(ErrorOf(kOdom0,
                    "point3 0 3785108e2 899901 5037234 0 0 0 0 0 0 "
                    "0 0 0\n"),
            gt_path() +
                ":1: column 'ego position ECEF-X': position is not on "
                "the Earth (|ECEF| > 10000 km)");
}

TEST_F(SmartLocHostileTest, DuplicatedTimestamps) {
  const std::string in = Write(
      "d_Input.txt",
      kOdom0 + "odom3 0 6 0 0 0 0 0.1 0 0 0 0 0 0\n" + kRange0 +
          "pseudorange3 0 2.1e7 25 -1e7 1e7 2e7 12 4 45 40\n"  // GLONASS 12
          "pseudorange3 0.5 2.2e7 25 -1e7 1e7 2e7 13 1 45 40\n");
  StatusOr<Drive> d = ReadSmartLoc(in, "");
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->can.size(), 2u);
  EXPECT_DOUBLE_EQ(d->can[0].speed_mps, 5.85);
  EXPECT_DOUBLE_EQ(d->can[1].speed_mps, 6.0);
  ASSERT_EQ(d->pseudoranges.size(), 2u);
  EXPECT_EQ(d->pseudoranges[0].ranges.size(), 2u);
  EXPECT_EQ(d->pseudoranges[1].ranges.size(), 1u);

  // A duplicated line: the same satellite twice in one epoch.
  EXPECT_EQ(ErrorOf(kOdom0 + kRange0 + kRange0),
            in_path() +
                ":3: column 'satellite ID': satellite 12 of system 1 "
                "twice in one epoch (also at line 2)");
}

TEST_F(SmartLocHostileTest, ClockJumpIsAcceptedAndKeptExactly) {
  const std::string in =
      Write("j_Input.txt",
            kOdom0 + "odom3 86400 5 0 0 0 0 0 0 0 0 0 0 0\n" + kRange0 +
                "pseudorange3 3600 2e7 25 1e7 1e7 1e7 12 1 45 40\n");
  StatusOr<Drive> d = ReadSmartLoc(in, "");
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->can.size(), 2u);
  EXPECT_DOUBLE_EQ(d->can[1].t_s, 86400.0);
  ASSERT_EQ(d->pseudoranges.size(), 2u);
  EXPECT_DOUBLE_EQ(d->pseudoranges[1].t_s, 3600.0);
  ASSERT_EQ(d->notes.size(), 1u);  // the usual "no receiver fixes" note only
}

TEST_F(SmartLocHostileTest, TruncatedLastLine) {
  // Complete last line without '\n': read.
  std::string whole = kOdom0 + kRange0;
  whole.pop_back();
  EXPECT_EQ(ErrorOf(whole), "");
  // Cut inside the record: too few fields, naming the first missing one.
  EXPECT_EQ(ErrorOf(kOdom0 + "odom3 0.3 5.9 0 0"),
            in_path() +
                ":2: column 'turn rate X-Axis': missing: odom3 needs "
                "14 fields, line has 5");
}

}  // namespace
}  // namespace pgloc
