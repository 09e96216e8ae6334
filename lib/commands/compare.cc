#include "commands/compare.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "commands/regress_command.h"
#include "io/text/atomic_file.h"
#include "io/text/format_util.h"
#include "pipeline/front_end.h"

namespace pgloc {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string F(double v, int d = 2) { return FormatPrintfFixed(v, d); }

}  // namespace

StatusOr<EstimatorResult> RunEkfBaseline(const Drive& drive,
                                         const RunOptions& run,
                                         const EkfOptions& ekf,
                                         EkfTrack* track) {
  std::string why;
  if (!ekf.IsValid(&why)) return InvalidArgumentError(why);
  if (drive.can.size() < 2) return DataError("EKF: fewer than 2 CAN samples");
  if (drive.gnss.empty()) return DataError("EKF: no GNSS fix");
  // RunDrive's zone: forced, else the zone of most fixes.
  PGLOC_ASSIGN_OR_RETURN(UtmZone drive_zone, DriveZone(drive));
  const UtmZone zone = drive_zone;
  const UtmProjector utm(zone);
  const std::string gnss_path =
      drive.gnss_path.empty() ? drive.source : drive.gnss_path;
  struct Fix {
    double t;
    Eigen::Vector2d p;
    Eigen::Matrix2d r;
  };
  std::vector<Fix> fixes;
  for (const GnssFix& g : drive.gnss) {
    if (g.mode < 2) continue;
    double ex = 0.0, ey = 0.0;
    const std::string source = FixExpectedErrors(g, run, &ex, &ey);
    ex = std::max(ex, run.min_epx_m);
    ey = std::max(ey, run.min_epx_m);
    Eigen::Matrix2d r = Eigen::Matrix2d::Zero();
    r(0, 0) = ex * ex / 4.0;
    r(1, 1) = ey * ey / 4.0;
    Eigen::Vector2d p;
    std::string unprojectable;
    if (!utm.Forward(g.lat_deg, g.lon_deg, &p, &unprojectable)) {
      return UnprojectableError(gnss_path, g.line, "fix", g.t_s, g.lat_deg,
                                g.lon_deg, zone, drive.utm_zone.has_value(),
                                unprojectable);
    }
    fixes.push_back({g.t_s, p, r});
    if (track != nullptr) {
      track->epx_m.push_back(ex);
      track->epy_m.push_back(ey);
      track->sigma_source.push_back(source);
    }
  }
  if (track != nullptr) {
    track->zone = zone;
    for (const Fix& f : fixes) {
      track->t_s.push_back(f.t);
      track->fix_utm_m.push_back(f.p);
    }
    track->world_T_vehicle.assign(fixes.size(), Pose2());
    track->started.assign(fixes.size(), false);
    track->accepted.assign(fixes.size(), false);
    track->chi2.assign(fixes.size(), -1.0);
  }
  // Start: the first fix init_heading_distance_m from an earlier one
  // (within kCourseWindowS).
  size_t start = fixes.size();
  double heading = 0.0;
  for (size_t b = 1; b < fixes.size() && start == fixes.size(); ++b) {
    for (size_t a = 0; a < b; ++a) {
      if (fixes[b].t - fixes[a].t > kCourseWindowS) continue;
      const Eigen::Vector2d d = fixes[b].p - fixes[a].p;
      if (d.norm() >= run.init_heading_distance_m) {
        start = b;
        heading = std::atan2(d.y(), d.x());
        break;
      }
    }
  }
  EstimatorResult out;
  out.drive = drive.name;
  out.method = "ekf";
  std::vector<double> t;
  std::vector<Eigen::Vector2d> est;
  std::vector<double> updates_s;
  const auto t_all = Clock::now();
  for (size_t i = 0; i < std::min(start, fixes.size()); ++i) {
    t.push_back(fixes[i].t);
    est.push_back(fixes[i].p);
  }
  if (start < fixes.size()) {
    Ekf filter(ekf, Pose2(fixes[start].p.x(), fixes[start].p.y(), heading));
    t.push_back(fixes[start].t);
    est.push_back(fixes[start].p);
    if (track != nullptr) {
      track->world_T_vehicle[start] = filter.pose();
      track->started[start] = true;
      track->accepted[start] = true;
    }
    size_t k = 0;  // CAN interval index
    while (k + 1 < drive.can.size() && drive.can[k + 1].t_s <= fixes[start].t)
      ++k;
    double now = fixes[start].t;
    for (size_t i = start + 1; i < fixes.size(); ++i) {
      const auto t0 = Clock::now();
      // Predict through the CAN samples up to the fix time.
      while (now < fixes[i].t && k + 1 < drive.can.size()) {
        const CanSample& a = drive.can[k];
        const CanSample& b = drive.can[k + 1];
        const double end = std::min(b.t_s, fixes[i].t);
        const bool gap = b.t_s - a.t_s > run.odometry.max_can_gap_s;
        const double v = gap ? 0.0 : 0.5 * (a.speed_mps + b.speed_mps);
        const double w =
            gap ? 0.0 : 0.5 * (a.yaw_rate_radps + b.yaw_rate_radps);
        if (end > now) filter.Predict(v, w, end - now);
        now = end;
        if (now >= b.t_s) ++k;
      }
      double chi2 = -1.0;
      const bool used = filter.Update(fixes[i].p, fixes[i].r, &chi2);
      updates_s.push_back(Seconds(t0, Clock::now()));
      if (track != nullptr) {
        track->world_T_vehicle[i] = filter.pose();
        track->started[i] = true;
        track->accepted[i] = used;
        track->chi2[i] = chi2;
      }
      t.push_back(fixes[i].t);
      est.push_back(filter.pose().Translation());
    }
  }
  out.compute_s = Seconds(t_all, Clock::now());
  if (!drive.truth.empty()) {
    const TruthInterpolator truth(drive.truth, utm);
    // Score on the epochs that have odometry, like the pose graph.
    std::vector<double> ts;
    std::vector<Eigen::Vector2d> es;
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] < drive.can.front().t_s || t[i] > drive.can.back().t_s) continue;
      ts.push_back(t[i]);
      es.push_back(est[i]);
    }
    out.metrics = ScoreTrack(ts, es, truth).metrics;
  }
  const TimingStats st = Summarise(updates_s);
  out.update_p50_ms = 1e3 * st.p50_s;
  out.update_p99_ms = 1e3 * st.p99_s;
  const double duration = drive.can.back().t_s - drive.can.front().t_s;
  out.realtime_factor = duration / std::max(out.compute_s, 1e-9);
  return out;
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

CommandResult CompareCommand(const CommandOptions& o, std::ostream& log) {
  CommandResult out;
  if (o.data.empty() || o.out_dir.empty()) {
    out.status = InvalidArgumentError("compare needs drives and --out DIR");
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
  for (const auto& path : o.data) {
    auto drive = LoadDrive(path, o.load);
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
    csv += r.drive + "," + r.method + "," + F(r.metrics.max_m, 4) + "," +
           F(r.metrics.acc_m, 4) + "," + F(r.metrics.prec_m, 4) + "," +
           F(r.metrics.rmse_m, 4) + "," + std::to_string(r.metrics.n) + "," +
           F(r.update_p50_ms, 4) + "," + F(r.update_p99_ms, 4) + "," +
           F(r.realtime_factor, 1) + "\n";
  }
  md +=
      "\nOnline estimators output, at every GNSS epoch, the pose known at that "
      "moment; the global optimum uses all data (for reference). Metres.\n";
  const std::string& stage = (*folder)->write_dir();
  out.status = WriteFileAtomic(stage + "/compare.md", md);
  if (out.status.ok())
    out.status = WriteFileAtomic(stage + "/compare.csv", csv);
  if (out.status.ok()) out.status = (*folder)->Commit();
  log << md;
  return out;
}

}  // namespace pgloc
