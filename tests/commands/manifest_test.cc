// Drive manifests (issue 20): the reader's fields, lines and errors; a
// failing entry is reported by name and the rest of eval and sweep still
// run; eval shards merged give the unsharded table.
#include "commands/manifest.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "commands/commands.h"
#include "commands/eval_merge.h"
#include "commands/sweep.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

using testutil::ReadFile;

class ManifestTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    return tmp_.Write(name, text);
  }
  testutil::TempDir tmp_{"pgloc_manifest_test"};
  const std::string root_ = tmp_.str();
};

TEST_F(ManifestTest, ReadsPathsSimulationsAndOverridesWithTheirLines) {
  const std::string m = Write("m.yaml",
                              "manifest: 1\n"
                              "drives:\n"
                              "  - name: nagoya\n"
                              "    path: ppc-nagoya/pgloc\n"
                              "  - name: berlin-rtk\n"
                              "    path: /abs/berlin\n"
                              "    smartloc_variant: RTK\n"
                              "    truth: ref.csv\n"
                              "    truth_columns: \"t=GPS TOW (s),lat=la\"\n"
                              "  - name: sim-3\n"
                              "    sim: {suite: short, drive: 3, seed: 7}\n");
  auto man = ReadManifest(m, "/data/root");
  ASSERT_TRUE(man.ok()) << man.status().message();
  ASSERT_EQ(man->entries.size(), 3u);
  const ManifestEntry& a = man->entries[0];
  EXPECT_EQ(a.name, "nagoya");
  EXPECT_EQ(a.line, 3);
  EXPECT_EQ(a.path, "/data/root/ppc-nagoya/pgloc");  // against --datasets
  EXPECT_TRUE(a.error.empty());
  const ManifestEntry& b = man->entries[1];
  EXPECT_EQ(b.line, 5);
  EXPECT_EQ(b.path, "/abs/berlin");
  EXPECT_TRUE(b.has_smartloc_variant);
  EXPECT_EQ(b.truth, "/data/root/ref.csv");
  LoadOptions base;
  base.smartloc_variant = "";
  base.can_columns = "t=time";
  const LoadOptions lo = EntryLoadOptions(b, base);
  EXPECT_EQ(lo.smartloc_variant, "RTK");
  EXPECT_EQ(lo.truth_columns, "t=GPS TOW (s),lat=la");
  EXPECT_EQ(lo.can_columns, "t=time");  // the command line's, kept
  const ManifestEntry& c = man->entries[2];
  EXPECT_TRUE(c.simulated);
  EXPECT_EQ(c.sim_suite, "short");
  EXPECT_EQ(c.sim_drive, 3);
  EXPECT_EQ(c.sim_seed, 7u);
  EXPECT_EQ(c.sim_car, "harsh");
  EXPECT_EQ(EntryLocation(*man, c), m + ":10: entry 'sim-3'");
  // Different seeds are different drives for a sweep's resume.
  ManifestEntry c2 = c;
  c2.sim_seed = 8;
  EXPECT_NE(EntryIdentityText(c), EntryIdentityText(c2));
  // root: is relative to the manifest's own folder.
  const std::string r = Write("r.yaml",
                              "manifest: 1\nroot: drives\ndrives:\n"
                              "  - {name: x, path: a/b}\n");
  auto rooted = ReadManifest(r, "/ignored");
  ASSERT_TRUE(rooted.ok());
  EXPECT_EQ(rooted->entries[0].path, root_ + "/drives/a/b");
}

TEST_F(ManifestTest, ABadEntryKeepsItsNameAndLineTheOthersStayUsable) {
  const std::string m = Write("m.yaml",
                              "manifest: 1\n"
                              "drives:\n"
                              "  - name: ok\n"
                              "    path: d\n"
                              "  - name: typo\n"
                              "    path: d\n"
                              "    smartloc_varaint: RTK\n"
                              "  - path: d\n"
                              "  - name: ok\n"
                              "    path: e\n"
                              "  - name: sim9\n"
                              "    sim: {suite: paper, drive: 9}\n"
                              "  - name: both\n"
                              "    path: d\n"
                              "    sim: {suite: short, drive: 1}\n"
                              "  - name: nothing\n");
  auto man = ReadManifest(m, root_);
  ASSERT_TRUE(man.ok()) << man.status().message();
  ASSERT_EQ(man->entries.size(), 7u);
  EXPECT_TRUE(man->entries[0].error.empty());
  EXPECT_NE(man->entries[1].error.find("unknown key 'smartloc_varaint'"),
            std::string::npos);
  EXPECT_EQ(EntryLocation(*man, man->entries[1]), m + ":5: entry 'typo'");
  EXPECT_NE(man->entries[2].error.find("name: missing"), std::string::npos);
  EXPECT_EQ(man->entries[2].line, 8);
  EXPECT_NE(man->entries[3].error.find("used by an earlier entry"),
            std::string::npos);
  EXPECT_NE(man->entries[4].error.find("sim.drive: '9'"), std::string::npos);
  EXPECT_NE(man->entries[5].error.find("path: and sim: together"),
            std::string::npos);
  EXPECT_NE(man->entries[6].error.find("no drive"), std::string::npos);
  auto d = LoadEntryDrive(man->entries[1], LoadOptions());
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kDataError);
}

TEST_F(ManifestTest, AWholeFileErrorNamesFileAndLine) {
  auto missing = ReadManifest(root_ + "/none.yaml", root_);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  auto syntax = ReadManifest(
      Write("s.yaml", "manifest: 1\ndrives:\n  - name: a\n    path: [x\n"),
      root_);
  ASSERT_FALSE(syntax.ok());
  EXPECT_NE(syntax.status().message().find("s.yaml:"), std::string::npos);
  EXPECT_NE(syntax.status().message().find("YAML"), std::string::npos);
  auto version =
      ReadManifest(Write("v.yaml", "drives:\n  - {name: a, path: b}\n"), root_);
  ASSERT_FALSE(version.ok());
  EXPECT_NE(version.status().message().find("manifest: 1"), std::string::npos);
  auto key = ReadManifest(
      Write("k.yaml", "manifest: 1\ndrive:\n  - {name: a, path: b}\n"), root_);
  ASSERT_FALSE(key.ok());
  EXPECT_NE(key.status().message().find("k.yaml:2: unknown key 'drive'"),
            std::string::npos);
  auto empty = ReadManifest(Write("e.yaml", ""), root_);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().message(),
            root_ +
                "/e.yaml: a manifest is a mapping with `manifest: 1` and "
                "`drives:`");
  auto list = ReadManifest(Write("l.yaml", "manifest: 1\ndrives: x\n"), root_);
  ASSERT_FALSE(list.ok());
  EXPECT_NE(list.status().message().find("not a list"), std::string::npos);
}

TEST(ShardRangeTest, ContiguousGroupsCoverTheBatchOnce) {
  for (size_t count : {0u, 1u, 5u, 8u, 10001u}) {
    for (int n : {1, 2, 3, 7, 16}) {
      size_t expect_first = 0, biggest = 0, smallest = count + 1;
      for (int k = 1; k <= n; ++k) {
        size_t first = 0, last = 0;
        ShardRange(count, k, n, &first, &last);
        EXPECT_EQ(first, expect_first) << count << " " << k << "/" << n;
        EXPECT_LE(first, last);
        expect_first = last;
        biggest = std::max(biggest, last - first);
        smallest = std::min(smallest, last - first);
      }
      EXPECT_EQ(expect_first, count);
      EXPECT_LE(biggest - smallest, 1u);  // balanced
    }
  }
}

// Two short simulated drives and one that is not there.
std::string BatchYaml() {
  return "manifest: 1\n"
         "root: .\n"
         "drives:\n"
         "  - name: short-1\n"
         "    sim: {suite: short, drive: 1, seed: 1}\n"
         "  - name: gone\n"
         "    path: no-such-drive\n"
         "  - name: short-8\n"
         "    sim: {suite: short, drive: 8, seed: 1}\n";
}

TEST_F(ManifestTest, EvalReportsTheFailedEntryAndShardsMergeToTheSameTable) {
  auto man = ReadManifest(Write("batch.yaml", BatchYaml()), root_);
  ASSERT_TRUE(man.ok()) << man.status().message();
  CommandOptions o;
  o.manifest = *man;
  o.out_dir = root_ + "/all";
  std::ostringstream log;
  MetricTable table;
  const CommandResult all = EvalCommand(o, log, &table);
  ASSERT_FALSE(all.status.ok());
  EXPECT_EQ(all.status.code(), StatusCode::kDataError);  // exit 2
  EXPECT_NE(all.status.message().find("1 of 3 drives failed"),
            std::string::npos)
      << all.status.message();
  EXPECT_NE(all.status.message().find("batch.yaml:6: entry 'gone'"),
            std::string::npos);
  EXPECT_NE(log.str().find("entry 'gone'"), std::string::npos);
  ASSERT_EQ(table.rows.size(), 2u);  // the rest still ran
  EXPECT_EQ(table.rows[0].drive, "short-1");
  EXPECT_EQ(table.rows[1].drive, "short-8");
  EXPECT_GT(table.rows[0].gnss.n, 100);
  const std::string csv = ReadFile(root_ + "/all/table.csv");
  ASSERT_FALSE(csv.empty());
  // Shards 1/2 (short-1) and 2/2 (gone, short-8), merged in either order.
  for (int k = 1; k <= 2; ++k) {
    CommandOptions s = o;
    s.shard_index = k;
    s.shard_count = 2;
    s.out_dir = root_ + "/shard-" + std::to_string(k);
    const CommandResult r = EvalCommand(s, log, nullptr);
    EXPECT_EQ(r.status.ok(), k == 1) << r.status.message();
  }
  auto info = ReadEvalShardJson(root_ + "/shard-2/eval_shard.json");
  ASSERT_TRUE(info.ok()) << info.status().message();
  EXPECT_EQ(info->first, 1);
  EXPECT_EQ(info->last, 3);
  ASSERT_EQ(info->failed.size(), 1u);
  const CommandResult merged = MergeCommand(
      {root_ + "/shard-2", root_ + "/shard-1"}, root_ + "/merged", log);
  ASSERT_FALSE(merged.status.ok());  // the failed entry is still reported
  EXPECT_NE(merged.status.message().find("entry 'gone'"), std::string::npos);
  EXPECT_EQ(ReadFile(root_ + "/merged/table.csv"), csv);
  EXPECT_EQ(ReadFile(root_ + "/merged/table.md"),
            ReadFile(root_ + "/all/table.md"));
  CommandOptions bad = o;
  bad.shard_index = 3;
  bad.shard_count = 2;
  bad.out_dir = root_ + "/bad";
  EXPECT_EQ(EvalCommand(bad, log, nullptr).status.code(),
            StatusCode::kInvalidArgument);
  // A lost shard is an error, not a shorter table.
  const CommandResult lost =
      MergeCommand({root_ + "/shard-1"}, root_ + "/lost", log);
  ASSERT_FALSE(lost.status.ok());
  EXPECT_NE(lost.status.message().find("shard 2/2 missing"), std::string::npos);
  EXPECT_FALSE(fs::exists(root_ + "/lost/table.csv"));
}

TEST_F(ManifestTest, SweepSkipsTheFailedEntryAndSweepsTheRest) {
  auto man = ReadManifest(Write("batch.yaml", BatchYaml()), root_);
  ASSERT_TRUE(man.ok());
  CommandOptions o;
  o.manifest = *man;
  o.out_dir = root_ + "/sweep";
  SweepOptions sw;
  sw.window_m = {1000};
  sw.batch_m = {100};
  sw.jobs = 2;
  std::ostringstream log;
  const CommandResult r = SweepCommand(o, sw, log);
  ASSERT_FALSE(r.status.ok());
  EXPECT_EQ(r.status.code(), StatusCode::kDataError);
  EXPECT_NE(r.status.message().find("entry 'gone'"), std::string::npos);
  auto rows = ReadSweepCsv(root_ + "/sweep/sweep.csv");
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ((*rows)[0].drive, "short-1");
  EXPECT_EQ((*rows)[1].drive, "short-8");
  EXPECT_GT((*rows)[0].online.n, 100);
  // By drive group: 1/2 holds short-1, 2/2 the failing entry and short-8;
  // merged, the same rows as the sweep over all drives.
  for (int k = 1; k <= 2; ++k) {
    SweepOptions part = sw;
    part.drive_shard_index = k;
    part.drive_shard_count = 2;
    CommandOptions s = o;
    s.out_dir = root_ + "/group-" + std::to_string(k);
    EXPECT_EQ(SweepCommand(s, part, log).status.ok(), k == 1);
  }
  auto g1 = ReadSweepCsv(root_ + "/group-1/sweep.csv");
  ASSERT_TRUE(g1.ok());
  ASSERT_EQ(g1->size(), 1u);
  EXPECT_EQ((*g1)[0].drive, "short-1");
  ASSERT_TRUE(MergeCommand({root_ + "/group-1", root_ + "/group-2"},
                           root_ + "/groups", log)
                  .status.ok());
  auto merged = ReadSweepCsv(root_ + "/groups/sweep.csv");
  ASSERT_TRUE(merged.ok());
  ASSERT_EQ(merged->size(), rows->size());
  for (size_t i = 0; i < rows->size(); ++i) {
    EXPECT_EQ((*merged)[i].drive, (*rows)[i].drive);
    EXPECT_EQ((*merged)[i].drive_id, (*rows)[i].drive_id);
    EXPECT_EQ((*merged)[i].online.rmse_m, (*rows)[i].online.rmse_m);
  }
  sw.drive_shard_index = 3;
  EXPECT_EQ(SweepCommand(o, sw, log).status.code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pgloc
