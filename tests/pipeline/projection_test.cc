// Issue 16, item 1 in the library: a point that cannot be projected in the
// drive's UTM zone is a bad row (LoadDrive, RunDrive, the streamed run),
// never an exception; the zone is the zone of most fixes; CAN that does not
// overlap the GNSS is a DataError; outputs never hold a cut-off number
// (item 6) and name UPS by its EPSG code (item 8).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "geo/utm.h"
#include "pipeline/outputs.h"
#include "pipeline/pipeline.h"
#include "pipeline/stream_run.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

class ProjectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pgloc_projection_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "drive");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Drive() const { return (dir_ / "drive").string(); }
  std::string Path(const std::string& name) const {
    return (dir_ / "drive" / name).string();
  }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(Path(name), std::ios::binary) << text;
  }
  // 60 s east at 10 m/s near Nagoya (zone 53); fix k on gnss.csv line k + 2.
  void WriteDrive(int zero_fix = -1) {
    std::string can = "t,speed,yaw_rate\n", gnss = "t,lat,lon,epx,epy\n",
                rtk = "t,lat,lon\n";
    char buf[128];
    for (int i = 0; i <= 600; ++i) {
      std::snprintf(buf, sizeof(buf), "%.1f,10.0,0.0\n", 1000 + i / 10.0);
      can += buf;
    }
    for (int k = 0; k <= 60; ++k) {
      const double lon =
          136.9 +
          10.0 * k / (6378137.0 * std::cos(35.1 * M_PI / 180.0)) * 180.0 / M_PI;
      if (k == zero_fix) {
        std::snprintf(buf, sizeof(buf), "%d,0,0,3,3\n", 1000 + k);
      } else {
        std::snprintf(buf, sizeof(buf), "%d,35.1,%.9f,3,3\n", 1000 + k, lon);
      }
      gnss += buf;
      std::snprintf(buf, sizeof(buf), "%d,35.1,%.9f\n", 1000 + k, lon);
      rtk += buf;
    }
    Write("can.csv", can);
    Write("gnss.csv", gnss);
    Write("rtk.csv", rtk);
  }

  fs::path dir_;
};

std::string ZeroFixMessage(const std::string& gnss_csv) {
  return gnss_csv +
         ":12: column 'lat/lon': fix at t = 1010 s, (0, 0), cannot be "
         "projected in the drive's UTM zone 53N (the zone of most of its "
         "fixes): Latitude 0, longitude 0 out of legal range for UTM zone 53";
}

TEST_F(ProjectionTest, AFixAtTheOriginIsABadRowInLoadDrive) {
  WriteDrive(10);
  auto stop = LoadDrive(Drive(), LoadOptions());
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().code(), StatusCode::kDataError);
  // LoadDrive ends a stop that skipping would mend with the flag to use.
  EXPECT_EQ(stop.status().message(),
            ZeroFixMessage(Path("gnss.csv")) +
                " (use --bad_rows=skip to skip such rows)");

  LoadOptions skip;
  skip.bad_rows.skip = true;
  auto d = LoadDrive(Drive(), skip);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->gnss.size(), 60u);
  ASSERT_EQ(d->skipped.count, 1);
  EXPECT_EQ(d->skipped.listed[0], ZeroFixMessage(Path("gnss.csv")));
  EXPECT_EQ(d->notes.back(),
            Path("gnss.csv") +
                ": skipped 1 fix that cannot be projected in UTM zone 53N "
                "(bad_rows=skip)");
  auto r = RunDrive(*d, RunOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->zone.zone, 53);
  EXPECT_EQ(r->accepted + r->rejected, 60);
}

TEST_F(ProjectionTest, RunDriveOnADriveBuiltInCodeReturnsTheErrorNotAnAbort) {
  WriteDrive();
  auto d = LoadDrive(Drive(), LoadOptions());
  ASSERT_TRUE(d.ok()) << d.status().message();
  d->gnss[10].lat_deg = d->gnss[10].lon_deg = 0.0;  // after LoadDrive's check
  for (BackEnd mode : {BackEnd::kGlobal, BackEnd::kHopping, BackEnd::kEkf}) {
    RunOptions o;
    o.mode = mode;
    auto r = RunDrive(*d, o);
    ASSERT_FALSE(r.ok()) << BackEndName(mode);
    EXPECT_EQ(r.status().message(), ZeroFixMessage(Path("gnss.csv")))
        << BackEndName(mode);
  }
}

// MakeFixRecord's error says where the zone came from: with dataset.yaml's
// utm_zone it points at that, not at a vote of the fixes that never ran.
TEST_F(ProjectionTest, RunDriveNamesAForcedZoneInTheErrorOfADriveBuiltInCode) {
  WriteDrive();
  Write("dataset.yaml", "utm_zone: \"53S\"\n");
  auto d = LoadDrive(Drive(), LoadOptions());
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_TRUE(d->utm_zone.has_value());
  d->gnss[10].lat_deg = d->gnss[10].lon_deg = 0.0;  // after LoadDrive's check
  auto r = RunDrive(*d, RunOptions());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            Path("gnss.csv") +
                ":12: column 'lat/lon': fix at t = 1010 s, (0, 0), cannot be "
                "projected in the drive's UTM zone 53N (utm_zone of "
                "dataset.yaml: check that it fits the data): Latitude 0, "
                "longitude 0 out of legal range for UTM zone 53");
}

TEST_F(ProjectionTest, TheZoneIsTheZoneOfMostFixesNotTheFirst) {
  WriteDrive(0);  // the first fix is the glitch: zone 31 by the old rule
  LoadOptions skip;
  skip.bad_rows.skip = true;
  auto d = LoadDrive(Drive(), skip);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->skipped.count, 1);
  auto zone = DriveZone(*d);
  ASSERT_TRUE(zone.ok());
  EXPECT_EQ(zone->zone, 53);
  // A forced zone wins, and every fix then fails in it.
  Write("dataset.yaml", "utm_zone: \"32U\"\n");
  auto forced = LoadDrive(Drive(), skip);
  ASSERT_FALSE(forced.ok());
  EXPECT_EQ(forced.status().message(),
            Path("gnss.csv") +
                ": no fix can be projected in the drive's UTM zone 32N: all 61 "
                "are too far from it (check utm_zone in dataset.yaml)");
}

TEST_F(ProjectionTest, TheStreamedRunSkipsTheSameRowsAndLeavesNoTempFile) {
  WriteDrive(10);
  LoadOptions skip;
  skip.bad_rows.skip = true;
  RunOptions o;
  o.mode = BackEnd::kHopping;
  auto d = LoadDrive(Drive(), skip);
  ASSERT_TRUE(d.ok()) << d.status().message();
  auto batch = RunDrive(*d, o);
  ASSERT_TRUE(batch.ok()) << batch.status().message();
  const std::string out = (dir_ / "out").string();
  auto streamed = StreamHoppingRun(Drive(), skip, o, out);
  ASSERT_TRUE(streamed.ok()) << streamed.status().message();
  EXPECT_EQ(streamed->warnings, batch->warnings);
  EXPECT_EQ(streamed->accepted, batch->accepted);
  EXPECT_EQ(streamed->fused.metrics.n, batch->fused.metrics.n);

  // The default policy: the same message, and no file left behind.
  const std::string out2 = (dir_ / "out2").string();
  auto stop = StreamHoppingRun(Drive(), LoadOptions(), o, out2);
  ASSERT_FALSE(stop.ok());
  // The stop ends with the flag that lets the run go on, as LoadDrive's.
  EXPECT_EQ(stop.status().message(),
            ZeroFixMessage(Path("gnss.csv")) +
                " (use --bad_rows=skip to skip such rows)");
  for (const auto& e : fs::directory_iterator(out2))
    ADD_FAILURE() << "left behind: " << e.path();
}

TEST_F(ProjectionTest, CanThatDoesNotOverlapTheGnssIsADataError) {
  WriteDrive();
  std::string can = "t,speed,yaw_rate\n";
  for (int i = 0; i <= 600; ++i)
    can += std::to_string(5000 + i / 10.0) + ",10,0\n";
  Write("can.csv", can);
  const std::string want =
      Drive() + ": CAN covers t = 5000 .. 5060 s and the GNSS (" +
      Path("gnss.csv") +
      ") t = 1000 .. 1060 s: no GNSS fix lies inside the CAN coverage, so the "
      "drive cannot be placed (do both files use the same clock?)";
  auto d = LoadDrive(Drive(), LoadOptions());
  ASSERT_TRUE(d.ok()) << d.status().message();
  auto r = RunDrive(*d, RunOptions());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataError);
  EXPECT_EQ(r.status().message(), want);
  RunOptions o;
  o.mode = BackEnd::kHopping;
  const std::string out = (dir_ / "out").string();
  auto s = StreamHoppingRun(Drive(), LoadOptions(), o, out);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message(), want);
  for (const auto& e : fs::directory_iterator(out))
    ADD_FAILURE() << "left behind: " << e.path();
}

TEST_F(ProjectionTest, AWildRowOfATruthFileIsABadRow) {
  WriteDrive();
  // --truth through the column map: line 4 is 3,894 km south.
  Write("truth.csv",
        "t,lat,lon\n1000,35.1,136.9\n1001,35.1,136.9001\n1002,0.08,136.9\n"
        "1003,35.1,136.9003\n");
  LoadOptions o;
  o.truth_file = Path("truth.csv");
  auto stop = LoadDrive(Drive(), o);
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().message(),
            Path("truth.csv") +
                ":4: column 'lat/lon': position jumps 3894.05 km in 1 s from "
                "the row at line 3 and the next row (line 5) is back: a wild "
                "truth row (use --bad_rows=skip to skip such rows)");
  o.bad_rows.skip = true;
  auto d = LoadDrive(Drive(), o);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->truth.size(), 3u);
  ASSERT_EQ(d->skipped.count, 1);
  EXPECT_EQ(d->skipped.listed[0] + " (use --bad_rows=skip to skip such rows)",
            stop.status().message());
}

TEST(OutputsFormatTest, NumbersAreNeverCutOffAndUpsIsNamedRight) {
  const UtmProjector utm({53, true});
  // t = 1e308 written in full (309 digits before the point).
  const std::string row =
      PoseCsvRow(1e308, Pose2(500000.0, 3885000.0, 0.0), utm);
  const std::string t = row.substr(0, row.find(','));
  EXPECT_EQ(t.size(), 313u);
  EXPECT_EQ(std::strtod(t.c_str(), nullptr), 1e308);
  // A pose outside the zone's range has no lat/lon: empty fields.
  EXPECT_EQ(PoseCsvRow(1.0, Pose2(-3e6, 0.0, 0.5), utm),
            "1.000,,,-3000000.000,0.000,0.500000\n");
  EXPECT_NE(PosesCsvHeader(UtmZone{0, true}, "x")
                .find("UTM zone UPS-N "
                      "(EPSG:32661)"),
            std::string::npos);
  EXPECT_NE(PosesCsvHeader(UtmZone{0, false}, "x").find("(EPSG:32761)"),
            std::string::npos);
}

}  // namespace
}  // namespace pgloc
