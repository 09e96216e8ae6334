#include "report/regress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <tuple>

#include "io/text/atomic_file.h"
#include "io/text/csv_table.h"

namespace pgloc {
namespace {

using Key = std::tuple<std::string, std::string, std::string, std::string>;

Key KeyOf(const MetricRecord& r) {
  return Key(r.suite, r.drive, r.method, r.metric);
}

bool KeyLess(const MetricRecord& a, const MetricRecord& b) {
  return KeyOf(a) < KeyOf(b);
}

std::string KeyText(const MetricRecord& r) {
  return RecordName(r) + " " + r.metric;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Values within this of the tolerance count as within it, so that a value
// exactly on the boundary (ref 1.0, now 1.02, tol 0.02) passes despite
// binary rounding of the subtraction.
double Slack(double reference) {
  return 1e-9 * std::max(1.0, std::fabs(reference));
}

std::string Printf(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, value);
  std::string s = buf;
  // "-0.0000" / "-0" -> "0.0000" / "0": a sign on zero is noise in a diff.
  if (!s.empty() && s[0] == '-' &&
      s.find_first_not_of("0.", 1) == std::string::npos) {
    s.erase(0, 1);
  }
  return s;
}

std::string NonFinite(double value) {
  if (std::isnan(value)) return "nan";
  return value > 0 ? "inf" : "-inf";
}

bool IsIntegral(double value) {
  return std::fabs(value) < 1e15 && value == std::floor(value);
}

// Signed difference in the metric's precision: "+0.1608", "-3".
std::string FormatDelta(const std::string& metric, double delta) {
  if (!std::isfinite(delta)) return NonFinite(delta);
  std::string s;
  if (EndsWith(metric, "_m")) {
    s = Printf("%+.4f", delta);
  } else if (IsIntegral(delta)) {
    s = Printf("%+.0f", delta);
  } else {
    s = Printf("%+.9g", delta);
  }
  if (s == "0" || s == "0.0000") s = "+" + s;  // Printf dropped a "-"
  return s;
}

std::string FormatPercent(double reference, double delta) {
  if (reference == 0.0 || !std::isfinite(delta)) return "(n/a)";
  return Printf("(%+.1f %%)", 100.0 * delta / std::fabs(reference));
}

Status CheckName(const MetricRecord& r, const char* what,
                 const std::string& name) {
  std::string reason;
  if (name.empty()) {
    reason = "is empty";
  } else if (name.find_first_of(",\r\n") != std::string::npos) {
    reason = "contains ',' or a line break";
  } else if (name.front() == ' ' || name.front() == '\t' ||
             name.back() == ' ' || name.back() == '\t') {
    reason = "has surrounding spaces";
  } else if (name.front() == '#') {
    reason = "starts with '#'";
  } else {
    return Status::Ok();
  }
  return InvalidArgumentError("metric record " + QuoteForMessage(KeyText(r)) +
                              ": " + what + " " + reason);
}

// A fixed-width table: each row is a list of cells; cells of a column are
// padded to the widest one (right-aligned where the column says so) and
// separated from the previous column by `gap` spaces.
struct TextColumn {
  bool right = false;  // right-align (numbers)
  int gap = 2;         // spaces before this column, characters
};

class TextTable {
 public:
  explicit TextTable(std::vector<TextColumn> columns)
      : columns_(std::move(columns)) {}
  // A full-width line (section heading or summary), not aligned.
  void AddLine(std::string line) {
    lines_.push_back({{std::move(line)}, true});
  }
  void AddRow(std::vector<std::string> cells) {
    cells.resize(columns_.size());
    lines_.push_back({std::move(cells), false});
  }
  std::string str() const {
    std::vector<size_t> width(columns_.size(), 0);
    for (const auto& [cells, whole] : lines_) {
      if (whole) continue;
      for (size_t i = 0; i < cells.size(); ++i)
        width[i] = std::max(width[i], cells[i].size());
    }
    std::string out;
    for (const auto& [cells, whole] : lines_) {
      std::string line;
      if (whole) {
        line = cells.front();
      } else {
        for (size_t i = 0; i < cells.size(); ++i) {
          if (width[i] == 0) continue;  // column empty throughout
          if (!line.empty()) line += std::string(columns_[i].gap, ' ');
          const std::string pad(width[i] - cells[i].size(), ' ');
          line += columns_[i].right ? pad + cells[i] : cells[i] + pad;
        }
        while (!line.empty() && line.back() == ' ') line.pop_back();
      }
      out += line + "\n";
    }
    return out;
  }

 private:
  std::vector<TextColumn> columns_;
  std::vector<std::pair<std::vector<std::string>, bool>> lines_;
};

}  // namespace

std::string RecordName(const MetricRecord& record) {
  return record.suite + "/" + record.drive + "/" + record.method;
}

MetricDirection DirectionOf(const std::string& metric) {
  if (EndsWith(metric, "_m")) return MetricDirection::kLowerIsBetter;
  if (metric == "converged") return MetricDirection::kHigherIsBetter;
  return MetricDirection::kExact;
}

std::string FormatMetricValue(const std::string& metric, double value) {
  if (!std::isfinite(value)) return NonFinite(value);
  if (EndsWith(metric, "_m")) return Printf("%.4f", value);
  if (IsIntegral(value)) return Printf("%.0f", value);
  return Printf("%.9g", value);
}

Status ValidateRecords(const std::vector<MetricRecord>& records) {
  std::set<Key> seen;
  for (const MetricRecord& r : records) {
    PGLOC_RETURN_IF_ERROR(CheckName(r, "suite", r.suite));
    PGLOC_RETURN_IF_ERROR(CheckName(r, "drive", r.drive));
    PGLOC_RETURN_IF_ERROR(CheckName(r, "method", r.method));
    PGLOC_RETURN_IF_ERROR(CheckName(r, "metric", r.metric));
    if (!std::isfinite(r.value)) {
      return InvalidArgumentError("metric record " +
                                  QuoteForMessage(KeyText(r)) +
                                  ": value is not finite");
    }
    if (!seen.insert(KeyOf(r)).second) {
      return InvalidArgumentError(
          "metric record " + QuoteForMessage(KeyText(r)) + ": duplicated key");
    }
  }
  return Status::Ok();
}

Status WriteReferenceCsv(const std::string& path,
                         std::vector<MetricRecord> records) {
  Status valid = ValidateRecords(records);
  if (!valid.ok()) {
    return InvalidArgumentError(path + ": not written: " + valid.message());
  }
  std::sort(records.begin(), records.end(), KeyLess);
  std::string text =
      "# pgloc regression reference; regenerate with `pgloc regress "
      "--update`, do not edit by hand\n"
      "suite,drive,method,metric,value\n";
  for (const MetricRecord& r : records) {
    text += r.suite + "," + r.drive + "," + r.method + "," + r.metric + "," +
            FormatMetricValue(r.metric, r.value) + "\n";
  }
  return WriteFileAtomic(path, text);
}

StatusOr<std::vector<MetricRecord>> ReadReferenceCsv(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  const char* kNames[] = {"suite", "drive", "method", "metric"};
  int name_col[4];
  for (int i = 0; i < 4; ++i) {
    PGLOC_ASSIGN_OR_RETURN(int col, csv.RequireColumn(kNames[i]));
    name_col[i] = col;
  }
  PGLOC_ASSIGN_OR_RETURN(int value_col, csv.RequireColumn("value"));

  std::vector<MetricRecord> records;
  std::map<Key, int> first_line;
  Status status;
  while (csv.Next(&status)) {
    std::string* fields[4];
    MetricRecord r;
    fields[0] = &r.suite;
    fields[1] = &r.drive;
    fields[2] = &r.method;
    fields[3] = &r.metric;
    for (int i = 0; i < 4; ++i) {
      if (csv.IsEmpty(name_col[i])) {
        return csv.ErrorAt(name_col[i], "required value is empty");
      }
      *fields[i] = std::string(csv.Field(name_col[i]));
    }
    PGLOC_ASSIGN_OR_RETURN(double value, csv.Double(value_col));
    r.value = value;
    const auto [it, inserted] = first_line.emplace(KeyOf(r), csv.line());
    if (!inserted) {
      return csv.ErrorAt(name_col[3], "duplicated key " +
                                          QuoteForMessage(KeyText(r)) +
                                          " (first on line " +
                                          std::to_string(it->second) + ")");
    }
    records.push_back(std::move(r));
  }
  PGLOC_RETURN_IF_ERROR(status);
  return records;
}

double ToleranceOptions::ToleranceFor(const std::string& metric,
                                      double reference) const {
  const auto it = per_metric.find(metric);
  if (it != per_metric.end()) {
    return std::max(it->second.first * std::fabs(reference), it->second.second);
  }
  if (DirectionOf(metric) == MetricDirection::kLowerIsBetter) {
    return std::max(relative * std::fabs(reference), absolute_m);
  }
  return 0.0;
}

bool ToleranceOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  auto bad = [](double v) { return !(std::isfinite(v) && v >= 0); };
  if (bad(relative)) return fail("regress relative tolerance must be >= 0");
  if (bad(absolute_m)) return fail("regress absolute tolerance must be >= 0 m");
  for (const auto& [metric, tol] : per_metric) {
    if (metric.empty()) {
      return fail("regress tolerance for an empty metric name");
    }
    if (bad(tol.first) || bad(tol.second)) {
      return fail("regress tolerance for metric '" + metric +
                  "': relative and absolute must be >= 0");
    }
  }
  return true;
}

bool RegressReport::passed() const {
  return worse.empty() && changed.empty() && missing.empty();
}

RegressReport CompareToReference(const std::vector<MetricRecord>& reference,
                                 const std::vector<MetricRecord>& current,
                                 const ToleranceOptions& options) {
  std::map<Key, const MetricRecord*> ref;
  for (const MetricRecord& r : reference) ref.emplace(KeyOf(r), &r);
  std::vector<MetricRecord> cur = current;
  std::stable_sort(cur.begin(), cur.end(), KeyLess);

  RegressReport report;
  std::set<Key> matched;
  for (const MetricRecord& c : cur) {
    const auto it = ref.find(KeyOf(c));
    if (it == ref.end()) {
      report.added.push_back(c);
      continue;
    }
    ++report.compared;
    matched.insert(it->first);
    const MetricRecord& r = *it->second;
    Diff diff{r, c.value, options.ToleranceFor(r.metric, r.value)};
    const MetricDirection direction = DirectionOf(r.metric);
    if (!std::isfinite(c.value)) {
      (direction == MetricDirection::kExact ? report.changed : report.worse)
          .push_back(diff);
      continue;
    }
    const double delta = c.value - r.value;
    const double limit = diff.tolerance + Slack(r.value);
    switch (direction) {
      case MetricDirection::kLowerIsBetter:
        if (delta > limit) report.worse.push_back(diff);
        if (delta < -limit) report.better.push_back(diff);
        break;
      case MetricDirection::kHigherIsBetter:
        if (delta < -limit) report.worse.push_back(diff);
        if (delta > limit) report.better.push_back(diff);
        break;
      case MetricDirection::kExact:
        if (std::fabs(delta) > limit) report.changed.push_back(diff);
        break;
    }
  }
  for (const auto& [key, r] : ref) {
    if (matched.count(key) == 0) report.missing.push_back(*r);
  }
  return report;
}

std::string FormatReport(const RegressReport& report) {
  // verdict, name, metric, "ref", value, "now", value, delta, %, "tol", value
  TextTable table({{false, 2},
                   {false, 2},
                   {false, 2},
                   {false, 2},
                   {true, 1},
                   {false, 2},
                   {true, 1},
                   {true, 2},
                   {true, 1},
                   {false, 2},
                   {true, 1}});
  auto diff_rows = [&](const std::vector<Diff>& diffs, const char* verdict) {
    for (const Diff& d : diffs) {
      const MetricRecord& r = d.reference;
      const double delta = d.current - r.value;
      table.AddRow({verdict, RecordName(r), r.metric, "ref",
                    FormatMetricValue(r.metric, r.value), "now",
                    FormatMetricValue(r.metric, d.current),
                    FormatDelta(r.metric, delta), FormatPercent(r.value, delta),
                    "tol", FormatMetricValue(r.metric, d.tolerance)});
    }
  };
  if (!report.worse.empty()) {
    table.AddLine("worse than the reference by more than the tolerance:");
    diff_rows(report.worse, "FAIL");
  }
  if (!report.changed.empty()) {
    table.AddLine(
        "changed (exact metrics: the pipeline is deterministic, so its "
        "behaviour changed):");
    diff_rows(report.changed, "CHANGED");
  }
  if (!report.missing.empty()) {
    table.AddLine("missing (in the reference, not recomputed):");
    for (const MetricRecord& r : report.missing) {
      table.AddRow({"MISSING", RecordName(r), r.metric, "ref",
                    FormatMetricValue(r.metric, r.value), "now", "-"});
    }
  }
  if (!report.better.empty()) {
    table.AddLine("better: update the reference deliberately with --update");
    diff_rows(report.better, "better");
  }
  if (!report.added.empty()) {
    table.AddLine(
        "added (recomputed, not in the reference; record with --update):");
    for (const MetricRecord& r : report.added) {
      table.AddRow({"added", RecordName(r), r.metric, "ref", "-", "now",
                    FormatMetricValue(r.metric, r.value)});
    }
  }
  char summary[200];
  std::snprintf(summary, sizeof(summary),
                "regress: %d metrics compared, %zu worse, %zu changed, %zu "
                "missing, %zu better: %s",
                report.compared, report.worse.size(), report.changed.size(),
                report.missing.size(), report.better.size(),
                report.passed() ? "passed" : "FAILED");
  table.AddLine(summary);
  return table.str();
}

std::string FormatReferenceDiff(const std::vector<MetricRecord>& old_ref,
                                const std::vector<MetricRecord>& new_ref) {
  std::map<Key, const MetricRecord*> old_map, new_map;
  for (const MetricRecord& r : old_ref) old_map.emplace(KeyOf(r), &r);
  for (const MetricRecord& r : new_ref) new_map.emplace(KeyOf(r), &r);
  std::set<Key> keys;
  for (const auto& [key, r] : old_map) keys.insert(key);
  for (const auto& [key, r] : new_map) keys.insert(key);

  // kind, name, metric, old, "->", new, delta, %
  TextTable table({{false, 2},
                   {false, 2},
                   {false, 2},
                   {true, 2},
                   {false, 1},
                   {true, 1},
                   {true, 2},
                   {true, 1}});
  int changed = 0, added = 0, removed = 0, unchanged = 0;
  for (const Key& key : keys) {
    const auto o = old_map.find(key);
    const auto n = new_map.find(key);
    if (o == old_map.end()) {
      const MetricRecord& r = *n->second;
      table.AddRow({"added", RecordName(r), r.metric, "", "",
                    FormatMetricValue(r.metric, r.value)});
      ++added;
    } else if (n == new_map.end()) {
      const MetricRecord& r = *o->second;
      table.AddRow({"removed", RecordName(r), r.metric,
                    FormatMetricValue(r.metric, r.value), "->", "-"});
      ++removed;
    } else {
      const MetricRecord& r = *o->second;
      const std::string old_text = FormatMetricValue(r.metric, r.value);
      const std::string new_text =
          FormatMetricValue(r.metric, n->second->value);
      if (old_text == new_text) {
        ++unchanged;
        continue;
      }
      // Difference of the values as written, so it matches the file diff.
      const double old_value = std::strtod(old_text.c_str(), nullptr);
      const double delta = std::strtod(new_text.c_str(), nullptr) - old_value;
      table.AddRow({"changed", RecordName(r), r.metric, old_text, "->",
                    new_text, FormatDelta(r.metric, delta),
                    FormatPercent(old_value, delta)});
      ++changed;
    }
  }
  table.AddLine("reference: " + std::to_string(changed) + " changed, " +
                std::to_string(added) + " added, " + std::to_string(removed) +
                " removed, " + std::to_string(unchanged) + " unchanged");
  return table.str();
}

}  // namespace pgloc
