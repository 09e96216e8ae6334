#include "io/gnss/receiver_quirks.h"

#include <cmath>

namespace pgloc {

void QuirkLog::Add(const std::string& kind, const std::string& what, int line) {
  for (Kind& k : kinds_) {
    if (k.name != kind) continue;
    ++k.count;
    if (static_cast<int>(k.lines.size()) < kQuirkLinesListed)
      k.lines.push_back(line);
    return;
  }
  kinds_.push_back({kind, what, 1, {line}});
}

int QuirkLog::count(const std::string& kind) const {
  for (const Kind& k : kinds_)
    if (k.name == kind) return k.count;
  return 0;
}

std::string LineList(const std::vector<int>& lines, int count) {
  std::string s = lines.size() == 1 ? "line " : "lines ";
  for (size_t i = 0; i < lines.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(lines[i]);
  }
  const int more = count - static_cast<int>(lines.size());
  if (more > 0) s += " and " + std::to_string(more) + " more";
  return s;
}

void QuirkLog::AppendNotes(const std::string& path,
                           std::vector<std::string>* notes) const {
  if (notes == nullptr) return;
  for (const Kind& k : kinds_) {
    notes->push_back(path + ": receiver quirk (" + k.name +
                     "): " + std::to_string(k.count) + " x " + k.what + ", " +
                     LineList(k.lines, k.count));
  }
}

void RecentTimes::Push(double t_s) {
  times_.push_back(t_s);
  if (times_.size() > 16) times_.pop_front();
}

bool RecentTimes::Contains(double t_s) const {
  for (double t : times_)
    if (std::fabs(t - t_s) < 1e-6) return true;
  return false;
}

}  // namespace pgloc
