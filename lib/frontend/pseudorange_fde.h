// Fault detection and exclusion on the raw pseudoranges (the front end of
// --gnss pseudorange): the single-point solver's FDE (gnss/spp.h) run on
// each epoch, and the ranges it excludes dropped before the tightly-coupled
// error model sees the rest (RunOptions::pseudorange_fde).
#ifndef PGLOC_FRONTEND_PSEUDORANGE_FDE_H_
#define PGLOC_FRONTEND_PSEUDORANGE_FDE_H_

#include <vector>

#include "core/drive.h"
#include "gnss/spp.h"

namespace pgloc {

// `epochs` without the ranges SolveSpp (weighted and masked by `weighting`)
// excludes at their epoch; an epoch without a solution keeps all its
// ranges. *dropped (optional) gets the number of ranges dropped. `solved`
// (optional): a ComputeFixes of these epochs already done (Drive::spp);
// used where it Matches(epochs, weighting), else every epoch is solved here.
std::vector<PseudorangeEpoch> DropFdeExcludedRanges(
    const std::vector<PseudorangeEpoch>& epochs, const SppOptions& weighting,
    int* dropped, const SppRun* solved = nullptr);

}  // namespace pgloc

#endif  // PGLOC_FRONTEND_PSEUDORANGE_FDE_H_
