#include "pipeline/outputs.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "common/angles.h"
#include "io/export/g2o_io.h"
#include "io/export/trajectory_writers.h"
#include "io/text/atomic_file.h"
#include "io/text/format_util.h"
#include "report/json.h"

namespace pgloc {
namespace {
// "%.*f", never cut off (a 1e308 time is written in full, 313 characters).
std::string Num(double v, int decimals) {
  return FormatPrintfFixed(v, decimals);
}

// Metrics of one scored track; null where nothing was scored (no truth
// overlap: Metrics::scored), never a perfect 0.
Json TrackJson(const ScoredTrack& s) {
  const Metrics& m = s.metrics;
  auto v = [&](double x) { return m.scored() ? JsonNumber(x) : Json(nullptr); };
  Json j = Json::object();
  j["max"] = v(m.max_m);
  j["acc"] = v(m.acc_m);
  j["prec"] = v(m.prec_m);
  j["rmse"] = v(m.rmse_m);
  j["mean_east"] = v(m.mean_east_m);
  j["mean_north"] = v(m.mean_north_m);
  j["n"] = m.n;
  j["skipped_no_truth"] = s.skipped_no_truth;
  return j;
}

Json Improvement(const Metrics& base, const Metrics& m, double b, double v) {
  return base.scored() && m.scored() ? JsonNumber(ImprovementPercent(b, v))
                                     : Json(nullptr);
}
}  // namespace

std::string PosesCsvHeader(const UtmZone& zone, const std::string& what) {
  return "# pgloc " + what + ", UTM zone " + zone.ToString() +
         " (EPSG:" + std::to_string(zone.EpsgCode()) +
         "); yaw in rad, counter-clockwise from grid east\n"
         "t,lat,lon,utm_x,utm_y,yaw\n";
}

std::string PoseCsvRow(double t_s, const Pose2& p, const UtmProjector& utm) {
  double lat, lon;
  // A pose outside the zone's legal range (odometry never anchored by a
  // fix) has no latitude / longitude: empty fields ("not given").
  const bool geographic = utm.Reverse(p.Translation(), &lat, &lon);
  return Num(t_s, 3) + "," + (geographic ? Num(lat, 9) : "") + "," +
         (geographic ? Num(lon, 9) : "") + "," + Num(p.x_m, 3) + "," +
         Num(p.y_m, 3) + "," + Num(p.yaw_rad, 6) + "\n";
}

std::string FixesCsvHeader() {
  return "t,utm_x,utm_y,epx,epy,accepted,translation_diff_m,heading_diff_deg,"
         "reason,sigma_source\n";
}

std::string FixCsvRow(const FixRecord& f) {
  return Num(f.t_s, 3) + "," + Num(f.utm_m.x(), 3) + "," + Num(f.utm_m.y(), 3) +
         "," + Num(f.epx_m, 3) + "," + Num(f.epy_m, 3) + "," +
         (f.gate.accepted ? "1" : "0") + "," +
         Num(f.gate.translation_diff_m, 3) + "," +
         Num(f.gate.heading_diff_deg, 3) + ",\"" + f.gate.reason + "\"," +
         f.sigma_source + "\n";
}

namespace {
std::string PosesCsv(const DriveResult& r, const std::vector<Pose2>& poses,
                     const std::string& what) {
  const UtmProjector utm(r.zone);
  std::string s = PosesCsvHeader(r.zone, what);
  for (size_t i = 0; i < r.t_s.size() && i < poses.size(); ++i) {
    if (i < r.pose_valid.size() && !r.pose_valid[i]) continue;
    s += PoseCsvRow(r.t_s[i], poses[i], utm);
  }
  return s;
}

}  // namespace

std::string TrajectoryCsv(const DriveResult& r) {
  return PosesCsv(r, r.world_T_vehicle,
                  r.mode == BackEnd::kHopping
                      ? "online trajectory (pose known at each node's time)"
                      : "fused trajectory (global optimisation)");
}

std::string FixesCsv(const DriveResult& r) {
  std::string s = FixesCsvHeader();
  for (const FixRecord& f : r.fixes) s += FixCsvRow(f);
  return s;
}

std::string MetricsJson(const DriveResult& r, const RunOptions& o) {
  return MetricsJson(r, o, r.timing);
}

std::string MetricsJson(const DriveResult& r, const RunOptions& o,
                        const RunTiming& timing) {
  Json w = Json::object();
  w["drive"] = r.name;
  w["utm_zone"] = r.zone.ToString();
  w["gnss"] = TrackJson(r.gnss);
  w["mode"] = BackEndName(r.mode);
  w["fused"] = TrackJson(r.fused);
  if (r.mode == BackEnd::kHopping) {
    // "fused" is the online trajectory: what the car gets.
    w["fused_is"] = "online";
    w["window_final"] = TrackJson(r.window_final);
    w["uninitialised_epochs"] = r.uninitialised_epochs;
    const TimingStats it = Summarise(r.hopping.iteration_s);
    const TimingStats re = Summarise(r.hopping.recreation_s);
    Json h = Json::object();
    h["window_m"] = JsonNumber(o.hopping.window_m);
    h["batch_m"] = JsonNumber(o.hopping.batch_m);
    h["kept_m"] = JsonNumber(o.hopping.kept_m);
    h["windows"] = r.hopping.windows;
    h["iterations"] = r.hopping.iterations;
    h["updates"] = r.hopping.updates;
    h["fix_batch"] = o.hopping.fix_batch;
    h["max_iterations_per_update"] = o.hopping.max_iterations_per_update;
    h["fix_gate_chi2"] = JsonNumber(o.hopping.fix_gate_chi2);
    h["fixes_gated"] = r.hopping.fixes_gated;
    h["fixes_forced"] = r.hopping.fixes_forced;
    // Restarts at a fix after the window was lost (--hop_lost_check_s).
    h["restarts"] = r.hopping.restarts;
    h["total_s"] = JsonNumber(r.hopping.total_s);
    for (const auto& [name, t] :
         {std::pair<const char*, TimingStats>{"iteration", it},
          {"recreation", re}}) {
      Json one = Json::object();
      one["count"] = t.count;
      one["mean_ms"] = JsonNumber(1e3 * t.mean_s);
      one["p50_ms"] = JsonNumber(1e3 * t.p50_s);
      one["p99_ms"] = JsonNumber(1e3 * t.p99_s);
      one["max_ms"] = JsonNumber(1e3 * t.max_s);
      h[name] = std::move(one);
    }
    h["update_rate_hz"] = JsonNumber(it.mean_s > 0 ? 1.0 / it.mean_s : 0.0);
    w["hopping"] = std::move(h);
  }
  const Metrics& g = r.gnss.metrics;
  const Metrics& f = r.fused.metrics;
  w["improvement_percent"] = {{"max", Improvement(g, f, g.max_m, f.max_m)},
                              {"acc", Improvement(g, f, g.acc_m, f.acc_m)},
                              {"prec", Improvement(g, f, g.prec_m, f.prec_m)}};
  if (r.gnss_input == GnssInput::kPseudorange) {
    Json p = Json::object();
    p["error_model"] = PseudorangeErrorModelName(o.tight.error_model);
    p["epochs"] = r.tight.epochs;
    p["ranges"] = r.tight.ranges;
    p["nlos_share"] = JsonNumber(r.tight.nlos_share);
    p["los_weight"] = JsonNumber(r.tight.mixture.los_weight);
    p["los_scale"] = JsonNumber(r.tight.mixture.los_scale);
    p["nlos_mean_m"] = JsonNumber(r.tight.mixture.nlos_mean_m);
    p["nlos_sigma_m"] = JsonNumber(r.tight.mixture.nlos_sigma_m);
    p["window_s"] = JsonNumber(o.tight.window_s);
    p["clock_model"] = ClockModelName(o.tight.clock_model);
    if (!r.tight.isb_m.empty()) {
      Json isb = Json::object();  // ISB against the reference system [m]
      for (const auto& [sys, b] : r.tight.isb_m)
        isb[std::to_string(sys)] = JsonNumber(b);
      p["isb_m"] = std::move(isb);
    }
    if (o.mode == BackEnd::kHopping) {
      // Online: restarts at a fix after the window was lost (--pr_lost_check_s)
      // and LOS-share re-acquisitions (--pr_lock_los_share).
      p["restarts"] = r.tight.restarts;
      p["lock_losses"] = r.tight.lock_losses;
    }
    if (o.tight.fold_rule != FoldRule::kAll) {  // --pr_fold
      p["fold_ranges"] = {{"rule", FoldRuleName(o.tight.fold_rule)},
                          {"trusted", r.tight.fold_trusted},
                          {"untrusted", r.tight.fold_untrusted}};
    }
    if (!r.tight.components.empty()) {  // --pr_mixture_tuning vbi
      // --pr_vbi_in_sigmas: mean and sigma in units of each range's sigma.
      const bool in_sigmas = o.tight.vbi_in_sigmas;
      Json c = Json::array();
      for (const MixtureComponent& m : r.tight.components)
        c.push_back(
            {{"weight", JsonNumber(m.weight)},
             {in_sigmas ? "mean_sigmas" : "mean_m", JsonNumber(m.mean_m)},
             {in_sigmas ? "sigma_sigmas" : "sigma_m", JsonNumber(m.sigma_m)}});
      p["components"] = std::move(c);
    }
    w["pseudorange"] = std::move(p);
  }
  w["gnss_input"] = GnssInputName(r.gnss_input);
  w["fixes"] = {{"accepted", r.accepted},
                {"rejected", r.rejected},
                {"gate", GateModeName(o.gate.mode)}};
  Json solver = Json::object();
  solver["method"] = r.solver.method;
  solver["iterations"] = r.solver.iterations;
  solver["initial_cost"] = JsonNumber(r.solver.initial_cost);
  solver["final_cost"] = JsonNumber(r.solver.final_cost);
  solver["time_s"] = JsonNumber(r.solver.time_s);
  solver["converged"] = r.solver.converged;
  solver["usable"] = r.solver.usable;
  solver["diverged"] = r.solver.diverged;
  solver["message"] = r.solver.message;
  if (!r.starts.empty()) {
    // Global mode: which initial guess won, and every start's outcome.
    solver["start"] = r.start;
    Json starts = Json::array();
    for (const SolverStart& st : r.starts) {
      starts.push_back({{"init", st.init},
                        {"iterations", st.iterations},
                        {"initial_cost", JsonNumber(st.initial_cost)},
                        {"final_cost", JsonNumber(st.final_cost)},
                        {"converged", st.converged},
                        {"usable", st.usable}});
    }
    solver["starts"] = std::move(starts);
    solver["anchors"] = r.anchors;
    solver["anchors_dropped"] = r.anchors_dropped;
  }
  w["solver"] = std::move(solver);
  if (timing.measured) {
    // Wall time per phase (docs/formats.md): what the drive costs outside
    // the solve too.
    w["timing"] = {{"load_s", JsonNumber(timing.load_s)},
                   {"spp_s", JsonNumber(timing.spp_s)},
                   {"graph_s", JsonNumber(timing.graph_s)},
                   {"solve_s", JsonNumber(timing.solve_s)},
                   {"eval_s", JsonNumber(timing.eval_s)},
                   {"outputs_s", JsonNumber(timing.outputs_s)}};
  }
  Json graph = Json::object();
  graph["model"] = GraphModelName(o.graph.model);
  graph["init"] = InitModeName(o.init);
  graph["vehicle_nodes"] = r.vehicle_nodes;
  graph["nodes"] = r.graph_nodes;
  graph["edges"] = r.graph_edges;
  graph["standstill_edges"] = r.standstill_edges;
  graph["can_gap_edges"] = r.gap_edges;
  graph["distance_m"] = JsonNumber(r.distance_m);
  w["graph"] = std::move(graph);
  {
    const SelectionReport& sel = r.selection;
    Json od = Json::object();
    od["source"] = OdometrySourceName(r.odometry_source);
    od["vo_share"] = JsonNumber(sel.VoShare());
    od["distance_vo_m"] = JsonNumber(sel.distance_vo_m);
    od["distance_can_m"] = JsonNumber(sel.distance_can_m);
    od["vo_intervals"] = sel.vo_intervals;
    od["vo_accepted"] = sel.vo_accepted;
    od["vo_rejected_invalid"] = sel.rejected_invalid;
    od["vo_rejected_disagree"] = sel.rejected_disagree;
    od["vo_rejected_hold"] = sel.rejected_hold;
    od["edges_with_vo"] = sel.edges_vo;
    od["switches"] = static_cast<int>(sel.switches.size());
    w["odometry"] = std::move(od);
  }
  Json opt = Json::object();
  opt["node_distance_m"] = JsonNumber(o.odometry.node_distance_m);
  opt["node_heading_deg"] = JsonNumber(o.odometry.node_heading_deg);
  opt["drift_fraction"] = JsonNumber(o.odometry.drift_fraction);
  opt["drift_correlation_m"] = JsonNumber(o.odometry.drift_correlation_m);
  opt["yaw_drift_fraction"] = JsonNumber(o.odometry.yaw_drift_fraction);
  opt["yaw_rate_sigma_radps"] = JsonNumber(o.odometry.yaw_rate_sigma_radps);
  opt["yaw_correlation_s"] = JsonNumber(o.odometry.yaw_correlation_s);
  opt["standstill_information"] = JsonNumber(o.odometry.standstill_information);
  opt["gate_translation_m"] = JsonNumber(o.gate.translation_threshold_m);
  opt["gate_heading_deg"] = JsonNumber(o.gate.heading_threshold_deg);
  opt["identity_information"] = JsonNumber(o.graph.identity_information);
  const bool yaw_rate_bias = EffectiveGraphOptions(o).estimate_yaw_rate_bias;
  opt["estimate_yaw_rate_bias"] = yaw_rate_bias;
  opt["gnss_loss"] = LossKindName(o.graph.gnss_loss);
  opt["gnss_loss_scale"] = JsonNumber(o.graph.gnss_loss_scale);
  // G1/G2 switches (issue 19): a sweep over them must be told apart.
  opt["gnss_node_start"] = GnssNodeStartName(o.graph.gnss_node_start);
  opt["gnss_heading_information"] =
      JsonNumber(o.graph.gnss_heading_information);
  opt["init_heading"] = o.init_heading_from_gnss ? "gnss_course" : "odometry";
  opt["solver"] = SolverMethodName(o.solver.method);
  w["options"] = std::move(opt);
  if (yaw_rate_bias) {
    Json biases = Json::array();
    for (double b : r.yaw_rate_bias_radps) biases.push_back(JsonNumber(b));
    w["yaw_rate_bias_radps"] = std::move(biases);
  }
  w["has_truth"] = r.has_truth;
  Json warnings = Json::array();
  for (const auto& m : CondenseWarnings(r.warnings)) warnings.push_back(m);
  w["warnings"] = std::move(warnings);
  return JsonText(w);
}

std::string MethodLabel(const DriveResult& r, const RunOptions& o) {
  if (r.mode == BackEnd::kEkf) return "ekf";
  return GraphModelName(o.graph.model) +
         (r.odometry_source == OdometrySource::kSvoCan ? "-svo" : "") +
         (r.mode == BackEnd::kHopping ? "-online" : "");
}

TableRow ToTableRow(const DriveResult& r, const std::string& method) {
  TableRow row;
  row.drive = r.name;
  row.gnss = r.gnss.metrics;
  row.fixes_accepted = r.accepted;
  row.fixes_rejected = r.rejected;
  MethodResult m;
  m.method = method;
  m.metrics = r.fused.metrics;
  m.converged = r.solver.converged;
  m.usable = r.solver.usable;
  m.iterations = r.solver.iterations;
  m.final_cost = r.solver.final_cost;
  m.time_s = r.solver.time_s;
  row.methods.push_back(m);
  if (r.mode == BackEnd::kHopping) {
    MethodResult f = m;
    f.method = method.substr(0, method.find("-online")) + "-final";
    f.metrics = r.window_final.metrics;
    row.methods.push_back(f);
  }
  return row;
}

Status WriteTables(const MetricTable& table, const std::string& title,
                   const std::string& out_dir) {
  PGLOC_RETURN_IF_ERROR(MakeDirectories(out_dir));
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(out_dir + "/table.md", TableMarkdown(table, title)));
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(out_dir + "/table.csv", TableCsv(table)));
  return WriteFileAtomic(out_dir + "/table.json", TableJson(table));
}

namespace {

std::vector<TrackPoint> Points(const DriveResult& r,
                               const std::vector<Pose2>& poses) {
  const UtmProjector utm(r.zone);
  std::vector<TrackPoint> out;
  for (size_t i = 0; i < r.t_s.size() && i < poses.size(); ++i) {
    if (i < r.pose_valid.size() && !r.pose_valid[i]) continue;
    TrackPoint p;
    p.t_s = r.t_s[i];
    p.utm_x_m = poses[i].x_m;
    p.utm_y_m = poses[i].y_m;
    p.yaw_rad = poses[i].yaw_rad;
    // Geographic formats need lat/lon: a pose outside the zone's range is
    // left out of them (trajectory.csv keeps its UTM row).
    if (!utm.Reverse(poses[i].Translation(), &p.lat_deg, &p.lon_deg)) continue;
    out.push_back(p);
  }
  return out;
}

// The truth track with a heading: the reference's own where every sample
// has one (turned from true east to grid east by the meridian convergence),
// else the direction of travel (HeadingFromTrack). *how says which.
std::vector<TrackPoint> TruthPoints(const DriveResult& r, std::string* how) {
  const UtmProjector utm(r.zone);
  std::vector<TrackPoint> out;
  bool given = !r.truth.empty();
  for (const TruthSample& s : r.truth)
    given = given && std::isfinite(s.yaw_rad);
  for (const TruthSample& s : r.truth) {
    TrackPoint p;
    p.t_s = s.t_s;
    p.lat_deg = s.lat_deg;
    p.lon_deg = s.lon_deg;
    Eigen::Vector2d e;
    // LoadDrive rejected truth that does not project; a drive built in
    // code may still hold some: left out.
    if (!utm.Forward(s.lat_deg, s.lon_deg, &e)) continue;
    p.utm_x_m = e.x();
    p.utm_y_m = e.y();
    double convergence_rad = 0.0;
    if (given && utm.ConvergenceRad(s.lat_deg, s.lon_deg, &convergence_rad))
      p.yaw_rad = WrapAngle(s.yaw_rad + convergence_rad);
    out.push_back(p);
  }
  if (given) {
    *how = "yaw from the reference";
  } else if (HeadingFromTrack(&out)) {
    *how = "yaw from the direction of travel over 2 m, held through standstill";
  } else {
    *how = "yaw not known: the truth never moves 1 m, yaw 0";
  }
  return out;
}

// The truth at each of `times` (for truth.kitti, which evo pairs with
// trajectory.kitti line by line): linear in position and heading between
// samples at most max_gap_s apart, extrapolated linearly from the first or
// last two samples up to max_gap_s beyond the ends. False if some time is
// farther from the truth than that (then no truth.kitti is written).
bool TruthAtTimes(const std::vector<TrackPoint>& truth,
                  const std::vector<double>& times, double max_gap_s,
                  std::vector<TrackPoint>* out) {
  out->clear();
  if (truth.size() < 2) return false;
  size_t j = 1;
  for (double t : times) {
    while (j + 1 < truth.size() && truth[j].t_s < t) ++j;
    const TrackPoint& a = truth[j - 1];
    const TrackPoint& b = truth[j];
    const double dt = b.t_s - a.t_s;
    if (!(dt > 0.0) || dt > max_gap_s) return false;
    if (t < a.t_s - max_gap_s || t > b.t_s + max_gap_s) return false;
    const double f = (t - a.t_s) / dt;
    TrackPoint p;
    p.t_s = t;
    p.utm_x_m = a.utm_x_m + f * (b.utm_x_m - a.utm_x_m);
    p.utm_y_m = a.utm_y_m + f * (b.utm_y_m - a.utm_y_m);
    const double fy = std::min(1.0, std::max(0.0, f));  // heading: held
    p.yaw_rad = WrapAngle(a.yaw_rad + fy * WrapAngle(b.yaw_rad - a.yaw_rad));
    out->push_back(p);
  }
  return true;
}

// TUM (fused and truth, so `evo_ape tum truth.tum trajectory.tum` runs on
// the folder), KITTI, GeoJSON, KML and g2o files for the tools of the field.
Status WriteEcosystemFiles(const DriveResult& r, const RunOptions& o,
                           const std::string& dir) {
  const UtmProjector utm(r.zone);
  const std::vector<TrackPoint> fused = Points(r, r.world_T_vehicle);
  const std::string label = GraphModelName(o.graph.model) + ", " +
                            BackEndName(r.mode) +
                            (r.mode == BackEnd::kHopping ? " online" : "");
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(
      dir + "/trajectory.tum", WriteTum(fused, r.zone, "pgloc " + label)));
  const KittiFiles kitti = WriteKitti(fused);
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(dir + "/trajectory.kitti", kitti.poses));
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(dir + "/trajectory.kitti.times", kitti.times));
  std::vector<Track> tracks;
  if (!r.truth.empty()) {
    // truth.tum and truth.kitti beside trajectory.*, with a heading, so
    // evo_rpe compares motion (docs/formats.md).
    std::string how;
    tracks.push_back({"truth (RTK)", TrackKind::kTruth, TruthPoints(r, &how)});
    PGLOC_RETURN_IF_ERROR(WriteFileAtomic(
        dir + "/truth.tum",
        WriteTum(tracks.back().points, r.zone, "truth; " + how)));
    std::vector<double> times;
    for (const TrackPoint& p : fused) times.push_back(p.t_s);
    std::vector<TrackPoint> at_poses;
    if (TruthAtTimes(tracks.back().points, times, 1.5, &at_poses)) {
      const KittiFiles truth_kitti = WriteKitti(at_poses);
      PGLOC_RETURN_IF_ERROR(
          WriteFileAtomic(dir + "/truth.kitti", truth_kitti.poses));
      PGLOC_RETURN_IF_ERROR(
          WriteFileAtomic(dir + "/truth.kitti.times", truth_kitti.times));
    }
  }
  Track gnss{"GNSS fixes", TrackKind::kGnss, {}};
  std::vector<FixPoint> fixes;
  for (const FixRecord& f : r.fixes) {
    TrackPoint p;
    p.t_s = f.t_s;
    p.utm_x_m = f.utm_m.x();
    p.utm_y_m = f.utm_m.y();
    // Fixes were projected forward in this zone, so they come back.
    if (!utm.Reverse(f.utm_m, &p.lat_deg, &p.lon_deg)) continue;
    gnss.points.push_back(p);
    fixes.push_back({f.t_s, p.lat_deg, p.lon_deg, f.gate.accepted,
                     f.gate.reason, f.epx_m, f.epy_m});
  }
  tracks.push_back(std::move(gnss));
  tracks.push_back({"fused (" + label + ")",
                    r.mode == BackEnd::kHopping ? TrackKind::kFusedHopping
                                                : TrackKind::kFusedGlobal,
                    fused});
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(dir + "/map.geojson", WriteGeoJson(tracks, fixes)));
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(dir + "/map.kml", WriteKml(tracks, r.name)));
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(dir + "/graph.g2o", WriteG2o(r.graph)));
  return Status::Ok();
}

}  // namespace

namespace {
Status WriteSummaryFiles(const DriveResult& r, const RunOptions& o,
                         const RunTiming& timing, const std::string& out_dir) {
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(out_dir + "/metrics.json", MetricsJson(r, o, timing)));
  MetricTable t;
  t.rows.push_back(ToTableRow(r, MethodLabel(r, o)));
  return WriteFileAtomic(out_dir + "/table.md", TableMarkdown(t, r.name));
}
}  // namespace

Status WriteRunOutputs(const DriveResult& r, const RunOptions& o,
                       const std::string& out_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  PGLOC_RETURN_IF_ERROR(MakeDirectories(out_dir));
  PGLOC_RETURN_IF_ERROR(
      WriteFileAtomic(out_dir + "/trajectory.csv", TrajectoryCsv(r)));
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(out_dir + "/fixes.csv", FixesCsv(r)));
  PGLOC_RETURN_IF_ERROR(WriteEcosystemFiles(r, o, out_dir));
  if (r.mode == BackEnd::kHopping) {
    PGLOC_RETURN_IF_ERROR(WriteFileAtomic(
        out_dir + "/trajectory_window_final.csv",
        PosesCsv(
            r, r.window_final_T_vehicle,
            "window-final trajectory (each node's last window estimate)")));
  }
  if (r.odometry_source == OdometrySource::kSvoCan) {
    // Every change of odometry source, with the reason (section 5.2).
    std::string log = "t,source,reason\n";
    for (const SourceSwitch& s : r.selection.switches) {
      log += Num(s.t_s, 4) + (s.to_vo ? ",svo," : ",can,");
      log += "\"" + s.reason + "\"\n";
    }
    PGLOC_RETURN_IF_ERROR(
        WriteFileAtomic(out_dir + "/odometry_switches.csv", log));
  }
  RunTiming timing = r.timing;
  timing.outputs_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  return WriteSummaryFiles(r, o, timing, out_dir);
}

Status WriteRunSummaryFiles(const DriveResult& r, const RunOptions& o,
                            const std::string& out_dir) {
  return WriteSummaryFiles(r, o, r.timing, out_dir);
}

}  // namespace pgloc
