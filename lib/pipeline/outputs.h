// Run folder contents: trajectory.csv, fixes.csv, metrics.json, table.md.
// Each file is written atomically (temporary name, then rename).
#ifndef PGLOC_PIPELINE_OUTPUTS_H_
#define PGLOC_PIPELINE_OUTPUTS_H_

#include <string>

#include "pipeline/pipeline.h"
#include "report/table.h"

namespace pgloc {

std::string TrajectoryCsv(const DriveResult& result);
std::string FixesCsv(const DriveResult& result);
std::string MetricsJson(const DriveResult& result, const RunOptions& options);
// Table column label: "g2", or "g2-online(w1500,b40,l500)" for hopping.
std::string MethodLabel(const DriveResult& result, const RunOptions& options);
TableRow ToTableRow(const DriveResult& result, const std::string& method);

Status WriteRunOutputs(const DriveResult& result, const RunOptions& options,
                       const std::string& out_dir);

// Several drives: table.md, table.csv, table.json in out_dir.
Status WriteTables(const MetricTable& table, const std::string& title,
                   const std::string& out_dir);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_OUTPUTS_H_
