#include "commands/manifest.h"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "commands/sweep.h"
#include "sim/simulator.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

// 1-based line of a yaml-cpp node (its Mark is 0-based; -1 when unknown).
int LineOf(const YAML::Node& n) {
  const int line = n.Mark().line;
  return line >= 0 ? line + 1 : 0;
}

// "file:line", or "file" where the line is unknown (an empty document).
std::string Where(const std::string& path, int line) {
  return line > 0 ? path + ":" + std::to_string(line) : path;
}

std::string Resolve(const std::string& root, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(root) / p).lexically_normal().string();
}

// Reads one `drives:` item into *e; an unusable field sets e->error (the
// first one) and the rest of the entry is still read for its name.
void ReadEntry(const YAML::Node& item, const std::string& root,
               ManifestEntry* e) {
  e->line = LineOf(item);
  auto fail = [&](const std::string& why) {
    if (e->error.empty()) e->error = why;
  };
  if (!item.IsMap()) {
    fail("a drive entry is a mapping (name:, path: or sim:)");
    return;
  }
  static const std::set<std::string> kKeys = {
      "name", "path",         "sim",   "smartloc_variant", "can", "can_columns",
      "gnss", "gnss_columns", "truth", "truth_columns",    "vo"};
  // Name first, so that every later error is reported under it.
  if (const YAML::Node n = item["name"]; n) {
    if (n.IsScalar() && !n.Scalar().empty()) {
      e->name = n.Scalar();
    } else {
      fail("name: must be a non-empty string");
    }
  }
  for (auto it = item.begin(); it != item.end(); ++it) {
    if (!it->first.IsScalar()) {
      fail("a key is not a plain name");
      continue;
    }
    const std::string key = it->first.Scalar();
    // A copy (a Node is a handle): it-> is a proxy that dies with the
    // statement, so a reference to its second dangles (ASan found it).
    const YAML::Node v = it->second;
    if (!kKeys.count(key)) {
      fail("unknown key '" + key +
           "' (name, path, sim, smartloc_variant, can, can_columns, gnss, "
           "gnss_columns, truth, truth_columns, vo)");
      continue;
    }
    if (key == "name") continue;
    if (key == "sim") {
      if (!v.IsMap()) {
        fail("sim: must be a mapping {suite, drive, seed, car}");
        continue;
      }
      e->simulated = true;
      for (auto s = v.begin(); s != v.end(); ++s) {
        const std::string k = s->first.IsScalar() ? s->first.Scalar() : "";
        const YAML::Node x = s->second;  // a copy: s-> is a proxy
        const std::string text = x.IsScalar() ? x.Scalar() : "";
        char* end = nullptr;
        if (k == "suite") {
          e->sim_suite = text;
        } else if (k == "car") {
          e->sim_car = text;
        } else if (k == "drive") {
          const long d = std::strtol(text.c_str(), &end, 10);
          if (text.empty() || *end != '\0' || d < 1 || d > 8) {
            fail("sim.drive: '" + text + "' is not a drive number 1 .. 8");
          } else {
            e->sim_drive = static_cast<int>(d);
          }
        } else if (k == "seed") {
          const unsigned long long s64 = std::strtoull(text.c_str(), &end, 10);
          if (text.empty() || *end != '\0' || text[0] == '-') {
            fail("sim.seed: '" + text + "' is not a seed (integer >= 0)");
          } else {
            e->sim_seed = s64;
          }
        } else {
          fail("sim: unknown key '" + k + "' (suite, drive, seed, car)");
        }
      }
      if (e->sim_suite != "paper" && e->sim_suite != "short")
        fail("sim.suite: '" + e->sim_suite + "' is not paper or short");
      if (e->sim_drive == 0) fail("sim.drive: missing (1 .. 8)");
      if (!ParseSimCar(e->sim_car).ok())
        fail("sim.car: '" + e->sim_car + "' is not harsh or paper");
      continue;
    }
    if (!v.IsScalar()) {
      fail(key + ": must be a string");
      continue;
    }
    const std::string s = v.Scalar();
    if (key == "path") {
      if (s.empty()) fail("path: is empty");
      e->path = Resolve(root, s);
    } else if (key == "smartloc_variant") {
      if (s != "" && s != "RTK")
        fail("smartloc_variant: '" + s + "' (\"\" or RTK)");
      e->has_smartloc_variant = true;
      e->smartloc_variant = s;
    } else if (key == "can") {
      e->can = Resolve(root, s);
    } else if (key == "can_columns") {
      e->can_columns = s;
    } else if (key == "gnss") {
      e->gnss = Resolve(root, s);
    } else if (key == "gnss_columns") {
      e->gnss_columns = s;
    } else if (key == "truth") {
      e->truth = Resolve(root, s);
    } else if (key == "truth_columns") {
      e->truth_columns = s;
    } else if (key == "vo") {
      e->vo = Resolve(root, s);
    }
  }
  if (e->name.empty()) fail("name: missing (every entry names its row)");
  if (e->simulated && !e->path.empty()) fail("path: and sim: together");
  if (!e->simulated && e->path.empty() && (e->can.empty() || e->gnss.empty()))
    fail("no drive: give path:, sim:, or the pair can: and gnss:");
}

}  // namespace

StatusOr<Manifest> ReadManifest(const std::string& path,
                                const std::string& default_root) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return NotFoundError(path + ": no such manifest file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  Manifest m;
  m.file = path;
  try {
    const YAML::Node doc = YAML::Load(ss.str());
    if (!doc.IsMap()) {
      return DataError(Where(path, LineOf(doc)) +
                       ": a manifest is a mapping with `manifest: 1` and "
                       "`drives:`");
    }
    const YAML::Node version = doc["manifest"];
    if (!version || !version.IsScalar() || version.Scalar() != "1") {
      return DataError(path + ": `manifest: 1` missing (the format version)");
    }
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : "";
      if (k != "manifest" && k != "root" && k != "drives") {
        return DataError(Where(path, LineOf(it->first)) + ": unknown key '" +
                         k + "' (manifest, root, drives)");
      }
    }
    m.root = default_root;
    if (const YAML::Node root = doc["root"]; root) {
      if (!root.IsScalar() || root.Scalar().empty()) {
        return DataError(Where(path, LineOf(root)) +
                         ": root: must be a folder");
      }
      m.root = Resolve(fs::path(path).parent_path().string(), root.Scalar());
      if (m.root.empty()) m.root = ".";
    }
    const YAML::Node drives = doc["drives"];
    if (!drives || !drives.IsSequence()) {
      return DataError(path + ": `drives:` missing or not a list");
    }
    std::set<std::string> names;
    for (const YAML::Node& item : drives) {
      ManifestEntry e;
      ReadEntry(item, m.root, &e);
      if (!e.name.empty() && !names.insert(e.name).second && e.error.empty())
        e.error = "name '" + e.name + "' is used by an earlier entry";
      m.entries.push_back(std::move(e));
    }
  } catch (const YAML::Exception& ex) {
    return DataError(Where(path, ex.mark.line + 1) + ": YAML: " + ex.msg);
  }
  if (m.entries.empty()) return DataError(path + ": `drives:` is empty");
  return m;
}

std::string EntryLocation(const Manifest& m, const ManifestEntry& e) {
  if (m.file.empty()) return e.path.empty() ? "(--can/--gnss drive)" : e.path;
  return m.file + ":" + std::to_string(e.line) + ": entry '" +
         (e.name.empty() ? std::string("(no name)") : e.name) + "'";
}

std::vector<ManifestEntry> BatchEntries(const Manifest& m,
                                        const std::vector<std::string>& data) {
  if (!m.file.empty()) return m.entries;
  std::vector<ManifestEntry> out;
  for (const auto& d : data) {
    ManifestEntry e;
    e.path = d;
    out.push_back(e);
  }
  return out;
}

LoadOptions EntryLoadOptions(const ManifestEntry& e, const LoadOptions& base) {
  LoadOptions o = base;
  if (e.has_smartloc_variant) o.smartloc_variant = e.smartloc_variant;
  if (!e.can.empty()) o.can_file = e.can;
  if (!e.can_columns.empty()) o.can_columns = e.can_columns;
  if (!e.gnss.empty()) o.gnss_file = e.gnss;
  if (!e.gnss_columns.empty()) o.gnss_columns = e.gnss_columns;
  if (!e.truth.empty()) o.truth_file = e.truth;
  if (!e.truth_columns.empty()) o.truth_columns = e.truth_columns;
  if (!e.vo.empty()) o.vo_file = e.vo;
  return o;
}

StatusOr<Drive> LoadEntryDrive(const ManifestEntry& e,
                               const LoadOptions& base) {
  if (!e.error.empty()) return DataError(e.error);
  StatusOr<Drive> drive = DataError("unreachable");
  if (e.simulated) {
    const std::vector<DriveProfile> suite =
        e.sim_suite == "paper" ? PaperSuite() : ShortSuite();
    const size_t index = static_cast<size_t>(e.sim_drive - 1);
    CHECK_LT(index, suite.size());  // ReadEntry checked 1 .. 8
    PGLOC_ASSIGN_OR_RETURN(const SimCar car, ParseSimCar(e.sim_car));
    drive = SimulateDrive(suite[index], SimOptionsForCar(car),
                          SuiteDriveSeed(e.sim_seed, index));
  } else {
    drive = LoadDrive(e.path, EntryLoadOptions(e, base));
  }
  if (drive.ok() && !e.name.empty()) drive->name = e.name;
  return drive;
}

std::string EntryIdentityText(const ManifestEntry& e) {
  if (e.simulated) {
    return "sim suite=" + e.sim_suite +
           " drive=" + std::to_string(e.sim_drive) +
           " seed=" + std::to_string(e.sim_seed) + " car=" + e.sim_car + "\n";
  }
  std::string s = DriveIdentityText(e.path);
  for (const auto& [what, file] :
       {std::pair<const char*, std::string>{"can", e.can},
        {"gnss", e.gnss},
        {"truth", e.truth},
        {"vo", e.vo}}) {
    if (!file.empty())
      s += std::string("override ") + what + "\n" + DriveIdentityText(file);
  }
  if (e.has_smartloc_variant)
    s += "override smartloc_variant=" + e.smartloc_variant + "\n";
  if (!e.can_columns.empty())
    s += "override can_columns=" + e.can_columns + "\n";
  if (!e.gnss_columns.empty())
    s += "override gnss_columns=" + e.gnss_columns + "\n";
  if (!e.truth_columns.empty())
    s += "override truth_columns=" + e.truth_columns + "\n";
  return s;
}

void ShardRange(size_t count, int shard_index, int shard_count, size_t* first,
                size_t* last) {
  CHECK_GE(shard_count, 1);
  CHECK_GE(shard_index, 1);
  CHECK_LE(shard_index, shard_count);
  const size_t n = static_cast<size_t>(shard_count);
  *first = count * static_cast<size_t>(shard_index - 1) / n;
  *last = count * static_cast<size_t>(shard_index) / n;
}

}  // namespace pgloc
