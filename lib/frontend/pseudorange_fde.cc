#include "frontend/pseudorange_fde.h"

#include <algorithm>

namespace pgloc {

std::vector<PseudorangeEpoch> DropFdeExcludedRanges(
    const std::vector<PseudorangeEpoch>& epochs, const SppOptions& weighting,
    int* dropped, const SppRun* solved) {
  std::vector<SppEpochReport> own;
  const bool reuse = solved != nullptr && solved->Matches(epochs, weighting);
  if (!reuse) ComputeFixes(epochs, weighting, nullptr, &own);
  const std::vector<SppEpochReport>& reports = reuse ? solved->reports : own;
  std::vector<PseudorangeEpoch> kept = epochs;
  int n = 0;
  for (size_t k = 0; k < kept.size() && k < reports.size(); ++k) {
    if (!reports[k].solution) continue;
    auto& ranges = kept[k].ranges;
    const auto& excluded = reports[k].solution->excluded;
    const size_t before = ranges.size();
    ranges.erase(
        std::remove_if(ranges.begin(), ranges.end(),
                       [&](const Pseudorange& pr) {
                         for (const SatelliteId& id : excluded)
                           if (id.system == pr.system && id.sat_id == pr.sat_id)
                             return true;
                         return false;
                       }),
        ranges.end());
    n += static_cast<int>(before - ranges.size());
  }
  if (dropped != nullptr) *dropped = n;
  return kept;
}

}  // namespace pgloc
