#include "commands/cli.h"

#include <algorithm>
#include <cstdlib>

namespace pgloc {

std::string CleanDefault(const std::string& type, const std::string& value) {
  if (type == "double") {
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end != value.c_str() && *end == '\0') return ShortestDecimal(v);
    return value;
  }
  if (type == "string") return value.empty() ? "\"\"" : value;
  return value;
}

namespace {

constexpr size_t kWidth = 80;
constexpr size_t kDescriptionColumn = 30;

// Appends `text` word-wrapped into [column, kWidth), continuing lines
// indented to `column`; `line` holds what is already on the current line.
void AppendWrapped(const std::string& text, size_t column, std::string* line,
                   std::string* out) {
  size_t pos = 0;
  while (pos < text.size()) {
    size_t next = text.find(' ', pos);
    if (next == std::string::npos) next = text.size();
    const std::string word = text.substr(pos, next - pos);
    pos = next + 1;
    if (word.empty()) continue;
    const bool at_start = line->size() <= column;
    if (!at_start && line->size() + 1 + word.size() > kWidth) {
      *out += *line + "\n";
      *line = std::string(column, ' ');
    }
    if (line->size() > column) *line += " ";
    *line += word;
  }
  *out += *line + "\n";
  line->clear();
}

}  // namespace

std::string FormatFlagHelp(const std::vector<FlagHelp>& flags,
                           const std::vector<std::string>& topic_order) {
  std::vector<std::string> topics = topic_order;
  for (const FlagHelp& f : flags) {
    if (std::find(topics.begin(), topics.end(), f.topic) == topics.end())
      topics.push_back(f.topic);
  }
  std::string out;
  for (const std::string& topic : topics) {
    bool any = false;
    for (const FlagHelp& f : flags) {
      if (f.topic != topic) continue;
      if (!any) out += (out.empty() ? "" : "\n") + topic + ":\n";
      any = true;
      std::string line = "  --" + f.name;
      line += f.type == "bool" ? " (" + f.default_value + ")"
                               : "=" + CleanDefault(f.type, f.default_value);
      if (line.size() + 1 >= kDescriptionColumn) {
        out += line + "\n";
        line.clear();
      }
      line.resize(kDescriptionColumn, ' ');
      std::string text = f.description;
      if (f.range) text += " [" + RangeText(*f.range) + "]";
      AppendWrapped(text, kDescriptionColumn, &line, &out);
    }
  }
  return out;
}

int EditDistance(const std::string& a, const std::string& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] =
          std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::string SuggestName(const std::string& name,
                        const std::vector<std::string>& candidates) {
  const int limit = name.size() <= 4 ? 1 : name.size() <= 8 ? 2 : 3;
  std::string best;
  int best_distance = limit + 1;
  for (const std::string& c : candidates) {
    const int d = EditDistance(name, c);
    // Equal distances: the candidate of the typed length (a swap or a
    // wrong letter, "modle" -> "model" rather than "mode").
    const auto len_diff = [&](const std::string& x) {
      return x.size() > name.size() ? x.size() - name.size()
                                    : name.size() - x.size();
    };
    if (d < best_distance ||
        (d == best_distance && !best.empty() && len_diff(c) < len_diff(best))) {
      best = c;
      best_distance = d;
    }
  }
  if (!best.empty()) return best;
  if (name.size() >= 3) {
    for (const std::string& c : candidates)
      if (c.compare(0, name.size(), name) == 0) return c;
  }
  return "";
}

std::string FlagRangeError(const std::string& flag, double value,
                           const ValueRange& range) {
  std::string error;
  if (CheckRange("--" + flag, value, range, &error)) return "";
  return error;
}

}  // namespace pgloc
