// libFuzzer target for lib/io/stereo/stereo_reader (ReadPglocStereo and
// ReadStereoCalibYaml). One input describes the stereo/ folder of a drive,
// written to a per-process scratch folder <scratch>/drive/stereo/:
//
//   byte 0   bit 0: only ReadStereoCalibYaml (else ReadPglocStereo);
//            bit 1: leave out calib.yaml; bit 2: leave out times.csv
//   rest     calib.yaml, then 0x1e (ASCII record separator), then times.csv
//
// left/ holds the images of kLeft, right/ those of kRight (empty files: the
// reader only checks that they exist), so that times.csv rows naming them
// get through; 000002 has no right image.
//
// An accepted calibration must keep the promises of stereo_reader.h (finite
// values, fx, fy, baseline > 0, width / height > 0 when given) and read back
// unchanged after WriteStereoCalibYaml; an accepted sequence has unique
// frames strictly in time order whose images exist. Errors must be readable
// data / not-found / I/O errors.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "fuzz_util.h"
#include "io/stereo/stereo_reader.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

constexpr const char* kLeft[] = {"000000", "000001", "000002",
                                 "a",      "-1",     "x y"};
constexpr const char* kRight[] = {"000000", "000001", "a", "-1", "x y"};

bool SameMount(const CameraMount& a, const CameraMount& b) {
  return a.x_m == b.x_m && a.y_m == b.y_m && a.z_m == b.z_m &&
         a.roll_rad == b.roll_rad && a.pitch_rad == b.pitch_rad &&
         a.yaw_rad == b.yaw_rad;
}

void CheckCalibration(const StereoCalibration& c, size_t allowance) {
  for (double v : {c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.baseline_m,
                   c.mount.x_m, c.mount.y_m, c.mount.z_m, c.mount.roll_rad,
                   c.mount.pitch_rad, c.mount.yaw_rad}) {
    PGLOC_FUZZ_CHECK(std::isfinite(v), "non-finite calibration value");
  }
  PGLOC_FUZZ_CHECK(c.fx_px > 0.0 && c.fy_px > 0.0, "fx, fy");
  PGLOC_FUZZ_CHECK(c.baseline_m > 0.0, "baseline");
  PGLOC_FUZZ_CHECK(c.width_px >= 0 && c.height_px >= 0, "width / height");

  // The writer's promise: the reader gets the same numbers back.
  const std::string path = fuzz::ScratchDir() + "/roundtrip.yaml";
  const Status written = WriteStereoCalibYaml(path, c);
  PGLOC_FUZZ_CHECK(written.ok(), written.ToString());
  const StatusOr<StereoCalibration> back = ReadStereoCalibYaml(path);
  if (!back.ok()) {
    fuzz::CheckReaderError(back.status(), allowance);
    fuzz::Fail("written calibration not read back: " + back.status().message());
  }
  PGLOC_FUZZ_CHECK(
      back->fx_px == c.fx_px && back->fy_px == c.fy_px &&
          back->cx_px == c.cx_px && back->cy_px == c.cy_px &&
          back->baseline_m == c.baseline_m && back->width_px == c.width_px &&
          back->height_px == c.height_px && SameMount(back->mount, c.mount),
      "calibration changed through WriteStereoCalibYaml");
}

void CheckSequence(const StereoSequence& seq, const std::string& stereo,
                   size_t allowance) {
  PGLOC_FUZZ_CHECK(seq.source == stereo, seq.source);
  if (seq.rectified) {
    CheckCalibration(seq.calibration, allowance);
  } else {  // an OpenCV calib.yaml (K1 / M1): a raw rig
    for (const RawCamera* c : {&seq.left_raw, &seq.right_raw}) {
      PGLOC_FUZZ_CHECK(c->K.allFinite() && c->K(0, 0) > 0.0 && c->K(1, 1) > 0.0,
                       "raw K");
      PGLOC_FUZZ_CHECK(c->width_px > 0 && c->height_px > 0, "raw size");
    }
    PGLOC_FUZZ_CHECK(seq.right_T_left.matrix().allFinite() &&
                         seq.right_T_left.translation().norm() <= 10.0,
                     "raw right_T_left");
  }
  PGLOC_FUZZ_CHECK(!seq.frames.empty(), "no frames");
  std::set<std::string> names;
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const StereoFrame& f = seq.frames[i];
    PGLOC_FUZZ_CHECK(!f.frame.empty(), "empty frame name");
    PGLOC_FUZZ_CHECK(names.insert(f.frame).second, "duplicated frame");
    PGLOC_FUZZ_CHECK(std::isfinite(f.t_s), "frame time");
    if (i > 0) {
      PGLOC_FUZZ_CHECK(f.t_s > seq.frames[i - 1].t_s, "frame time order");
    }
    PGLOC_FUZZ_CHECK(f.left_path == stereo + "/left/" + f.frame + ".png",
                     f.left_path);
    PGLOC_FUZZ_CHECK(f.right_path == stereo + "/right/" + f.frame + ".png",
                     f.right_path);
    std::error_code ec;
    PGLOC_FUZZ_CHECK(fs::is_regular_file(f.left_path, ec), f.left_path);
    PGLOC_FUZZ_CHECK(fs::is_regular_file(f.right_path, ec), f.right_path);
  }
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  if (size == 0) return 0;
  const unsigned mask = data[0];
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1,
                              size - 1);
  const std::vector<std::string_view> parts =
      pgloc::fuzz::Split(rest, '\x1e', 2);

  const std::string drive = pgloc::fuzz::ScratchDir() + "/drive";
  const std::string stereo = drive + "/stereo";
  static bool made = false;
  if (!made) {
    fs::create_directories(stereo + "/left");
    fs::create_directories(stereo + "/right");
    for (const char* f : pgloc::kLeft) {
      pgloc::fuzz::WriteFile(stereo + "/left/" + f + ".png", "");
    }
    for (const char* f : pgloc::kRight) {
      pgloc::fuzz::WriteFile(stereo + "/right/" + f + ".png", "");
    }
    made = true;
  }
  const std::string calib = stereo + "/calib.yaml";
  const std::string times = stereo + "/times.csv";
  // Messages may name an image path built from a frame name of the file.
  const size_t allowance = 4 * (calib.size() + times.size());
  if ((mask & 2u) == 0) {
    pgloc::fuzz::WriteFile(calib, parts[0]);
  } else {
    pgloc::fuzz::RemoveFile(calib);
  }
  if ((mask & 4u) == 0) {
    pgloc::fuzz::WriteFile(times, parts.size() > 1 ? parts[1] : "");
  } else {
    pgloc::fuzz::RemoveFile(times);
  }

  if ((mask & 1u) != 0) {
    const pgloc::StatusOr<pgloc::StereoCalibration> c =
        pgloc::ReadStereoCalibYaml(calib);
    if (c.ok()) {
      PGLOC_FUZZ_CHECK((mask & 2u) == 0, "read a missing calib.yaml");
      pgloc::CheckCalibration(*c, allowance);
    } else {
      pgloc::fuzz::CheckReaderError(c.status(), allowance);
    }
    return 0;
  }
  const pgloc::StatusOr<pgloc::StereoSequence> seq =
      pgloc::ReadPglocStereo(drive);
  if (seq.ok()) {
    PGLOC_FUZZ_CHECK((mask & 6u) == 0, "read a sequence with a file left out");
    pgloc::CheckSequence(*seq, stereo, allowance);
  } else {
    pgloc::fuzz::CheckReaderError(seq.status(), allowance);
  }
  return 0;
}
