// `pgloc eval --shard K/N` and `pgloc merge` of eval folders: a batch of
// drives evaluated in N groups (on N cores, hosts or Slurm array tasks) and
// their per-drive rows joined into the one table an unsharded eval writes
// (docs/scale.md).
#ifndef PGLOC_PIPELINE_EVAL_MERGE_H_
#define PGLOC_PIPELINE_EVAL_MERGE_H_

#include <ostream>
#include <string>
#include <vector>

#include "commands/commands.h"
#include "report/table.h"

namespace pgloc {

// What an eval folder's eval_shard.json records: which shard of which batch
// it is, the table title without its drive count, the entries that failed.
struct EvalShardInfo {
  int shard_index = 1, shard_count = 1;  // K/N
  int entries = 0;                       // drives in the whole batch
  int first = 0, last = 0;               // this shard's entries [first, last)
  std::string manifest;                  // "" for --data drives
  std::string title;                     // e.g. "pgloc g2 global"
  std::vector<std::string> failed;       // EntryLocation: error
};
std::string EvalShardJson(const EvalShardInfo& info);
StatusOr<EvalShardInfo> ReadEvalShardJson(const std::string& path);

// The rows of an eval folder's table.json (metrics at its 9 significant
// digits; averages are recomputed from them).
StatusOr<MetricTable> ReadTableJson(const std::string& path);

// True if `dir` is an eval folder (eval_shard.json and table.json).
bool IsEvalFolder(const std::string& dir);

// Joins eval shard folders into out_dir/table.{md,csv,json}: the shards
// sorted by K, each K of one N present once (else an error naming the
// missing or repeated shard), rows in batch order. The shards' failed
// entries are listed and make the status a DataError (after the table is
// written). Each drive's run folder stays in its shard's folder.
CommandResult MergeEvalCommand(const std::vector<std::string>& shard_dirs,
                               const std::string& out_dir, std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_EVAL_MERGE_H_
