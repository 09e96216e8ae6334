// libFuzzer target for the vo.csv reader of lib/io/drive/pgloc_reader
// (ReadVoCsv). One input is one vo.csv, written to a per-process scratch
// folder:
//
//   byte 0   bit 0: BadRowPolicy skip (max_listed 3), else stop at the
//            first bad row
//   rest     the contents of vo.csv
//
// Motions it accepts must keep the promises of pgloc_reader.h: finite
// values, t0 strictly increasing, t1 > t0, |dx|, |dy| <= 1 km,
// |dyaw| <= 2 pi, inliers a count (or -1 when not given); skipped rows are
// counted and listed with a readable message; an error must be a readable
// data / not-found / I/O error.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_util.h"
#include "io/drive/pgloc_reader.h"

namespace pgloc {
namespace {

void CheckVo(const Drive& d, const BadRowPolicy& policy, size_t allowance) {
  PGLOC_FUZZ_CHECK(!d.vo.empty(), "accepted a vo.csv without motions");
  for (size_t i = 0; i < d.vo.size(); ++i) {
    const VoMotion& m = d.vo[i];
    PGLOC_FUZZ_CHECK(std::isfinite(m.t0_s) && std::isfinite(m.t1_s) &&
                         std::isfinite(m.dx_m) && std::isfinite(m.dy_m) &&
                         std::isfinite(m.dyaw_rad),
                     "non-finite motion");
    PGLOC_FUZZ_CHECK(m.t1_s > m.t0_s, "t1 <= t0");
    PGLOC_FUZZ_CHECK(std::fabs(m.dx_m) <= 1e3 && std::fabs(m.dy_m) <= 1e3,
                     "motion over 1 km");
    PGLOC_FUZZ_CHECK(std::fabs(m.dyaw_rad) <= 2.0 * M_PI, "dyaw");
    PGLOC_FUZZ_CHECK(m.inliers >= -1, "inliers");
    if (i > 0) PGLOC_FUZZ_CHECK(m.t0_s > d.vo[i - 1].t0_s, "t0 order");
  }
  if (!policy.skip) {
    PGLOC_FUZZ_CHECK(d.skipped.count == 0, "skipped rows without skip");
  }
  PGLOC_FUZZ_CHECK(
      d.skipped.count >= 0 &&
          d.skipped.listed.size() ==
              static_cast<size_t>(std::min(d.skipped.count, policy.max_listed)),
      "skipped rows listed");
  for (const std::string& row : d.skipped.listed) {
    fuzz::CheckText(row, allowance, "skipped row");
  }
  PGLOC_FUZZ_CHECK(d.notes.size() == (d.skipped.count > 0 ? 1u : 0u),
                   "one note for the skipped rows");
  for (const std::string& note : d.notes) {
    fuzz::CheckText(note, allowance, "note");
  }
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string_view csv(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string path = pgloc::fuzz::ScratchDir() + "/vo.csv";
  pgloc::fuzz::WriteFile(path, csv);
  const size_t allowance = 2 * path.size();

  pgloc::BadRowPolicy policy;
  policy.skip = (data[0] & 1u) != 0;
  policy.max_listed = 3;
  pgloc::Drive drive;
  drive.vo.resize(2);  // replaced, not appended to
  const pgloc::Status status = pgloc::ReadVoCsv(path, policy, &drive);
  if (status.ok()) {
    pgloc::CheckVo(drive, policy, allowance);
  } else {
    pgloc::fuzz::CheckReaderError(status, allowance);
    PGLOC_FUZZ_CHECK(status.message().rfind(path, 0) == 0,
                     "error does not start with the file: " + status.message());
  }
  return 0;
}
