// A tiny reader for the simple YAML of calibration files: our stereo/
// calib.yaml and the EuRoC/ASL sensor.yaml. Not a YAML implementation; it
// reads exactly this subset and refuses the rest with file and line:
// - "key: value" lines, nested by indentation (spaces only) into dotted keys:
//     T_BS:
//       rows: 4        -> key "T_BS.rows"
// - values: plain scalars, '...' / "..." quoted scalars (no escapes are
//   interpreted), flow lists "[a, b, c]" that may span lines, and block lists
//   of scalars ("- item" lines under a key with an empty value);
// - '#' comments (at the start of a line or after a space, outside quotes),
//   blank lines, "%YAML" directives and "---" / "..." markers are skipped.
// Refused (DataError "file:line: ..."): tabs in indentation, a line that is
// not "key: value" nor a list item, a duplicated key, an unterminated quote
// or list, nested lists, flow mappings "{...}", block scalars ("|", ">"),
// anchors, aliases and tags, and files over 1 MiB.
// Errors about a value use FormatLocation with the dotted key as the column:
// "sensor.yaml:12: column 'T_BS.data': item 5: not a number: 'x'".
#ifndef PGLOC_IO_YAML_LITE_H_
#define PGLOC_IO_YAML_LITE_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace pgloc {

struct YamlEntry {
  enum class Kind {
    kEmpty,    // "key:" with nothing under it
    kScalar,   // "key: value"
    kList,     // flow or block list of scalars
    kMapping,  // "key:" with indented keys under it
  };
  Kind kind = Kind::kEmpty;
  int line = 0;                    // 1-based line of the key
  std::string scalar;              // kScalar: the value, quotes removed
  std::vector<std::string> items;  // kList: the items, quotes removed
  std::vector<int> item_lines;     // kList: the line of each item
};

class YamlLite {
 public:
  static constexpr size_t kMaxFileBytes = 1 << 20;

  // Reads and parses `path` (NotFoundError if missing, DataError if it is
  // not in the subset above). The path as given is used in messages.
  static StatusOr<YamlLite> ReadFile(const std::string& path);

  const std::string& path() const { return path_; }
  // Entry of a dotted key ("T_BS.data"), nullptr if absent.
  const YamlEntry* Find(const std::string& key) const;
  bool Has(const std::string& key) const { return Find(key) != nullptr; }
  const std::map<std::string, YamlEntry>& entries() const { return entries_; }

  // Required values. Errors name the file, the key's line and the key: a
  // missing key ("required key not found", no line), a list or mapping where
  // a scalar is expected, an empty value, a non-numeric or non-finite number.
  StatusOr<std::string> String(const std::string& key) const;
  StatusOr<double> Double(const std::string& key) const;
  StatusOr<int> Int(const std::string& key) const;
  // A list of numbers; `count` > 0 requires exactly that many items.
  StatusOr<std::vector<double>> DoubleList(const std::string& key,
                                           size_t count) const;
  StatusOr<std::vector<int>> IntList(const std::string& key,
                                     size_t count) const;

  // DataError "file:line: column 'key': reason" (no line if key is absent).
  Status ErrorAt(const std::string& key, const std::string& reason) const;

 private:
  friend class YamlLiteParser;
  explicit YamlLite(std::string path) : path_(std::move(path)) {}

  std::string path_;
  std::map<std::string, YamlEntry> entries_;
};

}  // namespace pgloc

#endif  // PGLOC_IO_YAML_LITE_H_
