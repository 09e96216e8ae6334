// libFuzzer target for lib/io/text/csv_table: the number parsers and
// QuoteForMessage on the raw input, then LineReader and CsvReader on the input
// written as a file (they only read files). Every value returned must keep
// the header's promises (finite numbers, rows as wide as the header, line
// numbers increasing, lines within the length limit) and every message must
// be printable and bounded. Metamorphic check: the same input with CRLF line
// ends must read exactly the same.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_util.h"
#include "io/text/csv_table.h"

namespace pgloc {
namespace {

void FuzzParsers(std::string_view bytes) {
  double v = 0.0;
  std::string reason;
  if (ParseFiniteDouble(bytes, &v, &reason)) {
    PGLOC_FUZZ_CHECK(std::isfinite(v), "ParseFiniteDouble accepted non-finite");
  } else {
    fuzz::CheckText(reason, 0, "ParseFiniteDouble reason");
  }
  int i = 0;
  reason.clear();
  if (!ParseInt(bytes, &i, &reason)) {
    fuzz::CheckText(reason, 0, "ParseInt reason");
  }
  const std::string quoted = QuoteForMessage(bytes);
  // 40 characters, each at most "\xNN", plus quotes and "...".
  fuzz::CheckText(quoted, 0, "QuoteForMessage");
  PGLOC_FUZZ_CHECK(quoted.size() <= 2 + 40 * 4 + 3, quoted);
}

void FuzzLineReader(const std::string& path, size_t file_size,
                    size_t max_line) {
  StatusOr<LineReader> lines = LineReader::Open(path, max_line);
  PGLOC_FUZZ_CHECK(lines.ok(), lines.status().ToString());
  std::string line;
  Status status;
  size_t total = 0;
  int previous = lines->line_number();
  PGLOC_FUZZ_CHECK(previous == 0, "line number before the first line");
  while (lines->Next(&line, &status)) {
    PGLOC_FUZZ_CHECK(lines->line_number() == previous + 1, "line numbering");
    previous = lines->line_number();
    PGLOC_FUZZ_CHECK(line.size() <= max_line, "line over the limit");
    PGLOC_FUZZ_CHECK(line.find('\n') == std::string::npos, "'\\n' in a line");
    total += line.size() + 1;
    PGLOC_FUZZ_CHECK(total <= file_size + 4, "more bytes than the file has");
  }
  if (!status.ok()) fuzz::CheckReaderError(status, 2 * path.size());
}

// Everything CsvReader returned, as text, paths removed: the header, each
// row's fields and the final status (for the CRLF comparison).
struct CsvTrace {
  std::vector<std::string> items;
  void Add(std::string s, const std::string& path) {
    for (size_t at; (at = s.find(path)) != std::string::npos;) {
      s.replace(at, path.size(), "<path>");
    }
    items.push_back(std::move(s));
  }
};

void FuzzCsvReader(const std::string& path, CsvTrace* trace) {
  StatusOr<CsvReader> csv = CsvReader::Open(path);
  if (!csv.ok()) {
    fuzz::CheckReaderError(csv.status(), 2 * path.size());
    trace->Add("open: " + csv.status().message(), path);
    return;
  }
  for (const std::string& name : csv->header()) trace->Add("h:" + name, path);
  const auto& header = csv->header();
  PGLOC_FUZZ_CHECK(!header.empty(), "empty header");
  PGLOC_FUZZ_CHECK(csv->header_line() >= 1, "header line");
  for (size_t c = 0; c < header.size(); ++c) {
    if (!header[c].empty()) {
      PGLOC_FUZZ_CHECK(csv->ColumnIndex(header[c]) == static_cast<int>(c),
                       "duplicated header column accepted");
    }
  }
  for (const char* name : {"t", "speed", "lat", "missing"}) {
    StatusOr<int> col = csv->RequireColumn(name);
    if (!col.ok()) fuzz::CheckReaderError(col.status(), 2 * path.size());
  }
  const int width = static_cast<int>(header.size());
  Status status;
  int previous_line = csv->header_line();
  while (csv->Next(&status)) {
    PGLOC_FUZZ_CHECK(csv->line() > previous_line, "row line numbers");
    previous_line = csv->line();
    trace->Add("row " + std::to_string(csv->line()), path);
    // Column -1 (absent) and one past the end must be harmless too.
    for (int col = -1; col <= width; ++col) {
      const std::string_view field = csv->Field(col);
      PGLOC_FUZZ_CHECK(col >= 0 && col < width ? true : field.empty(),
                       "field outside the row");
      trace->Add(std::string(field), path);
      PGLOC_FUZZ_CHECK(
          field.empty() || (field.front() != ' ' && field.back() != ' '),
          "field not trimmed");
      StatusOr<double> d = csv->Double(col);
      if (d.ok()) {
        PGLOC_FUZZ_CHECK(std::isfinite(*d), "Double returned non-finite");
      } else {
        fuzz::CheckReaderError(d.status(), 2 * path.size());
      }
      StatusOr<std::optional<double>> od = csv->OptionalDouble(col);
      if (od.ok()) {
        PGLOC_FUZZ_CHECK(od->has_value() != field.empty(), "OptionalDouble");
      } else {
        fuzz::CheckReaderError(od.status(), 2 * path.size());
      }
      StatusOr<int> n = csv->Int(col);
      if (!n.ok()) fuzz::CheckReaderError(n.status(), 2 * path.size());
      StatusOr<std::optional<int>> on = csv->OptionalInt(col);
      if (!on.ok()) fuzz::CheckReaderError(on.status(), 2 * path.size());
      fuzz::CheckText(csv->LocationMessage(col, "x"), 2 * path.size(),
                      "LocationMessage");
    }
  }
  if (!status.ok()) fuzz::CheckReaderError(status, 2 * path.size());
  trace->Add("end: " + status.message(), path);
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  pgloc::FuzzParsers(bytes);

  const std::string path = pgloc::fuzz::ScratchDir() + "/table.csv";
  pgloc::fuzz::WriteFile(path, bytes);
  // A small line limit derived from the input exercises the limit itself.
  const size_t max_line = size == 0 ? 1 : 1 + data[0] % 64;
  pgloc::FuzzLineReader(path, size, max_line);
  pgloc::FuzzLineReader(path, size, pgloc::LineReader::kDefaultMaxLineBytes);
  pgloc::CsvTrace lf;
  pgloc::FuzzCsvReader(path, &lf);

  // The same file with CRLF line ends (if it has no '\r' of its own, and the
  // longer lines stay far below the line limit) reads the same.
  if (bytes.find('\r') == std::string_view::npos) {
    std::string crlf;
    for (char c : bytes) {
      if (c == '\n') crlf += '\r';
      crlf += c;
    }
    pgloc::fuzz::WriteFile(path, crlf);
    pgloc::CsvTrace crlf_trace;
    pgloc::FuzzCsvReader(path, &crlf_trace);
    PGLOC_FUZZ_CHECK(lf.items == crlf_trace.items,
                     "CRLF file reads differently");
  }
  return 0;
}
