#include "io/gnss/nmea_reader.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string_view>
#include <utility>

#include "io/gnss/receiver_quirks.h"
#include "io/text/csv_table.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

constexpr double kKnotToMps = 1852.0 / 3600.0;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::string Plural(int n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

// One checksum-valid sentence split into fields (fields[0] = address).
class Sentence {
 public:
  Sentence(const std::string& path, int line, std::string type,
           std::vector<std::string> fields)
      : path_(path),
        line_(line),
        type_(std::move(type)),
        fields_(std::move(fields)) {}

  const std::string& type() const { return type_; }
  int line() const { return line_; }
  std::string_view Field(size_t i) const {
    return i < fields_.size() ? std::string_view(fields_[i])
                              : std::string_view();
  }
  bool Empty(size_t i) const { return Field(i).empty(); }

  Status Error(const std::string& field, const std::string& reason) const {
    return DataError(FormatLocation(path_, line_, type_ + " " + field, reason));
  }

  // Optional number: nullopt if the field is empty or absent.
  Status Number(size_t i, const std::string& name,
                std::optional<double>* out) const {
    out->reset();
    if (Empty(i)) return Status::Ok();
    double v = 0.0;
    std::string reason;
    if (!ParseFiniteDouble(Field(i), &v, &reason)) return Error(name, reason);
    *out = v;
    return Status::Ok();
  }

  // UTC time of day "hhmmss[.sss]" in seconds; nullopt if empty.
  Status TimeOfDay(size_t i, std::optional<double>* out) const {
    out->reset();
    const std::string_view s = Field(i);
    if (s.empty()) return Status::Ok();
    bool ok = s.size() >= 6;
    for (size_t k = 0; ok && k < 6; ++k) ok = s[k] >= '0' && s[k] <= '9';
    double seconds = 0.0;
    std::string reason;
    if (ok) {
      ok = ParseFiniteDouble(s.substr(4), &seconds, &reason) &&
           s.substr(4).find_first_of("eE+-") == std::string_view::npos;
    }
    const int h = ok ? (s[0] - '0') * 10 + (s[1] - '0') : 0;
    const int m = ok ? (s[2] - '0') * 10 + (s[3] - '0') : 0;
    if (!ok || h > 23 || m > 59 || seconds >= 61.0) {
      return Error("time", "not a UTC time hhmmss.ss: " + QuoteForMessage(s));
    }
    *out = h * 3600.0 + m * 60.0 + seconds;
    return Status::Ok();
  }

  // Latitude or longitude "(d)ddmm.mmmm" + hemisphere; nullopt if empty.
  Status Coordinate(size_t i, bool latitude, std::optional<double>* out) const {
    out->reset();
    const std::string name = latitude ? "latitude" : "longitude";
    const std::string_view s = Field(i);
    const std::string_view hemi = Field(i + 1);
    if (s.empty() && hemi.empty()) return Status::Ok();
    const size_t dot = s.find('.');
    const size_t int_digits = dot == std::string_view::npos ? s.size() : dot;
    const size_t deg_digits = latitude ? 2 : 3;
    bool ok = int_digits >= 3 && int_digits <= deg_digits + 2;
    for (size_t k = 0; ok && k < int_digits; ++k) {
      ok = s[k] >= '0' && s[k] <= '9';
    }
    double minutes = 0.0;
    std::string reason;
    if (ok) {
      const std::string_view min_text = s.substr(int_digits - 2);
      ok = min_text.find_first_of("eE+-") == std::string_view::npos &&
           ParseFiniteDouble(min_text, &minutes, &reason) && minutes < 60.0;
    }
    if (!ok) {
      return Error(
          name, std::string("not a ") +
                    (latitude ? "latitude ddmm.mmmm" : "longitude dddmm.mmmm") +
                    ": " + QuoteForMessage(s));
    }
    double degrees = 0.0;
    for (size_t k = 0; k + 2 < int_digits; ++k) {
      degrees = degrees * 10 + (s[k] - '0');
    }
    double value = degrees + minutes / 60.0;
    const char pos = latitude ? 'N' : 'E';
    const char neg = latitude ? 'S' : 'W';
    if (hemi.size() != 1 || (hemi[0] != pos && hemi[0] != neg)) {
      return Error(name + " hemisphere", std::string("expected '") + pos +
                                             "' or '" + neg + "', got " +
                                             QuoteForMessage(hemi));
    }
    if (hemi[0] == neg) value = -value;
    if (std::fabs(value) > (latitude ? 90.0 : 180.0)) {
      return Error(name, "outside [-" + std::string(latitude ? "90" : "180") +
                             ", " + (latitude ? "90" : "180") +
                             "]: " + QuoteForMessage(s));
    }
    *out = value;
    return Status::Ok();
  }

 private:
  const std::string& path_;
  int line_;
  std::string type_;
  std::vector<std::string> fields_;
};

struct Sigmas {
  std::optional<double> lat, lon, alt;
};

// Everything known about one epoch while its sentences arrive.
struct Pending {
  double tod = 0.0;
  int first_line = 0;
  // GGA
  bool has_gga = false;
  int quality = 0;
  std::optional<double> gga_lat, gga_lon, alt, hdop;
  std::optional<double> gsa_hdop;  // GSA (no time: joins the epoch it follows)
  int num_satellites = -1;
  // RMC
  bool rmc_valid = false;
  std::optional<double> rmc_lat, rmc_lon, speed_kn, course_deg;
  // Date (RMC or ZDA), days since 1970-01-01.
  std::optional<int64_t> day;
  std::optional<Sigmas> gst, gbs;
};

Status ParseDate(const Sentence& s, int64_t year, int month, int day,
                 const std::string& field, std::optional<int64_t>* out) {
  if (!IsValidCivilDate(year, month, day)) {
    return s.Error(field, "invalid date " + std::to_string(year) + "-" +
                              std::to_string(month) + "-" +
                              std::to_string(day));
  }
  *out = DaysFromCivil(year, month, day);
  return Status::Ok();
}

Status ParseSigmas(const Sentence& s, size_t first, Sigmas* out) {
  static const char* kNames[] = {"latitude sigma", "longitude sigma",
                                 "altitude sigma"};
  std::optional<double>* dst[] = {&out->lat, &out->lon, &out->alt};
  for (size_t k = 0; k < 3; ++k) {
    PGLOC_RETURN_IF_ERROR(s.Number(first + k, kNames[k], dst[k]));
    if (dst[k]->has_value()) {
      if (**dst[k] < 0.0) {
        return s.Error(kNames[k], "standard deviation must be >= 0, got " +
                                      QuoteForMessage(s.Field(first + k)));
      }
      if (**dst[k] == 0.0) dst[k]->reset();  // 0 = not estimated
    }
  }
  return Status::Ok();
}

Status ApplyGga(const Sentence& s, Pending* p) {
  PGLOC_RETURN_IF_ERROR(s.Coordinate(2, true, &p->gga_lat));
  PGLOC_RETURN_IF_ERROR(s.Coordinate(4, false, &p->gga_lon));
  int quality = 0;
  std::string reason;
  if (s.Empty(6)) {
    quality = 0;
  } else if (!ParseInt(s.Field(6), &quality, &reason) || quality < 0 ||
             quality > 8) {
    return s.Error("fix quality",
                   "expected 0..8, got " + QuoteForMessage(s.Field(6)));
  }
  p->has_gga = true;
  p->quality = quality;
  if (!s.Empty(7)) {
    int ns = 0;
    if (!ParseInt(s.Field(7), &ns, &reason) || ns < 0) {
      return s.Error("satellites",
                     "expected a count, got " + QuoteForMessage(s.Field(7)));
    }
    p->num_satellites = ns;
  }
  PGLOC_RETURN_IF_ERROR(s.Number(8, "hdop", &p->hdop));
  PGLOC_RETURN_IF_ERROR(s.Number(9, "altitude", &p->alt));
  return Status::Ok();
}

Status ApplyRmc(const Sentence& s, Pending* p) {
  const std::string_view status = s.Field(2);
  const std::string_view mode = s.Field(12);
  p->rmc_valid = status == "A" && mode != "N";
  PGLOC_RETURN_IF_ERROR(s.Coordinate(3, true, &p->rmc_lat));
  PGLOC_RETURN_IF_ERROR(s.Coordinate(5, false, &p->rmc_lon));
  PGLOC_RETURN_IF_ERROR(s.Number(7, "speed", &p->speed_kn));
  PGLOC_RETURN_IF_ERROR(s.Number(8, "course", &p->course_deg));
  const std::string_view date = s.Field(9);
  if (!date.empty()) {
    bool ok = date.size() == 6;
    for (size_t k = 0; ok && k < 6; ++k) ok = date[k] >= '0' && date[k] <= '9';
    if (!ok) {
      return s.Error("date", "not a date ddmmyy: " + QuoteForMessage(date));
    }
    const int d = (date[0] - '0') * 10 + (date[1] - '0');
    const int m = (date[2] - '0') * 10 + (date[3] - '0');
    const int yy = (date[4] - '0') * 10 + (date[5] - '0');
    // Two-digit year: GNSS logs are from 1980 on.
    const int year = yy >= 80 ? 1900 + yy : 2000 + yy;
    PGLOC_RETURN_IF_ERROR(ParseDate(s, year, m, d, "date", &p->day));
  }
  return Status::Ok();
}

Status ApplyZda(const Sentence& s, Pending* p) {
  if (s.Empty(2) || s.Empty(3) || s.Empty(4)) return Status::Ok();
  int d = 0, m = 0, y = 0;
  std::string reason;
  if (!ParseInt(s.Field(2), &d, &reason) ||
      !ParseInt(s.Field(3), &m, &reason) ||
      !ParseInt(s.Field(4), &y, &reason) || y < 1980 || y > 2200) {
    return s.Error("date", "not a day, month, year: " +
                               QuoteForMessage(std::string(s.Field(2)) + "," +
                                               std::string(s.Field(3)) + "," +
                                               std::string(s.Field(4))));
  }
  return ParseDate(s, y, m, d, "date", &p->day);
}

}  // namespace

bool NmeaReadOptions::IsValid(std::string* error) const {
  if (!(sigma_to_expected_error > 0.0) ||
      !std::isfinite(sigma_to_expected_error)) {
    if (error) *error = "sigma_to_expected_error must be finite and > 0";
    return false;
  }
  return bad_rows.IsValid(error);
}

int NmeaChecksum(const std::string& sentence) {
  const size_t star = sentence.rfind('*');
  if (sentence.empty() || sentence[0] != '$' || star == std::string::npos) {
    return -1;
  }
  unsigned char sum = 0;
  for (size_t i = 1; i < star; ++i) {
    sum ^= static_cast<unsigned char>(sentence[i]);
  }
  return sum;
}

Status ReadNmeaEpochs(const std::string& path, const NmeaReadOptions& options,
                      std::vector<NmeaEpoch>* epochs,
                      std::vector<std::string>* notes, SkippedRows* skipped) {
  epochs->clear();
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  PGLOC_RETURN_IF_ERROR(CheckBadRowArgs(options.bad_rows, skipped));
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  BadRowSink sink(options.bad_rows, skipped);

  int no_dollar = 0, bad_checksum = 0, no_checksum = 0, no_time = 0;
  int no_date = 0, no_fix = 0, sentences_used = 0;
  std::map<std::string, int> ignored;
  std::optional<Pending> pending;
  std::optional<int64_t> last_day;
  double last_tod = 0.0;
  std::optional<double> previous_t;
  int previous_line = 0;
  QuirkLog quirks;
  RecentTimes recent;

  auto finish = [&](const Pending& p) -> Status {
    // Date of the epoch.
    std::optional<int64_t> day = p.day;
    if (!day && last_day) {
      day = *last_day + (p.tod < last_tod - 43200.0 ? 1 : 0);
    }
    // The date carries over to later epochs, unless this one is bad.
    auto keep_day = [&]() {
      if (day) {
        last_day = day;
        last_tod = p.tod;
      }
    };
    NmeaEpoch e;
    e.line = p.first_line;
    e.gga_quality = p.has_gga ? p.quality : -1;
    GnssFix& fix = e.fix;
    const bool gga_fix =
        p.has_gga && p.quality > 0 && p.quality < 7 && p.gga_lat && p.gga_lon;
    if (gga_fix) {
      fix.lat_deg = *p.gga_lat;
      fix.lon_deg = *p.gga_lon;
      fix.alt_m = p.alt.value_or(kNaN);
      fix.mode = p.alt ? 3 : 2;
      fix.num_satellites = p.num_satellites;
      e.hdop = p.hdop ? *p.hdop : p.gsa_hdop.value_or(kNaN);
    } else if (p.rmc_valid && p.rmc_lat && p.rmc_lon) {
      fix.lat_deg = *p.rmc_lat;
      fix.lon_deg = *p.rmc_lon;
      fix.mode = 2;
      e.hdop = p.gsa_hdop.value_or(kNaN);
    } else {
      ++no_fix;
      keep_day();
      return Status::Ok();
    }
    if (!day) {
      ++no_date;
      return Status::Ok();
    }
    fix.t_s = static_cast<double>(*day * kSecondsPerDay) + p.tod;
    if (previous_t && fix.t_s <= *previous_t) {
      // Receiver quirks cost this epoch only (io/gnss/receiver_quirks.h).
      if (recent.Contains(fix.t_s)) {
        quirks.Add("duplicated epoch",
                   "epoch with the time of an earlier one dropped",
                   p.first_line);
        return Status::Ok();
      }
      if (*previous_t - fix.t_s <= kMaxQuirkStepBackS) {
        quirks.Add("step back",
                   "epoch stamped up to " + FormatShortest(kMaxQuirkStepBackS) +
                       " s before the previous one dropped",
                   p.first_line);
        return Status::Ok();
      }
      return DataError(FormatLocation(
          path, p.first_line, "time",
          "time goes backwards: epoch at " + FormatFixed(fix.t_s, 3) +
              " s (UNIX) is not after the epoch at line " +
              std::to_string(previous_line)));
    }
    keep_day();
    previous_t = fix.t_s;
    recent.Push(fix.t_s);
    previous_line = p.first_line;
    if (p.rmc_valid) {
      if (p.speed_kn) e.speed_mps = *p.speed_kn * kKnotToMps;
      if (p.course_deg) e.course_deg = *p.course_deg;
    }
    const Sigmas* sig = nullptr;
    if (p.gst && p.gst->lat && p.gst->lon) {
      sig = &*p.gst;
      e.sigma_source = "GST";
    } else if (p.gbs && p.gbs->lat && p.gbs->lon) {
      sig = &*p.gbs;
      e.sigma_source = "GBS";
    }
    // HDOP 0 (some receivers before a fix) or 99.99 (no solution) is no
    // dilution estimate.
    if (!(e.hdop > 0.0 && e.hdop < 99.0)) e.hdop = kNaN;
    fix.hdop = e.hdop;
    if (sig != nullptr) {
      fix.sigma_source = e.sigma_source == "GST" ? "gst" : "gbs";
      const double f = options.sigma_to_expected_error;
      e.sigma_lat_m = *sig->lat;
      e.sigma_lon_m = *sig->lon;
      fix.epx_m = f * *sig->lon;
      fix.epy_m = f * *sig->lat;
      if (sig->alt) {
        e.sigma_alt_m = *sig->alt;
        fix.epv_m = f * *sig->alt;
      }
    }
    epochs->push_back(e);
    return Status::Ok();
  };

  std::string line;
  Status status;
  while (reader.Next(&line, &status)) {
    const int n = reader.line_number();
    const size_t dollar = line.find('$');
    if (dollar == std::string::npos) {
      ++no_dollar;
      continue;
    }
    // Checks the sentence starting at `from`: sets *body_end (the '*' or
    // the end) and returns "" if it can be used, else the checksum problem.
    auto check = [&](size_t from, std::string* out, size_t* body_end,
                     int* counter) -> std::string {
      *out = line.substr(from);
      std::string& c = *out;
      while (!c.empty() && (c.back() == ' ' || c.back() == '\t')) c.pop_back();
      const size_t star = c.rfind('*');
      *body_end = c.size();
      if (star == std::string::npos) {
        if (!options.require_checksum) return "";
        *counter = 1;
        return "sentence without a checksum '*hh'";
      }
      const int hi = star + 1 < c.size() ? HexValue(c[star + 1]) : -1;
      const int lo = star + 2 < c.size() ? HexValue(c[star + 2]) : -1;
      if (hi < 0 || lo < 0 || star + 3 != c.size()) {
        *counter = 2;
        return "malformed checksum " + QuoteForMessage(c.substr(star)) +
               " (expected '*' and two hex digits at the end)";
      }
      const int computed = NmeaChecksum(c);
      if (computed != hi * 16 + lo) {
        static const char kHex[] = "0123456789ABCDEF";
        *counter = 2;
        return "checksum mismatch: sentence says " +
               QuoteForMessage(c.substr(star)) + ", its bytes give '*" +
               kHex[computed >> 4] + kHex[computed & 0xf] + "'";
      }
      *body_end = star;
      return "";
    };
    // Sentences failing the checksum are dropped under either policy and
    // recorded in the skipped-rows report. Binary frames (UBX, RTCM) glued
    // before a sentence may hold a '$' byte: then the sentence at a later
    // '$' of the line is tried too.
    std::string s;
    size_t body_end = 0;
    int counter = 0;
    std::string problem = check(dollar, &s, &body_end, &counter);
    for (size_t next = line.find('$', dollar + 1);
         !problem.empty() && next != std::string::npos;
         next = line.find('$', next + 1)) {
      std::string s2;
      size_t end2 = 0;
      int counter2 = 0;
      if (check(next, &s2, &end2, &counter2).empty()) {
        problem.clear();
        s = std::move(s2);
        body_end = end2;
      }
    }
    if (!problem.empty()) {
      (counter == 1 ? no_checksum : bad_checksum) += 1;
      sink.Record(FormatLocation(path, n, "checksum", problem));
      continue;
    }
    // Fields.
    std::vector<std::string> fields;
    size_t start = 1;
    while (true) {
      const size_t comma = s.find(',', start);
      const size_t stop =
          comma == std::string::npos || comma > body_end ? body_end : comma;
      fields.push_back(s.substr(start, stop - start));
      if (stop == body_end) break;
      start = comma + 1;
    }
    const std::string& address = fields[0];
    bool standard = address.size() == 5;
    for (char c : address) standard = standard && c >= 'A' && c <= 'Z';
    if (!standard || address[0] == 'P') {
      ++ignored[address.empty()     ? std::string("(empty)")
                : address[0] == 'P' ? std::string("P...")
                                    : address];
      continue;
    }
    const std::string type = address.substr(2);
    if (type != "GGA" && type != "RMC" && type != "GST" && type != "GBS" &&
        type != "ZDA" && type != "GSA") {
      ++ignored[type];
      continue;
    }
    const Sentence sentence(path, n, type, std::move(fields));
    if (type == "GSA") {
      // No time of its own: the DOPs of the epoch being read.
      std::optional<double> hdop;
      const Status parsed = sentence.Number(16, "hdop", &hdop);
      if (!parsed.ok()) {
        PGLOC_RETURN_IF_ERROR(sink.Reject(parsed));
        continue;
      }
      if (pending && hdop) pending->gsa_hdop = *hdop;
      ++sentences_used;
      continue;
    }
    std::optional<double> tod;
    const Status time_status = sentence.TimeOfDay(1, &tod);
    if (!time_status.ok()) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(time_status));
      continue;
    }
    if (!tod) {
      ++no_time;
      continue;
    }
    if (pending && std::fabs(*tod - pending->tod) > 1e-6) {
      const Status done = finish(*pending);
      pending.reset();
      if (!done.ok()) PGLOC_RETURN_IF_ERROR(sink.Reject(done));
    }
    // The sentence goes into a copy of the epoch, so that a bad one (skipped)
    // leaves the epoch as it was.
    Pending next;
    if (pending) {
      next = *pending;
    } else {
      next.tod = *tod;
      next.first_line = n;
    }
    Status applied;
    if (type == "GGA") {
      applied = ApplyGga(sentence, &next);
    } else if (type == "RMC") {
      applied = ApplyRmc(sentence, &next);
    } else if (type == "ZDA") {
      applied = ApplyZda(sentence, &next);
    } else {  // GST, GBS
      Sigmas sig;
      applied = ParseSigmas(sentence, type == "GST" ? 6 : 2, &sig);
      (type == "GST" ? next.gst : next.gbs) = sig;
    }
    if (!applied.ok()) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(applied));
      continue;
    }
    pending = std::move(next);
    ++sentences_used;
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (pending) {
    const Status done = finish(*pending);
    if (!done.ok()) PGLOC_RETURN_IF_ERROR(sink.Reject(done));
  }
  // Bad sentences and epochs skipped under bad_rows=skip (the checksum
  // failures are counted in their own notes).
  const int rejected = sink.count() - bad_checksum - no_checksum;

  if (epochs->empty()) {
    return DataError(FormatLocation(
        path, 0, "",
        "no fix in the NMEA log (" +
            Plural(sentences_used, "GGA/RMC/GST/GBS/ZDA sentence") + " used, " +
            std::to_string(no_fix) +
            " epochs without a valid "
            "position, " +
            std::to_string(no_date) + " before the first date, " +
            std::to_string(bad_checksum) + " bad checksums" +
            (rejected > 0 ? ", " + std::to_string(rejected) +
                                " bad sentences or epochs skipped"
                          : std::string()) +
            ")"));
  }
  if (notes != nullptr) {
    int with_sigma = 0;
    for (const NmeaEpoch& e : *epochs)
      with_sigma += e.sigma_source.empty() ? 0 : 1;
    notes->push_back(path + ": " +
                     Plural(static_cast<int>(epochs->size()), "NMEA epoch") +
                     " with a fix, " + std::to_string(with_sigma) +
                     " with GST/GBS errors (epx = " +
                     FormatShortest(options.sigma_to_expected_error) +
                     " * sigma); t = UNIX seconds (UTC)");
    quirks.AppendNotes(path, notes);
    if (rejected > 0) notes->push_back(SkippedRowsNote(path, rejected));
    if (bad_checksum > 0) {
      notes->push_back(path + ": skipped " + Plural(bad_checksum, "sentence") +
                       " with a bad checksum");
    }
    if (no_checksum > 0) {
      notes->push_back(path + ": skipped " + Plural(no_checksum, "sentence") +
                       " without a checksum");
    }
    if (no_dollar > 0) {
      notes->push_back(path + ": skipped " + Plural(no_dollar, "line") +
                       " without '$' (comments, AIS, blank)");
    }
    if (no_time > 0) {
      notes->push_back(path + ": skipped " + Plural(no_time, "sentence") +
                       " without a UTC time");
    }
    if (no_fix > 0) {
      notes->push_back(path + ": " + Plural(no_fix, "epoch") +
                       " without a valid position (GGA quality 0/7/8, RMC "
                       "status V) skipped");
    }
    if (no_date > 0) {
      notes->push_back(path + ": " + Plural(no_date, "epoch") +
                       " before the first RMC/ZDA date skipped");
    }
    if (!ignored.empty()) {
      std::string list;
      for (const auto& [type, count] : ignored) {
        if (!list.empty()) list += ", ";
        list += type + " " + std::to_string(count);
      }
      notes->push_back(path + ": sentences not used: " + list);
    }
  }
  return Status::Ok();
}

Status ReadNmea(const std::string& path, std::vector<GnssFix>* fixes,
                std::vector<std::string>* notes, const BadRowPolicy& bad_rows,
                SkippedRows* skipped) {
  fixes->clear();
  std::vector<NmeaEpoch> epochs;
  NmeaReadOptions options;
  options.bad_rows = bad_rows;
  PGLOC_RETURN_IF_ERROR(ReadNmeaEpochs(path, options, &epochs, notes, skipped));
  fixes->reserve(epochs.size());
  for (const NmeaEpoch& e : epochs) fixes->push_back(e.fix);
  return Status::Ok();
}

}  // namespace pgloc
