// `pgloc sweep`: the hopping window over a grid of (w, b, l) on several
// drives (paper section 7.3.3, Figures 10-11), in parallel on all cores;
// `--shard K/N` runs every N-th configuration so a scheduler can fan it out,
// and `pgloc merge` joins the shards.
#ifndef PGLOC_COMMANDS_SWEEP_H_
#define PGLOC_COMMANDS_SWEEP_H_

#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "commands/commands.h"

namespace pgloc {

struct SweepOptions {
  std::vector<double> window_m = {500, 1000, 1500, 2000, 2500};  // w, m
  std::vector<double> batch_m = {5,   10,  20,  25,  40,  50,  66, 100, 111,
                                 125, 142, 166, 200, 250, 333, 500};  // b, m
  std::vector<double> kept_m = {500};  // l, m (w <= l is skipped)
  int jobs = 0;                        // worker threads; 0 = all cores
  int shard_index = 1;                 // K of K/N, 1-based
  int shard_count = 1;                 // N
  // --drive_shard K/N: only the K-th of N contiguous groups of the drives
  // (ShardRange, manifest.h), so a fleet's sweep need not load every drive
  // in every task; combines with shard_index/count. 1 <= K <= N.
  int drive_shard_index = 1;
  int drive_shard_count = 1;
  // Progress line with rate and ETA on stderr (the app sets it only when
  // stderr is a terminal, so pipes and CI stay quiet).
  bool progress = false;
  // Set (e.g. by a SIGINT handler) to stop taking new configurations; the
  // finished ones are saved and a rerun resumes. Not owned; may be null.
  const std::atomic<bool>* cancel = nullptr;
  // Called after each row is saved, with the number of rows this call has
  // finished (under the sweep's lock, so calls are ordered). May set
  // *cancel: with jobs = 1 a test stops after exactly n configurations,
  // no timing involved. Empty = none.
  std::function<void(size_t finished)> on_row_saved;
  bool IsValid(std::string* error) const;
};

struct SweepRow {
  std::string drive;
  // Resume keys (16 hex digits of FNV-1a): the drive's path and content
  // (every file of the folder: name, size, mtime) and the effective options
  // (SweepOptionsText). "" in a sweep.csv written before they existed.
  std::string drive_id, options_id;
  double window_m = 0, batch_m = 0, kept_m = 0;
  Metrics online, window_final;
  int windows = 0, iterations = 0;
  double total_s = 0, iteration_mean_ms = 0, iteration_p50_ms = 0,
         iteration_p99_ms = 0, iteration_max_ms = 0, update_rate_hz = 0;
};

std::string SweepCsv(const std::vector<SweepRow>& rows);
// Averages over drives for each (w, b, l).
std::string SweepAverageCsv(const std::vector<SweepRow>& rows);
StatusOr<std::vector<SweepRow>> ReadSweepCsv(const std::string& path);

// The options a sweep row depends on, one "name=value" a line, sorted: the
// effective flags (CommandOptions::config_used) except those that do not
// change a row (output folder, w/b/l, jobs, shard, ...), the option structs'
// main fields (for library callers without flags), and the size and mtime
// of any --can/--gnss/--truth/--vo file.
std::string SweepOptionsText(const CommandOptions& options);
// The drive's identity: its absolute path and, for a folder, the name, size
// and mtime of every file in it (recursively); for a file, its own.
std::string DriveIdentityText(const std::string& path);
// 16 hex digits (FNV-1a, 64 bit).
std::string HashId(const std::string& text);

// Writes out_dir/sweep.csv (one row per drive and configuration) and
// out_dir/sweep_average.csv, and out_dir/sweep_options.txt (what
// options_id hashes). A sweep.csv in out_dir is resumed: the configurations
// already in it (same drive name, drive_id, w, b, l) are not run again. A
// row computed with other options, or from a drive whose files changed, is
// refused (InvalidArgument naming what differs) unless options.overwrite,
// which discards the old rows; a truncated or unreadable row is reported in
// the log and its configuration recomputed. Drives with the same name get
// distinct rows (UniqueDriveName). The folder is locked (OutputFolder).
CommandResult SweepCommand(const CommandOptions& options,
                           const SweepOptions& sweep, std::ostream& log);
// Joins shard folders' sweep.csv into out_dir (sorted, de-duplicated).
CommandResult MergeCommand(const std::vector<std::string>& shard_dirs,
                           const std::string& out_dir, std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_SWEEP_H_
