// Hostile input for ReadPglocDrive (issue 6) beyond pgloc_reader_test:
// a 50 MB can.csv read in memory proportional to the samples kept (not to the
// file), very long lines, NUL bytes, a truncated last line, duplicated
// timestamps, clock jumps, garbage in dataset.yaml and header names.
//
// Decisions documented here:
// - Duplicated timestamps: allowed in can.csv and rtk.csv (two CAN frames in
//   one tick, a 5 Hz reference logged twice) and kept in file order; refused
//   in gnss.csv (pgloc_reader_test: one fix per epoch).
// - Clock jumps (a large forward step in t): accepted without a note. The
//   reader has no notion of the expected rate; a gap is judged where the rate
//   matters, in the odometry front end (CAN gap detection, no extrapolation
//   across a gap, lib/odometry) and in GNSS association. The samples around
//   the jump are kept exactly, nothing is interpolated or dropped.
// - A last line without '\n' is read like any other (a cut "0.0123" that
//   reads "0.01" cannot be detected); a cut that leaves a row short is an
//   error naming the line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "io/drive/pgloc_reader.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

using testutil::Bytes;

using testutil::PeakRssKb;

using testutil::ResetPeakRss;

const char kCan[] = "t,speed,yaw_rate\n0.0,1.0,0.0\n0.04,1.1,0.01\n";
const char kGnss[] = "t,lat,lon,epx,epy\n0.0,48.0,11.0,3.0,4.0\n";

class PglocHostileTest : public testutil::TempDirTest {
 protected:
  PglocHostileTest() : TempDirTest("drive") {}
};

TEST_F(PglocHostileTest, FiftyMegabyteCanCsvIsStreamed) {
  // 50 MB of can.csv whose rows carry a 200-byte column the reader ignores
  // (unknown columns are allowed): the text is streamed, only the samples
  // (24 bytes per row) are kept, so memory follows the samples, not the file.
  // (A dense can.csv of ~25-byte rows needs about as much memory for its
  // samples as the file has bytes; csv_table_hostile_test shows the reading
  // itself takes constant memory.)
  const std::string path = (dir_ / "can.csv").string();
  constexpr size_t kFileBytes = 50u << 20;
  const std::string pad(200, 'p');
  const size_t rows = testutil::WriteGeneratedFile(
      path, "# generated\nt,speed,yaw_rate,comment\n", kFileBytes,
      [&pad](size_t r, std::string* chunk) {
        char row[64];
        const int n = std::snprintf(
            row, sizeof(row), "%.2f,%.2f,%.5f,", 0.04 * static_cast<double>(r),
            static_cast<double>(r % 3000) / 100, -0.001);
        chunk->append(row, static_cast<size_t>(n));
        *chunk += pad;
        *chunk += '\n';
      });
  Write("gnss.csv", kGnss);
  const size_t file_bytes = fs::file_size(path);
  ASSERT_GE(file_bytes, kFileBytes);

  const bool reset = ResetPeakRss();
  const long before_kb = PeakRssKb();
  if (before_kb < 0) GTEST_SKIP() << "no VmHWM in /proc/self/status";
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  const long growth_kb = PeakRssKb() - before_kb;
  std::printf("peak RSS growth %ld kB (VmHWM reset: %s)\n", growth_kb,
              reset ? "yes" : "no");

  ASSERT_EQ(drive->can.size(), rows);
  // The last row as written ("%.2f"), read back exactly.
  char last_t[32];
  std::snprintf(last_t, sizeof(last_t), "%.2f",
                0.04 * static_cast<double>(rows - 1));
  EXPECT_EQ(drive->can.back().t_s, std::strtod(last_t, nullptr));
  EXPECT_DOUBLE_EQ(drive->can.back().yaw_rate_radps, -0.001);
  // The samples vector (with growth slack up to 2x, and the old block during
  // the last reallocation) plus a few MB; far below the 50 MB file.
  const long samples_kb = static_cast<long>(rows * sizeof(CanSample) / 1024);
  EXPECT_LT(growth_kb, 3 * samples_kb + 4 * 1024)
      << "peak RSS grew by " << growth_kb << " kB for " << samples_kb
      << " kB of samples (VmHWM reset: " << reset << ")";
  EXPECT_LT(growth_kb, static_cast<long>(file_bytes / 1024 / 2))
      << "peak RSS grew by " << growth_kb << " kB reading a "
      << (file_bytes >> 20) << " MB can.csv";
}

TEST_F(PglocHostileTest, VeryLongLineNamesFileAndLine) {
  Write("can.csv", kCan);
  const std::string gnss =
      Write("gnss.csv", std::string(kGnss) + "1.0,48.0,11.0,3.0," +
                            std::string(2u << 20, '4') + "\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kDataError);
  EXPECT_EQ(drive.status().message(),
            gnss +
                ":3: line longer than 1048576 bytes (binary or corrupt "
                "file?)");
}

TEST_F(PglocHostileTest, NulBytesAreErrorsWithEscapedText) {
  Write("can.csv", kCan);
  const std::string gnss = Write("gnss.csv", Bytes("t,lat,lon\n0,48\x00,11\n"));
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            gnss + ":2: column 'lat': not a number: '48\\x00'");
}

// Fuzz finding (tests/fuzz/corpus/pgloc_reader_fuzz/
// regress-unprintable-column-name): a header column holding NUL bytes went
// into the "missing field" message unescaped.
TEST_F(PglocHostileTest, GarbageHeaderColumnIsEscaped) {
  Write("can.csv", kCan);
  Write("gnss.csv", kGnss);
  const std::string rtk =
      Write("rtk.csv", Bytes("t,lat,lon,\x00\x01\n1,35.2,136.9\n"));
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            rtk +
                ":2: column '\\x00\\x01': missing field (row has 3 fields, "
                "header has 4)");
}

TEST_F(PglocHostileTest, GarbageUtmZoneIsEscaped) {
  Write("can.csv", kCan);
  Write("gnss.csv", kGnss);
  const std::string yaml = Write("dataset.yaml",
                                 "name: x\nutm_zone: \xff\xfe"
                                 "32U\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            yaml +
                ":2: column 'utm_zone': bad UTM zone '\\xff\\xfe32U': "
                "expected a number 1-60 and a latitude band letter");
}

TEST_F(PglocHostileTest, TruncatedLastLine) {
  // Complete last row without '\n': read.
  Write("can.csv", "t,speed,yaw_rate\n0,1,0\n0.04,1.1,0.01");
  Write("gnss.csv", "t,lat,lon\n0,48,11");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  ASSERT_EQ(drive->can.size(), 2u);
  EXPECT_DOUBLE_EQ(drive->can[1].yaw_rate_radps, 0.01);
  ASSERT_EQ(drive->gnss.size(), 1u);
  EXPECT_DOUBLE_EQ(drive->gnss[0].lon_deg, 11.0);

  // Cut in the middle of a row: an error naming the line and column.
  const std::string can = Write("can.csv", "t,speed,yaw_rate\n0,1,0\n0.04,1.");
  drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            can +
                ":3: column 'yaw_rate': missing field (row has 2 fields, "
                "header has 3)");
}

TEST_F(PglocHostileTest, DuplicatedCanAndRtkTimestampsAreKeptInOrder) {
  Write("can.csv", "t,speed,yaw_rate\n0,1,0\n0.04,2,0\n0.04,3,0.5\n0.08,4,0\n");
  Write("gnss.csv", kGnss);
  Write("rtk.csv", "t,lat,lon\n1,48.1,11.1\n1,48.2,11.2\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  ASSERT_EQ(drive->can.size(), 4u);
  EXPECT_DOUBLE_EQ(drive->can[1].speed_mps, 2.0);
  EXPECT_DOUBLE_EQ(drive->can[2].speed_mps, 3.0);
  EXPECT_DOUBLE_EQ(drive->can[2].yaw_rate_radps, 0.5);
  ASSERT_EQ(drive->truth.size(), 2u);
  EXPECT_DOUBLE_EQ(drive->truth[0].lat_deg, 48.1);
  EXPECT_DOUBLE_EQ(drive->truth[1].lat_deg, 48.2);
  EXPECT_TRUE(drive->notes.empty()) << drive->notes.front();
}

TEST_F(PglocHostileTest, ClockJumpsAreAcceptedAndKeptExactly) {
  // CAN jumps forward by a day, GNSS by an hour: no error, no note, no
  // sample added or dropped (gap handling is the front end's).
  Write(
      "can.csv",
      "t,speed,yaw_rate\n100,1,0\n100.04,1,0\n86500.04,2,0.1\n86500.08,2,0\n");
  Write("gnss.csv", "t,lat,lon,epx,epy\n100,48,11,3,4\n3700,48.1,11.1,3,4\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  ASSERT_EQ(drive->can.size(), 4u);
  EXPECT_DOUBLE_EQ(drive->can[1].t_s, 100.04);
  EXPECT_DOUBLE_EQ(drive->can[2].t_s, 86500.04);
  EXPECT_DOUBLE_EQ(drive->can[2].yaw_rate_radps, 0.1);
  ASSERT_EQ(drive->gnss.size(), 2u);
  EXPECT_DOUBLE_EQ(drive->gnss[1].t_s, 3700.0);
  EXPECT_TRUE(drive->notes.empty()) << drive->notes.front();
}

}  // namespace
}  // namespace pgloc
