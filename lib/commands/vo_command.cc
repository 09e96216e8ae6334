#include "commands/vo_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "io/drive/euroc_reader.h"
#include "io/drive/kitti_reader.h"
#include "io/drive/pgloc_reader.h"
#include "io/drive/pgloc_writer.h"
#include "io/stereo/stereo_reader.h"
#include "io/text/atomic_file.h"
#include "io/text/csv_table.h"
#include "odometry/odometry.h"
#include "vo/camera_motion.h"
#include "vo/rectify.h"

namespace pgloc {

namespace fs = std::filesystem;

StatusOr<StereoSequence> ReadAnyStereo(const std::string& data,
                                       std::string* layout,
                                       std::vector<std::string>* notes) {
  std::error_code ec;
  if (fs::is_directory(data + "/stereo", ec)) {
    *layout = "pgloc";
    return ReadPglocStereo(data);
  }
  if (fs::is_directory(data + "/mav0", ec) ||
      fs::exists(data + "/cam0/data.csv", ec)) {
    *layout = "euroc";
    return ReadEurocStereo(data, notes);
  }
  if (fs::is_directory(data + "/image_00", ec)) {
    *layout = "kitti";
    PGLOC_ASSIGN_OR_RETURN(auto kitti, ReadKittiRaw(data));
    for (const auto& n : kitti.drive.notes) notes->push_back(n);
    return kitti.stereo;
  }
  if (!fs::exists(data, ec)) return NotFoundError(data + ": not found");
  return NotFoundError(data +
                       ": no stereo images found (expected stereo/ of the "
                       "pgloc format, mav0/ of EuRoC/ASL, or image_00/ and "
                       "image_01/ of KITTI raw)");
}

StatusOr<VoRunResult> RunStereoVo(const StereoSequence& seq,
                                  const StereoVoOptions& options,
                                  int max_frames, std::ostream* progress) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError("vo: " + why);
  PGLOC_ASSIGN_OR_RETURN(auto rectifier, StereoRectifier::Create(seq));
  const StereoCalibration& calib = rectifier.calibration();
  StereoVo vo(calib, options);
  if (!vo.status().ok()) return vo.status();
  const Eigen::Isometry3d vehicle_T_camera = VehicleTCamera(calib.mount);
  VoRunResult out;
  size_t n = seq.frames.size();
  if (max_frames > 0 && static_cast<size_t>(max_frames) < n) n = max_frames;
  double inlier_sum = 0.0;
  double t_prev = 0.0;
  for (size_t i = 0; i < n; ++i) {
    PGLOC_ASSIGN_OR_RETURN(
        auto pair,
        LoadStereoPair(seq, i, rectifier.passthrough() ? nullptr : &rectifier));
    const auto t0 = std::chrono::steady_clock::now();
    const StereoVoResult r =
        vo.Process(pair.first, pair.second, seq.frames[i].t_s);
    out.seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    ++out.frames;
    if (i > 0) {
      VoMotion m;
      m.t0_s = t_prev;
      m.t1_s = seq.frames[i].t_s;
      m.valid = r.valid && !r.bridged;
      m.inliers = r.inliers;
      const Pose2 p = VehicleMotionSe2(r.camera_prev_T_cur, vehicle_T_camera);
      if (r.valid) {
        m.dx_m = p.x_m;
        m.dy_m = p.y_m;
        m.dyaw_rad = p.yaw_rad;
      }
      if (m.valid) {
        ++out.valid;
        inlier_sum += r.inliers;
      }
      out.motions.push_back(m);
    }
    t_prev = seq.frames[i].t_s;
    if (progress != nullptr && n >= 200 && (i + 1) % (n / 10) == 0) {
      *progress << "  vo: " << (i + 1) << " / " << n << " frames\n";
    }
  }
  out.mean_inliers = out.valid > 0 ? inlier_sum / out.valid : 0.0;
  return out;
}

StatusOr<std::vector<std::pair<double, Pose2>>> ReadFrameTruth(
    const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
  int cols[4];
  const char* names[4] = {"t", "x", "y", "yaw"};
  for (int i = 0; i < 4; ++i) {
    PGLOC_ASSIGN_OR_RETURN(int c, csv.RequireColumn(names[i]));
    cols[i] = c;
  }
  std::vector<std::pair<double, Pose2>> out;
  Status status;
  while (csv.Next(&status, nullptr)) {
    double v[4];
    for (int i = 0; i < 4; ++i) {
      PGLOC_ASSIGN_OR_RETURN(double d, csv.Double(cols[i]));
      v[i] = d;
    }
    out.emplace_back(v[0], Pose2(v[1], v[2], v[3]));
  }
  PGLOC_RETURN_IF_ERROR(status);
  return out;
}

StatusOr<VoDriftReport> EvaluateVoDrift(
    const std::vector<VoMotion>& motions,
    const std::vector<std::pair<double, Pose2>>& truth,
    const std::vector<CanSample>& can, const SelectorOptions& selector,
    const OdometryOptions& odometry) {
  if (motions.empty() || truth.size() < motions.size() + 1) {
    return DataError("VO drift: need a truth pose for every frame (" +
                     std::to_string(truth.size()) + " for " +
                     std::to_string(motions.size() + 1) + " frames)");
  }
  auto chain = BuildOdometryChain(can, {}, odometry);
  if (!chain.ok()) return chain.status();
  PGLOC_ASSIGN_OR_RETURN(
      auto selection,
      ApplySourceSelection(can, motions, selector, odometry, &*chain));
  VoDriftReport r;
  std::vector<Pose2> vo(1), dr(1), sel(1), gt(1, truth[0].second);
  int used = 0;
  for (size_t k = 0; k < motions.size(); ++k) {
    const VoMotion& m = motions[k];
    if (std::abs(truth[k].first - m.t0_s) > 1e-3 ||
        std::abs(truth[k + 1].first - m.t1_s) > 1e-3) {
      return DataError("VO drift: truth times do not match the frames at " +
                       std::to_string(m.t0_s) + " s");
    }
    Pose2 c;
    if (!IntegrateCan(can, m.t0_s, m.t1_s, odometry, &c, nullptr)) {
      break;  // past the CAN coverage
    }
    const Pose2 v = m.valid ? Pose2(m.dx_m, m.dy_m, m.dyaw_rad) : Pose2();
    const bool use_vo = selection.vo_used[k];
    used += use_vo;
    vo.push_back(vo.back() * v);
    dr.push_back(dr.back() * c);
    sel.push_back(sel.back() * (use_vo ? v : c));
    gt.push_back(truth[k + 1].second);
  }
  r.frames = static_cast<int>(gt.size());
  r.vo_share =
      motions.empty() ? 0.0 : static_cast<double>(used) / motions.size();
  // Segments as long as the drive allows (KITTI: 100-800 m).
  double length = 0.0;
  for (size_t i = 1; i < gt.size(); ++i)
    length += (gt[i].Translation() - gt[i - 1].Translation()).norm();
  DriftOptions o;
  o.segment_lengths_m.clear();
  for (double l : {25.0, 50.0, 100.0, 200.0, 400.0, 800.0})
    if (l <= 0.6 * length) o.segment_lengths_m.push_back(l);
  o.step = 1;
  r.segment_lengths_m = o.segment_lengths_m;
  r.vo = ComputeDrift(vo, gt, o);
  r.can = ComputeDrift(dr, gt, o);
  r.selected = ComputeDrift(sel, gt, o);
  return r;
}

Status VoCommand(const VoCommandOptions& o, std::ostream& log) {
  if (o.data.empty()) return InvalidArgumentError("vo needs --data DRIVE");
  if (o.out_dir.empty()) return InvalidArgumentError("vo needs --out DIR");
  std::error_code ec;
  if (!o.overwrite && fs::exists(o.out_dir + "/vo.csv", ec)) {
    return InvalidArgumentError(o.out_dir +
                                "/vo.csv exists; pass --overwrite to replace");
  }
  std::vector<std::string> notes;
  std::string layout;
  PGLOC_ASSIGN_OR_RETURN(auto seq, ReadAnyStereo(o.data, &layout, &notes));
  if (seq.frames.size() < 2) {
    return DataError(o.data + ": need at least 2 stereo frames");
  }
  for (const auto& n : notes) log << "  note: " << n << "\n";
  PGLOC_ASSIGN_OR_RETURN(auto r, RunStereoVo(seq, o.vo, o.max_frames, &log));
  PGLOC_ASSIGN_OR_RETURN(
      auto text,
      FormatVoCsv(r.motions, "pgloc vo (" + layout + " layout) of " + o.data +
                                 ": stereo VO motions in the vehicle frame"));
  PGLOC_RETURN_IF_ERROR(MakeDirectories(o.out_dir));
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(o.out_dir + "/vo.csv", text));
  char buf[256];
  const double ms = r.frames > 0 ? 1e3 * r.seconds / r.frames : 0.0;
  std::snprintf(buf, sizeof(buf),
                "%s (%s): %d frames, %d of %zu motions valid (%.1f %%), mean "
                "%.0f inliers; %.1f ms/frame (%.1f frames/s, %d thread%s)\n",
                o.data.c_str(), layout.c_str(), r.frames, r.valid,
                r.motions.size(),
                r.motions.empty() ? 0.0 : 100.0 * r.valid / r.motions.size(),
                r.mean_inliers, ms, ms > 0 ? 1e3 / ms : 0.0, o.vo.num_threads,
                o.vo.num_threads == 1 ? "" : "s");
  log << buf << "wrote " << o.out_dir << "/vo.csv\n";

  // A rendered drive has the truth of every frame: report the drift.
  const std::string truth_csv = o.data + "/stereo/truth.csv";
  if (layout == "pgloc" && fs::exists(truth_csv, ec) &&
      fs::exists(o.data + "/can.csv", ec)) {
    PGLOC_ASSIGN_OR_RETURN(auto truth, ReadFrameTruth(truth_csv));
    PGLOC_ASSIGN_OR_RETURN(auto drive,
                           ReadPglocDrive(o.data, PglocReadOptions()));
    PGLOC_ASSIGN_OR_RETURN(auto d, EvaluateVoDrift(r.motions, truth, drive.can,
                                                   o.selector, o.odometry));
    std::string lengths;
    for (double l : d.segment_lengths_m)
      lengths +=
          (lengths.empty() ? "" : ",") + std::to_string(static_cast<int>(l));
    std::string table =
        "source,translation_percent,rotation_deg_per_m,segments\n";
    auto row = [&](const char* name, const DriftResult& x) {
      std::snprintf(buf, sizeof(buf), "%s,%.4f,%.6f,%d\n", name,
                    x.translation_percent, x.rotation_deg_per_m, x.segments);
      table += buf;
      std::snprintf(buf, sizeof(buf), "  drift %-9s %6.3f %%  %.5f deg/m\n",
                    name, x.translation_percent, x.rotation_deg_per_m);
      log << buf;
    };
    log << "drift against stereo/truth.csv (KITTI-style segments of " << lengths
        << " m, " << d.frames << " frames):\n";
    row("vo", d.vo);
    row("can", d.can);
    row("selected", d.selected);
    std::snprintf(buf, sizeof(buf), "  selector: VO on %.1f %% of the frames\n",
                  100.0 * d.vo_share);
    log << buf;
    PGLOC_RETURN_IF_ERROR(WriteFileAtomic(o.out_dir + "/vo_drift.csv", table));
  }
  return Status::Ok();
}

}  // namespace pgloc
