// libFuzzer target for lib/io/gnss/gpsd_reader: ReadGpsdJson on the input
// written as a `gpspipe -w` log (the reader only reads files), and
// ParseIso8601Utc on the raw input checked against glibc's timegm().
//
// Accepted fixes must keep the header's promises: strictly increasing finite
// times (equal times are merged), |lat| <= 90, |lon| <= 180, mode 2 or 3,
// epx/epy/epv NaN or > 0; errors must be readable data errors.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <ctime>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_util.h"
#include "io/gnss/gpsd_reader.h"

namespace pgloc {
namespace {

void FuzzIso8601(const std::string& text) {
  double t = 0.0;
  std::string reason;
  if (!ParseIso8601Utc(text, &t, &reason)) {
    fuzz::CheckText(reason, 0, "ParseIso8601Utc reason");
    return;
  }
  PGLOC_FUZZ_CHECK(std::isfinite(t), text);
  // Accepted means "YYYY-MM-DDTHH:MM:SS[.f]Z" with a valid date: compare the
  // whole seconds with timegm (proleptic Gregorian, no leap seconds either).
  PGLOC_FUZZ_CHECK(text.size() >= 20, text);
  std::tm tm{};
  tm.tm_year = std::stoi(text.substr(0, 4)) - 1900;
  tm.tm_mon = std::stoi(text.substr(5, 2)) - 1;
  tm.tm_mday = std::stoi(text.substr(8, 2));
  tm.tm_hour = std::stoi(text.substr(11, 2));
  tm.tm_min = std::stoi(text.substr(14, 2));
  tm.tm_sec = std::stoi(text.substr(17, 2));
  const double expected = static_cast<double>(::timegm(&tm));
  const double fraction = t - expected;
  // (A fraction of .999... may round up to the next second.)
  PGLOC_FUZZ_CHECK(fraction >= 0.0 && fraction <= 1.0,
                   text + " -> " + std::to_string(t) + ", timegm " +
                       std::to_string(expected));
}

void CheckFixes(const std::vector<GnssFix>& fixes) {
  PGLOC_FUZZ_CHECK(!fixes.empty(), "ok without a fix");
  for (size_t i = 0; i < fixes.size(); ++i) {
    const GnssFix& f = fixes[i];
    PGLOC_FUZZ_CHECK(std::isfinite(f.t_s), "time");
    PGLOC_FUZZ_CHECK(std::fabs(f.lat_deg) <= 90.0, "latitude");
    PGLOC_FUZZ_CHECK(std::fabs(f.lon_deg) <= 180.0, "longitude");
    PGLOC_FUZZ_CHECK(f.mode == 2 || f.mode == 3, "mode");
    PGLOC_FUZZ_CHECK(std::isnan(f.alt_m) || std::isfinite(f.alt_m), "alt");
    for (double e : {f.epx_m, f.epy_m, f.epv_m}) {
      PGLOC_FUZZ_CHECK(std::isnan(e) || (std::isfinite(e) && e > 0.0),
                       "expected error");
    }
    if (i > 0) PGLOC_FUZZ_CHECK(f.t_s > fixes[i - 1].t_s, "time order");
  }
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size <= 64) pgloc::FuzzIso8601(bytes);

  const std::string path = pgloc::fuzz::ScratchDir() + "/gnss.json";
  pgloc::fuzz::WriteFile(path, bytes);
  std::vector<pgloc::GnssFix> fixes(3);  // must be replaced, not appended to
  std::vector<std::string> notes;
  const pgloc::Status status = pgloc::ReadGpsdJson(path, &fixes, &notes);
  if (status.ok()) {
    pgloc::CheckFixes(fixes);
    for (const std::string& note : notes) {
      pgloc::fuzz::CheckText(note, 2 * path.size(), "note");
    }
  } else {
    pgloc::fuzz::CheckReaderError(status, 2 * path.size());
  }
  return 0;
}
