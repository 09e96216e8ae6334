#include "io/gnss/nmea_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "io/gnss/gpsd_reader.h"
#include "support/shared_data.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const std::string kFormats = std::string(PGLOC_TEST_DATA_DIR) + "/formats/";

// "$body*hh" with the checksum computed here.
std::string Nmea(const std::string& body) {
  unsigned char sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char hex[4];
  std::snprintf(hex, sizeof(hex), "%02X", sum);
  return "$" + body + "*" + hex + "\n";
}

std::string AllNotes(const std::vector<std::string>& notes) {
  std::string all;
  for (const std::string& n : notes) all += n + "\n";
  return all;
}

TEST(NmeaChecksumTest, KnownSentences) {
  // From gpsd's ublox-zed-f9p-nmea.log.
  EXPECT_EQ(NmeaChecksum("$GNGGA,003956.00,4552.65403,S,17030.00668,E,1,12,"
                         "0.64,14.2,M,1.8,M,,*56"),
            0x56);
  EXPECT_EQ(NmeaChecksum("$GNGST,003956.00,235111,,,,2.3,3.5,4.0*46"), 0x46);
  EXPECT_EQ(NmeaChecksum("$GNGGA,no star"), -1);
  EXPECT_EQ(NmeaChecksum("GNGGA*00"), -1);
}

// tests/data/formats/nmea_small.nmea: 7 epochs, 5 with a fix (see the
// comments in the file).
TEST(NmeaReaderTest, SmallLogMergesEpochs) {
  std::vector<NmeaEpoch> epochs;
  std::vector<std::string> notes;
  const Status s = ReadNmeaEpochs(kFormats + "nmea_small.nmea",
                                  NmeaReadOptions(), &epochs, &notes);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(epochs.size(), 5u);
  // 2024-07-20T00:00:00Z = 1721433600.
  const double day = 1721433600.0;

  const NmeaEpoch& a = epochs[0];  // GGA + RMC + GST + GBS
  EXPECT_DOUBLE_EQ(a.fix.t_s, day + 86398.0);
  EXPECT_NEAR(a.fix.lat_deg, 35 + 9.91909 / 60, 1e-12);
  EXPECT_NEAR(a.fix.lon_deg, 136 + 52.88763 / 60, 1e-12);
  EXPECT_DOUBLE_EQ(a.fix.alt_m, 40.2);
  EXPECT_EQ(a.fix.mode, 3);
  EXPECT_EQ(a.fix.num_satellites, 12);
  EXPECT_EQ(a.gga_quality, 1);
  EXPECT_DOUBLE_EQ(a.hdop, 0.8);
  EXPECT_NEAR(a.speed_mps, 10 * 1852.0 / 3600.0, 1e-12);
  EXPECT_DOUBLE_EQ(a.course_deg, 90.0);
  EXPECT_EQ(a.sigma_source, "GST");  // GST wins over GBS
  EXPECT_DOUBLE_EQ(a.sigma_lat_m, 1.2);
  EXPECT_DOUBLE_EQ(a.sigma_lon_m, 0.8);
  EXPECT_DOUBLE_EQ(a.fix.epx_m, 1.6);  // 2 * sigma_lon
  EXPECT_DOUBLE_EQ(a.fix.epy_m, 2.4);  // 2 * sigma_lat
  EXPECT_DOUBLE_EQ(a.fix.epv_m, 6.2);
  EXPECT_EQ(a.line, 3);

  const NmeaEpoch& b = epochs[1];  // GP talker, GGA without RMC, GBS only
  EXPECT_DOUBLE_EQ(b.fix.t_s, day + 86399.0);
  EXPECT_EQ(b.gga_quality, 2);
  EXPECT_EQ(b.sigma_source, "GBS");
  EXPECT_DOUBLE_EQ(b.fix.epx_m, 4.4);
  EXPECT_DOUBLE_EQ(b.fix.epy_m, 2.2);
  EXPECT_TRUE(std::isnan(b.speed_mps));

  // GGA only, after midnight: the date advances by one day.
  EXPECT_DOUBLE_EQ(epochs[2].fix.t_s, day + 86400.0);
  EXPECT_TRUE(std::isnan(epochs[2].fix.epx_m));
  EXPECT_TRUE(epochs[2].sigma_source.empty());

  // The epoch with a bad and a missing checksum and GGA quality 0 is gone;
  // RMC only, BeiDou talker, southern and western hemisphere: mode 2.
  const NmeaEpoch& e = epochs[3];
  EXPECT_DOUBLE_EQ(e.fix.t_s, day + 86402.5);
  EXPECT_NEAR(e.fix.lat_deg, -(45 + 52.65403 / 60), 1e-12);
  EXPECT_NEAR(e.fix.lon_deg, -(170 + 30.00668 / 60), 1e-12);
  EXPECT_EQ(e.fix.mode, 2);
  EXPECT_TRUE(std::isnan(e.fix.alt_m));
  EXPECT_EQ(e.gga_quality, -1);
  EXPECT_NEAR(e.speed_mps, 1.0, 1e-3);
  EXPECT_DOUBLE_EQ(e.course_deg, 270.0);

  // RMC status V is not a fix; ZDA gives the date of the last epoch.
  EXPECT_DOUBLE_EQ(epochs[4].fix.t_s, day + 86404.0);
  EXPECT_EQ(epochs[4].gga_quality, 4);
  EXPECT_EQ(epochs[4].fix.num_satellites, 20);

  const std::string all = AllNotes(notes);
  EXPECT_NE(all.find("skipped 1 sentence with a bad checksum"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("skipped 1 sentence without a checksum"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("skipped 10 lines without '$'"), std::string::npos) << all;
  EXPECT_NE(all.find("2 epochs without a valid position"), std::string::npos)
      << all;
  EXPECT_NE(all.find("sentences not used: P... 1, TXT 1"), std::string::npos)
      << all;

  // Fixes only, same values.
  std::vector<GnssFix> fixes;
  ASSERT_TRUE(ReadNmea(kFormats + "nmea_small.nmea", &fixes, nullptr).ok());
  ASSERT_EQ(fixes.size(), 5u);
  EXPECT_DOUBLE_EQ(fixes[0].epx_m, 1.6);
}

TEST(NmeaReaderTest, OptionsScaleAndChecksum) {
  NmeaReadOptions options;
  options.sigma_to_expected_error = 1.0;
  options.require_checksum = false;
  std::vector<NmeaEpoch> epochs;
  ASSERT_TRUE(
      ReadNmeaEpochs(kFormats + "nmea_small.nmea", options, &epochs, nullptr)
          .ok());
  EXPECT_DOUBLE_EQ(epochs[0].fix.epx_m, 0.8);
  // The RMC without checksum now counts: epoch 4 has a fix from it.
  ASSERT_EQ(epochs.size(), 6u);
  EXPECT_DOUBLE_EQ(epochs[3].fix.t_s, 1721433600.0 + 86401.0);
  EXPECT_EQ(epochs[3].fix.mode, 2);
  options.sigma_to_expected_error = 0.0;
  EXPECT_EQ(
      ReadNmeaEpochs(kFormats + "nmea_small.nmea", options, &epochs, nullptr)
          .code(),
      StatusCode::kInvalidArgument);
}

class NmeaTempTest : public testutil::TempDirTest {
 protected:
  std::string Write(const std::string& contents) {
    return TempDirTest::Write("log.nmea", contents);
  }
  void ExpectError(const std::string& contents, const std::string& what) {
    std::vector<GnssFix> fixes;
    const Status s = ReadNmea(Write(contents), &fixes, nullptr);
    ASSERT_FALSE(s.ok()) << "accepted: " << contents;
    EXPECT_NE(s.message().find(what), std::string::npos)
        << "message: " << s.message() << "\nexpected: " << what;
  }
};

const char kRmc[] =
    "GNRMC,120000.00,A,3509.91909,N,13652.88763,E,0.1,,200724,,,A";

TEST_F(NmeaTempTest, MalformedFieldsAreErrorsWithLineAndField) {
  const std::string rmc = Nmea(kRmc);
  ExpectError(rmc + Nmea("GNGGA,120000.00,35x9.91909,N,13652.88763,E,1,12,0.8,"
                         "40.2,M,,M,,"),
              "log.nmea:2: column 'GGA latitude': not a latitude ddmm.mmmm: "
              "'35x9.91909'");
  ExpectError(rmc + Nmea("GNGGA,120000.00,3509.91909,X,13652.88763,E,1,12,0.8,"
                         "40.2,M,,M,,"),
              "log.nmea:2: column 'GGA latitude hemisphere': expected 'N' or "
              "'S', got 'X'");
  ExpectError(rmc + Nmea("GNGGA,120000.00,3509.91909,N,13672.88763,E,1,12,0.8,"
                         "40.2,M,,M,,"),
              "column 'GGA longitude': not a longitude");
  ExpectError(rmc + Nmea("GNGGA,120000.00,3509.91909,N,13652.88763,E,9,12,0.8,"
                         "40.2,M,,M,,"),
              "column 'GGA fix quality': expected 0..8, got '9'");
  ExpectError(
      Nmea("GNRMC,120000.00,A,3509.91909,N,13652.88763,E,0.1,,320724,,,A"),
      "log.nmea:1: column 'RMC date': invalid date 2024-7-32");
  ExpectError(
      Nmea("GNRMC,1200x0.00,A,3509.91909,N,13652.88763,E,0.1,,200724,,,A"),
      "log.nmea:1: column 'RMC time': not a UTC time");
  ExpectError(rmc + Nmea("GNGST,120000.00,1,2,1,0,-1.0,1.0,1.0"),
              "log.nmea:2: column 'GST latitude sigma': standard deviation");
  ExpectError(rmc + Nmea("GNGST,120000.00,1,2,1,0,abc,1.0,1.0"),
              "log.nmea:2: column 'GST latitude sigma': not a number: 'abc'");
}

TEST_F(NmeaTempTest, TimeGoingBackwardsIsAnError) {
  // More than kMaxQuirkStepBackS (1 s) back: damage, not a quirk.
  ExpectError(
      Nmea("GNRMC,120005.00,A,3509.91909,N,13652.88763,E,0.1,,200724,,,A") +
          Nmea("GNGGA,120003.50,3509.91909,N,13652.88763,E,1,12,0.8,"
               "40.2,M,,M,,"),
      "log.nmea:2: column 'time': time goes backwards");
}

std::string Rmc(const std::string& hhmmss) {
  return Nmea("GNRMC," + hhmmss +
              ",A,3509.91909,N,13652.88763,E,0.1,,200724,,,A");
}

TEST_F(NmeaTempTest, SmallStepBackIsAQuirkThatDropsOneEpoch) {
  // A Telit log: one epoch stamped 0.3 s before the previous one.
  const std::string path = Write(Rmc("120010.00") + Rmc("120011.00") +
                                 Rmc("120010.70") + Rmc("120012.00"));
  std::vector<NmeaEpoch> epochs;
  std::vector<std::string> notes;
  const Status s = ReadNmeaEpochs(path, NmeaReadOptions(), &epochs, &notes);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_DOUBLE_EQ(epochs[2].fix.t_s - epochs[1].fix.t_s, 1.0);
  EXPECT_NE(
      AllNotes(notes).find(
          path + ": receiver quirk (step back): 1 x epoch stamped up to 1 s "
                 "before the previous one dropped, line 3"),
      std::string::npos)
      << AllNotes(notes);
}

TEST_F(NmeaTempTest, DuplicatedEpochIsAQuirk) {
  const std::string path =
      Write(Rmc("120010.00") + Rmc("120011.00") + Rmc("120010.00") +
            Rmc("120012.00") + Rmc("120011.00"));
  std::vector<NmeaEpoch> epochs;
  std::vector<std::string> notes;
  ASSERT_TRUE(ReadNmeaEpochs(path, NmeaReadOptions(), &epochs, &notes).ok());
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_NE(AllNotes(notes).find(
                ": receiver quirk (duplicated epoch): 2 x epoch with the time "
                "of an earlier one dropped, lines 3, 5"),
            std::string::npos)
      << AllNotes(notes);
}

TEST_F(NmeaTempTest, SentenceAfterABinaryFrameHoldingADollarIsRead) {
  // A UBX NAV-PVT frame glued before the RMC, with a '$' (0x24) byte in its
  // payload: the sentence at the later '$' verifies and is used.
  const std::string ubx("\xb5\x62\x01\x07\x5c\x00\x24\x31\x2a\x30", 10);
  const std::string path = Write(Rmc("120010.00") + ubx + Rmc("120011.00") +
                                 ubx + "\n" + Rmc("120012.00"));
  std::vector<NmeaEpoch> epochs;
  std::vector<std::string> notes;
  SkippedRows skipped;
  ASSERT_TRUE(
      ReadNmeaEpochs(path, NmeaReadOptions(), &epochs, &notes, &skipped).ok());
  EXPECT_EQ(epochs.size(), 3u);
  // The frame alone on its line is dropped as a bad checksum.
  EXPECT_EQ(skipped.count, 1);
  ASSERT_EQ(skipped.listed.size(), 1u);
  EXPECT_EQ(skipped.listed[0].rfind(path + ":3: column 'checksum': ", 0), 0u)
      << skipped.listed[0];
}

TEST_F(NmeaTempTest, HdopFromGgaElseGsaAndSigmaSource) {
  const std::string path = Write(
      // GGA HDOP 1.7 wins over GSA's 1.2; GST gives the sigmas.
      Rmc("120010.00") +
      Nmea("GNGGA,120010.00,3509.91909,N,13652.88763,E,1,12,1.7,40.2,M,,M,,") +
      Nmea("GNGSA,A,3,01,02,03,04,,,,,,,,,2.0,1.2,1.6,1") +
      Nmea("GNGST,120010.00,3.1,,,,1.5,2.5,4.0") +
      // RMC only: HDOP from GSA, no GST.
      Rmc("120011.00") + Nmea("GNGSA,A,3,01,02,03,04,,,,,,,,,9.0,7.5,4.0,1") +
      // HDOP 99.99 means no estimate.
      Rmc("120012.00") +
      Nmea(
          "GNGGA,120012.00,3509.91909,N,13652.88763,E,1,03,99.99,40.2,M,,M,,"));
  std::vector<NmeaEpoch> epochs;
  ASSERT_TRUE(ReadNmeaEpochs(path, NmeaReadOptions(), &epochs, nullptr).ok());
  ASSERT_EQ(epochs.size(), 3u);
  EXPECT_DOUBLE_EQ(epochs[0].fix.hdop, 1.7);
  EXPECT_EQ(epochs[0].fix.sigma_source, "gst");
  EXPECT_DOUBLE_EQ(epochs[0].fix.epx_m, 5.0);  // 2 x 2.5 m longitude sigma
  EXPECT_DOUBLE_EQ(epochs[1].fix.hdop, 7.5);
  EXPECT_EQ(epochs[1].fix.sigma_source, "");
  EXPECT_TRUE(std::isnan(epochs[1].fix.epx_m));
  EXPECT_TRUE(std::isnan(epochs[2].fix.hdop));
}

TEST_F(NmeaTempTest, NoFixIsAnError) {
  ExpectError("", "no fix in the NMEA log");
  ExpectError("# only a comment\n", "no fix in the NMEA log");
  ExpectError(Nmea("GNGGA,120000.00,,,,,0,00,99.99,,,,,,"),
              "1 epochs without a valid position");
  // A position but never a date.
  ExpectError(Nmea("GNGGA,120000.00,3509.91909,N,13652.88763,E,1,12,0.8,"
                   "40.2,M,,M,,"),
              "1 before the first date");
  // Every sentence with a bad checksum.
  std::string bad = Nmea(kRmc);
  bad[bad.size() - 2] = bad[bad.size() - 2] == '0' ? '1' : '0';
  ExpectError(bad, "1 bad checksums");
  // Binary garbage.
  ExpectError(std::string("\x7f"
                          "ELF\x02\x01$\x01\0\0\0\0*zz",
                          16),
              "no fix in the NMEA log");
  std::vector<GnssFix> fixes;
  EXPECT_EQ(ReadNmea((dir_ / "missing.nmea").string(), &fixes, nullptr).code(),
            StatusCode::kNotFound);
}

TEST_F(NmeaTempTest, EmptyFieldsAreNotGiven) {
  // A receiver without a fix yet writes empty fields; with a fix but no
  // altitude, GGA gives mode 2.
  std::vector<NmeaEpoch> epochs;
  const std::string path =
      Write(Nmea("GPRMC,120000,A,3509.91909,N,13652.88763,E,,,200724,,") +
            Nmea("GPGGA,120000,3509.91909,N,13652.88763,E,1,,,,,,,,") +
            Nmea("GPGST,120000,,,,,,,"));
  ASSERT_TRUE(ReadNmeaEpochs(path, NmeaReadOptions(), &epochs, nullptr).ok());
  ASSERT_EQ(epochs.size(), 1u);
  EXPECT_EQ(epochs[0].fix.mode, 2);
  EXPECT_EQ(epochs[0].fix.num_satellites, -1);
  EXPECT_TRUE(std::isnan(epochs[0].fix.epx_m));
  EXPECT_TRUE(std::isnan(epochs[0].speed_mps));
  EXPECT_EQ(epochs[0].gga_quality, 1);
}

// ---------------------------------------------------------------------------
// Against gpsd's own decoding of the same logs: `<name>.log.chk` is the JSON
// gpsd produced from `<name>.log` (TPV and GST reports).

struct GpsdGst {
  double lat = kNaN, lon = kNaN, alt = kNaN;
};

double JsonNumberAfter(const std::string& line, const std::string& key) {
  const size_t k = line.find("\"" + key + "\":");
  if (k == std::string::npos) return kNaN;
  return std::strtod(line.c_str() + k + key.size() + 3, nullptr);
}

// The "class":"GST" reports of a .chk file by UNIX time.
std::map<double, GpsdGst> ReadGpsdGst(const std::string& path) {
  std::map<double, GpsdGst> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("\"class\":\"GST\"") == std::string::npos) continue;
    const size_t t = line.find("\"time\":\"");
    if (t == std::string::npos) continue;
    const size_t end = line.find('"', t + 8);
    double unix_s = 0.0;
    std::string reason;
    if (!ParseIso8601Utc(line.substr(t + 8, end - t - 8), &unix_s, &reason)) {
      continue;
    }
    GpsdGst g;
    g.lat = JsonNumberAfter(line, "lat");
    g.lon = JsonNumberAfter(line, "lon");
    g.alt = JsonNumberAfter(line, "alt");
    out[unix_s] = g;
  }
  return out;
}

struct Comparison {
  size_t ours = 0, gpsd = 0, matched = 0;
  double max_dlat = 0, max_dlon = 0, max_dalt = 0;
  size_t gst_matched = 0;
  double max_dsigma = 0;  // ours vs gpsd's GST report (lat, lon, alt)
  size_t tpv_epx_given = 0, tpv_epx_within = 0, tpv_epy_within = 0;
  // max |ours / 2 - gpsd TPV| over all epochs but the first
  double max_dtpv_after_first = 0;
};

Comparison CompareWithGpsd(const std::string& log, bool same_mode) {
  Comparison c;
  std::vector<NmeaEpoch> ours;
  EXPECT_TRUE(ReadNmeaEpochs(log, NmeaReadOptions(), &ours, nullptr).ok());
  std::vector<GnssFix> gpsd;
  EXPECT_TRUE(ReadGpsdJson(log + ".chk", &gpsd, nullptr).ok());
  const std::map<double, GpsdGst> gst = ReadGpsdGst(log + ".chk");
  std::map<double, const GnssFix*> by_time;
  for (const GnssFix& f : gpsd) by_time[f.t_s] = &f;
  c.ours = ours.size();
  c.gpsd = gpsd.size();
  for (const NmeaEpoch& e : ours) {
    const auto it = by_time.find(e.fix.t_s);
    if (it == by_time.end()) continue;
    const GnssFix& g = *it->second;
    ++c.matched;
    c.max_dlat = std::max(c.max_dlat, std::fabs(e.fix.lat_deg - g.lat_deg));
    c.max_dlon = std::max(c.max_dlon, std::fabs(e.fix.lon_deg - g.lon_deg));
    c.max_dalt = std::max(c.max_dalt, std::fabs(e.fix.alt_m - g.alt_m));
    if (same_mode) {
      EXPECT_EQ(e.fix.mode, g.mode) << e.fix.t_s;
    }
    const auto s = gst.find(e.fix.t_s);
    if (s != gst.end()) {
      ++c.gst_matched;
      c.max_dsigma =
          std::max({c.max_dsigma, std::fabs(e.sigma_lat_m - s->second.lat),
                    std::fabs(e.sigma_lon_m - s->second.lon),
                    std::fabs(e.sigma_alt_m - s->second.alt)});
      EXPECT_DOUBLE_EQ(e.fix.epx_m, 2.0 * e.sigma_lon_m);
      EXPECT_DOUBLE_EQ(e.fix.epy_m, 2.0 * e.sigma_lat_m);
    }
    if (!std::isnan(g.epx_m)) {
      ++c.tpv_epx_given;
      // gpsd's TPV epx/epy are 1 sigma (from GBS), ours 2 sigma (from GST).
      c.tpv_epx_within += std::fabs(e.fix.epx_m / 2 - g.epx_m) <= 1e-3;
      c.tpv_epy_within += std::fabs(e.fix.epy_m / 2 - g.epy_m) <= 1e-3;
      if (c.matched > 1) {
        c.max_dtpv_after_first = std::max(
            {c.max_dtpv_after_first, std::fabs(e.fix.epx_m / 2 - g.epx_m),
             std::fabs(e.fix.epy_m / 2 - g.epy_m)});
      }
    }
  }
  return c;
}

class NmeaGpsdTest : public testutil::SharedDatasetTest {
 protected:
  NmeaGpsdTest()
      : SharedDatasetTest(testutil::SharedDataset("gpsd-nmea-samples")) {}
};

TEST_F(NmeaGpsdTest, UbloxNeoM9nAgreesWithGpsd) {
  const Comparison c = CompareWithGpsd(dir_ + "/ublox-neo-m9n-nmea.log", true);
  // 61 epochs 22:37:45 .. 22:38:45, every one matched by time.
  EXPECT_EQ(c.ours, 61u);
  EXPECT_EQ(c.gpsd, 61u);
  EXPECT_EQ(c.matched, 61u);
  EXPECT_LE(c.max_dlat, 1e-7);
  EXPECT_LE(c.max_dlon, 1e-7);
  EXPECT_LE(c.max_dalt, 1e-9);
  // Our GST sigmas equal gpsd's GST reports for every epoch.
  EXPECT_EQ(c.gst_matched, 61u);
  EXPECT_LE(c.max_dsigma, 1e-3);
  // gpsd's TPV epx/epy are not GST's: its first TPV comes before that
  // epoch's GST/GBS (epx 2.488 from DOPs); the other 60 copy GBS, which
  // gives the sigmas rounded to 0.1 m (GST: 0.94 .. 1.00 m, GBS 0.9 or
  // 1.0). So ours / 2 is within 1e-3 m of gpsd's TPV only where GST's
  // value is a multiple of 0.1 m, and within 0.05 m everywhere else.
  EXPECT_EQ(c.tpv_epx_given, 61u);
  EXPECT_EQ(c.tpv_epx_within, 6u);
  EXPECT_EQ(c.tpv_epy_within, 15u);
  EXPECT_LE(c.max_dtpv_after_first, 0.05 + 1e-9);
}

TEST_F(NmeaGpsdTest, UbloxZedF9pSouthernHemisphereAgreesWithGpsd) {
  const Comparison c = CompareWithGpsd(dir_ + "/ublox-zed-f9p-nmea.log", true);
  EXPECT_EQ(c.ours, 29u);
  EXPECT_EQ(c.gpsd, 29u);
  EXPECT_EQ(c.matched, 29u);
  EXPECT_LE(c.max_dlat, 1e-7);
  EXPECT_LE(c.max_dlon, 1e-7);
  EXPECT_LE(c.max_dalt, 1e-9);
  EXPECT_EQ(c.gst_matched, 29u);
  EXPECT_LE(c.max_dsigma, 1e-3);
  // GST and GBS carry the same sigmas here (2.3, 3.5 m): gpsd's TPV epx/epy
  // equal ours / 2 within 1e-3 m on every epoch but the first (epx 10.942
  // from DOPs, before that epoch's GBS).
  EXPECT_EQ(c.tpv_epx_given, 29u);
  EXPECT_EQ(c.tpv_epx_within, 28u);
  EXPECT_EQ(c.tpv_epy_within, 28u);
  EXPECT_LE(c.max_dtpv_after_first, 1e-3);
}

TEST_F(NmeaGpsdTest, OtherReceivers) {
  struct Expected {
    const char* log;
    size_t ours, gpsd, matched;
    double max_dlatlon;
  };
  // bundg_zeus_9 writes GGA and RMC with the same time but different
  // positions (up to 4e-5 deg apart); gpsd reports whichever came last, and
  // one epoch on each side (09:48:16 here, 09:50:04 in gpsd) has no partner.
  // quectel-l76k: our extra epoch is the last, 05:53:04.000 (GGA and GLL at
  // the end of the log), for which gpsd wrote no TPV.
  const Expected expected[] = {
      {"bundg_zeus_9.log", 147, 147, 146, 5e-5},
      {"nmea-rtk.log", 122, 122, 122, 1e-9},
      {"quectel-l76k-nmea.log", 151, 150, 150, 1e-9},
      {"skytraq-dgps.log", 96, 96, 96, 1e-9},
  };
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.log);
    // gpsd takes the mode from GSA, which pgloc does not read: epochs with
    // RMC only are mode 2 here and mode 3 there, so modes are not compared.
    const Comparison c = CompareWithGpsd(dir_ + "/" + e.log, false);
    EXPECT_EQ(c.ours, e.ours);
    EXPECT_EQ(c.gpsd, e.gpsd);
    EXPECT_EQ(c.matched, e.matched);
    EXPECT_LE(c.max_dlat, e.max_dlatlon);
    EXPECT_LE(c.max_dlon, e.max_dlatlon);
  }
}

}  // namespace
}  // namespace pgloc
