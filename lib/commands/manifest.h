// Drive manifests (docs/scale.md): a YAML file naming a batch of drives for
// `pgloc eval --manifest F` and `pgloc sweep --manifest F`, each a folder or
// file on disk (relative to the manifest's root) or a simulated drive
// (suite + seed), with per-drive overrides of the load options:
//
//   manifest: 1
//   root: ../shared/datasets   # optional: relative to this file's folder;
//                              # without it, relative paths are resolved
//                              # against --datasets
//   drives:
//     - name: ppc-nagoya        # row name, unique in the manifest
//       path: ppc-nagoya/pgloc
//     - name: smartloc-rtk
//       path: smartloc-berlin-potsdamer-platz
//       smartloc_variant: RTK
//     - name: sim-01
//       sim: {suite: paper, drive: 1, seed: 1, car: harsh}
//
// A manifest that cannot be read as a whole (missing, YAML syntax, no
// `drives:` list) is an error; an entry with a bad field is kept with its
// error so that the batch reports it by name (file, line, entry) and runs
// the rest.
#ifndef PGLOC_PIPELINE_MANIFEST_H_
#define PGLOC_PIPELINE_MANIFEST_H_

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"

namespace pgloc {

struct ManifestEntry {
  std::string name;  // row and folder name; "" = the drive's own name
  int line = 0;      // 1-based line of the entry in the manifest, 0 = none
  // A drive on disk: absolute, or resolved against the manifest's root.
  std::string path;
  // Or a simulated one: drive `sim_drive` (1-based) of the suite simulated
  // with `sim_seed` (the same seeds as `pgloc simulate --suite S --seed N`).
  bool simulated = false;
  std::string sim_suite;          // paper | short
  int sim_drive = 0;              // 1 .. 8
  uint64_t sim_seed = 1;          // suite seed, >= 0
  std::string sim_car = "harsh";  // harsh | paper
  // Per-drive overrides of the command line's LoadOptions; "" = keep it.
  // Files are resolved against the root like `path`.
  bool has_smartloc_variant = false;
  std::string smartloc_variant;  // "" or RTK
  std::string can, can_columns, gnss, gnss_columns, truth, truth_columns, vo;
  // Non-empty: the entry is unusable (a missing or bad field); the batch
  // reports it and skips it.
  std::string error;
};

struct Manifest {
  std::string file;  // as given ("" = no manifest: the drives of --data)
  std::string root;  // what relative paths were resolved against
  std::vector<ManifestEntry> entries;
};

// Reads `path`. default_root (e.g. --datasets) resolves relative paths
// unless the manifest has `root:`. Entries are checked field by field
// (unknown keys too, so that a typo does not silently drop an override).
StatusOr<Manifest> ReadManifest(const std::string& path,
                                const std::string& default_root);

// "data/real.yaml:12: entry 'ppc-nagoya'", or the path for --data drives.
std::string EntryLocation(const Manifest& manifest, const ManifestEntry& e);

// The batch of a command: the manifest's entries, or one entry per --data
// drive (path only) when there is no manifest.
std::vector<ManifestEntry> BatchEntries(const Manifest& manifest,
                                        const std::vector<std::string>& data);

// The load options of an entry: `base` with the entry's overrides.
LoadOptions EntryLoadOptions(const ManifestEntry& e, const LoadOptions& base);

// Loads (or simulates) the entry's drive and names it e.name if given.
StatusOr<Drive> LoadEntryDrive(const ManifestEntry& e, const LoadOptions& base);

// What identifies the entry's data for a sweep resume: the drive's files
// (DriveIdentityText) and the override files, or the simulation's suite,
// drive, seed and car.
std::string EntryIdentityText(const ManifestEntry& e);

// The entries [first, last) of shard K of N over `count` entries: contiguous
// groups of (nearly) equal size, so shards 1..N in order are the batch in
// order. 1 <= K <= N.
void ShardRange(size_t count, int shard_index, int shard_count, size_t* first,
                size_t* last);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_MANIFEST_H_
