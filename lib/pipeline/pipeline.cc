#include "pipeline/pipeline.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "common/angles.h"
#include "frontend/front_end.h"
#include "frontend/initial_guess.h"
#include "frontend/pseudorange_fde.h"
#include "graph/pseudorange_builder.h"
#include "io/drive/kitti_reader.h"
#include "io/drive/pgloc_reader.h"
#include "io/gnss/gpsd_reader.h"
#include "io/gnss/nmea_reader.h"
#include "io/gnss/rtklib_reader.h"
#include "io/gnss/smartloc_reader.h"
#include "io/text/column_map.h"
#include "io/text/format_util.h"
#include "pipeline/ekf_back_end.h"
#include "pipeline/multi_start.h"
#include "pipeline/run_report.h"

namespace pgloc {

bool RunOptions::IsValid(std::string* error) const {
  if (!odometry.IsValid(error) || !selector.IsValid(error) ||
      !ekf.IsValid(error) || !gate.IsValid(error) || !graph.IsValid(error) ||
      !solver.IsValid(error)) {
    return false;
  }
  if (!CheckRange("default_epx_m", default_epx_m, RunRanges::default_epx_m,
                  error)) {
    return false;
  }
  if (!(min_epx_m > 0)) {
    if (error) *error = "min_epx_m must be > 0";
    return false;
  }
  if (!(uere_m > 0) || !(uere_m <= 100.0)) {
    if (error) {
      *error = "--uere_m must be in (0, 100] m (1-sigma range error), got " +
               FormatShortest(uere_m);
    }
    return false;
  }
  if (!hopping.IsValid(error)) return false;
  if (gnss_input == GnssInput::kPseudorange) {
    if (!tight.IsValid(error) || !pseudorange_weighting.IsValid(error))
      return false;
    if (!CheckRange("pseudorange_sigma_scale", pseudorange_sigma_scale,
                    RunRanges::pseudorange_sigma_scale, error)) {
      return false;
    }
    if (mode == BackEnd::kEkf) {
      if (error) *error = "--gnss pseudorange needs --mode global or hopping";
      return false;
    }
  }
  return FrontEndOptions::IsValid(error);
}

StatusOr<GnssInput> ParseGnssInput(const std::string& text) {
  if (text == "fixes") return GnssInput::kFixes;
  if (text == "pseudorange") return GnssInput::kPseudorange;
  return InvalidArgumentError("unknown GNSS input '" + text +
                              "' (expected fixes|pseudorange)");
}

std::string GnssInputName(GnssInput input) {
  return input == GnssInput::kFixes ? "fixes" : "pseudorange";
}

StatusOr<BackEnd> ParseBackEnd(const std::string& text) {
  if (text == "global") return BackEnd::kGlobal;
  if (text == "hopping") return BackEnd::kHopping;
  if (text == "ekf") return BackEnd::kEkf;
  return InvalidArgumentError("unknown mode '" + text +
                              "' (expected global|hopping|ekf)");
}

std::string BackEndName(BackEnd mode) {
  switch (mode) {
    case BackEnd::kGlobal:
      return "global";
    case BackEnd::kHopping:
      return "hopping";
    case BackEnd::kEkf:
      return "ekf";
  }
  return "?";
}

namespace {

// An empty spec means the pgloc column names and units.
StatusOr<ColumnMap> MapOrDefault(const std::string& spec) {
  if (spec.empty()) return ColumnMap();
  return ParseColumnMap(spec);
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Status ReadGnssFile(const LoadOptions& o, Drive* d) {
  const std::string& f = o.gnss_file;
  std::vector<GnssFix> fixes;
  Status st;
  if (EndsWith(f, ".pos")) {
    st = ReadRtklibPos(f, &fixes, &d->notes, o.bad_rows, &d->skipped);
  } else if (EndsWith(f, ".nmea") || EndsWith(f, ".log")) {
    st = ReadNmea(f, &fixes, &d->notes, o.bad_rows, &d->skipped);
  } else if (EndsWith(f, ".json") || EndsWith(f, ".chk")) {
    st = ReadGpsdJson(f, &fixes, &d->notes, o.bad_rows, &d->skipped);
  } else if (EndsWith(f, ".csv")) {
    PGLOC_ASSIGN_OR_RETURN(auto map, MapOrDefault(o.gnss_columns));
    PGLOC_ASSIGN_OR_RETURN(
        auto r, ReadGnssCsvMapped(f, map, &d->notes, o.bad_rows, &d->skipped));
    fixes = std::move(r);
  } else {
    return InvalidArgumentError(f +
                                ": unknown GNSS log type (expected .pos, "
                                ".nmea, .log, .json, .chk or .csv)");
  }
  PGLOC_RETURN_IF_ERROR(st);
  d->gnss = std::move(fixes);
  d->gnss_path = f;
  d->pseudoranges.clear();
  d->notes.push_back("GNSS fixes from " + f);
  return Status::Ok();
}

// rtk.csv's wild-row rule (io/drive/pgloc_reader.cc) for a --truth file: a row
// further from the last row kept than 100 m/s times the time between them
// plus 1 km, while the next row is back within that of the last row kept,
// is a bad row (issue 16, item 5: one wild row gave a 3,894 km error).
Status RejectWildTruth(const std::string& path, const BadRowPolicy& policy,
                       Drive* d) {
  auto distance_m = [](const TruthSample& a, const TruthSample& b) {
    constexpr double kDeg = M_PI / 180.0;
    double dlon = std::fabs(b.lon_deg - a.lon_deg);
    if (dlon > 180.0) dlon = 360.0 - dlon;
    const double x = dlon * kDeg *
                     std::cos(0.5 * (a.lat_deg + b.lat_deg) * kDeg) * 6371000.0;
    return std::hypot(x, (b.lat_deg - a.lat_deg) * kDeg * 6371000.0);
  };
  auto jump = [&](const TruthSample& a, const TruthSample& b) {
    return distance_m(a, b) > 1000.0 + 100.0 * std::fabs(b.t_s - a.t_s);
  };
  BadRowSink sink(policy, &d->skipped);
  std::vector<TruthSample> kept;
  const std::vector<TruthSample>& in = d->truth;
  for (size_t i = 0; i < in.size(); ++i) {
    if (!kept.empty() && i + 1 < in.size() && jump(kept.back(), in[i]) &&
        !jump(kept.back(), in[i + 1])) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), "position jumps %g km in %g s",
                    distance_m(kept.back(), in[i]) / 1000.0,
                    in[i].t_s - kept.back().t_s);
      PGLOC_RETURN_IF_ERROR(sink.Reject(DataError(FormatLocation(
          path, in[i].line, "lat/lon",
          std::string(buf) + " from the row at line " +
              std::to_string(kept.back().line) + " and the next row (line " +
              std::to_string(in[i + 1].line) +
              ") is back: a wild truth row"))));
      continue;
    }
    kept.push_back(in[i]);
  }
  if (sink.count() > 0) {
    d->truth = std::move(kept);
    d->notes.push_back(SkippedRowsNote(path, sink.count()));
  }
  return Status::Ok();
}

// Applies the foreign-log overrides of `o` to `d`.
Status ApplyOverrides(const LoadOptions& o, Drive* d) {
  if (!o.can_file.empty()) {
    PGLOC_ASSIGN_OR_RETURN(auto map, MapOrDefault(o.can_columns));
    PGLOC_ASSIGN_OR_RETURN(
        auto can, ReadCanCsvMapped(o.can_file, map, o.bad_rows, &d->skipped));
    d->can = std::move(can);
    d->notes.push_back("CAN from " + o.can_file);
  }
  if (!o.gnss_file.empty()) PGLOC_RETURN_IF_ERROR(ReadGnssFile(o, d));
  if (!o.truth_file.empty()) {
    PGLOC_ASSIGN_OR_RETURN(auto map, MapOrDefault(o.truth_columns));
    PGLOC_ASSIGN_OR_RETURN(
        auto pts,
        ReadGnssCsvMapped(o.truth_file, map, nullptr, o.bad_rows, &d->skipped));
    d->truth.clear();
    d->truth_path = o.truth_file;
    for (const GnssFix& p : pts)
      d->truth.push_back({p.t_s, p.lat_deg, p.lon_deg, p.alt_m, p.line});
    PGLOC_RETURN_IF_ERROR(RejectWildTruth(o.truth_file, o.bad_rows, d));
  }
  return Status::Ok();
}

}  // namespace

namespace {

// Lists the folder's entries (files and folders) for a message: at most
// eight names, "..." after them.
std::string SomeEntries(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    names.push_back(e.path().filename().string() +
                    (e.is_directory(ec) ? "/" : ""));
  }
  std::sort(names.begin(), names.end());
  std::string out;
  for (size_t i = 0; i < names.size() && i < 8; ++i)
    out += (out.empty() ? "" : ", ") + names[i];
  if (names.size() > 8) out += ", ... (" + std::to_string(names.size()) + ")";
  return out.empty() ? "nothing" : out;
}

bool HasFileEndingIn(const std::string& folder, const std::string& suffix) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && EndsWith(name, suffix) &&
        name.size() > suffix.size())
      return true;
  }
  return false;
}

}  // namespace

DriveLayout SniffDriveLayout(const std::string& path,
                             const LoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path);
  DriveLayout out;
  const std::string with_overrides =
      "; or give the logs themselves: --can FILE --gnss FILE [--truth FILE] "
      "(docs/formats.md, \"Foreign logs\")";
  if (fs::is_regular_file(p, ec)) {
    if (EndsWith(path, "_Input.txt")) {
      out.kind = DriveLayout::kSmartLocFile;
      return out;
    }
    out.why = path +
              ": a file is a drive only as a smartLoc *_Input.txt; a drive is "
              "a folder (pgloc v1: can.csv + gnss.csv or gnss.json; smartLoc: "
              "*_Input.txt; KITTI raw: oxts/)" +
              with_overrides;
    if (EndsWith(path, ".pos") || EndsWith(path, ".nmea") ||
        EndsWith(path, ".log") || EndsWith(path, ".json") ||
        EndsWith(path, ".chk")) {
      out.why += " (this looks like a GNSS log: --gnss " + path + ")";
    } else if (EndsWith(path, ".csv")) {
      out.why +=
          " (a CSV log goes to --can, --gnss or --truth with its "
          "--*_columns map)";
    }
    return out;
  }
  if (!fs::is_directory(p, ec)) {
    out.why = path + ": neither a file nor a folder";
    return out;
  }
  const bool can = fs::is_regular_file(p / "can.csv", ec);
  const bool gnss_csv = fs::is_regular_file(p / "gnss.csv", ec);
  const bool gnss_json = fs::is_regular_file(p / "gnss.json", ec);
  const bool oxts = fs::is_directory(p / "oxts", ec);
  if (can) {
    out.kind = DriveLayout::kPglocV1;
    return out;
  }
  if (oxts) {
    out.kind = DriveLayout::kKittiRaw;
    return out;
  }
  const std::string variant_suffix =
      options.smartloc_variant.empty()
          ? "_Input.txt"
          : "_" + options.smartloc_variant + "_Input.txt";
  if (HasFileEndingIn(path, "_Input.txt")) {
    // The smartLoc reader says which variant is missing or ambiguous.
    out.kind = DriveLayout::kSmartLocFolder;
    return out;
  }
  // Nothing matched: say what each layout needs and what is missing.
  std::string pgloc_has;
  for (const char* f :
       {"gnss.csv", "gnss.json", "rtk.csv", "dataset.yaml", "vo.csv"}) {
    if (fs::exists(p / f, ec))
      pgloc_has += (pgloc_has.empty() ? "" : ", ") + std::string(f);
  }
  if (fs::is_directory(p / "stereo", ec))
    pgloc_has += (pgloc_has.empty() ? "" : ", ") + std::string("stereo/");
  std::string why = path + ": not a drive folder I know (it holds " +
                    SomeEntries(path) + "). Tried:\n";
  why += "  pgloc v1 folder: needs can.csv and gnss.csv (or gnss.json): ";
  if (!pgloc_has.empty()) {
    why += "can.csv is missing (it has " + pgloc_has + ")";
    if (!gnss_csv && !gnss_json) why += ", and gnss.csv too";
  } else {
    why += "no can.csv";
    if (!gnss_csv && !gnss_json) why += ", no gnss.csv";
  }
  why += " (spec: docs/formats.md)\n";
  why += "  smartLoc folder: needs a file ending in '" + variant_suffix +
         "': none\n";
  why += "  KITTI raw drive: needs an oxts/ folder: none\n";
  if (fs::is_directory(p / "mav0", ec)) {
    why +=
        "  EuRoC: mav0/ found, but EuRoC has no GNSS or CAN: use it with "
        "`pgloc vo`, or give --can and --gnss logs\n";
  } else {
    why += "  EuRoC (for `pgloc vo`): needs mav0/: none\n";
  }
  why += "  the --can/--gnss pair: ";
  if (options.can_file.empty() && options.gnss_file.empty()) {
    why += "not given";
  } else if (options.can_file.empty()) {
    why += "--gnss given, --can missing (a CAN log: t, speed, yaw_rate)";
  } else if (options.gnss_file.empty()) {
    why +=
        "--can given, --gnss missing (a GNSS log: .pos, .nmea, .json, "
        ".csv)";
  }
  why += "\n  run 'pgloc run --help' for the input flags";
  out.why = why;
  return out;
}

namespace {
StatusOr<Drive> LoadDriveOnce(const std::string& path,
                              const LoadOptions& options, double* spp_s);

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
      .count();
}
}  // namespace

StatusOr<Drive> LoadDrive(const std::string& path, const LoadOptions& options,
                          double* spp_s) {
  double spp_once_s = 0.0;
  StatusOr<Drive> drive = LoadDriveOnce(path, options, &spp_once_s);
  if (spp_s != nullptr) *spp_s = spp_once_s;
  if (drive.ok() || options.bad_rows.skip ||
      drive.status().code() != StatusCode::kDataError) {
    return drive;
  }
  // Every stop ends with the flag that lets the run go on (issue 16 #10):
  // when skipping bad rows would load the drive, say so. Only a failed load
  // is read twice; damage that skipping cannot mend (a missing column, no
  // usable row) gets no hint.
  LoadOptions skip = options;
  skip.bad_rows.skip = true;
  if (!LoadDriveOnce(path, skip, &spp_once_s).ok()) return drive;
  return Status(
      drive.status().code(),
      drive.status().message() + " (use --bad_rows=skip to skip such rows)");
}

namespace {
StatusOr<Drive> LoadDriveOnce(const std::string& path,
                              const LoadOptions& options, double* spp_s) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty() && !options.can_file.empty() && !options.gnss_file.empty()) {
    // A drive made only of foreign logs.
    Drive d;
    d.name = fs::path(options.gnss_file).stem().string();
    d.source = options.gnss_file;
    PGLOC_RETURN_IF_ERROR(ApplyOverrides(options, &d));
    return d;
  }
  if (!fs::exists(path, ec))
    return NotFoundError(path + ": no such file or folder");
  StatusOr<Drive> drive = Status();
  const DriveLayout layout = SniffDriveLayout(path, options);
  switch (layout.kind) {
    case DriveLayout::kKittiRaw:
      // KITTI raw: truth and CAN-like speed/yaw rate from oxts; no GNSS of
      // its own (--gnss supplies a receiver log).
      drive = ReadKittiOxtsDrive(path);
      break;
    case DriveLayout::kSmartLocFolder:
      drive =
          ReadSmartLocFolder(path, options.smartloc_variant, options.bad_rows);
      break;
    case DriveLayout::kSmartLocFile: {
      std::string gt = path.substr(0, path.size() - 10) + "_GT.txt";
      if (!fs::exists(gt, ec)) gt.clear();
      drive = ReadSmartLoc(path, gt, options.bad_rows);
      if (drive.ok() && !gt.empty()) drive->truth_path = gt;
      break;
    }
    case DriveLayout::kPglocV1: {
      PglocReadOptions ro;
      ro.default_epx_m = options.default_epx_m;
      ro.bad_rows = options.bad_rows;
      drive = ReadPglocDrive(path, ro);
      break;
    }
    case DriveLayout::kUnknown:
      return InvalidArgumentError(layout.why);
  }
  if (!drive.ok()) return drive;
  PGLOC_RETURN_IF_ERROR(ApplyOverrides(options, &*drive));
  if (!options.vo_file.empty()) {
    PGLOC_RETURN_IF_ERROR(
        ReadVoCsv(options.vo_file, options.bad_rows, &*drive));
    drive->notes.push_back("visual odometry from " + options.vo_file);
  }
  if (drive->gnss.empty() && !drive->pseudoranges.empty()) {
    // smartLoc gives pseudoranges: compute the receiver's fixes ourselves.
    SppStats stats;
    const auto t0 = std::chrono::steady_clock::now();
    auto run = std::make_shared<SppRun>();
    run->options = options.spp;
    drive->gnss =
        ComputeFixes(drive->pseudoranges, options.spp, &stats, &run->reports);
    run->epochs_fingerprint = EpochsFingerprint(drive->pseudoranges);
    drive->spp = std::move(run);
    *spp_s = SecondsSince(t0);
    drive->notes.push_back(
        "single-point positioning: " + std::to_string(stats.solved) + " of " +
        std::to_string(stats.epochs) + " epochs solved");
  }
  // The zone is known only now (readers see one file each): every point
  // must project in it. A drive without any point is RunDrive's error.
  const StatusOr<UtmZone> zone = DriveZone(*drive);
  if (zone.ok()) {
    PGLOC_RETURN_IF_ERROR(RejectUnprojectable(
        *zone, drive->utm_zone.has_value(), options.bad_rows, &*drive));
  } else if (zone.status().code() != StatusCode::kDataError) {
    return zone.status();
  }
  return drive;
}
}  // namespace

StatusOr<UtmZone> DriveZone(const Drive& drive) {
  ZoneVote fixes, truth;
  if (!drive.utm_zone) {
    for (const GnssFix& g : drive.gnss)
      if (g.mode >= 2) fixes.Add(g.lat_deg, g.lon_deg);
    if (fixes.empty())
      for (const TruthSample& s : drive.truth) truth.Add(s.lat_deg, s.lon_deg);
  }
  return ChooseDriveZone(drive.utm_zone, fixes, truth, drive.source);
}

namespace {
std::string Degrees(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}
}  // namespace

Status UnprojectableError(const std::string& path, int line,
                          const std::string& what, double t_s, double lat_deg,
                          double lon_deg, const UtmZone& zone, bool forced,
                          const std::string& why) {
  return DataError(FormatLocation(
      path, line, "lat/lon",
      what + " at t = " + Degrees(t_s) + " s, (" + Degrees(lat_deg) + ", " +
          Degrees(lon_deg) + "), cannot be projected in the drive's UTM zone " +
          zone.ToString() +
          (forced ? " (utm_zone of dataset.yaml: check that it fits the data)"
                  : " (the zone of most of its fixes)") +
          ": " + why));
}

Status NoneProjectableError(const std::string& path, const std::string& what,
                            int bad, const UtmZone& zone, bool forced) {
  return DataError(FormatLocation(
      path, 0, "",
      "no " + what + " can be projected in the drive's UTM zone " +
          zone.ToString() + ": all " + std::to_string(bad) +
          " are too far from it" +
          (forced ? " (check utm_zone in dataset.yaml)" : "")));
}

std::string SkippedUnprojectableNote(const std::string& path,
                                     const std::string& one,
                                     const std::string& many, int bad,
                                     const UtmZone& zone) {
  return path + ": skipped " + std::to_string(bad) + " " +
         (bad == 1 ? one : many) + " that cannot be projected in UTM zone " +
         zone.ToString() + " (bad_rows=skip)";
}

Status RejectUnprojectable(const UtmZone& zone, bool forced,
                           const BadRowPolicy& policy, Drive* drive) {
  const UtmProjector utm(zone);
  const std::string gnss_path =
      drive->gnss_path.empty() ? drive->source : drive->gnss_path;
  const std::string truth_path =
      drive->truth_path.empty() ? drive->source : drive->truth_path;
  auto none_left = [&](const std::string& path, const std::string& what,
                       int bad) {
    return NoneProjectableError(path, what, bad, zone, forced);
  };
  auto note = [&](const std::string& path, const std::string& one,
                  const std::string& many, int bad) {
    return SkippedUnprojectableNote(path, one, many, bad, zone);
  };
  BadRowSink sink(policy, &drive->skipped);
  std::vector<GnssFix> fixes;
  int bad_fixes = 0, good_fixes = 0;
  for (const GnssFix& g : drive->gnss) {
    Eigen::Vector2d e;
    std::string why;
    if (g.mode < 2) {  // not a fix: never projected
      fixes.push_back(g);
      continue;
    }
    if (utm.Forward(g.lat_deg, g.lon_deg, &e, &why)) {
      fixes.push_back(g);
      ++good_fixes;
      continue;
    }
    ++bad_fixes;
    PGLOC_RETURN_IF_ERROR(sink.Reject(
        UnprojectableError(gnss_path, g.line, "fix", g.t_s, g.lat_deg,
                           g.lon_deg, zone, forced, why)));
  }
  if (bad_fixes > 0) {
    if (good_fixes == 0) return none_left(gnss_path, "fix", bad_fixes);
    drive->gnss = std::move(fixes);
    drive->notes.push_back(note(gnss_path, "fix", "fixes", bad_fixes));
  }
  std::vector<TruthSample> truth;
  int bad_truth = 0;
  for (const TruthSample& s : drive->truth) {
    Eigen::Vector2d e;
    std::string why;
    if (utm.Forward(s.lat_deg, s.lon_deg, &e, &why)) {
      truth.push_back(s);
      continue;
    }
    ++bad_truth;
    PGLOC_RETURN_IF_ERROR(sink.Reject(
        UnprojectableError(truth_path, s.line, "truth row", s.t_s, s.lat_deg,
                           s.lon_deg, zone, forced, why)));
  }
  if (bad_truth > 0) {
    if (truth.empty()) return none_left(truth_path, "truth row", bad_truth);
    drive->truth = std::move(truth);
    drive->notes.push_back(
        note(truth_path, "truth row", "truth rows", bad_truth));
  }
  return Status::Ok();
}

Status CheckCanOverlap(const std::string& can_what,
                       const std::vector<CanSample>& can,
                       const std::string& gnss_what,
                       const std::vector<double>& gnss_t_s) {
  if (can.empty() || gnss_t_s.empty()) return Status::Ok();
  const double c0 = can.front().t_s, c1 = can.back().t_s;
  for (double t : gnss_t_s)
    if (t >= c0 && t <= c1) return Status::Ok();
  const auto [g0, g1] = std::minmax_element(gnss_t_s.begin(), gnss_t_s.end());
  return DataError(
      can_what + " covers t = " + Degrees(c0) + " .. " + Degrees(c1) +
      " s and " + gnss_what + " t = " + Degrees(*g0) + " .. " + Degrees(*g1) +
      " s: no GNSS fix lies inside the CAN coverage, so the drive cannot be "
      "placed (do both files use the same clock?)");
}

bool ReferenceFixOf(const FixRecord& f, ReferenceFix* r) {
  if (f.vehicle < 0 || !(f.epx_m > 0.0) || !(f.epy_m > 0.0)) return false;
  r->vehicle = f.vehicle;
  r->utm_m = f.utm_m;
  r->sigma_m = Eigen::Vector2d(f.epx_m, f.epy_m) / 2.0;  // 95 % -> 1 sigma
  return true;
}

GraphOptions EffectiveGraphOptions(const RunOptions& o) {
  GraphOptions g = o.graph;
  if (o.gnss_input == GnssInput::kPseudorange && !o.tight.yaw_rate_bias)
    g.estimate_yaw_rate_bias = false;
  return g;
}

namespace {

// The hopping (or, with pseudoranges, the tightly-coupled) window over
// `graph`, from the front end's online start.
void RunHopping(const PoseGraph& graph, const OnlineStart& online_start,
                const RunOptions& o, const PseudorangeInputs* pseudoranges,
                DriveResult* result) {
  const size_t n = graph.vehicle_nodes.size();
  result->world_T_vehicle.assign(n, Pose2());
  result->window_final_T_vehicle.assign(n, Pose2());
  if (!online_start.found()) {
    result->pose_valid.assign(n, false);
    ReportHopping(nullptr, o, result);
    return;
  }
  // The fixes either window checks itself against (lost_check_s): every
  // fix with odometry, as the receiver gave it (not the fix gate's choice).
  std::vector<ReferenceFix> fixes;
  for (const FixRecord& f : result->fixes) {
    ReferenceFix r;
    if (ReferenceFixOf(f, &r)) fixes.push_back(r);
  }
  result->hopping =
      pseudoranges
          ? RunTightOnline(graph, *pseudoranges, online_start.vehicle(),
                           online_start.pose(), o.tight, &result->tight, fixes)
          : RunHoppingWindow(graph, online_start.vehicle(), online_start.pose(),
                             o.hopping, o.solver, fixes);
  const HoppingResult& h = result->hopping;
  for (size_t v = 0; v < n; ++v) {
    result->pose_valid[v] = h.in_graph[v];
    result->world_T_vehicle[v] = h.online[v];
    result->window_final_T_vehicle[v] = h.window_final[v];
  }
  ReportHopping(&h, o, result);
  if (pseudoranges) result->solver.method = "lm-pseudorange-window";
}

}  // namespace

namespace {

// The raw fixes and the fused poses scored on the same PPS epochs
// (section 7.2), for every back end; a fused track worse than the raw one
// is reported, never silent.
void ScoreAtFixEpochs(const Drive& drive, const UtmProjector& utm,
                      DriveResult* result) {
  result->has_truth = true;
  const TruthInterpolator truth(drive.truth, utm);
  std::vector<double> t;
  std::vector<Eigen::Vector2d> raw, fused;
  int no_odometry = 0;
  std::vector<Eigen::Vector2d> final_poses;
  for (const FixRecord& f : result->fixes) {
    if (f.vehicle < 0) {
      ++no_odometry;
      continue;
    }
    t.push_back(f.t_s);
    raw.push_back(f.utm_m);
    // Before the online estimator starts, the car has only the fix.
    const bool valid = result->pose_valid[f.vehicle];
    if (!valid) ++result->uninitialised_epochs;
    fused.push_back(valid ? result->world_T_vehicle[f.vehicle].Translation()
                          : f.utm_m);
    if (result->mode == BackEnd::kHopping) {
      final_poses.push_back(
          valid ? result->window_final_T_vehicle[f.vehicle].Translation()
                : f.utm_m);
    }
  }
  if (result->mode == BackEnd::kHopping) {
    result->window_final = ScoreTrack(t, final_poses, truth);
  }
  result->gnss = ScoreTrack(t, raw, truth);
  result->fused = ScoreTrack(t, fused, truth);
  TimeRange truth_range, epoch_range;
  if (!drive.truth.empty())
    truth_range = {false, drive.truth.front().t_s, drive.truth.back().t_s};
  if (!t.empty()) epoch_range = {false, t.front(), t.back()};
  AddScoringWarnings(truth_range, epoch_range, result->gnss.metrics,
                     result->fused.metrics, no_odometry, &result->warnings);
}

// --mode ekf: the filter baseline, a back end of the same front end, through
// the same outputs as the graph.
StatusOr<DriveResult> RunEkfDrive(const Drive& drive, const RunOptions& o,
                                  const std::vector<FixRecord>& fixes,
                                  DriveResult result) {
  const auto t_solve = std::chrono::steady_clock::now();
  PGLOC_ASSIGN_OR_RETURN(
      const EkfTrack track,
      RunEkf(drive.can, fixes, result.zone, o, o.ekf, drive.source));
  result.timing.solve_s = SecondsSince(t_solve);
  result.mode = BackEnd::kEkf;
  result.solver.method = "ekf";
  result.solver.converged = result.solver.usable = true;
  result.solver.time_s = track.compute_s;
  result.solver.message = "filter";
  const double t_first = drive.can.front().t_s, t_last = drive.can.back().t_s;
  for (size_t i = 0; i < track.fixes.size(); ++i) {
    FixRecord f = track.fixes[i];
    const bool covered = f.t_s >= t_first && f.t_s <= t_last;
    f.vehicle = covered ? static_cast<int>(result.t_s.size()) : -1;
    f.gate = GateDecision();
    f.gate.accepted = track.accepted[i] || !track.started[i];
    if (track.started[i] && !track.accepted[i]) {
      f.gate.reason = "EKF chi-square gate: " + std::to_string(track.chi2[i]) +
                      " > " + std::to_string(o.ekf.gate_chi2);
    }
    if (f.gate.accepted)
      ++result.accepted;
    else
      ++result.rejected;
    if (covered) {
      result.t_s.push_back(f.t_s);
      result.world_T_vehicle.push_back(
          track.started[i] ? track.world_T_vehicle[i]
                           : Pose2(f.utm_m.x(), f.utm_m.y(), 0.0));
      result.pose_valid.push_back(track.started[i]);
    }
    result.fixes.push_back(f);
  }
  for (size_t k = 0; k + 1 < drive.can.size(); ++k) {
    result.distance_m +=
        0.5 * std::abs(drive.can[k].speed_mps + drive.can[k + 1].speed_mps) *
        (drive.can[k + 1].t_s - drive.can[k].t_s);
  }
  result.vehicle_nodes = static_cast<int>(result.t_s.size());
  result.truth = drive.truth;
  if (!drive.truth.empty()) {
    const auto t_eval = std::chrono::steady_clock::now();
    ScoreAtFixEpochs(drive, UtmProjector(result.zone), &result);
    result.timing.eval_s = SecondsSince(t_eval);
  }
  return result;
}

}  // namespace

namespace {

struct RowKind {
  std::string file, column, reason, first;
  int count = 0;
  std::vector<int> lines;
};

// Splits "file:line: column 'c': reason" (FormatLocation) into its parts;
// false if `message` is not of that form.
bool SplitLocation(const std::string& message, RowKind* kind, int* line) {
  for (size_t colon = message.find(':'); colon != std::string::npos;
       colon = message.find(':', colon + 1)) {
    size_t end = colon + 1;
    while (end < message.size() && message[end] >= '0' && message[end] <= '9')
      ++end;
    if (end == colon + 1 || end + 1 >= message.size() || message[end] != ':' ||
        message[end + 1] != ' ') {
      continue;
    }
    kind->file = message.substr(0, colon);
    *line = std::atoi(message.substr(colon + 1, end - colon - 1).c_str());
    std::string rest = message.substr(end + 2);
    const std::string prefix = "column '";
    if (rest.compare(0, prefix.size(), prefix) == 0) {
      const size_t close = rest.find("': ", prefix.size());
      if (close != std::string::npos) {
        kind->column = rest.substr(prefix.size(), close - prefix.size());
        rest = rest.substr(close + 3);
      }
    }
    // The reason without its values: up to the first ':', quote or '('.
    const size_t cut = rest.find_first_of(":'(");
    kind->reason = rest.substr(0, cut);
    while (!kind->reason.empty() && kind->reason.back() == ' ')
      kind->reason.pop_back();
    return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> SkippedRowsWarnings(const SkippedRows& skipped) {
  std::vector<std::string> out;
  if (skipped.count <= 0) return out;
  std::vector<RowKind> kinds;
  int either = 0;
  for (const std::string& m : skipped.listed) {
    RowKind k;
    int line = 0;
    if (!SplitLocation(m, &k, &line)) k.reason = m;
    if (k.column == "checksum") ++either;
    RowKind* found = nullptr;
    for (RowKind& e : kinds) {
      if (e.file == k.file && e.column == k.column && e.reason == k.reason)
        found = &e;
    }
    if (found == nullptr) {
      k.first = m;
      kinds.push_back(k);
      found = &kinds.back();
    }
    ++found->count;
    if (line > 0 && static_cast<int>(found->lines.size()) < 3)
      found->lines.push_back(line);
  }
  const int listed = static_cast<int>(skipped.listed.size());
  const int skipped_rows = listed - either;
  std::string head = std::to_string(skipped.count) + " bad rows left out";
  std::string parts;
  if (either > 0) {
    parts += std::to_string(either) +
             " NMEA sentences failing their checksum, dropped under either "
             "--bad_rows policy";
  }
  if (skipped_rows > 0) {
    if (!parts.empty()) parts += "; ";
    parts += std::to_string(skipped_rows) + " skipped under --bad_rows=skip";
  }
  if (listed < skipped.count) {
    if (!parts.empty()) parts += "; ";
    parts += std::to_string(skipped.count - listed) + " not listed";
  }
  out.push_back(head + " (" + parts + ")");
  for (const RowKind& k : kinds) {
    std::string s = "left out: " + k.file +
                    (k.column.empty() ? "" : ", column '" + k.column + "'") +
                    ", " + k.reason + ": " + std::to_string(k.count) +
                    (k.count == 1 ? " row" : " rows");
    if (!k.lines.empty()) {
      s += ", line" + std::string(k.lines.size() > 1 ? "s " : " ");
      for (size_t i = 0; i < k.lines.size(); ++i)
        s += (i > 0 ? ", " : "") + std::to_string(k.lines[i]);
      if (k.count > static_cast<int>(k.lines.size()))
        s += " and " + std::to_string(k.count - k.lines.size()) + " more";
    }
    s += "; first: " + k.first;
    out.push_back(s);
  }
  return out;
}

std::vector<std::string> CondenseWarnings(
    const std::vector<std::string>& warnings) {
  std::vector<std::string> unique;
  std::vector<int> times;
  for (const std::string& w : warnings) {
    bool seen = false;
    for (size_t i = 0; i < unique.size() && !seen; ++i) {
      if (unique[i] == w) {
        ++times[i];
        seen = true;
      }
    }
    if (!seen) {
      unique.push_back(w);
      times.push_back(1);
    }
  }
  std::vector<std::string> out;
  for (size_t i = 0; i < unique.size(); ++i) {
    if (static_cast<int>(out.size()) == kMaxWarnings) {
      out.push_back("... and " + std::to_string(unique.size() - i) +
                    " more warnings");
      break;
    }
    out.push_back(times[i] > 1
                      ? unique[i] + " (" + std::to_string(times[i]) + " times)"
                      : unique[i]);
  }
  return out;
}

std::string FixExpectedErrors(const GnssFix& g, const RunOptions& o,
                              double* epx_m, double* epy_m) {
  if (std::isfinite(g.epx_m) && std::isfinite(g.epy_m)) {
    *epx_m = g.epx_m;
    *epy_m = g.epy_m;
    return g.sigma_source.empty() ? "receiver_ep" : g.sigma_source;
  }
  if (std::isfinite(g.hdop) && g.hdop > 0.0) {
    // HDOP scales the horizontal drms sigma_h = UERE x HDOP; without the
    // east/north split (that needs the DOP matrix), each axis gets
    // sigma_h / sqrt(2), and epx is its 95 % (2 sigma) bound.
    *epx_m = *epy_m = 2.0 * o.uere_m * g.hdop / std::sqrt(2.0);
    return "uere_hdop";
  }
  *epx_m = *epy_m = o.default_epx_m;
  return "default";
}

bool MakeFixRecord(const GnssFix& g, const UtmProjector& utm,
                   const RunOptions& o, const std::string& path,
                   bool* defaulted, FixRecord* record, Status* error,
                   bool forced_zone) {
  FixRecord& f = *record;
  f.t_s = g.t_s;
  f.vehicle = -1;
  f.gate = GateDecision();
  std::string why;
  if (!utm.Forward(g.lat_deg, g.lon_deg, &f.utm_m, &why)) {
    *error = UnprojectableError(path, g.line, "fix", g.t_s, g.lat_deg,
                                g.lon_deg, utm.zone(), forced_zone, why);
    return false;
  }
  f.sigma_source = FixExpectedErrors(g, o, &f.epx_m, &f.epy_m);
  if (f.sigma_source == "default") *defaulted = true;
  f.epx_m = std::max(f.epx_m, o.min_epx_m);
  f.epy_m = std::max(f.epy_m, o.min_epx_m);
  return true;
}

StatusOr<std::vector<FixRecord>> DriveFixRecords(
    const Drive& drive, const UtmProjector& utm, const RunOptions& o,
    std::vector<std::string>* warnings) {
  const std::string gnss_path =
      drive.gnss_path.empty() ? drive.source : drive.gnss_path;
  std::vector<FixRecord> fixes;
  bool defaulted = false;
  for (const GnssFix& g : drive.gnss) {
    if (g.mode < 2) continue;
    FixRecord f;
    Status unprojectable;
    if (!MakeFixRecord(g, utm, o, gnss_path, &defaulted, &f, &unprojectable,
                       drive.utm_zone.has_value()))
      return unprojectable;
    fixes.push_back(f);
  }
  if (defaulted) warnings->push_back(DefaultedFixesWarning(o));
  int from_hdop = 0;
  for (const FixRecord& f : fixes)
    from_hdop += f.sigma_source == "uere_hdop" ? 1 : 0;
  if (from_hdop > 0) {
    warnings->push_back(
        std::to_string(from_hdop) + " of " + std::to_string(fixes.size()) +
        " fixes have no epx/epy: epx = epy = 2 x UERE x HDOP / sqrt(2), "
        "UERE " +
        FormatShortest(o.uere_m) + " m (--uere_m)");
  }
  return fixes;
}

namespace {
// RunDrive's end of the front end: what it emits, collected.
class CollectingSink : public FrontEndSink {
 public:
  Status OnVehicle(int, const OdometryNode& node,
                   const OdometryEdge* edge) override {
    if (edge != nullptr) chain.edges.push_back(*edge);
    chain.nodes.push_back(node);
    return Status::Ok();
  }
  Status OnFix(const FixRecord& fix) override {
    fixes.push_back(fix);
    return Status::Ok();
  }
  void OnRequest(int request, int vehicle) override {
    CHECK_EQ(request, static_cast<int>(chain.node_of_request.size()));
    chain.node_of_request.push_back(vehicle);
  }
  OdometryChain chain;
  std::vector<FixRecord> fixes;
};
}  // namespace

StatusOr<DriveResult> RunDrive(const Drive& drive, const RunOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) return InvalidArgumentError(why);
  const auto t_start = std::chrono::steady_clock::now();
  DriveResult result;
  result.timing.measured = true;
  result.name = drive.name;
  for (const auto& n : drive.notes) result.warnings.push_back(n);
  // Every row left out is reported, never silently lost.
  for (const auto& w : SkippedRowsWarnings(drive.skipped))
    result.warnings.push_back(w);
  // One UTM zone for the whole drive: forced, else the zone of most fixes.
  {
    PGLOC_ASSIGN_OR_RETURN(auto z, DriveZone(drive));
    result.zone = z;
  }
  const std::string gnss_path =
      drive.gnss_path.empty() ? drive.source : drive.gnss_path;
  {
    std::vector<double> fix_t;
    for (const GnssFix& g : drive.gnss)
      if (g.mode >= 2) fix_t.push_back(g.t_s);
    if (o.gnss_input == GnssInput::kPseudorange)
      for (const PseudorangeEpoch& e : drive.pseudoranges)
        fix_t.push_back(e.t_s);
    PGLOC_RETURN_IF_ERROR(CheckCanOverlap(drive.source + ": CAN", drive.can,
                                          "the GNSS (" + gnss_path + ")",
                                          fix_t));
  }
  const UtmProjector utm(result.zone);
  // GNSS fixes in UTM, with the receiver's accuracy.
  PGLOC_ASSIGN_OR_RETURN(result.fixes,
                         DriveFixRecords(drive, utm, o, &result.warnings));
  if (o.mode == BackEnd::kEkf) {
    if (drive.gnss.empty())
      return DataError(drive.source + ": EKF: no GNSS fix");
    std::vector<FixRecord> fixes = std::move(result.fixes);
    result.fixes.clear();
    result.timing.graph_s = SecondsSince(t_start);
    return RunEkfDrive(drive, o, fixes, std::move(result));
  }
  std::vector<double> fix_times;
  for (const FixRecord& f : result.fixes) fix_times.push_back(f.t_s);

  // Tightly coupled: a node at every pseudorange epoch (fixes come from
  // those epochs, and map to their nodes by time).
  const bool tight = o.gnss_input == GnssInput::kPseudorange;
  result.gnss_input = o.gnss_input;
  std::vector<double> epoch_times;
  std::vector<int> request_of_fix(result.fixes.size());
  for (size_t i = 0; i < request_of_fix.size(); ++i)
    request_of_fix[i] = static_cast<int>(i);
  if (tight) {
    if (drive.pseudoranges.empty()) {
      return DataError(drive.source +
                       ": --gnss pseudorange needs raw pseudoranges (a "
                       "smartLoc drive); this drive has only fixes");
    }
    for (const PseudorangeEpoch& e : drive.pseudoranges) {
      if (!epoch_times.empty() && !(e.t_s > epoch_times.back())) {
        return DataError(drive.source +
                         ": pseudorange epochs not in increasing time at t = " +
                         std::to_string(e.t_s) + " s");
      }
      epoch_times.push_back(e.t_s);
    }
    for (size_t i = 0; i < result.fixes.size(); ++i) {
      const auto it = std::lower_bound(epoch_times.begin(), epoch_times.end(),
                                       result.fixes[i].t_s - 1e-6);
      request_of_fix[i] =
          it != epoch_times.end() && *it <= result.fixes[i].t_s + 1e-6
              ? static_cast<int>(it - epoch_times.begin())
              : -1;
    }
  }

  // The streamed front end fed from memory: odometry nodes by
  // distance/heading and at every request time (the fixes', or with
  // pseudoranges the epochs'), each fix resolved to its node and gated.
  const auto t0 = std::chrono::steady_clock::now();
  const bool svo = o.odometry_source == OdometrySource::kSvoCan;
  CollectingSink sink;
  FrontEnd front(o, &sink, /*gate_fixes=*/!svo);
  PGLOC_RETURN_IF_ERROR(FeedDrive(drive.can, tight ? epoch_times : fix_times,
                                  result.fixes, request_of_fix, &front));
  OdometryChain* chain = &sink.chain;
  chain->standstill_edges = front.odometry().standstill_edges();
  chain->gap_edges = front.odometry().gap_edges();
  chain->distance_m = front.odometry().distance_m();
  result.odometry_build_s = SecondsSince(t0);
  result.odometry_source = o.odometry_source;
  // --odometry svo+can: the source selection re-integrates the whole chain,
  // so the gate (and the online start) see the fixes after it.
  FixGate late_gate(o);
  if (svo) {
    if (drive.vo.empty()) {
      return DataError(drive.source +
                       ": --odometry svo+can needs visual odometry (vo.csv, "
                       "or run `pgloc vo` on the drive's stereo/ first)");
    }
    PGLOC_ASSIGN_OR_RETURN(auto selection,
                           ApplySourceSelection(drive.can, drive.vo, o.selector,
                                                o.odometry, chain));
    result.selection = std::move(selection);
    for (FixRecord& f : sink.fixes) {
      late_gate.Next(
          f.vehicle >= 0 ? &chain->nodes[f.vehicle].world_T_vehicle : nullptr,
          &f);
    }
  }
  const OnlineStart& online_start =
      svo ? late_gate.online_start() : front.online_start();
  result.standstill_edges = chain->standstill_edges;
  result.gap_edges = chain->gap_edges;
  result.distance_m = chain->distance_m;
  std::vector<Pose2> dr;
  dr.reserve(chain->nodes.size());
  for (const auto& n : chain->nodes) dr.push_back(n.world_T_vehicle);
  result.fixes = std::move(sink.fixes);
  for (const FixRecord& f : result.fixes) {
    if (f.gate.accepted)
      ++result.accepted;
    else
      ++result.rejected;
  }
  if (result.accepted == 0) result.warnings.push_back(kNoFixAcceptedWarning);

  // Graph model assembly and global optimisation.
  GraphInputs in;
  in.vehicle_t_s.reserve(dr.size());
  for (const auto& n : chain->nodes) {
    in.vehicle_t_s.push_back(n.t_s);
    in.vehicle_distance_m.push_back(n.distance_m);
  }
  // Global solves anchor the initial guess at the fixes consistent with
  // their neighbours and the odometry; the hopping window does not use
  // these poses (it starts from its own dead reckoning), so it keeps every
  // accepted fix, as the streamed run does.
  std::vector<int> anchors;
  for (size_t i = 0; i < result.fixes.size(); ++i)
    if (result.fixes[i].gate.accepted) anchors.push_back(static_cast<int>(i));
  const size_t accepted_anchors = anchors.size();
  if (o.mode == BackEnd::kGlobal) {
    anchors = ConsistentAnchors(result.fixes, dr, o);
    result.anchors = static_cast<int>(anchors.size());
    result.anchors_dropped =
        static_cast<int>(accepted_anchors) - result.anchors;
  }
  in.vehicle_initial = InitialGuess(dr, in.vehicle_t_s, result.fixes, anchors,
                                    o.init, o, &result.warnings);
  for (const auto& e : chain->edges) {
    AppendOdometryItems(e, chain->nodes[e.from].t_s, chain->nodes[e.to].t_s,
                        &in.odometry);
  }
  for (const FixRecord& f : result.fixes) {
    if (!f.gate.accepted || tight) continue;
    in.gnss.push_back({f.vehicle, f.utm_m, GnssInformation(f.epx_m, f.epy_m)});
  }
  PoseGraph graph = BuildPoseGraph(in, EffectiveGraphOptions(o));
  PseudorangeInputs pseudoranges;
  if (tight) {
    std::vector<PseudorangeEpoch> kept;
    if (o.pseudorange_fde) {
      int dropped = 0;
      const auto t_fde = std::chrono::steady_clock::now();
      kept = DropFdeExcludedRanges(drive.pseudoranges, o.pseudorange_weighting,
                                   &dropped, drive.spp.get());
      result.timing.spp_s = SecondsSince(t_fde);
      result.warnings.push_back("pseudorange FDE dropped " +
                                std::to_string(dropped) + " ranges");
    }
    pseudoranges = BuildPseudorangeInputs(
        o.pseudorange_fde ? kept : drive.pseudoranges, chain->node_of_request,
        in.vehicle_initial, CausalHeightGuess(drive.pseudoranges, drive.gnss),
        utm, o.pseudorange_weighting, o.pseudorange_sigma_scale);
  }
  result.vehicle_nodes = static_cast<int>(graph.vehicle_nodes.size());
  result.graph_nodes = static_cast<int>(graph.nodes.size());
  result.graph_edges = static_cast<int>(graph.edges.size());
  result.mode = o.mode;
  result.t_s = in.vehicle_t_s;
  result.pose_valid.assign(graph.vehicle_nodes.size(), true);
  const auto t_solve = std::chrono::steady_clock::now();
  result.timing.graph_s =
      std::chrono::duration<double>(t_solve - t_start).count() -
      result.timing.spp_s;
  if (o.mode == BackEnd::kGlobal) {
    if (tight && !pseudoranges.epochs.empty()) {
      result.solver = SolveTightGlobal(pseudoranges, o.tight, o.solver, &graph,
                                       &result.tight);
    } else if (result.accepted > 0 && !tight) {
      result.solver =
          SolveFromStarts(in, dr, result.fixes, anchors, o, &graph,
                          &result.starts, &result.start, &result.warnings);
    } else {
      result.solver.method = SolverMethodName(o.solver.method);
      result.solver.message = "not run: no accepted fix";
      result.solver.usable = true;
    }
    for (int id : graph.vehicle_nodes)
      result.world_T_vehicle.push_back(graph.nodes[id].world_T_node);
    for (const Node& n : graph.nodes)
      if (n.kind == NodeKind::kBias)
        result.yaw_rate_bias_radps.push_back(n.value);
  } else {
    RunHopping(graph, online_start, o, tight ? &pseudoranges : nullptr,
               &result);
  }
  result.timing.solve_s = SecondsSince(t_solve);
  result.truth = drive.truth;
  if (o.mode == BackEnd::kHopping) {
    for (size_t v = 0; v < graph.vehicle_nodes.size(); ++v)
      if (result.pose_valid[v])
        graph.nodes[graph.vehicle_nodes[v]].world_T_node =
            result.window_final_T_vehicle[v];
  }
  result.graph = std::move(graph);

  // Evaluation at the PPS epochs (section 7.2).
  if (!drive.truth.empty()) {
    const auto t_eval = std::chrono::steady_clock::now();
    ScoreAtFixEpochs(drive, utm, &result);
    result.timing.eval_s = SecondsSince(t_eval);
  }
  return result;
}

}  // namespace pgloc
