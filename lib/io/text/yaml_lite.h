// The YAML reader of the calibration files, on yaml-cpp: pgloc's stereo/
// calib.yaml, the EuRoC/ASL sensor.yaml, Kalibr's camchain.yaml and OpenCV
// FileStorage calibrations (cv::FileStorage ... << "K1" << K1 ...).
//
// The file is read into a flat table of dotted keys, so that the readers ask
// for "T_BS.data" or "cam1.T_cn_cnm1" and every value keeps the line it was
// written on (yaml-cpp's Mark):
//     T_BS:
//       rows: 4        -> key "T_BS.rows", a scalar, line 2
// - values: scalars (plain or quoted, as yaml-cpp reads them), lists of
//   scalars (flow "[a, b]" or block "- a"), lists of lists of scalars
//   (Kalibr's "T_cn_cnm1: [[...], ...]" or "- [...]" rows), mappings (their
//   keys become dotted keys); explicit tags are kept ("!!opencv-matrix");
// - OpenCV's "%YAML:1.0" first line (not a YAML 1.x directive) is read as
//   "%YAML 1.0".
// Refused (DataError "file:line: ..."): YAML syntax errors (yaml-cpp's
// message and column), tabs in indentation, NUL bytes, UTF-16/32 text, a
// top level that is not a mapping, a duplicated key, complex (non-scalar)
// keys, aliases ("*a"), lists of mappings, lists nested deeper than two
// levels, more than one document, mappings nested deeper than 32 levels,
// and files over 1 MiB. No yaml-cpp exception leaves this module.
// Errors about a value use FormatLocation with the dotted key as the column:
// "sensor.yaml:12: column 'T_BS.data': item 5: not a number: 'x'".
#ifndef PGLOC_IO_TEXT_YAML_LITE_H_
#define PGLOC_IO_TEXT_YAML_LITE_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"

namespace pgloc {

struct YamlEntry {
  enum class Kind {
    kEmpty,    // "key:" with nothing under it (or "~", "null")
    kScalar,   // "key: value"
    kList,     // list of scalars, or list of lists of scalars
    kMapping,  // "key:" with indented keys under it (or "{...}")
  };
  Kind kind = Kind::kEmpty;
  int line = 0;                    // 1-based line of the key
  std::string scalar;              // kScalar: the value, quotes removed
  std::vector<std::string> items;  // kList: the items (row after row)
  std::vector<int> item_lines;     // kList: the line of each item
  // kList of lists: the number of items of each inner list (items holds
  // them concatenated); empty for a flat list of scalars.
  std::vector<size_t> row_sizes;
  // Explicit tag of the value with yaml-cpp's "tag:yaml.org,2002:" written
  // "!!" ("!!opencv-matrix"); empty if none.
  std::string tag;
};

// A matrix read by YamlLite::Matrix, row-major.
struct YamlMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> data;  // rows * cols values
  double at(int r, int c) const {
    return data[static_cast<size_t>(r) * static_cast<size_t>(cols) +
                static_cast<size_t>(c)];
  }
};

class YamlLite {
 public:
  static constexpr size_t kMaxFileBytes = 1 << 20;
  static constexpr int kMaxDepth = 32;

  // Reads and parses `path` (NotFoundError if missing, DataError if it is
  // refused, see above). The path as given is used in messages.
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
  // A flat list of numbers; `count` > 0 requires exactly that many items.
  StatusOr<std::vector<double>> DoubleList(const std::string& key,
                                           size_t count) const;
  StatusOr<std::vector<int>> IntList(const std::string& key,
                                     size_t count) const;
  // A matrix of finite numbers, given as
  // - a list of lists, one inner list per row, all of one length (Kalibr);
  // - a flat list: one row;
  // - a mapping with rows, cols (integers in [1, 1000]), data (a flat list
  //   of rows * cols numbers) and optional dt (OpenCV's !!opencv-matrix: a
  //   one-channel type, "d", "f", "i", "s", "w", "u" or "c").
  // `rows` / `cols` > 0 require that size (0: any).
  StatusOr<YamlMatrix> Matrix(const std::string& key, int rows = 0,
                              int cols = 0) const;

  // DataError "file:line: column 'key': reason" (no line if key is absent).
  Status ErrorAt(const std::string& key, const std::string& reason) const;

 private:
  friend class YamlLiteBuilder;
  explicit YamlLite(std::string path) : path_(std::move(path)) {}

  std::string path_;
  std::map<std::string, YamlEntry> entries_;
};

}  // namespace pgloc

#endif  // PGLOC_IO_TEXT_YAML_LITE_H_
