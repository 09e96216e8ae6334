#include "io/gnss/gpsd_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "support/shared_data.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

using testutil::Bytes;

class GpsdReaderTest : public testutil::TempDirTest {
 protected:
  std::string Write(const std::string& contents) {
    return TempDirTest::Write("gnss.json", contents);
  }
};

// A TPV line with the given extra members.
std::string Tpv(const std::string& members) {
  return "{\"class\":\"TPV\",\"device\":\"/dev/ttyACM0\"," + members + "}\n";
}

TEST(ParseIso8601UtcTest, ConvertsExactly) {
  double t = 0.0;
  std::string reason;
  ASSERT_TRUE(ParseIso8601Utc("1970-01-01T00:00:00Z", &t, &reason));
  EXPECT_EQ(t, 0.0);
  // `date -u -d 2005-06-08T10:34:48Z +%s` = 1118226888.
  ASSERT_TRUE(ParseIso8601Utc("2005-06-08T10:34:48.283Z", &t, &reason));
  EXPECT_DOUBLE_EQ(t, 1118226888.283);
  EXPECT_NEAR(t - 1118226888.0, 0.283, 1e-6);
  ASSERT_TRUE(ParseIso8601Utc("2020-02-29T00:00:00.000Z", &t, &reason));
  EXPECT_EQ(t, 1582934400.0);
  ASSERT_TRUE(ParseIso8601Utc("2100-03-01T00:00:00Z", &t, &reason));
  EXPECT_EQ(t, 4107542400.0);  // 2100 is not a leap year
  ASSERT_TRUE(ParseIso8601Utc("1969-12-31T23:59:59.5Z", &t, &reason));
  EXPECT_EQ(t, -0.5);
  ASSERT_TRUE(ParseIso8601Utc("1900-01-01T00:00:00Z", &t, &reason));
  EXPECT_EQ(t, -2208988800.0);
  ASSERT_TRUE(ParseIso8601Utc("2019-04-12T00:39:56.000Z", &t, &reason));
  EXPECT_EQ(t, 1555029596.0);
}

TEST(ParseIso8601UtcTest, RejectsOtherFormats) {
  double t = 0.0;
  std::string reason;
  for (const char* bad :
       {"10:34:48.283", "2005-06-08", "2005-06-08T10:34:48",
        "2005-06-08 10:34:48Z", "2005-06-08T10:34:48+00:00",
        "2005-06-08T10:34:48.Z", "2005-13-08T10:34:48Z", "2019-02-29T00:00:00Z",
        "2005-06-08T24:00:00Z", "2005-06-08T10:60:00Z", "2005-06-08T10:34:48ZZ",
        ""}) {
    EXPECT_FALSE(ParseIso8601Utc(bad, &t, &reason)) << bad;
    EXPECT_FALSE(reason.empty());
  }
  EXPECT_FALSE(ParseIso8601Utc("10:34:48", &t, &reason));
  EXPECT_EQ(reason,
            "not an ISO 8601 UTC time YYYY-MM-DDTHH:MM:SS[.s]Z: '10:34:48'");
}

TEST(GpsdReaderFixtureTest, ReadsSmallLogWithExactValues) {
  // gpsd_small.json: VERSION/DEVICES/WATCH/SKY/GST objects (ignored, with
  // nested arrays and objects and braces inside strings), a mode-1 TPV, a
  // TPV without time, an NMEA line, a blank line, an epoch reported by two
  // TPVs (merged), and a last TPV with leading/trailing spaces.
  const std::string path =
      std::string(PGLOC_TEST_DATA_DIR) + "/io/gpsd_small.json";
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 2u);
  // 2023-01-01T00:00:01.500Z; fields merged from lines 8 and 10.
  EXPECT_DOUBLE_EQ(fixes[0].t_s, 1672531201.5);
  EXPECT_EQ(fixes[0].mode, 3);
  EXPECT_DOUBLE_EQ(fixes[0].lat_deg, 52.520010);
  EXPECT_DOUBLE_EQ(fixes[0].lon_deg, 13.404950);
  EXPECT_DOUBLE_EQ(fixes[0].alt_m, 35.5);  // altMSL when alt is absent
  EXPECT_DOUBLE_EQ(fixes[0].epx_m, 12.5);  // from the first report
  EXPECT_DOUBLE_EQ(fixes[0].epy_m, 9.75);
  EXPECT_DOUBLE_EQ(fixes[0].epv_m, 20.0);
  EXPECT_DOUBLE_EQ(fixes[1].t_s, 1672531202.0);
  EXPECT_DOUBLE_EQ(fixes[1].lat_deg, -0.5);
  EXPECT_DOUBLE_EQ(fixes[1].lon_deg, -179.25);
  EXPECT_DOUBLE_EQ(fixes[1].alt_m, -12.0);  // alt preferred over altMSL
  EXPECT_DOUBLE_EQ(fixes[1].epx_m, 1.5);
  EXPECT_DOUBLE_EQ(fixes[1].epy_m, 2.5);
  EXPECT_DOUBLE_EQ(fixes[1].epv_m, 3.5);
  ASSERT_EQ(notes.size(), 4u);
  EXPECT_EQ(notes[0],
            path + ": skipped 1 NMEA/AIS line echoed into the JSON log");
  EXPECT_EQ(
      notes[1],
      path + ": skipped 1 TPV report without a fix (mode < 2 or no lat/lon)");
  EXPECT_EQ(notes[2],
            path + ": skipped 1 TPV fix without time (gpsd had no date yet)");
  EXPECT_EQ(notes[3], path +
                          ": merged 3 TPV reports into 2 fixes (gpsd reports "
                          "each epoch incrementally with the same time)");
}

TEST_F(GpsdReaderTest, AltHaeIsTheLastResortAndNotesMayBeNull) {
  const std::string path = Write(
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:00Z\",\"lat\":1,\"lon\":2,"
          "\"altHAE\":7.5") +
      Tpv("\"mode\":2,\"time\":1672531201.25,\"lat\":1,\"lon\":2"));
  std::vector<GnssFix> fixes = {GnssFix()};  // replaced, not appended
  const Status status = ReadGpsdJson(path, &fixes, nullptr);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_DOUBLE_EQ(fixes[0].alt_m, 7.5);
  EXPECT_TRUE(std::isnan(fixes[0].epx_m));
  EXPECT_TRUE(std::isnan(fixes[0].epy_m));
  EXPECT_DOUBLE_EQ(fixes[1].t_s, 1672531201.25);  // numeric time, old gpsd
  EXPECT_EQ(fixes[1].mode, 2);
  EXPECT_TRUE(std::isnan(fixes[1].alt_m));
}

std::string Joined(const std::vector<std::string>& notes) {
  std::string all;
  for (const auto& n : notes) all += n + "\n";
  return all;
}

TEST_F(GpsdReaderTest, ZeroErrorIsNotGivenAndCounted) {
  // A real u-blox log through gpsd: "epy":0.000 where gpsd has no estimate.
  const std::string path = Write(
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:01Z\",\"lat\":1,\"lon\":2,"
          "\"epx\":3.5,\"epy\":0.000") +
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\",\"lat\":1,\"lon\":2,"
          "\"epx\":0,\"epy\":0.000,\"epv\":0.0") +
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:03Z\",\"lat\":1,\"lon\":2,"
          "\"epx\":3,\"epy\":4"));
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 3u);
  EXPECT_DOUBLE_EQ(fixes[0].epx_m, 3.5);
  EXPECT_TRUE(std::isnan(fixes[0].epy_m));
  EXPECT_TRUE(std::isnan(fixes[1].epx_m));
  EXPECT_TRUE(std::isnan(fixes[1].epv_m));
  EXPECT_DOUBLE_EQ(fixes[2].epy_m, 4.0);
  EXPECT_NE(
      Joined(notes).find(path + ": receiver quirk (zero error): 2 x TPV with "
                                "epx/epy/epv 0 (gpsd: no estimate) read as not "
                                "given, lines 1, 2"),
      std::string::npos)
      << Joined(notes);
}

TEST_F(GpsdReaderTest, StepBackAndDuplicatedEpochAreQuirks) {
  auto at = [](const std::string& time) {
    return Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:" + time +
               "Z\",\"lat\":1,\"lon\":2");
  };
  const std::string path = Write(at("01") + at("02") + at("01.700") + at("03") +
                                 at("02") + at("04"));
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 4u);
  EXPECT_DOUBLE_EQ(fixes[3].t_s - fixes[0].t_s, 3.0);
  const std::string all = Joined(notes);
  EXPECT_NE(all.find(": receiver quirk (step back): 1 x TPV stamped up to 1 s "
                     "before the previous epoch dropped, line 3"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find(": receiver quirk (duplicated epoch): 1 x TPV with the "
                     "time of an earlier epoch dropped, line 5"),
            std::string::npos)
      << all;
}

TEST_F(GpsdReaderTest, HdopFromSkyOfTheSameEpoch) {
  const std::string path = Write(
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:01Z\",\"lat\":1,\"lon\":2") +
      "{\"class\":\"SKY\",\"hdop\":2.5,\"satellites\":[{\"PRN\":1}]}\n" +
      // A SKY stamped with the next epoch's time, before its TPV.
      "{\"class\":\"SKY\",\"time\":\"2023-01-01T00:00:02Z\",\"hdop\":21}\n" +
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\",\"lat\":1,\"lon\":2") +
      Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:03Z\",\"lat\":1,\"lon\":2") +
      "{\"class\":\"SKY\",\"hdop\":99.99}\n");
  std::vector<GnssFix> fixes;
  const Status status = ReadGpsdJson(path, &fixes, nullptr);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 3u);
  EXPECT_DOUBLE_EQ(fixes[0].hdop, 2.5);
  EXPECT_DOUBLE_EQ(fixes[1].hdop, 21.0);
  EXPECT_TRUE(std::isnan(fixes[2].hdop));  // 99.99 = no solution
}

TEST_F(GpsdReaderTest, BomAndCrlfReadFine) {
  const std::string path = Write(
      "\xEF\xBB\xBF{\"class\":\"VERSION\"}\r\n"
      "{\"class\":\"TPV\",\"mode\":3,\"time\":\"2023-01-01T00:00:00Z\","
      "\"lat\":1.5,\"lon\":2.5,\"epx\":3}\r\n\r\n");
  std::vector<GnssFix> fixes;
  const Status status = ReadGpsdJson(path, &fixes, nullptr);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_DOUBLE_EQ(fixes[0].lat_deg, 1.5);
  EXPECT_DOUBLE_EQ(fixes[0].epx_m, 3.0);
}

struct BadLog {
  const char* name;
  std::string contents;
  std::string expected;  // after "<path>:"
};

void PrintTo(const BadLog& c, std::ostream* os) { *os << c.name; }

class GpsdReaderBadLogTest : public GpsdReaderTest,
                             public ::testing::WithParamInterface<BadLog> {};

TEST_P(GpsdReaderBadLogTest, FailsWithLocatedMessage) {
  const BadLog& c = GetParam();
  const std::string path = Write(c.contents);
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kDataError);
  const std::string& message = status.message();
  EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
  EXPECT_NE(message.find(c.expected), std::string::npos)
      << "message: " << message << "\nexpected: " << c.expected;
  for (char ch : message) {
    EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << "unprintable byte in " << message;
  }
}

const std::string kGood =
    Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:01Z\",\"lat\":1,\"lon\":2");

INSTANTIATE_TEST_SUITE_P(
    Cases, GpsdReaderBadLogTest,
    ::testing::Values(
        BadLog{"Empty", "", ": file has no usable TPV fixes (0 TPV reports"},
        BadLog{"OnlyNoFix",
               "{\"class\":\"VERSION\"}\n" + Tpv("\"mode\":1") +
                   Tpv("\"mode\":3,\"lat\":1,\"lon\":2"),
               ": file has no usable TPV fixes (2 TPV reports, 1 without a "
               "fix, 1 without time)"},
        BadLog{"Truncated", kGood + "{\"class\":\"TPV\",\"mode\":3,\"lat\":1",
               ":2: malformed JSON at byte 32: expected '}' (line ends early)"},
        BadLog{"MissingColon", kGood + "{\"class\" \"TPV\"}\n",
               ":2: malformed JSON at byte 10: expected ':', found '\"'"},
        BadLog{"BadNumber", kGood + "{\"class\":\"TPV\",\"lat\":1.}\n",
               ":2: malformed JSON at byte 24: bad number"},
        BadLog{"NaNLiteral", kGood + "{\"class\":\"TPV\",\"lat\":NaN}\n",
               ":2: malformed JSON at byte 22: expected a value, found 'N'"},
        BadLog{"TrailingData", kGood + "{\"class\":\"TPV\"} x\n",
               ":2: malformed JSON at byte 17: unexpected data after the "
               "object"},
        BadLog{"UnterminatedNested",
               kGood + "{\"class\":\"SKY\",\"satellites\":[{\"PRN\":1}}\n",
               ":2: malformed JSON at byte 39: expected ']', found '}'"},
        BadLog{"NotJson", kGood + "hello world\n",
               ":2: not a JSON object (expected '{'), line starts with "
               "'hello world'"},
        BadLog{"NoClass", kGood + "{\"mode\":3}\n",
               ":2: column 'class': object without a \"class\" string"},
        BadLog{"BinaryGarbage",
               kGood + Bytes("{\"class\":\"TPV\",\x00\xff\x01}\n"),
               ":2: malformed JSON at byte 16: expected a member name in "
               "quotes, found '\\x00'"},
        BadLog{"BinaryLine", kGood + Bytes("\x89PNG\r\n\x1a\n\x00\x00"),
               ":2: not a JSON object (expected '{'), line starts with "
               "'\\x89PNG'"},
        BadLog{"LatNotNumber",
               kGood + Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\","
                           "\"lat\":\"abc\",\"lon\":2"),
               ":2: column 'lat': expected a number"},
        BadLog{"NumberOverflow",
               kGood + Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\","
                           "\"lat\":1,\"lon\":2,\"epx\":1e999"),
               ":2: column 'epx': not a finite number: '1e999'"},
        BadLog{"LatTooLarge",
               kGood + Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\","
                           "\"lat\":-90.5,\"lon\":2"),
               ":2: column 'lat': latitude outside [-90, 90]: '-90.5'"},
        BadLog{"LonTooLarge",
               kGood + Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\","
                           "\"lat\":1,\"lon\":180.5"),
               ":2: column 'lon': longitude outside [-180, 180]"},
        BadLog{"NegativeEpy",
               kGood + Tpv("\"mode\":3,\"time\":\"2023-01-01T00:00:02Z\","
                           "\"lat\":1,\"lon\":2,\"epy\":-2.5"),
               ":2: column 'epy': expected error must be > 0, got '-2.5'"},
        BadLog{"BadMode", Tpv("\"mode\":2.5,\"lat\":1,\"lon\":2"),
               ":1: column 'mode': gpsd mode must be 0, 1, 2 or 3, got '2.5'"},
        BadLog{"BadTime",
               kGood + Tpv("\"mode\":3,\"time\":\"00:00:02\",\"lat\":1,"
                           "\"lon\":2"),
               ":2: column 'time': not an ISO 8601 UTC time"},
        BadLog{"TimeNotString",
               kGood + Tpv("\"mode\":3,\"time\":[1],\"lat\":1,\"lon\":2"),
               ":2: column 'time': expected an ISO 8601 string"},
        BadLog{"TimeBackwards",
               "{\"class\":\"VERSION\"}\n" + kGood +
                   Tpv("\"mode\":3,\"time\":\"2022-12-31T23:59:59.999Z\","
                       "\"lat\":1,\"lon\":2"),
               ":3: column 'time': time goes backwards: "
               "'2022-12-31T23:59:59.999Z' is before the fix at line 2"},
        // 63 nested arrays are fine (64 levels with the object), the 64th
        // '[' (byte 19 + 64) is refused.
        BadLog{"TooDeep",
               kGood + "{\"class\":\"TPV\",\"a\":" + std::string(63, '[') +
                   std::string(63, ']') + "}\n" + "{\"class\":\"SKY\",\"a\":" +
                   std::string(100, '[') + std::string(100, ']') + "}\n",
               ":3: malformed JSON at byte 83: nested too deeply, found '['"}),
    [](const ::testing::TestParamInfo<BadLog>& info) {
      return std::string(info.param.name);
    });

// gpsd's regression files in /work/shared: `<receiver>.log.chk` is the JSON
// gpsd produced from `<receiver>.log`. What we found in them:
// - They interleave the NMEA input sentences ('$GNRMC,...') with the JSON
//   output lines; the first line is NMEA, not JSON. No VERSION/DEVICES/WATCH
//   lines; SKY and GST objects occur.
// - gpsd emits one TPV per NMEA sentence, so one epoch (one "time") appears
//   in several consecutive TPVs with more fields each time: in the u-blox
//   logs the first epoch is RMC (mode 2, no alt), GGA (mode 3, alt), GSA
//   (epv) ... and only the last, after GST, has epx/epy. These are merged.
// - Some files start with TPVs that have no "time" at all (GGA before the
//   first RMC gives a time of day but no date, and gpsd then omits time):
//   3 in bundg_zeus_9, 1 in nmea-rtk, 4 in skytraq-dgps. They are skipped.
//   No TPV has a date-less time string. Times never go backwards.
// - No TPV with mode < 2. nmea-rtk has no epx/epy at all (no GST).
// Expected counts below = number of distinct TPV times, counted with grep
// and an independent Python json script.
class GpsdSharedTest : public testutil::SharedDatasetTest {
 protected:
  GpsdSharedTest()
      : SharedDatasetTest(testutil::SharedDataset("gpsd-nmea-samples")) {}
};

TEST_F(GpsdSharedTest, UbloxNeoM9n) {
  const std::string path = dir_ + "/ublox-neo-m9n-nmea.log.chk";
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_TRUE(status.ok()) << status.message();
  // 67 TPVs, 61 distinct times 22:37:45 .. 22:38:45.
  ASSERT_EQ(fixes.size(), 61u);
  // First epoch, last TPV of it (line 43 of the file): lat 38.110494000,
  // lon -122.626897000, alt 83.1, epx 2.488, epy 3.164, epv 4.772.
  EXPECT_DOUBLE_EQ(fixes[0].t_s, 1594507065.0);  // 2020-07-11T22:37:45Z
  EXPECT_DOUBLE_EQ(fixes[0].lat_deg, 38.110494);
  EXPECT_DOUBLE_EQ(fixes[0].lon_deg, -122.626897);
  EXPECT_DOUBLE_EQ(fixes[0].alt_m, 83.1);
  EXPECT_DOUBLE_EQ(fixes[0].epx_m, 2.488);
  EXPECT_DOUBLE_EQ(fixes[0].epy_m, 3.164);
  EXPECT_DOUBLE_EQ(fixes[0].epv_m, 4.772);
  EXPECT_EQ(fixes[0].mode, 3);
  // Second epoch: epx = epy = 1.000.
  EXPECT_DOUBLE_EQ(fixes[1].t_s, 1594507066.0);
  EXPECT_DOUBLE_EQ(fixes[1].lat_deg, 38.110494333);
  EXPECT_DOUBLE_EQ(fixes[1].epx_m, 1.0);
  // Last: 2020-07-11T22:38:45.000Z, lat 38.110501000, lon -122.626923000.
  EXPECT_DOUBLE_EQ(fixes.back().t_s, 1594507125.0);
  EXPECT_DOUBLE_EQ(fixes.back().lat_deg, 38.110501);
  EXPECT_DOUBLE_EQ(fixes.back().lon_deg, -122.626923);
  EXPECT_DOUBLE_EQ(fixes.back().epx_m, 0.9);
  for (size_t i = 1; i < fixes.size(); ++i) {
    EXPECT_GT(fixes[i].t_s, fixes[i - 1].t_s);
    EXPECT_FALSE(std::isnan(fixes[i].epx_m));
  }
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            path + ": skipped 1403 NMEA/AIS lines echoed into the JSON log");
  EXPECT_EQ(notes[1], path +
                          ": merged 67 TPV reports into 61 fixes (gpsd "
                          "reports each epoch incrementally with the same "
                          "time)");
}

TEST_F(GpsdSharedTest, UbloxZedF9pSouthernHemisphere) {
  const std::string path = dir_ + "/ublox-zed-f9p-nmea.log.chk";
  std::vector<GnssFix> fixes;
  std::vector<std::string> notes;
  const Status status = ReadGpsdJson(path, &fixes, &notes);
  ASSERT_TRUE(status.ok()) << status.message();
  // 35 TPVs, 29 distinct times 00:39:56 .. 00:40:24 (Dunedin, NZ).
  ASSERT_EQ(fixes.size(), 29u);
  // First epoch, its last TPV at line 51: lat -45.877567167,
  // lon 170.500111333, alt 14.2, epx 10.942, epy 11.369, epv 19.090.
  EXPECT_DOUBLE_EQ(fixes[0].t_s, 1555029596.0);  // 2019-04-12T00:39:56Z
  EXPECT_DOUBLE_EQ(fixes[0].lat_deg, -45.877567167);
  EXPECT_DOUBLE_EQ(fixes[0].lon_deg, 170.500111333);
  EXPECT_DOUBLE_EQ(fixes[0].alt_m, 14.2);
  EXPECT_DOUBLE_EQ(fixes[0].epx_m, 10.942);
  EXPECT_DOUBLE_EQ(fixes[0].epy_m, 11.369);
  EXPECT_DOUBLE_EQ(fixes[0].epv_m, 19.09);
  // Second epoch (line 103): epx 3.500, epy 2.300.
  EXPECT_DOUBLE_EQ(fixes[1].lon_deg, 170.500112167);
  EXPECT_DOUBLE_EQ(fixes[1].epx_m, 3.5);
  EXPECT_DOUBLE_EQ(fixes[1].epy_m, 2.3);
  // Last (line 1426): 2019-04-12T00:40:24.000Z, lat -45.877565500.
  EXPECT_DOUBLE_EQ(fixes.back().t_s, 1555029624.0);
  EXPECT_DOUBLE_EQ(fixes.back().lat_deg, -45.8775655);
  EXPECT_DOUBLE_EQ(fixes.back().lon_deg, 170.500111667);
}

TEST_F(GpsdSharedTest, AllSampleFilesRead) {
  struct Expected {
    const char* file;
    size_t fixes;
    size_t without_epx;
  };
  // Distinct TPV times; epochs whose merged TPVs never gave epx.
  const Expected expected[] = {
      {"bundg_zeus_9.log.chk", 147, 3},
      {"nmea-rtk.log.chk", 122, 122},
      {"quectel-l76k-nmea.log.chk", 150, 1},
      {"skytraq-dgps.log.chk", 96, 2},
      {"ublox-neo-m9n-nmea.log.chk", 61, 0},
      {"ublox-zed-f9p-nmea.log.chk", 29, 0},
  };
  for (const Expected& e : expected) {
    std::vector<GnssFix> fixes;
    const Status status = ReadGpsdJson(dir_ + "/" + e.file, &fixes, nullptr);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_EQ(fixes.size(), e.fixes) << e.file;
    size_t without_epx = 0;
    for (const GnssFix& f : fixes) without_epx += std::isnan(f.epx_m) ? 1 : 0;
    EXPECT_EQ(without_epx, e.without_epx) << e.file;
  }
}

}  // namespace
}  // namespace pgloc
