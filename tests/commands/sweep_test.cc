// Sweep output is complete, and shards merged equal an unsharded run.
#include "commands/sweep.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <set>
#include <sstream>
#include <vector>

#include "io/drive/pgloc_writer.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

class SweepTest : public testutil::TempDirTest {
 protected:
  void SetUp() override {
    const auto suite = ShortSuite();
    auto d = SimulateDrive(suite[5], SimOptions(), SuiteDriveSeed(1, 5));
    ASSERT_TRUE(d.ok());
    drive_ = root_ + "/drive";
    ASSERT_TRUE(WritePglocDrive(*d, drive_, "test drive").ok());
  }
  CommandOptions Options(const std::string& out) {
    CommandOptions o;
    o.data = {drive_};
    o.out_dir = root_ + "/" + out;
    return o;
  }
  // One folder per test (ctest runs tests in parallel processes).
  const std::string root_ = dir_.string();
  std::string drive_;
};

// The same configurations with the same positioning (deterministic; the
// timings are not compared).
void ExpectSameRows(const std::vector<SweepRow>& got,
                    const std::vector<SweepRow>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].window_m, want[i].window_m);
    EXPECT_EQ(got[i].batch_m, want[i].batch_m);
    EXPECT_EQ(got[i].online.prec_m, want[i].online.prec_m);
    EXPECT_EQ(got[i].window_final.max_m, want[i].window_final.max_m);
    EXPECT_EQ(got[i].iterations, want[i].iterations);
  }
}

TEST_F(SweepTest, CompleteAndShardsMergeToTheSameRows) {
  SweepOptions sw;
  sw.window_m = {600, 1200};
  sw.batch_m = {40, 100, 300};
  sw.kept_m = {200};
  sw.jobs = 2;
  std::ostringstream log;
  ASSERT_TRUE(SweepCommand(Options("all"), sw, log).status.ok()) << log.str();
  auto all = ReadSweepCsv(root_ + "/all/sweep.csv");
  ASSERT_TRUE(all.ok()) << all.status().message();
  ASSERT_EQ(all->size(), 6u);  // 2 w x 3 b x 1 l x 1 drive
  for (const auto& r : *all) {
    EXPECT_GT(r.online.n, 100);
    EXPECT_GT(r.iterations, 0);
    EXPECT_GT(r.update_rate_hz, 0.0);
  }
  for (int k = 1; k <= 3; ++k) {
    SweepOptions part = sw;
    part.shard_index = k;
    part.shard_count = 3;
    ASSERT_TRUE(SweepCommand(Options("shard" + std::to_string(k)), part, log)
                    .status.ok());
  }
  ASSERT_TRUE(
      MergeCommand({root_ + "/shard1", root_ + "/shard2", root_ + "/shard3"},
                   root_ + "/merged", log)
          .status.ok());
  auto merged = ReadSweepCsv(root_ + "/merged/sweep.csv");
  ASSERT_TRUE(merged.ok());
  ExpectSameRows(*merged, *all);
  // Resume: a second run finds every configuration done.
  std::ostringstream again;
  ASSERT_TRUE(SweepCommand(Options("all"), sw, again).status.ok());
  EXPECT_NE(again.str().find("6 already done"), std::string::npos)
      << again.str();
}

// Fault injection: a sweep killed (SIGKILL) part-way keeps its finished
// configurations, and resuming gives the same rows as an uninterrupted run.
TEST_F(SweepTest, KilledSweepResumesToTheSameResult) {
  SweepOptions sw;
  sw.window_m = {600, 1200};
  sw.batch_m = {40, 100, 300};
  sw.kept_m = {200};
  sw.jobs = 1;
  std::ostringstream log;
  ASSERT_TRUE(SweepCommand(Options("clean"), sw, log).status.ok());
  auto clean = ReadSweepCsv(root_ + "/clean/sweep.csv");
  ASSERT_TRUE(clean.ok());
  ASSERT_EQ(clean->size(), 6u);

  const std::string csv = root_ + "/killed/sweep.csv";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child kills itself (SIGKILL) right after saving its second row
    // (PGLOC_TEST_STOP_AT, lib/io/atomic_file.h): no timing involved.
    ::setenv("PGLOC_TEST_STOP_AT", "sweep_row:KILL@2", 1);
    std::ostringstream quiet;
    SweepCommand(Options("killed"), sw, quiet);
    ::_exit(0);
  }
  int wstatus = 0;
  ASSERT_EQ(::waitpid(child, &wstatus, 0), child);
  ASSERT_TRUE(WIFSIGNALED(wstatus) && WTERMSIG(wstatus) == SIGKILL)
      << "the sweep was not killed at its second row (status " << wstatus
      << ")";
  auto partial = ReadSweepCsv(csv);
  ASSERT_TRUE(partial.ok())
      << "no half-written file: " << partial.status().message();
  ASSERT_EQ(partial->size(), 2u);

  std::ostringstream again;
  ASSERT_TRUE(SweepCommand(Options("killed"), sw, again).status.ok());
  EXPECT_NE(again.str().find(std::to_string(partial->size()) + " already done"),
            std::string::npos)
      << again.str();
  auto resumed = ReadSweepCsv(csv);
  ASSERT_TRUE(resumed.ok());
  ExpectSameRows(*resumed, *clean);
  // A temporary file the kill left behind is removed by the resume.
  for (const auto& e : fs::directory_iterator(root_ + "/killed"))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

// The cancellation token (SweepOptions::cancel, what SIGINT sets) stops the
// sweep after exactly the configurations finished: set here by the
// on_row_saved hook after the second row, deterministically.
TEST_F(SweepTest, CancelledAfterTwoConfigurationsResumesTheRest) {
  SweepOptions sw;
  sw.window_m = {600};
  sw.batch_m = {40, 100, 300};
  sw.kept_m = {200};
  sw.jobs = 1;
  std::atomic<bool> cancel{false};
  std::vector<size_t> calls;
  sw.cancel = &cancel;
  sw.on_row_saved = [&](size_t finished) {
    calls.push_back(finished);
    if (finished == 2) cancel = true;
  };
  std::ostringstream log;
  const CommandResult stopped = SweepCommand(Options("cancel"), sw, log);
  EXPECT_EQ(calls, (std::vector<size_t>{1, 2}));
  ASSERT_EQ(stopped.status.code(), StatusCode::kInternal) << log.str();
  EXPECT_EQ(stopped.status.message(),
            "sweep interrupted: 1 configurations not finished; run the same "
            "command again to resume");
  auto partial = ReadSweepCsv(root_ + "/cancel/sweep.csv");
  ASSERT_TRUE(partial.ok()) << partial.status().message();
  ASSERT_EQ(partial->size(), 2u);

  cancel = false;
  calls.clear();
  std::ostringstream again;
  ASSERT_TRUE(SweepCommand(Options("cancel"), sw, again).status.ok())
      << again.str();
  EXPECT_NE(again.str().find("3 configurations in this shard, 2 already done"),
            std::string::npos)
      << again.str();
  EXPECT_EQ(calls, (std::vector<size_t>{1}));
  auto all = ReadSweepCsv(root_ + "/cancel/sweep.csv");
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 3u);
}

// Issue 16 item 4: resuming with other options, or after the drive's files
// changed, is refused (naming what differs) unless --overwrite.
TEST_F(SweepTest, ResumeWithOtherOptionsOrChangedDriveIsRefused) {
  SweepOptions sw;
  sw.window_m = {600};
  sw.batch_m = {100, 300};
  sw.kept_m = {200};
  sw.jobs = 1;
  std::ostringstream log;
  CommandOptions o = Options("keyed");
  ASSERT_TRUE(SweepCommand(o, sw, log).status.ok()) << log.str();
  auto first = ReadSweepCsv(root_ + "/keyed/sweep.csv");
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->size(), 2u);
  EXPECT_EQ((*first)[0].options_id, HashId(SweepOptionsText(o)));
  EXPECT_EQ((*first)[0].drive_id, HashId(DriveIdentityText(drive_)));

  CommandOptions other = o;
  other.run.graph.model = GraphModel::kG1;
  std::ostringstream log2;
  const CommandResult refused = SweepCommand(other, sw, log2);
  ASSERT_EQ(refused.status.code(), StatusCode::kInvalidArgument);
  const std::string& m = refused.status.message();
  EXPECT_NE(m.find("2 of 2 rows were computed with other options"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("now run.graph.model=g1"), std::string::npos) << m;
  EXPECT_NE(m.find("then run.graph.model=g2"), std::string::npos) << m;
  EXPECT_NE(m.find("use --overwrite"), std::string::npos) << m;
  // A flag the CLI passed (config_used) counts too; the output folder not.
  CommandOptions flags = o;
  flags.config_used = "--gate_translation_m=7\n--out=elsewhere\n";
  EXPECT_NE(SweepOptionsText(flags), SweepOptionsText(o));
  CommandOptions out_only = o;
  out_only.config_used = "--out=elsewhere\n--jobs=4\n--w=1,2\n";
  EXPECT_EQ(SweepOptionsText(out_only), SweepOptionsText(o));

  // The G1/G2 switches count: a sweep over them gets distinct ids (set on
  // the options struct, as a caller without the CLI would).
  CommandOptions reading = o;
  reading.run.graph.gnss_node_start = GraphOptions::GnssNodeStart::kReading;
  CommandOptions heading = o;
  heading.run.graph.gnss_heading_information = 100.0;
  CommandOptions heading2 = o;
  heading2.run.graph.gnss_heading_information = 400.0;
  const std::set<std::string> ids = {
      HashId(SweepOptionsText(o)), HashId(SweepOptionsText(reading)),
      HashId(SweepOptionsText(heading)), HashId(SweepOptionsText(heading2))};
  EXPECT_EQ(ids.size(), 4u);
  EXPECT_NE(
      SweepOptionsText(reading).find("run.graph.gnss_node_start=reading\n"),
      std::string::npos)
      << SweepOptionsText(reading);
  EXPECT_NE(SweepOptionsText(heading2).find(
                "run.graph.gnss_heading_information=400\n"),
            std::string::npos)
      << SweepOptionsText(heading2);

  // --overwrite discards the old rows and computes them again.
  other.overwrite = true;
  std::ostringstream log3;
  ASSERT_TRUE(SweepCommand(other, sw, log3).status.ok()) << log3.str();
  EXPECT_NE(log3.str().find("2 configurations in this shard, 0 already done"),
            std::string::npos)
      << log3.str();

  // The drive's files change (a new mtime on can.csv): refused.
  fs::last_write_time(
      drive_ + "/can.csv",
      fs::last_write_time(drive_ + "/can.csv") + std::chrono::seconds(5));
  other.overwrite = false;
  std::ostringstream log4;
  const CommandResult changed = SweepCommand(other, sw, log4);
  ASSERT_EQ(changed.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(
      changed.status.message().find("changed since its rows were computed"),
      std::string::npos)
      << changed.status.message();
}

// A sweep.csv cut short in its last row: the row is reported and its
// configuration computed again (not dropped, not kept half).
TEST_F(SweepTest, TruncatedRowIsRecomputed) {
  SweepOptions sw;
  sw.window_m = {600};
  sw.batch_m = {100, 300};
  sw.kept_m = {200};
  sw.jobs = 1;
  std::ostringstream log;
  ASSERT_TRUE(SweepCommand(Options("cut"), sw, log).status.ok());
  const std::string csv = root_ + "/cut/sweep.csv";
  const std::string text = testutil::ReadFile(csv);
  auto full = ReadSweepCsv(csv);
  ASSERT_TRUE(full.ok());
  for (const size_t keep : {text.size() - 1, text.size() - 40}) {
    testutil::WriteFile(csv, text.substr(0, keep));
    std::ostringstream again;
    ASSERT_TRUE(SweepCommand(Options("cut"), sw, again).status.ok())
        << again.str();
    EXPECT_NE(again.str().find("sweep.csv:3: truncated row"), std::string::npos)
        << again.str();
    EXPECT_NE(again.str().find("1 already done"), std::string::npos)
        << again.str();
    auto fixed = ReadSweepCsv(csv);
    ASSERT_TRUE(fixed.ok());
    ASSERT_EQ(fixed->size(), 2u);
    EXPECT_EQ((*fixed)[1].online.prec_m, (*full)[1].online.prec_m);
    EXPECT_EQ((*fixed)[1].update_rate_hz > 0, true);
  }
}

// Shards computed with different options are not merged into one table.
TEST_F(SweepTest, MergeRefusesShardsWithDifferentOptions) {
  SweepOptions sw;
  sw.window_m = {600};
  sw.batch_m = {300};
  sw.kept_m = {200};
  sw.jobs = 1;
  std::ostringstream log;
  ASSERT_TRUE(SweepCommand(Options("s1"), sw, log).status.ok());
  CommandOptions other = Options("s2");
  other.run.gate.translation_threshold_m = 7.0;
  ASSERT_TRUE(SweepCommand(other, sw, log).status.ok());
  const CommandResult m =
      MergeCommand({root_ + "/s1", root_ + "/s2"}, root_ + "/m", log);
  ASSERT_EQ(m.status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(m.status.message().rfind(
                "merge: the shards were computed with different options", 0),
            0u)
      << m.status.message();
  EXPECT_FALSE(fs::exists(root_ + "/m/sweep.csv"));
}

// Two drives with the same `name:` (and other data) get their own rows.
TEST_F(SweepTest, SameNameDrivesGetDistinctRows) {
  const auto suite = ShortSuite();
  auto d = SimulateDrive(suite[0], SimOptions(), SuiteDriveSeed(1, 0));
  ASSERT_TRUE(d.ok());
  auto first = LoadDrive(drive_, LoadOptions());
  ASSERT_TRUE(first.ok());
  d->name = first->name;  // other data, the same `name:`
  const std::string second = root_ + "/other/drive";
  ASSERT_TRUE(WritePglocDrive(*d, second, "test drive").ok());
  SweepOptions sw;
  sw.window_m = {600};
  sw.batch_m = {300};
  sw.kept_m = {200};
  sw.jobs = 1;
  CommandOptions o = Options("twins");
  o.data = {drive_, second};
  std::ostringstream log;
  ASSERT_TRUE(SweepCommand(o, sw, log).status.ok()) << log.str();
  auto rows = ReadSweepCsv(root_ + "/twins/sweep.csv");
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_NE((*rows)[0].drive, (*rows)[1].drive);
  EXPECT_EQ((*rows)[0].drive + "-2", (*rows)[1].drive);
  EXPECT_NE((*rows)[0].drive_id, (*rows)[1].drive_id);
  EXPECT_NE((*rows)[0].online.prec_m, (*rows)[1].online.prec_m);
}

TEST_F(SweepTest, BadShardIsRejected) {
  SweepOptions sw;
  sw.shard_index = 3;
  sw.shard_count = 2;
  std::ostringstream log;
  EXPECT_FALSE(SweepCommand(Options("x"), sw, log).status.ok());
}

}  // namespace
}  // namespace pgloc
