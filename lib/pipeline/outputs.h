// Run folder contents: trajectory.csv, fixes.csv, metrics.json, table.md.
// Each file is written atomically (temporary name, then rename).
#ifndef PGLOC_PIPELINE_OUTPUTS_H_
#define PGLOC_PIPELINE_OUTPUTS_H_

#include <string>

#include "pipeline/pipeline.h"
#include "report/table.h"

namespace pgloc {

std::string TrajectoryCsv(const DriveResult& result);
// The pieces of trajectory*.csv and fixes.csv, shared with the streamed run
// (stream_run.h), which writes them a row at a time.
std::string PosesCsvHeader(const UtmZone& zone, const std::string& what);
std::string PoseCsvRow(double t_s, const Pose2& pose, const UtmProjector& utm);
std::string FixesCsvHeader();
std::string FixCsvRow(const FixRecord& fix);
std::string FixesCsv(const DriveResult& result);
std::string MetricsJson(const DriveResult& result, const RunOptions& options);
// With `timing` as its "timing" object (result.timing above).
std::string MetricsJson(const DriveResult& result, const RunOptions& options,
                        const RunTiming& timing);
// Table column label: "g2", or "g2-online(w1500,b40,l500)" for hopping.
std::string MethodLabel(const DriveResult& result, const RunOptions& options);
TableRow ToTableRow(const DriveResult& result, const std::string& method);

Status WriteRunOutputs(const DriveResult& result, const RunOptions& options,
                       const std::string& out_dir);
// metrics.json and table.md alone (WriteRunOutputs writes them last; the
// streamed run, which writes its trajectories itself, only these).
Status WriteRunSummaryFiles(const DriveResult& result,
                            const RunOptions& options,
                            const std::string& out_dir);

// Several drives: table.md, table.csv, table.json in out_dir.
Status WriteTables(const MetricTable& table, const std::string& title,
                   const std::string& out_dir);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_OUTPUTS_H_
