// libFuzzer target for lib/io/drive/pgloc_reader (ReadPglocDrive). The reader
// only reads a folder, so one input describes a whole drive folder, written to
// a per-process scratch folder:
//
//   byte 0          which files exist: bit 0 can.csv, 1 gnss.csv, 2 rtk.csv,
//                   3 dataset.yaml, 4 gnss.json (read when gnss.csv is absent)
//   rest            the contents of those five files in that order, separated
//                   by 0x1e (ASCII record separator); missing parts are empty
//
// A drive it accepts must keep every promise of pgloc_reader.h (finite values
// in range, time order, defaults applied, a fix at least); an error must be a
// readable data / not-found / I/O error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_util.h"
#include "geo/utm.h"
#include "io/drive/pgloc_reader.h"

namespace pgloc {
namespace {

constexpr const char* kFiles[] = {"can.csv", "gnss.csv", "rtk.csv",
                                  "dataset.yaml", "gnss.json"};
constexpr size_t kNumFiles = sizeof(kFiles) / sizeof(kFiles[0]);

void CheckDrive(const Drive& d) {
  PGLOC_FUZZ_CHECK(!d.name.empty(), "drive without a name");
  if (d.utm_zone) {
    PGLOC_FUZZ_CHECK(ParseUtmZone(*d.utm_zone).ok(), *d.utm_zone);
  }
  PGLOC_FUZZ_CHECK(!d.can.empty(), "no CAN samples");
  for (size_t i = 0; i < d.can.size(); ++i) {
    const CanSample& s = d.can[i];
    PGLOC_FUZZ_CHECK(std::isfinite(s.t_s) && std::isfinite(s.speed_mps) &&
                         std::isfinite(s.yaw_rate_radps),
                     "non-finite CAN value");
    PGLOC_FUZZ_CHECK(s.speed_mps >= -20.0 && s.speed_mps <= 100.0, "speed");
    PGLOC_FUZZ_CHECK(std::fabs(s.yaw_rate_radps) <= 5.0, "yaw rate");
    if (i > 0) PGLOC_FUZZ_CHECK(s.t_s >= d.can[i - 1].t_s, "CAN time order");
  }
  PGLOC_FUZZ_CHECK(!d.gnss.empty(), "no GNSS fix");
  for (size_t i = 0; i < d.gnss.size(); ++i) {
    const GnssFix& f = d.gnss[i];
    PGLOC_FUZZ_CHECK(std::isfinite(f.t_s), "fix time");
    PGLOC_FUZZ_CHECK(std::fabs(f.lat_deg) <= 90.0, "fix latitude");
    PGLOC_FUZZ_CHECK(std::fabs(f.lon_deg) <= 180.0, "fix longitude");
    PGLOC_FUZZ_CHECK(std::isfinite(f.epx_m) && f.epx_m > 0.0, "epx");
    PGLOC_FUZZ_CHECK(std::isfinite(f.epy_m) && f.epy_m > 0.0, "epy");
    PGLOC_FUZZ_CHECK(std::isnan(f.epv_m) || f.epv_m > 0.0, "epv");
    PGLOC_FUZZ_CHECK(std::isnan(f.alt_m) || std::isfinite(f.alt_m), "alt");
    PGLOC_FUZZ_CHECK(f.mode == 2 || f.mode == 3, "mode of a fix");
    // Strictly increasing: gnss.csv refuses duplicates, gnss.json merges.
    if (i > 0) PGLOC_FUZZ_CHECK(f.t_s > d.gnss[i - 1].t_s, "fix time order");
  }
  for (size_t i = 0; i < d.truth.size(); ++i) {
    const TruthSample& s = d.truth[i];
    PGLOC_FUZZ_CHECK(std::isfinite(s.t_s), "truth time");
    PGLOC_FUZZ_CHECK(std::fabs(s.lat_deg) <= 90.0, "truth latitude");
    PGLOC_FUZZ_CHECK(std::fabs(s.lon_deg) <= 180.0, "truth longitude");
    if (i > 0) {
      PGLOC_FUZZ_CHECK(s.t_s >= d.truth[i - 1].t_s, "truth time order");
    }
  }
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using pgloc::kFiles;
  using pgloc::kNumFiles;
  if (size == 0) return 0;
  const unsigned mask = data[0];
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1,
                              size - 1);
  const std::vector<std::string_view> parts =
      pgloc::fuzz::Split(rest, '\x1e', kNumFiles);

  const std::string folder = pgloc::fuzz::ScratchDir() + "/drive";
  static bool made = false;
  if (!made) {
    std::filesystem::create_directories(folder);
    made = true;
  }
  size_t allowance = 0;
  for (size_t i = 0; i < kNumFiles; ++i) {
    const std::string path = folder + "/" + kFiles[i];
    allowance += 2 * path.size();
    if (mask & (1u << i)) {
      pgloc::fuzz::WriteFile(path, i < parts.size() ? parts[i] : "");
    } else {
      pgloc::fuzz::RemoveFile(path);
    }
  }

  pgloc::PglocReadOptions options;
  options.default_epx_m = 4.0;
  options.default_epy_m = 6.0;
  pgloc::StatusOr<pgloc::Drive> drive = pgloc::ReadPglocDrive(folder, options);
  if (drive.ok()) {
    pgloc::CheckDrive(*drive);
  } else {
    pgloc::fuzz::CheckReaderError(drive.status(), allowance);
  }
  return 0;
}
