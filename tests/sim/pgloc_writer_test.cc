#include "io/drive/pgloc_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/drive/pgloc_reader.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// A minimal CSV parse: comment lines, header, rows of raw fields.
struct Csv {
  std::vector<std::string> comments;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Csv ParseCsv(const fs::path& path) {
  Csv csv;
  std::istringstream in(testutil::ReadFile(path));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') {
      csv.comments.push_back(line);
    } else if (csv.header.empty()) {
      csv.header = Split(line);
    } else {
      csv.rows.push_back(Split(line));
    }
  }
  return csv;
}

double Num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

class PglocWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("pgloc_writer_test_" + std::to_string(::getpid()) + "_" +
            info->name()) /
           "drive";
    fs::remove_all(dir_.parent_path());
  }
  void TearDown() override { fs::remove_all(dir_.parent_path()); }

  static Drive SmallDrive() {
    Drive d;
    d.name = "small: test #1";
    d.utm_zone = "31U";
    d.notes = {"first note", "second\nnote"};
    d.can = {{100.0, 0.0, -0.0},
             {100.04, 12.3456, 0.0123456789},
             {100.08, 12.35, -1e-9}};
    GnssFix a;
    a.t_s = 100.0;
    a.lat_deg = 51.4412345678;
    a.lon_deg = 5.4712345678;
    a.alt_m = 65.4321;
    a.epx_m = 1.5;
    a.epy_m = 1.75;
    a.epv_m = 3.0;
    a.mode = 3;
    a.num_satellites = 17;
    GnssFix b;  // 2D fix, nothing optional given
    b.t_s = 101.0;
    b.lat_deg = -33.5;
    b.lon_deg = -70.25;
    b.mode = 2;
    d.gnss = {a, b};
    d.truth = {{100.0, 51.44, 5.47, 65.0}, {101.0, 51.4401, 5.4701, kNaN}};
    return d;
  }

  fs::path dir_;
};

TEST_F(PglocWriterTest, WritesTheSpecColumnsAndEmptyFieldsForNaN) {
  ASSERT_TRUE(
      WritePglocDrive(SmallDrive(), dir_.string(), "line one\n\nline three")
          .ok());
  const Csv can = ParseCsv(dir_ / "can.csv");
  EXPECT_EQ(can.comments,
            (std::vector<std::string>{"# line one", "#", "# line three"}));
  EXPECT_EQ(can.header, (std::vector<std::string>{"t", "speed", "yaw_rate"}));
  ASSERT_EQ(can.rows.size(), 3u);
  EXPECT_EQ(can.rows[0],
            (std::vector<std::string>{"100.0000", "0.0000", "0.0000000"}));
  EXPECT_EQ(can.rows[1],
            (std::vector<std::string>{"100.0400", "12.3456", "0.0123457"}));
  EXPECT_EQ(can.rows[2][2], "0.0000000");  // no "-0"

  const Csv gnss = ParseCsv(dir_ / "gnss.csv");
  EXPECT_EQ(gnss.header,
            (std::vector<std::string>{"t", "lat", "lon", "alt", "epx", "epy",
                                      "epv", "mode", "ns"}));
  ASSERT_EQ(gnss.rows.size(), 2u);
  EXPECT_EQ(gnss.rows[0], (std::vector<std::string>{
                              "100.0000", "51.4412345678", "5.4712345678",
                              "65.432", "1.500", "1.750", "3.000", "3", "17"}));
  EXPECT_EQ(gnss.rows[1], (std::vector<std::string>{
                              "101.0000", "-33.5000000000", "-70.2500000000",
                              "", "", "", "", "2", ""}));
  const Csv rtk = ParseCsv(dir_ / "rtk.csv");
  EXPECT_EQ(rtk.header, (std::vector<std::string>{"t", "lat", "lon", "alt"}));
  ASSERT_EQ(rtk.rows.size(), 2u);
  EXPECT_EQ(rtk.rows[1], (std::vector<std::string>{"101.0000", "51.4401000000",
                                                   "5.4701000000", ""}));

  const std::string yaml = testutil::ReadFile(dir_ / "dataset.yaml");
  EXPECT_NE(yaml.find("name: 'small: test #1'\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("utm_zone: \"31U\"\n"), std::string::npos);
  EXPECT_NE(yaml.find("notes: >\n  first note\n\n  second note\n"),
            std::string::npos)
      << yaml;
  EXPECT_EQ(yaml.find("environment:"), std::string::npos);
  EXPECT_EQ(yaml.rfind("# line one\n", 0), 0u);
}

TEST_F(PglocWriterTest, DatasetInfoFieldsAreWritten) {
  PglocDatasetInfo info;
  info.environment = "Highway, Underpass";
  info.clock = "seconds since start";
  info.licence = "CC0-1.0";
  Drive d = SmallDrive();
  d.utm_zone.reset();
  d.notes.clear();
  ASSERT_TRUE(WritePglocDrive(d, dir_.string(), "", info).ok());
  const std::string yaml = testutil::ReadFile(dir_ / "dataset.yaml");
  EXPECT_EQ(yaml,
            "name: 'small: test #1'\n"
            "environment: Highway, Underpass\n"
            "clock: seconds since start\n"
            "licence: CC0-1.0\n");
  EXPECT_EQ(ParseCsv(dir_ / "can.csv").comments.size(), 0u);
}

TEST_F(PglocWriterTest, RefusesRowsTheReaderWouldRejectAndWritesNothing) {
  Drive d = SmallDrive();
  std::swap(d.can[0], d.can[1]);
  Status st = WritePglocDrive(d, dir_.string(), "");
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("can.csv"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_));
  d = SmallDrive();
  d.gnss[1].lat_deg = kNaN;
  st = WritePglocDrive(d, dir_.string(), "");
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("gnss.csv: row 1"), std::string::npos);
  d = SmallDrive();
  d.can[2].speed_mps = INFINITY;
  EXPECT_FALSE(WritePglocDrive(d, dir_.string(), "").ok());
  EXPECT_FALSE(fs::exists(dir_));
}

TEST_F(PglocWriterTest, WithoutTruthNoStaleRtkFileRemains) {
  ASSERT_TRUE(WritePglocDrive(SmallDrive(), dir_.string(), "").ok());
  ASSERT_TRUE(fs::exists(dir_ / "rtk.csv"));
  Drive d = SmallDrive();
  d.truth.clear();
  ASSERT_TRUE(WritePglocDrive(d, dir_.string(), "").ok());
  EXPECT_FALSE(fs::exists(dir_ / "rtk.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "can.csv"));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos);
  }
}

TEST_F(PglocWriterTest, SimulatedDriveRoundTripsThroughTheText) {
  DriveProfile p = ShortSuite()[0];  // highway with underpasses
  for (auto& l : p.legs) l.duration_s *= 0.5;
  StatusOr<Drive> sim = SimulateDrive(p, SimOptions(), 3);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  const Drive& d = *sim;
  ASSERT_TRUE(WritePglocDrive(d, dir_.string(), "simulated").ok());

  // Parsed by hand, to the writer's stated resolution.
  const Csv can = ParseCsv(dir_ / "can.csv");
  ASSERT_EQ(can.rows.size(), d.can.size());
  for (size_t i = 0; i < d.can.size(); ++i) {
    ASSERT_NEAR(Num(can.rows[i][0]), d.can[i].t_s, 5e-5);
    ASSERT_NEAR(Num(can.rows[i][1]), d.can[i].speed_mps, 5e-5);
    ASSERT_NEAR(Num(can.rows[i][2]), d.can[i].yaw_rate_radps, 5e-8);
    // Quantised signals are written exactly.
    ASSERT_EQ(Num(can.rows[i][1]), d.can[i].speed_mps) << i;
  }
  const Csv gnss = ParseCsv(dir_ / "gnss.csv");
  ASSERT_EQ(gnss.rows.size(), d.gnss.size());
  for (size_t i = 0; i < d.gnss.size(); ++i) {
    const auto& r = gnss.rows[i];
    ASSERT_EQ(r.size(), 9u);
    ASSERT_NEAR(Num(r[0]), d.gnss[i].t_s, 5e-5);
    ASSERT_NEAR(Num(r[1]), d.gnss[i].lat_deg, 5.1e-11);
    ASSERT_NEAR(Num(r[2]), d.gnss[i].lon_deg, 5.1e-11);
    ASSERT_NEAR(Num(r[4]), d.gnss[i].epx_m, 5e-4);
    ASSERT_EQ(std::atoi(r[7].c_str()), d.gnss[i].mode);
    ASSERT_EQ(std::atoi(r[8].c_str()), d.gnss[i].num_satellites);
    ASSERT_EQ(r[3].empty(), std::isnan(d.gnss[i].alt_m));
  }
  const Csv rtk = ParseCsv(dir_ / "rtk.csv");
  ASSERT_EQ(rtk.rows.size(), d.truth.size());
  for (size_t i = 0; i < d.truth.size(); ++i) {
    ASSERT_NEAR(Num(rtk.rows[i][1]), d.truth[i].lat_deg, 5.1e-11);
    ASSERT_NEAR(Num(rtk.rows[i][2]), d.truth[i].lon_deg, 5.1e-11);
  }

  // And through the project's reader.
  StatusOr<Drive> back = ReadPglocDrive(dir_.string(), PglocReadOptions());
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->name, d.name);
  ASSERT_TRUE(back->utm_zone.has_value());
  EXPECT_EQ(*back->utm_zone, *d.utm_zone);
  ASSERT_EQ(back->can.size(), d.can.size());
  ASSERT_EQ(back->gnss.size(), d.gnss.size());
  ASSERT_EQ(back->truth.size(), d.truth.size());
  for (size_t i = 0; i < d.gnss.size(); ++i) {
    ASSERT_NEAR(back->gnss[i].lat_deg, d.gnss[i].lat_deg, 5.1e-11);
    ASSERT_EQ(back->gnss[i].mode, d.gnss[i].mode);
    ASSERT_EQ(std::isnan(back->gnss[i].epv_m), std::isnan(d.gnss[i].epv_m));
  }
  for (size_t i = 0; i < d.can.size(); ++i) {
    ASSERT_EQ(back->can[i].speed_mps, d.can[i].speed_mps);
    ASSERT_NEAR(back->can[i].yaw_rate_radps, d.can[i].yaw_rate_radps, 5e-8);
  }
}

}  // namespace
}  // namespace pgloc
