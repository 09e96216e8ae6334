// Command-line helpers that do not depend on the flag library: per-command
// help grouped by topic, "did you mean" suggestions, and range messages.
// apps/pgloc/main.cc feeds them the flags gflags knows about, so a flag
// added there with DEFINE_* shows up in help (under "Other" until it is
// given a topic) without touching this file.
#ifndef PGLOC_COMMANDS_CLI_H_
#define PGLOC_COMMANDS_CLI_H_

#include <optional>
#include <string>
#include <vector>

#include "common/range.h"

namespace pgloc {

// One flag as --help shows it.
struct FlagHelp {
  std::string name;           // without the dashes
  std::string type;           // gflags' type name: bool, string, double, ...
  std::string default_value;  // as the flag library prints it
  std::string description;
  std::string topic;                // group heading, e.g. "Graph model"
  std::optional<ValueRange> range;  // documented valid range, if numeric
};

// The default as a user would type it: doubles in their shortest
// round-trip form (0.011, not 0.010999999999999999), strings quoted when
// empty.
std::string CleanDefault(const std::string& type, const std::string& value);

// Flags grouped under their topics, the topics in `topic_order` first (in
// that order), any other topic after them in order of first appearance;
// within a topic, flags in the order given. Lines wrap at 80 columns.
std::string FormatFlagHelp(const std::vector<FlagHelp>& flags,
                           const std::vector<std::string>& topic_order);

// Edit distance with adjacent transpositions (optimal string alignment):
// "modle" is 1 from "model".
int EditDistance(const std::string& a, const std::string& b);

// The candidate closest to `name` if it is near enough to be a typo (at
// most 1 edit for names up to 4 characters, 2 up to 8, else 3), or a
// candidate that starts with `name` (an abbreviation of 3 or more
// characters); "" if none. Of equally near ones, the one closest in
// length wins, then the earliest.
std::string SuggestName(const std::string& name,
                        const std::vector<std::string>& candidates);

// "--node_distance_m=1e-06 is out of range: valid 0.05 .. 1000 m" when
// `value` is outside `range`, else "".
std::string FlagRangeError(const std::string& flag, double value,
                           const ValueRange& range);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_CLI_H_
