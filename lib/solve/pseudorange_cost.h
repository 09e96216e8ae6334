// Kept so that existing includes keep compiling: the tightly-coupled mode's
// factors live in lib/solve/factors/, one file each: pseudorange_factor.h
// (PseudorangeGeometry, PseudorangeCost), max_mixture_pseudorange_factor.h
// (MixtureState, MaxMixturePseudorangeCost), clock_drift_factor.h,
// pose_prior_factor.h, and the robust loss dcs_loss.h; the scalar walks and
// priors are scalar_difference_factor.h and scalar_prior_factor.h.
#ifndef PGLOC_SOLVE_PSEUDORANGE_COST_H_
#define PGLOC_SOLVE_PSEUDORANGE_COST_H_

#include "solve/factors/clock_drift_factor.h"
#include "solve/factors/dcs_loss.h"
#include "solve/factors/max_mixture_pseudorange_factor.h"
#include "solve/factors/pose_prior_factor.h"
#include "solve/factors/pseudorange_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"

#endif  // PGLOC_SOLVE_PSEUDORANGE_COST_H_
