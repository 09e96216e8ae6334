// The streamed hopping run (issue 4) against the batch one: on seeded
// simulated drives written to disk, the same trajectory, window-final
// trajectory and fixes files byte for byte and the same metrics (Prec to
// 1e-9: one pass instead of two); bad input fails with the file, line and
// column and leaves no output file.
#include "pipeline/stream_run.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/drive/pgloc_reader.h"
#include "pipeline/outputs.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// A per-process scratch folder (tests may run concurrently).
class StreamRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("pgloc_stream_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Simulates short-suite drive `index` (seed 1) into dir_/sim.
  std::string Simulate(int index) {
    std::vector<std::string> dirs;
    const auto suite = ShortSuite();
    std::vector<DriveProfile> one = {suite[index]};
    EXPECT_TRUE(
        WriteSuite(one, SimOptions(), 1 + index, dir_ + "/sim", &dirs).ok());
    return dirs.at(0);
  }

  void ExpectSameMetrics(const Metrics& a, const Metrics& b) {
    EXPECT_EQ(a.n, b.n);
    // Same sums in the same order: bit-identical.
    EXPECT_EQ(a.max_m, b.max_m);
    EXPECT_EQ(a.acc_m, b.acc_m);
    EXPECT_EQ(a.rmse_m, b.rmse_m);
    EXPECT_EQ(a.mean_east_m, b.mean_east_m);
    EXPECT_EQ(a.mean_north_m, b.mean_north_m);
    // One pass (shifted sums) instead of ComputeMetrics' two.
    EXPECT_NEAR(a.prec_m, b.prec_m, 1e-9 * std::max(1.0, a.prec_m));
  }

  // Batch (LoadDrive + RunDrive + WriteRunOutputs) and streamed runs of
  // `drive` under `o` give the same files and figures.
  void ExpectSameAsBatch(const std::string& drive, const RunOptions& o) {
    auto d = LoadDrive(drive, LoadOptions());
    ASSERT_TRUE(d.ok()) << d.status().message();
    auto batch = RunDrive(*d, o);
    ASSERT_TRUE(batch.ok()) << batch.status().message();
    const std::string bdir = dir_ + "/batch", sdir = dir_ + "/stream";
    fs::remove_all(bdir);
    fs::remove_all(sdir);
    ASSERT_TRUE(WriteRunOutputs(*batch, o, bdir).ok());
    auto stream = StreamHoppingRun(drive, LoadOptions(), o, sdir);
    ASSERT_TRUE(stream.ok()) << stream.status().message();
    for (const char* f :
         {"trajectory.csv", "trajectory_window_final.csv", "fixes.csv"}) {
      const std::string a = testutil::ReadFile(bdir + "/" + f),
                        b = testutil::ReadFile(sdir + "/" + f);
      EXPECT_FALSE(a.empty()) << f;
      EXPECT_TRUE(a == b) << f << " differs";
    }
    for (const auto& e : fs::directory_iterator(sdir))
      EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
    const DriveResult& s = *stream;
    ExpectSameMetrics(batch->gnss.metrics, s.gnss.metrics);
    ExpectSameMetrics(batch->fused.metrics, s.fused.metrics);
    ExpectSameMetrics(batch->window_final.metrics, s.window_final.metrics);
    EXPECT_EQ(batch->gnss.skipped_no_truth, s.gnss.skipped_no_truth);
    EXPECT_EQ(batch->uninitialised_epochs, s.uninitialised_epochs);
    EXPECT_EQ(batch->accepted, s.accepted);
    EXPECT_EQ(batch->rejected, s.rejected);
    EXPECT_EQ(batch->vehicle_nodes, s.vehicle_nodes);
    EXPECT_EQ(batch->graph_nodes, s.graph_nodes);
    EXPECT_EQ(batch->graph_edges, s.graph_edges);
    EXPECT_EQ(batch->standstill_edges, s.standstill_edges);
    EXPECT_EQ(batch->gap_edges, s.gap_edges);
    EXPECT_EQ(batch->distance_m, s.distance_m);
    EXPECT_EQ(batch->hopping.windows, s.hopping.windows);
    EXPECT_EQ(batch->hopping.iterations, s.hopping.iterations);
    EXPECT_EQ(batch->hopping.updates, s.hopping.updates);
    EXPECT_EQ(batch->hopping.unusable_iterations,
              s.hopping.unusable_iterations);
    EXPECT_EQ(batch->solver.method, s.solver.method);
    EXPECT_EQ(batch->solver.message, s.solver.message);
    EXPECT_EQ(batch->solver.converged, s.solver.converged);
    EXPECT_EQ(batch->warnings, s.warnings);
    EXPECT_EQ(batch->name, s.name);
    EXPECT_EQ(batch->zone.ToString(), s.zone.ToString());
  }

  std::string dir_;
};

RunOptions Hopping(GraphModel model) {
  RunOptions o;
  o.mode = BackEnd::kHopping;
  o.graph.model = model;
  return o;
}

TEST_F(StreamRunTest, SameAsBatchOnASimulatedDriveForEveryModel) {
  const std::string drive = Simulate(1);  // urban canyon, rural
  for (GraphModel m : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    SCOPED_TRACE(GraphModelName(m));
    ExpectSameAsBatch(drive, Hopping(m));
  }
}

TEST_F(StreamRunTest, SameAsBatchUnderThePaperSchemeAndMarginalisation) {
  const std::string drive = Simulate(0);  // highway, underpasses
  RunOptions paper = Hopping(GraphModel::kG2);
  paper.hopping.fix_batch = 0;
  paper.gate.mode = GateMode::kAnd;
  paper.graph.estimate_yaw_rate_bias = false;
  paper.odometry.drift_correlation_m = 0.0;
  paper.odometry.yaw_correlation_s = 0.0;
  ExpectSameAsBatch(drive, paper);
  RunOptions marg = Hopping(GraphModel::kG2);
  marg.hopping.window_start = WindowStart::kMarginalize;
  marg.hopping.window_m = 500.0;  // many windows
  marg.hopping.kept_m = 100.0;
  ExpectSameAsBatch(drive, marg);
}

TEST_F(StreamRunTest, SameAsBatchWhenTheWindowNeverStarts) {
  const std::string drive = Simulate(3);
  RunOptions o = Hopping(GraphModel::kG2);
  o.init_heading_distance_m = 1e7;  // no two fixes that far apart
  ExpectSameAsBatch(drive, o);
}

// Truth that does not overlap the drive in time (issue 16 item 5): n/a
// metrics and the same warning naming both time ranges as the batch run.
TEST_F(StreamRunTest, TruthWithoutOverlapWarnsAsTheBatchRun) {
  const std::string drive = Simulate(0);
  {
    std::ifstream in(drive + "/rtk.csv");
    std::ostringstream shifted;
    std::string line;
    bool header_seen = false;
    while (std::getline(in, line)) {
      // Comments, blank lines and the header line stay as they are.
      if (line.empty() || line[0] == '#' || !header_seen) {
        if (!line.empty() && line[0] != '#') header_seen = true;
        shifted << line << "\n";
        continue;
      }
      const size_t comma = line.find(',');
      ASSERT_NE(comma, std::string::npos) << line;
      char t[64];
      std::snprintf(t, sizeof(t), "%.3f",
                    std::stod(line.substr(0, comma)) + 1e5);  // a day later
      shifted << t << line.substr(comma) << "\n";
    }
    std::ofstream(drive + "/rtk.csv") << shifted.str();
  }
  RunOptions o;
  o.mode = BackEnd::kHopping;
  auto d = LoadDrive(drive, LoadOptions());
  ASSERT_TRUE(d.ok()) << d.status().message();
  auto batch = RunDrive(*d, o);
  ASSERT_TRUE(batch.ok()) << batch.status().message();
  auto stream = StreamHoppingRun(drive, LoadOptions(), o, dir_ + "/stream");
  ASSERT_TRUE(stream.ok()) << stream.status().message();
  auto overlap = [](const DriveResult& r) {
    for (const auto& w : r.warnings)
      if (w.find("no overlap, nothing scored") != std::string::npos) return w;
    return std::string();
  };
  EXPECT_FALSE(stream->fused.metrics.scored());
  EXPECT_NE(overlap(*batch), "");
  EXPECT_EQ(overlap(*stream), overlap(*batch));
}

// No utm_zone and no fix: the zone vote (ChooseDriveZone) has nothing to
// count; both runs stop with the reader's error naming gnss.csv, and the
// streamed run leaves no output file.
TEST_F(StreamRunTest, NoFixStopsAsTheBatchRun) {
  const std::string drive = Simulate(0);
  auto rewrite = [&](const std::string& file, auto edit) {
    std::ifstream in(drive + "/" + file);
    std::ostringstream out;
    std::string line;
    while (std::getline(in, line)) out << edit(line) << "\n";
    in.close();
    std::ofstream(drive + "/" + file) << out.str();
  };
  rewrite("dataset.yaml", [](const std::string& line) {
    return line.rfind("utm_zone:", 0) == 0 ? std::string() : line;
  });
  // Every gnss.csv row becomes mode 1 (no fix): t,lat,...,epv,mode,ns.
  rewrite("gnss.csv", [](const std::string& line) {
    if (line.empty() || line[0] == '#' || line[0] == 't') return line;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) f.push_back(c);
    EXPECT_EQ(f.size(), 9u) << line;
    f.at(7) = "1";
    std::string joined;
    for (size_t i = 0; i < f.size(); ++i) joined += (i ? "," : "") + f[i];
    return joined;
  });
  auto d = LoadDrive(drive, LoadOptions());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("gnss.csv: column 'mode': file has no "
                                      "fixes: all 354 rows have mode < 2"),
            std::string::npos)
      << d.status().message();
  RunOptions o;
  o.mode = BackEnd::kHopping;
  auto stream = StreamHoppingRun(drive, LoadOptions(), o, dir_ + "/stream");
  ASSERT_FALSE(stream.ok());
  EXPECT_EQ(stream.status().code(), d.status().code());
  EXPECT_EQ(stream.status().message(), d.status().message());
  EXPECT_FALSE(fs::exists(dir_ + "/stream/trajectory.csv"));
}

TEST_F(StreamRunTest, BadRowNamesFileLineColumnAndLeavesNoOutput) {
  const std::string drive = Simulate(2);
  // Spoil a CAN row in the middle of the drive.
  std::ifstream in(drive + "/can.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  ASSERT_GT(lines.size(), 2000u);
  const size_t bad = lines.size() / 2;
  lines[bad] = "abc,1,0";
  {
    std::ofstream out(drive + "/can.csv");
    for (const auto& l : lines) out << l << "\n";
  }
  const std::string out_dir = dir_ + "/out";
  auto r =
      StreamHoppingRun(drive, LoadOptions(), Hopping(GraphModel::kG2), out_dir);
  ASSERT_FALSE(r.ok());
  const std::string msg = r.status().message();
  EXPECT_NE(msg.find("can.csv:" + std::to_string(bad + 1)), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("'t'"), std::string::npos) << msg;
  // The message is the batch run's, with the same --bad_rows=skip hint.
  auto d = LoadDrive(drive, LoadOptions());
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(), msg);
  EXPECT_NE(msg.find(" (use --bad_rows=skip to skip such rows)"),
            std::string::npos);
  if (fs::exists(out_dir)) {
    EXPECT_TRUE(fs::is_empty(out_dir));
  }
  // Skipping bad rows: the same result and warnings as the batch run.
  LoadOptions skip;
  skip.bad_rows.skip = true;
  auto sd = LoadDrive(drive, skip);
  ASSERT_TRUE(sd.ok());
  auto batch = RunDrive(*sd, Hopping(GraphModel::kG2));
  ASSERT_TRUE(batch.ok());
  auto s = StreamHoppingRun(drive, skip, Hopping(GraphModel::kG2), out_dir);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(batch->warnings, s->warnings);
  EXPECT_EQ(batch->fused.metrics.max_m, s->fused.metrics.max_m);
}

TEST_F(StreamRunTest, RefusesWhatItDoesNotStream) {
  const std::string drive = Simulate(4);
  RunOptions global;
  EXPECT_FALSE(
      StreamHoppingRun(drive, LoadOptions(), global, dir_ + "/o").ok());
  LoadOptions foreign;
  foreign.vo_file = drive + "/vo.csv";
  EXPECT_FALSE(
      StreamHoppingRun(drive, foreign, Hopping(GraphModel::kG2), dir_ + "/o")
          .ok());
  RunOptions svo = Hopping(GraphModel::kG2);
  svo.odometry_source = OdometrySource::kSvoCan;
  EXPECT_FALSE(StreamHoppingRun(drive, LoadOptions(), svo, dir_ + "/o").ok());
}

}  // namespace
}  // namespace pgloc
