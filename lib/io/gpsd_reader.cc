#include "io/gpsd_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string_view>
#include <utility>

#include "io/csv_table.h"

namespace pgloc {
namespace {

// ---------------------------------------------------------------------------
// Minimal JSON object scanner: one object per line, top-level members kept as
// string / number / bool / null; nested arrays and objects are validated and
// skipped (their members are of no use here).

struct JsonValue {
  enum class Type { kString, kNumber, kBool, kNull, kNested };
  Type type = Type::kNull;
  std::string text;  // kString: decoded string; kNumber: literal
  double number = 0.0;
  bool boolean = false;
};

using JsonObject = std::vector<std::pair<std::string, JsonValue>>;

constexpr int kMaxJsonDepth = 64;

class JsonScanner {
 public:
  explicit JsonScanner(std::string_view s) : s_(s) {}

  // Parses the whole input as one object; false with error() set otherwise.
  bool ParseObject(JsonObject* object) {
    SkipSpace();
    if (!Expect('{')) return false;
    SkipSpace();
    if (Peek() == '}') {
      ++pos_;
      return AtEnd();
    }
    while (true) {
      SkipSpace();
      std::string key;
      if (Peek() != '"') return Fail("expected a member name in quotes");
      if (!ParseString(&key)) return false;
      SkipSpace();
      if (!Expect(':')) return false;
      SkipSpace();
      JsonValue value;
      if (!ParseValue(&value, 1)) return false;
      object->emplace_back(std::move(key), std::move(value));
      SkipSpace();
      if (Peek() == ',') {
        ++pos_;
        continue;
      }
      if (!Expect('}')) return false;
      return AtEnd();
    }
  }

  const std::string& error() const { return error_; }

 private:
  char Peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  bool End() const { return pos_ >= s_.size(); }

  void SkipSpace() {
    while (!End() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r' ||
                      s_[pos_] == '\n')) {
      ++pos_;
    }
  }

  bool Fail(const std::string& what) {
    if (error_.empty()) {
      error_ =
          "malformed JSON at byte " + std::to_string(pos_ + 1) + ": " + what;
      if (End()) {
        error_ += " (line ends early)";
      } else {
        error_ += ", found " + QuoteForMessage(s_.substr(pos_, 1));
      }
    }
    return false;
  }

  bool Expect(char c) {
    if (Peek() != c || End()) return Fail(std::string("expected '") + c + "'");
    ++pos_;
    return true;
  }

  bool AtEnd() {
    SkipSpace();
    if (!End()) return Fail("unexpected data after the object");
    return true;
  }

  static int HexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  static void AppendUtf8(uint32_t cp, std::string* out) {
    if (cp < 0x80) {
      *out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      *out += static_cast<char>(0xC0 | (cp >> 6));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      *out += static_cast<char>(0xE0 | (cp >> 12));
      *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  // At '"'. Decodes escapes; \uXXXX is kept per code unit (enough for the
  // ASCII keys and values gpsd writes).
  bool ParseString(std::string* out) {
    ++pos_;  // opening quote
    while (true) {
      if (End()) return Fail("unterminated string");
      const char c = s_[pos_];
      if (c == '"') {
        ++pos_;
        return true;
      }
      if (static_cast<unsigned char>(c) < 0x20) {
        return Fail("control character in string");
      }
      if (c != '\\') {
        *out += c;
        ++pos_;
        continue;
      }
      ++pos_;
      if (End()) return Fail("unterminated escape");
      const char e = s_[pos_++];
      switch (e) {
        case '"':
          *out += '"';
          break;
        case '\\':
          *out += '\\';
          break;
        case '/':
          *out += '/';
          break;
        case 'b':
          *out += '\b';
          break;
        case 'f':
          *out += '\f';
          break;
        case 'n':
          *out += '\n';
          break;
        case 'r':
          *out += '\r';
          break;
        case 't':
          *out += '\t';
          break;
        case 'u': {
          uint32_t cp = 0;
          for (int i = 0; i < 4; ++i) {
            const int d = HexDigit(Peek());
            if (End() || d < 0) return Fail("bad \\u escape");
            cp = cp * 16 + static_cast<uint32_t>(d);
            ++pos_;
          }
          AppendUtf8(cp, out);
          break;
        }
        default:
          --pos_;
          return Fail("bad escape");
      }
    }
  }

  static bool IsDigit(char c) { return c >= '0' && c <= '9'; }

  // Strict JSON number grammar, then strtod on the literal.
  bool ParseNumber(JsonValue* value) {
    const size_t start = pos_;
    if (Peek() == '-') ++pos_;
    if (!IsDigit(Peek()) || End()) return Fail("bad number");
    if (Peek() == '0') {
      ++pos_;
    } else {
      while (!End() && IsDigit(Peek())) ++pos_;
    }
    if (Peek() == '.' && !End()) {
      ++pos_;
      if (!IsDigit(Peek()) || End()) return Fail("bad number");
      while (!End() && IsDigit(Peek())) ++pos_;
    }
    if ((Peek() == 'e' || Peek() == 'E') && !End()) {
      ++pos_;
      if ((Peek() == '+' || Peek() == '-') && !End()) ++pos_;
      if (!IsDigit(Peek()) || End()) return Fail("bad number");
      while (!End() && IsDigit(Peek())) ++pos_;
    }
    value->type = JsonValue::Type::kNumber;
    value->text = std::string(s_.substr(start, pos_ - start));
    value->number = std::strtod(value->text.c_str(), nullptr);
    return true;
  }

  bool ParseLiteral(const char* word, JsonValue* value) {
    const std::string_view w(word);
    if (s_.substr(pos_, w.size()) != w) return Fail("unexpected token");
    pos_ += w.size();
    if (w == "null") {
      value->type = JsonValue::Type::kNull;
    } else {
      value->type = JsonValue::Type::kBool;
      value->boolean = w == "true";
    }
    return true;
  }

  // Nested array or object at nesting `depth` (the top-level object is 1):
  // validated, content discarded.
  bool SkipContainer(int depth) {
    if (depth > kMaxJsonDepth) return Fail("nested too deeply");
    const char open = s_[pos_++];
    const char close = open == '[' ? ']' : '}';
    SkipSpace();
    if (Peek() == close && !End()) {
      ++pos_;
      return true;
    }
    while (true) {
      SkipSpace();
      if (open == '{') {
        std::string key;
        if (Peek() != '"' || End()) return Fail("expected a member name");
        if (!ParseString(&key)) return false;
        SkipSpace();
        if (!Expect(':')) return false;
        SkipSpace();
      }
      JsonValue ignored;
      if (!ParseValue(&ignored, depth)) return false;
      SkipSpace();
      if (Peek() == ',' && !End()) {
        ++pos_;
        continue;
      }
      return Expect(close);
    }
  }

  bool ParseValue(JsonValue* value, int depth) {
    if (End()) return Fail("expected a value");
    const char c = Peek();
    if (c == '"') {
      value->type = JsonValue::Type::kString;
      return ParseString(&value->text);
    }
    if (c == '-' || IsDigit(c)) return ParseNumber(value);
    if (c == 't') return ParseLiteral("true", value);
    if (c == 'f') return ParseLiteral("false", value);
    if (c == 'n') return ParseLiteral("null", value);
    if (c == '[' || c == '{') {
      value->type = JsonValue::Type::kNested;
      return SkipContainer(depth + 1);
    }
    return Fail("expected a value");
  }

  std::string_view s_;
  size_t pos_ = 0;
  std::string error_;
};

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

// Howard Hinnant's days_from_civil: days since 1970-01-01.
int64_t DaysFromCivil(int64_t y, int m, int d) {
  y -= m <= 2 ? 1 : 0;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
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
  int line = 0;  // line of the last report merged in

  void MergeFrom(const Tpv& later) {
    mode = later.mode;
    lat = later.lat;
    lon = later.lon;
    if (later.alt) alt = later.alt;
    if (later.epx) epx = later.epx;
    if (later.epy) epy = later.epy;
    if (later.epv) epv = later.epv;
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

  Status PositiveError(const char* key, std::optional<double>* out) const {
    PGLOC_RETURN_IF_ERROR(Number(key, out));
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
  PGLOC_RETURN_IF_ERROR(p.PositiveError("epx", &tpv->epx));
  PGLOC_RETURN_IF_ERROR(p.PositiveError("epy", &tpv->epy));
  PGLOC_RETURN_IF_ERROR(p.PositiveError("epv", &tpv->epv));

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
  StatusOr<LineReader> reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  BadRowSink sink(bad_rows, skipped);

  int nmea_lines = 0, tpv_reports = 0, no_fix = 0, no_time = 0, merged = 0;
  std::optional<Tpv> pending;  // epoch being merged
  std::string line;
  Status status;
  while (reader->Next(&line, &status)) {
    const int n = reader->line_number();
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
    JsonScanner scanner(std::string_view(line).substr(first));
    if (!scanner.ParseObject(&object)) {
      PGLOC_RETURN_IF_ERROR(
          sink.Reject(DataError(FormatLocation(path, n, "", scanner.error()))));
      continue;
    }
    const JsonValue* cls = Find(object, "class");
    if (cls == nullptr || cls->type != JsonValue::Type::kString) {
      PGLOC_RETURN_IF_ERROR(sink.Reject(DataError(FormatLocation(
          path, n, "class", "object without a \"class\" string"))));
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
      PGLOC_RETURN_IF_ERROR(sink.Reject(DataError(FormatLocation(
          path, n, "time",
          "time goes backwards: " +
              QuoteForMessage(Find(object, "time")->text) +
              " is before the fix at line " + std::to_string(pending->line)))));
      continue;
    }
    if (pending) fixes->push_back(pending->ToFix());
    pending = tpv;
  }
  if (!status.ok()) return status;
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
