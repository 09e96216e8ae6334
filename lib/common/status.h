// Status for data and user errors. Programmer errors use CHECK instead.
#ifndef PGLOC_COMMON_STATUS_H_
#define PGLOC_COMMON_STATUS_H_

#include <optional>
#include <string>
#include <utility>

namespace pgloc {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // bad option or flag value
  kDataError,        // malformed or unusable input data
  kNotFound,         // missing file
  kIoError,          // read or write failure
  kNotConverged,     // solver did not reach a usable solution
  kInternal,
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message)
      : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

Status InvalidArgumentError(std::string message);
Status DataError(std::string message);
Status NotFoundError(std::string message);
Status IoError(std::string message);

// "file:line: column 'c': reason" — the one format every reader uses.
std::string FormatLocation(const std::string& file, int line,
                           const std::string& column,
                           const std::string& reason);

// Value or error, for functions that produce something.
template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}          // NOLINT
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT
  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() { return *value_; }
  const T& value() const { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() { return *value_; }
  const T& operator*() const { return *value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace pgloc

// Early return of an error (absl's RETURN_IF_ERROR). `expr` is a Status (a
// StatusOr's `.status()` too); it is evaluated once and, when not ok, returned
// unchanged (same code, same message). A temporary with a unique name keeps
// `PGLOC_RETURN_IF_ERROR(Check(st))` from shadowing a caller's `st`.
//   PGLOC_RETURN_IF_ERROR(WriteHeader(out));
#define PGLOC_RETURN_IF_ERROR(...)                                          \
  PGLOC_STATUS_INTERNAL_RETURN_IF_ERROR(                                    \
      PGLOC_STATUS_INTERNAL_CONCAT(pgloc_status_internal_st_, __COUNTER__), \
      __VA_ARGS__)

// Unwraps a StatusOr<T> (absl's ASSIGN_OR_RETURN): evaluates `expr` once;
// on error returns its status unchanged from the enclosing function (which
// returns Status or any StatusOr<U>); else moves (never copies) the value
// into `lhs`. `lhs` is a declaration (`auto x`, `T x`, `const T& x`) or an
// existing variable (`x`, `*out`). A type with a comma goes in parentheses:
//   PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
//   PGLOC_ASSIGN_OR_RETURN((std::pair<int, int> p), ReadPair());
// It expands to two statements and a declaration, so it cannot be the body
// of an unbraced if/for (the compiler rejects or the scope is wrong: brace).
#define PGLOC_ASSIGN_OR_RETURN(lhs, ...)                                    \
  PGLOC_STATUS_INTERNAL_ASSIGN_OR_RETURN(                                   \
      PGLOC_STATUS_INTERNAL_CONCAT(pgloc_status_internal_or_, __COUNTER__), \
      lhs, __VA_ARGS__)

// ---- implementation details ----
#define PGLOC_STATUS_INTERNAL_CONCAT_(a, b) a##b
#define PGLOC_STATUS_INTERNAL_CONCAT(a, b) PGLOC_STATUS_INTERNAL_CONCAT_(a, b)

#define PGLOC_STATUS_INTERNAL_RETURN_IF_ERROR(tmp, ...) \
  do {                                                  \
    ::pgloc::Status tmp = (__VA_ARGS__);                \
    if (!tmp.ok()) return tmp;                          \
  } while (0)

#define PGLOC_STATUS_INTERNAL_ASSIGN_OR_RETURN(tmp, lhs, ...) \
  auto tmp = (__VA_ARGS__);                                   \
  if (!tmp.ok()) return tmp.status();                         \
  PGLOC_STATUS_INTERNAL_UNPAREN(lhs) = std::move(*tmp)

// `(a, b)` -> `a, b`; anything else unchanged. PROBE applied to a
// parenthesised argument swallows the parentheses; the paste then turns the
// leftover PROBE token (present only when there were none) into nothing.
#define PGLOC_STATUS_INTERNAL_UNPAREN(x) \
  PGLOC_STATUS_INTERNAL_UNPAREN_PASTE(PGLOC_STATUS_INTERNAL_UNPAREN_PROBE x)
#define PGLOC_STATUS_INTERNAL_UNPAREN_PROBE(...) \
  PGLOC_STATUS_INTERNAL_UNPAREN_PROBE __VA_ARGS__
#define PGLOC_STATUS_INTERNAL_UNPAREN_PASTE(...) \
  PGLOC_STATUS_INTERNAL_UNPAREN_PASTE_(__VA_ARGS__)
#define PGLOC_STATUS_INTERNAL_UNPAREN_PASTE_(...) \
  PGLOC_STATUS_INTERNAL_UNPAREN_NO_##__VA_ARGS__
#define PGLOC_STATUS_INTERNAL_UNPAREN_NO_PGLOC_STATUS_INTERNAL_UNPAREN_PROBE

#endif  // PGLOC_COMMON_STATUS_H_
