#include "commands/regress_command.h"

#include <algorithm>
#include <filesystem>

#include "io/text/atomic_file.h"
#include "sim/gnss_ranges.h"
#include "sim/simulator.h"

namespace pgloc {

RunOptions PaperRunOptions() {
  RunOptions o;
  o.gate.mode = GateMode::kAnd;
  o.odometry.drift_correlation_m = 0.0;
  o.odometry.yaw_correlation_s = 0.0;
  o.solver.method = SolverMethod::kGaussNewton;
  o.init = InitMode::kOdometry;
  o.graph.model = GraphModel::kG2;
  o.graph.estimate_yaw_rate_bias = false;
  o.hopping.fix_batch = 0;
  o.hopping.max_iterations_per_update = 1;
  o.hopping.fix_start_node = true;
  o.hopping.fix_start_position = true;
  o.hopping.fix_gate_chi2 = 0.0;
  o.hopping.lost_check_s = 0.0;  // no restart when lost (issue 18)
  return o;
}

namespace {

void Add(std::vector<MetricRecord>* out, const std::string& suite,
         const std::string& drive, const std::string& method,
         const std::string& metric, double value) {
  out->push_back({suite, drive, method, metric, value});
}

void AddMetrics(std::vector<MetricRecord>* out, const std::string& suite,
                const std::string& drive, const std::string& method,
                const Metrics& m) {
  Add(out, suite, drive, method, "max_m", m.max_m);
  Add(out, suite, drive, method, "acc_m", m.acc_m);
  Add(out, suite, drive, method, "prec_m", m.prec_m);
  Add(out, suite, drive, method, "rmse_m", m.rmse_m);
  Add(out, suite, drive, method, "n", m.n);
}

}  // namespace

namespace {

// GNSS once, then every configuration's metrics, fix counts and convergence.
std::vector<MetricRecord> ConfigRecords(
    const std::string& suite, const Drive& drive,
    const std::vector<std::pair<std::string, RunOptions>>& configs,
    Status* status) {
  std::vector<MetricRecord> out;
  bool first = true;
  for (const auto& [method, options] : configs) {
    auto r = RunDrive(drive, options);
    if (!r.ok()) {
      *status = r.status();
      return {};
    }
    if (first) AddMetrics(&out, suite, drive.name, "gnss", r->gnss.metrics);
    first = false;
    AddMetrics(&out, suite, drive.name, method, r->fused.metrics);
    Add(&out, suite, drive.name, method, "fixes_accepted", r->accepted);
    Add(&out, suite, drive.name, method, "fixes_rejected", r->rejected);
    Add(&out, suite, drive.name, method, "converged",
        r->solver.converged && r->solver.usable ? 1 : 0);
    Add(&out, suite, drive.name, method, "iterations", r->solver.iterations);
  }
  return out;
}

}  // namespace

std::vector<MetricRecord> PaperCarDriveRecords(const std::string& suite,
                                               const Drive& drive,
                                               const RunOptions& run,
                                               Status* status) {
  // Table 2: G1, G2, G3 with the paper preset, global; Table 4: GO1 (= G2),
  // LO1, GO2, LO2 (w 1500 / b 40: the preset's window); and the defaults'
  // G2 global and online beside them.
  std::vector<std::pair<std::string, RunOptions>> configs;
  for (GraphModel model : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
    RunOptions o = PaperRunOptions();
    o.graph.model = model;
    configs.push_back({std::string(GraphModelName(model)) + "-paper", o});
  }
  RunOptions lo1 = PaperRunOptions();
  lo1.mode = BackEnd::kHopping;
  configs.push_back({"lo1-paper", lo1});
  if (!drive.vo.empty()) {
    RunOptions go2 = PaperRunOptions();
    go2.odometry_source = OdometrySource::kSvoCan;
    configs.push_back({"go2-paper", go2});
    RunOptions lo2 = go2;
    lo2.mode = BackEnd::kHopping;
    configs.push_back({"lo2-paper", lo2});
  }
  configs.push_back({"g2", run});
  RunOptions online = run;
  online.mode = BackEnd::kHopping;
  configs.push_back({"lo1", online});
  return ConfigRecords(suite, drive, configs, status);
}

namespace {

// Issue 10: the tightly-coupled rows, offline and online, of a drive with
// pseudoranges.
void AddTightConfigs(const RunOptions& run,
                     std::vector<std::pair<std::string, RunOptions>>* configs) {
  RunOptions tight = run;
  tight.gnss_input = GnssInput::kPseudorange;
  configs->push_back({"g2-pseudorange", tight});
  tight.mode = BackEnd::kHopping;
  configs->push_back({"g2-pseudorange-online", tight});
}

}  // namespace

std::vector<MetricRecord> DriveRecords(const std::string& suite,
                                       const Drive& drive,
                                       const RunOptions& run, Status* status) {
  std::vector<std::pair<std::string, RunOptions>> configs = {
      {"g2", run}, {"g2-paper", PaperRunOptions()}};
  if (!drive.vo.empty()) {
    // GO2: stereo VO where it agrees with CAN (section 5.2).
    RunOptions svo = run;
    svo.odometry_source = OdometrySource::kSvoCan;
    configs.push_back({"g2-svo", svo});
  }
  if (!drive.pseudoranges.empty()) AddTightConfigs(run, &configs);
  return ConfigRecords(suite, drive, configs, status);
}

std::vector<MetricRecord> CanyonDriveRecords(const std::string& suite,
                                             const Drive& drive,
                                             const RunOptions& run,
                                             Status* status) {
  // Issue 18: raw SPP, loosely coupled offline / online / EKF, tightly
  // coupled offline / online, on ranges with reflected groups.
  std::vector<std::pair<std::string, RunOptions>> configs = {{"g2", run}};
  RunOptions online = run;
  online.mode = BackEnd::kHopping;
  configs.push_back({"g2-online", online});
  RunOptions ekf = run;
  ekf.mode = BackEnd::kEkf;
  configs.push_back({"ekf", ekf});
  AddTightConfigs(run, &configs);
  return ConfigRecords(suite, drive, configs, status);
}

std::vector<SuiteRecords> ComputeRegressSuites(const RegressOptions& o,
                                               Status* status) {
  std::vector<SuiteRecords> suites;
  {
    SuiteRecords s;
    s.suite = "sim-short";
    const auto profiles = ShortSuite();
    for (size_t i = 0;
         i < profiles.size() && static_cast<int>(i) < o.max_sim_drives; ++i) {
      auto drive =
          SimulateDrive(profiles[i], SimOptions(), SuiteDriveSeed(o.seed, i));
      if (!drive.ok()) {
        *status = drive.status();
        return {};
      }
      auto rec = DriveRecords(s.suite, *drive, o.run, status);
      if (!status->ok()) return {};
      s.records.insert(s.records.end(), rec.begin(), rec.end());
    }
    suites.push_back(std::move(s));
  }
  {
    SuiteRecords s;
    s.suite = "real";
    const std::vector<std::string> drives = {
        o.datasets_dir + "/ppc-nagoya/pgloc",
        o.datasets_dir + "/smartloc-berlin-potsdamer-platz"};
    for (const auto& path : drives) {
      std::error_code ec;
      if (!std::filesystem::exists(path, ec)) {
        s.skipped = "real drives not found (" + path + "); skipped";
        s.records.clear();
        break;
      }
      auto drive = LoadDrive(path, o.load);
      if (!drive.ok()) {
        *status = drive.status();
        return {};
      }
      auto rec = DriveRecords(s.suite, *drive, o.run, status);
      if (!status->ok()) return {};
      s.records.insert(s.records.end(), rec.begin(), rec.end());
    }
    suites.push_back(std::move(s));
  }
  {
    // Issue 19: the short suite on the paper car (SimCar::kPaper), the
    // paper's Table 2 and Table 4 rows.
    SuiteRecords s;
    s.suite = "sim-paper-car";
    const auto profiles = ShortSuite();
    const SimOptions car = SimOptionsForCar(SimCar::kPaper);
    for (size_t i = 0;
         i < profiles.size() && static_cast<int>(i) < o.max_sim_drives; ++i) {
      auto drive = SimulateDrive(profiles[i], car, SuiteDriveSeed(o.seed, i));
      if (!drive.ok()) {
        *status = drive.status();
        return {};
      }
      auto rec = PaperCarDriveRecords(s.suite, *drive, o.run, status);
      if (!status->ok()) return {};
      s.records.insert(s.records.end(), rec.begin(), rec.end());
    }
    suites.push_back(std::move(s));
  }
  {
    // Issue 18: simulated canyon drives with pseudoranges (sim/gnss_ranges.h:
    // street-canyon masking, reflected groups that agree with each other,
    // fixes from pgloc's own SPP), data nobody tuned on.
    SuiteRecords s;
    s.suite = "sim-canyon";
    const int drives = std::min(2, o.max_sim_drives);
    for (int i = 0; i < drives; ++i) {
      DriveProfile profile = CanyonDriveProfile();
      profile.name = "canyon-0" + std::to_string(i + 1);
      auto sim = SimulateCanyonDrive(profile, SimOptions(), SimRangeOptions(),
                                     SuiteDriveSeed(o.seed, 100 + i), nullptr);
      if (!sim.ok()) {
        *status = sim.status();
        return {};
      }
      auto rec = CanyonDriveRecords(s.suite, sim->drive, o.run, status);
      if (!status->ok()) return {};
      s.records.insert(s.records.end(), rec.begin(), rec.end());
    }
    suites.push_back(std::move(s));
  }
  return suites;
}

CommandResult RegressCommand(const RegressOptions& o, std::ostream& log,
                             bool* passed) {
  CommandResult out;
  *passed = false;
  std::string why;
  if (!o.tolerance.IsValid(&why) || !o.run.IsValid(&why)) {
    out.status = InvalidArgumentError(why);
    return out;
  }
  auto suites = ComputeRegressSuites(o, &out.status);
  if (!out.status.ok()) return out;
  bool all_ok = true;
  int compared_suites = 0;
  for (const SuiteRecords& s : suites) {
    const std::string path = o.reference_dir + "/" + s.suite + ".csv";
    if (!s.skipped.empty()) {
      log << "regress: suite " << s.suite << ": " << s.skipped << "\n";
      continue;
    }
    out.status = ValidateRecords(s.records);
    if (!out.status.ok()) return out;
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    if (o.update) {
      std::vector<MetricRecord> old;
      if (exists) {
        auto r = ReadReferenceCsv(path);
        if (r.ok()) old = *r;
      }
      out.status = MakeDirectories(o.reference_dir);
      if (!out.status.ok()) return out;
      out.status = WriteReferenceCsv(path, s.records);
      if (!out.status.ok()) return out;
      log << "regress: updated " << path << "\n"
          << FormatReferenceDiff(old, s.records);
      ++compared_suites;
      continue;
    }
    if (!exists) {
      out.status = NotFoundError(path + ": no reference for suite '" + s.suite +
                                 "'; create it with pgloc regress --update");
      return out;
    }
    auto ref = ReadReferenceCsv(path);
    if (!ref.ok()) {
      out.status = ref.status();
      return out;
    }
    if (ref->empty()) {
      out.status = DataError(path + ": the reference holds no metric");
      return out;
    }
    const RegressReport report =
        CompareToReference(*ref, s.records, o.tolerance);
    log << "== suite " << s.suite << " (" << path << ")\n"
        << FormatReport(report);
    all_ok = all_ok && report.passed();
    ++compared_suites;
  }
  if (compared_suites == 0) {
    out.status = DataError("regress: no suite could be computed");
    return out;
  }
  *passed = all_ok;
  return out;
}

}  // namespace pgloc
