#include "pipeline/vo_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "io/atomic_file.h"
#include "io/euroc_reader.h"
#include "io/kitti_reader.h"
#include "io/pgloc_writer.h"
#include "io/stereo_reader.h"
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
    auto kitti = ReadKittiRaw(data);
    if (!kitti.ok()) return kitti.status();
    for (const auto& n : kitti->drive.notes) notes->push_back(n);
    return kitti->stereo;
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
  auto rectifier = StereoRectifier::Create(seq);
  if (!rectifier.ok()) return rectifier.status();
  const StereoCalibration& calib = rectifier->calibration();
  StereoVo vo(calib, options);
  if (!vo.status().ok()) return vo.status();
  const Eigen::Isometry3d vehicle_T_camera = VehicleTCamera(calib.mount);
  VoRunResult out;
  size_t n = seq.frames.size();
  if (max_frames > 0 && static_cast<size_t>(max_frames) < n) n = max_frames;
  double inlier_sum = 0.0;
  double t_prev = 0.0;
  for (size_t i = 0; i < n; ++i) {
    auto pair = LoadStereoPair(
        seq, i, rectifier->passthrough() ? nullptr : &*rectifier);
    if (!pair.ok()) return pair.status();
    const auto t0 = std::chrono::steady_clock::now();
    const StereoVoResult r =
        vo.Process(pair->first, pair->second, seq.frames[i].t_s);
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
  auto seq = ReadAnyStereo(o.data, &layout, &notes);
  if (!seq.ok()) return seq.status();
  if (seq->frames.size() < 2) {
    return DataError(o.data + ": need at least 2 stereo frames");
  }
  for (const auto& n : notes) log << "  note: " << n << "\n";
  auto r = RunStereoVo(*seq, o.vo, o.max_frames, &log);
  if (!r.ok()) return r.status();
  auto text =
      FormatVoCsv(r->motions, "pgloc vo (" + layout + " layout) of " + o.data +
                                  ": stereo VO motions in the vehicle frame");
  if (!text.ok()) return text.status();
  PGLOC_RETURN_IF_ERROR(MakeDirectories(o.out_dir));
  PGLOC_RETURN_IF_ERROR(WriteFileAtomic(o.out_dir + "/vo.csv", *text));
  char buf[256];
  const double ms = r->frames > 0 ? 1e3 * r->seconds / r->frames : 0.0;
  std::snprintf(buf, sizeof(buf),
                "%s (%s): %d frames, %d of %zu motions valid (%.1f %%), mean "
                "%.0f inliers; %.1f ms/frame (%.1f frames/s, %d thread%s)\n",
                o.data.c_str(), layout.c_str(), r->frames, r->valid,
                r->motions.size(),
                r->motions.empty() ? 0.0 : 100.0 * r->valid / r->motions.size(),
                r->mean_inliers, ms, ms > 0 ? 1e3 / ms : 0.0, o.vo.num_threads,
                o.vo.num_threads == 1 ? "" : "s");
  log << buf << "wrote " << o.out_dir << "/vo.csv\n";
  return Status::Ok();
}

}  // namespace pgloc
