#include "io/gnss/smartloc_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/test_support.h"

namespace pgloc {
namespace {

const std::string kDataDir = std::string(PGLOC_TEST_DATA_DIR) + "/smartloc";

// Writes `contents` to a fresh file in the test temp dir; returns its path.
std::string WriteTemp(const std::string& name, const std::string& contents) {
  const std::string path =
      (testutil::UniqueTempPath("pgloc_smartloc_reader_test") / name).string();
  testutil::WriteFile(path, contents);
  return path;
}

const char kOdom0[] =
    "odom3 0 5.85 0 0 0 0 -0.0059 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06  \n";
const char kRange0[] =
    "pseudorange3 0 19949087.65 25 14567933.9 2809850.9 21875628.0 12 1 85.1 "
    "49  \n";

TEST(SmartLocReaderTest, ReadsFixtureExactly) {
  StatusOr<Drive> drive =
      ReadSmartLoc(kDataDir + "/Tiny_Input.txt", kDataDir + "/Tiny_GT.txt");
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_EQ(drive->name, "smartloc-Tiny_Input");
  EXPECT_EQ(drive->source, kDataDir + "/Tiny_Input.txt");
  EXPECT_TRUE(drive->gnss.empty());
  EXPECT_FALSE(drive->utm_zone.has_value());

  ASSERT_EQ(drive->can.size(), 3u);
  EXPECT_EQ(drive->can[0].t_s, 0.0);
  EXPECT_EQ(drive->can[0].speed_mps, 5.85);
  EXPECT_EQ(drive->can[0].yaw_rate_radps, -0.0059341194567807);
  EXPECT_EQ(drive->can[1].t_s, 0.29999995231628);
  EXPECT_EQ(drive->can[1].speed_mps, 6.0777777777778);          // vx, not vy/vz
  EXPECT_EQ(drive->can[1].yaw_rate_radps, -0.016929693744345);  // wz
  EXPECT_EQ(drive->can[2].yaw_rate_radps, 0.014486232791553);

  // 3 + 2 + 1 pseudoranges at three time stamps.
  ASSERT_EQ(drive->pseudoranges.size(), 3u);
  const PseudorangeEpoch& e0 = drive->pseudoranges[0];
  EXPECT_EQ(e0.t_s, 0.0);
  ASSERT_EQ(e0.ranges.size(), 3u);
  EXPECT_EQ(e0.ranges[0].range_m, 19949087.65382);
  EXPECT_EQ(e0.ranges[0].variance_m2, 25.0);
  EXPECT_EQ(e0.ranges[0].sat_ecef_m[0], 14567933.924248);
  EXPECT_EQ(e0.ranges[0].sat_ecef_m[1], 2809850.9686675);
  EXPECT_EQ(e0.ranges[0].sat_ecef_m[2], 21875628.068424);
  EXPECT_EQ(e0.ranges[0].sat_id, 12);
  EXPECT_EQ(e0.ranges[0].system, 1);
  EXPECT_EQ(e0.ranges[0].elevation_deg, 85.146780644512);
  EXPECT_EQ(e0.ranges[0].cn0_dbhz, 49.0);
  EXPECT_EQ(e0.ranges[1].sat_id, 320);
  EXPECT_EQ(e0.ranges[1].system, 4);
  EXPECT_EQ(e0.ranges[1].variance_m2, 64.0);
  EXPECT_EQ(e0.ranges[2].sat_id, 302);
  EXPECT_EQ(e0.ranges[2].sat_ecef_m[0], -5941116.7502364);
  EXPECT_EQ(e0.ranges[2].cn0_dbhz, 28.0);  // last field, no trailing space

  const PseudorangeEpoch& e1 = drive->pseudoranges[1];
  EXPECT_EQ(e1.t_s, 0.29999995231628);
  ASSERT_EQ(e1.ranges.size(), 2u);
  EXPECT_EQ(e1.ranges[1].range_m, 22478311.25);
  EXPECT_EQ(e1.ranges[1].sat_id, 19);
  EXPECT_EQ(e1.ranges[1].elevation_deg, 30.25);

  const PseudorangeEpoch& e2 = drive->pseudoranges[2];
  EXPECT_EQ(e2.t_s, 0.5);
  ASSERT_EQ(e2.ranges.size(), 1u);
  EXPECT_EQ(e2.ranges[0].variance_m2, 0.0);  // given as 0 = not given

  // Truth: ECEF -> geodetic (reference from an independent Bowring
  // iteration).
  ASSERT_EQ(drive->truth.size(), 3u);
  EXPECT_EQ(drive->truth[0].t_s, 0.0);
  EXPECT_NEAR(drive->truth[0].lat_deg, 52.504570066780985, 1e-9);
  EXPECT_NEAR(drive->truth[0].lon_deg, 13.373662770831217, 1e-9);
  EXPECT_NEAR(drive->truth[0].alt_m, 76.0109337111935, 1e-4);
  EXPECT_EQ(drive->truth[2].t_s, 0.5);
  ASSERT_FALSE(drive->notes.empty());
}

TEST(SmartLocReaderTest, TruthIsOptional) {
  StatusOr<Drive> drive = ReadSmartLoc(kDataDir + "/Tiny_Input.txt", "");
  ASSERT_TRUE(drive.ok()) << drive.status().message();
  EXPECT_TRUE(drive->truth.empty());
  EXPECT_EQ(drive->pseudoranges.size(), 3u);
}

TEST(SmartLocReaderTest, FolderFindsPlainAndRtkVariant) {
  StatusOr<Drive> plain = ReadSmartLocFolder(kDataDir, "");
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  EXPECT_EQ(plain->name, "smartloc-Tiny_Input");
  EXPECT_EQ(plain->source, kDataDir);
  EXPECT_EQ(plain->truth.size(), 3u);
  EXPECT_EQ(plain->pseudoranges.size(), 3u);

  StatusOr<Drive> rtk = ReadSmartLocFolder(kDataDir, "RTK");
  ASSERT_TRUE(rtk.ok()) << rtk.status().message();
  EXPECT_EQ(rtk->name, "smartloc-Tiny_RTK_Input");
  ASSERT_EQ(rtk->pseudoranges.size(), 1u);
  EXPECT_EQ(rtk->pseudoranges[0].ranges[0].sat_id, 2);
  EXPECT_TRUE(rtk->truth.empty());  // no Tiny_RTK_GT.txt: a note, no error
  bool noted = false;
  for (const auto& n : rtk->notes) {
    noted |= n.find("Tiny_RTK_GT.txt") != std::string::npos;
  }
  EXPECT_TRUE(noted);
}

TEST(SmartLocReaderTest, FolderErrors) {
  StatusOr<Drive> none = ReadSmartLocFolder(kDataDir, "FOO");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find("_FOO_Input.txt"), std::string::npos);

  EXPECT_EQ(ReadSmartLocFolder(kDataDir + "/nope", "").status().code(),
            StatusCode::kNotFound);

  const testutil::TempDir two_inputs("pgloc_smartloc_two_inputs");
  two_inputs.Write("A_Input.txt", kOdom0);
  two_inputs.Write("B_Input.txt", kOdom0);
  const std::string dir = two_inputs.str();
  StatusOr<Drive> two = ReadSmartLocFolder(dir, "");
  ASSERT_FALSE(two.ok());
  EXPECT_EQ(two.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(two.status().message().find("A_Input.txt"), std::string::npos);
  EXPECT_NE(two.status().message().find("B_Input.txt"), std::string::npos);
}

TEST(SmartLocReaderTest, MissingFileIsNotFound) {
  StatusOr<Drive> d = ReadSmartLoc(kDataDir + "/missing_Input.txt", "");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kNotFound);
  StatusOr<Drive> g =
      ReadSmartLoc(kDataDir + "/Tiny_Input.txt", kDataDir + "/missing_GT.txt");
  ASSERT_FALSE(g.ok());
  EXPECT_EQ(g.status().code(), StatusCode::kNotFound);
  EXPECT_NE(g.status().message().find("missing_GT.txt"), std::string::npos);
}

struct Malformed {
  const char* name;
  bool truth_file;  // write as the GT file instead of the input file
  std::string contents;
  int line;            // expected line in the message
  const char* column;  // expected column name; "" = none
  const char* reason;  // expected part of the reason
};

class SmartLocMalformedTest : public ::testing::TestWithParam<Malformed> {};

TEST_P(SmartLocMalformedTest, NamesFileLineAndField) {
  const Malformed& c = GetParam();
  const std::string path =
      WriteTemp(std::string(c.name) + (c.truth_file ? "_GT.txt" : "_Input.txt"),
                c.contents);
  StatusOr<Drive> d = c.truth_file
                          ? ReadSmartLoc(kDataDir + "/Tiny_Input.txt", path)
                          : ReadSmartLoc(path, "");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kDataError);
  const std::string& msg = d.status().message();
  std::string where = path;
  if (c.line > 0) where += ":" + std::to_string(c.line);
  where += ": ";
  if (*c.column != '\0') where += "column '" + std::string(c.column) + "': ";
  EXPECT_EQ(msg.rfind(where, 0), 0u) << msg << "\nexpected prefix: " << where;
  EXPECT_NE(msg.find(c.reason), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    AllCases, SmartLocMalformedTest,
    ::testing::Values(
        Malformed{"unknown_type", false, std::string(kOdom0) + "gps3 0 1 2 3\n",
                  2, "record type", "unknown record type 'gps3'"},
        Malformed{"point_in_input", false,
                  std::string(kOdom0) + "\n" +
                      "point3 0 3785108 899901 5037234 0 0 0 0 0 0 0 0 0\n",
                  3, "record type", "unknown record type 'point3'"},
        Malformed{"few_range_fields", false,
                  "pseudorange3 0 2e7 25 1e7 1e7 1e7 12 1 45\n", 1,
                  "carrier-to-noise density ratio", "needs 11 fields"},
        Malformed{"few_odom_fields", false,
                  std::string(kOdom0) + "odom3 0.2 1 0 0 0 0 0.1 0.0025\n", 2,
                  "covariance velocity Y-Axis", "line has 9"},
        Malformed{"many_range_fields", false,
                  "pseudorange3 0 2e7 25 1e7 1e7 1e7 12 1 45 40 7\n", 1, "",
                  "has 11 fields, line has 12"},
        Malformed{"range_not_numeric", false,
                  std::string(kRange0) +
                      "pseudorange3 0 2e7x 25 1e7 1e7 1e7 13 1 45 40\n",
                  2, "pseudorange mean", "not a number: '2e7x'"},
        Malformed{"time_not_numeric", false,
                  "odom3 zero 5.85 0 0 0 0 0 0 0 0 0 0 0\n", 1, "time stamp",
                  "not a number"},
        Malformed{"variance_nan", false,
                  "pseudorange3 0 2e7 nan 1e7 1e7 1e7 12 1 45 40\n", 1,
                  "pseudorange covariance", "not finite: 'nan'"},
        Malformed{"speed_inf", false,
                  std::string(kOdom0) + "odom3 0.2 inf 0 0 0 0 0 0 0 0 0 0 0\n",
                  2, "velocity X-Axis", "not finite: 'inf'"},
        Malformed{"sat_z_inf", false,
                  "pseudorange3 0 2e7 25 1e7 1e7 -inf 12 1 45 40\n", 1,
                  "satellite position ECEF-Z", "not finite"},
        Malformed{"negative_variance", false,
                  "pseudorange3 0 2e7 -25 1e7 1e7 1e7 12 1 45 40\n", 1,
                  "pseudorange covariance", "negative variance"},
        Malformed{"fractional_id", false,
                  "pseudorange3 0 2e7 25 1e7 1e7 1e7 12.5 1 45 40\n", 1,
                  "satellite ID", "not an integer"},
        Malformed{"unknown_system", false,
                  "pseudorange3 0 2e7 25 1e7 1e7 1e7 12 3 45 40\n", 1,
                  "satellite System", "unknown system 3"},
        Malformed{"odom_time_backwards", false,
                  "odom3 1 5 0 0 0 0 0 0 0 0 0 0 0\n"
                  "odom3 0.5 5 0 0 0 0 0 0 0 0 0 0 0\n",
                  2, "time stamp", "time goes backwards"},
        Malformed{"range_time_backwards", false,
                  std::string(kOdom0) +
                      "pseudorange3 2 2e7 25 1e7 1e7 1e7 12 1 45 40\n"
                      "pseudorange3 2 2e7 25 1e7 1e7 1e7 13 1 45 40\n"
                      "\n"
                      "pseudorange3 1.5 2e7 25 1e7 1e7 1e7 12 1 45 40\n",
                  5, "time stamp", "previous pseudorange3 at line 3"},
        Malformed{"empty", false, "", 0, "", "empty file"},
        Malformed{"blank_only", false, "\n   \n\t\n", 0, "", "empty file"},
        Malformed{"truth_empty", true, "", 0, "", "empty file"},
        Malformed{"truth_type", true,
                  std::string("point3 0 3785108 899901 5037234 0 0 0 0 0 0 0 "
                              "0 0\n") +
                      kOdom0,
                  2, "record type", "ground truth files hold point3"},
        Malformed{"truth_y", true,
                  "point3 0 3785108 8999O1 5037234 0 0 0 0 0 0 0 0 0\n", 1,
                  "ego position ECEF-Y", "not a number: '8999O1'"},
        Malformed{"truth_few", true, "point3 0 3785108 899901 5037234\n", 1,
                  "covariance matrix 3x3 element 1", "needs 14 fields"},
        Malformed{"truth_backwards", true,
                  "point3 1 3785108 899901 5037234 0 0 0 0 0 0 0 0 0\n"
                  "point3 0 3785108 899901 5037234 0 0 0 0 0 0 0 0 0\n",
                  2, "time stamp", "time goes backwards"}),
    [](const ::testing::TestParamInfo<Malformed>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace pgloc
