// Output files are written to a temporary name beside the target and renamed,
// so a failed or interrupted run never leaves a half-written file; a run
// folder is staged beside its target and replaced as a whole (OutputFolder),
// so a reader sees the previous run or the new one, never a mix of both.
#ifndef PGLOC_IO_TEXT_ATOMIC_FILE_H_
#define PGLOC_IO_TEXT_ATOMIC_FILE_H_

#include <memory>
#include <string>

#include "common/status.h"

namespace pgloc {

Status WriteFileAtomic(const std::string& path, const std::string& contents);
// Creates a directory and its parents; ok if it exists.
Status MakeDirectories(const std::string& path);

// One command's hold on its output folder `dir`:
//  - a lock: flock on `<dir>.lock` beside the folder (not inside it: the
//    folder itself is replaced). The lock file holds the holder's pid; a
//    second command on the same folder fails at once with an I/O error
//    naming the folder and that pid. The lock is released when the
//    OutputFolder is destroyed (or the process dies: flock), the file stays.
//  - kReplace (run, eval, compare): everything is written into the sibling
//    `<dir>.tmp.<pid>` (write_dir()); Commit() swaps it in for `dir` at once
//    (renameat2 RENAME_EXCHANGE, else rename the old one aside to
//    `<dir>.old.<pid>`, rename the new one in, remove the old), then removes
//    the previous run. Destroyed without Commit (an error), the staging
//    folder is removed; on SIGINT/SIGTERM the app's handler calls
//    RemoveStagedOutputsForSignal(). Open() removes `<dir>.tmp.<pid>` and
//    `<dir>.old.<pid>` that a dead process (SIGKILL) left, and puts back an
//    old run a crash left aside with no run in its place.
//  - kInPlace (sweep, merge: they resume or add to a folder): the lock only;
//    write_dir() is `dir`, created if missing.
class OutputFolder {
 public:
  enum class Mode { kReplace, kInPlace };
  static StatusOr<std::unique_ptr<OutputFolder>> Open(const std::string& dir,
                                                      Mode mode);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& dir() const { return dir_; }
  const std::string& write_dir() const { return write_dir_; }
  // kReplace: the staged folder becomes `dir`. No-op for kInPlace.
  Status Commit();

 private:
  OutputFolder() = default;
  std::string dir_, write_dir_, lock_path_;
  Mode mode_ = Mode::kInPlace;
  int lock_fd_ = -1;
  int slot_ = -1;  // in the signal handler's list of staged folders
  bool committed_ = false;
};

// Removes every staging folder an OutputFolder has open, with
// async-signal-safe calls only (open, getdents64, unlinkat, close): for a
// SIGINT/SIGTERM handler that then calls _exit.
void RemoveStagedOutputsForSignal();

// Test hook, so tests can stop a run at a named point deterministically:
// when the environment variable PGLOC_TEST_STOP_AT is "<point>:<action>"
// or "<point>:<action>@<n>" and <point> is `point`, the action happens the
// n-th time (1 when not given) this process reaches the point: TERM, INT,
// KILL or STOP raise that signal (STOP: the process waits, holding its
// locks, for SIGCONT; when PGLOC_TEST_STOP_READY names a FIFO, "stopped
// <pid>\n" is written to it first, so a test waits on the FIFO instead of
// polling); "error" returns an I/O error (an injected write failure).
// Points: "staged" (run folder written, before the swap), "drive_written"
// (eval: after each drive's folders), "sweep_row" (after each saved sweep
// row: "sweep_row:KILL@2" kills the sweep once exactly two rows are saved).
// Ok otherwise.
Status TestStopPoint(const char* point);

}  // namespace pgloc

#endif  // PGLOC_IO_TEXT_ATOMIC_FILE_H_
