#include "io/text/yaml_lite.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <cstdint>
#include <exception>
#include <filesystem>
#include <sstream>
#include <string_view>
#include <system_error>

#include "io/text/csv_table.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// 1-based line of a yaml-cpp mark (0 for the null mark).
int LineOf(const YAML::Mark& mark) { return mark.line < 0 ? 0 : mark.line + 1; }

// "!!opencv-matrix" for yaml-cpp's "tag:yaml.org,2002:opencv-matrix"; empty
// for the non-specific tags "?" (plain) and "!" (quoted).
std::string ShortTag(const std::string& tag) {
  if (tag.empty() || tag == "?" || tag == "!") return "";
  constexpr std::string_view kYamlOrg = "tag:yaml.org,2002:";
  if (tag.rfind(kYamlOrg, 0) == 0) return "!!" + tag.substr(kYamlOrg.size());
  return tag;
}

bool LeadingWhitespaceHasTab(std::string_view line) {
  for (char c : line) {
    if (c == '\t') return true;
    if (c != ' ') return false;
  }
  return false;
}

}  // namespace

// Turns yaml-cpp's parse events into YamlLite's table of dotted keys. The
// first problem found is kept (later events are ignored), so the message
// names the earliest line.
class YamlLiteBuilder : public YAML::EventHandler {
 public:
  // `lines`: the file's lines, to check keys without a value.
  YamlLiteBuilder(YamlLite* yaml, const std::vector<std::string>* lines)
      : yaml_(yaml), lines_(lines) {}

  const Status& status() const { return status_; }

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      Fail(LineOf(mark), "", "a second YAML document ('---') is not supported");
    }
  }
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override {
    Node(NodeKind::kNull, mark, "", "");
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    Node(NodeKind::kAlias, mark, "", "");
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t,
                const std::string& value) override {
    Node(NodeKind::kScalar, mark, tag, value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag,
                       YAML::anchor_t, YAML::EmitterStyle::value) override {
    Node(NodeKind::kList, mark, tag, "");
  }
  void OnSequenceEnd() override { Pop(); }
  void OnMapStart(const YAML::Mark& mark, const std::string& tag,
                  YAML::anchor_t, YAML::EmitterStyle::value style) override {
    flow_map_ = style == YAML::EmitterStyle::Flow;
    Node(NodeKind::kMap, mark, tag, "");
  }
  void OnMapEnd() override { Pop(); }

 private:
  enum class NodeKind { kNull, kAlias, kScalar, kList, kMap };
  enum class FrameKind { kMap, kList, kRow };
  struct Frame {
    FrameKind kind = FrameKind::kMap;
    std::string key;  // dotted key of the mapping or list ("" = top level)
    // kMap: a key was read, its value comes next.
    bool have_key = false;
    std::string pending_key;
    int pending_line = 0;
    YamlEntry* list = nullptr;  // kList, kRow: the entry being filled
    bool flow = false;          // kMap: "{...}"
    int pending_column = 0;     // 0-based column of the pending key
  };

  // yaml-cpp 0.7 reads a line of plain words in a block mapping ("just
  // words") as a key without a value; YAML has no such thing without ':'.
  bool KeyHasColon(int line, int column) const {
    if (line < 1 || static_cast<size_t>(line) > lines_->size()) return true;
    const std::string& text = (*lines_)[static_cast<size_t>(line) - 1];
    return column < 0 ||
           text.find(':', static_cast<size_t>(column)) != std::string::npos;
  }

  void Fail(int line, const std::string& key, const std::string& reason) {
    if (!status_.ok()) return;
    status_ = DataError(
        FormatLocation(yaml_->path_, line, NameForMessage(key, 100), reason));
  }

  void Pop() {
    if (ignored_depth_ > 0) {
      --ignored_depth_;
      return;
    }
    if (!stack_.empty()) stack_.pop_back();
  }

  void Node(NodeKind kind, const YAML::Mark& mark, const std::string& tag,
            const std::string& value) {
    const int line = LineOf(mark);
    if (!status_.ok()) {
      // Keep the stack balanced for Pop(); nothing else matters any more.
      if (kind == NodeKind::kList || kind == NodeKind::kMap) ++ignored_depth_;
      return;
    }
    if (stack_.empty()) {
      TopLevel(kind, line, value);
    } else if (stack_.back().kind == FrameKind::kMap) {
      if (stack_.back().have_key) {
        MapValue(kind, line, tag, value);
      } else {
        MapKey(kind, line, mark.column, value);
      }
    } else {
      ListItem(kind, line, value);
    }
    if (!status_.ok() && (kind == NodeKind::kList || kind == NodeKind::kMap)) {
      ++ignored_depth_;  // its end event is still to come
    }
  }

  void TopLevel(NodeKind kind, int line, const std::string& value) {
    switch (kind) {
      case NodeKind::kNull:  // an empty document
        return;
      case NodeKind::kMap:
        stack_.push_back(
            Frame{FrameKind::kMap, "", false, "", 0, nullptr, flow_map_, 0});
        return;
      case NodeKind::kScalar:
        Fail(line, "", "expected 'key: value', got " + QuoteForMessage(value));
        return;
      case NodeKind::kList:
        Fail(line, "", "expected 'key: value' lines, got a list");
        return;
      case NodeKind::kAlias:
        Fail(line, "", "aliases ('*name') are not supported");
        return;
    }
  }

  void MapKey(NodeKind kind, int line, int column, const std::string& value) {
    Frame& f = stack_.back();
    if (kind == NodeKind::kScalar && !value.empty()) {
      f.have_key = true;
      f.pending_key = value;
      f.pending_line = line;
      f.pending_column = column;
    } else if (kind == NodeKind::kScalar || kind == NodeKind::kNull) {
      Fail(line, "", "empty key");
    } else if (kind == NodeKind::kAlias) {
      Fail(line, "", "aliases ('*name') are not supported");
    } else {
      Fail(line, "",
           "complex keys (a list or mapping as key) are not "
           "supported");
    }
  }

  void MapValue(NodeKind kind, int line, const std::string& tag,
                const std::string& value) {
    Frame& f = stack_.back();
    f.have_key = false;
    const std::string full =
        f.key.empty() ? f.pending_key : f.key + "." + f.pending_key;
    if (kind == NodeKind::kAlias) {
      Fail(line, full, "aliases ('*name') are not supported");
      return;
    }
    if (kind == NodeKind::kNull && !f.flow &&
        !KeyHasColon(f.pending_line, f.pending_column)) {
      Fail(f.pending_line, "",
           "expected 'key: value', got " + QuoteForMessage(f.pending_key));
      return;
    }
    auto [it, inserted] = yaml_->entries_.emplace(full, YamlEntry());
    if (!inserted) {
      Fail(f.pending_line, full,
           "duplicated key (also at line " + std::to_string(it->second.line) +
               ")");
      return;
    }
    YamlEntry& entry = it->second;
    entry.line = f.pending_line;
    entry.tag = ShortTag(tag);
    switch (kind) {
      case NodeKind::kNull:
      case NodeKind::kAlias:
        entry.kind = YamlEntry::Kind::kEmpty;
        return;
      case NodeKind::kScalar:
        entry.kind = YamlEntry::Kind::kScalar;
        entry.scalar = value;
        return;
      case NodeKind::kMap:
        entry.kind = YamlEntry::Kind::kMapping;
        if (stack_.size() > static_cast<size_t>(YamlLite::kMaxDepth)) {
          Fail(line, full,
               "mappings nested deeper than " +
                   std::to_string(YamlLite::kMaxDepth) +
                   " levels are not supported");
          return;
        }
        stack_.push_back(
            Frame{FrameKind::kMap, full, false, "", 0, nullptr, flow_map_, 0});
        return;
      case NodeKind::kList:
        entry.kind = YamlEntry::Kind::kList;
        stack_.push_back(
            Frame{FrameKind::kList, full, false, "", 0, &entry, false, 0});
        return;
    }
  }

  void ListItem(NodeKind kind, int line, const std::string& value) {
    Frame& f = stack_.back();
    YamlEntry& entry = *f.list;
    const bool row = f.kind == FrameKind::kRow;
    switch (kind) {
      case NodeKind::kScalar:
        if (!row && !entry.row_sizes.empty()) {
          Fail(line, f.key, "a list mixing values and lists");
          return;
        }
        entry.items.push_back(value);
        entry.item_lines.push_back(line);
        if (row) ++entry.row_sizes.back();
        return;
      case NodeKind::kNull:
        Fail(line, f.key, "empty list item");
        return;
      case NodeKind::kAlias:
        Fail(line, f.key, "aliases ('*name') are not supported");
        return;
      case NodeKind::kMap:
        Fail(line, f.key, "lists of mappings are not supported");
        return;
      case NodeKind::kList:
        if (row) {
          Fail(line, f.key,
               "lists nested deeper than two levels are not supported");
          return;
        }
        if (!entry.items.empty() && entry.row_sizes.empty()) {
          Fail(line, f.key, "a list mixing values and lists");
          return;
        }
        entry.row_sizes.push_back(0);
        stack_.push_back(
            Frame{FrameKind::kRow, f.key, false, "", 0, &entry, false, 0});
        return;
    }
  }

  YamlLite* yaml_;
  const std::vector<std::string>* lines_;
  bool flow_map_ = false;  // style of the mapping being opened
  Status status_;
  std::vector<Frame> stack_;
  int documents_ = 0;
  int ignored_depth_ = 0;
};

StatusOr<YamlLite> YamlLite::ReadFile(const std::string& path) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxFileBytes) {
    return DataError(FormatLocation(
        path, 0, "",
        "file of " + std::to_string(size) +
            " bytes is too large for a calibration file (limit 1 MiB)"));
  }
  PGLOC_ASSIGN_OR_RETURN(LineReader reader, LineReader::Open(path));
  // The text for yaml-cpp, line by line as LineReader counts lines (UTF-8
  // byte-order mark and '\r' removed), so yaml-cpp's marks are our lines.
  std::vector<std::string> lines;
  std::string text;
  std::string line;
  Status status;
  while (reader.NextText(&line, &status)) {
    const int n = reader.line_number();
    if (n == 1 &&
        (line.rfind("\xff\xfe", 0) == 0 || line.rfind("\xfe\xff", 0) == 0)) {
      return DataError(FormatLocation(
          path, n, "", "UTF-16 or UTF-32 text: save the file as UTF-8"));
    }
    // OpenCV FileStorage writes "%YAML:1.0", which is no YAML directive.
    if (line.rfind("%YAML:", 0) == 0) line[5] = ' ';
    text += line;
    text += '\n';
    lines.push_back(line);
    if (text.size() > kMaxFileBytes) {  // a FIFO or a growing file
      return DataError(FormatLocation(
          path, n, "", "too large for a calibration file (limit 1 MiB)"));
    }
  }
  PGLOC_RETURN_IF_ERROR(status);
  // yaml-cpp 0.7 takes a quote left open before the final line breaks for a
  // multi-line scalar; without them it reports "illegal EOF in scalar".
  while (!text.empty() &&
         (text.back() == '\n' || text.back() == ' ' || text.back() == '\t')) {
    text.pop_back();
  }

  YamlLite yaml(path);
  YamlLiteBuilder builder(&yaml, &lines);
  // yaml-cpp reports errors by exceptions; none leaves this function.
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    while (builder.status().ok() && parser.HandleNextDocument(builder)) {
    }
  } catch (const YAML::Exception& e) {
    // A syntax error is the cause of whatever the builder saw before it.
    const int n = LineOf(e.mark);
    std::string reason = "YAML syntax error";
    if (e.mark.column >= 0) {
      reason += " at column " + std::to_string(e.mark.column + 1);
    }
    // yaml-cpp's wording of the commonest damage, in the words of the file.
    std::string what = e.msg;
    if (what == "end of sequence flow not found") {
      what = "a list '[' is not closed with ']'";
    } else if (what == "end of map flow not found") {
      what = "a mapping '{' is not closed with '}'";
    } else if (what == "illegal EOF in scalar") {
      what = "unterminated quote";
    }
    reason += ": " + NameForMessage(what, 200);
    if (n >= 1 && static_cast<size_t>(n) <= lines.size() &&
        LeadingWhitespaceHasTab(lines[static_cast<size_t>(n) - 1])) {
      reason += " (tab in indentation: YAML allows spaces only)";
    }
    return DataError(FormatLocation(path, n, "", reason));
  } catch (const std::exception& e) {
    return DataError(FormatLocation(
        path, 0, "", "YAML reader failed: " + NameForMessage(e.what(), 200)));
  } catch (...) {
    return DataError(FormatLocation(path, 0, "", "YAML reader failed"));
  }
  if (!builder.status().ok()) return builder.status();
  return yaml;
}

const YamlEntry* YamlLite::Find(const std::string& key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second;
}

Status YamlLite::ErrorAt(const std::string& key,
                         const std::string& reason) const {
  const YamlEntry* entry = Find(key);
  return DataError(FormatLocation(path_, entry == nullptr ? 0 : entry->line,
                                  NameForMessage(key, 100), reason));
}

StatusOr<std::string> YamlLite::String(const std::string& key) const {
  const YamlEntry* entry = Find(key);
  if (entry == nullptr) return ErrorAt(key, "required key not found");
  switch (entry->kind) {
    case YamlEntry::Kind::kScalar:
      break;
    case YamlEntry::Kind::kEmpty:
      return ErrorAt(key, "required value is empty");
    case YamlEntry::Kind::kList:
      return ErrorAt(key, "expected a single value, got a list");
    case YamlEntry::Kind::kMapping:
      return ErrorAt(key, "expected a single value, got a mapping");
  }
  if (TrimBlanks(entry->scalar).empty()) {
    return ErrorAt(key, "required value is empty");
  }
  return entry->scalar;
}

StatusOr<double> YamlLite::Double(const std::string& key) const {
  PGLOC_ASSIGN_OR_RETURN(std::string text, String(key));
  double v = 0.0;
  std::string reason;
  if (!ParseFiniteDouble(text, &v, &reason)) return ErrorAt(key, reason);
  return v;
}

StatusOr<int> YamlLite::Int(const std::string& key) const {
  PGLOC_ASSIGN_OR_RETURN(std::string text, String(key));
  int v = 0;
  std::string reason;
  if (!ParseInt(text, &v, &reason)) return ErrorAt(key, reason);
  return v;
}

namespace {

// Items of a flat list entry, with the checks shared by DoubleList and
// IntList.
template <typename T, typename ParseFn>
StatusOr<std::vector<T>> ParseList(const YamlLite& yaml, const std::string& key,
                                   size_t count, const ParseFn& parse) {
  const YamlEntry* entry = yaml.Find(key);
  if (entry == nullptr) return yaml.ErrorAt(key, "required key not found");
  if (entry->kind != YamlEntry::Kind::kList) {
    return yaml.ErrorAt(key, "expected a list '[...]'");
  }
  if (!entry->row_sizes.empty()) {
    return yaml.ErrorAt(key, "expected a list of values, got a list of lists");
  }
  if (count > 0 && entry->items.size() != count) {
    return yaml.ErrorAt(key, "expected " + std::to_string(count) +
                                 " values, got " +
                                 std::to_string(entry->items.size()));
  }
  std::vector<T> out(entry->items.size());
  for (size_t i = 0; i < entry->items.size(); ++i) {
    std::string reason;
    if (!parse(entry->items[i], &out[i], &reason)) {
      return DataError(FormatLocation(
          yaml.path(), entry->item_lines[i], NameForMessage(key, 100),
          "item " + std::to_string(i + 1) + ": " + reason));
    }
  }
  return out;
}

bool ParseDoubleItem(const std::string& s, double* v, std::string* r) {
  return ParseFiniteDouble(s, v, r);
}

}  // namespace

StatusOr<std::vector<double>> YamlLite::DoubleList(const std::string& key,
                                                   size_t count) const {
  return ParseList<double>(*this, key, count, ParseDoubleItem);
}

StatusOr<std::vector<int>> YamlLite::IntList(const std::string& key,
                                             size_t count) const {
  return ParseList<int>(*this, key, count,
                        [](const std::string& s, int* v, std::string* r) {
                          return ParseInt(s, v, r);
                        });
}

StatusOr<YamlMatrix> YamlLite::Matrix(const std::string& key, int rows,
                                      int cols) const {
  const YamlEntry* entry = Find(key);
  if (entry == nullptr) return ErrorAt(key, "required key not found");
  YamlMatrix m;
  if (entry->kind == YamlEntry::Kind::kMapping) {
    // OpenCV FileStorage: rows, cols, dt, data.
    for (const auto& [field, out] :
         {std::pair<const char*, int*>{"rows", &m.rows},
          std::pair<const char*, int*>{"cols", &m.cols}}) {
      PGLOC_ASSIGN_OR_RETURN(int v, Int(key + "." + field));
      if (v < 1 || v > 1000) {
        return ErrorAt(key + "." + field,
                       "must be in [1, 1000], got " + std::to_string(v));
      }
      *out = v;
    }
    if (Has(key + ".dt")) {
      PGLOC_ASSIGN_OR_RETURN(std::string dt, String(key + ".dt"));
      if (dt.size() != 1 ||
          std::string_view("dfiswuc").find(dt[0]) == std::string::npos) {
        return ErrorAt(key + ".dt",
                       "expected a one-channel type ('d', 'f', 'i', 's', "
                       "'w', 'u' or 'c'), got " +
                           QuoteForMessage(dt));
      }
    }
    PGLOC_ASSIGN_OR_RETURN(
        std::vector<double> data,
        DoubleList(key + ".data",
                   static_cast<size_t>(m.rows) * static_cast<size_t>(m.cols)));
    m.data = std::move(data);
  } else if (entry->kind == YamlEntry::Kind::kList) {
    if (entry->items.empty()) return ErrorAt(key, "empty matrix");
    if (entry->row_sizes.empty()) {
      m.rows = 1;
      m.cols = static_cast<int>(entry->items.size());
    } else {
      m.rows = static_cast<int>(entry->row_sizes.size());
      m.cols = static_cast<int>(entry->row_sizes[0]);
      size_t first = 0;
      for (size_t r = 0; r < entry->row_sizes.size(); ++r) {
        if (entry->row_sizes[r] != entry->row_sizes[0] ||
            entry->row_sizes[r] == 0) {
          const int line = first < entry->item_lines.size()
                               ? entry->item_lines[first]
                               : entry->line;
          return DataError(FormatLocation(
              path_, line, NameForMessage(key, 100),
              "row " + std::to_string(r + 1) + " has " +
                  std::to_string(entry->row_sizes[r]) + " values, row 1 has " +
                  std::to_string(entry->row_sizes[0])));
        }
        first += entry->row_sizes[r];
      }
    }
    m.data.resize(entry->items.size());
    for (size_t i = 0; i < entry->items.size(); ++i) {
      std::string reason;
      if (!ParseFiniteDouble(entry->items[i], &m.data[i], &reason)) {
        const size_t c = static_cast<size_t>(m.cols);
        return DataError(FormatLocation(
            path_, entry->item_lines[i], NameForMessage(key, 100),
            "row " + std::to_string(i / c + 1) + ", column " +
                std::to_string(i % c + 1) + ": " + reason));
      }
    }
  } else {
    return ErrorAt(key,
                   "expected a matrix (a list of rows '[[...], ...]' or an "
                   "!!opencv-matrix), got " +
                       std::string(entry->kind == YamlEntry::Kind::kEmpty
                                       ? "nothing"
                                       : "a single value"));
  }
  if ((rows > 0 && m.rows != rows) || (cols > 0 && m.cols != cols)) {
    return ErrorAt(key, "expected a " + std::to_string(rows) + "x" +
                            std::to_string(cols) + " matrix, got " +
                            std::to_string(m.rows) + "x" +
                            std::to_string(m.cols));
  }
  return m;
}

}  // namespace pgloc
