#include "io/gnss/rtklib_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "io/text/csv_table.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const std::string kFormats = std::string(PGLOC_TEST_DATA_DIR) + "/formats/";

class RtklibTempTest : public testutil::TempDirTest {
 protected:
  std::string Write(const std::string& contents) {
    return TempDirTest::Write("sol.pos", contents);
  }
  // Expects an error whose message contains `what`.
  void ExpectError(const std::string& contents, const std::string& what) {
    std::vector<GnssFix> fixes;
    const Status s = ReadRtklibPos(Write(contents), &fixes, nullptr);
    ASSERT_FALSE(s.ok()) << "accepted: " << contents;
    EXPECT_NE(s.message().find(what), std::string::npos)
        << "message: " << s.message() << "\nexpected: " << what;
  }
};

const char kHeader[] =
    "% obs start : 2024/07/20 09:52:30.0 GPST (week2323 553950.0s)\n"
    "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns"
    "   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n";
const char kRow[] =
    "2024/07/20 09:52:30.000   35.165318215  136.881460576    40.2116   5  30"
    "   2.4722   2.0416   5.7511   1.1704  -1.5828  -1.9013   0.00    0.0\n";

TEST(RtklibReaderTest, CalendarGpstWithWeekInHeader) {
  std::vector<std::string> notes;
  StatusOr<RtklibPosFile> file =
      ReadRtklibPosFile(kFormats + "rtklib_calendar_gpst.pos", &notes);
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_EQ(file->time_system, RtklibTimeSystem::kGpst);
  EXPECT_EQ(file->reference_week, 2323);
  EXPECT_EQ(file->clock, "GPS seconds of week 2323");
  // The Q=7 row (line 10) is skipped.
  ASSERT_EQ(file->solutions.size(), 3u);
  const RtklibSolution& a = file->solutions[0];
  EXPECT_EQ(a.line, 8);
  EXPECT_DOUBLE_EQ(a.fix.t_s, 553950.0);
  EXPECT_DOUBLE_EQ(a.fix.lat_deg, 35.165318215);
  EXPECT_DOUBLE_EQ(a.fix.lon_deg, 136.881460576);
  EXPECT_DOUBLE_EQ(a.fix.alt_m, 40.2116);
  EXPECT_DOUBLE_EQ(a.fix.epx_m, 2 * 2.0416);
  EXPECT_DOUBLE_EQ(a.fix.epy_m, 2 * 2.4722);
  EXPECT_DOUBLE_EQ(a.fix.epv_m, 2 * 5.7511);
  EXPECT_EQ(a.fix.mode, 3);
  EXPECT_EQ(a.fix.num_satellites, 30);
  EXPECT_EQ(a.quality, 5);
  EXPECT_DOUBLE_EQ(a.vn_mps, -0.00043);
  EXPECT_DOUBLE_EQ(a.ve_mps, -0.00591);
  EXPECT_DOUBLE_EQ(a.vu_mps, -0.00560);
  EXPECT_EQ(file->solutions[1].quality, 1);
  EXPECT_DOUBLE_EQ(file->solutions[1].ratio, 12.5);
  EXPECT_DOUBLE_EQ(file->solutions[1].age_s, 1.0);
  EXPECT_DOUBLE_EQ(file->solutions[2].fix.t_s, 553953.5);
  EXPECT_EQ(file->solutions[2].quality, 2);
  EXPECT_EQ(file->solutions[2].fix.num_satellites, 29);
  std::string all;
  for (const std::string& n : notes) all += n + "\n";
  EXPECT_NE(all.find("Q=1 (fix): 1, Q=2 (float): 1, Q=5 (single): 1"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("skipped 1 solution with Q outside 1..6"),
            std::string::npos)
      << all;
}

TEST(RtklibReaderTest, WeekTowAcrossWeekRolloverAndCrlf) {
  std::vector<GnssFix> fixes;
  ASSERT_TRUE(
      ReadRtklibPos(kFormats + "rtklib_week_tow.pos", &fixes, nullptr).ok());
  ASSERT_EQ(fixes.size(), 3u);
  // Seconds of the header's week 2323, continuing past the rollover.
  EXPECT_DOUBLE_EQ(fixes[0].t_s, 604798.0);
  EXPECT_DOUBLE_EQ(fixes[1].t_s, 604799.0);
  EXPECT_DOUBLE_EQ(fixes[2].t_s, 604800.0);
  EXPECT_DOUBLE_EQ(fixes[2].lat_deg, 35.165319102);
  EXPECT_DOUBLE_EQ(fixes[2].epx_m, 2 * 2.0414);
}

TEST(RtklibReaderTest, UtcAndDegreesMinutesSeconds) {
  StatusOr<RtklibPosFile> file =
      ReadRtklibPosFile(kFormats + "rtklib_utc_dms.pos", nullptr);
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_EQ(file->time_system, RtklibTimeSystem::kUtc);
  EXPECT_EQ(file->reference_week, -1);  // the GPST week does not apply
  ASSERT_EQ(file->solutions.size(), 2u);
  // 2019-04-12T00:39:38Z; gpsd_reader_test has 00:39:56Z = 1555029596.
  EXPECT_DOUBLE_EQ(file->solutions[0].fix.t_s, 1555029578.0);
  EXPECT_NEAR(file->solutions[0].fix.lat_deg,
              -(45 + 52 / 60.0 + 39.2418 / 3600.0), 1e-12);
  EXPECT_NEAR(file->solutions[0].fix.lon_deg, 170 + 30 / 60.0 + 0.4008 / 3600.0,
              1e-12);
  // "-0 30 00": the sign is on the degrees even when they are 0.
  EXPECT_DOUBLE_EQ(file->solutions[1].fix.lat_deg, -0.5);
  EXPECT_DOUBLE_EQ(file->solutions[1].fix.lon_deg, -0.25);
  EXPECT_EQ(file->solutions[1].quality, 4);
}

TEST(RtklibReaderTest, EcefConvertedToLatLonAndEnuSigmas) {
  // Fixture made by an independent Python script from lat 35.165318215,
  // lon 136.881460576, h 40.2116 and ENU sigmas 1.5 / 2.5 / 4.0 m (east-north
  // covariance 0.3 m^2), printed as RTKLIB does (4 decimals).
  StatusOr<RtklibPosFile> file =
      ReadRtklibPosFile(kFormats + "rtklib_ecef.pos", nullptr);
  ASSERT_TRUE(file.ok()) << file.status().message();
  ASSERT_EQ(file->solutions.size(), 1u);
  const RtklibSolution& s = file->solutions[0];
  EXPECT_NEAR(s.fix.lat_deg, 35.165318215, 1e-8);
  EXPECT_NEAR(s.fix.lon_deg, 136.881460576, 1e-8);
  EXPECT_NEAR(s.fix.alt_m, 40.2116, 1e-3);
  EXPECT_NEAR(s.sde_m, 1.5, 2e-3);
  EXPECT_NEAR(s.sdn_m, 2.5, 2e-3);
  EXPECT_NEAR(s.sdu_m, 4.0, 2e-3);
  EXPECT_NEAR(s.fix.epx_m, 3.0, 4e-3);
  EXPECT_DOUBLE_EQ(s.fix.t_s, 553950.0);
}

TEST_F(RtklibTempTest, NoWeekInHeaderGivesSecondsSinceGpsEpoch) {
  std::vector<GnssFix> fixes;
  const std::string header =
      "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  "
      "ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  "
      "ratio\n";
  ASSERT_TRUE(ReadRtklibPos(Write(header + kRow), &fixes, nullptr).ok());
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_DOUBLE_EQ(fixes[0].t_s, 2323.0 * 604800.0 + 553950.0);
}

TEST_F(RtklibTempTest, JstIsShiftedToUtc) {
  std::vector<GnssFix> fixes;
  const std::string header =
      "%  JST                   latitude(deg) longitude(deg)  height(m)   Q  "
      "ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  "
      "ratio\n";
  ASSERT_TRUE(ReadRtklibPos(Write(header + kRow), &fixes, nullptr).ok());
  // 2024-07-20 09:52:30 JST = 00:52:30 UTC = 1721436750.
  EXPECT_DOUBLE_EQ(fixes[0].t_s, 1721436750.0);
}

TEST_F(RtklibTempTest, CommaSeparated) {
  std::vector<GnssFix> fixes;
  std::string row = kRow;
  for (char& c : row) {
    if (c == ' ') c = ',';
  }
  // RTKLIB keeps the space between date and time with sep=",".
  row =
      "2024/07/20 09:52:30.000,35.165318215,136.881460576,40.2116,5,30,"
      "2.4722,2.0416,5.7511,1.1704,-1.5828,-1.9013,0.00,0.0\n";
  ASSERT_TRUE(
      ReadRtklibPos(Write(std::string(kHeader) + row), &fixes, nullptr).ok());
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_DOUBLE_EQ(fixes[0].epy_m, 2 * 2.4722);
}

TEST_F(RtklibTempTest, ErrorsNameFileLineAndField) {
  const std::string h = kHeader;
  std::string bad = kRow;
  bad.replace(bad.find("2.0416"), 6, "2.04x6");
  ExpectError(h + bad, "sol.pos:3: column 'sde': not a number: '2.04x6'");
  std::string nan = kRow;
  nan.replace(nan.find("35.165318215"), 12, "nan");
  ExpectError(h + nan, "sol.pos:3: column 'lat': not a finite number");
  ExpectError(h + "2024/07/20 09:52:30.000 35.1 136.8 40.2 5 30 2.4 2.0\n",
              "sol.pos:3: column 'sdu': missing field (line has 9 fields, "
              "a solution needs 15)");
  std::string q = kRow;
  q.replace(q.find("   5  30"), 8, " 5.5  30");
  ExpectError(h + q, "sol.pos:3: column 'Q': not an integer");
  std::string lat = kRow;
  lat.replace(lat.find("35.165318215"), 12, "95.165318215");
  ExpectError(h + lat, "sol.pos:3: column 'lat': latitude outside [-90, 90]");
  std::string neg = kRow;
  neg.replace(neg.find("2.4722"), 6, "-2.472");
  ExpectError(h + neg, "sol.pos:3: column 'sdn': standard deviation must be");
  ExpectError(h + kRow + kRow,
              "sol.pos:4: column 'date/week': duplicated time");
  std::string earlier = kRow;
  earlier.replace(earlier.find("09:52:30"), 8, "09:52:29");
  ExpectError(h + kRow + earlier,
              "sol.pos:4: column 'date/week': time goes backwards");
  std::string date = kRow;
  date.replace(0, 10, "2024/02/30");
  ExpectError(h + date, "sol.pos:3: column 'date/week': invalid date");
  ExpectError(h, "sol.pos: file has no solutions");
  ExpectError("", "sol.pos: file has no solutions");
  std::string q0 = kRow;
  q0.replace(q0.find("   5  30"), 8, "   0  30");
  ExpectError(h + q0, "no usable solutions (all 1 have Q outside 1..6)");
  ExpectError(
      "%  GPST          e-baseline(m)  n-baseline(m)  u-baseline(m)   Q  ns\n"
      "2323 553950.000 1.0 2.0 3.0 1 10 0.1 0.1 0.1 0 0 0 0 0\n",
      "sol.pos:2: e/n/u-baseline solutions are not supported");
  ExpectError(std::string("\x7f"
                          "ELF\x02\x01\x01\0\0\0\0",
                          12),
              "sol.pos:1: column 'time/tow': missing field");
  std::vector<GnssFix> fixes;
  EXPECT_EQ(
      ReadRtklibPos((dir_ / "missing.pos").string(), &fixes, nullptr).code(),
      StatusCode::kNotFound);
}

// The RTKLIB single-point solution of the ppc-nagoya drive against the
// dataset's gnss.csv, made from the same file by the dataset's own Python
// script (make_pgloc.py, printed with %.3f t, %.9f lat/lon, %.4f alt and
// epx/epy/epv).
TEST(RtklibSharedTest, NagoyaMatchesGnssCsvRowForRow) {
  const std::string dir =
      std::string(PGLOC_SHARED_DIR) + "/datasets/ppc-nagoya";
  const std::string pos = dir + "/rover_1Hz_spp.pos";
  const std::string csv_path = dir + "/pgloc/gnss.csv";
  if (!fs::exists(pos) || !fs::exists(csv_path)) {
    GTEST_SKIP() << "shared ppc-nagoya data not found: " << dir;
  }
  std::vector<std::string> notes;
  StatusOr<RtklibPosFile> file = ReadRtklibPosFile(pos, &notes);
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_EQ(file->clock, "GPS seconds of week 2323");
  ASSERT_EQ(file->solutions.size(), 1107u);

  StatusOr<CsvReader> csv = CsvReader::Open(csv_path);
  ASSERT_TRUE(csv.ok());
  const int t = *csv->RequireColumn("t"), lat = *csv->RequireColumn("lat"),
            lon = *csv->RequireColumn("lon"), alt = *csv->RequireColumn("alt"),
            epx = *csv->RequireColumn("epx"), epy = *csv->RequireColumn("epy"),
            epv = *csv->RequireColumn("epv"), ns = *csv->RequireColumn("ns");
  Status status;
  size_t row = 0;
  double max_dlat = 0, max_depx = 0;
  while (csv->Next(&status)) {
    ASSERT_LT(row, file->solutions.size());
    const GnssFix& f = file->solutions[row].fix;
    SCOPED_TRACE("gnss.csv line " + std::to_string(csv->line()));
    EXPECT_NEAR(f.t_s, *csv->Double(t), 5e-4 + 1e-9);
    EXPECT_NEAR(f.lat_deg, *csv->Double(lat), 5e-10 + 1e-13);
    EXPECT_NEAR(f.lon_deg, *csv->Double(lon), 5e-10 + 1e-13);
    EXPECT_NEAR(f.alt_m, *csv->Double(alt), 5e-5 + 1e-9);
    EXPECT_NEAR(f.epx_m, *csv->Double(epx), 5e-5 + 1e-9);
    EXPECT_NEAR(f.epy_m, *csv->Double(epy), 5e-5 + 1e-9);
    EXPECT_NEAR(f.epv_m, *csv->Double(epv), 5e-5 + 1e-9);
    EXPECT_EQ(f.num_satellites, *csv->Int(ns));
    EXPECT_EQ(f.mode, 3);
    EXPECT_EQ(file->solutions[row].quality, 5);
    max_dlat = std::max(max_dlat, std::fabs(f.lat_deg - *csv->Double(lat)));
    max_depx = std::max(max_depx, std::fabs(f.epx_m - *csv->Double(epx)));
    ++row;
  }
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(row, 1107u);
  // Same decimals in both files: the values agree to the last digit.
  EXPECT_LT(max_dlat, 1e-12);
  EXPECT_LT(max_depx, 1e-12);
  EXPECT_DOUBLE_EQ(file->solutions.front().fix.t_s, 553950.0);
  EXPECT_DOUBLE_EQ(file->solutions.back().fix.t_s, 555090.0);
}

}  // namespace
}  // namespace pgloc
