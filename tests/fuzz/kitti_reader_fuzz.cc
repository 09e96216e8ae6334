// libFuzzer target for lib/io/drive/kitti_reader (ReadKittiRaw,
// ReadKittiOxtsDrive and ParseKittiTimestamp). One input describes a KITTI raw
// drive folder, written to a per-process scratch folder
// <scratch>/kitti/2011_09_26/2011_09_26_drive_0001_sync/:
//
//   byte 0   bit 0: only ReadKittiOxtsDrive (else ReadKittiRaw);
//            bit 1: the calibration files in the drive folder (else in the
//            date folder above it, where KITTI ships them)
//   rest     up to 9 parts separated by 0x1e (ASCII record separator):
//            0 image_00/timestamps.txt, 1 image_01/timestamps.txt,
//            2 oxts/timestamps.txt, 3 calib_cam_to_cam.txt,
//            4 calib_velo_to_cam.txt, 5 calib_imu_to_velo.txt (missing
//            parts are empty files), 6-8 oxts/data/0000000000.txt to
//            0000000002.txt (a missing part is a missing file)
//
// image_00/data/ holds 4 images, image_01/data/ 3 (empty files: the reader
// only checks that they exist). Every line of part 0 also goes through
// ParseKittiTimestamp directly.
//
// An accepted drive must keep the promises of kitti_reader.h (a usable
// rectified calibration, frames strictly in time order with existing
// images, truth on the Earth and finite CAN in time order); an error must be
// a readable data / not-found / I/O error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "fuzz_util.h"
#include "io/drive/kitti_reader.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTextFiles[] = {
    "image_00/timestamps.txt", "image_01/timestamps.txt",
    "oxts/timestamps.txt",     "calib_cam_to_cam.txt",
    "calib_velo_to_cam.txt",   "calib_imu_to_velo.txt"};
constexpr size_t kNumTextFiles = sizeof(kTextFiles) / sizeof(kTextFiles[0]);
constexpr size_t kFirstCalib = 3;
constexpr size_t kOxtsFiles = 3;
constexpr size_t kNumParts = kNumTextFiles + kOxtsFiles;

std::string Index10(size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%010zu", i);
  return buf;
}

bool IsIsometry(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  const double error =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return error < 1e-9 && std::fabs(r.determinant() - 1.0) < 1e-9 &&
         t.translation().allFinite();
}

void CheckDrive(const Drive& d, size_t allowance) {
  PGLOC_FUZZ_CHECK(d.name == "2011_09_26_drive_0001_sync", d.name);
  PGLOC_FUZZ_CHECK(d.gnss.empty(), "KITTI oxts has no receiver fixes");
  PGLOC_FUZZ_CHECK(!d.truth.empty(), "no oxts rows");
  PGLOC_FUZZ_CHECK(d.truth.size() == d.can.size(), "one CAN per truth row");
  PGLOC_FUZZ_CHECK(d.truth.size() <= kOxtsFiles, "more rows than oxts files");
  for (size_t i = 0; i < d.truth.size(); ++i) {
    const TruthSample& s = d.truth[i];
    PGLOC_FUZZ_CHECK(std::isfinite(s.t_s), "truth time");
    PGLOC_FUZZ_CHECK(std::fabs(s.lat_deg) <= 90.0, "truth latitude");
    PGLOC_FUZZ_CHECK(std::fabs(s.lon_deg) <= 180.0, "truth longitude");
    PGLOC_FUZZ_CHECK(std::isfinite(s.alt_m), "truth altitude");
    const CanSample& c = d.can[i];
    PGLOC_FUZZ_CHECK(c.t_s == s.t_s, "CAN and truth times differ");
    PGLOC_FUZZ_CHECK(
        std::isfinite(c.speed_mps) && std::isfinite(c.yaw_rate_radps),
        "non-finite CAN value");
    if (i > 0) PGLOC_FUZZ_CHECK(s.t_s >= d.truth[i - 1].t_s, "oxts order");
  }
  for (const std::string& note : d.notes) {
    fuzz::CheckText(note, allowance, "note");
  }
}

void CheckKitti(const KittiRaw& k, const std::string& drive, size_t allowance) {
  const StereoSequence& seq = k.stereo;
  PGLOC_FUZZ_CHECK(seq.rectified, "KITTI sync images are rectified");
  PGLOC_FUZZ_CHECK(!seq.frames.empty(), "no frames");
  PGLOC_FUZZ_CHECK(seq.frames.size() <= 3, "frames without a right image");
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const StereoFrame& f = seq.frames[i];
    PGLOC_FUZZ_CHECK(f.frame == Index10(i), f.frame);
    PGLOC_FUZZ_CHECK(std::isfinite(f.t_s), "frame time");
    if (i > 0) {
      PGLOC_FUZZ_CHECK(f.t_s > seq.frames[i - 1].t_s, "frame time order");
    }
    std::error_code ec;
    PGLOC_FUZZ_CHECK(fs::is_regular_file(f.left_path, ec), f.left_path);
    PGLOC_FUZZ_CHECK(fs::is_regular_file(f.right_path, ec), f.right_path);
  }
  const StereoCalibration& c = seq.calibration;
  PGLOC_FUZZ_CHECK(std::isfinite(c.fx_px) && c.fx_px > 0.0, "fx");
  PGLOC_FUZZ_CHECK(std::isfinite(c.fy_px) && c.fy_px > 0.0, "fy");
  PGLOC_FUZZ_CHECK(std::isfinite(c.cx_px) && std::isfinite(c.cy_px), "cx cy");
  PGLOC_FUZZ_CHECK(std::isfinite(c.baseline_m) && c.baseline_m > 0.0,
                   "baseline " + std::to_string(c.baseline_m));
  PGLOC_FUZZ_CHECK(c.width_px >= 0 && c.height_px >= 0, "width / height");
  PGLOC_FUZZ_CHECK((c.width_px == 0) == (c.height_px == 0), "width / height");
  const CameraMount& m = c.mount;
  PGLOC_FUZZ_CHECK(std::isfinite(m.x_m) && std::isfinite(m.y_m) &&
                       std::isfinite(m.z_m) && std::isfinite(m.roll_rad) &&
                       std::isfinite(m.pitch_rad) && std::isfinite(m.yaw_rad),
                   "mount not finite");
  PGLOC_FUZZ_CHECK(IsIsometry(k.velo_T_imu), "velo_T_imu");
  PGLOC_FUZZ_CHECK(IsIsometry(k.cam0_T_velo), "cam0_T_velo");
  PGLOC_FUZZ_CHECK(IsIsometry(k.rect_T_cam0), "rect_T_cam0");
  PGLOC_FUZZ_CHECK(k.vehicle_T_camera.matrix().allFinite(), "vehicle_T_camera");
  PGLOC_FUZZ_CHECK(seq.source == drive, seq.source);
  CheckDrive(k.drive, allowance);
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  using pgloc::kNumParts;
  using pgloc::kNumTextFiles;
  using pgloc::kTextFiles;
  if (size == 0) return 0;
  const unsigned mask = data[0];
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1,
                              size - 1);
  const std::vector<std::string_view> parts =
      pgloc::fuzz::Split(rest, '\x1e', kNumParts);

  const std::string date = pgloc::fuzz::ScratchDir() + "/kitti/2011_09_26";
  const std::string drive = date + "/2011_09_26_drive_0001_sync";
  static bool made = false;
  if (!made) {
    for (const char* d : {"/image_00/data", "/image_01/data", "/oxts/data"}) {
      fs::create_directories(drive + d);
    }
    for (size_t i = 0; i < 4; ++i) {
      pgloc::fuzz::WriteFile(
          drive + "/image_00/data/" + pgloc::Index10(i) + ".png", "");
      if (i < 3) {
        pgloc::fuzz::WriteFile(
            drive + "/image_01/data/" + pgloc::Index10(i) + ".png", "");
      }
    }
    made = true;
  }
  const bool calib_in_drive = (mask & 2u) != 0;
  size_t allowance = 0;
  for (size_t i = 0; i < kNumTextFiles; ++i) {
    const std::string_view contents = i < parts.size() ? parts[i] : "";
    if (i >= pgloc::kFirstCalib) {
      const std::string here = drive + "/" + kTextFiles[i];
      const std::string above = date + "/" + kTextFiles[i];
      allowance += 2 * (here.size() + above.size());
      pgloc::fuzz::WriteFile(calib_in_drive ? here : above, contents);
      pgloc::fuzz::RemoveFile(calib_in_drive ? above : here);
    } else {
      const std::string path = drive + "/" + kTextFiles[i];
      allowance += 2 * path.size();
      pgloc::fuzz::WriteFile(path, contents);
    }
  }
  for (size_t i = 0; i < pgloc::kOxtsFiles; ++i) {
    const std::string path = drive + "/oxts/data/" + pgloc::Index10(i) + ".txt";
    allowance += 2 * path.size();
    const size_t part = kNumTextFiles + i;
    if (part < parts.size()) {
      pgloc::fuzz::WriteFile(path, parts[part]);
    } else {
      pgloc::fuzz::RemoveFile(path);
    }
  }

  for (std::string_view line : pgloc::fuzz::Split(parts[0], '\n', 16)) {
    double t = 0.0;
    if (pgloc::ParseKittiTimestamp(line, &t)) {
      PGLOC_FUZZ_CHECK(std::isfinite(t), "non-finite timestamp");
      // -9999-.. is not 4 digits; years 0000-9999 span about +-2.5e11 s.
      PGLOC_FUZZ_CHECK(std::fabs(t) < 3e11, "timestamp out of years 0-9999");
    }
  }

  if ((mask & 1u) != 0) {
    const pgloc::StatusOr<pgloc::Drive> d = pgloc::ReadKittiOxtsDrive(drive);
    if (d.ok()) {
      pgloc::CheckDrive(*d, allowance);
    } else {
      pgloc::fuzz::CheckReaderError(d.status(), allowance);
    }
    return 0;
  }
  const pgloc::StatusOr<pgloc::KittiRaw> kitti = pgloc::ReadKittiRaw(drive);
  if (kitti.ok()) {
    pgloc::CheckKitti(*kitti, drive, allowance);
  } else {
    pgloc::fuzz::CheckReaderError(kitti.status(), allowance);
  }
  return 0;
}
