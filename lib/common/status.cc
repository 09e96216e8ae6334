#include "common/status.h"

namespace pgloc {

std::string Status::ToString() const {
  if (ok()) return "OK";
  return message_;
}

Status InvalidArgumentError(std::string message) {
  return Status(StatusCode::kInvalidArgument, std::move(message));
}
Status DataError(std::string message) {
  return Status(StatusCode::kDataError, std::move(message));
}
Status NotFoundError(std::string message) {
  return Status(StatusCode::kNotFound, std::move(message));
}
Status IoError(std::string message) {
  return Status(StatusCode::kIoError, std::move(message));
}

std::string FormatLocation(const std::string& file, int line,
                           const std::string& column,
                           const std::string& reason) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  if (!column.empty()) s += "column '" + column + "': ";
  s += reason;
  return s;
}

}  // namespace pgloc
