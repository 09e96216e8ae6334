// Run folders: every ecosystem file is written and reads back; foreign logs
// (RTKLIB .pos, column-mapped CSV) give the same result as the pgloc drive.
#include "pipeline/outputs.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands/commands.h"
#include "common/angles.h"
#include "io/drive/pgloc_writer.h"
#include "io/export/g2o_io.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

int CountLines(const std::string& path, char skip_prefix = '#') {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != skip_prefix) ++n;
  return n;
}

TEST(OutputsTest, RunFolderHoldsEveryFormatAndNoTemporaryFile) {
  const auto suite = ShortSuite();
  auto drive = SimulateDrive(suite[6], SimOptions(), SuiteDriveSeed(1, 6));
  ASSERT_TRUE(drive.ok());
  auto r = RunDrive(*drive, RunOptions());
  ASSERT_TRUE(r.ok());
  const std::string dir = testutil::UniqueTempPath("pgloc_outputs").string();
  fs::remove_all(dir);
  ASSERT_TRUE(WriteRunOutputs(*r, RunOptions(), dir).ok());
  for (const char* f :
       {"trajectory.csv", "fixes.csv", "metrics.json", "table.md",
        "trajectory.tum", "trajectory.kitti", "trajectory.kitti.times",
        "map.geojson", "map.kml", "graph.g2o"}) {
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  const int poses = static_cast<int>(r->world_T_vehicle.size());
  // Issue 16 item 15: truth.kitti pairs with trajectory.kitti line by line,
  // and truth.tum has a heading (from the direction of travel), not yaw 0.
  EXPECT_EQ(CountLines(dir + "/truth.kitti"), poses);
  EXPECT_EQ(CountLines(dir + "/truth.kitti.times"), poses);
  {
    std::ifstream tum(dir + "/truth.tum");
    std::string line, comment;
    int rows = 0, facing = 0;
    while (std::getline(tum, line)) {
      if (line.rfind("# truth;", 0) == 0) comment = line;
      if (line.empty() || line[0] == '#') continue;
      double v[8];
      std::istringstream in(line);
      for (double& x : v) in >> x;
      ++rows;
      // Compare with the fused heading at the nearest pose time.
      size_t k = 0;
      while (k + 1 < r->t_s.size() && r->t_s[k] < v[0]) ++k;
      const double yaw = 2.0 * std::atan2(v[6], v[7]);
      if (std::abs(WrapAngle(yaw - r->world_T_vehicle[k].yaw_rad)) < 0.2)
        ++facing;
    }
    EXPECT_EQ(comment,
              "# truth; yaw from the direction of travel over 2 m, held "
              "through standstill");
    EXPECT_GT(facing, 0.9 * rows) << facing << " of " << rows;
  }
  EXPECT_EQ(CountLines(dir + "/trajectory.tum"), poses);
  EXPECT_EQ(CountLines(dir + "/trajectory.kitti"), poses);
  EXPECT_EQ(CountLines(dir + "/trajectory.kitti.times"), poses);
  auto g = ReadG2o(dir + "/graph.g2o");
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(g->nodes.size(), r->graph.nodes.size());
  EXPECT_EQ(g->edges.size(), r->graph.edges.size());
  fs::remove_all(dir);
}

// Issue 16 item 4: two drives with the same `name:` in one eval get a row
// and a folder each (name, name-2), not one overwriting the other; and a
// folder holding files that are not a pgloc run is never replaced.
TEST(OutputsTest, EvalGivesSameNameDrivesDistinctRowsAndFolders) {
  const std::string root =
      testutil::UniqueTempPath("pgloc_eval_twins").string();
  fs::remove_all(root);
  const auto suite = ShortSuite();
  auto a = SimulateDrive(suite[0], SimOptions(), SuiteDriveSeed(1, 0));
  auto b = SimulateDrive(suite[7], SimOptions(), SuiteDriveSeed(1, 7));
  ASSERT_TRUE(a.ok() && b.ok());
  b->name = a->name;
  ASSERT_TRUE(WritePglocDrive(*a, root + "/a", "").ok());
  ASSERT_TRUE(WritePglocDrive(*b, root + "/b", "").ok());
  CommandOptions o;
  o.data = {root + "/a", root + "/b"};
  o.out_dir = root + "/eval";
  std::ostringstream log;
  MetricTable t;
  const CommandResult res = EvalCommand(o, log, &t);
  ASSERT_TRUE(res.status.ok()) << res.status.message();
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].drive, a->name);
  EXPECT_EQ(t.rows[1].drive, a->name + "-2");
  EXPECT_NE(t.rows[0].gnss.prec_m, t.rows[1].gnss.prec_m);
  EXPECT_TRUE(fs::exists(root + "/eval/" + a->name + "/metrics.json"));
  EXPECT_TRUE(fs::exists(root + "/eval/" + a->name + "-2/metrics.json"));
  // Not a pgloc folder: refused, even with --overwrite, and left as it was.
  fs::create_directories(root + "/mine");
  std::ofstream(root + "/mine/thesis.tex") << "\\documentclass{article}";
  o.data = {root + "/a"};
  o.out_dir = root + "/mine";
  o.overwrite = true;
  const CommandResult refused = EvalCommand(o, log, nullptr);
  EXPECT_EQ(refused.status.message(),
            root +
                "/mine: exists and holds files that are not a pgloc run (a run "
                "folder is replaced as a whole); choose another --out");
  EXPECT_TRUE(fs::exists(root + "/mine/thesis.tex"));
  fs::remove_all(root);
}

// Issue 16 item 5: truth that does not overlap the drive in time is not a
// perfect score: n/a in table.md / table.csv, null in JSON, a warning naming
// both time ranges; an rtk.csv that is a directory or a FIFO is an I/O error.
TEST(OutputsTest, TruthWithoutOverlapIsNotAPerfectScore) {
  const auto suite = ShortSuite();
  auto drive = SimulateDrive(suite[0], SimOptions(), SuiteDriveSeed(1, 0));
  ASSERT_TRUE(drive.ok());
  ASSERT_FALSE(drive->truth.empty());
  for (TruthSample& s : drive->truth) s.t_s += 1e5;  // a day later
  auto r = RunDrive(*drive, RunOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->fused.metrics.scored());
  EXPECT_FALSE(r->gnss.metrics.scored());
  std::string warning;
  for (const auto& w : r->warnings)
    if (w.find("no overlap") != std::string::npos) warning = w;
  char want[160];
  std::snprintf(want, sizeof(want),
                "truth covers t = %.3f .. %.3f s, the fix epochs t = ",
                drive->truth.front().t_s, drive->truth.back().t_s);
  EXPECT_EQ(warning.rfind(want, 0), 0u) << warning;
  EXPECT_NE(warning.find("no overlap, nothing scored; Max/Acc/Prec are n/a"),
            std::string::npos)
      << warning;

  const std::string json = MetricsJson(*r, RunOptions());
  EXPECT_NE(json.find("\"fused\":{\"max\":null,\"acc\":null,\"prec\":null,"
                      "\"rmse\":null,\"mean_east\":null,\"mean_north\":null,"
                      "\"n\":0,"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"improvement_percent\":{\"max\":null,\"acc\":null,"
                      "\"prec\":null}"),
            std::string::npos)
      << json;
  MetricTable t;
  t.rows.push_back(ToTableRow(*r, "g2"));
  const std::string md = TableMarkdown(t, "x");
  EXPECT_NE(md.find("| " + r->name + " | n/a | n/a | n/a | n/a | n/a | n/a |"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("0.00"), std::string::npos) << md;
  const std::string csv = TableCsv(t);
  EXPECT_NE(csv.find(r->name + ",g2,n/a,n/a,n/a,n/a,0,"), std::string::npos)
      << csv;
  EXPECT_NE(
      TableJson(t).find("\"gnss\":{\"max\":null,\"acc\":null,\"prec\":null,"
                        "\"rmse\":null,\"n\":0}"),
      std::string::npos)
      << TableJson(t);

  // A scored drive beside it: the average is over the scored one only.
  auto scored =
      RunDrive(*SimulateDrive(suite[0], SimOptions(), SuiteDriveSeed(1, 0)),
               RunOptions());
  ASSERT_TRUE(scored.ok());
  t.rows.push_back(ToTableRow(*scored, "g2"));
  const auto avg = t.Averages();
  EXPECT_DOUBLE_EQ(avg[1].prec_m, scored->fused.metrics.prec_m);

  // rtk.csv as a directory, then as a FIFO (never opened: no hang).
  const std::string dir = testutil::UniqueTempPath("pgloc_rtk_kind").string();
  fs::remove_all(dir);
  ASSERT_TRUE(WritePglocDrive(*drive, dir, "").ok());
  fs::remove(dir + "/rtk.csv");
  fs::create_directory(dir + "/rtk.csv");
  auto as_dir = LoadDrive(dir, LoadOptions());
  ASSERT_FALSE(as_dir.ok());
  EXPECT_EQ(as_dir.status().code(), StatusCode::kIoError);
  EXPECT_EQ(as_dir.status().message(),
            dir +
                "/rtk.csv: is a directory, expected the truth CSV (or no "
                "rtk.csv at all)");
  fs::remove(dir + "/rtk.csv");
  ASSERT_EQ(::mkfifo((dir + "/rtk.csv").c_str(), 0600), 0);
  auto as_fifo = LoadDrive(dir, LoadOptions());
  ASSERT_FALSE(as_fifo.ok());
  EXPECT_EQ(
      as_fifo.status().message(),
      dir +
          "/rtk.csv: is a FIFO, expected the truth CSV (or no rtk.csv at all)");
  fs::remove_all(dir);
}

TEST(OutputsTest, RtklibPosAndMappedCsvGiveTheSameDriveAsPglocFormat) {
  const std::string n = std::string(PGLOC_SHARED_DIR) + "/datasets/ppc-nagoya";
  if (!fs::exists(n)) GTEST_SKIP() << "no ../shared: " << n;
  auto a = LoadDrive(n + "/pgloc", LoadOptions());
  LoadOptions lo;
  lo.can_file = n + "/pgloc/can.csv";
  lo.gnss_file = n + "/rover_1Hz_spp.pos";
  lo.truth_file = n + "/pgloc/rtk.csv";
  auto b = LoadDrive("", lo);
  ASSERT_TRUE(a.ok() && b.ok()) << b.status().message();
  ASSERT_EQ(a->gnss.size(), b->gnss.size());
  ASSERT_EQ(a->can.size(), b->can.size());
  auto ra = RunDrive(*a, RunOptions());
  auto rb = RunDrive(*b, RunOptions());
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_NEAR(ra->fused.metrics.prec_m, rb->fused.metrics.prec_m, 1e-3);
  EXPECT_NEAR(ra->gnss.metrics.max_m, rb->gnss.metrics.max_m, 1e-3);
}

}  // namespace
}  // namespace pgloc

namespace pgloc {
namespace {

// The G1/G2 switches are in metrics.json's options, beside the other graph
// options, so runs that differ only in them can be told apart.
TEST(OutputsTest, MetricsJsonNamesTheGnssNodeStartAndHeadingInformation) {
  DriveResult r;
  r.name = "d";
  RunOptions o;
  auto options = [&]() {
    return nlohmann::json::parse(MetricsJson(r, o)).at("options");
  };
  EXPECT_EQ(options().at("gnss_node_start"), "vehicle");
  EXPECT_EQ(options().at("gnss_heading_information").get<double>(), 0.0);
  o.graph.gnss_node_start = GraphOptions::GnssNodeStart::kReading;
  o.graph.gnss_heading_information = 2500.0;
  EXPECT_EQ(options().at("gnss_node_start"), "reading");
  EXPECT_EQ(options().at("gnss_heading_information").get<double>(), 2500.0);
  EXPECT_EQ(options().at("gnss_loss_scale").get<double>(), 3.0);
}

}  // namespace
}  // namespace pgloc

namespace pgloc {
namespace {

// metrics.json's "timing": `pgloc run` times every phase of the drive; the
// phases are wall times, so only their presence and signs are asserted
// (no timed test), and a result that was not timed (a streamed run) has no
// "timing" rather than zeros that look measured.
TEST(OutputsTest, RunMetricsJsonHasEveryPhaseOfTheDrive) {
  const std::string root = testutil::UniqueTempPath("pgloc_timing").string();
  fs::remove_all(root);
  const auto suite = ShortSuite();
  auto drive = SimulateDrive(suite[0], SimOptions(), SuiteDriveSeed(1, 0));
  ASSERT_TRUE(drive.ok());
  ASSERT_TRUE(WritePglocDrive(*drive, root + "/drive", "").ok());
  CommandOptions o;
  o.data = {root + "/drive"};
  o.out_dir = root + "/run";
  std::ostringstream log;
  const CommandResult res = RunCommand(o, log);
  ASSERT_TRUE(res.status.ok()) << res.status.message();
  std::ifstream in(root + "/run/metrics.json");
  const nlohmann::ordered_json timing =
      nlohmann::ordered_json::parse(in).at("timing");
  std::vector<std::string> keys;
  for (const auto& [key, value] : timing.items()) {
    keys.push_back(key);
    EXPECT_GE(value.get<double>(), 0.0) << key;
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"load_s", "spp_s", "graph_s",
                                            "solve_s", "eval_s", "outputs_s"}));
  // Work was done in each of these phases; receiver fixes need no SPP.
  for (const char* busy : {"load_s", "graph_s", "solve_s", "outputs_s"})
    EXPECT_GT(timing.at(busy).get<double>(), 0.0) << busy;
  EXPECT_EQ(timing.at("spp_s").get<double>(), 0.0);

  DriveResult untimed;
  untimed.name = "d";
  EXPECT_FALSE(nlohmann::json::parse(MetricsJson(untimed, RunOptions()))
                   .contains("timing"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace pgloc
