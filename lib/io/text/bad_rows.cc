#include "io/text/bad_rows.h"

#include <cmath>
#include <cstdio>

namespace pgloc {

bool BadRowPolicy::IsValid(std::string* error) const {
  if (max_listed < 0) {
    if (error != nullptr) {
      *error =
          "bad_rows max_listed must be >= 0, got " + std::to_string(max_listed);
    }
    return false;
  }
  return true;
}

Status CheckBadRowArgs(const BadRowPolicy& policy, const SkippedRows* skipped) {
  std::string why;
  if (!policy.IsValid(&why)) return InvalidArgumentError(why);
  if (policy.skip && skipped == nullptr) {
    return InvalidArgumentError(
        "bad_rows=skip needs a SkippedRows report to list the skipped rows");
  }
  return Status::Ok();
}

Status BadRowSink::Reject(const Status& error) {
  if (!policy_.skip) return error;
  Record(error.message());
  return Status::Ok();
}

void BadRowSink::Record(const std::string& message) {
  ++count_;
  if (skipped_ == nullptr) return;
  ++skipped_->count;
  if (static_cast<int>(skipped_->listed.size()) < policy_.max_listed) {
    skipped_->listed.push_back(message);
  }
}

Status AllRowsBadError(const std::string& path, int count) {
  return DataError(
      FormatLocation(path, 0, "",
                     "no usable rows: all " + std::to_string(count) + " row" +
                         (count == 1 ? "" : "s") + " with data " +
                         (count == 1 ? "is" : "are") + " bad (skipped)"));
}

std::string SkippedRowsNote(const std::string& path, int count) {
  return path + ": skipped " + std::to_string(count) + " bad row" +
         (count == 1 ? "" : "s") + " (bad_rows=skip)";
}

namespace {
std::string Shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}
}  // namespace

std::string AbsurdTimeReason(double t_s) {
  if (std::isfinite(t_s) && std::fabs(t_s) <= kMaxAbsTimeS) return "";
  return "absurd time " + Shortest(t_s) +
         " s: outside [-1e10, 1e10] s (317 years from any epoch)";
}

bool IsFarForwardJump(double previous_t_s, double t_s) {
  return t_s - previous_t_s > kFarTimeJumpS;
}

std::string WildTimeReason(double previous_t_s, int previous_line, double t_s,
                           double next_t_s, int next_line) {
  return "time jumps " + Shortest(t_s - previous_t_s) + " s forward from " +
         Shortest(previous_t_s) + " (line " + std::to_string(previous_line) +
         ") and the next row (line " + std::to_string(next_line) +
         ") is back at " + Shortest(next_t_s) + ": a wild time stamp";
}

}  // namespace pgloc
