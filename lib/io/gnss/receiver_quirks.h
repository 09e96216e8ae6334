// Receiver quirks (issue 16 #10): oddities of real receivers that cost at
// most the one epoch they touch, dropped with a counted note under every
// bad-row policy instead of ending the run. Damage (an unparsable line, an
// absurd value, a time far in the past) stays a bad row (io/text/bad_rows.h).
//
// The quirks the readers recognise:
// - "step back": an epoch stamped at most kMaxQuirkStepBackS before the
//   latest epoch kept (a Telit log has one epoch 0.3 s before the previous):
//   the epoch is dropped.
// - "duplicated epoch": an epoch whose time equals one of the last epochs
//   kept (a logger replaying a buffer): dropped, the first one stays.
// - "zero error" (gpsd JSON): "epx":0.000 / "epy":0.000 / "epv":0.000 is
//   gpsd's way of writing "no estimate" (a real u-blox log): the field is
//   treated as not given and the fix is kept (its sigma then comes from
//   HDOP or the default, see pipeline's FixExpectedErrors).
#ifndef PGLOC_IO_GNSS_RECEIVER_QUIRKS_H_
#define PGLOC_IO_GNSS_RECEIVER_QUIRKS_H_

#include <deque>
#include <map>
#include <string>
#include <vector>

namespace pgloc {

// Largest step back in time, s, that is a quirk rather than damage: one
// epoch at the slowest common rate (1 Hz).
constexpr double kMaxQuirkStepBackS = 1.0;
// Line numbers listed per kind in a note; the rest are only counted.
constexpr int kQuirkLinesListed = 3;

// Counts quirks per kind, in the order first seen.
class QuirkLog {
 public:
  // One quirk of `kind` at `line`; `what` says what was done, e.g. "epochs
  // stamped up to 1 s before the previous one dropped" (the first call of a
  // kind sets it).
  void Add(const std::string& kind, const std::string& what, int line);
  int count(const std::string& kind) const;
  bool empty() const { return kinds_.empty(); }
  // One note per kind: "path: receiver quirk (step back): 1 epoch stamped
  // up to 1 s before the previous one dropped, line 45".
  void AppendNotes(const std::string& path,
                   std::vector<std::string>* notes) const;

 private:
  struct Kind {
    std::string name, what;
    int count = 0;
    std::vector<int> lines;
  };
  std::vector<Kind> kinds_;
};

// "line 7", "lines 7, 9, 12", "lines 7, 9, 12 and 4 more".
std::string LineList(const std::vector<int>& lines, int count);

// Recent epoch times, to tell a duplicated epoch from a step back.
class RecentTimes {
 public:
  void Push(double t_s);
  bool Contains(double t_s) const;

 private:
  std::deque<double> times_;
};

}  // namespace pgloc

#endif  // PGLOC_IO_GNSS_RECEIVER_QUIRKS_H_
