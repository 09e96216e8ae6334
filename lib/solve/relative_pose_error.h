// Kept so that existing includes keep compiling: the factors live in
// lib/solve/factors/, one file each (relative_pose_factor.h,
// odometry_bias_factor.h, scalar_prior_factor.h, scalar_difference_factor.h,
// dense_prior_factor.h), and the Edge -> factor dispatch in edge_factor.h.
#ifndef PGLOC_SOLVE_RELATIVE_POSE_ERROR_H_
#define PGLOC_SOLVE_RELATIVE_POSE_ERROR_H_

#include "graph/pose_graph.h"
#include "solve/factors/odometry_bias_factor.h"
#include "solve/factors/relative_pose_factor.h"
#include "solve/factors/scalar_difference_factor.h"
#include "solve/factors/scalar_prior_factor.h"

#endif  // PGLOC_SOLVE_RELATIVE_POSE_ERROR_H_
