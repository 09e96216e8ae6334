#include "io/gnss/gpsd_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <utility>

#include "io/gnss/receiver_quirks.h"
#include "io/text/csv_table.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

// ---------------------------------------------------------------------------
// One JSON object per line, parsed by nlohmann-json's SAX interface: the
// top-level members are kept as string / number / bool / null, nested arrays
// and objects are validated and skipped (their members are of no use here).
// nlohmann's parse errors are turned into "malformed JSON at byte N: what,
// found 'c'" (or "(line ends early)"), byte N being the offending byte.

struct JsonValue {
  enum class Type { kString, kNumber, kBool, kNull, kNested };
  Type type = Type::kNull;
  std::string text;  // kString: decoded string; kNumber: literal
  double number = 0.0;
  bool boolean = false;
};

using JsonObject = std::vector<std::pair<std::string, JsonValue>>;
using Json = nlohmann::json;

constexpr int kMaxJsonDepth = 64;

class TopLevelSax : public nlohmann::json_sax<Json> {
 public:
  explicit TopLevelSax(JsonObject* object) : object_(object) {}

  bool null() override { return Scalar(JsonValue()); }
  bool boolean(bool b) override {
    JsonValue v;
    v.type = JsonValue::Type::kBool;
    v.boolean = b;
    return Scalar(std::move(v));
  }
  bool number_integer(number_integer_t n) override {
    return Number(static_cast<double>(n), std::to_string(n));
  }
  bool number_unsigned(number_unsigned_t n) override {
    return Number(static_cast<double>(n), std::to_string(n));
  }
  bool number_float(number_float_t x, const string_t& text) override {
    return Number(x, text);
  }
  bool string(string_t& text) override {
    JsonValue v;
    v.type = JsonValue::Type::kString;
    v.text = text;
    return Scalar(std::move(v));
  }
  bool binary(binary_t&) override { return Scalar(JsonValue()); }
  bool start_object(std::size_t) override { return Open(); }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override { return Open(); }
  bool end_array() override { return Close(); }
  bool key(string_t& k) override {
    if (depth_ == 1) key_ = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) override {
    position_ = position;
    last_token_ = last_token;
    what_ = ex.what();
    id_ = ex.id;
    return false;
  }

  bool too_deep() const { return too_deep_; }
  std::size_t position() const { return position_; }
  const std::string& last_token() const { return last_token_; }
  const std::string& what() const { return what_; }
  int id() const { return id_; }
  const std::string& key() const { return key_; }

 private:
  bool Open() {
    if (depth_ == 1)
      AddMember(JsonValue{JsonValue::Type::kNested, "", 0, false});
    if (++depth_ > kMaxJsonDepth) {
      too_deep_ = true;
      return false;
    }
    return true;
  }
  bool Close() {
    --depth_;
    return true;
  }
  bool Number(double x, std::string text) {
    JsonValue v;
    v.type = JsonValue::Type::kNumber;
    v.number = x;
    v.text = std::move(text);
    return Scalar(std::move(v));
  }
  bool Scalar(JsonValue v) {
    if (depth_ == 1) AddMember(std::move(v));
    return true;
  }
  void AddMember(JsonValue v) { object_->emplace_back(key_, std::move(v)); }

  JsonObject* object_;
  int depth_ = 0;
  bool too_deep_ = false;
  std::string key_;
  std::size_t position_ = 0;
  std::string last_token_, what_;
  int id_ = 0;
};

// Byte (1-based) of the first '[' or '{' nested deeper than kMaxJsonDepth.
size_t TooDeepByte(std::string_view s) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return i + 1;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return s.size() + 1;
}

// nlohmann's message "... while parsing <context> - <problem>; last read:
// '...'; expected <what>" as pgloc's reason.
std::string ReasonFromNlohmann(const std::string& what) {
  auto has = [&what](const char* text) {
    return what.find(text) != std::string::npos;
  };
  if (has("invalid string: control character")) {
    return "control character in string";
  }
  if (has("invalid string")) return "bad string";
  if (has("invalid number")) return "bad number";
  if (has("; expected end of input")) {
    return "unexpected data after the object";
  }
  if (has("while parsing object key")) {
    return "expected a member name in quotes";
  }
  const size_t expected = what.rfind("; expected ");
  if (expected != std::string::npos && !has("invalid literal")) {
    return "expected " + what.substr(expected + 11);
  }
  if (has("invalid literal") || has("while parsing value")) {
    return "expected a value";
  }
  const size_t dash = what.find(" - ");
  return dash == std::string::npos ? what : what.substr(dash + 3);
}

// Parses `s` as one JSON object; on failure false with *error set (the
// reason of a "file:line:" message) and *column set when the error belongs
// to a member (a number too large for a double).
bool ParseObject(std::string_view s, JsonObject* object, std::string* column,
                 std::string* error) {
  TopLevelSax sax(object);
  const size_t first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos || s[first] != '{') {
    *error = "malformed JSON at byte " +
             std::to_string(first == std::string_view::npos ? s.size() + 1
                                                            : first + 1) +
             ": expected '{'";
    return false;
  }
  if (Json::sax_parse(s.begin(), s.end(), &sax)) return true;
  size_t byte = 0;
  std::string reason;
  if (sax.too_deep()) {
    byte = TooDeepByte(s);
    reason = "nested too deeply";
  } else if (sax.id() == 406) {  // number overflow
    column->assign(NameForMessage(sax.key()));  // a key may hold \u0013
    *error = "not a finite number: " + QuoteForMessage(sax.last_token());
    return false;
  } else {
    reason = ReasonFromNlohmann(sax.what());
    byte = sax.position();
    // A complete token that is out of place is reported at its first byte.
    const std::string& what = sax.what();
    if (what.find("unexpected string literal") != std::string::npos ||
        what.find("unexpected number literal") != std::string::npos) {
      byte = byte + 1 - std::min(byte, sax.last_token().size());
    }
    if (byte == 0) byte = 1;
  }
  *error = "malformed JSON at byte " + std::to_string(byte) + ": " + reason;
  // nlohmann reads a NUL byte as the end of the input: only past the last
  // byte does the line really end early.
  if (byte > s.size()) {
    *error += " (line ends early)";
  } else {
    *error += ", found " + QuoteForMessage(s.substr(byte - 1, 1));
  }
  return false;
}

const JsonValue* Find(const JsonObject& object, std::string_view key) {
  const JsonValue* found = nullptr;
  for (const auto& [k, v] : object) {
    if (k == key) found = &v;  // last one wins, as in most JSON parsers
  }
  return found;
}

// ---------------------------------------------------------------------------
// Time.

bool IsLeap(int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int DaysInMonth(int64_t y, int m) {
  static const int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && IsLeap(y) ? 29 : kDays[m - 1];
}

bool ReadDigits(const std::string& s, size_t* pos, int n, int* value) {
  int v = 0;
  for (int i = 0; i < n; ++i) {
    if (*pos >= s.size() || s[*pos] < '0' || s[*pos] > '9') return false;
    v = v * 10 + (s[*pos] - '0');
    ++*pos;
  }
  *value = v;
  return true;
}

bool ReadChar(const std::string& s, size_t* pos, char c) {
  if (*pos >= s.size() || s[*pos] != c) return false;
  ++*pos;
  return true;
}

}  // namespace

bool ParseIso8601Utc(const std::string& text, double* unix_s,
                     std::string* reason) {
  size_t pos = 0;
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  const bool ok =
      ReadDigits(text, &pos, 4, &year) && ReadChar(text, &pos, '-') &&
      ReadDigits(text, &pos, 2, &month) && ReadChar(text, &pos, '-') &&
      ReadDigits(text, &pos, 2, &day) && ReadChar(text, &pos, 'T') &&
      ReadDigits(text, &pos, 2, &hour) && ReadChar(text, &pos, ':') &&
      ReadDigits(text, &pos, 2, &minute) && ReadChar(text, &pos, ':') &&
      ReadDigits(text, &pos, 2, &second);
  if (!ok) {
    *reason = "not an ISO 8601 UTC time YYYY-MM-DDTHH:MM:SS[.s]Z: " +
              QuoteForMessage(text);
    return false;
  }
  double fraction = 0.0;
  if (pos < text.size() && text[pos] == '.') {
    const size_t start = pos;
    ++pos;
    while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') ++pos;
    if (pos == start + 1) {
      *reason =
          "no digits after the decimal point in time: " + QuoteForMessage(text);
      return false;
    }
    fraction =
        std::strtod(("0" + text.substr(start, pos - start)).c_str(), nullptr);
  }
  if (pos + 1 != text.size() || text[pos] != 'Z') {
    *reason = "time must end in 'Z' (UTC): " + QuoteForMessage(text);
    return false;
  }
  if (month < 1 || month > 12 || day < 1 || day > DaysInMonth(year, month) ||
      hour > 23 || minute > 59 || second > 60) {
    *reason = "invalid date or time of day: " + QuoteForMessage(text);
    return false;
  }
  const int64_t seconds = DaysFromCivil(year, month, day) * 86400 +
                          hour * 3600 + minute * 60 + second;
  *unix_s = static_cast<double>(seconds) + fraction;
  return true;
}

namespace {

// Fields of one TPV (or of one merged epoch); nullopt = not given.
struct Tpv {
  double t_s = 0.0;
  int mode = 0;
  double lat = 0.0;
  double lon = 0.0;
  std::optional<double> alt, epx, epy, epv;
  std::optional<double> hdop;  // from a SKY report of the same epoch
  int line = 0;                // line of the last report merged in
  int zero_errors = 0;         // epx/epy/epv given as 0 (gpsd: no estimate)

  void MergeFrom(const Tpv& later) {
    mode = later.mode;
    lat = later.lat;
    lon = later.lon;
    if (later.alt) alt = later.alt;
    if (later.epx) epx = later.epx;
    if (later.epy) epy = later.epy;
    if (later.epv) epv = later.epv;
    if (later.hdop) hdop = later.hdop;
    line = later.line;
  }

  GnssFix ToFix() const {
    GnssFix fix;
    fix.t_s = t_s;
    fix.lat_deg = lat;
    fix.lon_deg = lon;
    fix.alt_m = alt.value_or(kNaN);
    fix.epx_m = epx.value_or(kNaN);
    fix.epy_m = epy.value_or(kNaN);
    fix.epv_m = epv.value_or(kNaN);
    fix.mode = mode;
    fix.hdop = hdop.value_or(kNaN);
    return fix;
  }
};

class TpvParser {
 public:
  TpvParser(const std::string& path, int line, const JsonObject& object)
      : path_(path), line_(line), object_(object) {}

  Status Error(const std::string& key, const std::string& reason) const {
    return DataError(FormatLocation(path_, line_, key, reason));
  }

  // Optional number member; error if present but not a finite number.
  Status Number(const char* key, std::optional<double>* out) const {
    out->reset();
    const JsonValue* v = Find(object_, key);
    if (v == nullptr || v->type == JsonValue::Type::kNull) return Status::Ok();
    if (v->type != JsonValue::Type::kNumber) {
      return Error(key, "expected a number");
    }
    if (!std::isfinite(v->number)) {
      return Error(key, "not a finite number: " + QuoteForMessage(v->text));
    }
    *out = v->number;
    return Status::Ok();
  }

  // An expected error: > 0, or 0 = no estimate (a receiver quirk: gpsd
  // writes "epy":0.000 where it has none), counted in *zeros.
  Status PositiveError(const char* key, std::optional<double>* out,
                       int* zeros) const {
    PGLOC_RETURN_IF_ERROR(Number(key, out));
    if (out->has_value() && **out == 0.0) {
      out->reset();
      ++*zeros;
      return Status::Ok();
    }
    if (out->has_value() && !(**out > 0.0)) {
      return Error(key, "expected error must be > 0, got " +
                            QuoteForMessage(Find(object_, key)->text));
    }
    return Status::Ok();
  }

 private:
  const std::string& path_;
  int line_;
  const JsonObject& object_;
};

enum class TpvResult { kFix, kNoFix, kNoTime };

Status ParseTpv(const std::string& path, int line, const JsonObject& object,
                Tpv* tpv, TpvResult* result) {
  const TpvParser p(path, line, object);
  tpv->line = line;

  std::optional<double> mode;
  PGLOC_RETURN_IF_ERROR(p.Number("mode", &mode));
  if (mode && (*mode != std::floor(*mode) || *mode < 0 || *mode > 3)) {
    return p.Error("mode", "gpsd mode must be 0, 1, 2 or 3, got " +
                               QuoteForMessage(Find(object, "mode")->text));
  }
  std::optional<double> lat, lon;
  PGLOC_RETURN_IF_ERROR(p.Number("lat", &lat));
  PGLOC_RETURN_IF_ERROR(p.Number("lon", &lon));
  if (!mode || *mode < 2 || !lat || !lon) {
    *result = TpvResult::kNoFix;
    return Status::Ok();
  }
  tpv->mode = static_cast<int>(*mode);
  if (std::fabs(*lat) > 90.0) {
    return p.Error("lat", "latitude outside [-90, 90]: " +
                              QuoteForMessage(Find(object, "lat")->text));
  }
  if (std::fabs(*lon) > 180.0) {
    return p.Error("lon", "longitude outside [-180, 180]: " +
                              QuoteForMessage(Find(object, "lon")->text));
  }
  tpv->lat = *lat;
  tpv->lon = *lon;

  PGLOC_RETURN_IF_ERROR(p.Number("alt", &tpv->alt));
  if (!tpv->alt) PGLOC_RETURN_IF_ERROR(p.Number("altMSL", &tpv->alt));
  if (!tpv->alt) PGLOC_RETURN_IF_ERROR(p.Number("altHAE", &tpv->alt));
  PGLOC_RETURN_IF_ERROR(p.PositiveError("epx", &tpv->epx, &tpv->zero_errors));
  PGLOC_RETURN_IF_ERROR(p.PositiveError("epy", &tpv->epy, &tpv->zero_errors));
  PGLOC_RETURN_IF_ERROR(p.PositiveError("epv", &tpv->epv, &tpv->zero_errors));

  const JsonValue* time = Find(object, "time");
  if (time == nullptr || time->type == JsonValue::Type::kNull) {
    *result = TpvResult::kNoTime;
    return Status::Ok();
  }
  if (time->type == JsonValue::Type::kNumber) {
    if (!std::isfinite(time->number)) {
      return p.Error("time",
                     "not a finite number: " + QuoteForMessage(time->text));
    }
    tpv->t_s = time->number;  // gpsd protocol < 3.10: UNIX seconds
  } else if (time->type == JsonValue::Type::kString) {
    std::string reason;
    if (!ParseIso8601Utc(time->text, &tpv->t_s, &reason)) {
      return p.Error("time", reason);
    }
  } else {
    return p.Error("time", "expected an ISO 8601 string");
  }
  *result = TpvResult::kFix;
  return Status::Ok();
}

std::string Plural(int n, const std::string& what) {
  if (n == 1) return "1 " + what;
  return std::to_string(n) + " " + what + (what.back() == 'x' ? "es" : "s");
}

}  // namespace

Status ReadGpsdJson(const std::string& path, std::vector<GnssFix>* fixes,
                    std::vector<std::string>* notes,
                    const BadRowPolicy& bad_rows, SkippedRows* skipped) {
  fixes->clear();
  PGLOC_RETURN_IF_ERROR(CheckBadRowArgs(bad_rows, skipped));
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  BadRowSink sink(bad_rows, skipped);

  int nmea_lines = 0, tpv_reports = 0, no_fix = 0, no_time = 0, merged = 0;
  std::optional<Tpv> pending;                         // epoch being merged
  std::optional<std::pair<double, double>> sky_hdop;  // (time, hdop) ahead
  QuirkLog quirks;
  RecentTimes recent;
  std::string line;
  Status status;
  while (reader.Next(&line, &status)) {
    const int n = reader.line_number();
    size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;  // blank
    const char c = line[first];
    if (c == '$' || c == '!') {
      ++nmea_lines;
      continue;
    }
    if (c != '{') {
      PGLOC_RETURN_IF_ERROR(sink.Reject(DataError(FormatLocation(
          path, n, "",
          "not a JSON object (expected '{'), line starts with " +
              QuoteForMessage(std::string_view(line).substr(first, 16))))));
      continue;
    }
    JsonObject object;
    std::string column, error;
    if (!ParseObject(std::string_view(line).substr(first), &object, &column,
                     &error)) {
      PGLOC_RETURN_IF_ERROR(
          sink.Reject(DataError(FormatLocation(path, n, column, error))));
      continue;
    }
    const JsonValue* cls = Find(object, "class");
    if (cls == nullptr || cls->type != JsonValue::Type::kString) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(DataError(FormatLocation(
          path, n, "class", "object without a \"class\" string"))));
      continue;
    }
    if (cls->text == "SKY") {
      // The DOPs of an epoch: they join the epoch of the same time, or the
      // one being merged when the SKY has no time.
      const JsonValue* hdop = Find(object, "hdop");
      if (hdop == nullptr || hdop->type != JsonValue::Type::kNumber ||
          !(hdop->number > 0.0) || !(hdop->number < 99.0)) {
        continue;
      }
      std::optional<double> t;
      const JsonValue* time = Find(object, "time");
      std::string reason;
      double t_s = 0.0;
      if (time != nullptr && time->type == JsonValue::Type::kString &&
          ParseIso8601Utc(time->text, &t_s, &reason)) {
        t = t_s;
      }
      if (pending && (!t || *t == pending->t_s)) {
        pending->hdop = hdop->number;
      } else if (t) {
        sky_hdop = std::make_pair(*t, hdop->number);
      }
      continue;
    }
    if (cls->text != "TPV") continue;
    ++tpv_reports;

    Tpv tpv;
    TpvResult result = TpvResult::kNoFix;
    const Status parsed = ParseTpv(path, n, object, &tpv, &result);
    if (!parsed.ok()) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(parsed));
      continue;
    }
    if (tpv.zero_errors > 0) {
      quirks.Add("zero error",
                 "TPV with epx/epy/epv 0 (gpsd: no estimate) read as not "
                 "given",
                 n);
    }
    if (result == TpvResult::kNoFix) {
      ++no_fix;
      continue;
    }
    if (result == TpvResult::kNoTime) {
      ++no_time;
      continue;
    }
    if (pending && tpv.t_s == pending->t_s) {
      pending->MergeFrom(tpv);
      ++merged;
      continue;
    }
    if (pending && tpv.t_s < pending->t_s) {
      // Receiver quirks cost this epoch only (io/gnss/receiver_quirks.h).
      if (recent.Contains(tpv.t_s)) {
        quirks.Add("duplicated epoch",
                   "TPV with the time of an earlier epoch dropped", n);
        continue;
      }
      if (pending->t_s - tpv.t_s <= kMaxQuirkStepBackS) {
        quirks.Add("step back",
                   "TPV stamped up to " + FormatShortest(kMaxQuirkStepBackS) +
                       " s before the previous epoch dropped",
                   n);
        continue;
      }
      PGLOC_RETURN_IF_ERROR(sink.Reject(DataError(FormatLocation(
          path, n, "time",
          "time goes backwards: " +
              QuoteForMessage(Find(object, "time")->text) +
              " is before the fix at line " + std::to_string(pending->line)))));
      continue;
    }
    if (pending) fixes->push_back(pending->ToFix());
    pending = tpv;
    recent.Push(tpv.t_s);
    if (sky_hdop && sky_hdop->first == tpv.t_s)
      pending->hdop = sky_hdop->second;
  }
  PGLOC_RETURN_IF_ERROR(status);
  if (pending) fixes->push_back(pending->ToFix());

  if (fixes->empty()) {
    return DataError(FormatLocation(
        path, 0, "",
        "file has no usable TPV fixes (" + Plural(tpv_reports, "TPV report") +
            ", " + std::to_string(no_fix) + " without a fix, " +
            std::to_string(no_time) + " without time" +
            (sink.count() > 0
                 ? ", " + Plural(sink.count(), "bad line") + " skipped"
                 : std::string()) +
            ")"));
  }
  if (notes != nullptr) {
    quirks.AppendNotes(path, notes);
    if (sink.count() > 0) notes->push_back(SkippedRowsNote(path, sink.count()));
    if (nmea_lines > 0) {
      notes->push_back(path + ": skipped " +
                       Plural(nmea_lines, "NMEA/AIS line") +
                       " echoed into the JSON log");
    }
    if (no_fix > 0) {
      notes->push_back(path + ": skipped " + Plural(no_fix, "TPV report") +
                       " without a fix (mode < 2 or no lat/lon)");
    }
    if (no_time > 0) {
      notes->push_back(path + ": skipped " + Plural(no_time, "TPV fix") +
                       " without time (gpsd had no date yet)");
    }
    if (merged > 0) {
      notes->push_back(
          path + ": merged " +
          Plural(merged + static_cast<int>(fixes->size()), "TPV report") +
          " into " + Plural(static_cast<int>(fixes->size()), "fix") +
          " (gpsd reports each epoch incrementally with the same time)");
    }
  }
  return Status::Ok();
}

}  // namespace pgloc
