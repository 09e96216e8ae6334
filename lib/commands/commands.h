// The sub-commands behind the pgloc binary, as library calls: the app only
// turns flags into these option structs and picks the exit code.
#ifndef PGLOC_COMMANDS_COMMANDS_H_
#define PGLOC_COMMANDS_COMMANDS_H_

#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "commands/manifest.h"
#include "pipeline/pipeline.h"
#include "report/table.h"

namespace pgloc {

struct CommandOptions {
  std::vector<std::string> data;  // drive folders or files
  std::string out_dir;            // run folder
  LoadOptions load;
  RunOptions run;
  // eval: graph models to compare on identical data (Table 2); empty = only
  // run.graph.model.
  std::vector<GraphModel> models;
  // eval: the paper's Table 4 instead: GO1, LO1 (CAN odometry, global and
  // online) and GO2, LO2 (SVO + CAN), model run.graph.model.
  bool table4 = false;
  // The effective flags (written to each run folder as config_used.flags).
  std::string config_used;
  // Refuse to write into an existing run folder unless this is set.
  bool overwrite = false;
  // eval, sweep --manifest (manifest.h): the drives instead of `data`; an
  // entry that cannot be loaded or run is reported and the rest still run.
  Manifest manifest;
  // eval --shard K/N: only the K-th of N contiguous groups of drives
  // (ShardRange); `pgloc merge` joins the shards' tables. 1 <= K <= N.
  int shard_index = 1;
  int shard_count = 1;
  // compare: this many simulated canyon drives as well (sim/gnss_ranges.h,
  // issue 18's simulator; drive i from SuiteDriveSeed(sim_seed, 300 + i),
  // apart from the regression gate's), [0, 1000].
  int sim_canyon_drives = 0;
  uint64_t sim_seed = 1;
};

// Outcome of a command, for the app's exit code.
struct CommandResult {
  Status status;              // data or user error
  bool all_converged = true;  // every solver run reached a usable solution
};

// A drive name not in *used (name, else name-2, name-3, ...), added to it:
// two drives with the same `name:` get distinct rows and folders.
std::string UniqueDriveName(const std::string& name,
                            std::set<std::string>* used);

// Refuses out_dir if it holds a previous run or evaluation and overwrite is
// false, or if it holds files that are not a pgloc output (the folder is
// replaced as a whole). Ok if it is missing or empty.
Status CheckOutDir(const std::string& out_dir, bool overwrite);

// `pgloc run` and `run --stream` take one drive: --data, or the --can/--gnss
// pair (data holds one "" then). Otherwise an error that says which of the
// pair is missing, or that eval takes several.
Status CheckOneDrive(const CommandOptions& options);
// `pgloc run`: one drive, global optimisation, the run folder.
CommandResult RunCommand(const CommandOptions& options, std::ostream& log);
// `pgloc eval`: several drives, one table (Markdown, CSV, JSON) in out_dir
// plus one run folder per drive under out_dir/<drive>, and eval_shard.json
// (which shard of which batch, for `pgloc merge`). With a manifest, a drive
// that fails is reported by name, the table holds the others and the status
// is a DataError listing the failed entries.
CommandResult EvalCommand(const CommandOptions& options, std::ostream& log,
                          MetricTable* table);
// `pgloc run --stream` (pipeline/stream_run.h), files as `pgloc run`'s.
CommandResult StreamRunCommand(const CommandOptions& options,
                               std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_COMMANDS_H_
