// The paper's metric tables (Tables 1-2 shape): one row per drive with
// Max/Acc/Prec of the raw GNSS and of each method, an Average row and an
// "Improvement w.r.t. GNSS (%)" row, in Markdown, CSV and JSON.
#ifndef PGLOC_REPORT_TABLE_H_
#define PGLOC_REPORT_TABLE_H_

#include <string>
#include <vector>

#include "eval/metrics.h"

namespace pgloc {

struct MethodResult {
  std::string method;     // e.g. "g2"
  Metrics metrics;
  bool converged = false;
  bool usable = false;
  int iterations = 0;
  double final_cost = 0.0;
  double time_s = 0.0;
};

struct TableRow {
  std::string drive;
  Metrics gnss;
  std::vector<MethodResult> methods;  // same order in every row
  int fixes_accepted = 0;
  int fixes_rejected = 0;
};

struct MetricTable {
  std::vector<TableRow> rows;
  // Averages over drives of each metric (as the paper averages per-drive
  // figures); index 0 = GNSS, then one per method.
  std::vector<Metrics> Averages() const;
};

std::string TableMarkdown(const MetricTable& table, const std::string& title);
std::string TableCsv(const MetricTable& table);
std::string TableJson(const MetricTable& table);

}  // namespace pgloc

#endif  // PGLOC_REPORT_TABLE_H_
