// The bad rows a reader left out of a drive under BadRowPolicy::skip: part of
// the Drive (core/drive.h) so a run can report them; the policy that fills
// it is the readers' (io/text/bad_rows.h).
#ifndef PGLOC_CORE_SKIPPED_ROWS_H_
#define PGLOC_CORE_SKIPPED_ROWS_H_

#include <string>
#include <vector>

namespace pgloc {

// Every row a reader skipped as bad, over all files it read.
struct SkippedRows {
  int count = 0;
  // The first BadRowPolicy::max_listed of them, in reading order, each as
  // "file:line: column 'c': reason".
  std::vector<std::string> listed;
};

}  // namespace pgloc

#endif  // PGLOC_CORE_SKIPPED_ROWS_H_
