#include "commands/commands.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

#include "commands/eval_merge.h"
#include "io/drive/pgloc_reader.h"
#include "io/text/atomic_file.h"
#include "pipeline/outputs.h"
#include "pipeline/stream_run.h"

namespace pgloc {
namespace {

// "Max   9.94  Acc  1.98  Prec  2.52  (n=1107)", or n/a where nothing was
// scored (no truth overlap), never a perfect 0.00.
std::string MetricsLine(const Metrics& m) {
  if (!m.scored()) return "Max    n/a  Acc   n/a  Prec   n/a  (n=0)";
  char buf[128];
  std::snprintf(buf, sizeof(buf), "Max %6.2f  Acc %5.2f  Prec %5.2f  (n=%d)",
                m.max_m, m.acc_m, m.prec_m, m.n);
  return buf;
}

std::string Summary(const DriveResult& r) {
  char buf[512];
  std::snprintf(
      buf, sizeof(buf),
      "%s: %d vehicle nodes, %.2f km, fixes %d accepted / %d "
      "rejected; solver %s: %d iterations, cost %.4g -> %.4g, "
      "%.3f s, %s\n"
      "  GNSS  %s\n"
      "  fused %s\n",
      r.name.c_str(), r.vehicle_nodes, r.distance_m / 1000.0, r.accepted,
      r.rejected, r.solver.method.c_str(), r.solver.iterations,
      r.solver.initial_cost, r.solver.final_cost, r.solver.time_s,
      r.solver.converged ? "converged"
                         : ("NOT converged: " + r.solver.message).c_str(),
      MetricsLine(r.gnss.metrics).c_str(),
      MetricsLine(r.fused.metrics).c_str());
  std::string out = buf;
  if (r.starts.size() > 1) {
    // Global multi-start (initial_guess.h): every start and the one kept.
    out += "  starts:";
    for (const SolverStart& s : r.starts) {
      std::snprintf(buf, sizeof(buf), " %s %d it cost %.6g%s%s;",
                    s.init.c_str(), s.iterations, s.final_cost,
                    s.converged ? "" : " (not converged)",
                    s.init == r.start ? " (kept)" : "");
      out += buf;
    }
    out.back() = '\n';
  }
  if (r.odometry_source == OdometrySource::kSvoCan) {
    const SelectionReport& sel = r.selection;
    std::snprintf(buf, sizeof(buf),
                  "  odometry svo+can: VO on %.1f %% of the distance (%.0f m), "
                  "CAN %.0f m; VO intervals %d, used %d, rejected %d failed / "
                  "%d disagreeing / %d held; %zu switches "
                  "(odometry_switches.csv)\n",
                  100.0 * sel.VoShare(), sel.distance_vo_m, sel.distance_can_m,
                  sel.vo_intervals, sel.vo_accepted, sel.rejected_invalid,
                  sel.rejected_disagree, sel.rejected_hold,
                  sel.switches.size());
    out += buf;
  }
  return out;
}

}  // namespace

// Runs never overwrite each other unless asked, and a folder that is not a
// pgloc output folder is never replaced (a run folder is replaced as a
// whole: see OutputFolder). Called with the folder's lock held.
Status CheckOutDir(const std::string& out_dir, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return Status::Ok();
  if (!fs::is_directory(out_dir, ec))
    return IoError(out_dir + ": exists and is not a folder");
  bool empty = true, ours = false;
  for (const auto& e : fs::directory_iterator(out_dir, ec)) {
    empty = false;
    const std::string n = e.path().filename().string();
    if (n == "metrics.json" || n == "table.md" || n == "compare.md" ||
        n == "config_used.flags" || n == "run.log") {
      ours = true;
    }
  }
  if (empty) return Status::Ok();
  if (!ours) {
    return InvalidArgumentError(
        out_dir +
        ": exists and holds files that are not a pgloc run (a run folder "
        "is replaced as a whole); choose another --out");
  }
  if (overwrite) return Status::Ok();
  if (fs::exists(out_dir + "/metrics.json", ec)) {
    return InvalidArgumentError(out_dir +
                                ": holds a previous run; use --overwrite or "
                                "another --out");
  }
  return InvalidArgumentError(out_dir +
                              ": holds a previous evaluation; use "
                              "--overwrite or another --out");
}

Status CheckOneDrive(const CommandOptions& o) {
  const std::string kinds =
      "--data DRIVE (a pgloc v1 folder: can.csv + gnss.csv or gnss.json; a "
      "smartLoc folder or *_Input.txt; a KITTI raw drive with oxts/), or the "
      "pair --can FILE --gnss FILE";
  if (o.data.empty()) {
    std::string why = "run needs one drive: " + kinds;
    if (!o.load.gnss_file.empty() && o.load.can_file.empty()) {
      why +=
          "; --gnss was given without --can (a CAN log with t, speed, "
          "yaw_rate; --can_columns maps other names and units)";
    } else if (!o.load.can_file.empty() && o.load.gnss_file.empty()) {
      why +=
          "; --can was given without --gnss (a .pos, .nmea/.log, "
          ".json/.chk or .csv GNSS log)";
    } else if (!o.load.truth_file.empty()) {
      why += "; --truth alone is not a drive";
    }
    return InvalidArgumentError(why);
  }
  if (o.data.size() > 1) {
    std::string names;
    for (const auto& d : o.data) names += (names.empty() ? "" : ", ") + d;
    return InvalidArgumentError("run takes one drive, got " +
                                std::to_string(o.data.size()) + ": " + names +
                                " (`pgloc eval` takes several)");
  }
  return Status::Ok();
}

namespace {

Status WriteConfig(const CommandOptions& o, const std::string& dir) {
  if (o.config_used.empty()) return Status::Ok();
  PGLOC_RETURN_IF_ERROR(MakeDirectories(dir));
  return WriteFileAtomic(dir + "/config_used.flags", o.config_used);
}

// The end of `pgloc run` once its data files are written into the staged
// folder (out->status says whether they were): the config, run.log
// (summary, notes and the one-row table), shown on `log` too; then the
// staged folder replaces the run folder as a whole.
void FinishRun(const DriveResult& r, const CommandOptions& o,
               OutputFolder* folder, const std::string& how, CommandResult* out,
               std::ostream& log) {
  std::ostringstream text;  // shown and kept as run.log
  text << Summary(r);
  for (const auto& w : r.warnings) text << "  note: " << w << "\n";
  out->all_converged = r.solver.usable && r.solver.converged;
  if (out->status.ok()) out->status = WriteConfig(o, folder->write_dir());
  if (out->status.ok()) {
    MetricTable t;
    t.rows.push_back(ToTableRow(r, MethodLabel(r, o.run)));
    text << "\n" << TableMarkdown(t, r.name);
    out->status = WriteFileAtomic(folder->write_dir() + "/run.log", text.str());
  }
  log << text.str();
  if (out->status.ok()) out->status = folder->Commit();
  if (out->status.ok()) log << "\nwrote " << o.out_dir << "/" << how << "\n";
}

// Locks the run folder and stages its replacement; refuses a folder that
// holds a previous run unless --overwrite.
StatusOr<std::unique_ptr<OutputFolder>> OpenRunFolder(const CommandOptions& o) {
  auto folder = OutputFolder::Open(o.out_dir, OutputFolder::Mode::kReplace);
  if (!folder.ok()) return folder.status();
  PGLOC_RETURN_IF_ERROR(CheckOutDir(o.out_dir, o.overwrite));
  return folder;
}

}  // namespace

std::string UniqueDriveName(const std::string& name,
                            std::set<std::string>* used) {
  std::string unique = name;
  for (int k = 2; used->count(unique); ++k)
    unique = name + "-" + std::to_string(k);
  used->insert(unique);
  return unique;
}

CommandResult RunCommand(const CommandOptions& options, std::ostream& log) {
  CommandResult out;
  out.status = CheckOneDrive(options);
  if (!out.status.ok()) return out;
  const auto t_load = std::chrono::steady_clock::now();
  double load_spp_s = 0.0;
  auto drive = LoadDrive(options.data[0], options.load, &load_spp_s);
  if (!drive.ok()) {
    out.status = drive.status();
    return out;
  }
  const double load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_load)
          .count();
  CommandOptions o = options;
  // Without --out a run goes to results/<drive>/.
  if (o.out_dir.empty()) o.out_dir = "results/" + drive->name;
  auto folder = OpenRunFolder(o);
  if (!folder.ok()) {
    out.status = folder.status();
    return out;
  }
  auto r = RunDrive(*drive, o.run);
  if (!r.ok()) {
    out.status = r.status();
    return out;
  }
  r->timing.load_s = load_s - load_spp_s;
  r->timing.spp_s += load_spp_s;
  out.status = WriteRunOutputs(*r, o.run, (*folder)->write_dir());
  FinishRun(*r, o, folder->get(), "", &out, log);
  return out;
}

// `pgloc run --stream`: the streamed hopping run (stream_run.h) writes its
// trajectories into the staged folder as it goes; the small files are
// written as RunCommand writes them, and the folder is swapped in at the end.
CommandResult StreamRunCommand(const CommandOptions& options,
                               std::ostream& log) {
  CommandResult out;
  out.status = CheckOneDrive(options);
  if (!out.status.ok()) return out;
  CommandOptions o = options;
  if (o.out_dir.empty()) {
    // Without --out a run goes to results/<drive>/, as RunCommand's.
    PglocReadOptions ro;
    ro.default_epx_m = o.load.default_epx_m;
    ro.bad_rows = o.load.bad_rows;
    auto in = PglocDriveStream::Open(o.data[0], ro);
    if (!in.ok()) {
      out.status = in.status();
      return out;
    }
    o.out_dir = "results/" + (*in)->name();
  }
  auto folder = OpenRunFolder(o);
  if (!folder.ok()) {
    out.status = folder.status();
    return out;
  }
  auto r = StreamHoppingRun(o.data[0], o.load, o.run, (*folder)->write_dir());
  if (!r.ok()) {
    out.status = r.status();
    return out;
  }
  out.status = WriteRunSummaryFiles(*r, o.run, (*folder)->write_dir());
  FinishRun(*r, o, folder->get(), " (streamed)", &out, log);
  return out;
}

CommandResult EvalCommand(const CommandOptions& o, std::ostream& log,
                          MetricTable* table) {
  CommandResult out;
  if (o.data.empty() && o.manifest.file.empty()) {
    out.status = InvalidArgumentError(
        "eval needs at least one --data drive or a --manifest");
    return out;
  }
  if (o.out_dir.empty()) {
    out.status = InvalidArgumentError("eval needs --out DIR");
    return out;
  }
  if (o.shard_count < 1 || o.shard_index < 1 || o.shard_index > o.shard_count) {
    out.status = InvalidArgumentError("--shard K/N needs 1 <= K <= N");
    return out;
  }
  // The whole evaluation (tables and every drive's folders) is staged and
  // replaces out_dir at the end.
  auto folder = OpenRunFolder(o);
  if (!folder.ok()) {
    out.status = folder.status();
    return out;
  }
  const std::string& stage = (*folder)->write_dir();
  out.status = WriteConfig(o, stage);
  if (!out.status.ok()) return out;
  // What to compare on identical data: graph models (Table 2), or the
  // paper's Table 4 variants (GO1/LO1/GO2/LO2: global/online x CAN/SVO+CAN).
  struct Variant {
    std::string label;  // table column and sub-folder
    RunOptions run;
  };
  std::vector<Variant> variants;
  if (o.table4) {
    const struct {
      const char* label;
      BackEnd mode;
      OdometrySource source;
    } kTable4[] = {{"GO1", BackEnd::kGlobal, OdometrySource::kCan},
                   {"LO1", BackEnd::kHopping, OdometrySource::kCan},
                   {"GO2", BackEnd::kGlobal, OdometrySource::kSvoCan},
                   {"LO2", BackEnd::kHopping, OdometrySource::kSvoCan}};
    for (const auto& v : kTable4) {
      Variant variant{v.label, o.run};
      variant.run.mode = v.mode;
      variant.run.odometry_source = v.source;
      variants.push_back(variant);
    }
  } else {
    std::vector<GraphModel> models = o.models;
    if (models.empty()) models.push_back(o.run.graph.model);
    for (GraphModel model : models) {
      Variant variant{GraphModelName(model), o.run};
      variant.run.graph.model = model;
      variants.push_back(variant);
    }
  }
  MetricTable t;
  std::set<std::string> names_used;
  // The batch (manifest.h): --data drives, or a manifest's entries, of which
  // a failing one is reported by name and skipped; --shard keeps one
  // contiguous group of them.
  const bool from_manifest = !o.manifest.file.empty();
  const std::vector<ManifestEntry> entries = BatchEntries(o.manifest, o.data);
  size_t first = 0, last = 0;
  ShardRange(entries.size(), o.shard_index, o.shard_count, &first, &last);
  std::vector<std::string> failed;
  auto entry_failed = [&](const ManifestEntry& e, const Status& s) {
    const std::string what = EntryLocation(o.manifest, e) + ": " + s.message();
    log << "pgloc: error: " << what << "; skipped, the rest still run\n";
    failed.push_back(what);
  };
  for (size_t index = first; index < last; ++index) {
    const ManifestEntry& entry = entries[index];
    auto drive = LoadEntryDrive(entry, o.load);
    if (!drive.ok()) {
      if (!from_manifest) {
        out.status = drive.status();
        return out;
      }
      entry_failed(entry, drive.status());
      continue;
    }
    // Two drives with one `name:` get their own row and folder.
    drive->name = UniqueDriveName(drive->name, &names_used);
    TableRow row;
    bool drive_failed = false;
    for (const Variant& variant : variants) {
      const RunOptions& ro = variant.run;
      auto r = RunDrive(*drive, ro);
      if (!r.ok() && from_manifest) {
        entry_failed(entry, r.status());
        std::error_code ec;
        std::filesystem::remove_all(stage + "/" + drive->name, ec);
        drive_failed = true;
        break;
      }
      if (!r.ok()) {
        out.status = r.status();
        return out;
      }
      log << "[" << variant.label << "] " << Summary(*r);
      for (const auto& w : r->warnings) log << "  note: " << w << "\n";
      out.all_converged =
          out.all_converged && r->solver.usable && r->solver.converged;
      const std::string dir = stage + "/" + r->name +
                              (variants.size() > 1 ? "/" + variant.label : "");
      out.status = WriteRunOutputs(*r, ro, dir);
      if (!out.status.ok()) return out;
      TableRow one =
          ToTableRow(*r, o.table4 ? variant.label : MethodLabel(*r, ro));
      // Table 4 shows one column per variant: the online one, not its
      // window-final twin.
      if (o.table4) one.methods.resize(1);
      if (row.methods.empty()) {
        row = one;
      } else {
        row.methods.insert(row.methods.end(), one.methods.begin(),
                           one.methods.end());
      }
    }
    if (drive_failed) continue;
    t.rows.push_back(row);
    out.status = TestStopPoint("drive_written");
    if (!out.status.ok()) return out;
  }
  std::string names;
  for (const Variant& v : variants)
    names += (names.empty() ? "" : ", ") + v.label;
  std::string mode =
      o.table4 ? std::string("global/online") : BackEndName(o.run.mode);
  if (o.run.mode == BackEnd::kHopping || o.table4) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), " (w %g m, b %g m, l %g m)",
                  o.run.hopping.window_m, o.run.hopping.batch_m,
                  o.run.hopping.kept_m);
    mode += buf;
  }
  const std::string title = "pgloc " + names + " " + mode + ", " +
                            std::to_string(t.rows.size()) + " drives";
  out.status = WriteTables(t, title, stage);
  EvalShardInfo shard;  // for `pgloc merge` (eval_merge.h)
  shard.shard_index = o.shard_index;
  shard.shard_count = o.shard_count;
  shard.entries = static_cast<int>(entries.size());
  shard.first = static_cast<int>(first);
  shard.last = static_cast<int>(last);
  shard.manifest = o.manifest.file;
  shard.title = "pgloc " + names + " " + mode;
  shard.failed = failed;
  if (out.status.ok())
    out.status =
        WriteFileAtomic(stage + "/eval_shard.json", EvalShardJson(shard));
  if (out.status.ok()) out.status = (*folder)->Commit();
  if (out.status.ok())
    log << "\n"
        << TableMarkdown(t, title) << "\nwrote " << o.out_dir
        << "/table.{md,csv,json}\n";
  if (table) *table = t;
  if (out.status.ok() && !failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += "\n  " + f;
    out.status = DataError(std::to_string(failed.size()) + " of " +
                           std::to_string(last - first) +
                           " drives failed; the table holds the other " +
                           std::to_string(t.rows.size()) + ":" + list);
  }
  return out;
}

}  // namespace pgloc
