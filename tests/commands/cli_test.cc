// Issue 16 items 7, 13 and 14 (the library half): valid ranges of the
// options, the shortest-decimal defaults and grouped help, "did you mean",
// and the drive-layout message. The binary's half (exit codes, --help,
// --version, presets) is tests/scripts/cli_test.sh.
#include "commands/cli.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "commands/commands.h"
#include "common/range.h"
#include "pipeline/pipeline.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

TEST(RangeTest, ShortestDecimalRoundTrips) {
  EXPECT_EQ(ShortestDecimal(0.011), "0.011");
  EXPECT_EQ(ShortestDecimal(1e-6), "1e-06");
  EXPECT_EQ(ShortestDecimal(1500.0), "1500");
  EXPECT_EQ(ShortestDecimal(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(ShortestDecimal(1e5), "100000");
  EXPECT_EQ(ShortestDecimal(1e6), "1000000");
  EXPECT_EQ(ShortestDecimal(1e12), "1e+12");
  EXPECT_EQ(ShortestDecimal(-3.0), "-3");
}

TEST(RangeTest, MessageNamesValueAndRange) {
  std::string error;
  EXPECT_TRUE(CheckRange("x", 0.05, ValueRange{0.05, 1000, "m"}, &error));
  EXPECT_TRUE(CheckRange("x", 1000, ValueRange{0.05, 1000, "m"}, &error));
  EXPECT_FALSE(CheckRange("--node_distance_m", 1e-6,
                          OdometryRanges::node_distance_m, &error));
  EXPECT_EQ(error,
            "--node_distance_m=1e-06 is out of range: valid 0.05 .. 1000 m");
  EXPECT_FALSE(CheckRange("f", std::nan(""), ValueRange{0, 1, ""}, &error));
  EXPECT_EQ(error, "f=nan is out of range: valid 0 .. 1");
}

// Item 7: the values that hung or exhausted memory are refused by the
// library too, with the range in the message.
TEST(RangeTest, OptionsRefuseValuesThatHang) {
  RunOptions o;
  std::string error;
  ASSERT_TRUE(o.IsValid(&error)) << error;
  o.odometry.node_distance_m = 1e-6;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error,
            "node_distance_m=1e-06 is out of range: valid 0.05 .. 1000 m");
  o = RunOptions();
  o.mode = BackEnd::kHopping;
  o.hopping.batch_m = 1e-9;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error,
            "batch (b) batch_m=1e-09 is out of range: valid 1 .. 1000000 m");
  o = RunOptions();
  o.solver.max_iterations = 1000000;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "max_iterations=1000000 is out of range: valid 1 .. 10000");
  o = RunOptions();
  o.graph.bias_segment_s = 0.01;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("bias_segment_s=0.01 is out of range: valid 1 .. "),
            std::string::npos)
      << error;
}

// Every default, and the paper / offline / realtime presets' values, are
// inside the documented ranges (so the ranges never refuse a shipped
// configuration).
TEST(RangeTest, DefaultsAndPresetsAreInRange) {
  RunOptions o;
  o.gnss_input = GnssInput::kPseudorange;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  EXPECT_TRUE(OdometryRanges::node_distance_m.Contains(1.5));
  EXPECT_TRUE(OdometryRanges::standstill_information.Contains(100000));
  EXPECT_TRUE(GateRanges::translation_threshold_m.Contains(3.0));
  EXPECT_TRUE(GateRanges::heading_threshold_deg.Contains(1.5));
  for (double b : {5.0, 10.0, 40.0, 500.0})
    EXPECT_TRUE(HoppingRanges::batch_m.Contains(b));
  for (double w : {500.0, 1500.0, 2500.0})
    EXPECT_TRUE(HoppingRanges::window_m.Contains(w));
  EXPECT_TRUE(OdometryRanges::drift_correlation_m.Contains(0.0));
  EXPECT_TRUE(OdometryRanges::yaw_correlation_s.Contains(0.0));
}

TEST(CliTest, CleanDefaultIsShortest) {
  EXPECT_EQ(CleanDefault("double", "0.010999999999999999"), "0.011");
  EXPECT_EQ(CleanDefault("double", "1500"), "1500");
  EXPECT_EQ(CleanDefault("string", ""), "\"\"");
  EXPECT_EQ(CleanDefault("int32", "100"), "100");
}

TEST(CliTest, EditDistanceCountsTranspositionAsOne) {
  EXPECT_EQ(EditDistance("modle", "model"), 1);
  EXPECT_EQ(EditDistance("model", "model"), 0);
  EXPECT_EQ(EditDistance("", "abc"), 3);
  EXPECT_EQ(EditDistance("node_distance", "node_distance_m"), 2);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
}

TEST(CliTest, SuggestsNearNamesOnly) {
  const std::vector<std::string> flags = {"model", "models", "mode",
                                          "node_distance_m", "gate"};
  EXPECT_EQ(SuggestName("modle", flags), "model");
  EXPECT_EQ(SuggestName("node_distanse_m", flags), "node_distance_m");
  EXPECT_EQ(SuggestName("node_dist", flags), "node_distance_m");  // prefix
  EXPECT_EQ(SuggestName("gaet", flags), "gate");
  EXPECT_EQ(SuggestName("xyzzy", flags), "");
  EXPECT_EQ(SuggestName("q", flags), "");
}

TEST(CliTest, HelpGroupsByTopicWithRanges) {
  std::vector<FlagHelp> flags;
  flags.push_back({"gate", "string", "translation", "GNSS outlier gate", "Gate",
                   std::nullopt});
  flags.push_back({"drift_fraction", "double", "0.010999999999999999",
                   "odometry drift, fraction of distance", "Graph model",
                   ValueRange{1e-5, 1, ""}});
  flags.push_back({"new_flag", "bool", "false", "someone's new flag", "Other",
                   std::nullopt});
  const std::string help =
      FormatFlagHelp(flags, {"Input", "Graph model", "Gate"});
  EXPECT_EQ(help,
            "Graph model:\n"
            "  --drift_fraction=0.011      odometry drift, fraction of "
            "distance [1e-05 .. 1]\n"
            "\n"
            "Gate:\n"
            "  --gate=translation          GNSS outlier gate\n"
            "\n"
            "Other:\n"
            "  --new_flag (false)          someone's new flag\n");
}

TEST(CliTest, HelpWrapsLongDescriptions) {
  std::vector<FlagHelp> flags = {{"a_rather_long_flag_name_m", "double", "1",
                                  std::string(100, 'x') + " tail words here",
                                  "T", std::nullopt}};
  const std::string help = FormatFlagHelp(flags, {});
  for (size_t start = 0, end; start < help.size(); start = end + 1) {
    end = help.find('\n', start);
    const std::string line = help.substr(start, end - start);
    // Only a single unbreakable word may exceed the width.
    if (line.find("xxxx") == std::string::npos) {
      EXPECT_LE(line.size(), 80u) << line;
    }
  }
  EXPECT_NE(help.find("  --a_rather_long_flag_name_m=1\n"), std::string::npos)
      << help;
}

class LayoutTest : public ::testing::Test {
 protected:
  void Touch(const std::string& name, const std::string& text = "x\n") {
    tmp_.Write(name, text);
  }
  std::string Error(const LoadOptions& o = LoadOptions()) {
    auto d = LoadDrive(dir_, o);
    EXPECT_FALSE(d.ok());
    EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
    return d.status().message();
  }
  testutil::TempDir tmp_{"pgloc_cli_test"};
  const std::string dir_ = tmp_.str();
};

// Item 13: an empty folder lists every layout and what it lacks.
TEST_F(LayoutTest, EmptyFolderListsTheLayoutsTried) {
  const std::string e = Error();
  EXPECT_EQ(e, dir_ +
                   ": not a drive folder I know (it holds nothing). Tried:\n"
                   "  pgloc v1 folder: needs can.csv and gnss.csv (or "
                   "gnss.json): no can.csv, no gnss.csv (spec: "
                   "docs/formats.md)\n"
                   "  smartLoc folder: needs a file ending in '_Input.txt': "
                   "none\n"
                   "  KITTI raw drive: needs an oxts/ folder: none\n"
                   "  EuRoC (for `pgloc vo`): needs mav0/: none\n"
                   "  the --can/--gnss pair: not given\n"
                   "  run 'pgloc run --help' for the input flags");
  EXPECT_EQ(e.find("plain variant"), std::string::npos);
}

TEST_F(LayoutTest, UnrelatedFilesAreNamed) {
  Touch("notes.txt");
  Touch("photo.jpg");
  const std::string e = Error();
  EXPECT_NE(e.find("(it holds notes.txt, photo.jpg)"), std::string::npos) << e;
}

TEST_F(LayoutTest, PglocFolderMissingCanSaysSo) {
  Touch("gnss.csv", "t,lat,lon\n");
  Touch("rtk.csv", "t,lat,lon\n");
  Touch("dataset.yaml", "name: x\n");
  const std::string e = Error();
  EXPECT_NE(e.find("pgloc v1 folder: needs can.csv and gnss.csv (or "
                   "gnss.json): can.csv is missing (it has gnss.csv, rtk.csv, "
                   "dataset.yaml)"),
            std::string::npos)
      << e;
}

TEST_F(LayoutTest, EurocFolderPointsToVo) {
  fs::create_directories(dir_ + "/mav0/cam0");
  LoadOptions o;
  o.gnss_file = "fixes.nmea";
  const std::string e = Error(o);
  EXPECT_NE(e.find("EuRoC: mav0/ found, but EuRoC has no GNSS or CAN: use it "
                   "with `pgloc vo`"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("the --can/--gnss pair: --gnss given, --can missing"),
            std::string::npos)
      << e;
}

TEST_F(LayoutTest, KnownLayoutsAreRecognised) {
  LoadOptions o;
  EXPECT_EQ(SniffDriveLayout(dir_, o).kind, DriveLayout::kUnknown);
  Touch("a_RTK_Input.txt");
  EXPECT_EQ(SniffDriveLayout(dir_, o).kind, DriveLayout::kSmartLocFolder);
  EXPECT_EQ(SniffDriveLayout(dir_ + "/a_RTK_Input.txt", o).kind,
            DriveLayout::kSmartLocFile);
  fs::create_directories(dir_ + "/oxts");
  EXPECT_EQ(SniffDriveLayout(dir_, o).kind, DriveLayout::kKittiRaw);
  Touch("can.csv");
  EXPECT_EQ(SniffDriveLayout(dir_, o).kind, DriveLayout::kPglocV1);
}

TEST_F(LayoutTest, AFileThatIsALogSaysWhichFlag) {
  Touch("fixes.nmea", "$GPGGA\n");
  auto d = LoadDrive(dir_ + "/fixes.nmea", LoadOptions());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("(this looks like a GNSS log: --gnss " +
                                      dir_ + "/fixes.nmea)"),
            std::string::npos)
      << d.status().message();
}

// Item 13: --gnss without --can names the missing half, not "--data".
TEST(CheckOneDriveTest, GnssWithoutCanNamesCan) {
  CommandOptions o;
  o.load.gnss_file = "log.nmea";
  const Status s = CheckOneDrive(o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("--gnss was given without --can"),
            std::string::npos)
      << s.message();
  o.load.gnss_file.clear();
  o.load.can_file = "can.csv";
  EXPECT_NE(CheckOneDrive(o).message().find("--can was given without --gnss"),
            std::string::npos);
  o.data = {"a", "b"};
  EXPECT_EQ(CheckOneDrive(o).message(),
            "run takes one drive, got 2: a, b (`pgloc eval` takes several)");
  o.data = {"a"};
  EXPECT_TRUE(CheckOneDrive(o).ok());
}

}  // namespace
}  // namespace pgloc
