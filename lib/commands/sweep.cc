#include "commands/sweep.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "commands/eval_merge.h"
#include "commands/manifest.h"
#include "io/text/atomic_file.h"
#include "io/text/csv_table.h"

namespace pgloc {

bool SweepOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (window_m.empty() || batch_m.empty() || kept_m.empty())
    return fail("sweep needs at least one w, b and l");
  for (double v : window_m)
    if (!(v > 0)) return fail("w must be > 0");
  for (double v : batch_m)
    if (!(v > 0)) return fail("b must be > 0");
  for (double v : kept_m)
    if (!(v >= 0)) return fail("l must be >= 0");
  if (jobs < 0) return fail("jobs must be >= 0");
  if (shard_count < 1 || shard_index < 1 || shard_index > shard_count)
    return fail("--shard K/N needs 1 <= K <= N");
  if (drive_shard_count < 1 || drive_shard_index < 1 ||
      drive_shard_index > drive_shard_count)
    return fail("--drive_shard K/N needs 1 <= K <= N");
  return true;
}

namespace {

// The 11 numeric columns after `drive` in sweep.csv, in their order (one
// list for ReadSweepCsv and the resume reader).
std::array<double*, 11> NumericFields(SweepRow* r) {
  return {&r->window_m,
          &r->batch_m,
          &r->kept_m,
          &r->online.max_m,
          &r->online.acc_m,
          &r->online.prec_m,
          &r->online.rmse_m,
          &r->window_final.max_m,
          &r->window_final.acc_m,
          &r->window_final.prec_m,
          &r->window_final.rmse_m};
}

constexpr char kHeader[] =
    "drive,w_m,b_m,l_m,online_max_m,online_acc_m,online_prec_m,online_rmse_m,"
    "final_max_m,final_acc_m,final_prec_m,final_rmse_m,n,windows,iterations,"
    "total_s,iteration_mean_ms,iteration_p50_ms,iteration_p99_ms,"
    "iteration_max_ms,update_rate_hz,drive_id,options_id\n";
constexpr int kFields = 23;

std::string Row(const SweepRow& r) {
  char buf[640];
  std::snprintf(buf, sizeof(buf),
                "%s,%g,%g,%g,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%d,"
                "%.6f,%.4f,%.4f,%.4f,%.4f,%.2f,%s,%s\n",
                r.drive.c_str(), r.window_m, r.batch_m, r.kept_m,
                r.online.max_m, r.online.acc_m, r.online.prec_m,
                r.online.rmse_m, r.window_final.max_m, r.window_final.acc_m,
                r.window_final.prec_m, r.window_final.rmse_m, r.online.n,
                r.windows, r.iterations, r.total_s, r.iteration_mean_ms,
                r.iteration_p50_ms, r.iteration_p99_ms, r.iteration_max_ms,
                r.update_rate_hz, r.drive_id.c_str(), r.options_id.c_str());
  return buf;
}

using Key = std::tuple<std::string, std::string, double, double, double>;
Key KeyOf(const SweepRow& r) {
  return {r.drive, r.drive_id, r.window_m, r.batch_m, r.kept_m};
}

void SortRows(std::vector<SweepRow>* rows) {
  std::sort(
      rows->begin(), rows->end(),
      [](const SweepRow& a, const SweepRow& b) { return KeyOf(a) < KeyOf(b); });
}

}  // namespace

std::string SweepCsv(const std::vector<SweepRow>& rows) {
  std::string s = kHeader;
  for (const auto& r : rows) s += Row(r);
  return s;
}

std::string SweepAverageCsv(const std::vector<SweepRow>& rows) {
  std::map<std::tuple<double, double, double>, std::vector<const SweepRow*>>
      groups;
  for (const auto& r : rows)
    groups[{r.window_m, r.batch_m, r.kept_m}].push_back(&r);
  std::string s = kHeader;
  for (const auto& [k, g0] : groups) {
    SweepRow a;
    a.drive = "average(" + std::to_string(g0.size()) + ")";
    std::tie(a.window_m, a.batch_m, a.kept_m) = k;
    // The metres as sweep.csv holds them (4 decimals): the average of a
    // sweep and of `pgloc merge` of its shards (which reads sweep.csv) are
    // then the same numbers.
    std::vector<SweepRow> rounded;
    for (const SweepRow* r : g0) {
      SweepRow c = *r;
      for (double* v : NumericFields(&c)) {
        char buf[64];
        std::snprintf(buf, sizeof(buf), "%.4f", *v);  // as Row() writes it
        *v = std::strtod(buf, nullptr);
      }
      rounded.push_back(c);
    }
    std::vector<const SweepRow*> g;
    for (const SweepRow& c : rounded) g.push_back(&c);
    for (const SweepRow* r : g) {
      a.online.max_m += r->online.max_m / g.size();
      a.online.acc_m += r->online.acc_m / g.size();
      a.online.prec_m += r->online.prec_m / g.size();
      a.online.rmse_m += r->online.rmse_m / g.size();
      a.window_final.max_m += r->window_final.max_m / g.size();
      a.window_final.acc_m += r->window_final.acc_m / g.size();
      a.window_final.prec_m += r->window_final.prec_m / g.size();
      a.window_final.rmse_m += r->window_final.rmse_m / g.size();
      a.online.n += r->online.n;
      a.windows += r->windows;
      a.iterations += r->iterations;
      a.total_s += r->total_s;  // total over drives (Figure 10b)
      a.iteration_mean_ms += r->iteration_mean_ms / g.size();
      a.iteration_p50_ms += r->iteration_p50_ms / g.size();
      a.iteration_p99_ms = std::max(a.iteration_p99_ms, r->iteration_p99_ms);
      a.iteration_max_ms = std::max(a.iteration_max_ms, r->iteration_max_ms);
    }
    a.update_rate_hz =
        a.iteration_mean_ms > 0 ? 1e3 / a.iteration_mean_ms : 0.0;
    a.options_id = g.front()->options_id;
    s += Row(a);
  }
  return s;
}

StatusOr<std::vector<SweepRow>> ReadSweepCsv(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(auto csv, CsvReader::Open(path));
  std::vector<std::string> names = {"drive",
                                    "w_m",
                                    "b_m",
                                    "l_m",
                                    "online_max_m",
                                    "online_acc_m",
                                    "online_prec_m",
                                    "online_rmse_m",
                                    "final_max_m",
                                    "final_acc_m",
                                    "final_prec_m",
                                    "final_rmse_m",
                                    "n",
                                    "windows",
                                    "iterations",
                                    "total_s",
                                    "iteration_mean_ms",
                                    "iteration_p50_ms",
                                    "iteration_p99_ms",
                                    "iteration_max_ms",
                                    "update_rate_hz"};
  std::vector<int> col;
  for (const auto& n : names) {
    PGLOC_ASSIGN_OR_RETURN(auto c, csv.RequireColumn(n));
    col.push_back(c);
  }
  // Absent in a sweep.csv written before resume keys existed.
  const int drive_id_col = csv.ColumnIndex("drive_id");
  const int options_id_col = csv.ColumnIndex("options_id");
  std::vector<SweepRow> rows;
  Status st;
  while (csv.Next(&st)) {
    SweepRow r;
    r.drive = std::string(csv.Field(col[0]));
    const std::array<double*, 11> d = NumericFields(&r);
    for (int i = 0; i < 11; ++i) {
      PGLOC_ASSIGN_OR_RETURN(auto v, csv.Double(col[i + 1]));
      *d[i] = v;
    }
    int* n[] = {&r.online.n, &r.windows, &r.iterations};
    for (int i = 0; i < 3; ++i) {
      PGLOC_ASSIGN_OR_RETURN(auto v, csv.Int(col[12 + i]));
      *n[i] = v;
    }
    double* t[] = {&r.total_s,          &r.iteration_mean_ms,
                   &r.iteration_p50_ms, &r.iteration_p99_ms,
                   &r.iteration_max_ms, &r.update_rate_hz};
    for (int i = 0; i < 6; ++i) {
      PGLOC_ASSIGN_OR_RETURN(auto v, csv.Double(col[15 + i]));
      *t[i] = v;
    }
    r.window_final.n = r.online.n;
    if (drive_id_col >= 0) r.drive_id = std::string(csv.Field(drive_id_col));
    if (options_id_col >= 0)
      r.options_id = std::string(csv.Field(options_id_col));
    rows.push_back(r);
  }
  PGLOC_RETURN_IF_ERROR(st);
  return rows;
}

std::string HashId(const std::string& text) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;  // FNV prime
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx",
                static_cast<unsigned long long>(h));
  return buf;
}

namespace {

std::string FileStamp(const std::filesystem::path& p) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  if (ec) return "missing";
  const auto mtime = std::filesystem::last_write_time(p, ec);
  return std::to_string(size) + " bytes, mtime " +
         std::to_string(
             static_cast<long long>(mtime.time_since_epoch().count()));
}

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

}  // namespace

std::string DriveIdentityText(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec).lexically_normal();
  std::vector<std::string> lines{"path=" + abs.string()};
  if (fs::is_directory(abs, ec)) {
    for (const auto& e : fs::recursive_directory_iterator(abs, ec)) {
      if (!e.is_regular_file(ec)) continue;
      lines.push_back(fs::relative(e.path(), abs, ec).string() + ": " +
                      FileStamp(e.path()));
    }
  } else {
    lines.push_back(abs.filename().string() + ": " + FileStamp(abs));
  }
  std::sort(lines.begin() + 1, lines.end());
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

std::string SweepOptionsText(const CommandOptions& o) {
  // Flags that do not change a sweep row: where it goes, which (w, b, l),
  // how it is scheduled, and other commands' flags.
  static const std::set<std::string> kIgnored = {"data",
                                                 "manifest",
                                                 "out",
                                                 "overwrite",
                                                 "w",
                                                 "b",
                                                 "l",
                                                 "jobs",
                                                 "shard",
                                                 "drive_shard",
                                                 "window_m",
                                                 "batch_m",
                                                 "kept_m",
                                                 "mode",
                                                 "stream",
                                                 "models",
                                                 "table4",
                                                 "flagfile",
                                                 "fromenv",
                                                 "tryfromenv",
                                                 "undefok",
                                                 "seed",
                                                 "km",
                                                 "bench",
                                                 "reference",
                                                 "datasets",
                                                 "update",
                                                 "tolerance_rel",
                                                 "tolerance_abs_m",
                                                 "render_duration_s",
                                                 "render_truck",
                                                 "render_environment",
                                                 "vo_threads",
                                                 "max_frames",
                                                 "suite",
                                                 "help",
                                                 "helpfull",
                                                 "version"};
  std::vector<std::string> lines;
  size_t start = 0;
  const std::string& c = o.config_used;
  while (start < c.size()) {
    size_t end = c.find('\n', start);
    if (end == std::string::npos) end = c.size();
    const std::string line = c.substr(start, end - start);
    start = end + 1;
    if (line.rfind("--", 0) != 0) continue;
    const std::string name = line.substr(2, line.find('=') - 2);
    if (!kIgnored.count(name)) lines.push_back("flag " + line);
  }
  const RunOptions& r = o.run;
  const LoadOptions& l = o.load;
  lines.push_back("run.gnss_input=" + GnssInputName(r.gnss_input));
  lines.push_back("run.graph.model=" + GraphModelName(r.graph.model));
  lines.push_back("run.graph.gnss_loss=" + LossKindName(r.graph.gnss_loss) +
                  " " + G(r.graph.gnss_loss_scale));
  lines.push_back("run.graph.identity_information=" +
                  G(r.graph.identity_information));
  // G1/G2 switches (issue 19's experiment): each changes the rows.
  lines.push_back("run.graph.gnss_node_start=" +
                  GnssNodeStartName(r.graph.gnss_node_start));
  lines.push_back("run.graph.gnss_heading_information=" +
                  G(r.graph.gnss_heading_information));
  lines.push_back("run.graph.estimate_yaw_rate_bias=" +
                  std::to_string(r.graph.estimate_yaw_rate_bias) + " " +
                  G(r.graph.bias_segment_s));
  lines.push_back("run.solver=" + SolverMethodName(r.solver.method) + " " +
                  std::to_string(r.solver.max_iterations));
  lines.push_back("run.init=" + InitModeName(r.init) + " heading_from_gnss " +
                  std::to_string(r.init_heading_from_gnss));
  lines.push_back("run.gate=" + GateModeName(r.gate.mode) + " " +
                  G(r.gate.translation_threshold_m) + " " +
                  G(r.gate.heading_threshold_deg) + " " + G(r.gate.max_dt_s));
  const OdometryOptions& od = r.odometry;
  lines.push_back("run.odometry=" + G(od.node_distance_m) + " " +
                  G(od.node_heading_deg) + " " + G(od.drift_fraction) + " " +
                  G(od.drift_correlation_m) + " " + G(od.yaw_drift_fraction) +
                  " " + G(od.yaw_rate_sigma_radps) + " " +
                  G(od.yaw_correlation_s) + " " + G(od.standstill_information));
  lines.push_back("run.odometry_source=" +
                  OdometrySourceName(r.odometry_source));
  lines.push_back("run.hopping=fix_batch " +
                  std::to_string(r.hopping.fix_batch) + " fix_start " +
                  std::to_string(r.hopping.fix_start_node) + " iterations " +
                  std::to_string(r.hopping.max_iterations_per_update) +
                  " start " + WindowStartName(r.hopping.window_start));
  lines.push_back("run.default_epx_m=" + G(r.default_epx_m) + " min " +
                  G(r.min_epx_m));
  lines.push_back("load.default_epx_m=" + G(l.default_epx_m));
  lines.push_back("load.bad_rows.skip=" + std::to_string(l.bad_rows.skip));
  lines.push_back("load.smartloc_variant=" + l.smartloc_variant);
  for (const auto& [what, file, columns] :
       {std::tuple<const char*, std::string, std::string>{"can", l.can_file,
                                                          l.can_columns},
        {"gnss", l.gnss_file, l.gnss_columns},
        {"truth", l.truth_file, l.truth_columns},
        {"vo", l.vo_file, ""}}) {
    if (file.empty()) continue;
    std::error_code ec;
    lines.push_back(std::string("load.") + what + "=" +
                    std::filesystem::absolute(file, ec).string() + " (" +
                    FileStamp(file) + ") columns " + columns);
  }
  std::sort(lines.begin(), lines.end());
  std::string s;
  for (const auto& line : lines) s += line + "\n";
  return s;
}

namespace {

// The rows of a previous run's sweep.csv for a resume. Rows are checked one
// by one: a truncated or unreadable row (wrong field count, a field that is
// not a number, the last line without its newline: a copy cut short) is
// noted on `log` and left out, so its configuration is computed again.
StatusOr<std::vector<SweepRow>> ReadRowsToResume(const std::string& path,
                                                 std::ostream& log) {
  std::vector<SweepRow> rows;
  std::ifstream in(path, std::ios::binary);
  if (!in) return rows;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.empty()) return rows;
  const std::string header(kHeader);
  if (text.compare(0, header.size(), header) != 0) {
    // Another layout: a sweep.csv from before the resume keys (its rows
    // have no ids, so they cannot be matched to these options).
    auto old = ReadSweepCsv(path);
    if (!old.ok()) {
      return DataError(path + ": not a pgloc sweep.csv (" +
                       old.status().message() +
                       "); use --overwrite to start again");
    }
    return old;
  }
  size_t start = header.size();
  int line_no = 1;
  while (start < text.size()) {
    ++line_no;
    size_t end = text.find('\n', start);
    const bool cut = end == std::string::npos;
    if (cut) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    std::vector<std::string> f;
    size_t a = 0;
    for (;;) {
      const size_t b = line.find(',', a);
      f.push_back(line.substr(a, b == std::string::npos ? b : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    auto bad = [&](const std::string& why) {
      log << "sweep: " << path << ":" << line_no << ": " << why
          << "; that configuration is computed again\n";
    };
    if (cut) {
      bad("truncated row (no end of line)");
      continue;
    }
    if (static_cast<int>(f.size()) != kFields) {
      bad("truncated row (" + std::to_string(f.size()) + " of " +
          std::to_string(kFields) + " fields)");
      continue;
    }
    SweepRow r;
    r.drive = f[0];
    const std::array<double*, 11> d = NumericFields(&r);
    double t[6];
    int n[3];
    bool ok = !r.drive.empty();
    for (int i = 0; ok && i < 20; ++i) {
      const std::string& v = f[i + 1];
      char* e = nullptr;
      const double x = std::strtod(v.c_str(), &e);
      ok = !v.empty() && *e == '\0' && std::isfinite(x);
      if (!ok) {
        bad("field " + std::to_string(i + 2) + " '" + v + "' is not a number");
        break;
      }
      if (i < 11) {
        *d[i] = x;
      } else if (i < 14) {
        n[i - 11] = static_cast<int>(x);
      } else {
        t[i - 14] = x;
      }
    }
    if (!ok) continue;
    r.online.n = r.window_final.n = n[0];
    r.windows = n[1];
    r.iterations = n[2];
    r.total_s = t[0];
    r.iteration_mean_ms = t[1];
    r.iteration_p50_ms = t[2];
    r.iteration_p99_ms = t[3];
    r.iteration_max_ms = t[4];
    r.update_rate_hz = t[5];
    r.drive_id = f[21];
    r.options_id = f[22];
    if (r.drive_id.size() != 16 || r.options_id.size() != 16) {
      bad("truncated row (resume keys cut short)");
      continue;
    }
    rows.push_back(r);
  }
  return rows;
}

// Lines of `a` not in `b`, at most 6, joined by "; ".
std::string LinesNotIn(const std::string& a, const std::string& b) {
  std::set<std::string> in_b;
  std::istringstream sb(b);
  for (std::string l; std::getline(sb, l);) in_b.insert(l);
  std::istringstream sa(a);
  std::string out;
  int k = 0;
  for (std::string l; std::getline(sa, l);) {
    if (in_b.count(l)) continue;
    if (k++ < 6) out += (out.empty() ? "" : "; ") + l;
  }
  if (k > 6) out += "; ... (" + std::to_string(k - 6) + " more)";
  return out.empty() ? "(none)" : out;
}

}  // namespace

CommandResult SweepCommand(const CommandOptions& o, const SweepOptions& sw,
                           std::ostream& log) {
  CommandResult out;
  std::string why;
  if (!sw.IsValid(&why)) {
    out.status = InvalidArgumentError(why);
    return out;
  }
  if ((o.data.empty() && o.manifest.file.empty()) || o.out_dir.empty()) {
    out.status = InvalidArgumentError("sweep needs drives and --out DIR");
    return out;
  }
  // --data drives, or a manifest's entries (manifest.h): an entry that
  // cannot be loaded is reported by name and the others are swept.
  std::vector<Drive> drives;
  std::vector<std::string> drive_ids, drive_paths;
  std::vector<std::string> failed;
  const std::vector<ManifestEntry> entries = BatchEntries(o.manifest, o.data);
  size_t first = 0, last = 0;
  ShardRange(entries.size(), sw.drive_shard_index, sw.drive_shard_count, &first,
             &last);
  for (size_t i = first; i < last; ++i) {
    const ManifestEntry& e = entries[i];
    auto d = LoadEntryDrive(e, o.load);
    if (!d.ok() && o.manifest.file.empty()) {
      out.status = d.status();
      return out;
    }
    if (!d.ok()) {
      failed.push_back(EntryLocation(o.manifest, e) + ": " +
                       d.status().message());
      log << "pgloc: error: " << failed.back()
          << "; skipped, the rest still run\n";
      continue;
    }
    drives.push_back(std::move(*d));
    drive_ids.push_back(HashId(EntryIdentityText(e)));
    drive_paths.push_back(e.simulated ? "sim:" + e.sim_suite : e.path);
  }
  // Two drives with one `name:` get their own rows; each row carries its
  // drive's identity (path and content) and the options' (resume keys).
  std::set<std::string> names_used;
  for (size_t d = 0; d < drives.size(); ++d)
    drives[d].name = UniqueDriveName(drives[d].name, &names_used);
  struct Job {
    size_t drive;
    double w, b, l;
  };
  std::vector<Job> jobs;
  size_t index = 0;
  for (size_t d = 0; d < drives.size(); ++d)
    for (double w : sw.window_m)
      for (double b : sw.batch_m)
        for (double l0 : sw.kept_m) {
          // The kept length must be shorter than the window: for w <= l
          // (e.g. the paper's w = 500 with l = 500), keep half the window.
          const double l = l0 >= w ? 0.5 * w : l0;
          if (static_cast<int>(index++ % sw.shard_count) == sw.shard_index - 1)
            jobs.push_back({d, w, b, l});
        }
  // Resume: keep the rows of a previous run of this sweep, if they were
  // computed with these options from these drives' files.
  auto folder = OutputFolder::Open(o.out_dir, OutputFolder::Mode::kInPlace);
  if (!folder.ok()) {
    out.status = folder.status();
    return out;
  }
  const std::string csv_path = o.out_dir + "/sweep.csv";
  const std::string options_path = o.out_dir + "/sweep_options.txt";
  const std::string options_text = SweepOptionsText(o);
  const std::string options_id = HashId(options_text);
  std::vector<SweepRow> rows;
  std::error_code ec;
  // Temporary files of a killed run (never renamed into place) are stale.
  for (const auto& e : std::filesystem::directory_iterator(o.out_dir, ec)) {
    if (e.path().filename().string().rfind("sweep", 0) == 0 &&
        e.path().string().find(".tmp.") != std::string::npos) {
      std::filesystem::remove(e.path(), ec);
    }
  }
  if (!o.overwrite) {
    auto prev = ReadRowsToResume(csv_path, log);
    if (!prev.ok()) {
      out.status = prev.status();
      return out;
    }
    rows = *prev;
    int other_options = 0;
    std::string changed_drives;
    for (const SweepRow& r : rows) {
      if (r.options_id != options_id) ++other_options;
      for (size_t d = 0; d < drives.size(); ++d) {
        if (r.drive == drives[d].name && r.drive_id != drive_ids[d] &&
            changed_drives.find("'" + r.drive + "'") == std::string::npos) {
          changed_drives += (changed_drives.empty() ? "" : ", ") +
                            ("'" + r.drive + "' (" + drive_paths[d] + ")");
        }
      }
    }
    if (other_options > 0) {
      std::ifstream f(options_path);
      std::stringstream then;
      then << f.rdbuf();
      const std::string was = then.str();
      out.status = InvalidArgumentError(
          csv_path + ": " + std::to_string(other_options) + " of " +
          std::to_string(rows.size()) +
          " rows were computed with other options (" +
          (was.empty() ? std::string("not recorded")
                       : "now " + LinesNotIn(options_text, was) + "; then " +
                             LinesNotIn(was, options_text)) +
          "); not resumed: use --overwrite to discard them, or another "
          "--out");
      return out;
    }
    if (!changed_drives.empty()) {
      out.status = InvalidArgumentError(
          csv_path + ": the files of drive " + changed_drives +
          " changed since its rows were computed (size or mtime); not "
          "resumed: use --overwrite to discard the rows, or another --out");
      return out;
    }
  } else if (std::filesystem::exists(csv_path, ec)) {
    log << "sweep: --overwrite: the rows in " << csv_path << " are discarded\n";
  }
  out.status = WriteFileAtomic(options_path, options_text);
  if (!out.status.ok()) return out;
  std::map<Key, bool> done;
  for (const auto& r : rows) done[KeyOf(r)] = true;
  std::vector<Job> todo;
  for (const Job& j : jobs)
    if (!done.count({drives[j.drive].name, drive_ids[j.drive], j.w, j.b, j.l}))
      todo.push_back(j);
  log << "sweep: " << jobs.size() << " configurations in this shard, "
      << (jobs.size() - todo.size()) << " already done\n";

  const int threads =
      sw.jobs > 0 ? sw.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::atomic<size_t> next{0};
  std::mutex mu;
  const auto start = std::chrono::steady_clock::now();
  size_t finished = 0;
  Status first_error;
  auto worker = [&]() {
    for (size_t k = next++; k < todo.size(); k = next++) {
      if (sw.cancel != nullptr && sw.cancel->load()) break;
      const Job& j = todo[k];
      RunOptions ro = o.run;
      ro.mode = BackEnd::kHopping;
      ro.hopping.window_m = j.w;
      ro.hopping.batch_m = j.b;
      ro.hopping.kept_m = j.l;
      auto r = RunDrive(drives[j.drive], ro);
      std::lock_guard<std::mutex> lock(mu);
      if (!r.ok()) {
        if (first_error.ok()) first_error = r.status();
        continue;
      }
      SweepRow row;
      row.drive = drives[j.drive].name;
      row.drive_id = drive_ids[j.drive];
      row.options_id = options_id;
      row.window_m = j.w;
      row.batch_m = j.b;
      row.kept_m = j.l;
      row.online = r->fused.metrics;
      row.window_final = r->window_final.metrics;
      row.windows = r->hopping.windows;
      row.iterations = r->hopping.iterations;
      row.total_s = r->hopping.total_s;
      const TimingStats t = Summarise(r->hopping.iteration_s);
      row.iteration_mean_ms = 1e3 * t.mean_s;
      row.iteration_p50_ms = 1e3 * t.p50_s;
      row.iteration_p99_ms = 1e3 * t.p99_s;
      row.iteration_max_ms = 1e3 * t.max_s;
      row.update_rate_hz = t.mean_s > 0 ? 1.0 / t.mean_s : 0.0;
      rows.push_back(row);
      ++finished;
      // Saved after every configuration (atomically), so a killed sweep
      // loses at most the configurations that were running.
      std::vector<SweepRow> snapshot = rows;
      SortRows(&snapshot);
      Status ws = WriteFileAtomic(csv_path, SweepCsv(snapshot));
      if (ws.ok()) ws = TestStopPoint("sweep_row");
      if (sw.on_row_saved) sw.on_row_saved(finished);
      if (!ws.ok() && first_error.ok()) first_error = ws;
      if (sw.progress) {
        const double el = std::chrono::duration<double>(
                              std::chrono::steady_clock::now() - start)
                              .count();
        const double rate = finished / std::max(el, 1e-9);
        std::fprintf(stderr, "\rsweep %zu/%zu  %.2f configs/s  ETA %.0f s   ",
                     finished, todo.size(), rate,
                     (todo.size() - finished) / std::max(rate, 1e-9));
        if (finished == todo.size()) std::fprintf(stderr, "\n");
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  SortRows(&rows);
  // Written even after an error, so what finished is kept for a resume.
  Status ws = WriteFileAtomic(csv_path, SweepCsv(rows));
  if (ws.ok())
    ws = WriteFileAtomic(o.out_dir + "/sweep_average.csv",
                         SweepAverageCsv(rows));
  out.status = first_error.ok() ? ws : first_error;
  log << "sweep: " << rows.size() << " rows in " << csv_path << "\n";
  if (sw.cancel != nullptr && sw.cancel->load() && out.status.ok()) {
    const size_t missing = jobs.size() - std::min(jobs.size(), rows.size());
    out.status = Status(StatusCode::kInternal,
                        "sweep interrupted: " + std::to_string(missing) +
                            " configurations not finished; run the same "
                            "command again to resume");
  }
  if (out.status.ok() && !failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += "\n  " + f;
    out.status = DataError(std::to_string(failed.size()) +
                           " drives of the manifest failed; the sweep holds "
                           "the others:" +
                           list);
  }
  return out;
}

CommandResult MergeCommand(const std::vector<std::string>& shard_dirs,
                           const std::string& out_dir, std::ostream& log) {
  CommandResult out;
  if (shard_dirs.empty() || out_dir.empty()) {
    out.status =
        InvalidArgumentError("merge needs shard folders and --out DIR");
    return out;
  }
  // Shards of `pgloc eval --shard K/N` join into one table (eval_merge.h).
  if (IsEvalFolder(shard_dirs.front()))
    return MergeEvalCommand(shard_dirs, out_dir, log);
  auto folder = OutputFolder::Open(out_dir, OutputFolder::Mode::kInPlace);
  if (!folder.ok()) {
    out.status = folder.status();
    return out;
  }
  std::map<Key, SweepRow> merged;
  std::map<std::string, std::string> options_ids;  // id -> a shard with it
  for (const auto& dir : shard_dirs) {
    auto rows = ReadSweepCsv(dir + "/sweep.csv");
    if (!rows.ok()) {
      out.status = rows.status();
      return out;
    }
    for (const auto& r : *rows) {
      merged[KeyOf(r)] = r;
      if (!r.options_id.empty()) options_ids[r.options_id] = dir;
    }
  }
  // Shards of one sweep share its options; rows of different sweeps are not
  // one table.
  if (options_ids.size() > 1) {
    std::string list;
    for (const auto& [id, dir] : options_ids)
      list += (list.empty() ? "" : ", ") + id + " (" + dir + ")";
    out.status = InvalidArgumentError(
        "merge: the shards were computed with different options (options_id " +
        list + "; see each folder's sweep_options.txt)");
    return out;
  }
  std::vector<SweepRow> rows;
  for (auto& [k, r] : merged) rows.push_back(r);
  out.status = MakeDirectories(out_dir);
  if (out.status.ok())
    out.status = WriteFileAtomic(out_dir + "/sweep.csv", SweepCsv(rows));
  if (out.status.ok())
    out.status =
        WriteFileAtomic(out_dir + "/sweep_average.csv", SweepAverageCsv(rows));
  log << "merge: " << rows.size() << " rows from " << shard_dirs.size()
      << " shards\n";
  return out;
}

}  // namespace pgloc
