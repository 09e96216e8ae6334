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
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT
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

#define PGLOC_RETURN_IF_ERROR(expr)      \
  do {                                   \
    ::pgloc::Status _st = (expr);        \
    if (!_st.ok()) return _st;           \
  } while (0)

#endif  // PGLOC_COMMON_STATUS_H_
