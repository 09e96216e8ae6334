// BadRowPolicy (issue 6, `--bad_rows=skip`) in every reader: a file with a
// few bad rows is read with skip; the good rows are all there with exact
// values, and SkippedRows counts and lists each bad row exactly as the
// default policy reports it (which still stops at the first one).
#include "io/text/bad_rows.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/drive/pgloc_reader.h"
#include "io/gnss/gpsd_reader.h"
#include "io/gnss/nmea_reader.h"
#include "io/gnss/rtklib_reader.h"
#include "io/gnss/smartloc_reader.h"
#include "io/text/column_map.h"
#include "io/text/csv_table.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

BadRowPolicy Skip(int max_listed = 100) {
  BadRowPolicy policy;
  policy.skip = true;
  policy.max_listed = max_listed;
  return policy;
}

class BadRowsTest : public testutil::TempDirTest {
 protected:
  BadRowsTest() : TempDirTest("drive") {}
};

// ---------------------------------------------------------------------------
// The policy itself.

TEST(BadRowSinkTest, DefaultReturnsTheErrorSkipRecordsIt) {
  const Status error = DataError("f.csv:3: column 'x': not a number: 'a'");
  SkippedRows skipped;
  BadRowSink stop(BadRowPolicy(), &skipped);
  const Status returned = stop.Reject(error);
  EXPECT_EQ(returned.code(), StatusCode::kDataError);
  EXPECT_EQ(returned.message(), error.message());
  EXPECT_EQ(stop.count(), 0);
  EXPECT_EQ(skipped.count, 0);

  BadRowSink skip(Skip(), &skipped);
  EXPECT_TRUE(skip.Reject(error).ok());
  EXPECT_EQ(skip.count(), 1);
  ASSERT_EQ(skipped.count, 1);
  EXPECT_EQ(skipped.listed, std::vector<std::string>{error.message()});
}

TEST(BadRowSinkTest, ListsOnlyMaxListedButCountsAll) {
  SkippedRows skipped;
  BadRowSink a(Skip(2), &skipped);
  BadRowSink b(Skip(2), &skipped);  // a second file, same report
  EXPECT_TRUE(a.Reject(DataError("a:1: r")).ok());
  a.Record("a:2: r");
  EXPECT_TRUE(b.Reject(DataError("b:1: r")).ok());
  EXPECT_EQ(a.count(), 2);
  EXPECT_EQ(b.count(), 1);
  EXPECT_EQ(skipped.count, 3);
  EXPECT_EQ(skipped.listed, (std::vector<std::string>{"a:1: r", "a:2: r"}));

  SkippedRows none_listed;
  BadRowSink c(Skip(0), &none_listed);
  EXPECT_TRUE(c.Reject(DataError("c:1: r")).ok());
  EXPECT_EQ(none_listed.count, 1);
  EXPECT_TRUE(none_listed.listed.empty());
}

TEST(BadRowSinkTest, ArgumentChecks) {
  SkippedRows skipped;
  EXPECT_TRUE(CheckBadRowArgs(BadRowPolicy(), nullptr).ok());
  EXPECT_TRUE(CheckBadRowArgs(Skip(), &skipped).ok());
  const Status no_report = CheckBadRowArgs(Skip(), nullptr);
  EXPECT_EQ(no_report.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(no_report.message(),
            "bad_rows=skip needs a SkippedRows report to list the skipped "
            "rows");
  const Status negative = CheckBadRowArgs(Skip(-1), &skipped);
  EXPECT_EQ(negative.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(negative.message(), "bad_rows max_listed must be >= 0, got -1");
}

TEST_F(BadRowsTest, CsvReaderSkipsRowsWithTheWrongFieldCount) {
  const std::string path = Write("x.csv", "a,b\n1,2\n3\n4,5,6\n7,8\n");
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  ASSERT_TRUE(csv.ok());
  SkippedRows skipped;
  BadRowSink sink(Skip(), &skipped);
  Status status;
  std::vector<int> lines;
  while (csv->Next(&status, &sink)) lines.push_back(csv->line());
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(lines, (std::vector<int>{2, 5}));
  EXPECT_EQ(csv->rows_read(), 2);
  EXPECT_EQ(skipped.count, 2);
  EXPECT_EQ(
      skipped.listed,
      (std::vector<std::string>{
          path + ":3: column 'b': missing field (row has 1 fields, "
                 "header has 2)",
          path + ":4: too many fields (row has 3 fields, header has 2)"}));
}

// ---------------------------------------------------------------------------
// pgloc drive: can.csv, gnss.csv, rtk.csv.

const char kBadCan[] =
    "t,speed,yaw_rate\n"
    "0.0,1.0,0.0\n"      // 2 good
    "0.04,abc,0.01\n"    // 3 not a number
    "0.08,1.2,nan\n"     // 4 NaN
    "0.12,150,0\n"       // 5 absurd speed
    "0.16,1.4,0.02\n"    // 6 good (after line 2: skipped rows do not count)
    "0.12,1.5,0.0\n"     // 7 backwards from line 6
    "0.20,1.6,0.03,9\n"  // 8 too many fields
    "0.24,1.7\n"         // 9 truncated
    "0.28,1.8,-0.01\n";  // 10 good
const char kBadGnss[] =
    "t,lat,lon,epx,epy,mode\n"
    "0.0,48.0,11.0,3.0,4.0,3\n"   // 2 good
    "1.0,95.0,11.0,3.0,4.0,3\n"   // 3 latitude > 90
    "1.0,48.1,11.1,-1,4.0,3\n"    // 4 negative epx
    "1.0,48.1,11.1,3.0,4.5,3\n"   // 5 good
    "1.0,48.2,11.2,3.0,4.0,3\n"   // 6 duplicated timestamp
    "0.5,48.2,11.2,3.0,4.0,3\n"   // 7 backwards
    "2.0,,,,,1\n"                 // 8 mode 1: not a fix, not a bad row
    "3.0,48.3,11.3,3.0,4.0,7\n"   // 9 bad mode
    "4.0,48.4,11.4,2.5,3.5,2\n";  // 10 good
const char kBadRtk[] =
    "t,lat,lon,alt\n"
    "0.0,48.0,11.0,500\n"  // 2 good
    "0.5,48.0,inf,500\n"   // 3 Inf
    "1.0,48.1,11.1,\n";    // 4 good, no altitude

TEST_F(BadRowsTest, PglocDriveSkipsAndListsEveryBadRow) {
  const std::string can = Write("can.csv", kBadCan);
  const std::string gnss = Write("gnss.csv", kBadGnss);
  const std::string rtk = Write("rtk.csv", kBadRtk);
  PglocReadOptions options;
  options.bad_rows = Skip();
  StatusOr<Drive> drive = ReadPglocDrive(folder(), options);
  ASSERT_TRUE(drive.ok()) << drive.status().message();

  ASSERT_EQ(drive->can.size(), 3u);
  EXPECT_EQ(drive->can[0].t_s, 0.0);
  EXPECT_EQ(drive->can[0].speed_mps, 1.0);
  EXPECT_EQ(drive->can[0].yaw_rate_radps, 0.0);
  EXPECT_EQ(drive->can[1].t_s, 0.16);
  EXPECT_EQ(drive->can[1].speed_mps, 1.4);
  EXPECT_EQ(drive->can[1].yaw_rate_radps, 0.02);
  EXPECT_EQ(drive->can[2].t_s, 0.28);
  EXPECT_EQ(drive->can[2].speed_mps, 1.8);
  EXPECT_EQ(drive->can[2].yaw_rate_radps, -0.01);

  ASSERT_EQ(drive->gnss.size(), 3u);
  EXPECT_EQ(drive->gnss[0].t_s, 0.0);
  EXPECT_EQ(drive->gnss[0].lat_deg, 48.0);
  EXPECT_EQ(drive->gnss[0].lon_deg, 11.0);
  EXPECT_EQ(drive->gnss[0].epx_m, 3.0);
  EXPECT_EQ(drive->gnss[0].epy_m, 4.0);
  EXPECT_EQ(drive->gnss[0].mode, 3);
  EXPECT_EQ(drive->gnss[1].t_s, 1.0);
  EXPECT_EQ(drive->gnss[1].lat_deg, 48.1);
  EXPECT_EQ(drive->gnss[1].lon_deg, 11.1);
  EXPECT_EQ(drive->gnss[1].epy_m, 4.5);
  EXPECT_EQ(drive->gnss[2].t_s, 4.0);
  EXPECT_EQ(drive->gnss[2].lat_deg, 48.4);
  EXPECT_EQ(drive->gnss[2].lon_deg, 11.4);
  EXPECT_EQ(drive->gnss[2].epx_m, 2.5);
  EXPECT_EQ(drive->gnss[2].epy_m, 3.5);
  EXPECT_EQ(drive->gnss[2].mode, 2);

  ASSERT_EQ(drive->truth.size(), 2u);
  EXPECT_EQ(drive->truth[0].t_s, 0.0);
  EXPECT_EQ(drive->truth[0].lat_deg, 48.0);
  EXPECT_EQ(drive->truth[0].lon_deg, 11.0);
  EXPECT_EQ(drive->truth[0].alt_m, 500.0);
  EXPECT_EQ(drive->truth[1].t_s, 1.0);
  EXPECT_EQ(drive->truth[1].lat_deg, 48.1);
  EXPECT_EQ(drive->truth[1].lon_deg, 11.1);
  EXPECT_TRUE(std::isnan(drive->truth[1].alt_m));

  const std::vector<std::string> expected = {
      can + ":3: column 'speed': not a number: 'abc'",
      can + ":4: column 'yaw_rate': not a finite number: 'nan'",
      can + ":5: column 'speed': speed outside [-20, 100] m/s: '150'",
      can +
          ":7: column 't': time goes backwards: '0.12' is before 0.16 at "
          "line 6",
      can + ":8: too many fields (row has 4 fields, header has 3)",
      can +
          ":9: column 'yaw_rate': missing field (row has 2 fields, header "
          "has 3)",
      gnss + ":3: column 'lat': latitude outside [-90, 90]: '95.0'",
      gnss + ":4: column 'epx': expected error must be > 0, got '-1'",
      gnss + ":6: column 't': duplicated timestamp '1.0' (also at line 5)",
      gnss +
          ":7: column 't': time goes backwards: '0.5' is before 1 at line "
          "5",
      gnss + ":9: column 'mode': gpsd mode must be 0, 1, 2 or 3, got '7'",
      rtk + ":3: column 'lon': not a finite number: 'inf'",
  };
  EXPECT_EQ(drive->skipped.count, 12);
  EXPECT_EQ(drive->skipped.listed, expected);
  EXPECT_EQ(drive->notes, (std::vector<std::string>{
                              can + ": skipped 6 bad rows (bad_rows=skip)",
                              gnss + ": skipped 5 bad rows (bad_rows=skip)",
                              gnss + ": skipped 1 rows with mode < 2 (no fix)",
                              rtk + ": skipped 1 bad row (bad_rows=skip)",
                          }));

  // Only the first two listed, all twelve counted.
  options.bad_rows.max_listed = 2;
  drive = ReadPglocDrive(folder(), options);
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_EQ(drive->skipped.count, 12);
  EXPECT_EQ(drive->skipped.listed,
            (std::vector<std::string>{expected[0], expected[1]}));
}

TEST_F(BadRowsTest, PglocDriveDefaultStopsAtTheFirstBadRow) {
  const std::string can = Write("can.csv", kBadCan);
  const std::string gnss = Write("gnss.csv", kBadGnss);
  Write("rtk.csv", kBadRtk);
  StatusOr<Drive> drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kDataError);
  EXPECT_EQ(drive.status().message(),
            can + ":3: column 'speed': not a number: 'abc'");

  Write("can.csv", "t,speed,yaw_rate\n0,1,0\n");
  drive = ReadPglocDrive(folder(), PglocReadOptions());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            gnss + ":3: column 'lat': latitude outside [-90, 90]: '95.0'");
}

TEST_F(BadRowsTest, PglocDriveStructuralErrorsStayErrors) {
  PglocReadOptions options;
  options.bad_rows = Skip();
  // Every row bad: nothing to use.
  const std::string can =
      Write("can.csv", "t,speed,yaw_rate\n0,x,0\n# comment\n0.04,1\n");
  Write("gnss.csv", "t,lat,lon\n0,48,11\n");
  StatusOr<Drive> drive = ReadPglocDrive(folder(), options);
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kDataError);
  EXPECT_EQ(drive.status().message(),
            can + ": no usable rows: all 2 rows with data are bad (skipped)");

  // A missing column.
  Write("can.csv", "t,speed\n0,1\n");
  drive = ReadPglocDrive(folder(), options);
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            can + ":1: column 'yaw_rate': required column missing from header");

  // An empty file.
  Write("can.csv", "");
  drive = ReadPglocDrive(folder(), options);
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            can + ": file has no data rows (no header line found)");

  // gnss.csv: only no-fix rows and bad rows.
  Write("can.csv", "t,speed,yaw_rate\n0,1,0\n");
  const std::string gnss =
      Write("gnss.csv", "t,lat,lon,mode\n0,,,1\n1,x,11,3\n");
  drive = ReadPglocDrive(folder(), options);
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            gnss +
                ": column 'mode': file has no fixes: all 1 rows have mode "
                "< 2 (and 1 bad rows were skipped)");

  // A line over 1 MB (binary garbage) is not a row that can be skipped.
  Write("gnss.csv",
        "t,lat,lon\n0,48,11\n1,48," + std::string(2u << 20, '1') + "\n");
  drive = ReadPglocDrive(folder(), options);
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            gnss +
                ":3: line longer than 1048576 bytes (binary or corrupt "
                "file?)");

  // An invalid policy.
  Write("gnss.csv", "t,lat,lon\n0,48,11\n");
  options.bad_rows.max_listed = -1;
  drive = ReadPglocDrive(folder(), options);
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().code(), StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------
// gpsd JSON.

std::string Tpv(const std::string& time, const std::string& members) {
  return "{\"class\":\"TPV\",\"mode\":3,\"time\":\"" + time + "\"," + members +
         "}\n";
}

const std::string kBadGpsd =
    "{\"class\":\"VERSION\",\"release\":\"3.25\"}\n" +    // 1
    Tpv("2023-01-01T00:00:01Z", "\"lat\":1,\"lon\":2") +  // 2 good
    "xyz\n" +                                             // 3
    "{\"class\":\"TPV\",\"mode\":3,\"time\":\"2023-01-01T00:00:01Z\"\n" +  // 4
    Tpv("2023-01-01T00:00:02Z", "\"lat\":91,\"lon\":2") +                  // 5
    Tpv("2023-01-01T00:00:03Z", "\"lat\":1.5,\"lon\":2.5,\"epx\":4") +     // 6
    Tpv("2023-01-01T00:00:01.500Z", "\"lat\":1,\"lon\":2") +               // 7
    "{\"mode\":3}\n" +                                                     // 8
    Tpv("2023-01-01T00:00:03Z", "\"lat\":1.5,\"lon\":2.5,\"epy\":5") +     // 9
    Tpv("2023-01-01T00:00:04Z", "\"lat\":1,\"lon\":2,\"epx\":-1") +        // 10
    Tpv("2023-01-01T00:00:05Z", "\"lat\":1.25,\"lon\":2.75");              // 11

TEST_F(BadRowsTest, GpsdSkipsBadLines) {
  const std::string path = Write("gnss.json", kBadGpsd);
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  SkippedRows skipped;
  const Status status = ReadGpsdJson(path, &fixes, &notes, Skip(), &skipped);
  ASSERT_TRUE(status.ok()) << status.message();
  const double t0 = 1672531200.0;  // 2023-01-01T00:00:00Z
  ASSERT_EQ(fixes.size(), 3u);
  EXPECT_EQ(fixes[0].t_s, t0 + 1);
  EXPECT_EQ(fixes[0].lat_deg, 1.0);
  EXPECT_EQ(fixes[0].lon_deg, 2.0);
  EXPECT_TRUE(std::isnan(fixes[0].epx_m));
  // Lines 6 and 9 merged (same time); the bad lines between them are not.
  EXPECT_EQ(fixes[1].t_s, t0 + 3);
  EXPECT_EQ(fixes[1].lat_deg, 1.5);
  EXPECT_EQ(fixes[1].lon_deg, 2.5);
  EXPECT_EQ(fixes[1].epx_m, 4.0);
  EXPECT_EQ(fixes[1].epy_m, 5.0);
  EXPECT_EQ(fixes[2].t_s, t0 + 5);
  EXPECT_EQ(fixes[2].lat_deg, 1.25);
  EXPECT_EQ(fixes[2].lon_deg, 2.75);
  const std::vector<std::string> expected = {
      path + ":3: not a JSON object (expected '{'), line starts with 'xyz'",
      path + ":4: malformed JSON at byte 54: expected '}' (line ends early)",
      path + ":5: column 'lat': latitude outside [-90, 90]: '91'",
      path +
          ":7: column 'time': time goes backwards: "
          "'2023-01-01T00:00:01.500Z' is before the fix at line 6",
      path + ":8: column 'class': object without a \"class\" string",
      path + ":10: column 'epx': expected error must be > 0, got '-1'",
  };
  EXPECT_EQ(skipped.count, 6);
  EXPECT_EQ(skipped.listed, expected);
  ASSERT_FALSE(notes.empty());
  EXPECT_EQ(notes[0], path + ": skipped 6 bad rows (bad_rows=skip)");

  // Default: the first bad line is the error.
  fixes.clear();
  const Status stop = ReadGpsdJson(path, &fixes, nullptr);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.code(), StatusCode::kDataError);
  EXPECT_EQ(stop.message(), expected[0]);

  // Skip without a report to list the rows in is refused.
  EXPECT_EQ(ReadGpsdJson(path, &fixes, nullptr, Skip(), nullptr).code(),
            StatusCode::kInvalidArgument);
}

TEST_F(BadRowsTest, GpsdNothingLeftIsAnError) {
  const std::string path =
      Write("gnss.json",
            "xyz\n" + Tpv("2023-01-01T00:00:01Z", "\"lat\":100,\"lon\":2"));
  std::vector<GnssFix> fixes;
  SkippedRows skipped;
  const Status status = ReadGpsdJson(path, &fixes, nullptr, Skip(), &skipped);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            path +
                ": file has no usable TPV fixes (1 TPV report, 0 without a "
                "fix, 0 without time, 2 bad lines skipped)");
}

TEST_F(BadRowsTest, PglocDriveWithGpsdLogReportsInTheDrive) {
  Write("can.csv", "t,speed,yaw_rate\n0,1,0\n");
  const std::string path = Write("gnss.json", kBadGpsd);
  PglocReadOptions options;
  options.bad_rows = Skip(1);
  StatusOr<Drive> drive = ReadPglocDrive(folder(), options);
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_EQ(drive->gnss.size(), 3u);
  EXPECT_EQ(drive->skipped.count, 6);
  EXPECT_EQ(drive->skipped.listed,
            std::vector<std::string>{path + ":3: not a JSON object (expected "
                                            "'{'), line starts with 'xyz'"});
}

// ---------------------------------------------------------------------------
// smartLoc.

std::string Odom(const std::string& t, const std::string& speed) {
  return "odom3 " + t + " " + speed +
         " 0 0 0 0 -0.0059 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n";
}
std::string Range(const std::string& t, const std::string& sat,
                  const std::string& elevation) {
  return "pseudorange3 " + t +
         " 19949087.65 25 14567933.9 2809850.9 21875628.0 " + sat + " 1 " +
         elevation + " 49\n";
}
const char kPoint1[] = "point3 10 3785108 899901 5037234 0 0 0 0 0 0 0 0 0\n";
const char kPoint3[] = "point3 12 3785110 899905 5037230 0 0 0 0 0 0 0 0 0\n";

TEST_F(BadRowsTest, SmartLocSkipsBadLines) {
  const std::string input =
      Write("x_Input.txt", Odom("0", "5.85") +                        // 1 good
                               Odom("1", "x") +                       // 2
                               "odom3 2 5.9 0 0 0 0 0 0 0 0 0 0\n" +  // 3 short
                               Odom("3", "6.5") +                     // 4 good
                               Odom("2.5", "6") +                     // 5 back
                               "foo 1 2 3\n" +                        // 6
                               Range("10", "12", "85.1") +            // 7 good
                               Range("10", "12", "80") +              // 8 twice
                               Range("10", "13", "95") +              // 9
                               Range("10", "14", "40.5") +            // 10 good
                               Range("11", "12", "85") +              // 11 good
                               "\n");
  const std::string gt =
      Write("x_GT.txt", std::string(kPoint1) +
                            "point3 11 100 0 0 0 0 0 0 0 0 0 0 0\n" + kPoint3);
  StatusOr<Drive> drive = ReadSmartLoc(input, gt, Skip());
  ASSERT_TRUE(drive.ok()) << drive.status().message();

  ASSERT_EQ(drive->can.size(), 2u);
  EXPECT_EQ(drive->can[0].t_s, 0.0);
  EXPECT_EQ(drive->can[0].speed_mps, 5.85);
  EXPECT_EQ(drive->can[0].yaw_rate_radps, -0.0059);
  EXPECT_EQ(drive->can[1].t_s, 3.0);
  EXPECT_EQ(drive->can[1].speed_mps, 6.5);
  ASSERT_EQ(drive->pseudoranges.size(), 2u);
  EXPECT_EQ(drive->pseudoranges[0].t_s, 10.0);
  ASSERT_EQ(drive->pseudoranges[0].ranges.size(), 2u);
  EXPECT_EQ(drive->pseudoranges[0].ranges[0].sat_id, 12);
  EXPECT_EQ(drive->pseudoranges[0].ranges[0].elevation_deg, 85.1);
  EXPECT_EQ(drive->pseudoranges[0].ranges[0].range_m, 19949087.65);
  EXPECT_EQ(drive->pseudoranges[0].ranges[1].sat_id, 14);
  EXPECT_EQ(drive->pseudoranges[0].ranges[1].elevation_deg, 40.5);
  EXPECT_EQ(drive->pseudoranges[1].t_s, 11.0);
  ASSERT_EQ(drive->pseudoranges[1].ranges.size(), 1u);
  EXPECT_EQ(drive->pseudoranges[1].ranges[0].sat_id, 12);

  // The truth kept is exactly what the good lines alone give.
  const std::string input_ok = Write("ok_Input.txt", Odom("0", "5.85"));
  const std::string gt_ok = Write("ok_GT.txt", std::string(kPoint1) + kPoint3);
  StatusOr<Drive> reference = ReadSmartLoc(input_ok, gt_ok);
  ASSERT_TRUE(reference.ok()) << reference.status().message();
  ASSERT_EQ(drive->truth.size(), 2u);
  ASSERT_EQ(reference->truth.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(drive->truth[i].t_s, reference->truth[i].t_s);
    EXPECT_EQ(drive->truth[i].lat_deg, reference->truth[i].lat_deg);
    EXPECT_EQ(drive->truth[i].lon_deg, reference->truth[i].lon_deg);
    EXPECT_EQ(drive->truth[i].alt_m, reference->truth[i].alt_m);
  }
  EXPECT_EQ(drive->truth[1].t_s, 12.0);

  const std::vector<std::string> expected = {
      input + ":2: column 'velocity X-Axis': not a number: 'x'",
      input +
          ":3: column 'covariance turn rate Z-Axis': missing: odom3 "
          "needs 14 fields, line has 13",
      input +
          ":5: column 'time stamp': time goes backwards: 2.5 after 3 "
          "(previous odom3 at line 4)",
      input +
          ":6: column 'record type': unknown record type 'foo' (input "
          "files hold odom3 and pseudorange3)",
      input +
          ":8: column 'satellite ID': satellite 12 of system 1 twice in "
          "one epoch (also at line 7)",
      input +
          ":9: column 'satellite elevation angle': elevation (deg) "
          "outside [-90, 90]: '95'",
      gt + ":2: column 'ego position ECEF-X': position is not on the Earth "
           "(|ECEF| < 1000 km)",
  };
  EXPECT_EQ(drive->skipped.count, 7);
  EXPECT_EQ(drive->skipped.listed, expected);
  EXPECT_EQ(drive->notes[0], input + ": skipped 6 bad rows (bad_rows=skip)");
  EXPECT_EQ(drive->notes[1], gt + ": skipped 1 bad row (bad_rows=skip)");

  // Default: the first bad line is the error.
  StatusOr<Drive> stop = ReadSmartLoc(input, gt);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().code(), StatusCode::kDataError);
  EXPECT_EQ(stop.status().message(), expected[0]);

  // The folder reader passes the policy on.
  fs::remove(input_ok);
  fs::remove(gt_ok);
  StatusOr<Drive> from_folder = ReadSmartLocFolder(folder(), "", Skip());
  ASSERT_TRUE(from_folder.ok()) << from_folder.status().message();
  EXPECT_EQ(from_folder->skipped.count, 7);
}

TEST_F(BadRowsTest, SmartLocNothingLeftIsAnError) {
  const std::string input = Write("x_Input.txt", Odom("0", "x") + "foo\n");
  StatusOr<Drive> drive = ReadSmartLoc(input, "", Skip());
  ASSERT_FALSE(drive.ok());
  EXPECT_EQ(drive.status().message(),
            input + ": no usable rows: all 2 rows with data are bad (skipped)");
  EXPECT_EQ(ReadSmartLoc(input, "", Skip(-1)).status().code(),
            StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------
// NMEA.

// "$body*hh" with the checksum computed here.
std::string Nmea(const std::string& body) {
  unsigned char sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char hex[4];
  std::snprintf(hex, sizeof(hex), "%02X", sum);
  return "$" + body + "*" + hex + "\n";
}

const std::string kGga0 =
    "GPGGA,120000.00,4807.038,N,01131.000,E,1,08,0.9,"
    "545.4,M,46.9,M,,";
const std::string kBadChecksumGga =
    "$GPGGA,120000.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*00\n";

std::string BadNmeaLog() {
  return Nmea(kGga0) +  // 1
         Nmea("GPRMC,120000.00,A,4807.038,N,01131.000,E,0.5,54.7,010124,,") +
         kBadChecksumGga +  // 3
         Nmea(
             "GPGGA,120001.00,48x7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,"
             "M,,") +  // 4
         Nmea("GPRMC,120001.00,A,4807.100,N,01131.100,E,0.5,54.7,010124,,") +
         Nmea("GPGST,120001.00,1.0,2.0,1.5,30,-1.0,2.0,3.0") +  // 6
         Nmea(
             "GPGGA,115959.00,4807.000,N,01131.000,E,1,08,0.9,545.0,M,46.9,"
             "M,,") +  // 7
         Nmea("GPRMC,115959.00,A,4807.000,N,01131.000,E,0.5,54.7,010124,,") +
         Nmea(
             "GPGGA,120002.00,4807.200,N,01131.200,E,1,09,0.8,546.0,M,46.9,"
             "M,,") +  // 9
         Nmea("GPRMC,120002.00,A,4807.200,N,01131.200,E,0.5,54.7,010124,,") +
         "$GPGGA,120003.00,4807.300,N,01131.300,E,1,09,0.8,546.0,M,46.9,M,,"
         "\n";  // 11
}

TEST_F(BadRowsTest, NmeaSkipsBadSentencesAndEpochs) {
  const std::string path = Write("log.nmea", BadNmeaLog());
  NmeaReadOptions options;
  options.bad_rows = Skip();
  std::vector<NmeaEpoch> epochs;
  std::vector<std::string> notes;
  SkippedRows skipped;
  const Status status =
      ReadNmeaEpochs(path, options, &epochs, &notes, &skipped);
  ASSERT_TRUE(status.ok()) << status.message();
  const double t0 = 1704110400.0;  // 2024-01-01T12:00:00Z
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_EQ(epochs[0].fix.t_s, t0);
  EXPECT_EQ(epochs[0].line, 1);
  EXPECT_EQ(epochs[0].fix.lat_deg, 48 + 7.038 / 60);
  EXPECT_EQ(epochs[0].fix.lon_deg, 11 + 31.0 / 60);
  EXPECT_EQ(epochs[0].fix.alt_m, 545.4);
  EXPECT_EQ(epochs[0].fix.mode, 3);
  EXPECT_EQ(epochs[0].fix.num_satellites, 8);
  // The epoch at 12:00:01 lost its GGA and GST: a 2D fix from RMC, no sigma.
  EXPECT_EQ(epochs[1].fix.t_s, t0 + 1);
  EXPECT_EQ(epochs[1].line, 5);
  EXPECT_EQ(epochs[1].gga_quality, -1);
  EXPECT_EQ(epochs[1].fix.lat_deg, 48 + 7.1 / 60);
  EXPECT_EQ(epochs[1].fix.lon_deg, 11 + 31.1 / 60);
  EXPECT_EQ(epochs[1].fix.mode, 2);
  EXPECT_EQ(epochs[1].sigma_source, "");
  EXPECT_TRUE(std::isnan(epochs[1].fix.epx_m));
  EXPECT_EQ(epochs[2].fix.t_s, t0 + 2);
  EXPECT_EQ(epochs[2].line, 9);
  EXPECT_EQ(epochs[2].fix.lat_deg, 48 + 7.2 / 60);
  EXPECT_EQ(epochs[2].fix.num_satellites, 9);

  const int computed =
      NmeaChecksum(kBadChecksumGga.substr(0, kBadChecksumGga.size() - 1));
  char hex[4];
  std::snprintf(hex, sizeof(hex), "%02X", computed);
  const std::vector<std::string> expected = {
      path +
          ":3: column 'checksum': checksum mismatch: sentence says '*00', "
          "its bytes give '*" +
          hex + "'",
      path +
          ":4: column 'GGA latitude': not a latitude ddmm.mmmm: "
          "'48x7.038'",
      path +
          ":6: column 'GST latitude sigma': standard deviation must be "
          ">= 0, got '-1.0'",
      path +
          ":7: column 'time': time goes backwards: epoch at "
          "1704110399.000 s (UNIX) is not after the epoch at line 5",
      path + ":11: column 'checksum': sentence without a checksum '*hh'",
  };
  EXPECT_EQ(skipped.count, 5);
  EXPECT_EQ(skipped.listed, expected);
  std::string all;
  for (const std::string& n : notes) all += n + "\n";
  EXPECT_NE(all.find(path + ": skipped 3 bad rows (bad_rows=skip)"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("skipped 1 sentence with a bad checksum"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("skipped 1 sentence without a checksum"),
            std::string::npos)
      << all;

  // ReadNmea passes the policy on.
  std::vector<GnssFix> fixes;
  SkippedRows skipped_fixes;
  ASSERT_TRUE(ReadNmea(path, &fixes, nullptr, Skip(), &skipped_fixes).ok());
  EXPECT_EQ(fixes.size(), 3u);
  EXPECT_EQ(skipped_fixes.listed, expected);
}

TEST_F(BadRowsTest, NmeaDefaultStopsButStillReportsChecksumFailures) {
  const std::string path = Write("log.nmea", BadNmeaLog());
  std::vector<NmeaEpoch> epochs;
  SkippedRows skipped;
  const Status stop =
      ReadNmeaEpochs(path, NmeaReadOptions(), &epochs, nullptr, &skipped);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.code(), StatusCode::kDataError);
  EXPECT_EQ(stop.message(), path +
                                ":4: column 'GGA latitude': not a latitude "
                                "ddmm.mmmm: '48x7.038'");

  // Checksum failures are dropped under the default policy too, and listed
  // in the report when one is given.
  const std::string ok = Write(
      "ok.nmea",
      Nmea(kGga0) +
          Nmea("GPRMC,120000.00,A,4807.038,N,01131.000,E,0.5,54.7,010124,,") +
          kBadChecksumGga);
  skipped = SkippedRows();
  ASSERT_TRUE(
      ReadNmeaEpochs(ok, NmeaReadOptions(), &epochs, nullptr, &skipped).ok());
  EXPECT_EQ(epochs.size(), 1u);
  EXPECT_EQ(skipped.count, 1);
  ASSERT_EQ(skipped.listed.size(), 1u);
  EXPECT_EQ(skipped.listed[0].rfind(ok + ":3: column 'checksum': checksum "
                                         "mismatch: sentence says '*00'",
                                    0),
            0u)
      << skipped.listed[0];
  // Without a report they are only counted in the notes, as before.
  ASSERT_TRUE(
      ReadNmeaEpochs(ok, NmeaReadOptions(), &epochs, nullptr, nullptr).ok());

  NmeaReadOptions skip;
  skip.bad_rows = Skip();
  EXPECT_EQ(ReadNmeaEpochs(ok, skip, &epochs, nullptr, nullptr).code(),
            StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------
// RTKLIB.

const char kRtkHeader[] =
    "% obs start : 2024/07/20 09:52:30.0 GPST (week2323 553950.0s)\n"
    "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns"
    "   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n";

std::string PosRow(const std::string& time, const std::string& lat,
                   const std::string& sde, const std::string& q) {
  return "2024/07/20 " + time + "   " + lat + "  136.881460576    40.2116   " +
         q + "  30   2.4722   " + sde +
         "   5.7511   1.1704  -1.5828  -1.9013   0.00    0.0\n";
}

TEST_F(BadRowsTest, RtklibSkipsBadLines) {
  const std::string path = Write(
      "sol.pos",
      std::string(kRtkHeader) +
          PosRow("09:52:30.000", "35.165318215", "2.0416", "5") +  // 3 good
          PosRow("09:52:31.000", "95.1", "2.0416", "5") +          // 4
          PosRow("09:52:31.000", "35.1653", "x", "5") +            // 5
          PosRow("09:52:31.000", "35.1654", "2.5", "2") +          // 6 good
          PosRow("09:52:31.000", "35.1655", "2.5", "2") +          // 7 dup
          PosRow("09:52:30.500", "35.1656", "2.5", "2") +          // 8 back
          "2024/07/20 09:52:32.000 35.1 136.8\n" +                 // 9 short
          PosRow("09:52:33.000", "35.1657", "2.5", "7") +          // 10 Q=7
          PosRow("09:52:34.000", "35.1658", "1.5", "1"));          // 11 good
  std::vector<std::string> notes;
  SkippedRows skipped;
  StatusOr<RtklibPosFile> file =
      ReadRtklibPosFile(path, &notes, Skip(), &skipped);
  ASSERT_TRUE(file.ok()) << file.status().message();
  ASSERT_EQ(file->solutions.size(), 3u);
  EXPECT_EQ(file->solutions[0].line, 3);
  EXPECT_EQ(file->solutions[0].fix.t_s, 553950.0);
  EXPECT_EQ(file->solutions[0].fix.lat_deg, 35.165318215);
  EXPECT_EQ(file->solutions[0].fix.lon_deg, 136.881460576);
  EXPECT_EQ(file->solutions[0].fix.epx_m, 2 * 2.0416);
  EXPECT_EQ(file->solutions[1].line, 6);
  EXPECT_EQ(file->solutions[1].fix.t_s, 553951.0);
  EXPECT_EQ(file->solutions[1].fix.lat_deg, 35.1654);
  EXPECT_EQ(file->solutions[1].quality, 2);
  EXPECT_EQ(file->solutions[1].fix.epx_m, 2 * 2.5);
  EXPECT_EQ(file->solutions[2].line, 11);
  EXPECT_EQ(file->solutions[2].fix.t_s, 553954.0);
  EXPECT_EQ(file->solutions[2].fix.lat_deg, 35.1658);
  EXPECT_EQ(file->solutions[2].quality, 1);

  const std::vector<std::string> expected = {
      path + ":4: column 'lat': latitude outside [-90, 90]",
      path + ":5: column 'sde': not a number: 'x'",
      path +
          ":7: column 'date/week': duplicated time: '2024/07/20 "
          "09:52:31.000' (previous solution at line 6)",
      path +
          ":8: column 'date/week': time goes backwards: '2024/07/20 "
          "09:52:30.500' (previous solution at line 6)",
      path +
          ":9: column 'height': missing field (line has 4 fields, a "
          "solution needs 15)",
  };
  EXPECT_EQ(skipped.count, 5);
  EXPECT_EQ(skipped.listed, expected);
  ASSERT_FALSE(notes.empty());
  EXPECT_EQ(notes[0], path + ": skipped 5 bad rows (bad_rows=skip)");
  std::string all;
  for (const std::string& n : notes) all += n + "\n";
  EXPECT_NE(all.find("skipped 1 solution with Q outside 1..6"),
            std::string::npos)
      << all;

  // Default: the first bad line is the error.
  std::vector<GnssFix> fixes;
  const Status stop = ReadRtklibPos(path, &fixes, nullptr);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.code(), StatusCode::kDataError);
  EXPECT_EQ(stop.message(), expected[0]);
  // ReadRtklibPos passes the policy on.
  SkippedRows again;
  ASSERT_TRUE(ReadRtklibPos(path, &fixes, nullptr, Skip(), &again).ok());
  EXPECT_EQ(fixes.size(), 3u);
  EXPECT_EQ(again.listed, expected);

  // Nothing left.
  const std::string bad =
      Write("bad.pos",
            std::string(kRtkHeader) + PosRow("09:52:30.000", "95", "2.0", "5"));
  SkippedRows none;
  const Status empty = ReadRtklibPos(bad, &fixes, nullptr, Skip(), &none);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.message(),
            bad + ": no usable rows: all 1 row with data is bad (skipped)");
}

// ---------------------------------------------------------------------------
// Column-mapped CSVs.

TEST_F(BadRowsTest, ColumnMappedCanSkipsBadRows) {
  const std::string path = Write("can.csv",
                                 "ts,v,yaw_rate\n"
                                 "0,36,0\n"         // 2 good
                                 "40,x,0\n"         // 3
                                 "80,720,0\n"       // 4 200 m/s
                                 "120,72,0.1\n"     // 5 good
                                 "100,36,0\n"       // 6 backwards
                                 "160,36\n"         // 7 truncated
                                 "200,54,-0.2\n");  // 8 good
  StatusOr<ColumnMap> map = ParseColumnMap("t=ts:ms,speed=v:km/h");
  ASSERT_TRUE(map.ok());
  SkippedRows skipped;
  StatusOr<std::vector<CanSample>> can =
      ReadCanCsvMapped(path, *map, Skip(), &skipped);
  ASSERT_TRUE(can.ok()) << can.status().message();
  ASSERT_EQ(can->size(), 3u);
  EXPECT_EQ((*can)[0].t_s, 0.0);
  EXPECT_EQ((*can)[0].speed_mps, 36 * (1.0 / 3.6));
  EXPECT_EQ((*can)[1].t_s, 120 * 1e-3);
  EXPECT_EQ((*can)[1].speed_mps, 72 * (1.0 / 3.6));
  EXPECT_EQ((*can)[1].yaw_rate_radps, 0.1);
  EXPECT_EQ((*can)[2].t_s, 200 * 1e-3);
  EXPECT_EQ((*can)[2].speed_mps, 54 * (1.0 / 3.6));
  EXPECT_EQ((*can)[2].yaw_rate_radps, -0.2);
  const std::vector<std::string> expected = {
      path + ":3: column 'v': not a number: 'x'",
      path +
          ":4: column 'v': speed outside [-20, 100] m/s: '720' is 200.000 "
          "m/s after conversion from km/h",
      path +
          ":6: column 'ts': time goes backwards: '100' (previous row at "
          "line 5)",
      path +
          ":7: column 'yaw_rate': missing field (row has 2 fields, header "
          "has 3)",
  };
  EXPECT_EQ(skipped.count, 4);
  EXPECT_EQ(skipped.listed, expected);

  StatusOr<std::vector<CanSample>> stop = ReadCanCsvMapped(path, *map);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().message(), expected[0]);
  EXPECT_EQ(ReadCanCsvMapped(path, *map, Skip(), nullptr).status().code(),
            StatusCode::kInvalidArgument);

  const std::string all_bad = Write("all_bad.csv", "ts,v,yaw_rate\n0,x,0\n");
  stop = ReadCanCsvMapped(all_bad, *map, Skip(), &skipped);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().message(),
            all_bad + ": no usable rows: all 1 row with data is bad (skipped)");
}

TEST_F(BadRowsTest, ColumnMappedGnssSkipsBadRows) {
  const std::string path = Write("gnss.csv",
                                 "time,lat,lon,epx\n"
                                 "1,48,11,3\n"        // 2 good
                                 "2,48,11,0\n"        // 3 epx 0
                                 "1,48,11,3\n"        // 4 duplicated
                                 "3,48.5,11.5,2\n");  // 5 good
  StatusOr<ColumnMap> map = ParseColumnMap("t=time");
  ASSERT_TRUE(map.ok());
  SkippedRows skipped;
  std::vector<std::string> notes;
  StatusOr<std::vector<GnssFix>> fixes =
      ReadGnssCsvMapped(path, *map, &notes, Skip(), &skipped);
  ASSERT_TRUE(fixes.ok()) << fixes.status().message();
  ASSERT_EQ(fixes->size(), 2u);
  EXPECT_EQ((*fixes)[0].t_s, 1.0);
  EXPECT_EQ((*fixes)[0].lat_deg, 48.0);
  EXPECT_EQ((*fixes)[0].epx_m, 3.0);
  EXPECT_EQ((*fixes)[1].t_s, 3.0);
  EXPECT_EQ((*fixes)[1].lat_deg, 48.5);
  EXPECT_EQ((*fixes)[1].lon_deg, 11.5);
  EXPECT_EQ((*fixes)[1].epx_m, 2.0);
  const std::vector<std::string> expected = {
      path + ":3: column 'epx': expected error must be > 0, got '0'",
      path +
          ":4: column 'time': duplicated timestamp '1' (previous row at "
          "line 2)",
  };
  EXPECT_EQ(skipped.count, 2);
  EXPECT_EQ(skipped.listed, expected);
  EXPECT_EQ(notes, std::vector<std::string>{
                       path + ": skipped 2 bad rows (bad_rows=skip)"});

  StatusOr<std::vector<GnssFix>> stop = ReadGnssCsvMapped(path, *map);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().message(), expected[0]);
}

}  // namespace
}  // namespace pgloc
