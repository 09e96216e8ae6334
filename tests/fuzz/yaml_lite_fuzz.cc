// libFuzzer target for lib/io/text/yaml_lite (YamlLite::ReadFile on yaml-cpp
// and its typed accessors, Matrix() included). The whole input is the YAML
// file, written to a per-process scratch folder.
//
// A file it accepts must keep the promises of yaml_lite.h: every entry has
// the 1-based line of its key, lists have one line per item, keys are dotted
// paths; the typed accessors return finite numbers or readable errors. A
// refused file must give a readable data error naming the file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_util.h"
#include "io/text/yaml_lite.h"

namespace pgloc {
namespace {

// Keys the readers ask for (calib.yaml, sensor.yaml) and a few generic ones;
// the accessors are only called with fixed keys, as the readers do.
constexpr const char* kKeys[] = {"fx",
                                 "baseline",
                                 "width",
                                 "T_BS.rows",
                                 "T_BS.data",
                                 "resolution",
                                 "intrinsics",
                                 "distortion_model",
                                 "distortion_coefficients",
                                 "a",
                                 "a.b",
                                 "a.b.c",
                                 "b",
                                 "cam1.T_cn_cnm1",
                                 "cam0.intrinsics",
                                 "K1",
                                 "K1.data",
                                 "T"};

void CheckAccessors(const YamlLite& yaml, size_t allowance) {
  for (const char* key : kKeys) {
    const YamlEntry* entry = yaml.Find(key);
    PGLOC_FUZZ_CHECK(yaml.Has(key) == (entry != nullptr), key);
    const StatusOr<std::string> s = yaml.String(key);
    if (s.ok()) {
      PGLOC_FUZZ_CHECK(
          entry != nullptr && entry->kind == YamlEntry::Kind::kScalar, key);
      PGLOC_FUZZ_CHECK(!s->empty(), "String() returned an empty value");
    } else {
      fuzz::CheckReaderError(s.status(), allowance);
    }
    const StatusOr<double> d = yaml.Double(key);
    if (d.ok()) {
      PGLOC_FUZZ_CHECK(std::isfinite(*d), "Double() not finite");
    } else {
      fuzz::CheckReaderError(d.status(), allowance);
    }
    const StatusOr<int> i = yaml.Int(key);
    if (i.ok()) {
      PGLOC_FUZZ_CHECK(s.ok(), "Int() without a scalar");
    } else {
      fuzz::CheckReaderError(i.status(), allowance);
    }
    for (size_t count : {size_t{0}, size_t{2}}) {
      const StatusOr<std::vector<double>> dl = yaml.DoubleList(key, count);
      if (dl.ok()) {
        PGLOC_FUZZ_CHECK(
            entry != nullptr && entry->kind == YamlEntry::Kind::kList, key);
        PGLOC_FUZZ_CHECK(count == 0 || dl->size() == count, "list count");
        for (double v : *dl) {
          PGLOC_FUZZ_CHECK(std::isfinite(v), "DoubleList() not finite");
        }
      } else {
        fuzz::CheckReaderError(dl.status(), allowance);
      }
      const StatusOr<std::vector<int>> il = yaml.IntList(key, count);
      if (il.ok()) {
        PGLOC_FUZZ_CHECK(dl.ok() && il->size() == dl->size(),
                         "IntList() accepts what DoubleList() refuses");
      } else {
        fuzz::CheckReaderError(il.status(), allowance);
      }
    }
    for (int rows : {0, 3}) {
      const StatusOr<YamlMatrix> m = yaml.Matrix(key, rows, rows);
      if (m.ok()) {
        PGLOC_FUZZ_CHECK(
            entry != nullptr && (entry->kind == YamlEntry::Kind::kList ||
                                 entry->kind == YamlEntry::Kind::kMapping),
            key);
        PGLOC_FUZZ_CHECK(m->rows >= 1 && m->cols >= 1 &&
                             m->data.size() == static_cast<size_t>(m->rows) *
                                                   static_cast<size_t>(m->cols),
                         "matrix size");
        PGLOC_FUZZ_CHECK(rows == 0 || (m->rows == rows && m->cols == rows),
                         "matrix shape");
        for (double v : m->data) {
          PGLOC_FUZZ_CHECK(std::isfinite(v), "Matrix() not finite");
        }
      } else {
        fuzz::CheckReaderError(m.status(), allowance);
      }
    }
  }
}

void CheckEntries(const YamlLite& yaml, int max_line) {
  for (const auto& [key, entry] : yaml.entries()) {
    PGLOC_FUZZ_CHECK(yaml.Find(key) == &entry, "Find() of an entry");
    PGLOC_FUZZ_CHECK(entry.line >= 1 && entry.line <= max_line,
                     "entry line out of range");
    PGLOC_FUZZ_CHECK(entry.items.size() == entry.item_lines.size(),
                     "items and item_lines differ");
    for (int line : entry.item_lines) {
      PGLOC_FUZZ_CHECK(line >= entry.line && line <= max_line,
                       "item line out of range");
    }
    if (entry.kind != YamlEntry::Kind::kList) {
      PGLOC_FUZZ_CHECK(entry.items.empty(), "items outside a list");
      PGLOC_FUZZ_CHECK(entry.row_sizes.empty(), "rows outside a list");
    }
    size_t in_rows = 0;
    for (size_t n : entry.row_sizes) in_rows += n;
    PGLOC_FUZZ_CHECK(entry.row_sizes.empty() || in_rows == entry.items.size(),
                     "row sizes do not add up to the items");
    if (entry.kind != YamlEntry::Kind::kScalar) {
      PGLOC_FUZZ_CHECK(entry.scalar.empty(), "scalar outside a scalar");
    }
  }
}

}  // namespace
}  // namespace pgloc

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string path = pgloc::fuzz::ScratchDir() + "/fuzz.yaml";
  pgloc::fuzz::WriteFile(path, text);
  const size_t allowance = 2 * path.size();
  // Lines as LineReader counts them: one more than the '\n's unless the
  // file ends with one.
  int lines = 0;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  if (!text.empty() && text.back() != '\n') ++lines;

  const pgloc::StatusOr<pgloc::YamlLite> yaml = pgloc::YamlLite::ReadFile(path);
  if (yaml.ok()) {
    PGLOC_FUZZ_CHECK(yaml->path() == path, "path");
    pgloc::CheckEntries(*yaml, lines);
    pgloc::CheckAccessors(*yaml, allowance);
  } else {
    pgloc::fuzz::CheckReaderError(yaml.status(), allowance);
    PGLOC_FUZZ_CHECK(yaml.status().code() == pgloc::StatusCode::kDataError,
                     "a written file gave " + yaml.status().ToString());
    PGLOC_FUZZ_CHECK(
        yaml.status().message().rfind(path, 0) == 0,
        "error does not start with the file: " + yaml.status().message());
  }
  return 0;
}
