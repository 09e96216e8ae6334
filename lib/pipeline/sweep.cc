#include "pipeline/sweep.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>

#include "io/atomic_file.h"
#include "io/csv_table.h"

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
  return true;
}

namespace {

constexpr char kHeader[] =
    "drive,w_m,b_m,l_m,online_max_m,online_acc_m,online_prec_m,online_rmse_m,"
    "final_max_m,final_acc_m,final_prec_m,final_rmse_m,n,windows,iterations,"
    "total_s,iteration_mean_ms,iteration_p50_ms,iteration_p99_ms,"
    "iteration_max_ms,update_rate_hz\n";

std::string Row(const SweepRow& r) {
  char buf[640];
  std::snprintf(buf, sizeof(buf),
                "%s,%g,%g,%g,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%d,"
                "%.6f,%.4f,%.4f,%.4f,%.4f,%.2f\n",
                r.drive.c_str(), r.window_m, r.batch_m, r.kept_m,
                r.online.max_m, r.online.acc_m, r.online.prec_m,
                r.online.rmse_m, r.window_final.max_m, r.window_final.acc_m,
                r.window_final.prec_m, r.window_final.rmse_m, r.online.n,
                r.windows, r.iterations, r.total_s, r.iteration_mean_ms,
                r.iteration_p50_ms, r.iteration_p99_ms, r.iteration_max_ms,
                r.update_rate_hz);
  return buf;
}

using Key = std::tuple<std::string, double, double, double>;
Key KeyOf(const SweepRow& r) {
  return {r.drive, r.window_m, r.batch_m, r.kept_m};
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
  for (const auto& [k, g] : groups) {
    SweepRow a;
    a.drive = "average(" + std::to_string(g.size()) + ")";
    std::tie(a.window_m, a.batch_m, a.kept_m) = k;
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
    s += Row(a);
  }
  return s;
}

StatusOr<std::vector<SweepRow>> ReadSweepCsv(const std::string& path) {
  auto csv = CsvReader::Open(path);
  if (!csv.ok()) return csv.status();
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
    auto c = csv->RequireColumn(n);
    if (!c.ok()) return c.status();
    col.push_back(*c);
  }
  std::vector<SweepRow> rows;
  Status st;
  while (csv->Next(&st)) {
    SweepRow r;
    r.drive = std::string(csv->Field(col[0]));
    double* d[] = {&r.window_m,
                   &r.batch_m,
                   &r.kept_m,
                   &r.online.max_m,
                   &r.online.acc_m,
                   &r.online.prec_m,
                   &r.online.rmse_m,
                   &r.window_final.max_m,
                   &r.window_final.acc_m,
                   &r.window_final.prec_m,
                   &r.window_final.rmse_m};
    for (int i = 0; i < 11; ++i) {
      auto v = csv->Double(col[i + 1]);
      if (!v.ok()) return v.status();
      *d[i] = *v;
    }
    int* n[] = {&r.online.n, &r.windows, &r.iterations};
    for (int i = 0; i < 3; ++i) {
      auto v = csv->Int(col[12 + i]);
      if (!v.ok()) return v.status();
      *n[i] = *v;
    }
    double* t[] = {&r.total_s,          &r.iteration_mean_ms,
                   &r.iteration_p50_ms, &r.iteration_p99_ms,
                   &r.iteration_max_ms, &r.update_rate_hz};
    for (int i = 0; i < 6; ++i) {
      auto v = csv->Double(col[15 + i]);
      if (!v.ok()) return v.status();
      *t[i] = *v;
    }
    r.window_final.n = r.online.n;
    rows.push_back(r);
  }
  if (!st.ok()) return st;
  return rows;
}

CommandResult SweepCommand(const CommandOptions& o, const SweepOptions& sw,
                           std::ostream& log) {
  CommandResult out;
  std::string why;
  if (!sw.IsValid(&why)) {
    out.status = InvalidArgumentError(why);
    return out;
  }
  if (o.data.empty() || o.out_dir.empty()) {
    out.status = InvalidArgumentError("sweep needs drives and --out DIR");
    return out;
  }
  std::vector<Drive> drives;
  for (const auto& path : o.data) {
    auto d = LoadDrive(path, o.load);
    if (!d.ok()) {
      out.status = d.status();
      return out;
    }
    drives.push_back(std::move(*d));
  }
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
  // Resume: keep the rows of a previous run of this sweep.
  out.status = MakeDirectories(o.out_dir);
  if (!out.status.ok()) return out;
  const std::string csv_path = o.out_dir + "/sweep.csv";
  std::vector<SweepRow> rows;
  std::error_code ec;
  // Temporary files of a killed run (never renamed into place) are stale.
  for (const auto& e : std::filesystem::directory_iterator(o.out_dir, ec)) {
    if (e.path().filename().string().rfind("sweep", 0) == 0 &&
        e.path().string().find(".tmp.") != std::string::npos) {
      std::filesystem::remove(e.path(), ec);
    }
  }
  if (std::filesystem::exists(csv_path, ec)) {
    auto prev = ReadSweepCsv(csv_path);
    if (prev.ok()) rows = *prev;
  }
  std::map<Key, bool> done;
  for (const auto& r : rows) done[KeyOf(r)] = true;
  std::vector<Job> todo;
  for (const Job& j : jobs)
    if (!done.count({drives[j.drive].name, j.w, j.b, j.l})) todo.push_back(j);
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
      row.drive = r->name;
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
      const Status ws = WriteFileAtomic(csv_path, SweepCsv(snapshot));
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
  std::map<Key, SweepRow> merged;
  for (const auto& dir : shard_dirs) {
    auto rows = ReadSweepCsv(dir + "/sweep.csv");
    if (!rows.ok()) {
      out.status = rows.status();
      return out;
    }
    for (const auto& r : *rows) merged[KeyOf(r)] = r;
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
