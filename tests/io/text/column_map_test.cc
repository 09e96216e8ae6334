#include "io/text/column_map.h"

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

const std::string kFormats = std::string(PGLOC_TEST_DATA_DIR) + "/formats/";
constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(ParseColumnMapTest, FieldsColumnsUnits) {
  StatusOr<ColumnMap> map = ParseColumnMap(
      "t=timestamp:ms, speed = vel_kmh:km/h ,yaw_rate=-gyro_z:deg/s");
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->fields.size(), 3u);
  const ColumnBinding t = map->Get("t");
  EXPECT_EQ(t.column, "timestamp");
  EXPECT_EQ(t.unit, Unit::kMillisecond);
  EXPECT_DOUBLE_EQ(t.scale, 1e-3);
  const ColumnBinding v = map->Get("speed");
  EXPECT_EQ(v.column, "vel_kmh");
  EXPECT_DOUBLE_EQ(v.scale, 1.0 / 3.6);
  const ColumnBinding w = map->Get("yaw_rate");
  EXPECT_EQ(w.column, "gyro_z");
  EXPECT_TRUE(w.negate);
  EXPECT_DOUBLE_EQ(w.scale, -kDeg);
  // Unnamed fields default to the pgloc column and unit.
  const ColumnBinding lat = map->Get("lat");
  EXPECT_EQ(lat.column, "lat");
  EXPECT_EQ(lat.unit, Unit::kDegree);
  EXPECT_DOUBLE_EQ(lat.scale, 1.0);
  EXPECT_EQ(FormatColumnMap(*map),
            "speed=vel_kmh:km/h,t=timestamp:ms,yaw_rate=-gyro_z:deg/s");
  // The canonical form reads back to the same map.
  StatusOr<ColumnMap> again = ParseColumnMap(FormatColumnMap(*map));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(FormatColumnMap(*again), FormatColumnMap(*map));
}

TEST(ParseColumnMapTest, EveryUnitScale) {
  struct Case {
    const char* spec;
    const char* field;
    double scale;
  };
  const Case cases[] = {
      {"t=a:s", "t", 1.0},
      {"t=a:us", "t", 1e-6},
      {"t=a:ns", "t", 1e-9},
      {"speed=a:m/s", "speed", 1.0},
      {"speed=a:mph", "speed", 0.44704},
      {"speed=a:kn", "speed", 1852.0 / 3600.0},
      {"yaw_rate=a:rad/s", "yaw_rate", 1.0},
      {"lat=a:rad", "lat", 1.0 / kDeg},
      {"lon=a:deg", "lon", 1.0},
      {"epx=a:mm", "epx", 1e-3},
      {"epy=a:m", "epy", 1.0},
      {"alt=a:cm", "alt", 1e-2},
      {"ns=a", "ns", 1.0},
      {"speed=a", "speed", 1.0},  // default unit
      {"t=col:with:colons:s", "t", 1.0},
  };
  for (const Case& c : cases) {
    StatusOr<ColumnMap> map = ParseColumnMap(c.spec);
    ASSERT_TRUE(map.ok()) << c.spec << ": " << map.status().message();
    EXPECT_NEAR(map->Get(c.field).scale, c.scale, 1e-15 * c.scale) << c.spec;
  }
  EXPECT_EQ(ParseColumnMap("t=col:with:colons:s")->Get("t").column,
            "col:with:colons");
}

TEST(ParseColumnMapTest, BadSpecsAreInvalidArgumentsQuotingTheEntry) {
  struct Case {
    const char* spec;
    const char* message;
  };
  const Case cases[] = {
      {"", "column map is empty"},
      {"  ", "column map is empty"},
      {"t=a,,speed=b", "entry '': empty entry"},
      {"t=a,", "entry '': empty entry"},
      {"timestamp", "entry 'timestamp': expected field=column[:unit]"},
      {"velocity=v",
       "unknown field 'velocity' (CAN: t, speed, yaw_rate; GNSS:"},
      {"t=a,t=b", "entry 't=b': field 't' is mapped twice"},
      {"speed=v:kmh",
       "unknown unit 'kmh' for field 'speed' (expected m/s, "
       "km/h, mph, kn)"},
      {"speed=v:deg/s", "unit 'deg/s' does not fit for field 'speed'"},
      {"yaw_rate=g:deg",
       "unit 'deg' does not fit for field 'yaw_rate' "
       "(expected rad/s, deg/s)"},
      {"t=a:", "entry 't=a:': empty unit after ':'"},
      {"t=:s", "entry 't=:s': empty column name"},
      {"t=", "empty column name"},
      {"t=-", "empty column name"},
      {"ns=sats:m", "field 'ns' takes no unit"},
      {"mode=-fix", "field 'mode' cannot be negated"},
  };
  for (const Case& c : cases) {
    StatusOr<ColumnMap> map = ParseColumnMap(c.spec);
    ASSERT_FALSE(map.ok()) << "accepted: " << c.spec;
    EXPECT_EQ(map.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(map.status().message().find(c.message), std::string::npos)
        << "spec " << c.spec << ": " << map.status().message();
  }
}

TEST(ReadCanCsvMappedTest, ForeignCanLog) {
  StatusOr<ColumnMap> map = ParseColumnMap(
      "t=timestamp:ms,speed=vel_kmh:km/h,yaw_rate=-gyro_z:deg/s");
  ASSERT_TRUE(map.ok());
  StatusOr<std::vector<CanSample>> can =
      ReadCanCsvMapped(kFormats + "can_foreign.csv", *map);
  ASSERT_TRUE(can.ok()) << can.status().message();
  ASSERT_EQ(can->size(), 4u);
  EXPECT_NEAR((*can)[0].t_s, 1721469150.0, 1e-6);
  EXPECT_NEAR((*can)[1].t_s, 1721469150.04, 1e-6);
  EXPECT_DOUBLE_EQ((*can)[0].speed_mps, 0.0);
  EXPECT_DOUBLE_EQ((*can)[1].speed_mps, 10.0);
  EXPECT_DOUBLE_EQ((*can)[2].speed_mps, 20.0);
  EXPECT_NEAR((*can)[3].speed_mps, 1.0, 1e-15);
  // Clockwise-positive gyro negated: -9 deg/s clockwise = +9 deg/s CCW.
  EXPECT_NEAR((*can)[1].yaw_rate_radps, 9 * kDeg, 1e-15);
  EXPECT_NEAR((*can)[2].yaw_rate_radps, -18 * kDeg, 1e-15);
}

TEST(ReadGnssCsvMappedTest, ForeignGnssLog) {
  StatusOr<ColumnMap> map = ParseColumnMap(
      "t=time_us:us,lat=latitude,lon=longitude,epx=h_acc_e:cm,"
      "epy=h_acc_n:cm,alt=height:m,mode=fix,ns=sats");
  ASSERT_TRUE(map.ok());
  std::vector<std::string> notes;
  StatusOr<std::vector<GnssFix>> gnss =
      ReadGnssCsvMapped(kFormats + "gnss_foreign.csv", *map, &notes);
  ASSERT_TRUE(gnss.ok()) << gnss.status().message();
  ASSERT_EQ(gnss->size(), 3u);  // the mode 1 row is not a fix
  const GnssFix& a = (*gnss)[0];
  EXPECT_NEAR(a.t_s, 1721469150.0, 1e-6);
  EXPECT_DOUBLE_EQ(a.lat_deg, 35.165318215);
  EXPECT_DOUBLE_EQ(a.lon_deg, 136.881460576);
  EXPECT_DOUBLE_EQ(a.alt_m, 40.2116);
  EXPECT_NEAR(a.epx_m, 4.0832, 1e-12);
  EXPECT_NEAR(a.epy_m, 4.9444, 1e-12);
  EXPECT_TRUE(std::isnan(a.epv_m));
  EXPECT_EQ(a.mode, 3);
  EXPECT_EQ(a.num_satellites, 30);
  EXPECT_TRUE(std::isnan((*gnss)[1].epx_m));  // empty = not given
  EXPECT_EQ((*gnss)[2].mode, 2);
  EXPECT_NEAR((*gnss)[2].t_s, 1721469153.0, 1e-6);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("skipped 1 rows with mode < 2"), std::string::npos);
}

TEST(ReadGnssCsvMappedTest, PglocGnssCsvWithDefaultMap) {
  // A map that names only t reads a pgloc gnss.csv like the pgloc reader.
  StatusOr<ColumnMap> map = ParseColumnMap("t=t:s");
  ASSERT_TRUE(map.ok());
  StatusOr<std::vector<GnssFix>> gnss = ReadGnssCsvMapped(
      std::string(PGLOC_TEST_DATA_DIR) + "/io/drive_small/gnss.csv", *map);
  ASSERT_TRUE(gnss.ok()) << gnss.status().message();
  EXPECT_FALSE(gnss->empty());
}

class MappedTempTest : public testutil::TempDirTest {
 protected:
  std::string Write(const std::string& contents) {
    return TempDirTest::Write("log.csv", contents);
  }
  void ExpectCanError(const std::string& spec, const std::string& contents,
                      const std::string& what) {
    StatusOr<ColumnMap> map = ParseColumnMap(spec);
    ASSERT_TRUE(map.ok()) << map.status().message();
    StatusOr<std::vector<CanSample>> can =
        ReadCanCsvMapped(Write(contents), *map);
    ASSERT_FALSE(can.ok()) << "accepted: " << contents;
    EXPECT_NE(can.status().message().find(what), std::string::npos)
        << "message: " << can.status().message() << "\nexpected: " << what;
  }
  void ExpectGnssError(const std::string& spec, const std::string& contents,
                       const std::string& what) {
    StatusOr<ColumnMap> map = ParseColumnMap(spec);
    ASSERT_TRUE(map.ok()) << map.status().message();
    StatusOr<std::vector<GnssFix>> g = ReadGnssCsvMapped(Write(contents), *map);
    ASSERT_FALSE(g.ok()) << "accepted: " << contents;
    EXPECT_NE(g.status().message().find(what), std::string::npos)
        << "message: " << g.status().message() << "\nexpected: " << what;
  }
};

TEST_F(MappedTempTest, CanErrorsNameFileLineAndForeignColumn) {
  const std::string spec = "t=ts:ms,speed=v:km/h,yaw_rate=w:deg/s";
  ExpectCanError(spec, "ts,v\n1,2\n",
                 "log.csv:1: column 'w': required column missing from header "
                 "(pgloc field 'yaw_rate')");
  ExpectCanError(spec, "ts,v,w\n1,2,abc\n",
                 "log.csv:2: column 'w': not a number: 'abc'");
  ExpectCanError(spec, "ts,v,w\n1,400,0\n",
                 "log.csv:2: column 'v': speed outside [-20, 100] m/s: '400' "
                 "is 111.111 m/s after conversion from km/h");
  ExpectCanError(spec, "ts,v,w\n1,4,300\n",
                 "log.csv:2: column 'w': yaw rate outside [-5, 5] rad/s: '300' "
                 "is 5.236 rad/s after conversion from deg/s");
  ExpectCanError(spec, "ts,v,w\n10,4,3\n9,4,3\n",
                 "log.csv:3: column 'ts': time goes backwards: '9'");
  ExpectCanError(spec, "# only a comment\nts,v,w\n", "file has no data rows");
  ExpectCanError("t=ts,lat=la", "ts,la\n1,2\n",
                 "field 'lat' is not a CAN field (expected t, speed, "
                 "yaw_rate)");
  // Defaults: t from column "t", yaw_rate from "yaw_rate".
  ExpectCanError("speed=v:km/h", "time,v,yaw_rate\n1,2,3\n",
                 "column 't': required column missing from header (pgloc "
                 "field 't')");
}

TEST_F(MappedTempTest, GnssErrors) {
  const std::string spec = "t=ts,lat=la,lon=lo,epx=ex:cm";
  ExpectGnssError(spec, "ts,la,lo,ex\n1,95,10,100\n",
                  "log.csv:2: column 'la': latitude outside [-90, 90]: '95'");
  ExpectGnssError(spec, "ts,la,lo,ex\n1,45,10,0\n",
                  "log.csv:2: column 'ex': expected error must be > 0");
  ExpectGnssError(spec, "ts,la,lo,ex\n1,45,10,100\n1,45,10,100\n",
                  "log.csv:3: column 'ts': duplicated timestamp '1'");
  ExpectGnssError(spec, "ts,la,lo\n1,45,10\n",
                  "log.csv:1: column 'ex': required column missing from "
                  "header (pgloc field 'epx')");
  ExpectGnssError("t=ts,lat=la:rad,lon=lo", "ts,la,lo\n1,2,10\n",
                  "latitude outside [-90, 90]: '2' is 114.591559026 deg "
                  "after conversion from rad");
  ExpectGnssError("t=ts,speed=v", "ts,v\n1,2\n",
                  "field 'speed' is not a GNSS field");
  ExpectGnssError("t=ts,lat=la,lon=lo,mode=m", "ts,la,lo,m\n1,45,10,1\n",
                  "file has no fixes: all 1 rows have mode < 2");
}

}  // namespace
}  // namespace pgloc
