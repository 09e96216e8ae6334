#include "commands/eval_merge.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/text/atomic_file.h"
#include "pipeline/outputs.h"
#include "report/json.h"

namespace pgloc {
namespace {

StatusOr<Json> ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  Json j = Json::parse(ss.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return DataError(path + ": not valid JSON");
  return j;
}

// A number, or `fallback` for null (not scored) and absent fields.
double Num(const Json& j, const char* key, double fallback = 0.0) {
  if (!j.is_object() || !j.contains(key)) return fallback;
  const Json& v = j.at(key);
  return v.is_number() ? v.get<double>() : fallback;
}

Metrics MetricsFrom(const Json& j) {
  Metrics m;
  m.max_m = Num(j, "max");
  m.acc_m = Num(j, "acc");
  m.prec_m = Num(j, "prec");
  m.rmse_m = Num(j, "rmse");
  m.n = static_cast<int>(Num(j, "n"));
  return m;
}

}  // namespace

std::string EvalShardJson(const EvalShardInfo& s) {
  Json j = Json::object();
  j["shard"] = s.shard_index;
  j["count"] = s.shard_count;
  j["entries"] = s.entries;
  j["first"] = s.first;
  j["last"] = s.last;
  j["manifest"] = s.manifest;
  j["title"] = s.title;
  j["failed"] = s.failed;
  return JsonText(j);
}

StatusOr<EvalShardInfo> ReadEvalShardJson(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(auto j, ReadJsonFile(path));
  EvalShardInfo s;
  for (const char* key : {"shard", "count", "entries", "first", "last"}) {
    if (!j.contains(key) || !j[key].is_number_integer())
      return DataError(path + ": field '" + key +
                       "' missing or not an integer");
  }
  s.shard_index = j["shard"].get<int>();
  s.shard_count = j["count"].get<int>();
  s.entries = j["entries"].get<int>();
  s.first = j["first"].get<int>();
  s.last = j["last"].get<int>();
  if (j.contains("manifest") && j["manifest"].is_string())
    s.manifest = j["manifest"].get<std::string>();
  if (j.contains("title") && j["title"].is_string())
    s.title = j["title"].get<std::string>();
  if (j.contains("failed") && j["failed"].is_array())
    for (const Json& f : j["failed"])
      if (f.is_string()) s.failed.push_back(f.get<std::string>());
  if (s.shard_count < 1 || s.shard_index < 1 || s.shard_index > s.shard_count)
    return DataError(path + ": shard " + std::to_string(s.shard_index) + "/" +
                     std::to_string(s.shard_count) + " is not K/N");
  return s;
}

StatusOr<MetricTable> ReadTableJson(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(auto j, ReadJsonFile(path));
  if (!j.contains("drives") || !j["drives"].is_array())
    return DataError(path + ": no 'drives' list (not a pgloc table.json)");
  MetricTable t;
  int k = 0;
  for (const Json& d : j["drives"]) {
    ++k;
    if (!d.is_object() || !d.contains("drive") || !d["drive"].is_string() ||
        !d.contains("methods") || !d["methods"].is_object()) {
      return DataError(path + ": drive " + std::to_string(k) +
                       ": needs 'drive' and 'methods'");
    }
    TableRow row;
    row.drive = d["drive"].get<std::string>();
    if (d.contains("gnss")) row.gnss = MetricsFrom(d["gnss"]);
    if (d.contains("fixes")) {
      row.fixes_accepted = static_cast<int>(Num(d["fixes"], "accepted"));
      row.fixes_rejected = static_cast<int>(Num(d["fixes"], "rejected"));
    }
    for (const auto& [name, m] : d["methods"].items()) {
      MethodResult r;
      r.method = name;
      if (m.contains("metrics")) r.metrics = MetricsFrom(m["metrics"]);
      r.converged = m.value("converged", false);
      r.usable = m.value("usable", false);
      r.iterations = static_cast<int>(Num(m, "iterations"));
      r.final_cost = Num(m, "final_cost");
      r.time_s = Num(m, "time_s");
      row.methods.push_back(r);
    }
    t.rows.push_back(row);
  }
  return t;
}

bool IsEvalFolder(const std::string& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(dir + "/eval_shard.json", ec) &&
         std::filesystem::is_regular_file(dir + "/table.json", ec);
}

CommandResult MergeEvalCommand(const std::vector<std::string>& shard_dirs,
                               const std::string& out_dir, std::ostream& log) {
  CommandResult out;
  struct Shard {
    std::string dir;
    EvalShardInfo info;
    MetricTable table;
  };
  std::vector<Shard> shards;
  for (const auto& dir : shard_dirs) {
    if (!IsEvalFolder(dir)) {
      out.status = DataError(dir +
                             ": not an eval folder (eval_shard.json and "
                             "table.json); eval and sweep shards do not mix");
      return out;
    }
    auto info = ReadEvalShardJson(dir + "/eval_shard.json");
    if (!info.ok()) {
      out.status = info.status();
      return out;
    }
    auto table = ReadTableJson(dir + "/table.json");
    if (!table.ok()) {
      out.status = table.status();
      return out;
    }
    shards.push_back({dir, *info, *table});
  }
  std::sort(shards.begin(), shards.end(), [](const Shard& a, const Shard& b) {
    return a.info.shard_index < b.info.shard_index;
  });
  // One batch, every shard once: a lost array task is an error, not a
  // quietly shorter table.
  const EvalShardInfo& first = shards.front().info;
  std::map<int, std::string> seen;
  for (const Shard& s : shards) {
    const EvalShardInfo& i = s.info;
    if (i.shard_count != first.shard_count || i.entries != first.entries ||
        i.manifest != first.manifest || i.title != first.title) {
      out.status = InvalidArgumentError(
          "merge: " + s.dir + " is shard " + std::to_string(i.shard_index) +
          "/" + std::to_string(i.shard_count) + " of another batch (" +
          std::to_string(i.entries) + " entries, '" + i.title +
          "', manifest '" + i.manifest + "') than " + shards.front().dir);
      return out;
    }
    if (!seen.emplace(i.shard_index, s.dir).second) {
      out.status = InvalidArgumentError(
          "merge: shard " + std::to_string(i.shard_index) + "/" +
          std::to_string(i.shard_count) + " given twice (" +
          seen[i.shard_index] + ", " + s.dir + ")");
      return out;
    }
  }
  std::string missing;
  for (int k = 1; k <= first.shard_count; ++k)
    if (!seen.count(k))
      missing += (missing.empty() ? "" : ", ") + std::to_string(k) + "/" +
                 std::to_string(first.shard_count);
  if (!missing.empty()) {
    out.status = InvalidArgumentError("merge: shard " + missing +
                                      " missing; the table would lack its "
                                      "drives");
    return out;
  }
  MetricTable t;
  std::vector<std::string> failed;
  for (const Shard& s : shards) {
    for (const TableRow& r : s.table.rows) {
      if (!t.rows.empty() && !r.methods.empty()) {
        std::vector<std::string> a, b;
        for (const auto& m : t.rows.front().methods) a.push_back(m.method);
        for (const auto& m : r.methods) b.push_back(m.method);
        if (a != b) {
          out.status = InvalidArgumentError(
              "merge: " + s.dir + ": drive '" + r.drive +
              "' has other method columns than the first shard's");
          return out;
        }
      }
      t.rows.push_back(r);
    }
    failed.insert(failed.end(), s.info.failed.begin(), s.info.failed.end());
  }
  auto folder = OutputFolder::Open(out_dir, OutputFolder::Mode::kInPlace);
  if (!folder.ok()) {
    out.status = folder.status();
    return out;
  }
  const std::string title =
      first.title + ", " + std::to_string(t.rows.size()) + " drives";
  out.status = WriteTables(t, title, out_dir);
  if (!out.status.ok()) return out;
  for (const Shard& s : shards)
    for (const auto& r : s.table.rows)
      for (const auto& m : r.methods)
        out.all_converged = out.all_converged && m.converged && m.usable;
  log << "merge: " << t.rows.size() << " drives from " << shards.size()
      << " eval shards\n"
      << TableMarkdown(t, title) << "\nwrote " << out_dir
      << "/table.{md,csv,json}\n";
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += "\n  " + f;
    out.status = DataError(std::to_string(failed.size()) +
                           " entries of the batch failed in the shards; the "
                           "table holds the others:" +
                           list);
  }
  return out;
}

}  // namespace pgloc
