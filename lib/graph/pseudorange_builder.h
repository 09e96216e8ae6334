// Builds the tightly-coupled mode's per-epoch inputs (graph/
// pseudorange_inputs.h) from a drive's pseudoranges: the range selection and
// weighting of the SPP options, a reference point at each epoch's initial
// vehicle position with the local UTM-to-ECEF Jacobian, and the Sagnac
// rotation at that point.
#ifndef PGLOC_GRAPH_PSEUDORANGE_BUILDER_H_
#define PGLOC_GRAPH_PSEUDORANGE_BUILDER_H_

#include <vector>

#include "common/pose2.h"
#include "core/drive.h"
#include "geo/utm.h"
#include "gnss/spp.h"
#include "graph/pseudorange_inputs.h"

namespace pgloc {

// vehicle_of_epoch[k]: vehicle index of epochs[k]'s node (-1: none, the
// epoch is dropped); vehicle_initial: the initial guess per vehicle;
// height_guess_m[k]: initial ellipsoidal height for epochs[k]. Ranges are
// selected by spp's system, elevation and C/N0 masks, non-finite ones
// dropped; sigma = sqrt(PseudorangeVariance) * sigma_scale.
PseudorangeInputs BuildPseudorangeInputs(
    const std::vector<PseudorangeEpoch>& epochs,
    const std::vector<int>& vehicle_of_epoch,
    const std::vector<Pose2>& vehicle_initial,
    const std::vector<double>& height_guess_m, const UtmProjector& utm,
    const SppOptions& spp, double sigma_scale);

// A causal height guess per epoch: the median altitude of the last `count`
// fixes at or before the epoch (the first fix's before any).
std::vector<double> CausalHeightGuess(
    const std::vector<PseudorangeEpoch>& epochs,
    const std::vector<GnssFix>& fixes, int count = 30);

}  // namespace pgloc

#endif  // PGLOC_GRAPH_PSEUDORANGE_BUILDER_H_
