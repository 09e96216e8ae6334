#include "io/text/csv_table.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "io/text/format_util.h"

namespace pgloc {
namespace {

constexpr size_t kBufferBytes = 64 * 1024;
constexpr size_t kMaxQuotedChars = 40;

bool IsSpace(char c) { return c == ' ' || c == '\t'; }

bool LooksLikeNanOrInf(std::string_view s) {
  std::string lower;
  for (char c : s) {
    lower += static_cast<char>((c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c);
  }
  return lower.find("nan") != std::string::npos ||
         lower.find("inf") != std::string::npos;
}

}  // namespace

std::string QuoteForMessage(std::string_view text) {
  std::string out = "'";
  size_t shown = 0;
  for (char ch : text) {
    if (shown == kMaxQuotedChars) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      static const char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
    ++shown;
  }
  out += "'";
  return out;
}

std::string NameForMessage(std::string_view name, size_t max_plain) {
  bool plain = name.size() <= max_plain;
  for (const char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 ||
        static_cast<unsigned char>(c) >= 0x7f) {
      plain = false;
    }
  }
  if (plain) return std::string(name);
  const std::string quoted = QuoteForMessage(name);
  return quoted.substr(1, quoted.size() - 2);
}

namespace {

// A header name as it appears in messages ("column 'name'"): names from the
// file may hold garbage or be a megabyte long, so they are escaped and cut
// like field values (QuoteForMessage without its quotes).
std::string ColumnForMessage(std::string_view name) {
  const std::string quoted = QuoteForMessage(name);
  return quoted.substr(1, quoted.size() - 2);
}

}  // namespace

bool ParseFiniteDouble(std::string_view text, double* value,
                       std::string* reason) {
  const std::string_view s = TrimBlanks(text);
  if (s.empty()) {
    *reason = "empty field";
    return false;
  }
  for (char c : s) {
    const bool ok = (c >= '0' && c <= '9') || c == '+' || c == '-' ||
                    c == '.' || c == 'e' || c == 'E';
    if (!ok) {
      *reason =
          (LooksLikeNanOrInf(s) ? "not a finite number: " : "not a number: ") +
          QuoteForMessage(s);
      return false;
    }
  }
  // Only [0-9+-.eE] remain, so strtod cannot read hex, NaN or Inf here.
  const std::string copy(s);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size()) {
    *reason = "not a number: " + QuoteForMessage(s);
    return false;
  }
  if (!std::isfinite(v)) {
    *reason = "not a finite number (out of range): " + QuoteForMessage(s);
    return false;
  }
  *value = v;
  return true;
}

bool ParseInt(std::string_view text, int* value, std::string* reason) {
  const std::string_view s = TrimBlanks(text);
  if (s.empty()) {
    *reason = "empty field";
    return false;
  }
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool sign = i == 0 && (c == '+' || c == '-') && s.size() > 1;
    if (!sign && !(c >= '0' && c <= '9')) {
      *reason = "not an integer: " + QuoteForMessage(s);
      return false;
    }
  }
  const std::string copy(s);
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(copy.c_str(), &end, 10);
  if (end != copy.c_str() + copy.size() || errno == ERANGE || v < INT_MIN ||
      v > INT_MAX) {
    *reason = "integer out of range: " + QuoteForMessage(s);
    return false;
  }
  *value = static_cast<int>(v);
  return true;
}

// ---------------------------------------------------------------------------
// LineReader

LineReader::LineReader(std::string path, std::unique_ptr<std::ifstream> in,
                       size_t max_line_bytes)
    : path_(std::move(path)),
      in_(std::move(in)),
      max_line_bytes_(max_line_bytes),
      buffer_(kBufferBytes) {}

StatusOr<LineReader> LineReader::Open(const std::string& path,
                                      size_t max_line_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFoundError(path + ": file not found");
  }
  if (std::filesystem::is_directory(path, ec)) {
    return IoError(path + ": is a directory, expected a file");
  }
  auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!in->is_open()) {
    return IoError(path + ": cannot open: " + std::strerror(errno));
  }
  return LineReader(path, std::move(in), max_line_bytes);
}

bool LineReader::Refill() {
  if (eof_) return false;
  in_->read(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  const std::streamsize n = in_->gcount();
  pos_ = 0;
  end_ = static_cast<size_t>(n);
  if (n <= 0) {
    eof_ = true;
    return false;
  }
  return true;
}

bool LineReader::Next(std::string* line, Status* status) {
  line->clear();
  bool got_any = false;
  while (true) {
    if (pos_ == end_ && !Refill()) {
      if (in_->bad()) {
        *status =
            IoError(FormatLocation(path_, line_number_ + 1, "", "read error"));
        return false;
      }
      if (!got_any) return false;
      break;  // last line without '\n'
    }
    if (!got_any && line_number_ == INT_MAX) {
      // Line numbers are ints; a file of 2^31 (blank) lines is not a drive.
      *status = DataError(
          FormatLocation(path_, line_number_, "",
                         "more than " + std::to_string(INT_MAX) + " lines"));
      return false;
    }
    got_any = true;
    const char* begin = buffer_.data() + pos_;
    const void* nl = std::memchr(begin, '\n', end_ - pos_);
    const size_t take =
        nl ? static_cast<size_t>(static_cast<const char*>(nl) - begin)
           : end_ - pos_;
    if (line->size() + take > max_line_bytes_) {
      *status = DataError(
          FormatLocation(path_, line_number_ + 1, "",
                         "line longer than " + std::to_string(max_line_bytes_) +
                             " bytes (binary or corrupt file?)"));
      return false;
    }
    line->append(begin, take);
    pos_ += take;
    if (nl) {
      ++pos_;  // consume '\n'
      break;
    }
  }
  ++line_number_;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  if (line_number_ == 1 && line->compare(0, 3, "\xEF\xBB\xBF") == 0) {
    line->erase(0, 3);
  }
  return true;
}

bool LineReader::NextText(std::string* line, Status* status) {
  if (!Next(line, status)) return false;
  if (line->find('\0') == std::string::npos) return true;
  *status = DataError(
      FormatLocation(path_, line_number_, "", "NUL byte: not a text file"));
  return false;
}

// ---------------------------------------------------------------------------
// CsvReader

namespace {

bool IsBlankOrComment(const std::string& line) {
  const std::string_view s = TrimBlanks(line);
  return s.empty() || s.front() == '#';
}

void SplitPlain(const std::string& line,
                std::vector<std::pair<size_t, size_t>>* fields) {
  fields->clear();
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const size_t stop = comma == std::string::npos ? line.size() : comma;
    size_t b = start;
    size_t e = stop;
    while (b < e && IsSpace(line[b])) ++b;
    while (e > b && IsSpace(line[e - 1])) --e;
    fields->emplace_back(b, e - b);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

// Splits one line into fields, (offset, length) in *text. A line without
// '"' is split in place (*text = line); otherwise RFC 4180 quoting applies
// and *text holds the decoded fields: a field enclosed in double quotes
// (blanks around the quotes are ignored) may hold ',' and '""' for '"', as
// R's write.csv and Python's csv.QUOTE_NONNUMERIC write them. False with a
// reason for a quote that does not close on the line (a field cannot span
// lines here), text after a closing quote, or a quote inside an unquoted
// field. *column is the index of the field at fault.
bool Split(const std::string& line, std::string* text,
           std::vector<std::pair<size_t, size_t>>* fields, std::string* reason,
           size_t* column) {
  if (line.find('"') == std::string::npos) {
    *text = line;
    SplitPlain(*text, fields);
    return true;
  }
  text->clear();
  fields->clear();
  size_t i = 0;
  while (true) {
    *column = fields->size();
    while (i < line.size() && IsSpace(line[i])) ++i;
    const size_t start = text->size();
    if (i < line.size() && line[i] == '"') {
      ++i;
      while (true) {
        if (i >= line.size()) {
          *reason = "quoted field not closed on this line";
          return false;
        }
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            *text += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        *text += line[i++];
      }
      while (i < line.size() && IsSpace(line[i])) ++i;
      if (i < line.size() && line[i] != ',') {
        *reason = "text after the closing quote of a quoted field: " +
                  QuoteForMessage(std::string_view(line).substr(i, 16));
        return false;
      }
      // Blanks inside the quotes are data, but fields are used trimmed.
      size_t b = start, e = text->size();
      while (b < e && IsSpace((*text)[b])) ++b;
      while (e > b && IsSpace((*text)[e - 1])) --e;
      fields->emplace_back(b, e - b);
    } else {
      const size_t comma = line.find(',', i);
      const size_t stop = comma == std::string::npos ? line.size() : comma;
      size_t e = stop;
      while (e > i && IsSpace(line[e - 1])) --e;
      const std::string_view field = std::string_view(line).substr(i, e - i);
      if (field.find('"') != std::string_view::npos) {
        *reason = "quote inside an unquoted field: " + QuoteForMessage(field);
        return false;
      }
      *text += field;
      fields->emplace_back(start, field.size());
      i = stop;
    }
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return true;
}

}  // namespace

StatusOr<CsvReader> CsvReader::Open(const std::string& path) {
  PGLOC_ASSIGN_OR_RETURN(LineReader lines, LineReader::Open(path));
  CsvReader reader(std::move(lines));
  Status status;
  std::string line;
  while (true) {
    if (!reader.lines_.Next(&line, &status)) {
      PGLOC_RETURN_IF_ERROR(status);
      return DataError(FormatLocation(
          path, 0, "", "file has no data rows (no header line found)"));
    }
    if (!IsBlankOrComment(line)) break;
  }
  reader.header_line_ = reader.lines_.line_number();
  std::vector<std::pair<size_t, size_t>> fields;
  std::string text, reason;
  size_t bad_column = 0;
  if (!Split(line, &text, &fields, &reason, &bad_column)) {
    return DataError(FormatLocation(path, reader.header_line_, "", reason));
  }
  for (const auto& [offset, length] : fields) {
    std::string name = text.substr(offset, length);
    if (!name.empty() && reader.ColumnIndex(name) >= 0) {
      return DataError(FormatLocation(path, reader.header_line_,
                                      ColumnForMessage(name),
                                      "duplicated column in header"));
    }
    reader.header_.push_back(std::move(name));
  }
  return reader;
}

int CsvReader::ColumnIndex(const std::string& name) const {
  for (size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

StatusOr<int> CsvReader::RequireColumn(const std::string& name) const {
  const int col = ColumnIndex(name);
  if (col < 0) {
    return DataError(FormatLocation(path(), header_line_,
                                    ColumnForMessage(name),
                                    "required column missing from header"));
  }
  return col;
}

bool CsvReader::Next(Status* status, BadRowSink* bad_rows) {
  while (true) {
    fields_.clear();
    do {
      if (!lines_.Next(&line_, status)) return false;
    } while (IsBlankOrComment(line_));
    std::string reason;
    size_t bad_column = 0;
    const bool split = Split(line_, &text_, &fields_, &reason, &bad_column);
    const size_t n = fields_.size();
    if (split && n == header_.size()) break;
    Status bad;
    if (!split) {
      bad = DataError(FormatLocation(path(), line(),
                                     bad_column < header_.size()
                                         ? ColumnForMessage(header_[bad_column])
                                         : std::string(),
                                     reason));
    } else if (n < header_.size()) {
      bad = DataError(FormatLocation(
          path(), line(), ColumnForMessage(header_[n]),
          "missing field (row has " + std::to_string(n) +
              " fields, header has " + std::to_string(header_.size()) + ")"));
    } else {
      bad = DataError(FormatLocation(
          path(), line(), "",
          "too many fields (row has " + std::to_string(n) +
              " fields, header has " + std::to_string(header_.size()) + ")"));
    }
    fields_.clear();
    if (bad_rows != nullptr) bad = bad_rows->Reject(bad);
    if (!bad.ok()) {
      *status = bad;
      return false;
    }
  }
  ++rows_read_;
  return true;
}

const std::string& CsvReader::ColumnName(int col) const {
  static const std::string kEmpty;
  if (col < 0 || static_cast<size_t>(col) >= header_.size()) return kEmpty;
  return header_[static_cast<size_t>(col)];
}

std::string_view CsvReader::Field(int col) const {
  if (col < 0 || static_cast<size_t>(col) >= fields_.size()) return {};
  const auto& [offset, length] = fields_[static_cast<size_t>(col)];
  return std::string_view(text_).substr(offset, length);
}

std::string CsvReader::LocationMessage(int col,
                                       const std::string& reason) const {
  return FormatLocation(path(), line(), ColumnForMessage(ColumnName(col)),
                        reason);
}

Status CsvReader::ErrorAt(int col, const std::string& reason) const {
  return DataError(LocationMessage(col, reason));
}

StatusOr<double> CsvReader::Double(int col) const {
  const std::string_view field = Field(col);
  if (field.empty()) return ErrorAt(col, "required value is empty");
  double v = 0.0;
  std::string reason;
  if (!ParseFiniteDouble(field, &v, &reason)) return ErrorAt(col, reason);
  return v;
}

StatusOr<std::optional<double>> CsvReader::OptionalDouble(int col) const {
  if (IsEmpty(col)) return std::optional<double>();
  PGLOC_ASSIGN_OR_RETURN(double v, Double(col));
  return std::optional<double>(v);
}

StatusOr<int> CsvReader::Int(int col) const {
  const std::string_view field = Field(col);
  if (field.empty()) return ErrorAt(col, "required value is empty");
  int v = 0;
  std::string reason;
  if (!ParseInt(field, &v, &reason)) return ErrorAt(col, reason);
  return v;
}

StatusOr<std::optional<int>> CsvReader::OptionalInt(int col) const {
  if (IsEmpty(col)) return std::optional<int>();
  PGLOC_ASSIGN_OR_RETURN(int v, Int(col));
  return std::optional<int>(v);
}

}  // namespace pgloc
