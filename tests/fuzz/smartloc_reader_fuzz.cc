// libFuzzer target for lib/io/gnss/smartloc_reader. One input describes a
// smartLoc folder, written to a per-process scratch folder:
//
//   byte 0   bit 0: write fuzz_GT.txt; bit 1: read through
//            ReadSmartLocFolder (else ReadSmartLoc on the two paths)
//   rest     fuzz_Input.txt, then 0x1e (ASCII record separator), then
//            fuzz_GT.txt
//
// An accepted drive must keep the promises of smartloc_reader.h: CAN samples
// and pseudorange epochs in time order (epochs strictly, equal stamps are one
// epoch), positive finite ranges, known systems, truth on the Earth; errors
// must be readable data / not-found / I/O errors.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_util.h"
#include "io/gnss/smartloc_reader.h"

namespace pgloc {
namespace {

void CheckDrive(const Drive& d) {
  PGLOC_FUZZ_CHECK(d.gnss.empty(), "smartLoc has no receiver fixes");
  PGLOC_FUZZ_CHECK(!d.can.empty() || !d.pseudoranges.empty(),
                   "accepted a file without records");
  for (size_t i = 0; i < d.can.size(); ++i) {
    const CanSample& s = d.can[i];
    PGLOC_FUZZ_CHECK(std::isfinite(s.t_s) && std::isfinite(s.speed_mps) &&
                         std::isfinite(s.yaw_rate_radps),
                     "non-finite odom3 value");
    PGLOC_FUZZ_CHECK(s.speed_mps >= -20.0 && s.speed_mps <= 100.0, "speed");
    PGLOC_FUZZ_CHECK(std::fabs(s.yaw_rate_radps) <= 5.0, "turn rate");
    if (i > 0) PGLOC_FUZZ_CHECK(s.t_s >= d.can[i - 1].t_s, "odom3 order");
  }
  for (size_t i = 0; i < d.pseudoranges.size(); ++i) {
    const PseudorangeEpoch& e = d.pseudoranges[i];
    PGLOC_FUZZ_CHECK(std::isfinite(e.t_s), "epoch time");
    PGLOC_FUZZ_CHECK(!e.ranges.empty(), "empty epoch");
    if (i > 0) {
      PGLOC_FUZZ_CHECK(e.t_s > d.pseudoranges[i - 1].t_s, "epoch order");
    }
    for (const Pseudorange& r : e.ranges) {
      PGLOC_FUZZ_CHECK(std::isfinite(r.range_m) && r.range_m > 0.0, "range");
      PGLOC_FUZZ_CHECK(std::isfinite(r.variance_m2) && r.variance_m2 >= 0.0,
                       "variance");
      for (double x : r.sat_ecef_m) {
        PGLOC_FUZZ_CHECK(std::isfinite(x), "satellite position");
      }
      PGLOC_FUZZ_CHECK(r.system == 1 || r.system == 2 || r.system == 4 ||
                           r.system == 8 || r.system == 16 || r.system == 32,
                       "system");
      PGLOC_FUZZ_CHECK(std::isfinite(r.elevation_deg) &&
                           std::isfinite(r.cn0_dbhz),
                       "elevation / cn0");
    }
  }
  for (size_t i = 0; i < d.truth.size(); ++i) {
    const TruthSample& s = d.truth[i];
    PGLOC_FUZZ_CHECK(std::isfinite(s.t_s), "truth time");
    PGLOC_FUZZ_CHECK(std::fabs(s.lat_deg) <= 90.0, "truth latitude");
    PGLOC_FUZZ_CHECK(std::fabs(s.lon_deg) <= 180.0, "truth longitude");
    PGLOC_FUZZ_CHECK(std::isfinite(s.alt_m), "truth altitude");
    if (i > 0) PGLOC_FUZZ_CHECK(s.t_s >= d.truth[i - 1].t_s, "truth order");
  }
  for (const std::string& note : d.notes) {
    fuzz::CheckText(note, 4 * d.source.size() + 200, "note");
  }
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const unsigned mask = data[0];
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1,
                              size - 1);
  const std::vector<std::string_view> parts =
      pgloc::fuzz::Split(rest, '\x1e', 2);

  const std::string folder = pgloc::fuzz::ScratchDir() + "/smartloc";
  static bool made = false;
  if (!made) {
    std::filesystem::create_directories(folder);
    made = true;
  }
  const std::string input = folder + "/fuzz_Input.txt";
  const std::string gt = folder + "/fuzz_GT.txt";
  pgloc::fuzz::WriteFile(input, parts[0]);
  const bool with_gt = (mask & 1u) != 0;
  if (with_gt) {
    pgloc::fuzz::WriteFile(gt, parts.size() > 1 ? parts[1] : "");
  } else {
    pgloc::fuzz::RemoveFile(gt);
  }

  const pgloc::StatusOr<pgloc::Drive> drive =
      (mask & 2u) != 0 ? pgloc::ReadSmartLocFolder(folder, "")
                       : pgloc::ReadSmartLoc(input, with_gt ? gt : "");
  if (drive.ok()) {
    pgloc::CheckDrive(*drive);
    if (!with_gt) {
      PGLOC_FUZZ_CHECK(drive->truth.empty(), "truth without a GT file");
    }
  } else {
    pgloc::fuzz::CheckReaderError(drive.status(),
                                  4 * (input.size() + gt.size()));
  }
  return 0;
}
