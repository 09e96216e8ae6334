// Hostile input (issue 6) for the readers added with the stereo front end:
// io/yaml_lite, io/stereo_reader (stereo/times.csv + calib.yaml),
// io/euroc_reader (data.csv + sensor.yaml), io/kitti_reader (timestamps.txt,
// oxts/data/*.txt, calib_*.txt) and the vo.csv reader of io/pgloc_reader
// (ReadVoCsv). For each: an empty file, a truncated last line, a missing
// header column or key, non-numeric and NaN/Inf values, CRLF + UTF-8 BOM
// (accepted: same result as LF), binary garbage, absurd values and
// duplicated / backwards timestamps. Errors are checked in full: file, line,
// column (or key) and reason, as the readers' headers promise.
//
// Cases for reader bugs fixed with these tests are marked "Regression":
// garbage bytes of a key or file name copied raw into a message and an
// inliers count that overflowed its int (found by the fuzz targets of
// tests/fuzz/), an infinite baseline, mount or right_T_left from
// overflowing calibration numbers (caught by the fuzz targets' invariants on
// hand-made inputs), and an oxts file whose garbage after its one record was
// silently ignored (found in review).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "io/drive/euroc_reader.h"
#include "io/drive/kitti_reader.h"
#include "io/drive/pgloc_reader.h"
#include "io/stereo/stereo_reader.h"
#include "io/text/yaml_lite.h"
#include "support/kitti_fixtures.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// String from a literal that may hold NUL bytes.
using testutil::Bytes;

// The start of a PNG file: binary garbage for a text reader.
const std::string kPngHead =
    Bytes("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x02\x80\0\0\x01\xe0\x08\x00");

std::string ToCrlf(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

std::string WithBomCrlf(const std::string& text) {
  return "\xef\xbb\xbf" + ToCrlf(text);
}

// Replaces the first `from` (which must be present) by `to`.
std::string Replace(std::string text, const std::string& from,
                    const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in: " << text;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A fresh folder per test under the system temp folder.
class HostileTest : public testutil::TempDirTest {
 protected:
  // Writes root/<name> (folders created) and returns its path.
  std::string Path(const std::string& name) const { return tmp_.Path(name); }
};

// ---------------------------------------------------------------------------
// io/yaml_lite

class YamlLiteHostileTest : public HostileTest {
 protected:
  // Parses `contents` as root/f.yaml; expects a DataError `message` with the
  // file's path in front (":line: ..." or ": ...").
  void ExpectParseError(const std::string& contents,
                        const std::string& message) {
    const std::string path = Write("f.yaml", contents);
    StatusOr<YamlLite> yaml = YamlLite::ReadFile(path);
    ASSERT_FALSE(yaml.ok()) << "accepted: " << contents;
    EXPECT_EQ(yaml.status().code(), StatusCode::kDataError);
    EXPECT_EQ(yaml.status().message(), path + message) << contents;
  }
  StatusOr<YamlLite> Parse(const std::string& contents) {
    return YamlLite::ReadFile(Write("f.yaml", contents));
  }
};

TEST_F(YamlLiteHostileTest, EmptyFileHasNoKeys) {
  for (const std::string& empty :
       {std::string(), std::string("\n\n"), std::string("# only a comment\n"),
        std::string("\xef\xbb\xbf")}) {
    StatusOr<YamlLite> yaml = Parse(empty);
    ASSERT_TRUE(yaml.ok()) << yaml.status().message();
    EXPECT_TRUE(yaml->entries().empty());
    const StatusOr<double> fx = yaml->Double("fx");
    ASSERT_FALSE(fx.ok());
    EXPECT_EQ(fx.status().message(),
              Path("f.yaml") + ": column 'fx': required key not found");
  }
}

TEST_F(YamlLiteHostileTest, TruncatedLastLine) {
  // A last line without '\n' is a line like any other.
  StatusOr<YamlLite> yaml = Parse("a: 1\nb: 2");
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  EXPECT_EQ(*yaml->Double("b"), 2.0);
  // Cut inside a flow list, a quote or after the key.
  ExpectParseError("a: 1\nl: [1, 2,\n  3",
                   ":3: YAML syntax error at column 1: a list '[' is not "
                   "closed with ']'");
  ExpectParseError("a: 1\nname: 'pinh",
                   ":2: YAML syntax error at column 12: unterminated quote");
  // yaml-cpp 0.7 alone takes a quote open before the final line breaks for
  // a multi-line scalar.
  ExpectParseError("a: 1\nname: 'pinh\n\n",
                   ":2: YAML syntax error at column 12: unterminated quote");
  yaml = Parse("a: 1\nfx:");
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  EXPECT_EQ(yaml->Double("fx").status().message(),
            Path("f.yaml") + ":2: column 'fx': required value is empty");
}

TEST_F(YamlLiteHostileTest, MissingKeyAndWrongKind) {
  StatusOr<YamlLite> yaml = Parse("T_BS:\n  rows: 4\nl: [1, 2]\n");
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  const std::string f = Path("f.yaml");
  EXPECT_EQ(yaml->DoubleList("T_BS.data", 16).status().message(),
            f + ": column 'T_BS.data': required key not found");
  EXPECT_EQ(yaml->Double("T_BS").status().message(),
            f + ":1: column 'T_BS': expected a single value, got a mapping");
  EXPECT_EQ(yaml->Double("l").status().message(),
            f + ":3: column 'l': expected a single value, got a list");
  EXPECT_EQ(yaml->DoubleList("T_BS.rows", 0).status().message(),
            f + ":2: column 'T_BS.rows': expected a list '[...]'");
  EXPECT_EQ(yaml->DoubleList("l", 3).status().message(),
            f + ":3: column 'l': expected 3 values, got 2");
}

TEST_F(YamlLiteHostileTest, NonNumeric) {
  StatusOr<YamlLite> yaml =
      Parse("fx: abc\nw: 1.5\nl: [1,\n  x]\nh: 0x10\nq: '12'\n");
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  const std::string f = Path("f.yaml");
  EXPECT_EQ(yaml->Double("fx").status().message(),
            f + ":1: column 'fx': not a number: 'abc'");
  EXPECT_EQ(yaml->Int("w").status().message(),
            f + ":2: column 'w': not an integer: '1.5'");
  // The item's own line, not the key's.
  EXPECT_EQ(yaml->DoubleList("l", 2).status().message(),
            f + ":4: column 'l': item 2: not a number: 'x'");
  EXPECT_EQ(yaml->Double("h").status().message(),
            f + ":5: column 'h': not a number: '0x10'");
  // Quotes are removed; the value is then read as a number.
  EXPECT_EQ(*yaml->Double("q"), 12.0);
}

TEST_F(YamlLiteHostileTest, NanAndInf) {
  StatusOr<YamlLite> yaml =
      Parse("a: nan\nb: .inf\nc: -Infinity\nd: 1e999\nl: [1, NaN]\n");
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  const std::string f = Path("f.yaml");
  EXPECT_EQ(yaml->Double("a").status().message(),
            f + ":1: column 'a': not a finite number: 'nan'");
  EXPECT_EQ(yaml->Double("b").status().message(),
            f + ":2: column 'b': not a finite number: '.inf'");
  EXPECT_EQ(yaml->Double("c").status().message(),
            f + ":3: column 'c': not a finite number: '-Infinity'");
  EXPECT_EQ(yaml->Double("d").status().message(),
            f + ":4: column 'd': not a finite number (out of range): '1e999'");
  EXPECT_EQ(yaml->DoubleList("l", 0).status().message(),
            f + ":5: column 'l': item 2: not a finite number: 'NaN'");
}

TEST_F(YamlLiteHostileTest, CrlfAndBomAreAccepted) {
  const std::string text =
      "%YAML:1.0\nT_BS:\n  rows: 4\n  data: [1, 2,\n         3]  # c\n"
      "name: 'a # b'\nitems:\n  - 1\n  - two\n";
  StatusOr<YamlLite> lf = Parse(text);
  ASSERT_TRUE(lf.ok()) << lf.status().message();
  StatusOr<YamlLite> crlf = Parse(WithBomCrlf(text));
  ASSERT_TRUE(crlf.ok()) << crlf.status().message();
  ASSERT_EQ(crlf->entries().size(), lf->entries().size());
  for (const auto& [key, entry] : lf->entries()) {
    const YamlEntry* other = crlf->Find(key);
    ASSERT_NE(other, nullptr) << key;
    EXPECT_EQ(other->kind, entry.kind) << key;
    EXPECT_EQ(other->line, entry.line) << key;
    EXPECT_EQ(other->scalar, entry.scalar) << key;
    EXPECT_EQ(other->items, entry.items) << key;
    EXPECT_EQ(other->item_lines, entry.item_lines) << key;
  }
  EXPECT_EQ(*crlf->Int("T_BS.rows"), 4);
  EXPECT_EQ(*crlf->DoubleList("T_BS.data", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(*crlf->String("name"), "a # b");
  EXPECT_EQ(crlf->Find("items")->items, (std::vector<std::string>{"1", "two"}));
}

TEST_F(YamlLiteHostileTest, BinaryGarbage) {
  ExpectParseError(kPngHead, ":3: NUL byte: not a text file");
  ExpectParseError("fx: 1\n" + Bytes("a: \0\n"),
                   ":2: NUL byte: not a text file");
  ExpectParseError("\xff\xfe garbage",
                   ":1: UTF-16 or UTF-32 text: save the file as UTF-8");
  ExpectParseError("\x89PNG garbage\n",
                   ":1: expected 'key: value', got '\\x89PNG garbage'");
}

TEST_F(YamlLiteHostileTest, RegressionGarbageKeyIsEscapedInMessages) {
  // Found by yaml_lite_fuzz: a key's raw bytes went into the message.
  ExpectParseError(
      "\xab"
      "a: [1, [2]]\n",
      ":1: column '\\xaba': a list mixing values and lists");
  ExpectParseError("k\x01: 1\nk\x01: 2\n",
                   ":2: column 'k\\x01': duplicated key (also at line 1)");
  // A long key is cut, not copied (yaml-cpp refuses keys over 1024
  // characters, as YAML 1.2 does).
  const std::string key(1000, 'k');
  const std::string path = Write("f.yaml", key + ": 1\n" + key + ": 2\n");
  StatusOr<YamlLite> yaml = YamlLite::ReadFile(path);
  ASSERT_FALSE(yaml.ok());
  EXPECT_EQ(yaml.status().message(),
            path + ":2: column '" + std::string(40, 'k') +
                "...': duplicated key (also at line 1)");
  // Sane keys are shown as they are.
  ExpectParseError("T_BS:\n  data: 1\n  data: 2\n",
                   ":3: column 'T_BS.data': duplicated key (also at line 2)");
}

TEST_F(YamlLiteHostileTest, AbsurdValues) {
  StatusOr<YamlLite> yaml = Parse("w: 99999999999\nl: [1, -2147483649]\n");
  ASSERT_TRUE(yaml.ok()) << yaml.status().message();
  const std::string f = Path("f.yaml");
  EXPECT_EQ(yaml->Int("w").status().message(),
            f + ":1: column 'w': integer out of range: '99999999999'");
  EXPECT_EQ(yaml->IntList("l", 2).status().message(),
            f + ":2: column 'l': item 2: integer out of range: '-2147483649'");
  // Files over 1 MiB are refused before reading.
  const std::string big(YamlLite::kMaxFileBytes + 1, '#');
  ExpectParseError(big,
                   ": file of 1048577 bytes is too large for a "
                   "calibration file (limit 1 MiB)");
}

TEST_F(YamlLiteHostileTest, ConstructsOutsideTheSubset) {
  const struct {
    const char* yaml;
    const char* message;
  } kCases[] = {
      {"a:\n\tb: 1\n",
       ":2: YAML syntax error at column 3: illegal map value (tab in "
       "indentation: YAML allows spaces only)"},
      {"just text\n", ":1: expected 'key: value', got 'just text'"},
      {"a: 1\na: 2\n", ":2: column 'a': duplicated key (also at line 1)"},
      {"a: [1, [2]]\n", ":1: column 'a': a list mixing values and lists"},
      {"a: [[1], 2]\n", ":1: column 'a': a list mixing values and lists"},
      {"a: [[[1]]]\n",
       ":1: column 'a': lists nested deeper than two levels are not "
       "supported"},
      {"a: &x 1\nb: *x\n",
       ":2: column 'b': aliases ('*name') are not supported"},
      {"a: *x\n",
       ":1: YAML syntax error at column 4: the referenced anchor is not "
       "defined"},
      {"- 1\n", ":1: expected 'key: value' lines, got a list"},
      {"a:\n  - b: 1\n", ":2: column 'a': lists of mappings are not supported"},
      {"a: 1\n  b: 2\n",
       ":2: YAML syntax error at column 4: illegal map value"},
      {"a:\n  - 1\n  b: 2\n",
       ":3: YAML syntax error at column 3: end of map not found"},
      {"a: [1,,2]\n", ":1: column 'a': empty list item"},
      {"a: [1] x\n", ":1: YAML syntax error at column 8: end of map not found"},
      {"a: 'b' c\n", ":1: YAML syntax error at column 8: end of map not found"},
      {"[a]: 1\n",
       ":1: complex keys (a list or mapping as key) are not supported"},
      {"a: 1\n---\nb: 2\n",
       ":2: a second YAML document ('---') is not supported"},
      {": 1\n", ":1: empty key"},
  };
  for (const auto& c : kCases) {
    SCOPED_TRACE(c.yaml);
    ExpectParseError(c.yaml, c.message);
  }
}

// ---------------------------------------------------------------------------
// io/stereo_reader: <drive>/stereo/times.csv and calib.yaml

const char kStereoTimes[] =
    "frame,t\n"
    "000000,10.0\n"
    "000001,10.1\n"
    "000002,10.2\n";

// Line n holds the n-th key: fx 1, fy 2, cx 3, cy 4, baseline 5, x 6, ...,
// yaw 11.
const char kStereoCalib[] =
    "fx: 718.856\n"
    "fy: 718.5\n"
    "cx: 607.1928\n"
    "cy: 185.2157\n"
    "baseline: 0.537\n"
    "x: 1.5\n"
    "y: -0.25\n"
    "z: 1.65\n"
    "roll: 0.01\n"
    "pitch: -0.02\n"
    "yaw: 0.03\n";

class StereoHostileTest : public HostileTest {
 protected:
  void SetUp() override {
    HostileTest::SetUp();
    for (const char* f : {"000000", "000001", "000002"}) {
      Write(std::string("drive/stereo/left/") + f + ".png", "png");
      Write(std::string("drive/stereo/right/") + f + ".png", "png");
    }
  }
  void WriteStereo(const std::string& times, const std::string& calib) {
    Write("drive/stereo/times.csv", times);
    Write("drive/stereo/calib.yaml", calib);
  }
  std::string drive() const { return Path("drive"); }
  std::string times() const { return Path("drive/stereo/times.csv"); }
  std::string calib() const { return Path("drive/stereo/calib.yaml"); }

  // Expects ReadPglocStereo to fail with exactly `message`.
  void ExpectError(const std::string& message,
                   StatusCode code = StatusCode::kDataError) {
    StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
    ASSERT_FALSE(seq.ok()) << "accepted, expected: " << message;
    EXPECT_EQ(seq.status().message(), message);
    EXPECT_EQ(seq.status().code(), code) << seq.status().message();
  }
};

TEST_F(StereoHostileTest, EmptyFiles) {
  WriteStereo("", kStereoCalib);
  ExpectError(times() + ": file has no data rows (no header line found)");
  WriteStereo("frame,t\n", kStereoCalib);
  ExpectError(times() + ": file has no frames (header at line 1 only)");
  WriteStereo("# comment\n\nframe,t\n\n", kStereoCalib);
  ExpectError(times() + ": file has no frames (header at line 3 only)");
  WriteStereo(kStereoTimes, "");
  ExpectError(calib() + ": column 'fx': required key not found");
}

TEST_F(StereoHostileTest, TruncatedLastLine) {
  // Cut before the t field.
  WriteStereo("frame,t\n000000,10.0\n000001", kStereoCalib);
  ExpectError(times() +
              ":3: column 't': missing field (row has 1 fields, header has "
              "2)");
  // Cut inside t: "10.1" read as "1", which goes backwards.
  WriteStereo("frame,t\n000000,10.0\n000001,1", kStereoCalib);
  ExpectError(times() +
              ":3: column 't': time not strictly increasing: '1' is not "
              "after 10 at line 2");
  // A complete last line without '\n' is fine.
  WriteStereo("frame,t\n000000,10.0\n000001,10.1", kStereoCalib);
  StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_EQ(seq->frames.size(), 2u);
  // calib.yaml cut after the last key.
  WriteStereo(kStereoTimes, Replace(kStereoCalib, "yaw: 0.03\n", "yaw:"));
  ExpectError(calib() + ":11: column 'yaw': required value is empty");
}

TEST_F(StereoHostileTest, MissingColumnOrKey) {
  WriteStereo("frame,time\n000000,10.0\n", kStereoCalib);
  ExpectError(times() + ":1: column 't': required column missing from header");
  WriteStereo("t\n10.0\n", kStereoCalib);
  ExpectError(times() +
              ":1: column 'frame': required column missing from header");
  WriteStereo(kStereoTimes, Replace(kStereoCalib, "baseline: 0.537\n", ""));
  ExpectError(calib() + ": column 'baseline': required key not found");
  // Missing files are NotFound.
  WriteStereo(kStereoTimes, kStereoCalib);
  fs::remove(times());
  ExpectError(times() + ": required file times.csv not found",
              StatusCode::kNotFound);
  fs::remove(calib());
  ExpectError(calib() +
                  ": required file calib.yaml not found (nor a "
                  "Kalibr camchain.yaml)",
              StatusCode::kNotFound);
}

TEST_F(StereoHostileTest, NonNumeric) {
  WriteStereo("frame,t\n000000,10.0\n000001,ten\n", kStereoCalib);
  ExpectError(times() + ":3: column 't': not a number: 'ten'");
  WriteStereo("frame,t\n000000,\n", kStereoCalib);
  ExpectError(times() + ":2: column 't': required value is empty");
  WriteStereo(kStereoTimes, Replace(kStereoCalib, "fy: 718.5", "fy: 718,5"));
  ExpectError(calib() + ":2: column 'fy': not a number: '718,5'");
  WriteStereo(kStereoTimes, kStereoCalib + std::string("width: 1241.5\n"));
  ExpectError(calib() + ":12: column 'width': not an integer: '1241.5'");
}

TEST_F(StereoHostileTest, NanAndInf) {
  WriteStereo("frame,t\n000000,nan\n", kStereoCalib);
  ExpectError(times() + ":2: column 't': not a finite number: 'nan'");
  WriteStereo("frame,t\n000000,10\n000001,1e999\n", kStereoCalib);
  ExpectError(times() +
              ":3: column 't': not a finite number (out of range): '1e999'");
  WriteStereo(kStereoTimes, Replace(kStereoCalib, "cx: 607.1928", "cx: inf"));
  ExpectError(calib() + ":3: column 'cx': not a finite number: 'inf'");
  WriteStereo(kStereoTimes, Replace(kStereoCalib, "yaw: 0.03", "yaw: .NaN"));
  ExpectError(calib() + ":11: column 'yaw': not a finite number: '.NaN'");
}

TEST_F(StereoHostileTest, CrlfAndBomAreAccepted) {
  WriteStereo(kStereoTimes, kStereoCalib);
  StatusOr<StereoSequence> lf = ReadPglocStereo(drive());
  ASSERT_TRUE(lf.ok()) << lf.status().message();
  WriteStereo(WithBomCrlf(kStereoTimes), WithBomCrlf(kStereoCalib));
  StatusOr<StereoSequence> crlf = ReadPglocStereo(drive());
  ASSERT_TRUE(crlf.ok()) << crlf.status().message();
  ASSERT_EQ(crlf->frames.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(crlf->frames[i].frame, lf->frames[i].frame);
    EXPECT_EQ(crlf->frames[i].t_s, lf->frames[i].t_s);
    EXPECT_EQ(crlf->frames[i].left_path, lf->frames[i].left_path);
  }
  const StereoCalibration& a = lf->calibration;
  const StereoCalibration& b = crlf->calibration;
  EXPECT_EQ(b.fx_px, a.fx_px);
  EXPECT_EQ(b.baseline_m, a.baseline_m);
  EXPECT_EQ(b.mount.yaw_rad, a.mount.yaw_rad);
  EXPECT_EQ(b.fx_px, 718.856);
  EXPECT_EQ(b.mount.yaw_rad, 0.03);
}

TEST_F(StereoHostileTest, BinaryGarbage) {
  WriteStereo(kPngHead, kStereoCalib);
  ExpectError(times() +
              ":1: column 'frame': required column missing from header");
  WriteStereo(kStereoTimes, kPngHead);
  ExpectError(calib() + ":3: NUL byte: not a text file");
  WriteStereo(kStereoTimes, Bytes("fx: 1\0\n"));
  ExpectError(calib() + ":1: NUL byte: not a text file");
  WriteStereo("frame,t\n" + Bytes("\x01\x02,\xff\n"), kStereoCalib);
  ExpectError(times() +
              ":2: column 'frame': frame name '\\x01\\x02' has a path "
              "separator or control character");
  WriteStereo(Bytes("frame,t\n000000,1\0\n"), kStereoCalib);
  ExpectError(times() + ":2: column 't': not a number: '1\\x00'");
}

TEST_F(StereoHostileTest, RegressionUnprintableFrameNameIsEscaped) {
  // Found by stereo_reader_fuzz: the image path of a frame name with bytes
  // >= 0x80 went raw into "image not found".
  WriteStereo(
      "frame,t\n\xd0\xd4"
      "0001,10.1\n",
      kStereoCalib);
  ExpectError(times() + ":2: column 'frame': left image not found: " +
              Path("drive/stereo/left/\\xd0\\xd40001.png"));
  // A long name is cut.
  WriteStereo("frame,t\n" + std::string(5000, 'f') + ",10.1\n", kStereoCalib);
  ExpectError(times() + ":2: column 'frame': left image not found: " +
              Path("drive/stereo/left/" + std::string(40, 'f') + "....png"));
  // Printable names stay as they are.
  Write("drive/stereo/left/a b.png", "png");
  WriteStereo("frame,t\na b,10.1\n", kStereoCalib);
  ExpectError(times() + ":2: column 'frame': right image not found: " +
              Path("drive/stereo/right/a b.png"));
}

TEST_F(StereoHostileTest, AbsurdValues) {
  WriteStereo(kStereoTimes,
              Replace(kStereoCalib, "baseline: 0.537", "baseline: -0.537"));
  ExpectError(calib() +
              ":5: column 'baseline': must be > 0 (right camera at +x), got "
              "-0.537");
  WriteStereo(kStereoTimes,
              Replace(kStereoCalib, "baseline: 0.537", "baseline: 0"));
  ExpectError(calib() +
              ":5: column 'baseline': must be > 0 (right camera at +x), got 0");
  WriteStereo(kStereoTimes, Replace(kStereoCalib, "fx: 718.856", "fx: -1"));
  ExpectError(calib() + ":1: column 'fx': must be > 0, got -1");
  WriteStereo(kStereoTimes, Replace(kStereoCalib, "fy: 718.5", "fy: 0"));
  ExpectError(calib() + ":2: column 'fy': must be > 0, got 0");
  WriteStereo(kStereoTimes, kStereoCalib + std::string("height: -376\n"));
  ExpectError(calib() + ":12: column 'height': must be > 0, got -376");
  WriteStereo(kStereoTimes, kStereoCalib + std::string("width: 0\n"));
  ExpectError(calib() + ":12: column 'width': must be > 0, got 0");
  WriteStereo(kStereoTimes, kStereoCalib + std::string("width: 1e9\n"));
  ExpectError(calib() + ":12: column 'width': not an integer: '1e9'");
  for (const char* name : {"../000000", "left/000000", "..", "."}) {
    WriteStereo(std::string("frame,t\n") + name + ",10\n", kStereoCalib);
    StatusOr<StereoSequence> seq = ReadPglocStereo(drive());
    ASSERT_FALSE(seq.ok()) << name;
    EXPECT_EQ(seq.status().message().rfind(times() + ":2: column 'frame': ", 0),
              0u)
        << seq.status().message();
  }
}

TEST_F(StereoHostileTest, DuplicatedAndBackwardsTimestamps) {
  WriteStereo("frame,t\n000000,10.0\n000001,10.0\n", kStereoCalib);
  ExpectError(times() +
              ":3: column 't': time not strictly increasing: '10.0' is not "
              "after 10 at line 2");
  WriteStereo("frame,t\n000000,10.0\n000001,10.1\n000002,10.05\n",
              kStereoCalib);
  ExpectError(times() +
              ":4: column 't': time not strictly increasing: '10.05' is not "
              "after 10.1 at line 3");
  WriteStereo("frame,t\n000000,10.0\n000000,10.1\n", kStereoCalib);
  ExpectError(times() +
              ":3: column 'frame': duplicated frame '000000' (also at line "
              "2)");
}

// ---------------------------------------------------------------------------
// io/euroc_reader: mav0/cam0|cam1/data.csv and sensor.yaml

// Lines: 1 sensor_type, 2 T_BS, 3 cols, 4 rows, 5 data, 6 resolution,
// 7 camera_model, 8 intrinsics, 9 distortion_model, 10 distortion.
std::string EurocYaml(const std::string& tbs_data) {
  return "sensor_type: camera\n"
         "T_BS:\n"
         "  cols: 4\n"
         "  rows: 4\n"
         "  data: [" +
         tbs_data +
         "]\n"
         "resolution: [640, 480]\n"
         "camera_model: pinhole\n"
         "intrinsics: [400, 401, 320, 240]\n"
         "distortion_model: radial-tangential\n"
         "distortion_coefficients: [-0.1, 0.01, 0.001, -0.002]\n";
}
const char kIdentity[] = "1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1";
const char kRightOf[] = "1, 0, 0, 0.11, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1";
const char kEurocCsv[] =
    "#timestamp [ns],filename\n"
    "1000000000,1000000000.png\n"
    "1050000000,1050000000.png\n";

class EurocHostileTest : public HostileTest {
 protected:
  void SetUp() override {
    HostileTest::SetUp();
    for (const char* cam : {"cam0", "cam1"}) {
      for (const char* f : {"1000000000", "1050000000", "1100000000"}) {
        Write(std::string("mav0/") + cam + "/data/" + f + ".png", "png");
      }
    }
    WriteEuroc(kEurocCsv, kEurocCsv);
  }
  void WriteEuroc(const std::string& csv0, const std::string& csv1,
                  const std::string& yaml0 = EurocYaml(kIdentity),
                  const std::string& yaml1 = EurocYaml(kRightOf)) {
    Write("mav0/cam0/data.csv", csv0);
    Write("mav0/cam1/data.csv", csv1);
    Write("mav0/cam0/sensor.yaml", yaml0);
    Write("mav0/cam1/sensor.yaml", yaml1);
  }
  std::string csv0() const { return Path("mav0/cam0/data.csv"); }
  std::string yaml0() const { return Path("mav0/cam0/sensor.yaml"); }
  std::string yaml1() const { return Path("mav0/cam1/sensor.yaml"); }

  void ExpectError(const std::string& message,
                   StatusCode code = StatusCode::kDataError) {
    StatusOr<StereoSequence> seq = ReadEurocStereo(dir_.string());
    ASSERT_FALSE(seq.ok()) << "accepted, expected: " << message;
    EXPECT_EQ(seq.status().message(), message);
    EXPECT_EQ(seq.status().code(), code) << seq.status().message();
  }
};

TEST_F(EurocHostileTest, EmptyFiles) {
  WriteEuroc("", kEurocCsv);
  ExpectError(csv0() + ": file has no data rows");
  WriteEuroc("#timestamp [ns],filename\n\n", kEurocCsv);
  ExpectError(csv0() + ": file has no data rows");
  WriteEuroc(kEurocCsv, kEurocCsv, "");
  ExpectError(yaml0() + ": column 'T_BS.data': required key not found");
}

TEST_F(EurocHostileTest, TruncatedLastLine) {
  WriteEuroc(kEurocCsv + std::string("1100000000"), kEurocCsv);
  ExpectError(csv0() +
              ":4: expected 2 fields 'timestamp,filename', got '1100000000'");
  WriteEuroc(kEurocCsv + std::string("1100000000,"), kEurocCsv);
  ExpectError(csv0() + ":4: column 'filename': not a plain file name: ''");
  // Cut inside the file name: the image does not exist.
  WriteEuroc(kEurocCsv + std::string("1100000000,11000"), kEurocCsv);
  ExpectError(csv0() + ":4: column 'filename': image not found: " +
              Path("mav0/cam0/data/11000"));
  // sensor.yaml cut inside T_BS.data.
  const std::string yaml = EurocYaml(kIdentity);
  WriteEuroc(kEurocCsv, kEurocCsv, yaml.substr(0, yaml.find("0, 0, 1]")));
  ExpectError(yaml0() +
              ":5: YAML syntax error at column 1: a list '[' is not closed "
              "with ']'");
}

TEST_F(EurocHostileTest, MissingHeaderOrKey) {
  // The "#timestamp [ns],filename" header is a comment: optional.
  WriteEuroc("1000000000,1000000000.png\n", kEurocCsv);
  StatusOr<StereoSequence> seq = ReadEurocStereo(dir_.string());
  ASSERT_TRUE(seq.ok()) << seq.status().message();
  EXPECT_EQ(seq->frames.size(), 1u);
  // A header that is not a comment is a row with a bad timestamp.
  WriteEuroc("timestamp,filename\n1000000000,1000000000.png\n", kEurocCsv);
  ExpectError(csv0() +
              ":1: column 'timestamp': not a non-negative integer nanosecond "
              "time: 'timestamp'");
  WriteEuroc(
      kEurocCsv, kEurocCsv, EurocYaml(kIdentity),
      Replace(EurocYaml(kRightOf), "intrinsics: [400, 401, 320, 240]\n", ""));
  ExpectError(yaml1() + ": column 'intrinsics': required key not found");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity),
                     "distortion_model: radial-tangential\n", ""));
  ExpectError(yaml0() + ": column 'distortion_model': required key not found");
  WriteEuroc(kEurocCsv, kEurocCsv);
  fs::remove(yaml1());
  ExpectError(yaml1() + ": file not found", StatusCode::kNotFound);
  WriteEuroc(kEurocCsv, kEurocCsv);
  fs::remove(csv0());
  ExpectError(csv0() + ": file not found", StatusCode::kNotFound);
}

TEST_F(EurocHostileTest, NonNumeric) {
  for (const char* ts : {"abc", "1.05e9", "-5", "+5", "0x10", "1 000"}) {
    WriteEuroc(std::string("#h\n") + ts + ",1000000000.png\n", kEurocCsv);
    ExpectError(csv0() +
                ":2: column 'timestamp': not a non-negative integer "
                "nanosecond time: '" +
                ts + "'");
  }
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "[640, 480]", "[640, 480.5]"));
  ExpectError(yaml0() +
              ":6: column 'resolution': item 2: not an integer: '480.5'");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "[-0.1,", "[-0.1x,"));
  ExpectError(yaml0() +
              ":10: column 'distortion_coefficients': item 1: not a number: "
              "'-0.1x'");
}

TEST_F(EurocHostileTest, NanAndInf) {
  WriteEuroc("#h\nnan,1000000000.png\n", kEurocCsv);
  ExpectError(csv0() +
              ":2: column 'timestamp': not a non-negative integer nanosecond "
              "time: 'nan'");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "[400, 401,", "[nan, 401,"));
  ExpectError(yaml0() +
              ":8: column 'intrinsics': item 1: not a finite number: 'nan'");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "1, 0, 0, 0, 0, 1,",
                     "1, 0, 0, inf, 0, 1,"));
  ExpectError(yaml0() +
              ":5: column 'T_BS.data': item 4: not a finite number: 'inf'");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "-0.002]", "1e999]"));
  ExpectError(yaml0() +
              ":10: column 'distortion_coefficients': item 4: not a finite "
              "number (out of range): '1e999'");
}

TEST_F(EurocHostileTest, CrlfAndBomAreAccepted) {
  StatusOr<StereoSequence> lf = ReadEurocStereo(dir_.string());
  ASSERT_TRUE(lf.ok()) << lf.status().message();
  WriteEuroc(WithBomCrlf(kEurocCsv), WithBomCrlf(kEurocCsv),
             WithBomCrlf(EurocYaml(kIdentity)),
             WithBomCrlf(EurocYaml(kRightOf)));
  StatusOr<StereoSequence> crlf = ReadEurocStereo(dir_.string());
  ASSERT_TRUE(crlf.ok()) << crlf.status().message();
  ASSERT_EQ(crlf->frames.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(crlf->frames[i].frame, lf->frames[i].frame);
    EXPECT_EQ(crlf->frames[i].t_s, lf->frames[i].t_s);
    EXPECT_EQ(crlf->frames[i].left_path, lf->frames[i].left_path);
  }
  EXPECT_EQ(crlf->frames[1].frame, "1050000000");
  EXPECT_EQ(crlf->left_raw.K, lf->left_raw.K);
  EXPECT_EQ(crlf->right_raw.distortion, lf->right_raw.distortion);
  EXPECT_TRUE(crlf->right_T_left.isApprox(lf->right_T_left, 0.0));
  EXPECT_NEAR(crlf->right_T_left.translation().x(), -0.11, 1e-15);
}

TEST_F(EurocHostileTest, BinaryGarbage) {
  WriteEuroc(kPngHead, kEurocCsv);
  ExpectError(csv0() +
              ":1: expected 2 fields 'timestamp,filename', got '\\x89PNG'");
  WriteEuroc(Bytes("#h\n10\0,1000000000.png\n"), kEurocCsv);
  ExpectError(csv0() +
              ":2: column 'timestamp': not a non-negative integer nanosecond "
              "time: '10\\x00'");
  WriteEuroc(Bytes("#h\n1000000000,1000\x01.png\n"), kEurocCsv);
  ExpectError(csv0() +
              ":2: column 'filename': not a plain file name: "
              "'1000\\x01.png'");
  WriteEuroc(kEurocCsv, kEurocCsv, kPngHead);
  ExpectError(yaml0() + ":3: NUL byte: not a text file");
  WriteEuroc(kEurocCsv, kEurocCsv, Bytes("sensor_type: camera\n\0\0\0\0\n"));
  ExpectError(yaml0() + ":2: NUL byte: not a text file");
}

TEST_F(EurocHostileTest, RegressionUnprintableImageNameIsEscaped) {
  // Found by euroc_reader_fuzz: the raw bytes of a file name went into
  // "image not found".
  WriteEuroc(
      "#h\n1000000000,10\xdb"
      "0.png\n",
      kEurocCsv);
  ExpectError(csv0() + ":2: column 'filename': image not found: " +
              Path("mav0/cam0/data/10\\xdb0.png"));
}

TEST_F(EurocHostileTest, AbsurdValues) {
  WriteEuroc("#h\n99999999999999999999,1000000000.png\n", kEurocCsv);
  ExpectError(csv0() +
              ":2: column 'timestamp': not a non-negative integer nanosecond "
              "time: '99999999999999999999'");
  WriteEuroc("#h\n9223372036854775808,1000000000.png\n", kEurocCsv);
  ExpectError(csv0() +
              ":2: column 'timestamp': not a non-negative integer nanosecond "
              "time: '9223372036854775808'");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "[400, 401,", "[-400, 401,"));
  ExpectError(yaml0() +
              ":8: column 'intrinsics': fu and fv must be > 0, got -400, 401");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "[640, 480]", "[0, 480]"));
  ExpectError(yaml0() +
              ":6: column 'resolution': width and height must be > 0");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "rows: 4", "rows: 3"));
  ExpectError(yaml0() + ":4: column 'T_BS.rows': T_BS must be 4x4, got 3");
  WriteEuroc(kEurocCsv, kEurocCsv,
             EurocYaml("1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2"));
  ExpectError(yaml0() + ":5: column 'T_BS.data': last row must be 0 0 0 1");
  // A mirror: orthonormal but not proper.
  WriteEuroc(kEurocCsv, kEurocCsv, EurocYaml(Replace(kIdentity, "1,", "-1,")));
  ExpectError(yaml0() +
              ":5: column 'T_BS.data': rotation is not orthonormal and proper "
              "(max |R^T R - I| = 0, det = -1)");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), "camera_model: pinhole",
                     "camera_model: omni"));
  ExpectError(yaml0() +
              ":7: column 'camera_model': only 'pinhole' is supported, got "
              "'omni'");
  WriteEuroc(kEurocCsv, kEurocCsv,
             Replace(EurocYaml(kIdentity), ", -0.002]", "]"));
  ExpectError(yaml0() +
              ":10: column 'distortion_coefficients': expected 4 (k1, k2, "
              "p1, p2) or 5 (..., k3) values, got 3");
}

TEST_F(EurocHostileTest, RegressionOverflowingExtrinsics) {
  // Caught by euroc_reader_fuzz's invariants on a hand-made input: finite
  // T_BS translations of +-1e308 gave right_T_left = inf.
  WriteEuroc(kEurocCsv, kEurocCsv,
             EurocYaml(Replace(kIdentity, "1, 0, 0, 0,", "1, 0, 0, 1e308,")),
             EurocYaml(Replace(kRightOf, "0.11", "-1e308")));
  ExpectError(yaml1() +
              ": column 'T_BS.data': translation too large: right_T_left "
              "(with " +
              yaml0() + ") is not finite");
}

TEST_F(EurocHostileTest, DuplicatedAndBackwardsTimestamps) {
  WriteEuroc(kEurocCsv + std::string("1050000000,1100000000.png\n"), kEurocCsv);
  ExpectError(csv0() +
              ":4: column 'timestamp': time not strictly increasing: "
              "'1050000000' is not after 1050000000 at line 3");
  WriteEuroc(kEurocCsv + std::string("1049999999,1100000000.png\n"), kEurocCsv);
  ExpectError(csv0() +
              ":4: column 'timestamp': time not strictly increasing: "
              "'1049999999' is not after 1050000000 at line 3");
  // No common timestamp at all.
  WriteEuroc("#h\n1000000000,1000000000.png\n",
             "#h\n1050000000,1050000000.png\n");
  ExpectError(csv0() + " and " + Path("mav0/cam1/data.csv") +
              ": no stereo pair (no timestamp is in both files)");
}

// ---------------------------------------------------------------------------
// io/kitti_reader: a KITTI raw drive

using kitti_fixtures::kCamToCam;
using kitti_fixtures::kImuToVelo;
using kitti_fixtures::kVeloToCam;

const char kImageTimes[] =
    "2011-09-26 13:02:25.964389445\n"
    "2011-09-26 13:02:26.068370048\n";
const char kOxtsTimes[] =
    "2011-09-26 13:02:25.951199337\n"
    "2011-09-26 13:02:26.061635020\n";

// The 30 oxts values as text; field i replaced by `value` when i >= 0.
std::string OxtsLine(int field = -1, const std::string& value = "") {
  std::vector<std::string> v = {"49.015003823272",
                                "8.4342971002335",
                                "116.43032836914",
                                "0.035752",
                                "0.00903",
                                "-2.602",
                                "-3.5",
                                "-2.2",
                                "4.5",
                                "0.01",
                                "-0.02",
                                "0.1",
                                "0.2",
                                "9.8",
                                "0.1",
                                "0.2",
                                "9.8",
                                "0.001",
                                "0.002",
                                "0.003",
                                "0.001",
                                "0.002",
                                "0.015",
                                "0.35",
                                "0.02",
                                "4",
                                "10",
                                "4",
                                "4",
                                "0"};
  if (field >= 0) v[static_cast<size_t>(field)] = value;
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : " ") + s;
  return out + "\n";
}

class KittiHostileTest : public HostileTest {
 protected:
  void SetUp() override {
    HostileTest::SetUp();
    for (int i = 0; i < 2; ++i) {
      const std::string f = "000000000" + std::to_string(i);
      Write(drive_rel_ + "/image_00/data/" + f + ".png", "png");
      Write(drive_rel_ + "/image_01/data/" + f + ".png", "png");
    }
    WriteKitti();
  }
  // A two-frame drive; the calibration in the date folder.
  void WriteKitti(const std::string& times00 = kImageTimes,
                  const std::string& oxts_times = kOxtsTimes,
                  const std::string& oxts0 = OxtsLine(),
                  const std::string& cam_to_cam = kCamToCam,
                  const std::string& velo_to_cam = kVeloToCam,
                  const std::string& imu_to_velo = kImuToVelo) {
    Write(drive_rel_ + "/image_00/timestamps.txt", times00);
    Write(drive_rel_ + "/image_01/timestamps.txt", kImageTimes);
    Write(drive_rel_ + "/oxts/timestamps.txt", oxts_times);
    Write(drive_rel_ + "/oxts/data/0000000000.txt", oxts0);
    Write(drive_rel_ + "/oxts/data/0000000001.txt", OxtsLine(0, "49.0151"));
    Write("2011_09_26/calib_cam_to_cam.txt", cam_to_cam);
    Write("2011_09_26/calib_velo_to_cam.txt", velo_to_cam);
    Write("2011_09_26/calib_imu_to_velo.txt", imu_to_velo);
  }
  std::string drive() const { return Path(drive_rel_); }
  std::string In(const std::string& name) const {
    return Path(drive_rel_ + "/" + name);
  }
  std::string Calib(const std::string& name) const {
    return Path("2011_09_26/" + name);
  }

  void ExpectError(const std::string& message,
                   StatusCode code = StatusCode::kDataError) {
    StatusOr<KittiRaw> kitti = ReadKittiRaw(drive());
    ASSERT_FALSE(kitti.ok()) << "accepted, expected: " << message;
    EXPECT_EQ(kitti.status().message(), message);
    EXPECT_EQ(kitti.status().code(), code) << kitti.status().message();
  }

  const std::string drive_rel_ = "2011_09_26/2011_09_26_drive_0001_sync";
};

TEST_F(KittiHostileTest, ValidFixtureIsRead) {
  StatusOr<KittiRaw> kitti = ReadKittiRaw(drive());
  ASSERT_TRUE(kitti.ok()) << kitti.status().message();
  EXPECT_EQ(kitti->stereo.frames.size(), 2u);
  EXPECT_EQ(kitti->drive.truth.size(), 2u);
  EXPECT_DOUBLE_EQ(kitti->drive.can[0].speed_mps, 4.5);
}

TEST_F(KittiHostileTest, EmptyFiles) {
  WriteKitti("");
  ExpectError(In("image_00/timestamps.txt") + ": file has no timestamps");
  WriteKitti(kImageTimes, "");
  ExpectError(In("oxts/timestamps.txt") + ": file has no timestamps");
  WriteKitti(kImageTimes, kOxtsTimes, "");
  ExpectError(In("oxts/data/0000000000.txt") + ": empty oxts file");
  WriteKitti(kImageTimes, kOxtsTimes, "\n  \n");
  ExpectError(In("oxts/data/0000000000.txt") + ": empty oxts file");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), "");
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ": column 'P_rect_00': required key not found");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), kCamToCam, "");
  ExpectError(Calib("calib_velo_to_cam.txt") +
              ": column 'R': required key not found");
}

TEST_F(KittiHostileTest, TruncatedLastLine) {
  // An oxts line cut after 14 values.
  const std::string line = OxtsLine();
  size_t cut = 0;
  for (int i = 0; i < 14; ++i) cut = line.find(' ', cut + 1);
  WriteKitti(kImageTimes, kOxtsTimes, line.substr(0, cut));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: expected 30 space-separated values (lat lon alt ... "
              "orimode), got 14");
  // A timestamp cut in the seconds.
  WriteKitti("2011-09-26 13:02:25.964389445\n2011-09-26 13:02:2");
  ExpectError(
      In("image_00/timestamps.txt") +
      ":2: column \'timestamp\': expected 'YYYY-MM-DD HH:MM:SS.fffffffff', got "
      "'2011-09-26 13:02:2'");
  // Cut after the '.'.
  WriteKitti("2011-09-26 13:02:25.964389445\n2011-09-26 13:02:26.");
  ExpectError(
      In("image_00/timestamps.txt") +
      ":2: column \'timestamp\': expected 'YYYY-MM-DD HH:MM:SS.fffffffff', got "
      "'2011-09-26 13:02:26.'");
  // A calibration line cut: 11 of 12 values.
  const std::string cam = kCamToCam;
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             cam.substr(0, cam.rfind(' ')));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":7: column 'P_rect_01': expected 12 values, got 11");
}

TEST_F(KittiHostileTest, MissingFieldOrKey) {
  // 29 values: the last one missing.
  const std::string line = OxtsLine();
  WriteKitti(kImageTimes, kOxtsTimes, line.substr(0, line.rfind(' ')) + "\n");
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: expected 30 space-separated values (lat lon alt ... "
              "orimode), got 29");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), kCamToCam,
             Replace(kVeloToCam,
                     "T: -4.069766e-03 -7.631618e-02 -2.717806e-01\n", ""));
  ExpectError(Calib("calib_velo_to_cam.txt") +
              ": column 'T': required key not found");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             Replace(kCamToCam, "P_rect_01:", "P_rect_1:"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ": column 'P_rect_01': required key not found");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             kCamToCam + std::string("no colon here\n"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":8: expected 'key: values', got 'no colon here'");
  WriteKitti();
  fs::remove(Calib("calib_imu_to_velo.txt"));
  ExpectError(In("calib_imu_to_velo.txt") +
                  ": calibration file not found (nor " +
                  Calib("calib_imu_to_velo.txt") + ")",
              StatusCode::kNotFound);
  // A listed oxts file that does not exist.
  WriteKitti();
  fs::remove(In("oxts/data/0000000001.txt"));
  ExpectError(In("oxts/timestamps.txt") +
                  ":2: oxts file not found: " + In("oxts/data/0000000001.txt"),
              StatusCode::kNotFound);
}

TEST_F(KittiHostileTest, NonNumeric) {
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(8, "fast"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'vf': not a number: 'fast'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(25, "4,0"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'navstat': not a number: '4,0'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), kCamToCam, kVeloToCam,
             Replace(kImuToVelo, "T: -8.086759e-01", "T: x"));
  ExpectError(Calib("calib_imu_to_velo.txt") +
              ":3: column 'T': value 1: not a number: 'x'");
  WriteKitti("2011-09-26 13:02:25.96438944x\n");
  ExpectError(
      In("image_00/timestamps.txt") +
      ":1: column \'timestamp\': expected 'YYYY-MM-DD HH:MM:SS.fffffffff', got "
      "'2011-09-26 13:02:25.96438944x'");
}

TEST_F(KittiHostileTest, NanAndInf) {
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(22, "nan"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'wu': not a finite number: 'nan'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(2, "-inf"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'alt': not a finite number: '-inf'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(0, "1e999"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'lat': not a finite number (out of range): "
              "'1e999'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             Replace(kCamToCam, "P_rect_00: 7.215377e+02", "P_rect_00: NaN"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":6: column 'P_rect_00': value 1: not a finite number: 'NaN'");
}

TEST_F(KittiHostileTest, CrlfAndBomAreAccepted) {
  StatusOr<KittiRaw> lf = ReadKittiRaw(drive());
  ASSERT_TRUE(lf.ok()) << lf.status().message();
  WriteKitti(WithBomCrlf(kImageTimes), WithBomCrlf(kOxtsTimes),
             WithBomCrlf(OxtsLine()), WithBomCrlf(kCamToCam),
             WithBomCrlf(kVeloToCam), WithBomCrlf(kImuToVelo));
  Write(drive_rel_ + "/image_01/timestamps.txt", WithBomCrlf(kImageTimes));
  StatusOr<KittiRaw> crlf = ReadKittiRaw(drive());
  ASSERT_TRUE(crlf.ok()) << crlf.status().message();
  ASSERT_EQ(crlf->stereo.frames.size(), 2u);
  EXPECT_EQ(crlf->stereo.frames[1].t_s, lf->stereo.frames[1].t_s);
  EXPECT_EQ(crlf->stereo.calibration.baseline_m,
            lf->stereo.calibration.baseline_m);
  EXPECT_EQ(crlf->stereo.calibration.width_px, 1242);
  EXPECT_TRUE(crlf->vehicle_T_camera.isApprox(lf->vehicle_T_camera, 0.0));
  ASSERT_EQ(crlf->drive.truth.size(), 2u);
  EXPECT_EQ(crlf->drive.truth[0].lat_deg, 49.015003823272);
  EXPECT_EQ(crlf->drive.can[0].yaw_rate_radps, 0.015);
  EXPECT_EQ(crlf->drive.can[0].t_s, lf->drive.can[0].t_s);
}

TEST_F(KittiHostileTest, BinaryGarbage) {
  WriteKitti(kPngHead);
  ExpectError(
      In("image_00/timestamps.txt") +
      ":1: column \'timestamp\': expected 'YYYY-MM-DD HH:MM:SS.fffffffff', got "
      "'\\x89PNG'");
  WriteKitti(kImageTimes, kOxtsTimes, kPngHead);
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: expected 30 space-separated values (lat lon alt ... "
              "orimode), got 1");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(5, Bytes("1\0")));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'yaw': not a number: '1\\x00'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), kPngHead);
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":1: expected 'key: values', got '\\x89PNG'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), Bytes("P_rect_00: 1\0 2\n"));
  ExpectError(Calib("calib_cam_to_cam.txt") + ":1: NUL byte: not a text file");
}

TEST_F(KittiHostileTest, RegressionGarbageAfterTheOxtsRecord) {
  // An oxts file holds one record; garbage after it was ignored (found in
  // review).
  WriteKitti(kImageTimes, kOxtsTimes,
             OxtsLine() + "\n" + Bytes("\0\xff garbage\n"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":3: expected one line of oxts values, got another line (the "
              "values are at line 1): '\\x00\\xff garbage'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine() + OxtsLine());
  ExpectError(In("oxts/data/0000000000.txt") +
              ":2: expected one line of oxts values, got another line (the "
              "values are at line 1): '" +
              OxtsLine().substr(0, 40) + "...'");
  // Blank lines around the record are fine.
  WriteKitti(kImageTimes, kOxtsTimes, "\n" + OxtsLine() + "\n \n");
  StatusOr<KittiRaw> kitti = ReadKittiRaw(drive());
  EXPECT_TRUE(kitti.ok()) << kitti.status().message();
}

TEST_F(KittiHostileTest, RegressionGarbageCalibKeyIsEscaped) {
  // Found by kitti_reader_fuzz: the raw bytes of a duplicated key went into
  // the message.
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             kCamToCam + std::string("P\xef\xbb\xbf: 1\nP\xef\xbb\xbf: 2\n"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":9: column 'P\\xef\\xbb\\xbf': duplicated key (also at line "
              "8)");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             kCamToCam + std::string("S_00: 1 2\n"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":8: column 'S_00': duplicated key (also at line 3)");
}

TEST_F(KittiHostileTest, AbsurdValues) {
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(0, "90.5"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'lat': latitude outside [-90, 90]: '90.5'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(0, "-91"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'lat': latitude outside [-90, 90]: '-91'");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(1, "180.0001"));
  ExpectError(In("oxts/data/0000000000.txt") +
              ":1: column 'lon': longitude outside [-180, 180]: '180.0001'");
  // Negative baseline: the "right" camera on the left.
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             Replace(kCamToCam, "-3.875744e+02", "3.875744e+02"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":7: column 'P_rect_01': baseline -P[0][3] / P[0][0] must be > "
              "0 (right camera at +x), got -0.5371505882506209 m");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             Replace(kCamToCam, "1.242000e+03 3.750000e+02",
                     "1.242000e+03 -3.750000e+02"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":4: column 'S_rect_00': width and height must be positive "
              "integers, got -375");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             Replace(kCamToCam, "1.000000e+00 0.000000e+00\nP_rect_01",
                     "2.000000e+00 0.000000e+00\nP_rect_01"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":6: column 'P_rect_00': last row must be 0 0 1 0 (a rectified "
              "camera)");
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), kCamToCam,
             Replace(kVeloToCam, "R: 7.533745e-03", "R: 7.533745e-01"));
  StatusOr<KittiRaw> kitti = ReadKittiRaw(drive());
  ASSERT_FALSE(kitti.ok());
  EXPECT_EQ(kitti.status().message().rfind(
                Calib("calib_velo_to_cam.txt") +
                    ":2: column 'R': rotation is not orthonormal and proper",
                0),
            0u)
      << kitti.status().message();
  // Dates and times that do not exist.
  for (const char* t :
       {"2011-02-29 13:02:25", "2011-09-26 24:00:00", "2011-13-01 00:00:00",
        "2011-09-26 13:60:00", "2011-09-26 13:02:25.1234567890"}) {
    WriteKitti(std::string(t) + "\n");
    ExpectError(
        In("image_00/timestamps.txt") +
        ":1: column \'timestamp\': expected 'YYYY-MM-DD HH:MM:SS.fffffffff', "
        "got '" +
        t + "'");
  }
}

TEST_F(KittiHostileTest, RegressionOverflowingCalibration) {
  // Caught by kitti_reader_fuzz's invariants on hand-made inputs: finite
  // P_rect values whose difference overflows gave baseline = inf ...
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(),
             Replace(Replace(kCamToCam, "6.095593e+02 -3.875744e+02",
                             "6.095593e+02 -1e308"),
                     "6.095593e+02 0.000000e+00", "6.095593e+02 1e308"));
  ExpectError(Calib("calib_cam_to_cam.txt") +
              ":7: column 'P_rect_01': baseline -(P_rect_01[0][3] - "
              "P_rect_00[0][3]) / P_rect_01[0][0] is not a finite number");
  // ... and translations that overflow along the chain an infinite mount.
  WriteKitti(kImageTimes, kOxtsTimes, OxtsLine(), kCamToCam,
             Replace(kVeloToCam, "T: -4.069766e-03 -7.631618e-02 -2.717806e-01",
                     "T: 1.7e308 1.7e308 1.7e308"),
             Replace(kImuToVelo, "T: -8.086759e-01 3.195559e-01 -7.997231e-01",
                     "T: 1.7e308 1.7e308 1.7e308"));
  ExpectError(Calib("calib_imu_to_velo.txt") +
              ":3: column 'T': translation too large: the camera pose in the "
              "vehicle frame (with " +
              Calib("calib_velo_to_cam.txt") + ") is not finite");
}

TEST_F(KittiHostileTest, DuplicatedAndBackwardsTimestamps) {
  // Images: strictly increasing.
  WriteKitti("2011-09-26 13:02:25.964389445\n2011-09-26 13:02:25.964389445\n");
  ExpectError(
      In("image_00/timestamps.txt") +
      ":2: column \'timestamp\': time not strictly increasing: '2011-09-26 "
      "13:02:25.964389445' is not after line 1");
  WriteKitti("2011-09-26 13:02:25.964389445\n2011-09-26 13:02:25.9\n");
  ExpectError(
      In("image_00/timestamps.txt") +
      ":2: column \'timestamp\': time not strictly increasing: '2011-09-26 "
      "13:02:25.9' is not after line 1");
  // A blank line shifts every later frame: refused.
  WriteKitti(kImageTimes + std::string("\n"));
  ExpectError(
      In("image_00/timestamps.txt") +
      ":3: column \'timestamp\': blank line (line k must be the time of data "
      "file k - 1)");
  // oxts: equal times are kept, backwards is refused.
  WriteKitti(kImageTimes,
             "2011-09-26 13:02:25.951199337\n2011-09-26 13:02:25.951199337\n");
  StatusOr<KittiRaw> kitti = ReadKittiRaw(drive());
  ASSERT_TRUE(kitti.ok()) << kitti.status().message();
  EXPECT_EQ(kitti->drive.truth[0].t_s, kitti->drive.truth[1].t_s);
  WriteKitti(kImageTimes,
             "2011-09-26 13:02:25.951199337\n2011-09-26 13:02:24.999999999\n");
  ExpectError(In("oxts/timestamps.txt") +
              ":2: column \'timestamp\': time goes backwards: '2011-09-26 "
              "13:02:24.999999999' is not after line 1");
  // Frame counts of the two cameras differ.
  WriteKitti("2011-09-26 13:02:25.964389445\n");
  ExpectError(In("image_00/timestamps.txt") + " has 1 frames but " +
              In("image_01/timestamps.txt") +
              " has 2: not a synced drive (the _sync download)");
}

// ---------------------------------------------------------------------------
// vo.csv (ReadVoCsv of io/pgloc_reader)

const char kVo[] =
    "t0,t1,dx,dy,dyaw,valid,inliers\n"
    "0.0,0.1,1.0,0.0,0.01,1,120\n"
    "0.1,0.2,1.1,-0.01,0.02,0,\n"
    "0.2,0.3,1.2,0.01,-0.01,,35\n";

class VoCsvHostileTest : public HostileTest {
 protected:
  std::string vo() const { return Path("vo.csv"); }

  // Reads `contents` as vo.csv; expects a DataError `message`.
  void ExpectError(const std::string& contents, const std::string& message) {
    Write("vo.csv", contents);
    Drive drive;
    const Status status = ReadVoCsv(vo(), BadRowPolicy(), &drive);
    ASSERT_FALSE(status.ok()) << "accepted: " << contents;
    EXPECT_EQ(status.code(), StatusCode::kDataError);
    EXPECT_EQ(status.message(), message) << contents;
  }
  // One vo.csv row after the valid header and first row, line 3.
  void ExpectRowError(const std::string& row, const std::string& message) {
    ExpectError("t0,t1,dx,dy,dyaw,valid,inliers\n0.0,0.1,1.0,0.0,0.01,1,120\n" +
                    row + "\n",
                vo() + ":3: " + message);
  }
};

TEST_F(VoCsvHostileTest, ValidFileIsRead) {
  Write("vo.csv", kVo);
  Drive drive;
  drive.vo.resize(5);  // replaced, not appended to
  ASSERT_TRUE(ReadVoCsv(vo(), BadRowPolicy(), &drive).ok());
  ASSERT_EQ(drive.vo.size(), 3u);
  EXPECT_EQ(drive.vo[1].dx_m, 1.1);
  EXPECT_FALSE(drive.vo[1].valid);
  EXPECT_EQ(drive.vo[1].inliers, -1);
  EXPECT_TRUE(drive.vo[2].valid);
  EXPECT_EQ(drive.vo[2].inliers, 35);
}

TEST_F(VoCsvHostileTest, EmptyFile) {
  ExpectError("", vo() + ": file has no data rows (no header line found)");
  ExpectError("\n# comment only\n\n",
              vo() + ": file has no data rows (no header line found)");
  ExpectError("t0,t1,dx,dy,dyaw\n",
              vo() + ": file has no data rows (header at line 1 only)");
  Drive drive;
  const Status missing = ReadVoCsv(Path("none.csv"), BadRowPolicy(), &drive);
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.message(), Path("none.csv") + ": vo file not found");
}

TEST_F(VoCsvHostileTest, TruncatedLastLine) {
  ExpectError("t0,t1,dx,dy,dyaw\n0.0,0.1,1.0,0.0,0.01\n0.1,0.2,1.1",
              vo() +
                  ":3: column 'dy': missing field (row has 3 fields, header "
                  "has 5)");
  ExpectError("t0,t1,dx,dy,dyaw\n0.0,0.1,1.0,0.0,0.01\n0.1,0.2,1.1,0,",
              vo() + ":3: column 'dyaw': required value is empty");
  // Cut inside the row: the first missing column is named.
  ExpectRowError("0.1,0",
                 "column 'dx': missing field (row has 2 fields, "
                 "header has 7)");
}

TEST_F(VoCsvHostileTest, MissingColumn) {
  for (const char* column : {"t0", "t1", "dx", "dy", "dyaw"}) {
    std::string header = "t0,t1,dx,dy,dyaw";
    header = Replace(header, column, "x" + std::string(column));
    ExpectError(header + "\n0,0.1,0,0,0\n",
                vo() + ":1: column '" + column +
                    "': required column missing from header");
  }
  // valid and inliers are optional.
  Write("vo.csv", "dyaw,dy,dx,t1,t0\n0,0,1,0.1,0\n");
  Drive drive;
  ASSERT_TRUE(ReadVoCsv(vo(), BadRowPolicy(), &drive).ok());
  ASSERT_EQ(drive.vo.size(), 1u);
  EXPECT_TRUE(drive.vo[0].valid);
  EXPECT_EQ(drive.vo[0].inliers, -1);
  ExpectError("t0,t1,dx,dy,dyaw,dx\n",
              vo() + ":1: column 'dx': duplicated column in header");
}

TEST_F(VoCsvHostileTest, NonNumeric) {
  ExpectRowError("0.1,0.2,abc,0,0,1,5", "column 'dx': not a number: 'abc'");
  ExpectRowError("0.1,0.2,1,0,0,yes,5", "column 'valid': not a number: 'yes'");
  ExpectRowError("0.1,0.2,1,0,0,1,many",
                 "column 'inliers': not a number: 'many'");
  ExpectRowError("0x1,0.2,1,0,0,1,5", "column 't0': not a number: '0x1'");
}

TEST_F(VoCsvHostileTest, NanAndInf) {
  ExpectRowError("nan,0.2,1,0,0,1,5",
                 "column 't0': not a finite number: 'nan'");
  ExpectRowError("0.1,inf,1,0,0,1,5",
                 "column 't1': not a finite number: 'inf'");
  ExpectRowError("0.1,0.2,1,-Inf,0,1,5",
                 "column 'dy': not a finite number: '-Inf'");
  ExpectRowError("0.1,0.2,1,0,1e999,1,5",
                 "column 'dyaw': not a finite number (out of range): '1e999'");
}

TEST_F(VoCsvHostileTest, CrlfAndBomAreAccepted) {
  Write("vo.csv", kVo);
  Drive lf;
  ASSERT_TRUE(ReadVoCsv(vo(), BadRowPolicy(), &lf).ok());
  Write("vo.csv", WithBomCrlf(kVo));
  Drive crlf;
  const Status status = ReadVoCsv(vo(), BadRowPolicy(), &crlf);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(crlf.vo.size(), lf.vo.size());
  for (size_t i = 0; i < lf.vo.size(); ++i) {
    EXPECT_EQ(crlf.vo[i].t0_s, lf.vo[i].t0_s);
    EXPECT_EQ(crlf.vo[i].dyaw_rad, lf.vo[i].dyaw_rad);
    EXPECT_EQ(crlf.vo[i].valid, lf.vo[i].valid);
    EXPECT_EQ(crlf.vo[i].inliers, lf.vo[i].inliers);
  }
  // The BOM is not part of the first column's name.
  EXPECT_EQ(crlf.vo[0].t0_s, 0.0);
  EXPECT_EQ(crlf.vo[2].inliers, 35);
}

TEST_F(VoCsvHostileTest, BinaryGarbage) {
  ExpectError(kPngHead,
              vo() + ":1: column 't0': required column missing from header");
  ExpectRowError(Bytes("0.1,0.2,1\0,0,0,1,5"),
                 "column 'dx': not a number: '1\\x00'");
  ExpectRowError("\xff\xfe,0.2,1,0,0,1,5",
                 "column 't0': not a number: '\\xff\\xfe'");
  // A 2 MB line without '\n' is refused, not read into memory.
  ExpectError("t0,t1,dx,dy,dyaw\n" + std::string(2 << 20, '7'),
              vo() +
                  ":2: line longer than 1048576 bytes (binary or corrupt "
                  "file?)");
}

TEST_F(VoCsvHostileTest, AbsurdValues) {
  ExpectRowError("0.2,0.2,1,0,0,1,5",
                 "column 't1': t1 must be after t0, got "
                 "'0.2'");
  ExpectRowError("0.2,0.15,1,0,0,1,5",
                 "column 't1': t1 must be after t0, got '0.15'");
  ExpectRowError("0.1,0.2,1000.5,0,0,1,5",
                 "column 'dx': motion over 1 km between two frames");
  ExpectRowError("0.1,0.2,0,-2e3,0,1,5",
                 "column 'dy': motion over 1 km between two frames");
  ExpectRowError("0.1,0.2,0,0,6.3,1,5",
                 "column 'dyaw': |dyaw| over 2 pi: "
                 "'6.3'");
  ExpectRowError("0.1,0.2,0,0,0,2,5",
                 "column 'valid': valid must be 0 or 1, got '2'");
  ExpectRowError("0.1,0.2,0,0,0,0.5,5",
                 "column 'valid': valid must be 0 or 1, got '0.5'");
  ExpectRowError("0.1,0.2,0,0,0,1,-3",
                 "column 'inliers': inliers must be a count >= 0, got '-3'");
  ExpectRowError("0.1,0.2,0,0,0,1,2.5",
                 "column 'inliers': inliers must be a count >= 0, got '2.5'");
}

TEST_F(VoCsvHostileTest, RegressionHugeInliersCount) {
  // Found by vo_csv_fuzz (UBSan): 1e300 was cast to int.
  ExpectRowError("0.1,0.2,0,0,0,1,1e300",
                 "column 'inliers': inliers count too large for an int, got "
                 "'1e300'");
  ExpectRowError("0.1,0.2,0,0,0,1,2147483648",
                 "column 'inliers': inliers count too large for an int, got "
                 "'2147483648'");
  Write("vo.csv", "t0,t1,dx,dy,dyaw,inliers\n0,0.1,0,0,0,2147483647\n");
  Drive drive;
  ASSERT_TRUE(ReadVoCsv(vo(), BadRowPolicy(), &drive).ok());
  EXPECT_EQ(drive.vo[0].inliers, 2147483647);
}

TEST_F(VoCsvHostileTest, DuplicatedAndBackwardsTimestamps) {
  ExpectRowError("0.0,0.2,1,0,0,1,5",
                 "column 't0': duplicated timestamp '0.0' (also at line 2)");
  ExpectError(std::string(kVo) + "0.15,0.4,1,0,0,1,5\n",
              vo() +
                  ":5: column 't0': time goes backwards: '0.15' is before 0.2 "
                  "at line 4");
  // A large forward jump is accepted (gaps are the odometry's business).
  Write("vo.csv", std::string(kVo) + "1000.0,1000.1,1,0,0,1,5\n");
  Drive drive;
  ASSERT_TRUE(ReadVoCsv(vo(), BadRowPolicy(), &drive).ok());
  EXPECT_EQ(drive.vo.size(), 4u);
}

TEST_F(VoCsvHostileTest, SkipPolicyListsBadRows) {
  Write("vo.csv", std::string(kVo) +
                      "0.1,0.5,1,0,0,1,5\n"      // backwards t0
                      "0.3,0.3,1,0,0,1,5\n"      // t1 <= t0
                      "0.4,0.5,nan,0,0,1,5\n"    // NaN
                      "0.5,0.6\n"                // short row
                      "0.6,0.7,1,0,0,1,1e300\n"  // huge inliers
                      "0.7,0.8,1,0,0,1,5\n");
  BadRowPolicy skip;
  skip.skip = true;
  skip.max_listed = 2;
  Drive drive;
  const Status status = ReadVoCsv(vo(), skip, &drive);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(drive.vo.size(), 4u);
  EXPECT_EQ(drive.vo.back().t0_s, 0.7);
  EXPECT_EQ(drive.skipped.count, 5);
  ASSERT_EQ(drive.skipped.listed.size(), 2u);
  EXPECT_EQ(drive.skipped.listed[0],
            vo() +
                ":5: column 't0': time goes backwards: '0.1' is before 0.2 at "
                "line 4");
  EXPECT_EQ(drive.skipped.listed[1],
            vo() + ":6: column 't1': t1 must be after t0, got '0.3'");
  ASSERT_EQ(drive.notes.size(), 1u);
  EXPECT_EQ(drive.notes[0], vo() + ": skipped 5 bad rows (bad_rows=skip)");
  // Every row bad: still an error.
  Write("vo.csv", "t0,t1,dx,dy,dyaw\nnan,1,0,0,0\n1,0,0,0,0\n");
  Drive none;
  const Status all_bad = ReadVoCsv(vo(), skip, &none);
  EXPECT_EQ(all_bad.message(),
            vo() + ": no usable rows: all 2 rows with data are bad (skipped)");
}

}  // namespace
}  // namespace pgloc
