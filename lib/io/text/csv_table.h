// Streaming readers for the line-oriented text files of a drive.
//
// LineReader reads a file line by line through a fixed buffer (never the
// whole file), strips a UTF-8 byte-order mark on the first line and a
// trailing '\r', and refuses lines longer than a limit, so binary garbage
// cannot exhaust memory.
//
// CsvReader implements the CSV rules of the pgloc dataset format v1
// (spec/dataset-format.md): '#' comment lines and blank lines are skipped,
// the first other line is the header, columns may come in any order and
// unknown ones are ignored, ',' separates fields, an empty field means "not
// given". Fields may be quoted as in RFC 4180 (R's write.csv, Python's
// csv.QUOTE_NONNUMERIC): "t","speed" or "a ""b""",1.5; a quoted field must
// close on its line, and a quoted number is a number. Every error message has
// the form of FormatLocation(): "drive/can.csv:17: column 'speed': not a
// number: 'abc'".
//
// Typical use:
//   PGLOC_ASSIGN_OR_RETURN(CsvReader csv, CsvReader::Open(path));
//   PGLOC_ASSIGN_OR_RETURN(int t_col, csv.RequireColumn("t"));
//   ...
//   Status status;
//   while (csv.Next(&status)) {
//     PGLOC_ASSIGN_OR_RETURN(double t, csv.Double(t_col));
//   }
//   PGLOC_RETURN_IF_ERROR(status);
#ifndef PGLOC_IO_TEXT_CSV_TABLE_H_
#define PGLOC_IO_TEXT_CSV_TABLE_H_

#include <cstddef>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/status.h"
#include "io/text/bad_rows.h"

namespace pgloc {

// Quotes a field for an error message: printable ASCII is kept, other bytes
// become \xNN, and long fields are cut, so garbage never garbles a message.
std::string QuoteForMessage(std::string_view text);

// A name or key read from a file, for a message: a printable one of at most
// max_plain characters as it is, anything else escaped and cut like a field
// (QuoteForMessage without its quotes), so it never garbles a message.
std::string NameForMessage(std::string_view name, size_t max_plain = 255);

// Parses a whole field as a finite decimal number. Leading and trailing
// spaces/tabs are allowed; anything else around the number ("1.5x"), hex
// ("0x10"), and NaN/Inf literals or overflow are rejected. On failure
// returns false and sets *reason (e.g. "not a number: 'abc'"). Uses strtod,
// so it assumes the C numeric locale (the default unless a program calls
// setlocale); under another locale it fails loudly rather than misreads.
bool ParseFiniteDouble(std::string_view text, double* value,
                       std::string* reason);
// Same for a decimal integer that fits in an int.
bool ParseInt(std::string_view text, int* value, std::string* reason);

class LineReader {
 public:
  static constexpr size_t kDefaultMaxLineBytes = 1 << 20;

  // Opens `path`; NotFoundError if it does not exist, IoError otherwise.
  static StatusOr<LineReader> Open(
      const std::string& path, size_t max_line_bytes = kDefaultMaxLineBytes);

  LineReader(LineReader&&) = default;
  LineReader& operator=(LineReader&&) = default;

  // Reads the next line (without '\n' and a trailing '\r') into *line.
  // Returns false at end of file (status untouched) or on error (*status set,
  // e.g. "file:12: line longer than 1048576 bytes").
  bool Next(std::string* line, Status* status);
  // As Next, for a text format: a line with a NUL byte is a DataError
  // ("file:12: NUL byte: not a text file"), so a binary file is refused at
  // its first such line, in the same words by every reader.
  bool NextText(std::string* line, Status* status);
  // 1-based number of the line last returned by Next(); 0 before the first.
  int line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

 private:
  LineReader(std::string path, std::unique_ptr<std::ifstream> in,
             size_t max_line_bytes);
  bool Refill();

  std::string path_;
  std::unique_ptr<std::ifstream> in_;
  size_t max_line_bytes_ = kDefaultMaxLineBytes;
  std::vector<char> buffer_;
  size_t pos_ = 0;
  size_t end_ = 0;
  bool eof_ = false;
  int line_number_ = 0;
};

class CsvReader {
 public:
  // Opens `path` and reads its header. Errors: NotFoundError for a missing
  // file; DataError for a file without header ("has no data rows") or with a
  // duplicated column name. The path as given is used in messages.
  static StatusOr<CsvReader> Open(const std::string& path);

  CsvReader(CsvReader&&) = default;
  CsvReader& operator=(CsvReader&&) = default;

  const std::string& path() const { return lines_.path(); }
  const std::vector<std::string>& header() const { return header_; }
  int header_line() const { return header_line_; }

  // Index of a column in the header, -1 if absent.
  int ColumnIndex(const std::string& name) const;
  // Index of a required column; DataError naming the file, the header line
  // and the column if absent.
  StatusOr<int> RequireColumn(const std::string& name) const;

  // Advances to the next data row. Returns false at end of file (status
  // untouched) or on error (*status set, e.g. a row with too many fields).
  // With a sink, a row with too few or too many fields is a bad row given to
  // it: under BadRowPolicy::skip it is recorded and the next row is read.
  bool Next(Status* status, BadRowSink* bad_rows = nullptr);
  // 1-based line number of the current row.
  int line() const { return lines_.line_number(); }
  // Number of data rows returned so far.
  int rows_read() const { return rows_read_; }

  // Raw field of the current row, spaces trimmed; "" if col < 0.
  std::string_view Field(int col) const;
  // True if the column is absent (col < 0) or the field is empty.
  bool IsEmpty(int col) const { return Field(col).empty(); }

  // Required number: errors if the field is empty or not a finite number.
  StatusOr<double> Double(int col) const;
  // Optional number: nullopt if the column is absent or the field empty.
  StatusOr<std::optional<double>> OptionalDouble(int col) const;
  StatusOr<int> Int(int col) const;
  StatusOr<std::optional<int>> OptionalInt(int col) const;

  // DataError "file:line: column 'name': reason" for the current row.
  Status ErrorAt(int col, const std::string& reason) const;
  // Same message as a string.
  std::string LocationMessage(int col, const std::string& reason) const;

 private:
  explicit CsvReader(LineReader lines) : lines_(std::move(lines)) {}
  const std::string& ColumnName(int col) const;

  LineReader lines_;
  std::vector<std::string> header_;
  int header_line_ = 0;
  std::string line_;
  // The current row's fields, decoded (RFC 4180 quotes removed).
  std::string text_;
  // Trimmed fields of the current row as (offset, length) in text_; offsets
  // rather than views so that moving the reader keeps them valid.
  std::vector<std::pair<size_t, size_t>> fields_;
  int rows_read_ = 0;
};

}  // namespace pgloc

#endif  // PGLOC_IO_TEXT_CSV_TABLE_H_
