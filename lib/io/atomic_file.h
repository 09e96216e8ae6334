// Output files are written to a temporary name beside the target and renamed,
// so a failed or interrupted run never leaves a half-written file.
#ifndef PGLOC_IO_ATOMIC_FILE_H_
#define PGLOC_IO_ATOMIC_FILE_H_

#include <string>

#include "common/status.h"

namespace pgloc {

Status WriteFileAtomic(const std::string& path, const std::string& contents);
// Creates a directory and its parents; ok if it exists.
Status MakeDirectories(const std::string& path);

}  // namespace pgloc

#endif  // PGLOC_IO_ATOMIC_FILE_H_
