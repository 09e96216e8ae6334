#include "io/yaml_lite.h"

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <system_error>

#include "io/csv_table.h"
#include "io/format_util.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

bool IsSpace(char c) { return c == ' ' || c == '\t'; }

// A quote opens a quoted scalar only where a scalar may start.
bool QuoteMayOpen(std::string_view line, size_t i) {
  if (i == 0) return true;
  const char p = line[i - 1];
  return IsSpace(p) || p == '[' || p == ',';
}

// The line without its comment. Returns false for an unterminated quote.
bool StripComment(std::string_view line, std::string_view* out) {
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote != 0) {
      if (c == quote) quote = 0;
      continue;
    }
    if ((c == '\'' || c == '"') && QuoteMayOpen(line, i)) {
      quote = c;
    } else if (c == '#' && (i == 0 || IsSpace(line[i - 1]))) {
      *out = line.substr(0, i);
      return true;
    }
  }
  *out = line;
  return quote == 0;
}

// Value of a scalar token: quotes removed. Returns false (with *reason) for
// a construct outside the subset.
bool ScalarValue(std::string_view raw, std::string* value,
                 std::string* reason) {
  raw = TrimBlanks(raw);
  if (raw.empty()) {
    value->clear();
    return true;
  }
  const char c = raw.front();
  if (c == '\'' || c == '"') {
    const size_t close = raw.find(c, 1);
    if (close == std::string_view::npos) {
      *reason = "unterminated quote";
      return false;
    }
    if (!TrimBlanks(raw.substr(close + 1)).empty()) {
      *reason = "text after the closing quote: " + QuoteForMessage(raw);
      return false;
    }
    *value = std::string(raw.substr(1, close - 1));
    return true;
  }
  if (c == '{') {
    *reason = "flow mappings ('{...}') are not supported";
    return false;
  }
  if (c == '[') {
    *reason = "nested lists are not supported";
    return false;
  }
  if (c == '|' || c == '>') {
    *reason = "block scalars ('|', '>') are not supported";
    return false;
  }
  if (c == '&' || c == '*' || c == '!') {
    *reason =
        "anchors, aliases and tags are not supported: " + QuoteForMessage(raw);
    return false;
  }
  *value = std::string(raw);
  return true;
}

}  // namespace

// Line-by-line parser; a friend of YamlLite to fill its entries.
class YamlLiteParser {
 public:
  explicit YamlLiteParser(YamlLite* yaml) : yaml_(yaml) {}

  Status Line(std::string_view raw, int n) {
    if (raw.find('\0') != std::string_view::npos) {
      return Error(n, "", "NUL byte: not a text file");
    }
    std::string_view line;
    // Inside an open flow list ContinueList strips comments itself (a '#'
    // in a quoted item is not a comment).
    if (list_ != nullptr) return ContinueList(raw, n);
    if (!StripComment(raw, &line)) return Error(n, "", "unterminated quote");
    if (TrimBlanks(line).empty()) return Status::Ok();
    if (line.front() == '%') return Status::Ok();  // directive
    const std::string_view trimmed = TrimBlanks(line);
    if (line.front() != ' ' && (trimmed == "---" || trimmed == "...")) {
      return Status::Ok();
    }
    size_t indent = 0;
    while (indent < line.size() && IsSpace(line[indent])) {
      if (line[indent] == '\t') {
        return Error(n, "", "tab in indentation (YAML allows spaces only)");
      }
      ++indent;
    }
    const std::string_view content = line.substr(indent);
    if (content.front() == '-' &&
        (content.size() == 1 || IsSpace(content[1]))) {
      return BlockItem(content.substr(1), static_cast<int>(indent), n);
    }
    return KeyLine(content, static_cast<int>(indent), n);
  }

  Status Finish(int last_line) {
    if (list_ != nullptr) {
      return Error(last_line, list_key_,
                   "list opened at line " + std::to_string(list_->line) +
                       " is not closed with ']'");
    }
    return Status::Ok();
  }

 private:
  struct Open {
    int indent = 0;
    std::string key;         // dotted
    bool container = false;  // value was empty: children or items may follow
  };

  Status Error(int line, const std::string& key, const std::string& reason) {
    return DataError(
        FormatLocation(yaml_->path_, line, NameForMessage(key, 100), reason));
  }

  Status KeyLine(std::string_view content, int indent, int n) {
    // The key ends at the first ':' followed by a space or the end.
    size_t colon = std::string_view::npos;
    for (size_t i = 0; i < content.size(); ++i) {
      if (content[i] == ':' &&
          (i + 1 == content.size() || IsSpace(content[i + 1]))) {
        colon = i;
        break;
      }
    }
    if (colon == std::string_view::npos) {
      return Error(n, "",
                   "expected 'key: value', got " + QuoteForMessage(content));
    }
    std::string key;
    std::string reason;
    const std::string_view raw_key = TrimBlanks(content.substr(0, colon));
    if (raw_key.empty()) return Error(n, "", "empty key");
    if (raw_key.front() == '[' || raw_key.front() == '{' ||
        raw_key.front() == '?') {
      return Error(n, "", "complex keys are not supported");
    }
    if (!ScalarValue(raw_key, &key, &reason)) return Error(n, "", reason);
    while (!stack_.empty() && stack_.back().indent >= indent) stack_.pop_back();
    std::string full = key;
    if (!stack_.empty()) {
      const Open& parent = stack_.back();
      if (!parent.container) {
        return Error(n, key,
                     "unexpected indentation: key '" +
                         NameForMessage(parent.key, 100) +
                         "' already has a value");
      }
      YamlEntry& p = yaml_->entries_[parent.key];
      if (p.kind == YamlEntry::Kind::kList) {
        return Error(n, key,
                     "key under list '" + NameForMessage(parent.key, 100) +
                         "' (a list of "
                         "mappings is not supported)");
      }
      p.kind = YamlEntry::Kind::kMapping;
      full = parent.key + "." + key;
    }
    auto [it, inserted] = yaml_->entries_.emplace(full, YamlEntry());
    if (!inserted) {
      return Error(n, full,
                   "duplicated key (also at line " +
                       std::to_string(it->second.line) + ")");
    }
    YamlEntry& entry = it->second;
    entry.line = n;
    const std::string_view value = TrimBlanks(content.substr(colon + 1));
    stack_.push_back(Open{indent, full, value.empty()});
    if (value.empty()) return Status::Ok();
    if (value.front() == '[') {
      entry.kind = YamlEntry::Kind::kList;
      list_ = &entry;
      list_key_ = full;
      item_.clear();
      item_line_ = n;
      quote_ = 0;
      return ContinueList(value.substr(1), n);
    }
    if (!ScalarValue(value, &entry.scalar, &reason)) {
      return Error(n, full, reason);
    }
    entry.kind = YamlEntry::Kind::kScalar;
    return Status::Ok();
  }

  Status BlockItem(std::string_view rest, int indent, int n) {
    while (!stack_.empty() && stack_.back().indent > indent) stack_.pop_back();
    if (stack_.empty() || !stack_.back().container) {
      return Error(n, "", "list item '-' without a key above it");
    }
    const std::string& key = stack_.back().key;
    YamlEntry& entry = yaml_->entries_[key];
    if (entry.kind == YamlEntry::Kind::kMapping) {
      return Error(n, key, "list item inside a mapping");
    }
    std::string value;
    std::string reason;
    const std::string_view item = TrimBlanks(rest);
    if (item.empty()) return Error(n, key, "empty list item");
    const bool quoted = item.front() == '\'' || item.front() == '"';
    if (!quoted &&
        (item.front() == '-' || item.find(": ") != std::string_view::npos ||
         item.back() == ':')) {
      return Error(n, key,
                   "nested lists and mappings in lists are not "
                   "supported");
    }
    if (!ScalarValue(item, &value, &reason)) return Error(n, key, reason);
    entry.kind = YamlEntry::Kind::kList;
    entry.items.push_back(value);
    entry.item_lines.push_back(n);
    return Status::Ok();
  }

  // Consumes list text up to and including ']'.
  Status ContinueList(std::string_view text, int n) {
    for (size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      if (quote_ != 0) {
        item_ += c;
        if (c == quote_) quote_ = 0;
        continue;
      }
      if (c == '#' && (i == 0 || IsSpace(text[i - 1]))) break;  // comment
      if ((c == '\'' || c == '"') && TrimBlanks(item_).empty()) {
        quote_ = c;
        item_line_ = n;
        item_ += c;
      } else if (c == ',' || c == ']') {
        const std::string_view item = TrimBlanks(item_);
        if (item.empty()) {
          // "[]" is an empty list; any other empty item is an error.
          if (!(c == ']' && list_->items.empty())) {
            return Error(n, list_key_, "empty list item");
          }
        } else {
          std::string value;
          std::string reason;
          if (!ScalarValue(item, &value, &reason)) {
            return Error(item_line_, list_key_, reason);
          }
          list_->items.push_back(value);
          list_->item_lines.push_back(item_line_);
        }
        item_.clear();
        if (c == ']') {
          list_ = nullptr;
          std::string_view after;
          if (!StripComment(text.substr(i + 1), &after) ||
              !TrimBlanks(after).empty()) {
            return Error(n, list_key_,
                         "text after the closing ']': " +
                             QuoteForMessage(TrimBlanks(text.substr(i + 1))));
          }
          return Status::Ok();
        }
      } else if (c == '[' || c == '{') {
        return Error(n, list_key_,
                     "nested lists and mappings in lists are "
                     "not supported");
      } else {
        if (TrimBlanks(item_).empty() && !IsSpace(c)) item_line_ = n;
        item_ += c;
      }
    }
    if (quote_ != 0) return Error(n, list_key_, "unterminated quote");
    item_ += ' ';  // a line break inside a list separates like a space
    return Status::Ok();
  }

  YamlLite* yaml_;
  std::vector<Open> stack_;
  // Open flow list, if any.
  YamlEntry* list_ = nullptr;
  std::string list_key_;
  std::string item_;
  int item_line_ = 0;
  char quote_ = 0;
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
  StatusOr<LineReader> reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  YamlLite yaml(path);
  YamlLiteParser parser(&yaml);
  std::string line;
  Status status;
  while (reader->Next(&line, &status)) {
    PGLOC_RETURN_IF_ERROR(parser.Line(line, reader->line_number()));
  }
  if (!status.ok()) return status;
  PGLOC_RETURN_IF_ERROR(parser.Finish(reader->line_number()));
  return yaml;
}

const YamlEntry* YamlLite::Find(const std::string& key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second;
}

Status YamlLite::ErrorAt(const std::string& key,
                         const std::string& reason) const {
  const YamlEntry* entry = Find(key);
  return DataError(
      FormatLocation(path_, entry == nullptr ? 0 : entry->line, key, reason));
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
  StatusOr<std::string> text = String(key);
  if (!text.ok()) return text.status();
  double v = 0.0;
  std::string reason;
  if (!ParseFiniteDouble(*text, &v, &reason)) return ErrorAt(key, reason);
  return v;
}

StatusOr<int> YamlLite::Int(const std::string& key) const {
  StatusOr<std::string> text = String(key);
  if (!text.ok()) return text.status();
  int v = 0;
  std::string reason;
  if (!ParseInt(*text, &v, &reason)) return ErrorAt(key, reason);
  return v;
}

namespace {

// Items of a list entry, with the checks shared by DoubleList and IntList.
template <typename T, typename ParseFn>
StatusOr<std::vector<T>> ParseList(const YamlLite& yaml, const std::string& key,
                                   size_t count, const ParseFn& parse) {
  const YamlEntry* entry = yaml.Find(key);
  if (entry == nullptr) return yaml.ErrorAt(key, "required key not found");
  if (entry->kind != YamlEntry::Kind::kList) {
    return yaml.ErrorAt(key, "expected a list '[...]'");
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
      return DataError(
          FormatLocation(yaml.path(), entry->item_lines[i], key,
                         "item " + std::to_string(i + 1) + ": " + reason));
    }
  }
  return out;
}

}  // namespace

StatusOr<std::vector<double>> YamlLite::DoubleList(const std::string& key,
                                                   size_t count) const {
  return ParseList<double>(*this, key, count,
                           [](const std::string& s, double* v, std::string* r) {
                             return ParseFiniteDouble(s, v, r);
                           });
}

StatusOr<std::vector<int>> YamlLite::IntList(const std::string& key,
                                             size_t count) const {
  return ParseList<int>(*this, key, count,
                        [](const std::string& s, int* v, std::string* r) {
                          return ParseInt(s, v, r);
                        });
}

}  // namespace pgloc
