// The "real logs" set (issue 16): tests/data/receivers/ holds small logs
// modelled on real receivers (README.md there). Each runs through `pgloc run`
// with default flags to a converged run (exit 0), with the documented
// warnings (kind and count) in metrics.json and the documented sigma_source
// in fixes.csv.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands/commands.h"
#include "pipeline/pipeline.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

const std::string kReceivers = std::string(PGLOC_TEST_DATA_DIR) + "/receivers/";

struct Fixes {
  std::vector<std::string> source;
  std::vector<double> epx_m;
};

// fixes.csv: sigma_source is the last column; epx the 4th.
Fixes ReadFixes(const std::string& path) {
  Fixes f;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "t,utm_x,utm_y,epx,epy,accepted,translation_diff_m,"
            "heading_diff_deg,reason,sigma_source");
  while (std::getline(in, line)) {
    f.source.push_back(line.substr(line.rfind(',') + 1));
    std::stringstream ss(line);
    std::string field;
    for (int i = 0; i < 4; ++i) std::getline(ss, field, ',');
    f.epx_m.push_back(std::stod(field));
  }
  return f;
}

std::map<std::string, int> Count(const std::vector<std::string>& v) {
  std::map<std::string, int> m;
  for (const auto& s : v) ++m[s];
  return m;
}

class ReceiversTest : public ::testing::Test {
 protected:
  void SetUp() override { out_ = tmp_.Path("out"); }

  // `pgloc run` with default flags on a case: the NMEA ones as --can/--gnss,
  // the others as a pgloc drive folder.
  void Run(const std::string& name) {
    CommandOptions o;
    const std::string dir = kReceivers + name;
    if (fs::exists(dir + "/gnss.nmea")) {
      o.data = {""};
      o.load.can_file = dir + "/can.csv";
      o.load.gnss_file = dir + "/gnss.nmea";
    } else {
      o.data = {dir};
    }
    o.out_dir = out_;
    std::ostringstream log;
    const CommandResult r = RunCommand(o, log);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    ASSERT_TRUE(r.all_converged) << log.str();  // exit 0
    fixes_ = ReadFixes(out_ + "/fixes.csv");
    std::ifstream in(out_ + "/metrics.json");
    const nlohmann::json metrics = nlohmann::json::parse(in);
    warnings_.clear();
    for (const auto& w : metrics.at("warnings"))
      warnings_.push_back(w.get<std::string>());
  }

  // Warnings containing `text`.
  int Warned(const std::string& text) const {
    int n = 0;
    for (const auto& w : warnings_) n += w.find(text) != std::string::npos;
    return n;
  }
  std::string AllWarnings() const {
    std::string s;
    for (const auto& w : warnings_) s += w + "\n";
    return s;
  }
  int Quirks() const { return Warned("receiver quirk"); }

  testutil::TempDir tmp_{"pgloc_receivers"};
  std::string out_;
  Fixes fixes_;
  std::vector<std::string> warnings_;
};

TEST_F(ReceiversTest, NmeaWithGstUsesGst) {
  Run("nmea_gst");
  EXPECT_EQ(Count(fixes_.source), (std::map<std::string, int>{{"gst", 41}}));
  EXPECT_EQ(Warned("41 NMEA epochs with a fix, 41 with GST/GBS errors"), 1)
      << AllWarnings();
  EXPECT_EQ(Quirks(), 0) << AllWarnings();
  EXPECT_EQ(Warned("left out"), 0) << AllWarnings();
}

TEST_F(ReceiversTest, NmeaWithoutGstUsesUereTimesHdop) {
  Run("nmea_hdop");
  EXPECT_EQ(Count(fixes_.source),
            (std::map<std::string, int>{{"uere_hdop", 41}}));
  // HDOP 1.1 at the ends, 21.0 in the street canyon: epx = 2 x 7.5 m x
  // HDOP / sqrt(2), 11.67 m .. 222.74 m.
  double lo = 1e9, hi = 0;
  for (double e : fixes_.epx_m) {
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  EXPECT_NEAR(lo, 2 * 7.5 * 1.1 / std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(hi, 2 * 7.5 * 21.0 / std::sqrt(2.0), 1e-3);
  EXPECT_EQ(Warned("41 of 41 fixes have no epx/epy: epx = epy = 2 x UERE x "
                   "HDOP / sqrt(2), UERE 7.5 m (--uere_m)"),
            1)
      << AllWarnings();
  EXPECT_EQ(Warned("used 5"), 0) << AllWarnings();  // no flat default
}

TEST_F(ReceiversTest, UbxFramesCostNoEpochAndMakeTwoWarningLines) {
  Run("nmea_ubx");
  EXPECT_EQ(Count(fixes_.source), (std::map<std::string, int>{{"gst", 41}}));
  // 41 frames, each split by a '\n' byte into a part glued before the RMC
  // (the RMC after it is read) and a part holding '$' on its own line: 46
  // binary lines with a '$' and no '*', 4 whose '*' is not followed by two
  // hex digits.
  EXPECT_EQ(Warned("50 bad rows left out (50 NMEA sentences failing their "
                   "checksum, dropped under either --bad_rows policy)"),
            1)
      << AllWarnings();
  EXPECT_EQ(Warned("left out: "), 2) << AllWarnings();
  EXPECT_EQ(Warned(", column 'checksum', sentence without a checksum: 46 "
                   "rows, lines 2, 9, 16 and 43 more; first: "),
            1)
      << AllWarnings();
  EXPECT_EQ(Warned(", column 'checksum', malformed checksum: 4 rows, lines "
                   "24, 142, 208 and 1 more; first: "),
            1)
      << AllWarnings();
  EXPECT_EQ(Warned("--bad_rows=skip"), 0) << AllWarnings();
  EXPECT_LE(warnings_.size(), 12u) << AllWarnings();
}

TEST_F(ReceiversTest, StepBackInTimeDropsOneEpoch) {
  Run("nmea_step_back");
  EXPECT_EQ(Count(fixes_.source),
            (std::map<std::string, int>{{"uere_hdop", 40}}));
  EXPECT_EQ(Warned("receiver quirk (step back): 1 x epoch stamped up to 1 s "
                   "before the previous one dropped, line 65"),
            1)
      << AllWarnings();
  EXPECT_EQ(Quirks(), 1) << AllWarnings();
}

TEST_F(ReceiversTest, DuplicatedEpochIsDroppedOnce) {
  Run("nmea_duplicate");
  EXPECT_EQ(Count(fixes_.source), (std::map<std::string, int>{{"gst", 41}}));
  EXPECT_EQ(Warned("receiver quirk (duplicated epoch): 1 x epoch with the "
                   "time of an earlier one dropped, line 70"),
            1)
      << AllWarnings();
  EXPECT_EQ(Quirks(), 1) << AllWarnings();
}

TEST_F(ReceiversTest, GpsdZeroErrorFallsBackToHdop) {
  Run("gpsd_zero_ep");
  // 5 epochs with "epx":0.000,"epy":0.000: their SKY hdop 3.2 gives 33.94 m.
  EXPECT_EQ(Count(fixes_.source), (std::map<std::string, int>{
                                      {"receiver_ep", 36}, {"uere_hdop", 5}}));
  for (size_t i = 0; i < fixes_.source.size(); ++i) {
    if (fixes_.source[i] == "uere_hdop")
      EXPECT_NEAR(fixes_.epx_m[i], 2 * 7.5 * 3.2 / std::sqrt(2.0), 1e-3);
    else
      EXPECT_DOUBLE_EQ(fixes_.epx_m[i], 3.2);
  }
  EXPECT_EQ(Warned("receiver quirk (zero error): 5 x TPV with epx/epy/epv 0 "
                   "(gpsd: no estimate) read as not given, lines "),
            1)
      << AllWarnings();
  EXPECT_EQ(Quirks(), 1) << AllWarnings();
}

TEST(WarningsTest, SkippedRowsAreGroupedByKindWithThePolicy) {
  SkippedRows s;
  s.count = 105;
  for (int i = 0; i < 100; ++i) {
    s.listed.push_back("a.nmea:" + std::to_string(10 + i) +
                       ": column 'checksum': checksum mismatch: sentence says "
                       "'*0" +
                       std::to_string(i % 10) + "', its bytes give '*FF'");
  }
  const std::vector<std::string> w = SkippedRowsWarnings(s);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0],
            "105 bad rows left out (100 NMEA sentences failing their checksum, "
            "dropped under either --bad_rows policy; 5 not listed)");
  EXPECT_EQ(w[1],
            "left out: a.nmea, column 'checksum', checksum mismatch: 100 rows, "
            "lines 10, 11, 12 and 97 more; first: a.nmea:10: column "
            "'checksum': checksum mismatch: sentence says '*00', its bytes "
            "give '*FF'");

  SkippedRows k;
  k.count = 2;
  k.listed = {"can.csv:3: column 'speed': not a number: 'x'",
              "can.csv:9: column 'speed': not a number: 'y'"};
  const std::vector<std::string> w2 = SkippedRowsWarnings(k);
  ASSERT_EQ(w2.size(), 2u);
  EXPECT_EQ(w2[0], "2 bad rows left out (2 skipped under --bad_rows=skip)");
  EXPECT_EQ(w2[1].rfind("left out: can.csv, column 'speed', not a number: 2 "
                        "rows, lines 3, 9; first: can.csv:3:",
                        0),
            0u)
      << w2[1];
  EXPECT_TRUE(SkippedRowsWarnings(SkippedRows()).empty());
}

TEST_F(ReceiversTest, StopMessageNamesTheFlagThatLetsTheRunGoOn) {
  fs::create_directories(out_);
  // nmea_gst with one checksum-valid GGA whose latitude is damaged.
  std::ifstream in(kReceivers + "nmea_gst/gnss.nmea", std::ios::binary);
  std::string log((std::istreambuf_iterator<char>(in)),
                  std::istreambuf_iterator<char>());
  const std::string gga = "GNGGA,100012.00,3508.99965,";
  const size_t at = log.find(gga);
  ASSERT_NE(at, std::string::npos);
  const size_t end = log.find('*', at);
  std::string body = log.substr(at, end - at);
  body.replace(body.find("3508."), 5, "35x8.");
  int sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char hex[3];
  std::snprintf(hex, sizeof(hex), "%02X", sum);
  log = log.substr(0, at) + body + "*" + hex + log.substr(end + 3);
  const std::string nmea = out_ + "/bad.nmea";
  std::ofstream(nmea, std::ios::binary) << log;
  LoadOptions o;
  o.can_file = kReceivers + "nmea_gst/can.csv";
  o.gnss_file = nmea;
  auto d = LoadDrive("", o);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(),
            nmea +
                ":88: column 'GGA latitude': not a latitude ddmm.mmmm: "
                "'35x8.99965' (use --bad_rows=skip to skip such rows)");
  o.bad_rows.skip = true;
  EXPECT_TRUE(LoadDrive("", o).ok());
  // Damage that skipping cannot mend gets no hint.
  std::ofstream(nmea, std::ios::binary) << "$GPTXT,01,01,02,no fix*00\n";
  o.bad_rows.skip = false;
  d = LoadDrive("", o);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message().find("--bad_rows"), std::string::npos)
      << d.status().message();
}

TEST(UereTest, RangeIsCheckedAndTheRuleIsExact) {
  RunOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  EXPECT_EQ(o.uere_m, 7.5);
  for (double bad : {0.0, -1.0, 100.5, std::nan("")}) {
    o.uere_m = bad;
    EXPECT_FALSE(o.IsValid(&why)) << bad;
  }
  o.uere_m = 0.0;
  o.IsValid(&why);
  EXPECT_EQ(why, "--uere_m must be in (0, 100] m (1-sigma range error), got 0");
  o.uere_m = 5.0;
  GnssFix f;
  double ex = 0, ey = 0;
  f.hdop = 2.0;
  EXPECT_EQ(FixExpectedErrors(f, o, &ex, &ey), "uere_hdop");
  EXPECT_DOUBLE_EQ(ex, 2 * 5.0 * 2.0 / std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(ey, ex);
  f.epx_m = 3.0;  // one axis only: not a receiver estimate
  EXPECT_EQ(FixExpectedErrors(f, o, &ex, &ey), "uere_hdop");
  f.epy_m = 4.0;
  EXPECT_EQ(FixExpectedErrors(f, o, &ex, &ey), "receiver_ep");
  EXPECT_EQ(ey, 4.0);
  f.sigma_source = "gst";
  EXPECT_EQ(FixExpectedErrors(f, o, &ex, &ey), "gst");
  GnssFix none;
  EXPECT_EQ(FixExpectedErrors(none, o, &ex, &ey), "default");
  EXPECT_EQ(ex, o.default_epx_m);
}

TEST(WarningsTest, IdenticalLinesOnceAndCapped) {
  std::vector<std::string> in = {"a", "b", "a", "a"};
  EXPECT_EQ(CondenseWarnings(in),
            (std::vector<std::string>{"a (3 times)", "b"}));
  in.clear();
  for (int i = 0; i < 100; ++i) in.push_back("w" + std::to_string(i));
  const auto out = CondenseWarnings(in);
  ASSERT_EQ(out.size(), static_cast<size_t>(kMaxWarnings) + 1);
  EXPECT_EQ(out.back(), "... and 60 more warnings");
}

}  // namespace
}  // namespace pgloc
