#include "io/drive/pgloc_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const char kCan[] = "t,speed,yaw_rate\n0.0,1.0,0.0\n0.04,1.1,0.01\n";
const char kGnss[] = "t,lat,lon,epx,epy\n0.0,48.0,11.0,3.0,4.0\n";

class PglocReaderTest : public testutil::TempDirTest {
 protected:
  PglocReaderTest() : TempDirTest("my_drive") {}
  // A minimal valid drive.
  void WriteValidDrive() {
    Write("can.csv", kCan);
    Write("gnss.csv", kGnss);
  }
};

TEST_F(PglocReaderTest, ReadsSmallFixtureWithExactValues) {
  const std::string folder =
      std::string(PGLOC_TEST_DATA_DIR) + "/io/drive_small";
  PglocReadOptions options;
  options.default_epx_m = 6.5;
  options.default_epy_m = 7.25;
  StatusOr<Drive> drive = ReadPglocDrive(folder, options);
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_EQ(drive->name, "small test drive");
  EXPECT_EQ(drive->source, folder);
  ASSERT_TRUE(drive->utm_zone.has_value());
  EXPECT_EQ(*drive->utm_zone, "32U");

  // can.csv: columns yaw_rate,t,speed,extra; equal times allowed.
  ASSERT_EQ(drive->can.size(), 5u);
  EXPECT_DOUBLE_EQ(drive->can[0].t_s, 100.0);
  EXPECT_DOUBLE_EQ(drive->can[0].speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(drive->can[0].yaw_rate_radps, 0.01);
  EXPECT_DOUBLE_EQ(drive->can[2].t_s, 100.08);
  EXPECT_DOUBLE_EQ(drive->can[2].speed_mps, 2.5);
  EXPECT_DOUBLE_EQ(drive->can[2].yaw_rate_radps, -0.015);
  EXPECT_DOUBLE_EQ(drive->can[3].t_s, 100.08);
  EXPECT_DOUBLE_EQ(drive->can[4].t_s, 100.12);
  EXPECT_DOUBLE_EQ(drive->can[4].speed_mps, 3.0);
  EXPECT_DOUBLE_EQ(drive->can[4].yaw_rate_radps, 0.1);

  // gnss.csv: the mode-1 row at t=101 is dropped; t=102 gets the defaults.
  ASSERT_EQ(drive->gnss.size(), 3u);
  const GnssFix& f0 = drive->gnss[0];
  EXPECT_DOUBLE_EQ(f0.t_s, 100.0);
  EXPECT_DOUBLE_EQ(f0.lat_deg, 48.1372);
  EXPECT_DOUBLE_EQ(f0.lon_deg, 11.5756);
  EXPECT_DOUBLE_EQ(f0.alt_m, 519.5);
  EXPECT_DOUBLE_EQ(f0.epx_m, 3.2);
  EXPECT_DOUBLE_EQ(f0.epy_m, 4.1);
  EXPECT_DOUBLE_EQ(f0.epv_m, 7.5);
  EXPECT_EQ(f0.mode, 3);
  EXPECT_EQ(f0.num_satellites, 12);
  const GnssFix& f1 = drive->gnss[1];
  EXPECT_DOUBLE_EQ(f1.t_s, 102.0);
  EXPECT_DOUBLE_EQ(f1.lat_deg, 48.13725);
  EXPECT_DOUBLE_EQ(f1.lon_deg, 11.57565);
  EXPECT_TRUE(std::isnan(f1.alt_m));
  EXPECT_DOUBLE_EQ(f1.epx_m, 6.5);
  EXPECT_DOUBLE_EQ(f1.epy_m, 7.25);
  EXPECT_TRUE(std::isnan(f1.epv_m));
  EXPECT_EQ(f1.mode, 2);
  EXPECT_EQ(f1.num_satellites, -1);
  const GnssFix& f2 = drive->gnss[2];
  EXPECT_DOUBLE_EQ(f2.lat_deg, -33.8688);
  EXPECT_DOUBLE_EQ(f2.lon_deg, 151.2093);
  EXPECT_DOUBLE_EQ(f2.epx_m, 2.0);
  EXPECT_DOUBLE_EQ(f2.epy_m, 2.5);
  EXPECT_EQ(f2.num_satellites, 9);

  ASSERT_EQ(drive->truth.size(), 3u);
  EXPECT_DOUBLE_EQ(drive->truth[1].t_s, 100.5);
  EXPECT_DOUBLE_EQ(drive->truth[1].lat_deg, 48.13722);
  EXPECT_DOUBLE_EQ(drive->truth[1].lon_deg, 11.57562);
  EXPECT_TRUE(std::isnan(drive->truth[1].alt_m));
  EXPECT_DOUBLE_EQ(drive->truth[2].alt_m, 519.2);

  // Exactly one note about the defaults, one about the skipped row.
  ASSERT_EQ(drive->notes.size(), 2u);
  EXPECT_EQ(drive->notes[0],
            folder + "/gnss.csv: skipped 1 rows with mode < 2 (no fix)");
  EXPECT_EQ(drive->notes[1], folder +
                                 "/gnss.csv: epx/epy not given for 1 of 3 "
                                 "fixes; using the default 6.5 m east / "
                                 "7.25 m north (95 %)");
}

TEST_F(PglocReaderTest, NameFallsBackToFolderBaseNameAndDefaultsNotedOnce) {
  Write("can.csv", kCan);
  Write("gnss.csv", "t,lat,lon\n0,1,2\n1,1.5,2.5\n2,1.75,2.75\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder() + "/", PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_EQ(drive->name, "my_drive");
  EXPECT_FALSE(drive->utm_zone.has_value());
  EXPECT_TRUE(drive->truth.empty());
  ASSERT_EQ(drive->gnss.size(), 3u);
  for (const GnssFix& fix : drive->gnss) {
    EXPECT_DOUBLE_EQ(fix.epx_m, 5.0);
    EXPECT_DOUBLE_EQ(fix.epy_m, 5.0);
    EXPECT_EQ(fix.mode, 3);
  }
  ASSERT_EQ(drive->notes.size(), 1u);
  EXPECT_NE(drive->notes[0].find("epx/epy not given for 3 of 3 fixes"),
            std::string::npos);
}

TEST_F(PglocReaderTest, BomAndCrlfFilesReadFine) {
  Write("dataset.yaml", "\xEF\xBB\xBFname: crlf drive\r\nutm_zone: 53S\r\n");
  Write("can.csv", "\xEF\xBB\xBF# c\r\nt,speed,yaw_rate\r\n1,2,0.5\r\n");
  Write("gnss.csv", "\xEF\xBB\xBFt,lat,lon,epx,epy\r\n1,35.1,136.8,2,3\r\n");
  Write("rtk.csv", "\xEF\xBB\xBFt,lat,lon\r\n1,35.2,136.9\r\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_EQ(drive->name, "crlf drive");
  EXPECT_EQ(*drive->utm_zone, "53S");
  ASSERT_EQ(drive->can.size(), 1u);
  EXPECT_DOUBLE_EQ(drive->can[0].yaw_rate_radps, 0.5);
  ASSERT_EQ(drive->gnss.size(), 1u);
  EXPECT_DOUBLE_EQ(drive->gnss[0].epy_m, 3.0);
  ASSERT_EQ(drive->truth.size(), 1u);
  EXPECT_DOUBLE_EQ(drive->truth[0].lon_deg, 136.9);
  EXPECT_TRUE(drive->notes.empty());
}

TEST_F(PglocReaderTest, ReadsGnssJsonWhenNoGnssCsv) {
  Write("can.csv", kCan);
  Write("gnss.json",
        "{\"class\":\"VERSION\",\"release\":\"3.25\"}\n"
        "{\"class\":\"TPV\",\"mode\":3,\"time\":\"2023-01-01T00:00:01.000Z\","
        "\"lat\":52.5,\"lon\":13.4,\"epx\":4.5}\n"
        "{\"class\":\"TPV\",\"mode\":3,\"time\":\"2023-01-01T00:00:02.000Z\","
        "\"lat\":52.6,\"lon\":13.5,\"epx\":4.5,\"epy\":6.5}\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  ASSERT_EQ(drive->gnss.size(), 2u);
  EXPECT_DOUBLE_EQ(drive->gnss[0].t_s, 1672531201.0);
  EXPECT_DOUBLE_EQ(drive->gnss[0].epx_m, 4.5);
  EXPECT_DOUBLE_EQ(drive->gnss[0].epy_m, 5.0);  // default
  EXPECT_DOUBLE_EQ(drive->gnss[1].epy_m, 6.5);
  ASSERT_EQ(drive->notes.size(), 1u);
  EXPECT_EQ(drive->notes[0], folder() +
                                 "/gnss.json: epx/epy not given for 1 of 2 "
                                 "fixes; using the default 5 m east / 5 m "
                                 "north (95 %)");
}

TEST_F(PglocReaderTest, GnssCsvWinsOverGnssJson) {
  WriteValidDrive();
  Write("gnss.json", "not even json\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  ASSERT_EQ(drive->gnss.size(), 1u);
  ASSERT_EQ(drive->notes.size(), 1u);
  EXPECT_EQ(drive->notes[0],
            folder() + "/gnss.json: ignored, gnss.csv is used");
}

TEST_F(PglocReaderTest, MissingRequiredFilesAreNotFound) {
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(drive.status().message(),
            folder() + "/can.csv: required file can.csv not found");

  Write("can.csv", kCan);
  drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(
      drive.status().message(),
      folder() + "/gnss.csv: required file gnss.csv (or gnss.json) not found");

  drive = ReadPglocDrive(folder() + "/nonexistent", PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kNotFound);
}

TEST_F(PglocReaderTest, InvalidOptionsAreRejected) {
  WriteValidDrive();
  PglocReadOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.default_epx_m = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "default_epx_m must be finite and > 0, got 0");
  options.default_epx_m = 5.0;
  options.default_epy_m = std::nan("");
  EXPECT_FALSE(options.IsValid(nullptr));
  StatusOr<Drive> drive = ReadPglocDrive(folder(), options);
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kInvalidArgument);
}

// One malformed file in an otherwise valid drive. `expected` are substrings
// of the error message (file, "file:line: column 'c'" and the reason).
struct BadCase {
  const char* name;
  const char* file;
  std::string contents;
  std::vector<std::string> expected;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class PglocReaderBadFileTest : public PglocReaderTest,
                               public ::testing::WithParamInterface<BadCase> {};

TEST_P(PglocReaderBadFileTest, FailsWithLocatedMessage) {
  const BadCase& c = GetParam();
  WriteValidDrive();
  Write("rtk.csv", "t,lat,lon\n0,48,11\n");
  const std::string path = Write(c.file, c.contents);
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok()) << c.name;
  EXPECT_EQ(drive.status().code(), StatusCode::kDataError);
  const std::string& message = drive.status().message();
  EXPECT_EQ(message.rfind(path, 0), 0u) << message;  // starts with the file
  for (const std::string& part : c.expected) {
    EXPECT_NE(message.find(part), std::string::npos)
        << "message: " << message << "\nmissing: " << part;
  }
  for (char ch : message) {
    EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << "unprintable byte in " << message;
  }
}

// String with embedded NUL bytes.
using testutil::Bytes;

INSTANTIATE_TEST_SUITE_P(
    Cases, PglocReaderBadFileTest,
    ::testing::Values(
        // Missing columns: the error names the header line and the column.
        BadCase{"CanMissingColumn",
                "can.csv",
                "# c\nt,speed\n1,2\n",
                {"can.csv:2: column 'yaw_rate': required column missing"}},
        BadCase{"GnssMissingColumn",
                "gnss.csv",
                "t,lat,epx\n1,2,3\n",
                {"gnss.csv:1: column 'lon': required column missing"}},
        BadCase{"RtkMissingColumn",
                "rtk.csv",
                "lat,lon\n1,2\n",
                {"rtk.csv:1: column 't': required column missing"}},
        // Non-numeric, NaN, Inf, empty required values.
        BadCase{"CanNotANumber",
                "can.csv",
                "t,speed,yaw_rate\n0,1,0\n0.04,abc,0\n",
                {"can.csv:3: column 'speed': not a number: 'abc'"}},
        BadCase{"CanTrailingJunk",
                "can.csv",
                "t,speed,yaw_rate\n0,1.5x,0\n",
                {"can.csv:2: column 'speed': not a number: '1.5x'"}},
        BadCase{"CanNaN",
                "can.csv",
                "t,speed,yaw_rate\n0,1,NaN\n",
                {"can.csv:2: column 'yaw_rate': not a finite number: 'NaN'"}},
        BadCase{"GnssInf",
                "gnss.csv",
                "t,lat,lon\n0,inf,11\n",
                {"gnss.csv:2: column 'lat': not a finite number: 'inf'"}},
        BadCase{"GnssNaNEpx",
                "gnss.csv",
                "t,lat,lon,epx\n0,48,11,nan\n",
                {"gnss.csv:2: column 'epx': not a finite number: 'nan'"}},
        BadCase{"RtkNotANumber",
                "rtk.csv",
                "t,lat,lon,alt\n0,48,11,high\n",
                {"rtk.csv:2: column 'alt': not a number: 'high'"}},
        BadCase{"CanEmptyRequired",
                "can.csv",
                "t,speed,yaw_rate\n,1,0\n",
                {"can.csv:2: column 't': required value is empty"}},
        BadCase{"GnssEmptyLatInAFix",
                "gnss.csv",
                "t,lat,lon,mode\n0,,11,3\n",
                {"gnss.csv:2: column 'lat': required value is empty"}},
        BadCase{"GnssNonIntegerMode",
                "gnss.csv",
                "t,lat,lon,mode\n0,48,11,3.5\n",
                {"gnss.csv:2: column 'mode': not an integer: '3.5'"}},
        BadCase{"GnssMissingTrailingField",
                "gnss.csv",
                "t,lat,lon,epx\n0,48,11\n",
                {"gnss.csv:2: column 'epx': missing field"}},
        // Time order.
        BadCase{"CanTimeBackwards",
                "can.csv",
                "t,speed,yaw_rate\n0,1,0\n0.04,1,0\n0.02,1,0\n",
                {"can.csv:4: column 't': time goes backwards: '0.02' is "
                 "before 0.04 at line 3"}},
        BadCase{"GnssTimeBackwards",
                "gnss.csv",
                "t,lat,lon\n10,48,11\n9,48,11\n",
                {"gnss.csv:3: column 't': time goes backwards"}},
        BadCase{"GnssTimeBackwardsAcrossNoFixRow",
                "gnss.csv",
                "t,lat,lon,mode\n10,48,11,3\n11,,,1\n10.5,48,11,3\n",
                {"gnss.csv:4: column 't': time goes backwards"}},
        BadCase{"GnssDuplicatedTimestamp",
                "gnss.csv",
                "t,lat,lon\n10,48,11\n10.0,48,11\n",
                {"gnss.csv:3: column 't': duplicated timestamp '10.0' (also "
                 "at line 2)"}},
        BadCase{"RtkTimeBackwards",
                "rtk.csv",
                "t,lat,lon\n1,48,11\n0.5,48,11\n",
                {"rtk.csv:3: column 't': time goes backwards"}},
        // Empty files and header-only files.
        BadCase{"CanEmpty", "can.csv", "", {"can.csv: file has no data rows"}},
        BadCase{"CanHeaderOnly",
                "can.csv",
                "# x\nt,speed,yaw_rate\n\n",
                {"can.csv: file has no data rows (header at line 2 only)"}},
        BadCase{"GnssHeaderOnly",
                "gnss.csv",
                "t,lat,lon\n",
                {"gnss.csv: file has no data rows"}},
        BadCase{"GnssOnlyNoFixRows",
                "gnss.csv",
                "t,lat,lon,mode\n1,,,1\n2,,,0\n",
                {"gnss.csv: column 'mode': file has no fixes: all 2 rows "
                 "have mode < 2"}},
        BadCase{"RtkEmpty",
                "rtk.csv",
                "# nothing\n",
                {"rtk.csv: file has no data rows"}},
        // Binary garbage.
        BadCase{
            "CanBinaryGarbage",
            "can.csv",
            Bytes("t,speed,yaw_rate\n\x01\x00\xff\xfe,\x00\x00,\x89PNG\n"),
            {"can.csv:2: column 't': not a number: '\\x01\\x00\\xff\\xfe'"}},
        BadCase{"GnssBinaryHeader",
                "gnss.csv",
                Bytes("\x00\x01\x02\x03\n\xff\xfe\n"),
                {"gnss.csv:1: column 't': required column missing"}},
        // Absurd values.
        BadCase{"GnssLatTooLarge",
                "gnss.csv",
                "t,lat,lon\n0,90.5,11\n",
                {"gnss.csv:2: column 'lat': latitude outside [-90, 90]: "
                 "'90.5'"}},
        BadCase{"GnssLonTooSmall",
                "gnss.csv",
                "t,lat,lon\n0,48,-180.001\n",
                {"gnss.csv:2: column 'lon': longitude outside [-180, 180]"}},
        BadCase{"RtkLatTooSmall",
                "rtk.csv",
                "t,lat,lon\n0,-91,11\n",
                {"rtk.csv:2: column 'lat': latitude outside"}},
        BadCase{"GnssZeroEpx",
                "gnss.csv",
                "t,lat,lon,epx,epy\n0,48,11,0,3\n",
                {"gnss.csv:2: column 'epx': expected error must be > 0, got "
                 "'0'"}},
        BadCase{"GnssNegativeEpy",
                "gnss.csv",
                "t,lat,lon,epx,epy\n0,48,11,2,-1.5\n",
                {"gnss.csv:2: column 'epy': expected error must be > 0, got "
                 "'-1.5'"}},
        BadCase{"GnssNegativeEpv",
                "gnss.csv",
                "t,lat,lon,epv\n0,48,11,-1\n",
                {"gnss.csv:2: column 'epv': expected error must be > 0"}},
        BadCase{"GnssModeOutOfRange",
                "gnss.csv",
                "t,lat,lon,mode\n0,48,11,4\n",
                {"gnss.csv:2: column 'mode': gpsd mode must be 0, 1, 2 or 3, "
                 "got '4'"}},
        BadCase{"GnssNegativeNs",
                "gnss.csv",
                "t,lat,lon,ns\n0,48,11,-2\n",
                {"gnss.csv:2: column 'ns': number of satellites must be >= 0"}},
        BadCase{"CanNegativeSpeed",
                "can.csv",
                "t,speed,yaw_rate\n0,1,0\n1,-25.5,0\n",
                {"can.csv:3: column 'speed': speed outside [-20, 100] m/s: "
                 "'-25.5'"}},
        BadCase{"CanSpeedTooHigh",
                "can.csv",
                "t,speed,yaw_rate\n0,100.5,0\n",
                {"can.csv:2: column 'speed': speed outside [-20, 100] m/s"}},
        BadCase{"CanYawRateTooHigh",
                "can.csv",
                "t,speed,yaw_rate\n0,1,-5.01\n",
                {"can.csv:2: column 'yaw_rate': yaw rate outside [-5, 5] "
                 "rad/s: '-5.01'"}},
        // dataset.yaml.
        BadCase{"YamlBadUtmZone",
                "dataset.yaml",
                "name: x\n# c\nutm_zone: \"99Z\"\n",
                {"dataset.yaml:3: column 'utm_zone': bad UTM zone"}},
        BadCase{"YamlBlockScalarName",
                "dataset.yaml",
                "utm_zone: 32U\nname: >-\n  a long\n  name\n",
                {"dataset.yaml:2: column 'name': block scalars ('|', '>') are "
                 "not supported here"}},
        BadCase{"YamlUnterminatedQuote",
                "dataset.yaml",
                "name: \"abc\n",
                {"dataset.yaml:1: column 'name': unterminated quote"}},
        BadCase{"YamlBinary",
                "dataset.yaml",
                Bytes("name: a\n\x00\x01"),
                {"dataset.yaml:2: NUL byte: not a text file"}},
        // gnss.json is only read without gnss.csv; see the dedicated test
        // below for its errors.
        BadCase{"GnssDuplicateColumn",
                "gnss.csv",
                "t,lat,lon,lat\n0,1,2,3\n",
                {"gnss.csv:1: column 'lat': duplicated column in header"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

TEST_F(PglocReaderTest, BadGnssJsonErrorNamesFileLineAndKey) {
  Write("can.csv", kCan);
  const std::string path =
      Write("gnss.json",
            "{\"class\":\"TPV\",\"mode\":3,\"time\":\"2023-01-01T00:00:01Z\","
            "\"lat\":52.5,\"lon\":13.4}\n"
            "{\"class\":\"TPV\",\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\","
            "\"lat\":\"north\",\"lon\":13.4}\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            path + ":2: column 'lat': expected a number");
}

// The real drive shipped in /work/shared, when present.
TEST(PglocReaderSharedTest, ReadsPpcNagoya) {
  const std::string folder =
      std::string(PGLOC_SHARED_DIR) + "/datasets/ppc-nagoya/pgloc";
  if (!fs::is_directory(folder)) {
    GTEST_SKIP() << "shared dataset not found: " << folder;
  }
  StatusOr<Drive> drive = ReadPglocDrive(folder, PglocReadOptions());
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_EQ(drive->name, "ppc-nagoya");
  EXPECT_EQ(*drive->utm_zone, "53S");
  // Line counts minus comment and header lines (wc -l: 28505, 1110, 5704).
  EXPECT_EQ(drive->can.size(), 28501u);
  EXPECT_EQ(drive->gnss.size(), 1107u);
  EXPECT_EQ(drive->truth.size(), 5701u);
  // First rows as written in the files.
  EXPECT_DOUBLE_EQ(drive->can[0].t_s, 553950.0);
  EXPECT_DOUBLE_EQ(drive->can[0].yaw_rate_radps, 0.00258);
  EXPECT_DOUBLE_EQ(drive->gnss[0].lat_deg, 35.165318215);
  EXPECT_DOUBLE_EQ(drive->gnss[0].lon_deg, 136.881460576);
  EXPECT_DOUBLE_EQ(drive->gnss[0].epx_m, 4.0832);
  EXPECT_DOUBLE_EQ(drive->gnss[0].epy_m, 4.9444);
  EXPECT_EQ(drive->gnss[0].num_satellites, 30);
  EXPECT_DOUBLE_EQ(drive->truth[1].t_s, 553950.2);
  EXPECT_DOUBLE_EQ(drive->truth[1].lat_deg, 35.16530216);
  EXPECT_TRUE(drive->notes.empty());
}

}  // namespace
}  // namespace pgloc
