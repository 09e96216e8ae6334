#include "commands/compare.h"

#include <algorithm>
#include <cstdio>

#include "commands/regress_command.h"
#include "io/text/atomic_file.h"
#include "io/text/format_util.h"
#include "sim/gnss_ranges.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

std::string F(double v, int d = 2) { return FormatPrintfFixed(v, d); }

}  // namespace

StatusOr<EstimatorResult> RunEkfBaseline(const Drive& drive,
                                         const RunOptions& run,
                                         const EkfOptions& ekf) {
  PGLOC_ASSIGN_OR_RETURN(const EkfTrack track, RunEkfOnDrive(drive, run, ekf));
  EstimatorResult out;
  out.drive = drive.name;
  out.method = "ekf";
  out.compute_s = track.compute_s;
  if (!drive.truth.empty()) {
    const TruthInterpolator truth(drive.truth, UtmProjector(track.zone));
    // Score on the epochs that have odometry, like the pose graph; before
    // its start the filter has only the fix.
    std::vector<double> ts;
    std::vector<Eigen::Vector2d> es;
    for (size_t i = 0; i < track.fixes.size(); ++i) {
      const double t = track.fixes[i].t_s;
      if (t < drive.can.front().t_s || t > drive.can.back().t_s) continue;
      ts.push_back(t);
      es.push_back(track.started[i] ? track.world_T_vehicle[i].Translation()
                                    : track.fixes[i].utm_m);
    }
    out.metrics = ScoreTrack(ts, es, truth).metrics;
  }
  const TimingStats st = Summarise(track.update_s);
  out.update_p50_ms = 1e3 * st.p50_s;
  out.update_p99_ms = 1e3 * st.p99_s;
  const double duration = drive.can.back().t_s - drive.can.front().t_s;
  out.realtime_factor = duration / std::max(out.compute_s, 1e-9);
  return out;
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

namespace {

EstimatorResult FromRun(const DriveResult& r, const std::string& method,
                        double duration_s) {
  EstimatorResult e;
  e.drive = r.name;
  e.method = method;
  e.metrics = r.fused.metrics;
  if (r.mode == BackEnd::kHopping) {
    const TimingStats st = Summarise(r.hopping.iteration_s);
    e.update_p50_ms = 1e3 * st.p50_s;
    e.update_p99_ms = 1e3 * st.p99_s;
    e.compute_s = r.hopping.total_s;
  } else {
    e.compute_s = r.solver.time_s;
  }
  e.realtime_factor = duration_s / std::max(e.compute_s, 1e-9);
  return e;
}

}  // namespace

std::vector<EstimatorSummary> SummariseEstimators(
    const std::vector<EstimatorResult>& rows) {
  std::vector<EstimatorSummary> out;
  std::vector<std::vector<double>> rmse;
  for (const EstimatorResult& r : rows) {
    // The drive's raw GNSS row.
    const EstimatorResult* raw = nullptr;
    for (const EstimatorResult& g : rows)
      if (g.drive == r.drive && g.method == "raw GNSS") raw = &g;
    size_t i = 0;
    while (i < out.size() && out[i].method != r.method) ++i;
    if (i == out.size()) {
      out.push_back({});
      out.back().method = r.method;
      rmse.emplace_back();
    }
    EstimatorSummary& s = out[i];
    ++s.drives;
    s.mean_rmse_m += r.metrics.rmse_m;
    s.mean_prec_m += r.metrics.prec_m;
    s.worst_max_m = std::max(s.worst_max_m, r.metrics.max_m);
    if (raw != nullptr && r.metrics.rmse_m > raw->metrics.rmse_m)
      ++s.worse_than_raw;
    rmse[i].push_back(r.metrics.rmse_m);
  }
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].mean_rmse_m /= out[i].drives;
    out[i].mean_prec_m /= out[i].drives;
    std::vector<double>& v = rmse[i];
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    out[i].median_rmse_m =
        n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  return out;
}

CommandResult CompareCommand(const CommandOptions& o, std::ostream& log) {
  CommandResult out;
  if ((o.data.empty() && o.sim_canyon_drives <= 0) || o.out_dir.empty()) {
    out.status = InvalidArgumentError(
        "compare needs drives (or --sim_canyon N) and --out DIR");
    return out;
  }
  if (o.sim_canyon_drives < 0 || o.sim_canyon_drives > 1000) {
    out.status = InvalidArgumentError("--sim_canyon must be in [0, 1000]");
    return out;
  }
  // Locked, staged and replaced as a whole, as a run folder (commands.h).
  auto folder = OutputFolder::Open(o.out_dir, OutputFolder::Mode::kReplace);
  if (!folder.ok()) {
    out.status = folder.status();
    return out;
  }
  out.status = CheckOutDir(o.out_dir, o.overwrite);
  if (!out.status.ok()) return out;
  std::vector<EstimatorResult> rows;
  const size_t n_drives =
      o.data.size() + static_cast<size_t>(o.sim_canyon_drives);
  for (size_t d = 0; d < n_drives; ++d) {
    auto drive = [&]() -> StatusOr<Drive> {
      if (d < o.data.size()) return LoadDrive(o.data[d], o.load);
      // Issue 18's canyon drives, other seeds than the gate's.
      const size_t i = d - o.data.size();
      DriveProfile profile = CanyonDriveProfile();
      char name[32];
      std::snprintf(name, sizeof name, "canyon-sim-%02zu", i + 1);
      profile.name = name;
      auto sim =
          SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                              SuiteDriveSeed(o.sim_seed, 300 + i), nullptr);
      if (!sim.ok()) return sim.status();
      return std::move(sim->drive);
    }();
    if (!drive.ok()) {
      out.status = drive.status();
      return out;
    }
    const double duration =
        drive->can.empty() ? 0.0
                           : drive->can.back().t_s - drive->can.front().t_s;
    RunOptions global = o.run;
    global.mode = BackEnd::kGlobal;
    RunOptions online = o.run;
    online.mode = BackEnd::kHopping;
    RunOptions paper = PaperRunOptions();
    paper.mode = BackEnd::kHopping;
    // Issue 11: the old window carried as a marginalisation prior instead
    // of copying and fixing the new window's first node.
    RunOptions online_marg = online;
    online_marg.hopping.window_start = WindowStart::kMarginalize;
    RunOptions paper_marg = paper;
    paper_marg.hopping.window_start = WindowStart::kMarginalize;
    const std::pair<std::string, RunOptions> runs[] = {
        {"online (pgloc defaults)", online},
        {"online (pgloc defaults, marginalise)", online_marg},
        {"online (paper scheme)", paper},
        {"online (paper scheme, marginalise)", paper_marg},
        {"global optimum", global}};
    bool first = true;
    for (const auto& [name, ro] : runs) {
      auto r = RunDrive(*drive, ro);
      if (!r.ok()) {
        out.status = r.status();
        return out;
      }
      if (first) {
        EstimatorResult g;
        g.drive = r->name;
        g.method = "raw GNSS";
        g.metrics = r->gnss.metrics;
        rows.push_back(g);
        first = false;
      }
      rows.push_back(FromRun(*r, name, duration));
    }
    if (!drive->pseudoranges.empty()) {
      // Issue 10: every pseudorange a residual (max-mixture, self-tuning).
      RunOptions tight_global = global, tight_online = online;
      tight_global.gnss_input = tight_online.gnss_input =
          GnssInput::kPseudorange;
      const std::pair<std::string, RunOptions> tight_runs[] = {
          {"tightly coupled, online (sliding window)", tight_online},
          {"tightly coupled, global", tight_global}};
      for (const auto& [name, ro] : tight_runs) {
        auto r = RunDrive(*drive, ro);
        if (!r.ok()) {
          out.status = r.status();
          return out;
        }
        rows.push_back(FromRun(*r, name, duration));
      }
    }
    auto e = RunEkfBaseline(*drive, o.run, EkfOptions());
    if (!e.ok()) {
      out.status = e.status();
      return out;
    }
    rows.push_back(*e);
    EkfOptions gated;
    gated.gate_chi2 = 9.21;  // 99 % of chi-square with 2 dof
    auto eg = RunEkfBaseline(*drive, o.run, gated);
    if (!eg.ok()) {
      out.status = eg.status();
      return out;
    }
    eg->method = "ekf, chi2 gate 99 %";
    rows.push_back(*eg);
  }
  std::string md =
      "| drive | estimator | Max | Acc | Prec | RMSE | n | update p50 ms | "
      "update p99 ms | real-time factor |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  std::string csv =
      "drive,estimator,max_m,acc_m,prec_m,rmse_m,n,update_p50_ms,update_p99_ms,"
      "realtime_factor\n";
  for (const auto& r : rows) {
    const bool online = r.update_p50_ms > 0;
    md += "| " + r.drive + " | " + r.method + " | " + F(r.metrics.max_m) +
          " | " + F(r.metrics.acc_m) + " | " + F(r.metrics.prec_m) + " | " +
          F(r.metrics.rmse_m) + " | " + std::to_string(r.metrics.n) + " | " +
          (online ? F(r.update_p50_ms, 3) : "") + " | " +
          (online ? F(r.update_p99_ms, 3) : "") + " | " +
          (r.realtime_factor > 0 ? F(r.realtime_factor, 0) : "") + " |\n";
    csv += CsvField(r.drive) + "," + CsvField(r.method) + "," +
           F(r.metrics.max_m, 4) + "," + F(r.metrics.acc_m, 4) + "," +
           F(r.metrics.prec_m, 4) + "," + F(r.metrics.rmse_m, 4) + "," +
           std::to_string(r.metrics.n) + "," + F(r.update_p50_ms, 4) + "," +
           F(r.update_p99_ms, 4) + "," + F(r.realtime_factor, 1) + "\n";
  }
  md +=
      "\nOnline estimators output, at every GNSS epoch, the pose known at that "
      "moment; the global optimum uses all data (for reference). Metres.\n";
  std::string summary_csv =
      "estimator,drives,mean_rmse_m,median_rmse_m,mean_prec_m,worst_max_m,"
      "worse_than_raw\n";
  if (n_drives > 1) {
    // Over the drives: what a fleet would see, and how often fusion made a
    // drive worse than the receiver alone.
    md +=
        "\n| estimator | drives | mean RMSE | median RMSE | mean Prec | worst "
        "Max | RMSE worse than raw GNSS |\n"
        "|---|---:|---:|---:|---:|---:|---:|\n";
    for (const EstimatorSummary& e : SummariseEstimators(rows)) {
      md += "| " + e.method + " | " + std::to_string(e.drives) + " | " +
            F(e.mean_rmse_m) + " | " + F(e.median_rmse_m) + " | " +
            F(e.mean_prec_m) + " | " + F(e.worst_max_m) + " | " +
            (e.method == "raw GNSS" ? std::string("")
                                    : std::to_string(e.worse_than_raw)) +
            " |\n";
      summary_csv += CsvField(e.method) + "," + std::to_string(e.drives) + "," +
                     F(e.mean_rmse_m, 4) + "," + F(e.median_rmse_m, 4) + "," +
                     F(e.mean_prec_m, 4) + "," + F(e.worst_max_m, 4) + "," +
                     std::to_string(e.worse_than_raw) + "\n";
    }
  }
  const std::string& stage = (*folder)->write_dir();
  out.status = WriteFileAtomic(stage + "/compare.md", md);
  if (out.status.ok())
    out.status = WriteFileAtomic(stage + "/compare.csv", csv);
  if (out.status.ok() && n_drives > 1)
    out.status = WriteFileAtomic(stage + "/compare_summary.csv", summary_csv);
  if (out.status.ok()) out.status = (*folder)->Commit();
  log << md;
  return out;
}

}  // namespace pgloc
