// libFuzzer target for lib/io/drive/euroc_reader (ReadEurocStereo and
// ReadEurocCameraYaml). One input describes an EuRoC mav0/ folder, written
// to a per-process scratch folder <scratch>/euroc/mav0/:
//
//   byte 0   bit 0: read through the dataset root (else mav0/ itself);
//            bit 1: only ReadEurocCameraYaml of cam0/sensor.yaml;
//            bits 2-5: leave out cam0/sensor.yaml, cam1/sensor.yaml,
//            cam0/data.csv, cam1/data.csv (NotFoundError expected)
//   rest     cam0/sensor.yaml, cam1/sensor.yaml, cam0/data.csv and
//            cam1/data.csv in that order, separated by 0x1e (ASCII record
//            separator); missing parts are empty
//
// Both cam*/data/ folders hold the images of kImages (empty files: the
// reader only checks that they exist), so data.csv rows naming them get
// through to the stereo pairing.
//
// An accepted camera or sequence must keep the promises of euroc_reader.h
// (an exact isometry body_T_camera, positive resolution and focal lengths,
// 4 or 5 finite distortion coefficients, frames in time order with existing
// images); an error must be a readable data / not-found / I/O error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "fuzz_util.h"
#include "io/drive/euroc_reader.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFiles[] = {"cam0/sensor.yaml", "cam1/sensor.yaml",
                                  "cam0/data.csv", "cam1/data.csv"};
constexpr size_t kNumFiles = sizeof(kFiles) / sizeof(kFiles[0]);
constexpr const char* kImages[] = {"0.png",
                                   "1.png",
                                   "2.png",
                                   "a.png",
                                   ".png",
                                   "a.b.png",
                                   "x",
                                   "1403715273262142976.png",
                                   "1403715273312143104.png"};

bool IsIsometry(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  const double error =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return error < 1e-9 && std::fabs(r.determinant() - 1.0) < 1e-9 &&
         t.translation().allFinite() &&
         t.matrix().row(3) == Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0);
}

void CheckCamera(const RawCamera& cam) {
  PGLOC_FUZZ_CHECK(cam.width_px > 0 && cam.height_px > 0, "resolution");
  PGLOC_FUZZ_CHECK(cam.K.allFinite(), "K not finite");
  PGLOC_FUZZ_CHECK(cam.K(0, 0) > 0.0 && cam.K(1, 1) > 0.0, "fu, fv");
  PGLOC_FUZZ_CHECK(cam.K(0, 1) == 0.0 && cam.K(1, 0) == 0.0 &&
                       cam.K(2, 0) == 0.0 && cam.K(2, 1) == 0.0 &&
                       cam.K(2, 2) == 1.0,
                   "K layout");
  PGLOC_FUZZ_CHECK(cam.distortion.size() == 4 || cam.distortion.size() == 5,
                   "distortion count");
  for (double d : cam.distortion) {
    PGLOC_FUZZ_CHECK(std::isfinite(d), "distortion not finite");
  }
  PGLOC_FUZZ_CHECK(IsIsometry(cam.body_T_camera), "body_T_camera");
}

void CheckSequence(const StereoSequence& seq, const std::string& mav0,
                   size_t allowance, const std::vector<std::string>& notes) {
  PGLOC_FUZZ_CHECK(!seq.rectified, "EuRoC images are raw");
  PGLOC_FUZZ_CHECK(seq.source == mav0, "source " + seq.source);
  CheckCamera(seq.left_raw);
  CheckCamera(seq.right_raw);
  PGLOC_FUZZ_CHECK(seq.right_T_left.matrix().allFinite(), "right_T_left");
  PGLOC_FUZZ_CHECK(!seq.frames.empty(), "no frames");
  const std::string left_prefix = mav0 + "/cam0/data/";
  const std::string right_prefix = mav0 + "/cam1/data/";
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const StereoFrame& f = seq.frames[i];
    PGLOC_FUZZ_CHECK(!f.frame.empty(), "empty frame name");
    PGLOC_FUZZ_CHECK(std::isfinite(f.t_s) && f.t_s >= 0.0, "frame time");
    if (i > 0) {
      PGLOC_FUZZ_CHECK(f.t_s >= seq.frames[i - 1].t_s, "frame time order");
    }
    PGLOC_FUZZ_CHECK(f.left_path.rfind(left_prefix, 0) == 0, f.left_path);
    PGLOC_FUZZ_CHECK(f.right_path.rfind(right_prefix, 0) == 0, f.right_path);
    std::error_code ec;
    PGLOC_FUZZ_CHECK(fs::is_regular_file(f.left_path, ec), f.left_path);
    PGLOC_FUZZ_CHECK(fs::is_regular_file(f.right_path, ec), f.right_path);
  }
  PGLOC_FUZZ_CHECK(notes.size() <= 2, "more than one note per camera");
  for (const std::string& note : notes) {
    fuzz::CheckText(note, allowance, "note");
  }
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  using pgloc::kFiles;
  using pgloc::kNumFiles;
  if (size == 0) return 0;
  const unsigned mask = data[0];
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1,
                              size - 1);
  const std::vector<std::string_view> parts =
      pgloc::fuzz::Split(rest, '\x1e', kNumFiles);

  const std::string root = pgloc::fuzz::ScratchDir() + "/euroc";
  const std::string mav0 = root + "/mav0";
  static bool made = false;
  if (!made) {
    for (const char* cam : {"cam0", "cam1"}) {
      const std::string dir = mav0 + "/" + cam + "/data";
      fs::create_directories(dir);
      for (const char* image : pgloc::kImages) {
        pgloc::fuzz::WriteFile(dir + "/" + image, "");
      }
    }
    made = true;
  }
  size_t allowance = 0;
  for (size_t i = 0; i < kNumFiles; ++i) {
    const std::string path = mav0 + "/" + kFiles[i];
    allowance += 2 * path.size();
    if ((mask & (4u << i)) == 0) {
      pgloc::fuzz::WriteFile(path, i < parts.size() ? parts[i] : "");
    } else {
      pgloc::fuzz::RemoveFile(path);
    }
  }

  if ((mask & 2u) != 0) {
    const pgloc::StatusOr<pgloc::RawCamera> cam =
        pgloc::ReadEurocCameraYaml(mav0 + "/cam0/sensor.yaml");
    if (cam.ok()) {
      pgloc::CheckCamera(*cam);
    } else {
      pgloc::fuzz::CheckReaderError(cam.status(), allowance);
    }
    return 0;
  }
  std::vector<std::string> notes;
  const pgloc::StatusOr<pgloc::StereoSequence> seq =
      pgloc::ReadEurocStereo((mask & 1u) != 0 ? root : mav0, &notes);
  if (seq.ok()) {
    PGLOC_FUZZ_CHECK((mask & 0x3cu) == 0,
                     "read a sequence with a file left out");
    pgloc::CheckSequence(*seq, mav0, allowance, notes);
  } else {
    pgloc::fuzz::CheckReaderError(seq.status(), allowance);
  }
  return 0;
}
